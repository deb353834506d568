//! The tests that pin each case of `docs/stability.md`, at small sizes:
//! finite output everywhere, the error where theory bounds it (with the
//! bound derived beside the case), and documented failures held to their
//! figures. Names start with the case's number on the page.

use glam::Vec3;
use segshade::{Backend, Figure, Method, Scene};
use segshade_atlas::cases::{
    clipping, creases, flicker, grazing, highlight, mach, normals, opposite, sizes, slivers,
};
use segshade_atlas::measure::{self, METHODS, Run, SEGMENTS};
use segshade_testkit::in_unit_range;

/// Every run's frame: intensities finite and in `[0, 1]`, the same coverage as exact.
fn assert_sane(runs: &[Run]) {
    let truth = measure::truth(runs);
    for r in runs {
        let v = r.frame.intensity.as_ref().expect("captured");
        for (i, c) in v.iter().enumerate() {
            assert!(
                in_unit_range(*c),
                "{}: pixel {i} has intensity {c}",
                r.label()
            );
        }
        measure::score(r, truth);
    }
}

// ---- 1. Highlight narrower than a segment ----

#[test]
fn case1_peak_loss_matches_the_closed_form() {
    for n in [32.0f32, 512.0, 1024.0] {
        for l in SEGMENTS {
            let m =
                highlight::measured_loss(Method::Hybrid(l), Backend::Scalar, n, l, highlight::R);
            let p = highlight::predicted_loss(n, l, highlight::R);
            let tol = highlight::loss_tolerance(n, l, highlight::R);
            assert!(
                (m - p).abs() <= tol,
                "n_s {n}, L {l}: measured {m}, predicted {p}, tolerance {tol}"
            );
        }
        // Phong lights the peak itself.
        let m = highlight::measured_loss(Method::Phong, Backend::Scalar, n, 8, highlight::R);
        assert!(
            m.abs() <= measure::f32_tolerance(n, 0.5),
            "phong at n_s {n}: {m}"
        );
    }
}

/// The hardware estimate of the reciprocal square root is amplified `n_s`
/// times at the peak; every variant of every other backend stays within the
/// SIMD twin tests' derived tolerance of the scalar loss, and the refined
/// ones (Newton, exact) within 0.05 level.
#[test]
fn case1_backend_variants_stay_within_the_twin_tolerance() {
    use segshade::{Rsqrt, SimdOptions};
    let lit = highlight::lighting(1024.0);
    for b in Backend::ALL.into_iter().filter(|b| *b != Backend::Scalar) {
        for rsqrt in [Rsqrt::Estimate, Rsqrt::Newton, Rsqrt::Sqrt] {
            let v = SimdOptions {
                rsqrt,
                ..SimdOptions::default()
            };
            for l in SEGMENTS {
                let m = Method::Hybrid(l);
                let scalar = highlight::measured_loss(m, Backend::Scalar, 1024.0, l, highlight::R);
                let got = highlight::measured_loss_variant(m, b, &v, 1024.0, l, highlight::R);
                let tol = segshade_harness::backend_tolerance(m, b, &v, &lit).expect("compared");
                assert!(
                    (got - scalar).abs() <= tol,
                    "{m} on {b} ({v}): {got} vs scalar {scalar}, tolerance {tol}"
                );
                if rsqrt != Rsqrt::Estimate {
                    assert!(
                        (got - scalar).abs() <= 0.05,
                        "{m} on {b} ({v}): {got} vs scalar {scalar}"
                    );
                }
            }
        }
    }
}

