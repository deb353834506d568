//! The test scaffolding of segshade, written once and used by the tests of
//! `segshade-reference` and `segshade-simd`, by the robustness harness and
//! by the atlas's pins.
//!
//! It depends only on `segshade-scene` and `segshade-raster`, so every
//! crate above them can take it as a dev-dependency without a cycle.
//!
//! - [`widths`]: the span widths around every boundary, one list.
//! - [`span`]: a span between two normals, with depth and Gouraud ramps;
//!   [`placed_span`] puts one in a frame of the default camera for the
//!   [`local_lighting`] tests (a point light or a local viewer).
//! - [`shade`] and [`shade_row`]: a span shaded into a row of its own pixels
//!   that starts [`UNTOUCHED`], with a chosen depth per pixel;
//!   [`check_row`]: the depth rule every method must keep on that row;
//!   [`in_unit_range`]: what every captured intensity must be.
//! - [`segments`]: where a hybrid's segments lie in a span
//!   (`segshade_raster::Segments`), as the tests check them against the
//!   derived bounds.
//!
//! The tolerance between the SIMD and the scalar backend is not here: the
//! harness needs it at run time, so it is `segshade_simd::twin_tolerance`.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

use glam::Vec3;
use segshade_raster::{Segments, Span, SpanShader, SpanTarget, quantize};
use segshade_scene::{Camera, Light, Lighting, Material, Viewer, normalize_or_zero};

/// Span widths around every boundary for segments of `l` pixels: 0 and 1
/// (empty and single-pixel spans), `L − 1`, `L`, `L + 1`, `2L` and `2L + 1`
/// (segment ends), 7, 8, 9, 15, 16 and 17 (vector and tail ends of 8
/// lanes), and 33 and 100 (several segments and vectors). Sorted, without
/// repeats.
pub fn widths(l: usize) -> Vec<usize> {
    let mut w = vec![
        0,
        1,
        l.saturating_sub(1),
        l,
        l + 1,
        2 * l,
        2 * l + 1,
        7,
        8,
        9,
        15,
        16,
        17,
        33,
        100,
    ];
    w.sort_unstable();
    w.dedup();
    w
}

/// A span of `w` pixels at `x0 = 0` from normal `a` at its first pixel to
/// normal `b` at its last, with depth from 0.25 to 0.75 and Gouraud
/// intensities from `lit`'s shading of the two normals (as if the span ran
/// between two vertices).
pub fn span(a: Vec3, b: Vec3, w: usize, lit: &Lighting) -> Span {
    let steps = (w.max(2) - 1) as f32;
    let (ca, cb) = (
        lit.shade(normalize_or_zero(a)),
        lit.shade(normalize_or_zero(b)),
    );
    Span {
        y: 0,
        x0: 0,
        x1: w as u32,
        z: 0.25,
        dz: 0.5 / steps,
        n: a,
        dn: (b - a) / steps,
        c: ca,
        dc: (cb - ca) / steps,
        ..Span::default()
    }
}

/// The image side of [`local_lighting`]'s frames.
pub const LOCAL_SIDE: u32 = 256;

/// `light` seen by `viewer` through the default camera on frames of
/// [`LOCAL_SIDE`]² pixels (`Lighting::seen_by`), with shininess `shininess`:
/// the lighting of the local-lighting tests.
pub fn local_lighting(light: Light, viewer: Viewer, shininess: f32) -> Lighting {
    Lighting::with_sources(light, viewer, Material::with_shininess(shininess))
        .expect("a valid lighting")
        .seen_by(&Camera::default(), LOCAL_SIDE, LOCAL_SIDE)
}

/// The window depth (`[0, 1]`) of a point at view distance `d` in front of
/// `camera` (OpenGL's perspective depth, as the pipeline maps it).
pub fn window_depth(camera: &Camera, d: f32) -> f32 {
    let (n, f) = (camera.near as f64, camera.far as f64);
    let ndc = (f + n) / (f - n) - 2.0 * f * n / ((f - n) * d as f64);
    (ndc * 0.5 + 0.5) as f32
}

