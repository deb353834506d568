//! Case 3: grazing light — `N·L` crosses 0 inside a segment.
//!
//! Take `P ⊥ L` facing the viewer and `N(x) = P + t(x)·L`, `t = (x − p)/r`:
//! then `u·L = t·q(t)`, `q = (1 + t²)^(−1/2)`, which crosses 0 at `x = p`
//! with slope `1/r` per pixel, and the diffuse term `kd·C·max(0, u·L)` has a
//! kink there. (The specular term is below `10⁻¹⁰` on this span: `P·H ≈ 0.46`.)
//!
//! With the kink in the middle of a segment of `h` pixels, the segment's
//! ends are at `t = ±h/(2r)`; the lerp puts `kd·C·t_h·q_h/2` at the kink,
//! where the truth is 0, and `t·q` is concave for `t > 0`, so this is the
//! segment's largest error: `kd·C·h·q_h/(4r)` — first order in `h`, where a
//! smooth intensity gives `h²/8·max|I''|`.

use glam::Vec3;
use segshade::seam::Span;
use segshade::{Backend, Lighting, Material, Method, Scene};

use crate::cases::highlight::{lighting, peak, sphere};
use crate::measure::{self, METHODS, SEGMENTS};
use crate::{Atlas, num};

/// Pixels per radian of the one-dimensional experiment.
pub const R: f32 = 128.0;

/// The unit vector `P ⊥ L` in the plane of `L` and `+z`.
pub fn facing(lighting: &Lighting) -> Vec3 {
    let l = lighting.l();
    (Vec3::Z - l * l.z).normalize()
}

/// The span whose `N·L` crosses 0 at pixel `p`.
pub fn terminator_span(lighting: &Lighting, width: u32, p: u32, r: f32) -> Span {
    let (pf, l) = (facing(lighting), lighting.l());
    measure::span_from(lighting, width, pf - l * (p as f32 / r), l / r)
}

/// The red channel's error of `method` on the terminator span, in levels:
/// at the kink, and the largest over the span. The kink is in the middle of
/// a segment of `l` pixels.
pub fn kink_error(method: Method, backend: Backend, l: u32, r: f32) -> (f64, f64) {
    let lit = lighting(32.0);
    let p = peak(l);
    let s = terminator_span(&lit, 10 * l + 1, p, r);
    let exact = measure::shade_span(Method::Exact, Backend::Scalar, &lit, &s);
    let got = measure::shade_span(method, backend, &lit, &s);
    let e: Vec<f64> = exact
        .iter()
        .zip(&got)
        .map(|(a, b)| ((a.x - b.x).abs() as f64) * 255.0)
        .collect();
    (e[p as usize], e.iter().copied().fold(0.0, f64::max))
}

/// The predicted error at the kink: `kd·C_r·h·q_h/(4r)`, in levels.
pub fn predicted_kink_error(h: u32, r: f32) -> f64 {
    let m = Material::default();
    let th = h as f64 / (2.0 * r as f64);
    let q = 1.0 / (1.0 + th * th).sqrt();
    255.0 * (m.kd * m.color.x) as f64 * th * q / 2.0
}

/// The sphere lit from the side, so that the terminator crosses the disc.
pub fn grazing_sphere(size: u32) -> Scene {
    let mut scene = sphere(1000, size, 32.0);
    scene.lighting =
        Lighting::new(Vec3::new(1.0, 0.25, 0.3), Material::default()).expect("a valid lighting");
    scene
}

/// Writes case 3's figures and numbers.
pub fn generate(atlas: &mut Atlas) -> Result<(), String> {
    let mut t = String::from(
        "| method | error at the kink (red, levels) | largest in the span | predicted kd·C·h·q/(4r) |\n|---|---:|---:|---:|\n",
    );
    for l in SEGMENTS {
        let (at, max) = kink_error(Method::Hybrid(l), Backend::Scalar, l, R);
        t += &format!(
            "| hybrid:{l} | {} | {} | {} |\n",
            num(at, 3),
            num(max, 3),
            num(predicted_kink_error(l, R), 3)
        );
    }
    let (at, max) = kink_error(Method::Phong, Backend::Scalar, 8, R);
    t += &format!("| phong | {} | {} | 0 |\n", num(at, 3), num(max, 3));
    atlas.set("case3.kink", t);

    let scene = grazing_sphere(256);
    let runs = measure::render_all(&scene, &METHODS);
    atlas.set("case3.errors", measure::error_table(&runs));
    let g = atlas.gallery("case3", &runs, 8.0, None, 1)?;
    atlas.set("case3.gallery", g);
    Ok(())
}