/// Gouraud's pixels are convex combinations of its vertices' intensities,
/// so it can never be brighter than its brightest visible vertex; on the
/// 48-triangle sphere at n_s = 1024 every vertex misses the lobe, and that
/// bound is over 100 levels below exact's peak.
#[test]
fn case1_gouraud_cannot_exceed_its_brightest_vertex() {
    let scene = highlight::sphere(50, 64, 1024.0);
    let runs = measure::render_all(&scene, &[Method::Exact, Method::Gouraud]);
    assert_sane(&runs);
    let lit = scene.lighting;
    let brightest = scene
        .mesh
        .normals
        .iter()
        .map(|n| {
            lit.shade(segshade_scene::normalize_or_zero(scene.model * *n))
                .z
        })
        .fold(0.0f32, f32::max);
    let peak = |r: &Run| {
        r.frame
            .intensity
            .as_ref()
            .unwrap()
            .iter()
            .map(|c| c.z)
            .fold(0.0f32, f32::max)
    };
    let (exact, gouraud) = (peak(&runs[0]), peak(&runs[1]));
    assert!(
        gouraud <= brightest + 4.0 * f32::EPSILON,
        "{gouraud} > {brightest}"
    );
    assert!(
        (exact - brightest) * 255.0 > 100.0,
        "exact {exact}, brightest vertex {brightest}"
    );
}

// ---- 2. Opposite normals ----

#[test]
fn case2_opposite_normals_err_only_in_the_segment_before_the_flip() {
    let lit = highlight::lighting(32.0);
    let a = lit.h();
    let s = opposite::span(&lit, a, -a);
    for (m, b) in measure::pairs(&METHODS) {
        for c in measure::shade_span(m, b, &lit, &s) {
            assert!(in_unit_range(c), "{m} on {b}: {c}");
        }
    }
    let shade = |n: Vec3| lit.shade_f64(n.as_dvec3());
    let step = (shade(a) - shade(-a)).abs().max_element() * 255.0;
    let tol = measure::f32_tolerance(32.0, 0.5);
    for l in SEGMENTS {
        let e = opposite::span_errors(Method::Hybrid(l), Backend::Scalar, &s, 32.0);
        for (i, e) in e.iter().enumerate() {
            let want = match (i as u32).checked_sub(opposite::C - l) {
                // Pixel k of the segment ending at the zero normal: k/L of the step.
                Some(k) if k < l => step * k as f64 / l as f64,
                _ => 0.0,
            };
            assert!(
                (e - want).abs() <= 2.0 * tol,
                "L {l}, pixel {i}: error {e}, predicted {want}"
            );
        }
    }
}

/// The paper's closed form divides by zero at the midpoint of exactly
/// opposite normals, and in `f32` goes wrong well before: the unit vectors'
/// own rounding (about 1e-7) swamps `1 + N1·N2` once ε < ~5e-4.
#[test]
fn case2_closed_form_breaks_where_direct_normalisation_does_not() {
    let lit = highlight::lighting(32.0);
    let (a, p) = (lit.h(), highlight::tangent(&lit));
    let (x1, x2, i) = (0.0, (2 * opposite::C) as f32, opposite::C as f32);
    assert!(opposite::closed_form_unit(a, -a, x1, x2, i).is_nan());
    let n_mid = opposite::span(&lit, a, -a).normal_at(opposite::C as usize);
    assert_eq!(
        segshade_scene::normalize_or_zero(n_mid),
        Vec3::ZERO,
        "zero normal → ambient"
    );
    let b = opposite::near_opposite(a, p, 1e-3);
    let closed = opposite::closed_form_unit(a, b, x1, x2, i).length();
    assert!((closed - 1.0).abs() > 0.1, "closed form length {closed}");
    let direct = segshade_scene::normalize_or_zero(a * (x2 - i) + b * (i - x1)).length();
    assert!((direct - 1.0).abs() < 1e-6, "direct length {direct}");
}

// ---- 3. Grazing light ----

#[test]
fn case3_terminator_error_is_first_order_in_the_segment_length() {
    let tol = measure::f32_tolerance(32.0, 0.5);
    for l in SEGMENTS {
        let (at, max) = grazing::kink_error(Method::Hybrid(l), Backend::Scalar, l, grazing::R);
        let want = grazing::predicted_kink_error(l, grazing::R);
        assert!(
            (at - want).abs() <= 2.0 * tol,
            "L {l}: at the kink {at}, predicted {want}"
        );
        assert!(
            max <= at + 2.0 * tol,
            "L {l}: the kink is the worst pixel ({max} > {at})"
        );
    }
    let runs = measure::render_all(&grazing::grazing_sphere(64), &METHODS);
    assert_sane(&runs);
}