/// [`span`] placed in a [`LOCAL_SIDE`]² frame of the default camera: `w`
/// pixels from `(x0, y)` (clipped to the frame), its depth running from
/// view distance `d0` at the first pixel to `d1` at the last (linear in
/// window depth, as on a plane) — so that a local lighting's positions lie
/// in front of the camera.
pub fn placed_span(
    a: Vec3,
    b: Vec3,
    w: usize,
    x0: u32,
    y: u32,
    d: (f32, f32),
    lit: &Lighting,
) -> Span {
    let x0 = x0.min(LOCAL_SIDE - 1);
    let w = w.min((LOCAL_SIDE - x0) as usize);
    let cam = Camera::default();
    let (z0, z1) = (window_depth(&cam, d.0), window_depth(&cam, d.1));
    let steps = (w.max(2) - 1) as f32;
    Span {
        y: y.min(LOCAL_SIDE - 1),
        x0,
        x1: x0 + w as u32,
        z: z0,
        dz: (z1 - z0) / steps,
        ..span(a, b, w, lit)
    }
}

/// Whether an intensity is finite with every channel in `[0, 1]`.
pub fn in_unit_range(v: Vec3) -> bool {
    v.is_finite() && v.cmpge(Vec3::ZERO).all() && v.cmple(Vec3::ONE).all()
}

/// The colour every pixel of a row starts with: its alpha is not 255, so a
/// written pixel is always told apart.
pub const UNTOUCHED: u32 = 0x1234_5678;

/// The intensity every pixel of a row starts with (outside `[0, 1]`).
pub const NO_INTENSITY: Vec3 = Vec3::splat(-1.0);

/// The pixels of one span after shading.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// Colours.
    pub color: Vec<u32>,
    /// Depths.
    pub depth: Vec<f32>,
    /// Intensities, when captured.
    pub intensity: Option<Vec<Vec3>>,
}

