//! Every SIMD method against its scalar twin, and against `exact`.
//!
//! One shared helper, [`run`], is the only way a SIMD shader is exercised
//! here (in the manner of BLAKE3's `test_compress_fn` and memchr's
//! `define_memchr_quickcheck!`): it shades spans through `shade_span`
//! without and with intensity capture, and through `shade_spans` on a
//! [`Band`] (the path of the triangle strategy), checks the depth rule on
//! each span (`segshade_testkit::check_row`), that the band's pixels
//! outside the spans are untouched (a shader could hand the band the wrong
//! span), and that the three paths agree, and returns the pixels.
//!
//! Tolerances: [`segshade_simd::twin_tolerance`] (derived in
//! `docs/method.md` §3.5); Flat and Gouraud compute exactly what the scalar
//! code computes: zero.

use glam::{DVec3, Vec3};
use proptest::prelude::*;
use segshade_raster::{Band, Span, SpanShader, quantize_rgb_f64};
use segshade_reference as scalar;
use segshade_reference::adaptive::Costs;
use segshade_reference::bounds;
use segshade_reference::pixels::intensities;
use segshade_scene::{Light, Lighting, Material, Viewer};
use segshade_simd::{
    Adaptive, Batch, Flat, Gouraud, Hermite, Hybrid, Phong, Rsqrt, SimdOptions,
    Strategy as Batching, twin_tolerance, twin_tolerance_local,
};
use segshade_testkit::{
    Row as Out, UNTOUCHED, check_row, local_lighting, placed_span, segments, span, widths,
};

/// A SIMD method and variant under test.
#[derive(Clone, Copy, Debug)]
enum Kind {
    Flat,
    Gouraud,
    /// Its rsqrt and batch width (the strategy is not used).
    Phong(SimdOptions),
    Hybrid(usize, SimdOptions),
    /// Checked for its paths, its range and its visibility only: no twin
    /// tolerance is derived for it.
    Hermite(usize, Rsqrt),
    /// A budget in hundredths of a level, and which groups are lit at every
    /// pixel ([`Costs::SCALAR`] places every group, so it reaches the
    /// placed paths on spans that [`Costs::LANES`] lights at every pixel).
    Adaptive(u32, SimdOptions, Costs),
}

/// Every variant: the three rsqrts × three batch widths for Phong; all 18
/// combinations for hybrid.
fn kinds(l: usize) -> Vec<Kind> {
    let mut k = vec![Kind::Flat, Kind::Gouraud];
    for r in Rsqrt::all() {
        for batch in [Batch::Four, Batch::Eight, Batch::Sixteen] {
            k.push(phong(r, batch));
            for strategy in [Batching::Span, Batching::Triangle] {
                let o = SimdOptions {
                    rsqrt: r,
                    batch,
                    strategy,
                };
                k.push(Kind::Hybrid(l, o));
                // Adaptive has no L: its budgets ride along the lengths.
                for c in [Costs::LANES, Costs::SCALAR] {
                    k.push(Kind::Adaptive([10, 50, 400, 1600][l % 4], o, c));
                }
            }
        }
    }
    k
}

/// SIMD Phong with the rsqrt `r` and `batch` lanes per batch.
fn phong(r: Rsqrt, batch: Batch) -> Kind {
    Kind::Phong(SimdOptions {
        rsqrt: r,
        batch,
        ..SimdOptions::default()
    })
}

impl Kind {
    fn rsqrt(self) -> Option<Rsqrt> {
        match self {
            Kind::Phong(o) | Kind::Hybrid(_, o) | Kind::Adaptive(_, o, _) => Some(o.rsqrt),
            _ => None,
        }
    }

    /// Largest difference from the scalar twin, in (float) levels.
    fn tolerance(self, lit: &Lighting) -> f64 {
        self.rsqrt().map_or(0.0, |r| twin_tolerance(r, lit))
    }
}

/// The depth of a band's pixels outside the spans (its colour is
/// [`UNTOUCHED`]).
const GUARD_DEPTH: f32 = -3.5;
/// Pixels of a band row on each side of its span.
const G: usize = 11;

