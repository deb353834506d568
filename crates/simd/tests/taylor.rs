//! SIMD `taylor` against its scalar twin: the same expansions, evaluated in
//! `f32` lanes instead of `f64` forward differences, within
//! [`taylor_tolerance`] (its derivation is in the function's docs) on every
//! boundary width and on random spans; and the depth rule.

use glam::Vec3;
use proptest::prelude::*;
use segshade_raster::Span;
use segshade_reference as scalar;
use segshade_scene::{Lighting, Material};
use segshade_simd::{Taylor, taylor_tolerance};
use segshade_testkit::{check_row, shade, span, widths};

fn lighting(light: Vec3, shininess: f32) -> Lighting {
    Lighting::new(light, Material::with_shininess(shininess)).expect("a valid lighting")
}

fn twins(lit: Lighting, s: &Span) -> Result<(), String> {
    let far = |_: usize| f32::INFINITY;
    let a = shade(&scalar::Taylor::new(lit), s, far, true);
    let b = shade(&Taylor::new(lit), s, far, true);
    check_row(s, far, &b)?;
    if a.depth != b.depth {
        return Err("depths differ".into());
    }
    let tol = taylor_tolerance(&lit, s);
    let (ia, ib) = (a.intensity.unwrap(), b.intensity.unwrap());
    for i in 0..s.len() {
        let d = (ia[i] - ib[i]).abs().max_element() as f64 * 255.0;
        if d > tol {
            return Err(format!("pixel {i} of {}: {d} > {tol} levels", s.len()));
        }
    }
    Ok(())
}

#[test]
fn simd_taylor_matches_its_scalar_twin_on_the_boundary_widths() {
    let pairs = [
        (Vec3::new(0.1, 0.2, 0.97), Vec3::new(0.3, -0.1, 0.95)),
        (Vec3::new(-0.8, 0.1, 0.6), Vec3::new(0.8, 0.2, 0.55)),
        (Vec3::new(0.9, -0.2, 0.1), Vec3::new(-0.7, 0.7, 0.1)),
        (Vec3::X, -Vec3::X),
        (Vec3::ZERO, Vec3::ZERO),
    ];
    for shininess in [1.0, 7.5, 32.0, 1024.0] {
        let lit = lighting(Vec3::ONE, shininess);
        for w in widths(16) {
            for &(a, b) in &pairs {
                if let Err(e) = twins(lit, &span(a, b, w, &lit)) {
                    panic!("shininess {shininess}, {a} → {b}: {e}");
                }
            }
        }
    }
}

fn arb_unit() -> impl Strategy<Value = Vec3> {
    (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0)
        .prop_filter("not too short", |(x, y, z)| x * x + y * y + z * z > 0.01)
        .prop_map(|(x, y, z)| Vec3::new(x, y, z).normalize())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(
        std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(256)))]

    #[test]
    fn simd_taylor_stays_within_its_derived_tolerance(
        a in arb_unit(), b in arb_unit(), light in arb_unit(),
        shininess in prop_oneof![(1u32..=256).prop_map(|s| s as f32), 1.0f32..256.0],
        w in 0usize..1500,
    ) {
        let lit = lighting(light, shininess);
        let s = span(a, b, w, &lit);
        prop_assert!(twins(lit, &s).is_ok(), "{:?}", twins(lit, &s));
    }
}
