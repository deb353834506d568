//! `adaptive(T)` against its definition: the placement tiles the span, shares
//! its endpoints and brackets the diffuse kink; and on random spans — high
//! shininess, grazing light, kinks, near-zero normals — every pixel is
//! within the budget `T` of exact plus the derived `f32` rounding of the
//! endpoints and the fill (`bounds::fill_rounding`; docs/method.md §3.10).

use glam::{DVec3, Vec3};
use proptest::prelude::*;
use segshade_raster::Span;
use segshade_reference::adaptive::{Costs, DEFAULT_BUDGET, Placer, Shape};
use segshade_reference::pixels::{Intensities, intensities};
use segshade_reference::{Adaptive, Exact, bounds};
use segshade_scene::{Lighting, Material};
use segshade_testkit::span;

fn lighting(dir: Vec3, shininess: f32) -> Lighting {
    Lighting::new(dir, Material::with_shininess(shininess)).expect("a valid lighting")
}

fn max_diff(a: DVec3, b: DVec3) -> f64 {
    (a - b).abs().max_element()
}

/// Checks every pixel of `s` against exact, segment by segment of the
/// placement; the first violation, if any. The span on its own: both its
/// own placement (`Placer::place`, a group's fallback) and as a group of
/// one (`Placer::place_alone`, what a lone span gets).
fn check(lit: &Lighting, t: u32, s: &Span) -> Result<(), String> {
    let m = Adaptive::new(*lit, t);
    let mut buf = Vec::new();
    check_placed(lit, t, s, m.placer().place(s, s.len(), &mut buf), |px| {
        m.shade_in_group(s, px, 0.0)
    })?;
    let floor = m.placer().floor_alone(s);
    check_placed(
        lit,
        t,
        s,
        m.placer().place_alone(s, s.len(), &mut buf),
        |px| m.shade_in_group(s, px, floor),
    )
}