/// Depth before shading of pixel `i` of span `k`: a pattern of nearer
/// pixels (rejected), farther ones (kept) and NaN (kept: NaN is never `<`,
/// but `z < NaN` is false too, so these stay), to exercise the masks.
fn masked(k: usize, i: usize) -> f32 {
    match (i * 7 + k * 3) % 5 {
        0 => -1.0,
        4 => f32::NAN,
        _ => f32::INFINITY,
    }
}

/// Depth before shading where every fragment passes.
fn open(_: usize, _: usize) -> f32 {
    f32::INFINITY
}

/// Depth before shading of pixel `i` of span `k`.
type Depth0 = fn(usize, usize) -> f32;

/// Shades `span` (span `k` of a test) through `shade_span` and checks the
/// depth rule on it.
fn direct<S: SpanShader>(s: &S, span: &Span, k: usize, capture: bool, depth0: Depth0) -> Out {
    let row = segshade_testkit::shade(s, span, |i| depth0(k, i), capture);
    if let Err(e) = check_row(span, |i| depth0(k, i), &row) {
        panic!("span {k} ({span:?}): {e}");
    }
    row
}

/// Shades all `spans` through `shade_spans` on one band, with guards
/// around every span: where they are when they lie on consecutive rows
/// from the first one's, each at `x0 ≥ G` (a local lighting's positions
/// depend on it), otherwise span `k` on row `k` at `x0 = G`.
fn banded<S: SpanShader>(s: &S, spans: &[Span], depth0: Depth0) -> Vec<Out> {
    let y0 = spans.first().map_or(0, |s| s.y);
    let keep = spans
        .iter()
        .enumerate()
        .all(|(k, s)| s.y == y0 + k as u32 && s.x0 as usize >= G);
    let placed: Vec<Span> = spans
        .iter()
        .enumerate()
        .map(|(k, s)| match keep {
            true => *s,
            false => Span {
                y: k as u32,
                x0: G as u32,
                x1: (G + s.len()) as u32,
                ..*s
            },
        })
        .collect();
    let y0 = if keep { y0 } else { 0 };
    let width = placed.iter().map(|s| s.x1 as usize).max().unwrap_or(0) + G;
    let rows = spans.len().max(1);
    let mut color = vec![UNTOUCHED; width * rows];
    let mut depth = vec![GUARD_DEPTH; width * rows];
    for (k, s) in placed.iter().enumerate() {
        for i in 0..s.len() {
            depth[k * width + s.x0 as usize + i] = depth0(k, i);
        }
    }
    {
        let mut band = Band::new(width, y0, &mut color, &mut depth);
        s.shade_spans(&placed, &mut band, &mut S::Scratch::default());
    }
    placed
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let row = k * width;
            let (w, x0) = (s.len(), s.x0 as usize);
            for i in (0..x0).chain(x0 + w..width) {
                assert_eq!(
                    color[row + i],
                    UNTOUCHED,
                    "band: colour written outside span {k}"
                );
                assert_eq!(depth[row + i].to_bits(), GUARD_DEPTH.to_bits());
            }
            Out {
                color: color[row + x0..row + x0 + w].to_vec(),
                depth: depth[row + x0..row + x0 + w].to_vec(),
                intensity: None,
            }
        })
        .collect()
}

/// The shared helper: every path of one shader over `spans`; returns the
/// captured run (colours, depths, intensities) of each span. The band path
/// must equal span-by-span shading, but for a shader that places a
/// triangle's spans by group (`adaptive`: one bound per strip of rows),
/// whose band path [`compare`] checks against its twin's instead.
fn paths<S: SpanShader>(s: &S, spans: &[Span], depth0: Depth0) -> Vec<Out> {
    paths_of(s, spans, depth0, true)
}

/// [`paths`], asserting the band path equal to span-by-span shading only
/// when `alone_is_banded`.
fn paths_of<S: SpanShader>(
    s: &S,
    spans: &[Span],
    depth0: Depth0,
    alone_is_banded: bool,
) -> Vec<Out> {
    let band = banded(s, spans, depth0);
    spans
        .iter()
        .enumerate()
        .map(|(k, span)| {
            let plain = direct(s, span, k, false, depth0);
            let cap = direct(s, span, k, true, depth0);
            assert_eq!(
                plain.color, cap.color,
                "capturing intensities changed the colours"
            );
            assert_eq!(bits(&plain.depth), bits(&cap.depth));
            if alone_is_banded {
                assert_eq!(
                    plain.color, band[k].color,
                    "shade_spans differs from shade_span"
                );
            }
            assert_eq!(bits(&plain.depth), bits(&band[k].depth));
            cap
        })
        .collect()
}