// ---- 4. Slivers, needles, degenerate triangles ----

#[test]
fn case4_sliver_fans_are_watertight_with_normals_in_the_hull() {
    for k in [64u32, 1024, 4096] {
        let (verts, tris) = slivers::fan(k, 32.0, 32.0, 30.0);
        let c = slivers::coverage((64, 64), &verts, &tris);
        let runs = measure::draw_all(
            (64, 64),
            &verts,
            &tris,
            &highlight::lighting(32.0),
            &METHODS,
        );
        assert_sane(&runs);
        let truth = measure::truth(&runs);
        let (inside, holes) = slivers::holes(&verts[1..], 64, |i| truth.covered(i));
        assert!(inside > 2500, "{inside}");
        assert_eq!(holes, 0, "fan of {k}: holes");
        assert_eq!(c.pixels, c.covered, "fan of {k}: overdraw");
        assert!(
            c.max_normal <= 1.0 + slivers::NORMAL_TOL,
            "fan of {k}: |N| = {}",
            c.max_normal
        );
    }
    // Random slivers, each with unit normals at its vertices.
    let mut x = 0x2545_f491_4f6c_dd1du64;
    let mut rnd = || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 40) as f32 / (1u64 << 24) as f32
    };
    let mut verts = Vec::new();
    let mut tris = Vec::new();
    for t in 0..300u32 {
        let (ax, ay) = (rnd() * 64.0, rnd() * 64.0);
        let (dx, dy) = (rnd() * 64.0 - 32.0, rnd() * 64.0 - 32.0);
        let thin = 10f32.powf(-1.0 - 3.0 * rnd());
        for (px, py) in [
            (ax, ay),
            (ax + dx, ay + dy),
            (ax + dx * 0.5 - dy * thin, ay + dy * 0.5 + dx * thin),
        ] {
            let n = Vec3::new(rnd() - 0.5, rnd() - 0.5, rnd() + 0.2).normalize();
            verts.push(segshade::seam::ScreenVertex {
                x: px,
                y: py,
                z: 0.5,
                n,
            });
        }
        tris.push([3 * t, 3 * t + 1, 3 * t + 2]);
    }
    let c = slivers::coverage((64, 64), &verts, &tris);
    assert!(
        c.max_normal <= 1.0 + slivers::NORMAL_TOL,
        "random slivers: |N| = {}",
        c.max_normal
    );
    assert_sane(&measure::draw_all(
        (64, 64),
        &verts,
        &tris,
        &highlight::lighting(32.0),
        &METHODS,
    ));
}

#[test]
fn case4_degenerate_triangles_are_counted_not_drawn() {
    let v = |x: f32, y: f32| segshade::seam::ScreenVertex {
        x,
        y,
        z: 0.5,
        n: Vec3::Z,
    };
    let verts = [
        v(1.0, 1.0),
        v(5.0, 5.0),
        v(9.0, 9.0),
        v(2.0, 8.0),
        v(2.0 + 1.0 / 1024.0, 8.0),
        v(6.0, 3.0),
    ];
    let runs = measure::draw_all(
        (16, 16),
        &verts,
        &[[0, 1, 2], [0, 0, 1], [3, 4, 5]],
        &highlight::lighting(32.0),
        &METHODS,
    );
    assert_sane(&runs);
    let s = runs[0].frame.stats;
    assert_eq!((s.degenerate, s.drawn, s.pixels), (3, 0, 0));
}

// ---- 5. Creases ----