/// Checks every pixel of `s`, shaded by `shade`, against exact, segment
/// by segment of `segs`; the first violation, if any.
fn check_placed(
    lit: &Lighting,
    t: u32,
    s: &Span,
    segs: segshade_raster::Segments<'_>,
    shade: impl FnOnce(&mut Intensities<'_>),
) -> Result<(), String> {
    let m = Adaptive::new(*lit, t);
    let mut got = vec![DVec3::ZERO; s.len()];
    shade(&mut Intensities(&mut got));
    let want = intensities(&Exact::new(*lit), s);
    let w = s.len();
    for g in segs.iter() {
        let bound = m.placer().budget() + bounds::fill_rounding(lit, s, g.a, g.b);
        let end = if g.b == w - 1 { g.b + 1 } else { g.b };
        for i in g.a..end {
            let e = max_diff(got[i], want[i]);
            if e > bound {
                return Err(format!(
                    "pixel {i} of segment {}..{}: {} > {} levels",
                    g.a,
                    g.b,
                    e * 255.0,
                    bound * 255.0
                ));
            }
        }
    }
    if w == 1 {
        let e = max_diff(got[0], want[0]);
        if e > bounds::phong(lit, s, 0) {
            return Err(format!("one pixel: {e}"));
        }
    }
    Ok(())
}

/// Spans of one normal field `N(x, y) = n + dn·x + dy·y` (one `dn`, from
/// the span between the `ends`): span `r` on row `r`, from its own `x` and
/// of its own width, as a triangle's rows are.
fn field_spans(
    ends: (Vec3, Vec3),
    dy: (f32, f32, f32),
    rows: &[(i32, usize)],
    lit: &Lighting,
) -> Vec<Span> {
    let base = span(ends.0, ends.1, 64, lit);
    let dy = Vec3::new(dy.0, dy.1, dy.2);
    rows.iter()
        .enumerate()
        .map(|(r, &(x, w))| Span {
            y: r as u32,
            x1: w as u32,
            n: base.n + base.dn * x as f32 + dy * r as f32,
            ..base
        })
        .collect()
}

fn arb_unit() -> impl Strategy<Value = Vec3> {
    (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0)
        .prop_filter("non-zero", |(x, y, z)| x * x + y * y + z * z > 1e-3)
        .prop_map(|(x, y, z)| Vec3::new(x, y, z).normalize())
}

/// A span's end normals: two random unit normals; nearly opposite ones
/// (the interpolated normal passes near zero); or one grazing the light.
fn arb_ends() -> impl Strategy<Value = (Vec3, Vec3)> {
    prop_oneof![
        4 => (arb_unit(), arb_unit()),
        1 => (arb_unit(), arb_unit(), 0.0f32..0.05).prop_map(|(a, d, e)| {
            (a, (-a + d * e).normalize_or(Vec3::X))
        }),
        1 => (arb_unit(), -0.3f32..0.3).prop_map(|(a, e)| {
            // Close to the terminator of a light along (1, 1, 1).
            let l = Vec3::ONE.normalize();
            let b = (a - l * (a.dot(l) + e)).normalize_or(Vec3::Z);
            (a, b)
        }),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(
        std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(256)))]

    /// The bound holds: every pixel within `T` + the derived rounding.
    #[test]
    fn adaptive_stays_within_its_budget_of_exact(
        (a, b) in arb_ends(),
        light in prop_oneof![3 => arb_unit(), 1 => Just(Vec3::ONE.normalize())],
        shininess in prop_oneof![
            2 => 1u32..64, 2 => 64u32..1024, 1 => 1024u32..8192,
        ],
        real in prop::bool::ANY,
        w in 1usize..600,
        scale in prop_oneof![3 => Just(1.0f32), 1 => 0.01f32..100.0],
        t in prop::sample::select(vec![10u32, 25, DEFAULT_BUDGET, 100, 400, 1600]),
    ) {
        let s = shininess as f32 + if real { 0.5 } else { 0.0 };
        let lit = lighting(light, s);
        let mut sp = span(a, b, w, &lit);
        // Normals of any common length (the bound is scale-free).
        sp.n *= scale;
        sp.dn *= scale;
        prop_assert!(check(&lit, t, &sp).is_ok(), "{:?}: {}", sp, check(&lit, t, &sp).unwrap_err());
    }

    /// One bound over a triangle's spans is a floor for each span's own
    /// (`Placer::admissible_over`), and placing with it changes nothing:
    /// spans of one normal field `N(x, y) = n + dn·x + dy·y` (one `dn`),
    /// each from its own `x` and of its own width.
    #[test]
    fn a_bound_over_spans_is_a_floor_for_each_and_places_the_same(
        (a, b) in arb_ends(),
        dy in (-0.2f32..0.2, -0.2f32..0.2, -0.2f32..0.2),
        light in arb_unit(),
        shininess in prop_oneof![1u32..64, 64u32..2048],
        real in prop::bool::ANY,
        rows in prop::collection::vec((-40i32..40, 0usize..120), 1..12),
        t in prop::sample::select(vec![10u32, DEFAULT_BUDGET, 400]),
    ) {
        let lit = lighting(light, shininess as f32 + if real { 0.5 } else { 0.0 });
        let spans = field_spans((a, b), dy, &rows, &lit);
        let p = Placer::new(&lit, t);
        let floor = p.admissible_over(&spans);
        for s in &spans {
            let w = s.len();
            if w > 1 {
                let own = p.admissible(&Shape::new(&p, s), 0.0, (w - 1) as f64);
                prop_assert!(floor <= own, "floor {} > own bound {} of {:?}", floor, own, s);
            }
            let (mut with, mut without) = (Vec::new(), Vec::new());
            p.place_into_within(s, w, floor, &mut with);
            p.place_into(s, w, &mut without);
            prop_assert_eq!(with, without);
        }
    }

    /// The bound holds for a group's placement too: spans of one normal
    /// field in one strip of rows, each placed under the group's floor
    /// (`Placer::place_in_group`, uniform segments of `Placer::step`), are
    /// within `T` + the derived rounding at every pixel; and where the
    /// floor gives a step, every segment is at most the floor long (one
    /// pixel where the costs light every pixel). Under both backends'
    /// costs.
    #[test]
    fn a_groups_placement_stays_within_its_budget_of_exact(
        (a, b) in arb_ends(),
        dy in (-0.2f32..0.2, -0.2f32..0.2, -0.2f32..0.2),
        light in arb_unit(),
        shininess in prop_oneof![1u32..64, 64u32..2048],
        real in prop::bool::ANY,
        rows in prop::collection::vec((-40i32..40, 0usize..300), 1..12),
        t in prop::sample::select(vec![10u32, DEFAULT_BUDGET, 400]),
        costs in prop::sample::select(vec![Costs::SCALAR, Costs::LANES]),
    ) {
        let lit = lighting(light, shininess as f32 + if real { 0.5 } else { 0.0 });
        let spans = field_spans((a, b), dy, &rows, &lit);
        let m = Adaptive::with_costs(lit, t, costs);
        let p = m.placer();
        let groups: Vec<(&[Span], f64)> = p.floors(&spans).collect();
        // Rows 0..7 are one strip, rows 8..11 the next.
        prop_assert_eq!(groups.len(), spans.len().div_ceil(8));
        for (group, floor) in groups {
            for s in group {
                let mut buf = Vec::new();
                let segs = p.place_in_group(s, s.len(), floor, &mut buf);
                if let Some(l) = p.step(s.len(), floor) {
                    prop_assert!(l >= 1);
                    prop_assert_eq!(l == 1, p.every_pixel(floor));
                    for g in segs.iter() {
                        prop_assert!((g.b - g.a) as f64 <= floor, "{:?} longer than {}", g, floor);
                    }
                }
                let r = check_placed(&lit, t, s, segs, |px| m.shade_in_group(s, px, floor));
                prop_assert!(r.is_ok(), "{:?}: {}", s, r.unwrap_err());
            }
        }
    }

    /// The placement: endpoints from 0 to w − 1, strictly increasing (so the
    /// segments tile the span and share their ends), and the two pixels
    /// around the diffuse kink are endpoints.
    #[test]
    fn the_placement_tiles_the_span_and_brackets_the_kink(
        (a, b) in arb_ends(), light in arb_unit(), shininess in 1u32..2048, w in 0usize..800,
    ) {
        let lit = lighting(light, shininess as f32);
        let sp = span(a, b, w, &lit);
        let p = Placer::new(&lit, DEFAULT_BUDGET);
        let mut buf = Vec::new();
        // The raw endpoints are a placement themselves (not the fallback).
        let mut raw = Vec::new();
        prop_assert_eq!(p.place_into(&sp, w, &mut raw), raw.len());
        prop_assert_eq!(segshade_raster::Segments::listed(&raw).map(|s| s.width()), Some(w), "{:?}", raw);
        let segs = p.place(&sp, w, &mut buf);
        prop_assert_eq!(segs.width(), w);
        let ends: Vec<usize> = (0..segs.endpoints()).map(|k| segs.endpoint(k)).collect();
        prop_assert_eq!(ends.iter().map(|&e| e as u32).collect::<Vec<_>>(), raw);
        if w > 0 {
            prop_assert_eq!(ends[0], 0);
            prop_assert_eq!(*ends.last().unwrap(), w - 1);
        }
        prop_assert!(ends.windows(2).all(|e| e[0] < e[1]));
        for g in segs.iter() {
            prop_assert!(g.b > g.a);
        }
        let (n, dn) = (sp.n.as_dvec3(), sp.dn.as_dvec3());
        let l = lit.l().as_dvec3().normalize();
        let root = -n.dot(l) / dn.dot(l);
        if root.is_finite() && root > 0.0 && root < (w as f64 - 1.0) {
            for q in [root.floor() as usize, root.ceil() as usize] {
                prop_assert!(segs.is_endpoint(q), "kink at {} not bracketed: {:?}", root, ends);
            }
        }
    }
}

