//! Case 5: creases — averaged normals across sharp edges.
//!
//! Vertex normals are the mean of the faces around a vertex (paper, step 2),
//! after welding. At the robot's box edges the two faces meet at 90°, so
//! the edge's vertices get a 45° normal and the normal turns by 45° across
//! the first row of cells of each face; where the teapot's spout and handle
//! meet the body, the parts do not share vertices and the normal jumps.
//! Where the normal turns fast, `I''` is large and segments err:
//! `h²/8·max|I''|` with `|I''|` growing like `n_s·|u'|²` near a highlight.
//!
//! The errors are reported over the whole image and inside crops around
//! the creases (the robot's torso corner and shoulder, the teapot's spout
//! and handle joins). Each fully visible segment of `hybrid(L)` is also
//! checked against the discrete form of the interpolation bound: for any
//! sequence on `a..=b` whose second differences are at most `M`, the chord
//! between its ends is within `(b − a)²/8 · M` of it (the discrete maximum
//! principle), so with `M` = the largest `|Δ²I|` of exact's samples over the
//! segment, `hybrid`'s error can exceed that estimate only if its endpoint
//! values are not Phong's — a check that the creases' large errors are
//! interpolation error and nothing else.

use segshade::{Backend, Figure, Method, Scene};

use crate::measure::{self, METHODS, Run};
use crate::{Atlas, num};

/// Float max and RMSE (levels) of `run` against `truth` over the region
/// `(x, y, w, h)`, and the number of covered pixels in it.
pub fn in_region(
    run: &Run,
    truth: &segshade::Frame,
    region: (u32, u32, u32, u32),
) -> (f64, f64, u64) {
    let (a, b) = (
        run.frame.intensity.as_ref().unwrap(),
        truth.intensity.as_ref().unwrap(),
    );
    let (x0, y0, w, h) = region;
    let (mut max, mut sum2, mut n) = (0.0f64, 0.0f64, 0u64);
    for y in y0..(y0 + h).min(truth.height) {
        for x in x0..(x0 + w).min(truth.width) {
            let i = (y * truth.width + x) as usize;
            if truth.covered(i) {
                let d = (a[i] - b[i]).as_dvec3() * 255.0;
                max = max.max(d.abs().max_element());
                sum2 += d.length_squared();
                n += 1;
            }
        }
    }
    (max, (sum2 / (3 * n.max(1)) as f64).sqrt(), n)
}

/// The figure at `size`², default lighting.
pub fn figure(f: Figure, n: usize, size: u32) -> Scene {
    Scene::new(&f.mesh(n), size, 32.0).expect("figures are valid meshes")
}

/// For hybrid(`l`)'s fully visible segments of 3 pixels or more: how many,
/// the share within the estimate (to twice [`measure::f32_tolerance`], the
/// `f32` endpoints' rounding), and the largest ratio of error to estimate
/// (over segments erring more than 0.5 level).
pub fn estimate_check(scene: &Scene, l: u32, runs: &[Run]) -> (usize, f64, f64) {
    let truth = measure::truth(runs);
    let h = runs
        .iter()
        .find(|r| r.method == Method::Hybrid(l) && r.backend == Backend::Scalar)
        .expect("the hybrid run");
    let segs: Vec<(f64, f64)> = measure::segment_bounds(scene, l, &h.frame, truth)
        .into_iter()
        .filter(|s| s.2 >= 3)
        .map(|s| (s.0, s.1))
        .collect();
    // The endpoints are f32 Phong, each within `f32_tolerance` of exact, so
    // the chord between them is within that of exact's chord.
    let tol = 2.0
        * measure::f32_tolerance(
            scene.lighting.material().shininess,
            scene.lighting.material().ks,
        );
    let within = segs.iter().filter(|(e, b)| *e <= b + tol).count();
    let worst = segs
        .iter()
        .filter(|(e, _)| *e > 0.5)
        .map(|(e, b)| e / b.max(1e-9))
        .fold(0.0, f64::max);
    (segs.len(), within as f64 / segs.len().max(1) as f64, worst)
}

/// Writes case 5's figures and numbers.
pub fn generate(atlas: &mut Atlas) -> Result<(), String> {
    let mut t = String::from(
        "| figure | method | whole image: max / RMSE (float) | crop | max / RMSE in the crop |\n|---|---|---:|---|---:|\n",
    );
    let mut checks = String::from(
        "| figure | method | segments checked | within the estimate | largest error / estimate |\n|---|---|---:|---:|---:|\n",
    );
    let cases = [
        (
            "robot",
            figure(Figure::Robot, 1000, 512),
            vec![(
                "case5-robot",
                "torso corner and shoulder",
                (300u32, 120u32, 128u32, 128u32),
            )],
        ),
        (
            "teapot",
            figure(Figure::Teapot, 1000, 512),
            vec![
                ("case5-spout", "spout join", (330, 230, 128, 128)),
                ("case5-handle", "handle join", (40, 190, 128, 128)),
            ],
        ),
    ];
    for (name, scene, crops) in cases {
        let runs = measure::render_all(&scene, &METHODS);
        let truth = measure::truth(&runs).clone();
        for r in runs.iter().filter(|r| r.method != Method::Exact) {
            let e = measure::score(r, &truth).float.unwrap_or_default();
            for (_, what, region) in &crops {
                let (m, rmse, _) = in_region(r, &truth, *region);
                t += &format!(
                    "| {name} | {} | {} / {} | {what} | {} / {} |\n",
                    r.label(),
                    num(e.max_err, 1),
                    num(e.rmse, 2),
                    num(m, 1),
                    num(rmse, 2)
                );
            }
        }
        for l in [4u32, 8, 16] {
            let (n, share, worst) = estimate_check(&scene, l, &runs);
            checks += &format!(
                "| {name} | hybrid:{l} | {n} | {:.2}% | {} |\n",
                share * 100.0,
                num(worst, 2)
            );
        }
        for (case, _, crop) in crops {
            let g = atlas.gallery(case, &runs, 32.0, Some(crop), 1)?;
            atlas.set(&format!("{}.gallery", case.replace('-', ".")), g);
        }
    }
    atlas.set("case5.errors", t);
    atlas.set("case5.estimate", checks);
    Ok(())
}
