//! Case 10: the length of the normals.
//!
//! Every method normalises the interpolated normal, so scaling all vertex
//! normals by `s` should change nothing. Two rules make it matter (both
//! finite, both by design — see `segshade_scene::MIN_NORMAL_LEN2`):
//!
//! - a normal with `|N|² < 10⁻²⁴` is the zero vector (ambient light), for
//!   every method including exact: vertex normals below about `10⁻¹²` in
//!   length shade ambient everywhere;
//! - in `f32`, `|N|²` overflows to infinity once `|N|` exceeds about
//!   `1.8·10¹⁹`, and a non-finite `|N|²` is also treated as zero: the `f32`
//!   methods (and Gouraud's vertex lighting) go ambient while exact, in
//!   `f64`, still shades — an error of the full intensity.
//!
//! Such normals come only from files (`vn` lines are used as they are).

use segshade::{Backend, Method};

use crate::Atlas;
use crate::cases::highlight::sphere;
use crate::measure::{self, METHODS};

/// The scales of the sweep.
pub const SCALES: [f32; 7] = [1e-13, 1e-11, 1.0, 1e6, 1e19, 2e19, 1e30];

/// Each method's largest 8-bit error at one scale.
pub type Errors = Vec<(Method, Backend, u32)>;

/// For each scale, each method's largest 8-bit error against exact with
/// unit normals (same coverage), on the sphere at `size`².
pub fn sweep(size: u32) -> Vec<(f32, Errors)> {
    let base = sphere(1000, size, 32.0);
    let truth = segshade::render(&base, Method::Exact, Backend::Scalar, 1).unwrap();
    SCALES
        .iter()
        .map(|&s| {
            let mut scene = base.clone();
            for n in &mut scene.mesh.normals {
                *n *= s;
            }
            let rows = measure::pairs(&METHODS)
                .into_iter()
                .map(|(m, b)| {
                    let f = segshade::render(&scene, m, b, 1).unwrap();
                    let e = segshade::metrics::compare(&f, &truth).expect("same size");
                    (m, b, e.max_err)
                })
                .collect();
            (s, rows)
        })
        .collect()
}

/// Writes case 10's numbers.
pub fn generate(atlas: &mut Atlas) -> Result<(), String> {
    let rows = sweep(128);
    let mut t = String::from("| normal length s |");
    for (m, b, _) in &rows[0].1 {
        t += &format!(
            " {m}{} |",
            if *b == Backend::Scalar {
                String::new()
            } else {
                format!("/{b}")
            }
        );
    }
    t += "\n|---:|";
    t += &"---:|".repeat(rows[0].1.len());
    t += "\n";
    for (s, r) in &rows {
        t += &format!("| {s:.0e} |");
        for (_, _, e) in r {
            t += &format!(" {e} |");
        }
        t += "\n";
    }
    atlas.set("case10.table", t);
    Ok(())
}