#[test]
fn segments_are_long_where_the_light_is_smooth_and_short_at_the_highlight() {
    // The same span at shininess 8 and 1024: the narrow highlight needs
    // more endpoints; a smooth, dim span needs few.
    let light = Vec3::new(0.0, 0.0, 1.0);
    let sp = |lit: &Lighting| {
        span(
            Vec3::new(-0.4, 0.0, 1.0).normalize(),
            Vec3::new(0.4, 0.0, 1.0).normalize(),
            400,
            lit,
        )
    };
    let count = |s: f32| {
        let lit = lighting(light, s);
        let mut buf = Vec::new();
        Placer::new(&lit, DEFAULT_BUDGET)
            .place(&sp(&lit), 400, &mut buf)
            .endpoints()
    };
    let (dull, sharp) = (count(8.0), count(1024.0));
    assert!(dull < 60, "{dull}");
    assert!(sharp > dull, "{sharp} vs {dull}");
    assert!(sharp < 400, "{sharp}");
    // A larger budget never needs more endpoints here.
    let lit = lighting(light, 1024.0);
    let mut buf = Vec::new();
    let coarse = Placer::new(&lit, 400)
        .place(&sp(&lit), 400, &mut buf)
        .endpoints();
    assert!(coarse < sharp, "{coarse} vs {sharp}");
}

#[test]
fn a_normal_through_zero_is_lit_at_every_pixel_around_it() {
    // Opposite normals: N passes through 0 at the span's middle (beyond
    // it, the normal faces away from light and viewer: one segment).
    let lit = lighting(Vec3::ONE, 32.0);
    let sp = span(Vec3::Z, -Vec3::Z, 101, &lit);
    let mut buf = Vec::new();
    let segs = Placer::new(&lit, DEFAULT_BUDGET).place(&sp, 101, &mut buf);
    assert!((45..=50).all(|i| segs.is_endpoint(i)), "{buf:?}");
}

#[test]
fn nan_and_infinite_spans_place_something_valid() {
    let lit = lighting(Vec3::ONE, 32.0);
    let p = Placer::new(&lit, DEFAULT_BUDGET);
    let mut buf = Vec::new();
    for v in [f32::NAN, f32::INFINITY, -1e30, 1e-40, 0.0] {
        let sp = Span {
            x1: 37,
            n: Vec3::new(v, 0.5, 0.5),
            dn: Vec3::new(0.01, v, 0.0),
            ..Span::default()
        };
        let segs = p.place(&sp, 37, &mut buf);
        assert_eq!(segs.width(), 37);
        assert_eq!(segs.endpoint(segs.endpoints() - 1), 36);
    }
}