/// Runs the SIMD method `kind` over `spans` through [`paths`].
fn run(kind: Kind, lit: Lighting, spans: &[Span], depth0: Depth0) -> Vec<Out> {
    match kind {
        Kind::Flat => paths(&Flat::new(lit), spans, depth0),
        Kind::Gouraud => paths(&Gouraud::new(lit), spans, depth0),
        Kind::Phong(o) => paths(&Phong::with_options(lit, o), spans, depth0),
        Kind::Hybrid(l, o) => paths(&Hybrid::with_options(lit, l, o), spans, depth0),
        Kind::Hermite(l, r) => paths(&Hermite::with_rsqrt(lit, l, r), spans, depth0),
        Kind::Adaptive(t, o, c) => {
            paths_of(&Adaptive::with_costs(lit, t, o, c), spans, depth0, false)
        }
    }
}

/// The band path of SIMD `adaptive` and of its scalar twin: each groups a
/// triangle's spans by strip of rows, so their band colours are compared
/// with each other (the spans alone are compared by [`compare`]).
fn grouped(
    t: u32,
    o: SimdOptions,
    c: Costs,
    lit: Lighting,
    spans: &[Span],
) -> (Vec<Out>, Vec<Out>) {
    (
        banded(&Adaptive::with_costs(lit, t, o, c), spans, masked),
        banded(&scalar::Adaptive::with_costs(lit, t, c), spans, masked),
    )
}

/// The scalar twin of `kind` on each span (captured).
fn twin(kind: Kind, lit: Lighting, spans: &[Span]) -> Vec<Out> {
    let go = |k: usize, s: &Span| match kind {
        Kind::Flat => direct(&scalar::Flat::new(lit), s, k, true, masked),
        Kind::Gouraud => direct(&scalar::Gouraud::new(lit), s, k, true, masked),
        Kind::Phong(_) => direct(&scalar::Phong::new(lit), s, k, true, masked),
        Kind::Hybrid(l, _) => direct(&scalar::Hybrid::new(lit, l), s, k, true, masked),
        Kind::Hermite(l, _) => direct(&scalar::Hermite::new(lit, l), s, k, true, masked),
        Kind::Adaptive(t, _, c) => {
            direct(&scalar::Adaptive::with_costs(lit, t, c), s, k, true, masked)
        }
    };
    spans.iter().enumerate().map(|(k, s)| go(k, s)).collect()
}

fn bits(v: &[f32]) -> Vec<u32> {
    v.iter().map(|x| x.to_bits()).collect()
}

fn channels(c: u32) -> [i32; 4] {
    c.to_le_bytes().map(|b| b as i32)
}

/// Identical depths and colours within `levels` per channel, for span `k`
/// (`what` names the path in the message).
fn same_within(
    kind: Kind,
    what: &str,
    k: usize,
    a: &Out,
    b: &Out,
    levels: i32,
) -> Result<(), TestCaseError> {
    prop_assert_eq!(
        bits(&a.depth),
        bits(&b.depth),
        "{:?} {} {}: depths",
        kind,
        what,
        k
    );
    for i in 0..a.color.len() {
        let (x, y) = (channels(a.color[i]), channels(b.color[i]));
        let d = (0..4).map(|c| (x[c] - y[c]).abs()).max().unwrap_or(0);
        prop_assert!(
            d <= levels,
            "{:?} {} {} pixel {}: {:?} vs {:?} (tolerance {})",
            kind,
            what,
            k,
            i,
            x,
            y,
            levels
        );
    }
    Ok(())
}

