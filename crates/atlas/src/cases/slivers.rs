//! Case 4: slivers, needles and degenerate triangles.
//!
//! A *fan* of `k` triangles around a disc's centre: as `k` grows, the
//! triangles become slivers (apex angle `2π/k`; at `k = 8192` they are
//! 0.09 px wide at a 120 px rim), every row crosses many of them, and spans
//! shrink to a pixel or two. The vertex normals are a dome's: `+z` at the
//! centre, tilted 60° outward at the rim.
//!
//! What must hold (docs/design.md §3–§4): the top-left rule keeps the fan
//! watertight — every pixel centre inside the polygon covered exactly once,
//! whatever the slivers; a covered pixel centre lies in its (snapped)
//! triangle, so its interpolated normal is a convex combination of unit
//! vertex normals and `|N| ≤ 1` up to `f32` rounding (at most `5ε`: see
//! [`NORMAL_TOL`]); every output is finite. What theory predicts: spans
//! shorter than a segment make `hybrid(L)` light both span ends and lerp
//! between, so its error falls as the slivers thin; Gouraud's does not,
//! since the fan has no radial vertices — its radial profile is one lerp
//! from centre to rim at any `k`.

use std::f32::consts::TAU;

use glam::Vec3;
use segshade::seam::setup::setup;
use segshade::seam::{Cull, ScreenVertex};
use segshade::{Backend, Method};

use crate::cases::highlight::lighting;
use crate::measure::{self, METHODS};
use crate::{Atlas, num};

/// Bound on `|N| − 1` for interpolated normals of unit vertex normals:
/// `f32` unit normals (`|n| ≤ 1 + ε`), then the span's start normal and
/// increment rounded once each, the product `dn·i` and the sum once each —
/// four roundings of terms no larger than 1, 2, 2 and 1 (both ends of
/// `dn·i` lie in the hull), `ε/2·(1 + 2 + 2 + 1) = 3ε`, plus the vertex
/// normals' own `ε` and the `f64` plane's rounding (below `10⁻¹¹` here):
/// `5ε` in all.
pub const NORMAL_TOL: f32 = 5.0 * f32::EPSILON;

/// A fan of `k` triangles: centre `(cx, cy)`, radius `r`, dome normals.
pub fn fan(k: u32, cx: f32, cy: f32, r: f32) -> (Vec<ScreenVertex>, Vec<[u32; 3]>) {
    let tilt = 60f32.to_radians();
    let centre = ScreenVertex {
        x: cx,
        y: cy,
        z: 0.5,
        n: Vec3::Z,
    };
    let mut verts = vec![centre];
    for j in 0..k {
        let a = TAU * j as f32 / k as f32;
        let (s, c) = a.sin_cos();
        // Screen y points down, normals' y up.
        let n = Vec3::new(c * tilt.sin(), -s * tilt.sin(), tilt.cos());
        verts.push(ScreenVertex {
            x: cx + r * c,
            y: cy + r * s,
            z: 0.5,
            n: n.normalize(),
        });
    }
    let tris = (0..k).map(|j| [0, 1 + j, 1 + (j + 1) % k]).collect();
    (verts, tris)
}

/// What the rasterizer did with a set of triangles in a `w × h` image.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Coverage {
    /// Triangles drawn.
    pub drawn: u64,
    /// Triangles skipped with zero area.
    pub degenerate: u64,
    /// Spans.
    pub spans: u64,
    /// Sum of span lengths.
    pub pixels: u64,
    /// Distinct pixels covered.
    pub covered: u64,
    /// The largest `|N|` at any covered pixel (unit vertex normals).
    pub max_normal: f32,
}

/// Rasterizes `tris` without shading and measures [`Coverage`].
pub fn coverage(size: (u32, u32), verts: &[ScreenVertex], tris: &[[u32; 3]]) -> Coverage {
    let mut c = Coverage::default();
    let runs = measure::draw_all(size, verts, tris, &lighting(32.0), &[Method::Flat]);
    let f = &runs[0].frame;
    c.drawn = f.stats.drawn;
    c.degenerate = f.stats.degenerate;
    c.spans = f.stats.spans;
    c.pixels = f.stats.pixels;
    c.covered = (0..f.color.len()).filter(|&i| f.covered(i)).count() as u64;
    for t in tris {
        let v = t.map(|i| verts[i as usize]);
        let Ok(s) = setup(&v, size.0, size.1, Cull::None, None) else {
            continue;
        };
        for y in s.rows() {
            if let Some(sp) = s.span(y) {
                for i in 0..sp.len() {
                    c.max_normal = c.max_normal.max(sp.normal_at(i).length());
                }
            }
        }
    }
    c
}

