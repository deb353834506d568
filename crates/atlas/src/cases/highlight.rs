//! Case 1: a highlight narrower than a segment, and Gouraud on coarse meshes.
//!
//! Along a span whose normal turns through the halfway vector `H`,
//! `N(x) = H + t(x)·T` with `T ⟂ H` a unit vector and `t = (x − p)/r`
//! (`p` the peak pixel, `r` pixels per radian: a sphere of radius `r`).
//! Then `u·H = q(t) = (1 + t²)^(−1/2)` and `u·L = (H·L + t·T·L)·q(t)`, so
//! the specular lobe is `ks·q^n` — about `ks·exp(−n·t²/2)`, a half-maximum
//! width of `2r·√(2^(2/n) − 1)` pixels (9.4 px at `r = 128`, `n = 1024`).
//!
//! With the peak in the middle of a segment of `h = L` pixels, `hybrid(L)`
//! lights the segment's ends at `t = ±h/(2r)` and puts their mean at the
//! peak, so in a channel the clamp does not touch it loses exactly
//! `kd·C·(H·L)·(1 − q_h) + ks·(1 − q_h^n)`, `q_h = q(h/(2r))`: the
//! closed form [`predicted_loss`] that [`measured_loss`] is held to.

use glam::Vec3;
use segshade::seam::Span;
use segshade::{Backend, Figure, Lighting, Material, Method, Rsqrt, Scene, SimdOptions};

use crate::measure::{self, METHODS, SEGMENTS};
use crate::{Atlas, num};

/// Pixels per radian of the one-dimensional experiment: the radius of the
/// default sphere in a 256² image is about 124 pixels.
pub const R: f32 = 128.0;

/// The shininess values of the sweep.
pub const SHININESS: [f32; 4] = [32.0, 128.0, 512.0, 1024.0];

/// The unit vector `T ⟂ H` in the plane of `H` and `+x`.
pub fn tangent(lighting: &Lighting) -> Vec3 {
    let h = lighting.h();
    (Vec3::X - h * h.x).normalize()
}

/// The peak pixel for segment length `l`: the middle of the fifth segment
/// (for odd `l`, half a pixel short of it).
pub fn peak(l: u32) -> u32 {
    4 * l + l / 2
}

/// The span through the highlight with its peak at pixel `p`, `r` pixels
/// per radian, `width` pixels long.
pub fn peak_span(lighting: &Lighting, width: u32, p: u32, r: f32) -> Span {
    let t = tangent(lighting);
    measure::span_from(lighting, width, lighting.h() - t * (p as f32 / r), t / r)
}

/// The lighting of the experiment at shininess `n`.
pub fn lighting(n: f32) -> Lighting {
    Lighting::new(Vec3::ONE, Material::with_shininess(n)).expect("a valid lighting")
}

/// The blue channel's loss at the peak, in 8-bit levels: `exact − method`
/// for `method` on `backend`, with the peak placed in the middle of a
/// segment of `l` pixels. (Blue, because red saturates at the peak.)
pub fn measured_loss(method: Method, backend: Backend, n: f32, l: u32, r: f32) -> f64 {
    measured_loss_variant(method, backend, &SimdOptions::default(), n, l, r)
}

/// [`measured_loss`] with the SIMD variant given.
pub fn measured_loss_variant(
    method: Method,
    backend: Backend,
    variant: &SimdOptions,
    n: f32,
    l: u32,
    r: f32,
) -> f64 {
    let lit = lighting(n);
    let p = peak(l);
    let span = peak_span(&lit, 10 * l + 1, p, r);
    let exact = measure::shade_span(Method::Exact, Backend::Scalar, &lit, &span);
    let got = measure::shade_span_variant(method, backend, variant, &lit, &span);
    (exact[p as usize].z as f64 - got[p as usize].z as f64) * 255.0
}

/// The closed-form loss of `hybrid(l)` at a peak in the middle of a segment
/// (module docs), blue channel, in levels.
pub fn predicted_loss(n: f32, l: u32, r: f32) -> f64 {
    let lit = lighting(n);
    let m = lit.material();
    let th = l as f64 / (2.0 * r as f64);
    let q = 1.0 / (1.0 + th * th).sqrt();
    let hl = lit.h().as_dvec3().dot(lit.l().as_dvec3());
    let kd_b = (m.kd * m.color.z) as f64;
    255.0 * (kd_b * hl * (1.0 - q) + m.ks as f64 * (1.0 - q.powf(n as f64)))
}