/// SIMD against scalar: identical depths (so identical visibility), colours
/// within `⌊tol⌋ + 1` levels (exactly equal when `tol = 0`), intensities within `tol`.
fn compare(kind: Kind, lit: Lighting, spans: &[Span]) -> Result<(), TestCaseError> {
    let tol = kind.tolerance(&lit);
    let levels = if tol == 0.0 {
        0
    } else {
        tol.floor() as i32 + 1
    };
    if let Kind::Adaptive(t, o, c) = kind {
        let (a, b) = grouped(t, o, c, lit, spans);
        for (k, (a, b)) in a.iter().zip(&b).enumerate() {
            same_within(kind, "band span", k, a, b, levels)?;
        }
    }
    for (k, (a, b)) in run(kind, lit, spans, masked)
        .iter()
        .zip(twin(kind, lit, spans))
        .enumerate()
    {
        same_within(kind, "span", k, a, &b, levels)?;
        for i in 0..a.color.len() {
            let (fa, fb) = (
                a.intensity.as_ref().unwrap()[i],
                b.intensity.as_ref().unwrap()[i],
            );
            let df = ((fa - fb).abs().max_element() * 255.0) as f64;
            prop_assert!(
                df <= tol.max(1e-3),
                "{:?} span {} pixel {}: intensity {} vs {}",
                kind,
                k,
                i,
                fa,
                fb
            );
        }
    }
    Ok(())
}

fn lighting(light: Vec3, shininess: f32) -> Lighting {
    Lighting::new(light, Material::with_shininess(shininess)).expect("a valid lighting")
}

/// Normal pairs: smooth, across the highlight, grazing, opposite, degenerate.
fn pairs() -> Vec<(Vec3, Vec3)> {
    vec![
        (
            Vec3::new(-0.3, 0.1, 0.95).normalize(),
            Vec3::new(0.5, 0.6, 0.6).normalize(),
        ),
        (
            Vec3::new(0.9, -0.2, 0.1).normalize(),
            Vec3::new(-0.7, 0.7, 0.1).normalize(),
        ),
        (Vec3::X, -Vec3::X),
        (Vec3::new(0.0, 0.3, -0.9), Vec3::new(0.2, 0.9, 0.4)),
        (Vec3::ZERO, Vec3::ZERO),
        (Vec3::new(1e-13, 0.0, 0.0), Vec3::new(0.0, 1e-13, 0.0)),
    ]
}

#[test]
fn every_simd_method_matches_its_scalar_twin_on_the_boundary_list() {
    for shininess in [1.0, 32.0, 7.5, 1024.0] {
        let lit = lighting(Vec3::ONE, shininess);
        for l in [1usize, 2, 3, 4, 5, 8, 16, 24] {
            for kind in kinds(l) {
                let spans: Vec<Span> = widths(l)
                    .into_iter()
                    .flat_map(|w| pairs().into_iter().map(move |(a, b)| (a, b, w)))
                    .map(|(a, b, w)| span(a, b, w, &lit))
                    .collect();
                if let Err(e) = compare(kind, lit, &spans) {
                    panic!("shininess {shininess}, L = {l}: {e}");
                }
            }
        }
    }
}

/// Phong lights each lane with the same operations whatever its batch
/// width, so on a build whose `f32x16` rsqrt is the estimate (no AVX-512:
/// two ymm or four xmm halves) `b4` and `b16` give `b8`'s frame, bit for
/// bit: spans of every width around the 8- and 16-pixel batches, integer
/// and real exponents.
#[cfg(not(all(target_feature = "avx512f", target_feature = "avx512vl")))]
#[test]
fn every_phong_batch_width_gives_the_same_frame() {
    for shininess in [32.0, 31.7] {
        let lit = lighting(Vec3::new(1.0, 0.4, 1.0), shininess);
        let spans: Vec<Span> = (0..70)
            .map(|w| {
                span(
                    Vec3::new(-0.4, 0.2, 0.9).normalize(),
                    Vec3::new(0.5, 0.3, 0.8).normalize(),
                    w,
                    &lit,
                )
            })
            .collect();
        for r in Rsqrt::all() {
            let want = run(phong(r, Batch::Eight), lit, &spans, masked);
            for batch in [Batch::Four, Batch::Sixteen] {
                let got = run(phong(r, batch), lit, &spans, masked);
                for (k, (a, b)) in got.iter().zip(&want).enumerate() {
                    assert_eq!(a.color, b.color, "{r:?} {batch:?} s {shininess}, span {k}");
                }
            }
        }
    }
}

#[test]
fn flat_and_gouraud_are_bit_exact_and_newton_phong_is_within_a_level() {
    // The tolerance model's own values at the default shininess.
    let lit = lighting(Vec3::ONE, 32.0);
    assert_eq!(Kind::Flat.tolerance(&lit), 0.0);
    assert_eq!(Kind::Gouraud.tolerance(&lit), 0.0);
    assert!(phong(Rsqrt::Newton, Batch::Eight).tolerance(&lit) < 0.01);
    assert!(phong(Rsqrt::Sqrt, Batch::Eight).tolerance(&lit) < 0.01);
    // The raw estimate at n_s = 32: ~1.6 levels.
    let est = phong(Rsqrt::Estimate, Batch::Eight).tolerance(&lit);
    assert!(est > 1.0 && est < 2.0, "{est}");
}