/// Pixel centres of a `size²` image farther than 0.01 px inside the convex
/// polygon `rim` (either winding), and
/// how many of them `covered` misses. The margin exceeds the snapping's
/// 1/512 px, so these centres are inside the snapped triangles too.
pub fn holes(rim: &[ScreenVertex], size: u32, covered: impl Fn(usize) -> bool) -> (u64, u64) {
    let pts: Vec<(f64, f64)> = rim.iter().map(|v| (v.x as f64, v.y as f64)).collect();
    let (mut inside, mut missed) = (0, 0);
    for y in 0..size {
        for x in 0..size {
            let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
            let side = |j: usize| {
                let (a, b) = (pts[j], pts[(j + 1) % pts.len()]);
                let (ex, ey) = (b.0 - a.0, b.1 - a.1);
                (ex * (py - a.1) - ey * (px - a.0)) / (ex * ex + ey * ey).sqrt()
            };
            let ok =
                (0..pts.len()).all(|j| side(j) > 0.01) || (0..pts.len()).all(|j| side(j) < -0.01);
            if ok {
                inside += 1;
                missed += !covered((y * size + x) as usize) as u64;
            }
        }
    }
    (inside, missed)
}

/// Writes case 4's figures and numbers.
pub fn generate(atlas: &mut Atlas) -> Result<(), String> {
    let lit = lighting(32.0);
    let mut t = String::from(
        "| fan of k | drawn | degenerate | mean span (px) | centres inside | holes | covered | overdraw | max abs N − 1 |",
    );
    let shown = [
        Method::Phong,
        Method::Gouraud,
        Method::Hybrid(4),
        Method::Hybrid(16),
    ];
    for m in shown {
        t += &format!(" {m} max / RMSE |");
    }
    t += "\n|---:|---:|---:|---:|---:|---:|---:|---:|---:|";
    t += &"---:|".repeat(shown.len());
    t += "\n";
    for k in [16u32, 128, 1024, 8192] {
        let (verts, tris) = fan(k, 128.0, 128.0, 120.0);
        let c = coverage((256, 256), &verts, &tris);
        let runs = measure::draw_all((256, 256), &verts, &tris, &lit, &METHODS);
        let truth = measure::truth(&runs);
        let (inside, missed) = holes(&verts[1..], 256, |i| truth.covered(i));
        t += &format!(
            "| {k} | {} | {} | {} | {inside} | {missed} | {} | {} | {:.1e} |",
            c.drawn,
            c.degenerate,
            num(c.pixels as f64 / c.spans.max(1) as f64, 2),
            c.covered,
            c.pixels - c.covered,
            c.max_normal - 1.0
        );
        for m in shown {
            let r = runs
                .iter()
                .find(|r| r.method == m && r.backend == Backend::Scalar)
                .unwrap();
            let e = measure::score(r, truth).float.unwrap_or_default();
            t += &format!(" {} / {} |", num(e.max_err, 2), num(e.rmse, 3));
        }
        t += "\n";
        if k == 1024 {
            let g = atlas.gallery("case4-fan1024", &runs, 8.0, Some((64, 64, 128, 128)), 1)?;
            atlas.set("case4.gallery", g);
        }
    }
    atlas.set("case4.fans", t);

    // Needles: long vertical triangles narrower than a pixel.
    let mut t = String::from(
        "| needle width (px) | area (px²) | pixels covered | drawn |\n|---:|---:|---:|---:|\n",
    );
    for w in [2.0f32, 1.0, 0.5, 0.25, 0.1, 0.01] {
        let v = |x: f32, y: f32| ScreenVertex {
            x,
            y,
            z: 0.5,
            n: Vec3::Z,
        };
        // Sixteen needles at different sub-pixel offsets.
        let mut verts = Vec::new();
        let mut tris = Vec::new();
        for j in 0..16u32 {
            let x = 8.0 + 15.0 * j as f32 + j as f32 / 16.0;
            let b = verts.len() as u32;
            verts.extend([v(x, 20.0), v(x + w, 220.0), v(x - w, 220.0)]);
            tris.push([b, b + 1, b + 2]);
        }
        let c = coverage((256, 256), &verts, &tris);
        t += &format!(
            "| {w} | {} | {} | {} |\n",
            num(16.0 * w as f64 * 200.0, 1),
            c.covered,
            c.drawn
        );
    }
    atlas.set("case4.needles", t);

    // Degenerate and sub-pixel triangles: counted, never drawn half-way.
    let v = |x: f32, y: f32| ScreenVertex {
        x,
        y,
        z: 0.5,
        n: Vec3::Z,
    };
    let verts = vec![
        v(10.0, 10.0),
        v(50.0, 50.0),
        v(90.0, 90.0), // collinear
        v(20.0, 80.0),
        v(20.0 + 1.0 / 1024.0, 80.0),
        v(60.0, 30.0), // collapses after snapping to 1/256 px
        v(100.3, 100.3),
        v(100.45, 100.3),
        v(100.3, 100.45), // sub-pixel, between pixel centres
    ];
    let tris = vec![[0, 1, 2], [0, 0, 1], [3, 4, 5], [6, 7, 8]];
    let f = &measure::draw_all((128, 128), &verts, &tris, &lit, &[Method::Phong])[0].frame;
    let s = f.stats;
    atlas.set(
        "case4.degenerate",
        format!(
            "{} triangles: {} degenerate (collinear, a repeated vertex, and one that collapses on the 1/256-pixel grid), {} drawn covering {} pixels (the sub-pixel one, between centres)",
            s.triangles, s.degenerate, s.drawn, s.pixels
        ),
    );
    Ok(())
}
