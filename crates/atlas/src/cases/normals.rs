//! Case 10: the length of the normals.
//!
//! Every method normalises the interpolated normal, so scaling all vertex
//! normals by `s` should change nothing. Two rules used to make it matter:
//! a normal with `|N|² < 10⁻²⁴` is the zero vector (ambient light), and in
//! `f32` `|N|²` overflows once `|N|` exceeds about `1.8·10¹⁹`. The
//! rasterizer now rescales each triangle's vertex normals by one power of
//! two (exact) when their largest component is outside `[2⁻²⁰, 2²⁰]`, and
//! Gouraud's vertex lighting rescales each vertex normal the same way
//! (`segshade_scene::rescale_normal`), so every finite non-zero length lights
//! as the unit normal; ordinary normals get the factor 1, bit for bit.
//!
//! Such normals come only from files (`vn` lines are used as they are).

use segshade::{Backend, Method};

use crate::Atlas;
use crate::cases::highlight::sphere;
use crate::measure::{self, METHODS};

/// The scales of the sweep.
pub const SCALES: [f32; 9] = [1e-30, 1e-13, 1e-11, 1.0, 1e6, 1e19, 2e19, 1e30, 1e38];

/// Each method's largest 8-bit error at one scale.
pub type Errors = Vec<(Method, Backend, u32)>;

/// For each scale, each method's largest 8-bit error against exact with
/// unit normals (same coverage), on the sphere at `size`².
pub fn sweep(size: u32) -> Vec<(f32, Errors)> {
    let base = sphere(1000, size, 32.0);
    let truth = segshade::render(
        &base,
        Method::Exact,
        Backend::Scalar,
        &segshade::RenderOptions::default(),
    )
    .unwrap();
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
                    let f = segshade::render(&scene, m, b, &segshade::RenderOptions::default())
                        .unwrap();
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
        t += &format!(" {} |", crate::label(*m, *b));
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
