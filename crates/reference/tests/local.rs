//! The reference methods under a local lighting (a point light, a local
//! viewer, or both: `L`, `V` and `H` per pixel), against `exact` on the
//! same spans: phong within the derived bound of `docs/method.md` §3.11
//! (`bounds::phong_local`), and the hybrid within the convex-combination
//! bound — a pixel between two endpoints lies between their lit values, so
//! it is no farther from exact than the farther of the two endpoints' exact
//! values, plus the endpoint's own bound and the fill's rounding.

use glam::{DVec3, Vec3};
use proptest::prelude::*;
use segshade_raster::quantize_rgb_f64;
use segshade_reference::pixels::intensities;
use segshade_reference::{Exact, Gouraud, Hybrid, Phong, bounds};
use segshade_scene::{Light, Viewer};
use segshade_testkit::{local_lighting, placed_span, segments};

fn arb_unit() -> impl Strategy<Value = Vec3> {
    (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0)
        .prop_filter("non-zero", |v| Vec3::from(*v).length() > 0.1)
        .prop_map(|v| Vec3::from(v).normalize())
}

/// A point light in a shell around the unit ball, a directional one, and
/// either viewer — never the default pair (the directional tests cover it).
fn arb_sources() -> impl Strategy<Value = (Light, Viewer)> {
    let point = (arb_unit(), 1.3f32..5.0).prop_map(|(d, r)| Light::Point(d * r));
    let light = prop_oneof![point, arb_unit().prop_map(Light::Directional)];
    (
        light,
        prop_oneof![Just(Viewer::Infinite), Just(Viewer::Local)],
    )
        .prop_filter("local", |(l, v)| {
            matches!(l, Light::Point(_)) || *v == Viewer::Local
        })
}

fn max_diff(a: DVec3, b: DVec3) -> f64 {
    (a - b).abs().max_element()
}

fn levels_apart(a: DVec3, b: DVec3) -> i32 {
    let (x, y) = (quantize_rgb_f64(a), quantize_rgb_f64(b));
    let (x, y) = (x.to_le_bytes(), y.to_le_bytes());
    (0..3)
        .map(|c| (x[c] as i32 - y[c] as i32).abs())
        .max()
        .unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(
        std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(256)))]

    #[test]
    fn phong_and_hybrid_stay_within_their_local_bounds(
        a in arb_unit(), b in arb_unit(), (light, viewer) in arb_sources(),
        shininess in prop_oneof![(1u32..=512).prop_map(|s| s as f32), 1.0f32..512.0],
        w in 1usize..256, x0 in 0u32..256, y in 0u32..256,
        d0 in 2.2f32..3.8, d1 in 2.2f32..3.8,
        l in prop::sample::select(vec![1usize, 2, 3, 4, 8, 16, 32]),
    ) {
        let lit = local_lighting(light, viewer, shininess);
        let s = placed_span(a, b, w, x0, y, (d0, d1), &lit);
        let exact = intensities(&Exact::new(lit), &s);
        let phong = intensities(&Phong::new(lit), &s);
        let hybrid = intensities(&Hybrid::new(lit, l), &s);
        let bound: Vec<f64> = (0..s.len()).map(|i| bounds::phong_local(&lit, &s, i)).collect();
        for i in 0..s.len() {
            let e = max_diff(phong[i], exact[i]);
            prop_assert!(e <= bound[i], "phong pixel {}: {} > {} levels", i, e * 255.0, bound[i] * 255.0);
            prop_assert!(levels_apart(phong[i], exact[i]) as f64 <= (bound[i] * 255.0).floor() + 1.0);
        }
        for (p, q) in segments(s.len(), l) {
            for i in p..=q {
                let b = max_diff(exact[p], exact[i]).max(max_diff(exact[q], exact[i]))
                    + bound[p].max(bound[q]) + 1e-3 / 255.0;
                let e = max_diff(hybrid[i], exact[i]);
                prop_assert!(e <= b, "hybrid:{} pixel {} of [{}, {}]: {} > {} levels", l, i, p, q, e * 255.0, b * 255.0);
            }
        }
    }
}

/// A local lighting changes the picture: on a span across the highlight,
/// a point light near the surface and a local viewer give other
/// intensities than the directional lighting, and Gouraud lights its
/// vertices at their positions (two vertices at the same normal but
/// different places get different colours under a point light).
#[test]
fn local_lighting_is_not_the_directional_one() {
    let n = Vec3::new(0.3, 0.3, 0.9).normalize();
    let dir = local_lighting(Light::Directional(Vec3::ONE), Viewer::Infinite, 32.0);
    let point = local_lighting(Light::Point(Vec3::new(0.5, 0.5, 1.5)), Viewer::Local, 32.0);
    let s = placed_span(n, n, 64, 96, 128, (2.5, 2.5), &dir);
    let (a, b) = (
        intensities(&Exact::new(dir), &s),
        intensities(&Exact::new(point), &s),
    );
    // The directional lighting of a constant normal is constant along the span.
    assert!(a.iter().all(|v| max_diff(*v, a[0]) < 1e-12));
    // The point light's is not, and differs from it.
    assert!(max_diff(b[0], b[63]) > 2.0 / 255.0, "{} {}", b[0], b[63]);
    assert!(max_diff(a[0], b[0]) > 2.0 / 255.0);
    let g = Gouraud::new(point);
    let v = |x: f32| segshade_raster::ScreenVertex {
        x,
        y: 128.0,
        z: s.z,
        n,
    };
    assert!(
        (g.light_vertex(&v(0.0)) - g.light_vertex(&v(255.0)))
            .abs()
            .max_element()
            > 2.0 / 255.0
    );
}