/// On the robot's box edges and the teapot's joins, hybrid's error is the
/// interpolation error of exact's own samples and nothing more: within
/// `(b − a)²/8 · max|Δ²I|` (the discrete maximum principle) plus the
/// endpoints' `f32` rounding.
#[test]
fn case5_crease_errors_are_interpolation_error_only() {
    for f in [Figure::Robot, Figure::Teapot] {
        let scene = creases::figure(f, 1000, 128);
        let runs = measure::render_all(&scene, &METHODS);
        assert_sane(&runs);
        for l in [4u32, 16] {
            let (n, share, _) = creases::estimate_check(&scene, l, &runs);
            assert!(n > 100, "{f:?}: {n} segments");
            assert_eq!(
                share, 1.0,
                "{f:?}, hybrid:{l}: a segment exceeds the estimate"
            );
        }
    }
}

// ---- 6. Tiny and huge images ----

#[test]
fn case6_tiny_and_odd_sizes_render_finite() {
    for (w, h) in [(1u32, 1u32), (2, 2), (3, 5), (1, 64), (64, 1), (16, 16)] {
        for f in Figure::ALL {
            let mut scene = Scene::new(&f.mesh(200), w, 32.0).unwrap();
            scene.height = h;
            assert_sane(&measure::render_all(&scene, &METHODS));
        }
    }
}

/// Every error term of hybrid shrinks per pixel as the image grows — the
/// smooth part like `size⁻²`, the clamps' kinks like `size^−1.5` in RMSE,
/// the limb (where the surface turns away) more slowly — so its RMSE falls
/// at every doubling, at every `L`.
#[test]
fn case6_error_falls_with_image_size() {
    let sizes = [256u32, 512, 1024];
    let methods = [Method::Exact, Method::Hybrid(4), Method::Hybrid(16)];
    let rmse: Vec<Vec<f64>> = sizes
        .iter()
        .map(|&size| {
            let runs = measure::render_all(&highlight::sphere(1000, size, 32.0), &methods);
            runs[1..]
                .iter()
                .map(|r| measure::score(r, &runs[0].frame).float.unwrap().rmse)
                .collect()
        })
        .collect();
    for k in 0..2 {
        assert!(
            rmse[0][k] > rmse[1][k] && rmse[1][k] > rmse[2][k],
            "{}: RMSE at 256, 512, 1024: {:?}",
            methods[k + 1],
            rmse.iter().map(|r| r[k]).collect::<Vec<_>>()
        );
    }
}

#[test]
fn case6_huge_triangles_draw_until_the_guard_band() {
    assert_eq!(sizes::huge_triangle(1e5), (4096, 0));
    assert_eq!(sizes::huge_triangle(5.2e5), (4096, 0));
    assert_eq!(
        sizes::huge_triangle(5.3e5),
        (0, 1),
        "beyond 2^19 px the triangle is skipped whole"
    );
    let mut close = highlight::sphere(50, 64, 32.0);
    close.camera.eye = Vec3::new(0.0, 0.0, 1.25);
    let runs = measure::render_all(&close, &METHODS);
    assert_sane(&runs);
    assert_eq!(measure::truth(&runs).stats.pixels, 64 * 64);
}

// ---- 7. Temporal flicker ----

#[test]
fn case7_phong_does_not_flicker_and_hybrid_flicker_grows_with_l() {
    let scene = Scene::new(&Figure::Teapot.mesh(1000), 96, 32.0).unwrap();
    let motion = flicker::measure(&scene, 1f32.to_radians(), 12);
    let get = |m: Method| {
        motion
            .iter()
            .find(|x| x.method == m && x.backend == Backend::Scalar)
            .unwrap()
    };
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let p = get(Method::Phong);
    assert!(
        p.flicker.iter().all(|f| *f < 0.01),
        "phong flickers: {:?}",
        p.flicker
    );
    let f: Vec<f64> = SEGMENTS
        .iter()
        .map(|&l| mean(&get(Method::Hybrid(l)).flicker))
        .collect();
    assert!(
        f.windows(2).all(|w| w[0] < w[1]),
        "hybrid flicker by L = 2, 4, 8, 16: {f:?}"
    );
    for m in &motion {
        // The triangle inequality on RMS values, per frame pair.
        for t in 0..m.flicker.len() {
            assert!(
                m.flicker[t] <= m.error[t] + m.error[t + 1] + 1e-9,
                "{}: frame {t}",
                m.method
            );
        }
    }
}