/// Shades `w` pixels through `shade`, which receives them as the
/// rasterizer hands a span over: colours [`UNTOUCHED`], depth `depth0(i)` at
/// pixel `i`, and, with `capture`, intensities [`NO_INTENSITY`].
pub fn shade_row(
    w: usize,
    depth0: impl Fn(usize) -> f32,
    capture: bool,
    shade: impl FnOnce(SpanTarget<'_>),
) -> Row {
    let mut color = vec![UNTOUCHED; w];
    let mut depth: Vec<f32> = (0..w).map(depth0).collect();
    let mut intensity = capture.then(|| vec![NO_INTENSITY; w]);
    shade(SpanTarget {
        color: &mut color,
        depth: &mut depth,
        intensity: intensity.as_deref_mut(),
    });
    Row {
        color,
        depth,
        intensity,
    }
}

/// [`shade_row`] with `shader`'s `shade_span` (and a fresh scratch).
pub fn shade<S: SpanShader>(
    shader: &S,
    span: &Span,
    depth0: impl Fn(usize) -> f32,
    capture: bool,
) -> Row {
    shade_row(span.len(), depth0, capture, |t| {
        shader.shade_span(span, t, &mut S::Scratch::default())
    })
}

/// The depth rule on a row that [`shade_row`] started with `depth0`: pixel
/// `i` passes when `z + dz·i` (one multiply and one add) is `<` its start
/// depth. A passing pixel holds that depth, an opaque colour and, when
/// captured, a finite intensity in `[0, 1]` that quantises to the colour
/// within one level (a rounding tie may go either way); any other pixel is
/// exactly as it started. `Err` names the first pixel that breaks it.
pub fn check_row(span: &Span, depth0: impl Fn(usize) -> f32, row: &Row) -> Result<(), String> {
    let w = span.len();
    if row.color.len() != w || row.depth.len() != w {
        return Err(format!(
            "a row of {} pixels for a span of {w}",
            row.color.len()
        ));
    }
    for i in 0..w {
        let z = span.depth_at(i);
        let start = depth0(i);
        let v = row.intensity.as_ref().map(|it| it[i]);
        // `z < start` is false for NaN on either side: such pixels stay.
        let passes = z < start;
        if !passes {
            if row.color[i] != UNTOUCHED
                || row.depth[i].to_bits() != start.to_bits()
                || v.is_some_and(|v| v != NO_INTENSITY)
            {
                return Err(format!(
                    "pixel {i} fails the depth test ({z} against {start}) but was written"
                ));
            }
            continue;
        }
        if row.depth[i].to_bits() != z.to_bits() {
            return Err(format!(
                "pixel {i}'s depth is {}, not z + dz·i = {z}",
                row.depth[i]
            ));
        }
        let c = row.color[i].to_le_bytes();
        if c[3] != 255 {
            return Err(format!("pixel {i} passes the depth test but is not opaque"));
        }
        if let Some(v) = v {
            if !in_unit_range(v) {
                return Err(format!("pixel {i} has intensity {v}"));
            }
            let q = [quantize(v.x), quantize(v.y), quantize(v.z)];
            if !q.iter().zip(&c).all(|(a, b)| a.abs_diff(*b) <= 1) {
                return Err(format!("pixel {i}: colour {c:?} but intensity {v}"));
            }
        }
    }
    Ok(())
}

/// The segments of a span of `w` pixels for segments of `l ≥ 1` pixels, as
/// the hybrid method places them ([`Segments`], `docs/method.md` §1), as
/// the tests check them against the derived bounds: `(p, q)` from pixel 0
/// in steps of `l`, the last one ending at `w − 1` and possibly shorter;
/// neighbours share their endpoint. A span of one pixel is the one segment
/// `(0, 0)` (its endpoint, lit by Phong); an empty span has none.
pub fn segments(w: usize, l: usize) -> Vec<(usize, usize)> {
    match w {
        1 => vec![(0, 0)],
        _ => Segments::new(w, l).iter().map(|s| (s.a, s.b)).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn widths_cover_the_boundaries_once_each() {
        assert_eq!(widths(8), [0, 1, 7, 8, 9, 15, 16, 17, 33, 100]);
        assert_eq!(widths(1), [0, 1, 2, 3, 7, 8, 9, 15, 16, 17, 33, 100]);
    }

    #[test]
    fn segments_tile_the_span_and_share_their_ends() {
        assert_eq!(segments(0, 4), []);
        assert_eq!(segments(1, 4), [(0, 0)]);
        assert_eq!(segments(2, 4), [(0, 1)]);
        assert_eq!(segments(10, 4), [(0, 4), (4, 8), (8, 9)]);
        assert_eq!(segments(9, 4), [(0, 4), (4, 8)]);
        assert_eq!(segments(4, 1), [(0, 1), (1, 2), (2, 3)]);
    }

    #[test]
    fn the_span_runs_from_a_to_b() {
        let lit = Lighting::default();
        let (a, b) = (Vec3::X, Vec3::Y);
        let s = span(a, b, 5, &lit);
        assert_eq!(s.len(), 5);
        assert!((s.n + s.dn * 4.0 - b).abs().max_element() < 1e-6);
        assert!((s.z + s.dz * 4.0 - 0.75).abs() < 1e-6);
    }

    /// Writes every pixel with depth 0 and a fixed colour, ignoring the test.
    fn careless(t: SpanTarget<'_>) {
        for (c, d) in t.color.iter_mut().zip(t.depth.iter_mut()) {
            *c = 0xff00_0000;
            *d = 0.0;
        }
    }

    #[test]
    fn the_check_catches_a_write_that_ignores_the_depth_test() {
        let s = span(Vec3::Z, Vec3::Z, 4, &Lighting::default());
        // Pixel 1 is nearer than the span: it must keep its start.
        let depth0 = |i: usize| if i == 1 { 0.0 } else { 1.0 };
        let row = shade_row(4, depth0, false, careless);
        let e = check_row(&s, depth0, &row).unwrap_err();
        assert!(e.starts_with("pixel 0's depth"), "{e}");
        let untouched = shade_row(4, depth0, true, |_| {});
        let e = check_row(&s, depth0, &untouched).unwrap_err();
        assert!(e.contains("not opaque") || e.contains("depth is"), "{e}");
        let nearer = |_| f32::NEG_INFINITY;
        assert!(check_row(&s, nearer, &shade_row(4, nearer, true, |_| {})).is_ok());
    }
}
