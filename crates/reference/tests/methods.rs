//! The reference methods against their definitions: segment placement on the
//! boundary list of span widths, `hybrid(1) = phong`, writes confined to the
//! span, and every method's error against `exact` within its derived bound
//! (`segshade_reference::bounds`, derived in docs/method.md).

use glam::{DVec3, Vec3};
use proptest::prelude::*;
use segshade_raster::{BACKGROUND, Span, SpanShader, SpanTarget};
use segshade_reference::pixels::intensities;
use segshade_reference::{Exact, Flat, Gouraud, Hybrid, Phong, bounds};
use segshade_scene::{Lighting, Material};

/// Span widths around every segment boundary (STYLE.md's list).
fn widths(l: usize) -> Vec<usize> {
    let mut w = vec![
        0,
        1,
        l.saturating_sub(1),
        l,
        l + 1,
        2 * l,
        2 * l + 1,
        7,
        8,
        9,
        15,
        16,
        17,
        33,
    ];
    w.sort();
    w.dedup();
    w
}

/// A span from unit normal `a` to unit normal `b` over `w` pixels.
fn span(a: Vec3, b: Vec3, w: usize) -> Span {
    let dn = if w > 1 {
        (b - a) / (w - 1) as f32
    } else {
        Vec3::ZERO
    };
    Span {
        y: 0,
        x0: 3,
        x1: 3 + w as u32,
        z: 0.25,
        dz: 1e-4,
        n: a,
        dn,
        c: Vec3::new(0.2, 0.5, 0.9),
        dc: Vec3::new(0.01, -0.01, 0.0),
    }
}

fn lighting(shininess: f32) -> Lighting {
    Lighting::new(Vec3::ONE, Material::with_shininess(shininess)).expect("a valid lighting")
}

#[test]
fn hybrid_lights_the_segment_ends_and_interpolates_between() {
    let lit = lighting(32.0);
    let (a, b) = (
        Vec3::new(-0.6, 0.3, 0.74).normalize(),
        Vec3::new(0.7, 0.5, 0.5).normalize(),
    );
    for l in [1usize, 2, 3, 4, 8, 16] {
        for w in widths(l) {
            let s = span(a, b, w);
            let phong = intensities(&Phong::new(lit), &s);
            let hyb = intensities(&Hybrid::new(lit, l), &s);
            assert_eq!(hyb.len(), w);
            if w == 0 {
                continue;
            }
            // Endpoints: every multiple of L and the last pixel.
            let mut ends: Vec<usize> = (0..w).step_by(l).collect();
            if *ends.last().unwrap() != w - 1 {
                ends.push(w - 1);
            }
            for &e in &ends {
                assert!(
                    (hyb[e] - phong[e]).abs().max_element() < 1e-6,
                    "L={l} w={w} endpoint {e}"
                );
            }
            // Between: the straight line through the two endpoints' values.
            for pair in ends.windows(2) {
                let (p, q) = (pair[0], pair[1]);
                for i in p..q {
                    let t = (i - p) as f64 / (q - p) as f64;
                    let want = hyb[p] + (hyb[q] - hyb[p]) * t;
                    assert!(
                        (hyb[i] - want).abs().max_element() < 1e-5,
                        "L={l} w={w} pixel {i}"
                    );
                }
            }
        }
    }
}

#[test]
fn hybrid_of_one_is_phong() {
    let lit = lighting(64.0);
    for w in widths(8) {
        let s = span(
            Vec3::new(0.1, -0.9, 0.4).normalize(),
            Vec3::new(0.5, 0.6, 0.62).normalize(),
            w,
        );
        let (mut a, mut da) = (vec![0u32; w], vec![1.0f32; w]);
        let (mut b, mut db) = (vec![0u32; w], vec![1.0f32; w]);
        Phong::new(lit).shade_span(
            &s,
            SpanTarget {
                color: &mut a,
                depth: &mut da,
                intensity: None,
            },
            &mut (),
        );
        Hybrid::new(lit, 1).shade_span(
            &s,
            SpanTarget {
                color: &mut b,
                depth: &mut db,
                intensity: None,
            },
            &mut (),
        );
        assert_eq!(a, b, "w={w}");
        assert_eq!(da, db);
    }
}

/// A span shader behind one type, for the tests that treat methods alike.
type Shader = Box<dyn Fn(&Span, SpanTarget<'_>)>;

/// Every method, as a span shader.
fn all_methods(lit: Lighting) -> Vec<(&'static str, Shader)> {
    fn boxed<S: SpanShader<Scratch = ()> + 'static>(s: S) -> Shader {
        Box::new(move |span, t| s.shade_span(span, t, &mut ()))
    }
    vec![
        ("exact", boxed(Exact::new(lit))),
        ("phong", boxed(Phong::new(lit))),
        ("gouraud", boxed(Gouraud::new(lit))),
        ("flat", boxed(Flat::new(lit))),
        ("hybrid:1", boxed(Hybrid::new(lit, 1))),
        ("hybrid:2", boxed(Hybrid::new(lit, 2))),
        ("hybrid:8", boxed(Hybrid::new(lit, 8))),
        ("hybrid:13", boxed(Hybrid::new(lit, 13))),
    ]
}

const GUARD: u32 = 0xdead_beef;