// ---- 8. Mach bands ----

/// Inside a segment hybrid is linear (its second differences are rounding
/// only); at a segment border its slope jumps by the difference of the two
/// chords, `(I(x+L) − 2I(x) + I(x−L))/L` of exact's values, up to the
/// endpoints' `f32` rounding (4 of them, divided by `L`).
#[test]
fn case8_hybrid_slope_jumps_sit_on_segment_borders() {
    let lit = highlight::lighting(32.0);
    let tol = measure::f32_tolerance(32.0, 0.5);
    for l in SEGMENTS {
        let w = 10 * l + 1;
        let s = highlight::peak_span(&lit, w, highlight::peak(l), highlight::R);
        let h = measure::shade_span(Method::Hybrid(l), Backend::Scalar, &lit, &s);
        let e = measure::shade_span(Method::Exact, Backend::Scalar, &lit, &s);
        let ch = |v: &[Vec3], x: usize| v[x].y as f64 * 255.0;
        for x in 1..w as usize - 1 {
            let d2 = ch(&h, x + 1) - 2.0 * ch(&h, x) + ch(&h, x - 1);
            if x % l as usize != 0 {
                assert!(
                    d2.abs() <= 1e-3,
                    "L {l}, pixel {x} inside a segment: Δ² = {d2}"
                );
            } else if x >= l as usize && x + (l as usize) < w as usize {
                let (a, b, c) = (ch(&e, x - l as usize), ch(&e, x), ch(&e, x + l as usize));
                let want = (c - 2.0 * b + a) / l as f64;
                assert!(
                    (d2 - want).abs() <= 4.0 * tol / l as f64 + 1e-3,
                    "L {l}, border {x}: {d2} vs {want}"
                );
            }
        }
    }
    let scene = highlight::sphere(1000, 96, 32.0);
    let runs = measure::render_all(&scene, &METHODS);
    let j = mach::jumps(&scene, &runs);
    for (r, j) in runs.iter().zip(&j) {
        if let Method::Hybrid(_) = r.method {
            assert!(
                j.interior < 1e-3,
                "{}: interior Δ² {}",
                r.label(),
                j.interior
            );
        }
    }
}

// ---- 9. Near plane ----

#[test]
fn case9_near_plane_skips_are_counted() {
    let eye = Vec3::new(0.42, 0.25, 0.16);
    let (scene, n, skipped, _) = clipping::close_robot(eye, 0.1, 64);
    let (_, _, fewer, _) = clipping::close_robot(eye, 0.01, 64);
    assert!(
        skipped > fewer && fewer > 0,
        "{skipped} then {fewer} of {n}"
    );
    let runs = measure::render_all(&scene, &METHODS);
    assert_sane(&runs);
    assert_eq!(measure::truth(&runs).stats.near, skipped);
}

// ---- 10. Normal lengths ----

#[test]
fn case10_normal_length_rules() {
    let rows = normals::sweep(32);
    let at = |s: f32| &rows.iter().find(|r| r.0 == s).unwrap().1;
    let unit = at(1.0);
    // Normals are rescaled by a power of two per triangle before squaring:
    // every finite length lights as the unit normal does, to within a level
    // of rounding (the scale by s itself is inexact), in every method.
    for &s in &normals::SCALES {
        for (a, b) in at(s).iter().zip(unit) {
            assert!(
                a.2.abs_diff(b.2) <= 1,
                "scale {s}, {}: {} vs {}",
                a.0,
                a.2,
                b.2
            );
        }
    }
}