/// How far [`measured_loss`] may be from [`predicted_loss`], in levels: the
/// segment ends' `f32` lighting ([`measure::f32_tolerance`]), plus the
/// effect of their normals' rounding — `N = n + dn·i` is off by at most
/// about `7ε` (four roundings of terms up to `1 + 2p/r ≤ 3.5`), which moves
/// `u·H` by `7ε·t_h` and `ks·q^n` by `ks·n·7ε·t_h` — plus the lerp's own
/// few roundings of values up to 255 levels (4ε each side).
pub fn loss_tolerance(n: f32, l: u32, r: f32) -> f64 {
    let lit = lighting(n);
    let th = l as f64 / (2.0 * r as f64);
    let eps = f32::EPSILON as f64;
    2.0 * measure::f32_tolerance(n, lit.material().ks)
        + 255.0 * (lit.material().ks as f64 * n as f64 * 7.0 * th + 8.0) * eps
}

/// The highlight's full width at half maximum, in pixels, at `r` pixels per radian.
pub fn fwhm(n: f32, r: f32) -> f64 {
    2.0 * r as f64 * (2f64.powf(2.0 / n as f64) - 1.0).sqrt()
}

/// The largest blue level of a frame (the highlight's peak).
pub fn max_blue(frame: &segshade::Frame) -> u8 {
    frame
        .color
        .iter()
        .enumerate()
        .filter(|(i, _)| frame.covered(*i))
        .map(|(_, c)| c.to_le_bytes()[2])
        .max()
        .unwrap_or(0)
}

/// The sphere of about `n` triangles at `size`² and shininess `s`.
pub fn sphere(n: usize, size: u32, s: f32) -> Scene {
    Scene::new(&Figure::Sphere.mesh(n), size, s).expect("the sphere is a valid mesh")
}

