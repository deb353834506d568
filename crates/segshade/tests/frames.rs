//! Whole frames through the facade: the ground truth against the analytic
//! sphere, `hybrid(1) = phong` on every figure, thread-count independence,
//! and the accuracy ordering the paper claims.

use glam::{DVec3, Vec3};
use segshade::metrics::compare;
use segshade::{Backend, Figure, Method, RenderOptions, Scene, render};

/// `method`'s frame of `s` on the scalar backend, default options.
fn scalar(s: &Scene, method: Method) -> segshade::Frame {
    render(s, method, Backend::Scalar, &RenderOptions::default()).unwrap()
}

fn scene(fig: Figure, n: usize, size: u32) -> Scene {
    Scene::new(&fig.mesh(n), size, 32.0).unwrap()
}

#[test]
fn exact_at_the_sphere_centre_matches_the_analytic_sphere() {
    // A fine sphere so that facets are far below a level. The centre pixel's
    // ray from the eye (0, 0, 3) hits the unit sphere near (0, 0, 1); the
    // analytic normal there is the hit point itself.
    let size = 255; // odd: the centre pixel's centre is on the optical axis
    let s = scene(Figure::Sphere, 100_000, size);
    let f = scalar(&s, Method::Exact);
    let i = (size / 2 * size + size / 2) as usize;
    assert!(f.covered(i));
    let lit = &s.lighting;
    let want = segshade::Lighting::shade_f64(lit, DVec3::Z);
    let got = f.color[i].to_le_bytes();
    for c in 0..3 {
        let w = (want[c] * 255.0).round();
        // The interpolated normal of a 100k-triangle sphere is within 2e-4
        // rad of the true one; through the lighting that is < 0.5 level.
        assert!(
            (got[c] as f64 - w).abs() <= 1.0,
            "channel {c}: {} vs {w}",
            got[c]
        );
    }
    // The same value from the f32 Phong formula at the true normal.
    let p = lit.shade(Vec3::Z);
    assert!((p.as_dvec3() - want).abs().max_element() < 1e-5);
}

#[test]
fn hybrid_of_one_equals_phong_on_every_figure() {
    for fig in Figure::ALL {
        let s = scene(fig, 500, 96);
        let a = scalar(&s, Method::Phong);
        let b = scalar(&s, Method::Hybrid(1));
        assert_eq!(a.color, b.color, "{fig}");
    }
}

#[test]
fn frames_are_bit_identical_for_every_thread_count() {
    // Both of the pipeline's ways with several threads: at 160² the
    // triangles are small (over one per 128 pixels) and each band sets up
    // its own; at 400² they are kept set up for the bands.
    for size in [160, 400] {
        bit_identical_for_every_thread_count(&scene(Figure::Teapot, 1000, size));
    }
}

fn bit_identical_for_every_thread_count(s: &Scene) {
    for m in [
        Method::Exact,
        Method::Phong,
        Method::Gouraud,
        Method::Hybrid(8),
        Method::Flat,
    ] {
        let one = render(
            s,
            m,
            Backend::Scalar,
            &RenderOptions {
                threads: 1,
                intensity: true,
            },
        )
        .unwrap();
        for t in [2, 3] {
            let many = render(
                s,
                m,
                Backend::Scalar,
                &RenderOptions {
                    threads: t,
                    intensity: true,
                },
            )
            .unwrap();
            assert_eq!(one, many, "{m} with {t} threads");
        }
    }
}

#[test]
fn exact_is_zero_against_itself_and_phong_within_one_level() {
    for fig in Figure::ALL {
        let s = scene(fig, 1000, 200);
        let exact = scalar(&s, Method::Exact);
        let e = compare(&exact, &exact).unwrap();
        assert_eq!((e.max_err, e.rmse), (0, 0.0));
        let p = compare(&scalar(&s, Method::Phong), &exact).unwrap();
        assert!(p.max_err <= 1, "{fig}: {}", p.max_err);
        assert_eq!(p.coverage_mismatch, 0);
    }
}

#[test]
fn error_grows_with_the_segment_and_gouraud_is_worst_on_the_teapot() {
    let s = scene(Figure::Teapot, 1000, 256);
    let opts = RenderOptions {
        threads: 1,
        intensity: true,
    };
    let exact = render(&s, Method::Exact, Backend::Scalar, &opts).unwrap();
    let rmse = |m| {
        compare(&render(&s, m, Backend::Scalar, &opts).unwrap(), &exact)
            .unwrap()
            .float
            .unwrap()
            .rmse
    };
    let h: Vec<f64> = [2, 4, 8, 16].map(|l| rmse(Method::Hybrid(l))).to_vec();
    assert!(h.windows(2).all(|w| w[0] < w[1]), "{h:?}");
    assert!(rmse(Method::Gouraud) > h[2]);
}

#[test]
fn render_stats_add_up() {
    let s = scene(Figure::Teapot, 1000, 128);
    let st = scalar(&s, Method::Flat).stats;
    assert_eq!(st.triangles as usize, s.mesh.triangles.len());
    assert_eq!(
        st.drawn + st.culled + st.invalid + st.degenerate + st.offscreen + st.near + st.guard,
        st.triangles
    );
    // The teapot's lid and bottom collapse rows of control points: zero-area triangles.
    assert!(st.degenerate > 0);
    assert!(st.culled > 0 && st.drawn > 0);
}

#[test]
fn bad_sizes_and_unsupported_methods_are_errors() {
    let mut s = scene(Figure::Sphere, 50, 16);
    for width in [0, segshade::MAX_SIZE + 1] {
        s.width = width;
        let r = render(
            &s,
            Method::Phong,
            Backend::Scalar,
            &RenderOptions::default(),
        );
        assert!(r.is_err(), "width {width}");
    }
    assert!("hybrid:0".parse::<Method>().is_err());
    assert!("hybrid:x".parse::<Method>().is_err());
    assert!("phang".parse::<Method>().is_err());
    assert_eq!("hybrid:8".parse::<Method>(), Ok(Method::Hybrid(8)));
}
