//! The reference methods against their definitions: segment placement on the
//! boundary list of span widths, `hybrid(1) = phong`, the depth rule on any
//! span, and every method's error against `exact` within its derived bound
//! (`segshade_reference::bounds`, derived in docs/method.md).

use glam::{DVec3, Vec3};
use proptest::prelude::*;
use segshade_raster::{BACKGROUND, Span, SpanShader, SpanTarget};
use segshade_reference::hermite::{Cubic, FINE, HIGHLIGHT_FLOOR, light_with_slope};
use segshade_reference::pixels::intensities;
use segshade_reference::{Exact, Flat, Gouraud, Hermite, Hybrid, Phong, bounds};
use segshade_scene::{Lighting, Material};
use segshade_testkit::{check_row, segments, shade_row, span, widths};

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
            let s = span(a, b, w, &lit);
            let phong = intensities(&Phong::new(lit), &s);
            let hyb = intensities(&Hybrid::new(lit, l), &s);
            assert_eq!(hyb.len(), w);
            // Segments: from pixel 0 in steps of L, the last one ending at
            // the last pixel. Endpoints are lit as Phong lights them.
            for (p, q) in segments(w, l) {
                for e in [p, q] {
                    assert!(
                        (hyb[e] - phong[e]).abs().max_element() < 1e-6,
                        "L={l} w={w} endpoint {e}"
                    );
                }
                // Between: the straight line through the two endpoints' values.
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
            &lit,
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
        ("hermite:1", boxed(Hermite::new(lit, 1))),
        ("hermite:8", boxed(Hermite::new(lit, 8))),
        ("hermite:13", boxed(Hermite::new(lit, 13))),
    ]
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

    /// (b), (c): any span, including NaN, infinite and zero normals, on a
    /// depth buffer that passes some pixels and fails others: exactly the
    /// pixels passing the depth test are written, with their depth, opaque
    /// and, as a float, finite, in [0, 1] and quantising to the colour
    /// (`segshade_testkit::check_row`). Writes outside `x0..x1` cannot
    /// happen: a shader receives only the span's pixels.
    #[test]
    fn any_span_stays_in_bounds_and_finite(
        n in arb_vec3(), dn in arb_vec3(), c in arb_vec3(), dc in arb_vec3(),
        z in prop_oneof![Just(0.2f32), Just(f32::NAN), -2.0f32..2.0], dz in -0.01f32..0.01,
        x0 in 0u32..20, w in 0u32..70, shininess in 1u32..1024,
    ) {
        let s = Span { y: 0, x0, x1: x0 + w, z, dz, n, dn, c, dc, ..Span::default() };
        let lit = lighting(shininess as f32);
        let depth0 = |i: usize| if i % 3 == 2 { -1.0 } else { 0.5 };
        for (name, f) in all_methods(lit) {
            for capture in [false, true] {
                let row = shade_row(s.len(), depth0, capture, |t| f(&s, t));
                if let Err(e) = check_row(&s, depth0, &row) {
                    prop_assert!(false, "{}: {}, {:?}", name, e, s);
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
        let s = span(a, b, w, &lit);
        let exact = intensities(&Exact::new(lit), &s);
        let phong = intensities(&Phong::new(lit), &s);
        let hyb = intensities(&Hybrid::new(lit, l), &s);
        for i in 0..w {
            let bound = bounds::phong(&lit, &s, i);
            prop_assert!(max_diff(phong[i], exact[i]) <= bound, "phong pixel {}: {} > {}", i, max_diff(phong[i], exact[i]), bound);
        }
        for (p, q) in segments(w, l) {
            let bound = bounds::hybrid_segment(&lit, &s, p, q);
            for i in p..=q {
                let e = max_diff(hyb[i], exact[i]);
                prop_assert!(e <= bound, "hybrid:{} pixel {} of segment {}..{}: {} > {}", l, i, p, q, e, bound);
            }
        }
    }

    /// (a) for hermite(L): every pixel within the derived bound of exact
    /// (`bounds::hermite_segment`, docs/method.md §3.7), on the same spans.
    #[test]
    fn hermite_stays_within_its_derived_bound(
        a in arb_unit(), b in arb_unit(), light in arb_unit(),
        shininess in 1u32..1024, w in 1usize..4096, l in prop::sample::select(vec![2usize, 4, 8, 16, 32]),
    ) {
        let lit = Lighting::new(light, Material::with_shininess(shininess as f32)).expect("a valid lighting");
        let s = span(a, b, w, &lit);
        let exact = intensities(&Exact::new(lit), &s);
        let hermite = Hermite::new(lit, l);
        let her = intensities(&hermite, &s);
        let mut buf = Vec::new();
        let placed: Vec<_> = hermite.splits().place(&s, w, l, &mut buf).iter().map(|g| (g.a, g.b)).collect();
        for (p, q) in placed {
            let bound = bounds::hermite_segment(&lit, &s, p, q);
            for i in p..=q {
                let e = max_diff(her[i], exact[i]);
                prop_assert!(e <= bound, "hermite:{} pixel {} of segment {}..{}: {} > {}", l, i, p, q, e, bound);
            }
        }
    }
}

proptest! {
    /// hermite(L)'s placement ([`Splits`], docs/method.md §3.7): it tiles
    /// the span with the hybrid's endpoints and more; every segment it
    /// keeps longer than `FINE` is one its rule does not cut, and holds no
    /// sign change of `N·L`; and the rule's highlight test misses no
    /// highlight: wherever a dense sampling of `[p, q]` finds the
    /// specular term above the floor, it says so.
    #[test]
    fn hermite_places_its_cuts_where_its_rule_says(
        a in arb_unit(), b in arb_unit(), light in arb_unit(),
        shininess in 1u32..1024, w in 1usize..2048, l in prop::sample::select(vec![8usize, 16, 32, 64]),
        p in 0.0f64..1.0, q in 0.0f64..1.0,
    ) {
        let lit = Lighting::new(light, Material::with_shininess(shininess as f32)).expect("a valid lighting");
        let s = span(a, b, w, &lit);
        let hermite = Hermite::new(lit, l);
        let splits = hermite.splits();
        let mut buf = Vec::new();
        let placed = splits.place(&s, w, l, &mut buf);
        let ends: Vec<usize> = (0..placed.endpoints()).map(|k| placed.endpoint(k)).collect();
        prop_assert_eq!(ends.first().copied(), Some(0));
        prop_assert_eq!(ends.last().copied(), Some(w - 1));
        for (p, q) in segments(w, l) {
            prop_assert!(ends.contains(&p) && ends.contains(&q), "hybrid endpoint {}..{} kept", p, q);
        }
        let nl = |t: usize| s.normal_at(t).as_dvec3().dot(lit.l().as_dvec3());
        for g in placed.iter() {
            prop_assert!(g.b - g.a <= l);
            if g.b - g.a > FINE {
                prop_assert!(!splits.cuts(s.n, s.dn, g.a, g.b), "segment {}..{} left uncut", g.a, g.b);
                prop_assert!(nl(g.a) * nl(g.b) >= 0.0, "kink inside {}..{}", g.a, g.b);
            }
        }
        // The highlight test against 4097 samples of [p, q].
        let (p, q) = {
            let (x, y) = (p.min(q) * w as f64, p.max(q) * w as f64);
            (x, y)
        };
        let m = lit.material();
        let spec = |t: f64| {
            let n = s.n.as_dvec3() + s.dn.as_dvec3() * t;
            let x = n.normalize_or_zero().dot(lit.h().as_dvec3());
            m.ks as f64 * x.max(0.0).powf(m.shininess as f64)
        };
        let above = (0..=4096).any(|k| spec(p + (q - p) * k as f64 / 4096.0) > HIGHLIGHT_FLOOR * (1.0 + 1e-6));
        if above {
            prop_assert!(splits.highlight(s.n, s.dn, p, q), "highlight on {}..{} missed", p, q);
        }
    }
}

/// A span of `w` pixels whose normals turn through `H` by `±θ`: its
/// highlight peaks at the middle pixel.
fn through_the_highlight(lit: &Lighting, theta: f32, w: usize) -> Span {
    let h = lit.h();
    let axis = h.cross(Vec3::X).normalize();
    let turn = |a: f32| glam::Quat::from_axis_angle(axis, a) * h;
    span(turn(-theta), turn(theta), w, lit)
}

#[test]
fn hermite_cuts_a_highlight_narrower_than_its_segment() {
    // n_s = 256 and 0.2 rad either side over 33 pixels: the highlight is
    // about 10 pixels wide, the ends see under a level of it. Uncut, the
    // one cubic of hermite:32 misses it; cut into pieces of 8, it follows.
    let lit = lighting(256.0);
    let s = through_the_highlight(&lit, 0.2, 33);
    let exact = intensities(&Exact::new(lit), &s);
    let hermite = Hermite::new(lit, 32);
    let mut buf = Vec::new();
    let placed = hermite.splits().place(&s, 33, 32, &mut buf);
    let ends: Vec<usize> = (0..placed.endpoints())
        .map(|k| placed.endpoint(k))
        .collect();
    assert_eq!(ends, [0, 8, 16, 24, 32]);
    let cut = intensities(&hermite, &s);
    let ends = |i: usize| light_with_slope(&lit, s.normal_at(i), s.dn);
    let ((ia, ma), (ib, mb)) = (ends(0), ends(32));
    let one = Cubic::new(ia, ma, ib, mb, 1.0 / 32.0);
    let worst = |f: &dyn Fn(usize) -> DVec3| {
        (0..33)
            .map(|t| max_diff(f(t), exact[t]) * 255.0)
            .fold(0.0, f64::max)
    };
    let uncut = worst(&|t| one.at(t as f32).as_dvec3() / 255.0);
    let cut = worst(&|t| cut[t]);
    assert!(uncut > 60.0, "{uncut}");
    assert!(cut < uncut / 4.0, "{cut} against {uncut}");
}

#[test]
fn hermite_cuts_the_segment_that_holds_the_diffuse_kink() {
    // N·L crosses 0 at pixel 20 of 41: the segment 0..32 of hermite:32 is
    // cut, the segment 32..40 is not.
    let lit = lighting(8.0);
    let l = lit.l();
    let side = l.cross(Vec3::Z).normalize();
    let (a, b) = ((side - l * 0.5).normalize(), (side + l * 0.5).normalize());
    let s = span(a, b, 41, &lit);
    let hermite = Hermite::new(lit, 32);
    let t = hermite.splits().kink(s.n, s.dn).expect("a kink");
    assert!((t - 20.0).abs() < 0.5, "{t}");
    let mut buf = Vec::new();
    let placed = hermite.splits().place(&s, 41, 32, &mut buf);
    let ends: Vec<usize> = (0..placed.endpoints())
        .map(|k| placed.endpoint(k))
        .collect();
    assert_eq!(ends, [0, 8, 16, 24, 32, 40]);
}

#[test]
fn hermite_of_one_is_hybrid_of_one_and_its_endpoints_are_phongs() {
    let lit = lighting(48.0);
    let (a, b) = (
        Vec3::new(-0.6, 0.3, 0.74).normalize(),
        Vec3::new(0.7, 0.5, 0.5).normalize(),
    );
    for w in widths(8) {
        let s = span(a, b, w, &lit);
        let phong = intensities(&Phong::new(lit), &s);
        // In levels, as the hybrid stores them: hybrid(1)'s values, which
        // quantise to phong's frame (`hybrid_of_one_is_phong`).
        let hyb1 = intensities(&Hybrid::new(lit, 1), &s);
        assert_eq!(intensities(&Hermite::new(lit, 1), &s), hyb1, "w={w}");
        let her = intensities(&Hermite::new(lit, 8), &s);
        for (p, q) in segments(w, 8) {
            for e in [p, q] {
                assert!(
                    (her[e] - phong[e]).abs().max_element() < 1e-6,
                    "w={w} endpoint {e}"
                );
            }
        }
    }
}

/// A span of 65 pixels clear of every kink at shininess 32.
fn smooth_span(lit: &Lighting) -> Span {
    span(
        Vec3::new(-0.3, 0.1, 0.95).normalize(),
        Vec3::new(0.1, -0.3, 0.95).normalize(),
        65,
        lit,
    )
}

#[test]
fn the_hermite_bound_is_not_vacuous_and_can_fail() {
    // The smooth span of the hybrid's test: hermite's bound for a segment
    // of 16 is under half a level, a sixth of the hybrid's for the same
    // segment; the cubic with its slopes turned around breaks it, so the
    // property above can fail.
    let lit = lighting(32.0);
    let s = smooth_span(&lit);
    let b = bounds::hermite_segment(&lit, &s, 0, 16);
    assert!(b < 0.5 / 255.0, "{}", b * 255.0);
    assert!(
        6.0 * b < bounds::hybrid_segment(&lit, &s, 0, 16),
        "{}",
        b * 255.0
    );
    let e = intensities(&Exact::new(lit), &s);
    let ends = |i: usize| light_with_slope(&lit, s.normal_at(i), s.dn);
    let ((ia, ma), (ib, mb)) = (ends(0), ends(16));
    let wrong = Cubic::new(ia, -ma, ib, -mb, 1.0 / 16.0);
    let worst = (0..16)
        .map(|t| max_diff(wrong.at(t as f32).as_dvec3() / 255.0, e[t]))
        .fold(0.0, f64::max);
    assert!(worst > b, "{} vs {}", worst * 255.0, b * 255.0);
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
    let s = smooth_span(&lit);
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
    let s = span(Vec3::Z, Vec3::X, 10, &lit);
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