fn arb_unit() -> impl Strategy<Value = Vec3> {
    (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0)
        .prop_filter("non-zero", |(x, y, z)| x * x + y * y + z * z > 1e-3)
        .prop_map(|(x, y, z)| Vec3::new(x, y, z).normalize())
}

fn arb_vec3() -> impl Strategy<Value = Vec3> {
    let f = prop_oneof![
        8 => -1.0f32..1.0,
        1 => Just(f32::NAN),
        1 => Just(f32::INFINITY),
        1 => Just(f32::NEG_INFINITY),
        1 => Just(-1e30f32),
        1 => Just(1e-40f32),
        1 => Just(0.0f32),
    ];
    (f.clone(), f.clone(), f).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

fn arb_variant() -> impl Strategy<Value = SimdOptions> {
    (
        prop::sample::select(Rsqrt::all()),
        prop::sample::select(vec![Batch::Four, Batch::Eight, Batch::Sixteen]),
        prop::sample::select(vec![Batching::Span, Batching::Triangle]),
    )
        .prop_map(|(rsqrt, batch, strategy)| SimdOptions {
            rsqrt,
            batch,
            strategy,
        })
}

fn max_diff(a: DVec3, b: DVec3) -> f64 {
    (a - b).abs().max_element()
}

/// The exact intensities of `s`, and the SIMD method's captured run.
fn against_exact(kind: Kind, lit: Lighting, s: &Span) -> (Vec<DVec3>, Out) {
    let exact = intensities(&scalar::Exact::new(lit), s);
    let mut out = run(kind, lit, std::slice::from_ref(s), open);
    (exact, out.remove(0))
}

proptest! {
    // PROPTEST_CASES=10000 for the long run; 256 by default.
    #![proptest_config(ProptestConfig::with_cases(
        std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(256)))]

    /// (a) Against exact on spans between unit normals: hybrid(L) within
    /// the shared derived bound of each segment (interpolation `h²/8·max|I''|`
    /// or the kink bound, plus `f32` rounding: `segshade_reference::bounds`),
    /// plus the rsqrt term of the variant; phong within its rounding bound
    /// plus the rsqrt term. Checked on the float intensity and on the 8-bit
    /// colour (`⌊255·bound⌋ + 1` levels).
    #[test]
    fn simd_errors_against_exact_stay_within_the_derived_bounds(
        a in arb_unit(), b in arb_unit(), light in arb_unit(),
        // Integer exponents (squaring) and real ones (the vector power).
        shininess in prop_oneof![(1u32..=1024).prop_map(|s| s as f32), 1.0f32..1024.0],
        w in 0usize..4096,
        l in prop::sample::select(vec![1usize, 2, 3, 4, 8, 16, 32]),
        o in arb_variant(),
    ) {
        let lit = lighting(light, shininess);
        let s = span(a, b, w, &lit);
        for kind in [Kind::Phong(o), Kind::Hybrid(l, o)] {
            let extra = kind.tolerance(&lit) / 255.0;
            let (exact, out) = against_exact(kind, lit, &s);
            let it = out.intensity.as_ref().unwrap();
            let bound_at = |i: usize, seg: (usize, usize)| match kind {
                Kind::Hybrid(..) => bounds::hybrid_segment(&lit, &s, seg.0, seg.1),
                _ => bounds::phong(&lit, &s, i),
            } + extra;
            let check = |i: usize, bound: f64| -> Result<(), TestCaseError> {
                let e = max_diff(it[i].as_dvec3(), exact[i]);
                prop_assert!(e <= bound, "{:?} pixel {} of {}: {} > {} levels", kind, i, w, e * 255.0, bound * 255.0);
                let (x, y) = (channels(out.color[i]), channels(quantize_rgb_f64(exact[i])));
                let d = (0..3).map(|c| (x[c] - y[c]).abs()).max().unwrap();
                prop_assert!(d as f64 <= (bound * 255.0).floor() + 1.0, "{:?} pixel {}: {} levels", kind, i, d);
                Ok(())
            };
            if w == 0 {
                continue;
            }
            // Segments as the method places them: from 0 in steps of L, the
            // last one ending at w − 1 (for phong: every pixel its own).
            let step = match kind { Kind::Hybrid(l, _) => l, _ => 1 };
            for (p, q) in segments(w, step) {
                for i in p..=q {
                    check(i, bound_at(i, (p, q)))?;
                }
            }
        }
    }

    /// (b), (c) Any span, NaN and infinite values, zero and opposite normals,
    /// any shininess: every SIMD method writes nothing outside the span
    /// (the helper's guards), agrees across its paths, writes opaque pixels
    /// with finite intensities in [0, 1] — and keeps scalar visibility.
    #[test]
    fn any_span_stays_in_bounds_and_finite(
        n in arb_vec3(), dn in arb_vec3(), c in arb_vec3(), dc in arb_vec3(),
        z in prop_oneof![Just(0.2f32), Just(f32::NAN), Just(f32::INFINITY), -2.0f32..2.0],
        dz in prop_oneof![Just(f32::NAN), -0.01f32..0.01],
        w in 0usize..200, shininess in prop_oneof![1.0f32..1024.0, Just(32.0f32), Just(0.5f32)],
        l in 1usize..40, o in arb_variant(),
    ) {
        let lit = lighting(Vec3::new(1.0, 1.0, 1.0), shininess);
        let s = Span { y: 0, x0: 0, x1: w as u32, z, dz, n, dn, c, dc, ..Span::default() };
        for kind in [Kind::Flat, Kind::Gouraud, Kind::Phong(o), Kind::Hybrid(l, o), Kind::Hermite(l, o.rsqrt), Kind::Adaptive(50, o, Costs::LANES), Kind::Adaptive(50, o, Costs::SCALAR)] {
            let simd = run(kind, lit, std::slice::from_ref(&s), masked);
            let twin = twin(kind, lit, std::slice::from_ref(&s));
            prop_assert_eq!(bits(&simd[0].depth), bits(&twin[0].depth), "{:?}: visibility", kind);
        }
    }

    /// Several spans of one band through the triangle strategy (endpoints of
    /// all spans lit together) agree with span-by-span shading, and with the
    /// scalar twin, for random span lengths.
    #[test]
    fn collected_spans_match_span_by_span(
        a in arb_unit(), b in arb_unit(),
        ws in prop::collection::vec(0usize..300, 1..12),
        l in prop::sample::select(vec![1usize, 2, 4, 5, 8, 16]),
        o in arb_variant(),
    ) {
        let lit = lighting(Vec3::ONE, 32.0);
        let spans: Vec<Span> = ws.iter().map(|&w| span(a, b, w, &lit)).collect();
        compare(Kind::Hybrid(l, o), lit, &spans)?;
        // Hermite: the band path (triangle-wide batches) equals span by
        // span (`paths` asserts it) and keeps the twin's visibility.
        let l32 = [l, 32][ws.len() % 2];
        let her = run(Kind::Hermite(l32, o.rsqrt), lit, &spans, masked);
        for (a, b) in her.iter().zip(&twin(Kind::Hermite(l32, o.rsqrt), lit, &spans)) {
            prop_assert_eq!(bits(&a.depth), bits(&b.depth));
        }
        for c in [Costs::LANES, Costs::SCALAR] {
            compare(Kind::Adaptive(50 * l as u32, o, c), lit, &spans)?;
        }
    }
}

