//! The invariants every frame and every shaded span must satisfy, whatever
//! the input (docs/design.md §3–§4). Each check panics with a message naming the
//! method, backend and what broke, so that a fuzzer reports it as a crash
//! and a replayed corpus file fails its test.

use glam::Vec3;
use segshade::seam::{BACKGROUND, quantize};
use segshade::{Backend, Frame, Method};

/// One rendered frame with what produced it.
pub struct Rendered {
    /// The method.
    pub method: Method,
    /// The backend.
    pub backend: Backend,
    /// The frame, rendered with intensity capture.
    pub frame: Frame,
}

pub use segshade_testkit::in_unit_range;

/// The quantised levels of an intensity, to compare with a colour.
fn levels(c: Vec3) -> [u8; 3] {
    [quantize(c.x), quantize(c.y), quantize(c.z)]
}

/// Whether two 8-bit colours differ by at most `tol` levels in every channel.
fn close(a: [u8; 3], b: [u8; 3], tol: u8) -> bool {
    a.iter().zip(&b).all(|(x, y)| x.abs_diff(*y) <= tol)
}

/// Checks one frame rendered with intensity capture: sizes, statistics that
/// add up, opaque colours, the background where nothing was drawn, and
/// finite intensities in `[0, 1]` that quantise to the colour (to within one
/// level: an intensity on a rounding tie may be stored either way).
pub fn frame(r: &Rendered) {
    let f = &r.frame;
    let what = format!("{} on {}", r.method, r.backend);
    let n = f.width as usize * f.height as usize;
    assert_eq!(f.color.len(), n, "{what}: colour buffer size");
    assert_eq!(f.depth.len(), n, "{what}: depth buffer size");
    let intensity = f
        .intensity
        .as_deref()
        .unwrap_or_else(|| panic!("{what}: no intensities captured"));
    assert_eq!(intensity.len(), n, "{what}: intensity buffer size");
    let s = f.stats;
    assert_eq!(
        s.triangles,
        s.drawn + s.culled + s.invalid + s.degenerate + s.offscreen + s.near + s.guard,
        "{what}: triangle counts do not add up: {s:?}"
    );
    for (i, (&color, &v)) in f.color.iter().zip(intensity).enumerate() {
        let c = color.to_le_bytes();
        if !f.covered(i) {
            assert_eq!(
                f.color[i], BACKGROUND,
                "{what}: pixel {i} uncovered but coloured"
            );
            assert_eq!(
                v,
                Vec3::ZERO,
                "{what}: pixel {i} uncovered but has an intensity"
            );
            continue;
        }
        assert!(!f.depth[i].is_nan(), "{what}: pixel {i} has a NaN depth");
        assert_eq!(c[3], 255, "{what}: pixel {i} is not opaque");
        assert!(in_unit_range(v), "{what}: pixel {i} has intensity {v}");
        assert!(
            close([c[0], c[1], c[2]], levels(v), 1),
            "{what}: pixel {i}: colour {c:?} but intensity {v}"
        );
    }
}

/// How far `hybrid:1`'s captured intensity may be from `phong`'s: hybrid
/// works in 8-bit levels (`I·255`) and the capture divides back
/// (`·(1/255)`), three roundings of at most half an ulp each, so at most
/// `1.5·ε·I ≤ 1.5·ε` for `I ≤ 1`; the colours themselves are equal.
pub const HYBRID1_INTENSITY_TOL: f32 = 1.5 * f32::EPSILON;

/// The first index where two intensity buffers differ by more than
/// [`HYBRID1_INTENSITY_TOL`] (or where their lengths differ).
pub fn first_apart(a: &[Vec3], b: &[Vec3]) -> Option<usize> {
    if a.len() != b.len() {
        return Some(a.len().min(b.len()));
    }
    a.iter()
        .zip(b)
        .position(|(x, y)| (*x - *y).abs().max_element() > HYBRID1_INTENSITY_TOL)
}

/// Checks what all methods and backends of one input must share: the same
/// coverage and visibility (bit-identical depth buffers and statistics,
/// since rasterization is shared), and `hybrid:1 == phong` pixel for pixel
/// on the scalar backend (every pixel is a segment end, lit with the same
/// normal; intensities to [`HYBRID1_INTENSITY_TOL`]).
pub fn agree(frames: &[Rendered]) {
    let Some(first) = frames.first() else { return };
    let bits = |f: &Frame| f.depth.iter().map(|d| d.to_bits()).collect::<Vec<_>>();
    let depth = bits(&first.frame);
    for r in frames {
        let what = format!(
            "{} on {} vs {} on {}",
            r.method, r.backend, first.method, first.backend
        );
        assert_eq!(
            r.frame.stats, first.frame.stats,
            "{what}: statistics differ"
        );
        assert!(bits(&r.frame) == depth, "{what}: depth buffers differ");
    }
    let find = |m: Method| {
        frames
            .iter()
            .find(|r| r.method == m && r.backend == Backend::Scalar)
    };
    if let (Some(h), Some(p)) = (find(Method::Hybrid(1)), find(Method::Phong)) {
        assert!(
            h.frame.color == p.frame.color,
            "scalar hybrid:1 and phong colours differ"
        );
        let (a, b) = (h.frame.intensity.as_deref(), p.frame.intensity.as_deref());
        if let Some(i) = first_apart(a.unwrap_or(&[]), b.unwrap_or(&[])) {
            panic!("scalar hybrid:1 and phong intensities differ at pixel {i}");
        }
    }
}

/// Checks that `plain` (rendered without capture) has the colours and depths
/// of `captured`: keeping intensities must not change the frame.
pub fn capture_is_transparent(captured: &Rendered, plain: &Frame) {
    let what = format!("{} on {}", captured.method, captured.backend);
    if let Some(i) = (0..plain.color.len()).find(|&i| plain.color[i] != captured.frame.color[i]) {
        panic!(
            "{what}: capturing intensities changed pixel {i}: {:?} vs {:?} (intensity {})",
            plain.color[i].to_le_bytes(),
            captured.frame.color[i].to_le_bytes(),
            captured
                .frame
                .intensity
                .as_ref()
                .map_or(Vec3::NAN, |v| v[i])
        );
    }
    assert!(
        plain.depth.iter().map(|d| d.to_bits()).eq(captured
            .frame
            .depth
            .iter()
            .map(|d| d.to_bits())),
        "{what}: capturing intensities changed the depth buffer"
    );
}