/// A lighting built unchecked with an exponent outside `(0, MAX]` (as the
/// robustness harness builds them) breaks the bound's monotonicity in its
/// ranges, so the floor over a group must not be used there: the spans
/// below (from a fuzzed scene, `fuzz/regressions/triangles/`) were placed
/// differently under a group's floor than alone, and so differently for
/// different band splits.
#[test]
fn a_lighting_outside_the_bounds_domain_gets_no_floor() {
    let dn = Vec3::new(0.006_284_693_7, -0.026_558_677, 0.008_414_483);
    let spans = [
        (
            13,
            17,
            Vec3::new(0.501_777_95, -0.007_722_093_3, 0.582_165_24),
        ),
        (14, 17, Vec3::new(0.442_206_68, 0.244_021_97, 0.502_406_1)),
    ]
    .map(|(x0, x1, n)| Span {
        x0,
        x1,
        n,
        dn,
        ..Span::default()
    });
    for s in [-3.0f32, 0.0, f32::NAN] {
        let mut m = *Lighting::default().material();
        m.shininess = s;
        let dir = Vec3::ONE;
        let lit = Lighting::unchecked(dir, (dir + Vec3::Z).normalize(), m, None, 0.0);
        let p = Placer::new(&lit, 400);
        assert_eq!(p.admissible_over(&spans), 0.0, "s = {s}");
        for sp in &spans {
            let (mut with, mut without) = (Vec::new(), Vec::new());
            p.place_into_within(sp, sp.len(), p.admissible_over(&spans), &mut with);
            p.place_into(sp, sp.len(), &mut without);
            assert_eq!(with, without, "s = {s}");
        }
    }
    // The same spans under a valid lighting do get a floor.
    let p = Placer::new(&Lighting::default(), 400);
    assert!(p.admissible_over(&spans) > 0.0);
}

/// The backends' costs: under [`Costs::LANES`] a group of spans no wider
/// than [`Costs::narrow`] takes the one-pixel floor without a bound and is
/// lit at every pixel, a wider one takes its bound, and a floor below
/// [`Costs::pixels_below`] lights every pixel instead of stepping by 2 or
/// 4; [`Costs::SCALAR`] bounds every group and keeps those steps.
#[test]
fn the_costs_decide_which_groups_are_lit_at_every_pixel() {
    let lit = lighting(Vec3::ONE, 32.0);
    // Slowly turning, away from the highlight: a loose bound.
    let (a, b) = (
        Vec3::new(-0.3, -0.5, 0.8).normalize(),
        Vec3::new(-0.28, -0.5, 0.8).normalize(),
    );
    let lanes = Placer::with_costs(&lit, DEFAULT_BUDGET, Costs::LANES);
    let scalar = Placer::new(&lit, DEFAULT_BUDGET);
    assert_eq!(scalar.costs(), Costs::SCALAR);
    let narrow = Costs::LANES.narrow;
    let group = |w: usize| -> Vec<Span> {
        (0..3)
            .map(|y| Span {
                y,
                ..span(a, b, w, &lit)
            })
            .collect()
    };
    let thin = group(narrow);
    assert_eq!(lanes.floor_of(&thin), Placer::ONE_PIXEL);
    assert!(lanes.every_pixel(lanes.floor_of(&thin)));
    assert_eq!(lanes.step(narrow, Placer::ONE_PIXEL), Some(1));
    assert_eq!(scalar.floor_of(&thin), scalar.admissible_over(&thin));
    let wide = group(narrow + 1);
    assert!(lanes.admissible_over(&wide) > 1.0);
    assert_eq!(lanes.floor_of(&wide), lanes.admissible_over(&wide));
    // Steps of 2 and 4 under the scalar costs, every pixel under the lanes'.
    for (floor, step) in [(2.5, 2), (5.0, 4), (9.0, 8)] {
        assert_eq!(scalar.step(100, floor), Some(step));
        let every = floor < Costs::LANES.pixels_below as f64;
        assert_eq!(lanes.step(100, floor), Some(if every { 1 } else { step }));
        assert_eq!(lanes.every_pixel(floor), every);
        assert!(!scalar.every_pixel(floor));
    }
    // Below one pixel (or NaN) a group is placed span by span, whatever
    // the costs.
    for floor in [0.5, f64::NAN] {
        assert_eq!(lanes.step(100, floor), None);
        assert!(!lanes.every_pixel(floor));
    }
}