/// SIMD against scalar under a local lighting: identical depths, colours
/// within `⌊tol⌋ + 1` levels and intensities within `tol`, pixel by pixel,
/// where `tol` is [`twin_tolerance_local`] at the pixel for phong and the
/// larger of its segment's two endpoints' for the hybrid (its fill is a
/// convex combination of theirs).
fn compare_local(kind: Kind, lit: Lighting, spans: &[Span]) -> Result<(), TestCaseError> {
    let (r, l) = match kind {
        Kind::Phong(o) => (o.rsqrt, 1),
        Kind::Hybrid(l, o) => (o.rsqrt, l),
        _ => unreachable!("only phong and hybrid shade a local lighting"),
    };
    for (k, (a, b)) in run(kind, lit, spans, masked)
        .iter()
        .zip(twin(kind, lit, spans))
        .enumerate()
    {
        let s = &spans[k];
        prop_assert_eq!(
            bits(&a.depth),
            bits(&b.depth),
            "{:?} span {}: depths",
            kind,
            k
        );
        let at = |i: usize| twin_tolerance_local(r, &lit, s, i);
        for (p, q) in segments(a.color.len(), l) {
            let tol = at(p).max(at(q)) + 1e-3;
            for i in p..=q {
                let (x, y) = (channels(a.color[i]), channels(b.color[i]));
                let d = (0..4).map(|c| (x[c] - y[c]).abs()).max().unwrap_or(0);
                prop_assert!(
                    d as f64 <= tol.floor() + 1.0,
                    "{:?} span {} pixel {}: {:?} vs {:?} (tolerance {})",
                    kind,
                    k,
                    i,
                    x,
                    y,
                    tol
                );
                let (fa, fb) = (
                    a.intensity.as_ref().unwrap()[i],
                    b.intensity.as_ref().unwrap()[i],
                );
                let df = ((fa - fb).abs().max_element() * 255.0) as f64;
                prop_assert!(
                    df <= tol,
                    "{:?} span {} pixel {}: intensity {} vs {} (tolerance {})",
                    kind,
                    k,
                    i,
                    fa,
                    fb,
                    tol
                );
            }
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(
        std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(256)))]

    /// Local lightings (a point light in a shell around the unit ball, a
    /// local viewer, or both): SIMD phong and every hybrid variant against
    /// the scalar twin, on spans of one band placed in a frame of the
    /// default camera, through all three paths (`run` checks they agree).
    #[test]
    fn local_lightings_match_the_scalar_twin(
        a in arb_unit(), b in arb_unit(), dir in arb_unit(), r in 1.3f32..5.0,
        point in any::<bool>(), local in any::<bool>(),
        shininess in prop_oneof![(1u32..=512).prop_map(|s| s as f32), 1.0f32..512.0],
        ws in prop::collection::vec(0usize..256, 1..6), x0 in (G as u32)..200, y in 0u32..250,
        d0 in 2.2f32..3.8, d1 in 2.2f32..3.8,
        l in prop::sample::select(vec![1usize, 2, 3, 4, 8, 16, 32]),
        o in arb_variant(),
    ) {
        let light = if point { Light::Point(dir * r) } else { Light::Directional(dir) };
        let viewer = if local || !point { Viewer::Local } else { Viewer::Infinite };
        let lit = local_lighting(light, viewer, shininess);
        // Consecutive rows, so that the band path keeps them where they are.
        let spans: Vec<Span> = ws
            .iter()
            .enumerate()
            .map(|(k, &w)| placed_span(a, b, w, x0, y + k as u32, (d0, d1), &lit))
            .collect();
        compare_local(Kind::Phong(o), lit, &spans)?;
        compare_local(Kind::Hybrid(l, o), lit, &spans)?;
    }
}