/// Shades `s` into a row with guard pixels around it; returns the row's
/// colours and depths (the span covers `s.x0..s.x1`).
fn shade_row(
    f: &dyn Fn(&Span, SpanTarget<'_>),
    s: &Span,
    capture: bool,
) -> (Vec<u32>, Vec<f32>, Vec<Vec3>) {
    let n = s.x1 as usize + 5;
    let (mut c, mut d, mut it) = (vec![GUARD; n], vec![0.5f32; n], vec![Vec3::splat(-7.0); n]);
    let r = s.x0 as usize..s.x1 as usize;
    let intensity = if capture {
        Some(&mut it[r.clone()])
    } else {
        None
    };
    f(
        s,
        SpanTarget {
            color: &mut c[r.clone()],
            depth: &mut d[r],
            intensity,
        },
    );
    (c, d, it)
}

fn arb_vec3() -> impl Strategy<Value = Vec3> {
    let f = prop_oneof![
        8 => -1.0f32..1.0,
        1 => Just(f32::NAN),
        1 => Just(f32::INFINITY),
        1 => Just(-1e30f32),
        1 => Just(1e-40f32),
        1 => Just(0.0f32),
    ];
    (f.clone(), f.clone(), f).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(
        std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(512)))]

    /// (b), (c): any span, including NaN, infinite and zero normals: nothing
    /// is written outside `x0..x1`, and what is written is opaque and, as a
    /// float, finite and in [0, 1].
    #[test]
    fn any_span_stays_in_bounds_and_finite(
        n in arb_vec3(), dn in arb_vec3(), c in arb_vec3(), dc in arb_vec3(),
        z in prop_oneof![Just(0.2f32), Just(f32::NAN), -2.0f32..2.0], dz in -0.01f32..0.01,
        x0 in 0u32..20, w in 0u32..70, shininess in 1u32..1024,
    ) {
        let s = Span { y: 0, x0, x1: x0 + w, z, dz, n, dn, c, dc };
        let lit = lighting(shininess as f32);
        for (name, f) in all_methods(lit) {
            for capture in [false, true] {
                let (col, dep, it) = shade_row(f.as_ref(), &s, capture);
                for (i, (&cc, &dd)) in col.iter().zip(&dep).enumerate() {
                    let inside = (s.x0 as usize..s.x1 as usize).contains(&i);
                    if !inside {
                        prop_assert_eq!(cc, GUARD, "{} wrote pixel {} outside {:?}", name, i, s.x0..s.x1);
                        prop_assert_eq!(dd, 0.5);
                    } else if cc != GUARD {
                        prop_assert_eq!(cc >> 24, 0xff, "{}: alpha", name);
                        prop_assert!(dd < 0.5, "{}: written without passing the depth test", name);
                        if capture {
                            prop_assert!(it[i].is_finite() && it[i].min_element() >= 0.0 && it[i].max_element() <= 1.0,
                                "{}: intensity {}", name, it[i]);
                        }
                    }
                }
            }
        }
    }

    /// (a): on spans between two unit normals, phong and hybrid(L) stay
    /// within their derived bounds of exact, pixel by pixel.
    #[test]
    fn errors_against_exact_stay_within_the_derived_bounds(
        a in arb_unit(), b in arb_unit(), light in arb_unit(),
        shininess in 1u32..1024, w in 1usize..4096, l in prop::sample::select(vec![2usize, 4, 8, 16, 32]),
    ) {
        let lit = Lighting::new(light, Material::with_shininess(shininess as f32)).expect("a valid lighting");
        let s = span(a, b, w);
        let exact = intensities(&Exact::new(lit), &s);
        let phong = intensities(&Phong::new(lit), &s);
        let hyb = intensities(&Hybrid::new(lit, l), &s);
        for i in 0..w {
            let bound = bounds::phong(&lit, &s, i);
            prop_assert!(max_diff(phong[i], exact[i]) <= bound, "phong pixel {}: {} > {}", i, max_diff(phong[i], exact[i]), bound);
        }
        let mut p = 0;
        while p + 1 < w {
            let q = (p + l).min(w - 1);
            let bound = bounds::hybrid_segment(&lit, &s, p, q);
            for i in p..=q {
                let e = max_diff(hyb[i], exact[i]);
                prop_assert!(e <= bound, "hybrid:{} pixel {} of segment {}..{}: {} > {}", l, i, p, q, e, bound);
            }
            p = q;
        }
    }
}

fn arb_unit() -> impl Strategy<Value = Vec3> {
    (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0)
        .prop_filter("non-zero", |(x, y, z)| x * x + y * y + z * z > 1e-3)
        .prop_map(|(x, y, z)| Vec3::new(x, y, z).normalize())
}

fn max_diff(a: DVec3, b: DVec3) -> f64 {
    (a - b).abs().max_element()
}

#[test]
fn the_bound_is_not_vacuous_on_smooth_spans() {
    // A span clear of every kink: the bound for L = 8 is below one level,
    // and a hybrid with segments 8 times too long breaks it — so the
    // property above can fail.
    let lit = lighting(32.0);
    let s = span(
        Vec3::new(-0.3, 0.1, 0.95).normalize(),
        Vec3::new(0.1, -0.3, 0.95).normalize(),
        65,
    );
    let b = bounds::hybrid_segment(&lit, &s, 32, 40);
    assert!(b < 1.0 / 255.0, "{}", b * 255.0);
    let e = intensities(&Exact::new(lit), &s);
    let coarse = intensities(&Hybrid::new(lit, 64), &s);
    assert!(
        max_diff(coarse[36], e[36]) > b,
        "{} vs {}",
        max_diff(coarse[36], e[36]) * 255.0,
        b * 255.0
    );
}

#[test]
fn untouched_pixels_keep_the_background_when_depth_fails() {
    let lit = lighting(32.0);
    let s = span(Vec3::Z, Vec3::X, 10);
    for (name, f) in all_methods(lit) {
        let mut c = vec![BACKGROUND; 10];
        let mut d = vec![0.0f32; 10]; // nearer than the span everywhere
        f(
            &s,
            SpanTarget {
                color: &mut c,
                depth: &mut d,
                intensity: None,
            },
        );
        assert!(c.iter().all(|&x| x == BACKGROUND), "{name}");
    }
}