/// Writes case 1's figures and numbers.
pub fn generate(atlas: &mut Atlas) -> Result<(), String> {
    // The peak-loss table, measured and predicted.
    let mut t = String::from("| n_s | FWHM (px) |");
    for l in SEGMENTS {
        t += &format!(" hybrid:{l} measured | predicted |");
    }
    t += " phong |\n|---:|---:|";
    t += &"---:|---:|".repeat(SEGMENTS.len());
    t += "---:|\n";
    let ks_levels = 255.0 * lighting(32.0).material().ks as f64;
    for n in SHININESS {
        t += &format!("| {n} | {} |", num(fwhm(n, R), 1));
        for l in SEGMENTS {
            let m = measured_loss(Method::Hybrid(l), Backend::Scalar, n, l, R);
            let p = predicted_loss(n, l, R);
            t += &format!(
                " {} ({:.0}%) | {} |",
                num(m, 2),
                100.0 * m / ks_levels,
                num(p, 2)
            );
        }
        t += &format!(
            " {} |\n",
            num(measured_loss(Method::Phong, Backend::Scalar, n, 8, R), 3)
        );
    }
    atlas.set("case1.loss", t);
    for l in [8u32, 16] {
        let m = measured_loss(Method::Hybrid(l), Backend::Scalar, 1024.0, l, R);
        atlas.set(
            &format!("case1.keep{l}"),
            format!("{:.0}%", 100.0 * (1.0 - m / ks_levels)),
        );
    }
    atlas.set("case1.r", format!("{R}"));

    // The other backends' variants at n_s = 1024: the reciprocal square
    // root's error is amplified n_s times by the power.
    let mut t = String::from("| backend | rsqrt |");
    for l in SEGMENTS {
        t += &format!(" hybrid:{l} |");
    }
    t += "\n|---|---|";
    t += &"---:|".repeat(SEGMENTS.len());
    t += "\n";
    t += "| (closed form) | — |";
    for l in SEGMENTS {
        t += &format!(" {} |", num(predicted_loss(1024.0, l, R), 2));
    }
    t += "\n";
    for b in Backend::ALL
        .into_iter()
        .filter(|b| *b != Backend::Scalar && b.supports(Method::Hybrid(2)))
    {
        for (name, rsqrt) in [
            ("estimate", Rsqrt::Estimate),
            ("newton", Rsqrt::Newton),
            ("sqrt", Rsqrt::Sqrt),
        ] {
            let v = SimdOptions {
                rsqrt,
                ..SimdOptions::default()
            };
            t += &format!("| {b} | {name} |");
            for l in SEGMENTS {
                t += &format!(
                    " {} |",
                    num(
                        measured_loss_variant(Method::Hybrid(l), b, &v, 1024.0, l, R),
                        2
                    )
                );
            }
            t += "\n";
        }
    }
    atlas.set("case1.variants", t);

    // The sphere at n_s = 1024: renders and error maps around the highlight.
    let scene = sphere(1000, 256, 1024.0);
    let runs = measure::render_all(&scene, &METHODS);
    atlas.set("case1.triangles", scene.mesh.triangles.len().to_string());
    atlas.set("case1.errors", measure::error_table(&runs));
    let g = atlas_gallery(atlas, &runs)?;
    atlas.set("case1.gallery", g);
    // Where adaptive's segments shrink: on this sphere and on the teapot.
    let teapot =
        Scene::new(&segshade::Figure::Teapot.mesh(1000), 256, 32.0).map_err(|e| e.to_string())?;
    let mut maps = String::new();
    for (name, s, alt) in [
        (
            "case1-adaptive-lengths.png",
            &scene,
            "adaptive's segment lengths, sphere, n_s = 1024",
        ),
        (
            "case1-adaptive-lengths-teapot.png",
            &teapot,
            "adaptive's segment lengths, teapot, n_s = 32",
        ),
    ] {
        let img = measure::segment_lengths(s, segshade::DEFAULT_BUDGET);
        maps += &format!("{} ", atlas.png(name, &img, alt)?);
    }
    atlas.set("case1.adaptive_lengths", maps.trim_end());

    // Gouraud on coarse meshes.
    let mut c = String::from(
        "| triangles | n_s | exact peak (blue) | gouraud peak | hybrid:8 peak | gouraud max / RMSE (float) | hybrid:8 max / RMSE | hybrid:16 max / RMSE |\n|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for n in [50usize, 200, 1000, 5000] {
        for s in [32.0f32, 1024.0] {
            let scene = sphere(n, 256, s);
            let methods = [
                Method::Exact,
                Method::Gouraud,
                Method::Hybrid(8),
                Method::Hybrid(16),
            ];
            let runs = measure::render_all(&scene, &methods);
            let truth = measure::truth(&runs);
            let pick = |m: Method| {
                runs.iter()
                    .find(|r| r.method == m && r.backend == Backend::Scalar)
                    .unwrap()
            };
            let fe = |m: Method| {
                let e = measure::score(pick(m), truth).float.unwrap_or_default();
                format!("{} / {}", num(e.max_err, 1), num(e.rmse, 2))
            };
            c += &format!(
                "| {} | {s} | {} | {} | {} | {} | {} | {} |\n",
                scene.mesh.triangles.len(),
                max_blue(truth),
                max_blue(&pick(Method::Gouraud).frame),
                max_blue(&pick(Method::Hybrid(8)).frame),
                fe(Method::Gouraud),
                fe(Method::Hybrid(8)),
                fe(Method::Hybrid(16)),
            );
        }
    }
    atlas.set("case1.coarse", c);
    let coarse = sphere(200, 256, 1024.0);
    let runs = measure::render_all(
        &coarse,
        &[Method::Exact, Method::Gouraud, Method::Hybrid(8)],
    );
    let g = atlas.gallery("case1-coarse200", &runs, 64.0, None, 1)?;
    atlas.set("case1.coarse_gallery", g);
    Ok(())
}

fn atlas_gallery(atlas: &mut Atlas, runs: &[measure::Run]) -> Result<String, String> {
    // The highlight sits near (178, 76) of the 256² image: a 96² crop, doubled.
    atlas.gallery("case1", runs, 32.0, Some((130, 28, 96, 96)), 2)
}