#[test]
fn the_estimate_is_measurably_worse_than_newton_at_high_shininess() {
    // Not a bound but a sanity check that the variants differ as derived:
    // at n_s = 1024 the raw estimate moves some pixel by several levels
    // from the scalar reference; Newton by at most one.
    let lit = lighting(Vec3::ONE, 1024.0);
    let s = span(
        Vec3::new(0.2, 0.3, 0.9).normalize(),
        Vec3::new(0.5, 0.4, 0.75).normalize(),
        600,
        &lit,
    );
    let worst = |r: Rsqrt| {
        let a = run(
            phong(r, Batch::Eight),
            lit,
            std::slice::from_ref(&s),
            masked,
        )
        .remove(0);
        let b = twin(phong(r, Batch::Eight), lit, std::slice::from_ref(&s)).remove(0);
        a.color
            .iter()
            .zip(&b.color)
            .map(|(&x, &y)| {
                let (x, y) = (channels(x), channels(y));
                (0..3).map(|c| (x[c] - y[c]).abs()).max().unwrap()
            })
            .max()
            .unwrap()
    };
    assert!(worst(Rsqrt::Newton) <= 1);
    assert!(worst(Rsqrt::Sqrt) <= 1);
    assert!(worst(Rsqrt::Estimate) >= 2, "{}", worst(Rsqrt::Estimate));
}
