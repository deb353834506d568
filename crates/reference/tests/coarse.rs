//! `coarse(L)` and `coarse(L)@replicate` against their definitions: each
//! pixel within its derived bound of exact (`bounds::coarse_pixel`,
//! docs/method.md §3.8) on random triangles, grid samples lit once per
//! triangle, and the same pixels whatever the bands and threads.

use glam::{DVec3, Vec3};
use proptest::prelude::*;
use segshade_raster::setup::setup;
use segshade_raster::{Cull, RenderOptions, ScreenVertex, Span, draw};
use segshade_reference::coarse::{CoarseScratch, intensities};
use segshade_reference::pixels::intensities as exact_intensities;
use segshade_reference::{Coarse, Exact, bounds};
use segshade_scene::{Lighting, Material};

fn arb_unit() -> impl Strategy<Value = Vec3> {
    (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0)
        .prop_filter("non-zero", |(x, y, z)| x * x + y * y + z * z > 1e-3)
        .prop_map(|(x, y, z)| Vec3::new(x, y, z).normalize())
}

fn vertex(p: (f32, f32), n: Vec3) -> ScreenVertex {
    ScreenVertex {
        x: p.0,
        y: p.1,
        z: 0.5,
        n,
    }
}

/// The spans of one triangle in an image of `size²`.
fn spans(v: &[ScreenVertex; 3], size: u32) -> Vec<Span> {
    let mut out = Vec::new();
    if let Ok(t) = setup(v, size, size, Cull::None, None) {
        t.spans_in(0..size, &mut out);
    }
    out
}

fn max_diff(a: DVec3, b: DVec3) -> f64 {
    (a - b).abs().max_element()
}

/// The largest error of `m` against exact over the spans, and the pixels
/// breaking `bounds::coarse_pixel`.
fn check(lit: &Lighting, m: &Coarse, spans: &[Span]) -> Result<(), String> {
    let mut sc = CoarseScratch::default();
    for s in spans {
        let got = intensities(m, s, &mut sc);
        let want = exact_intensities(&Exact::new(*lit), s);
        for i in 0..s.len() {
            let b = bounds::coarse_pixel(lit, s, i, m.spacing(), m.is_replicate());
            let e = max_diff(got[i], want[i]);
            if e > b {
                return Err(format!(
                    "{m:?} pixel ({}, {}): {} > {} levels",
                    s.x0 as usize + i,
                    s.y,
                    e * 255.0,
                    b * 255.0
                ));
            }
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(
        std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(256)))]

    /// Every pixel of a random triangle (in a 40² image, so that a case
    /// stays cheap) within its derived bound, for both variants.
    #[test]
    fn coarse_stays_within_its_derived_bound(
        p in prop::array::uniform3((-4.0f32..44.0, -4.0f32..44.0)),
        n in prop::array::uniform3(arb_unit()),
        light in arb_unit(), shininess in 1u32..256,
        l in prop::sample::select(vec![1u32, 2, 4, 8]),
    ) {
        let lit = Lighting::new(light, Material::with_shininess(shininess as f32)).unwrap();
        let v = [0, 1, 2].map(|k| vertex(p[k], n[k]));
        let spans = spans(&v, 40);
        for m in [Coarse::new(lit, l), Coarse::replicate(lit, l)] {
            if let Err(e) = check(&lit, &m, &spans) {
                prop_assert!(false, "{}", e);
            }
        }
    }
}

fn lighting(s: f32) -> Lighting {
    Lighting::new(Vec3::new(1.0, 0.6, 1.0), Material::with_shininess(s)).unwrap()
}

/// A gently curved triangle of about 1250 pixels.
fn smooth() -> [ScreenVertex; 3] {
    [
        vertex((2.0, 2.0), Vec3::new(-0.2, 0.1, 1.0).normalize()),
        vertex((52.0, 4.0), Vec3::new(0.2, 0.0, 1.0).normalize()),
        vertex((10.0, 54.0), Vec3::new(0.0, -0.2, 1.0).normalize()),
    ]
}

#[test]
fn the_bound_is_not_vacuous_and_can_fail() {
    // On a smooth triangle the bilinear bound at L = 4 is below two levels
    // at nine pixels in ten (the rest lie where a kink may cross a cell),
    // and the replicated samples (first order) break it: the property
    // above can fail.
    let lit = lighting(16.0);
    let spans = spans(&smooth(), 64);
    let mut b: Vec<f64> = spans
        .iter()
        .flat_map(|s| (0..s.len()).map(move |i| (s, i)))
        .map(|(s, i)| bounds::coarse_pixel(&lit, s, i, 4, false))
        .collect();
    b.sort_by(f64::total_cmp);
    let p90 = b[b.len() * 9 / 10];
    assert!(p90 < 2.0 / 255.0, "{}", p90 * 255.0);
    let mut sc = CoarseScratch::default();
    let broken = spans.iter().any(|s| {
        let got = intensities(&Coarse::replicate(lit, 4), s, &mut sc);
        let want = exact_intensities(&Exact::new(lit), s);
        (0..s.len()).any(|i| max_diff(got[i], want[i]) > bounds::coarse_pixel(&lit, s, i, 4, false))
    });
    assert!(broken);
}

#[test]
fn each_grid_sample_is_lit_once_per_triangle() {
    // Samples lit: the grid points of the cells the triangle's pixels touch,
    // each once — about A/L² plus the rim — not once per span.
    let lit = lighting(32.0);
    let spans = spans(&smooth(), 64);
    let pixels: usize = spans.iter().map(Span::len).sum();
    for l in [2u32, 4, 8] {
        let mut sc = CoarseScratch::default();
        for s in &spans {
            intensities(&Coarse::new(lit, l), s, &mut sc);
        }
        // The grid points needed, counted directly.
        let mut need = std::collections::BTreeSet::new();
        for s in &spans {
            let gy = s.y / l * l;
            for x in s.x0..s.x1 {
                let gx = x / l * l;
                for (dx, dy) in [(0, 0), (l, 0), (0, l), (l, l)] {
                    need.insert((gx + dx, gy + dy));
                }
            }
        }
        assert_eq!(sc.lit, need.len() as u64, "L = {l}");
        let per_pixel = sc.lit as f64 / pixels as f64;
        assert!(
            per_pixel < 2.5 / (l * l) as f64 + 0.05,
            "L = {l}: {per_pixel}"
        );
    }
}

#[test]
fn frames_are_the_same_for_every_band_and_thread_count() {
    // Bands of one row (each span alone, a fresh scratch per band) against
    // whole-frame bands, one to three threads, with and without capture
    // (which changes the band size).
    let lit = lighting(24.0);
    let t = smooth();
    let mut verts = t.to_vec();
    verts.extend([
        vertex((52.0, 4.0), Vec3::new(0.2, 0.0, 1.0).normalize()),
        vertex((60.0, 60.0), Vec3::new(0.3, -0.3, 1.0).normalize()),
        vertex((10.0, 54.0), Vec3::new(0.0, -0.2, 1.0).normalize()),
    ]);
    let tris = [[0, 1, 2], [3, 4, 5]];
    for m in [
        Coarse::new(lit, 4),
        Coarse::replicate(lit, 4),
        Coarse::new(lit, 3),
    ] {
        let frame = |threads, intensity| {
            let o = RenderOptions { threads, intensity };
            draw(64, 64, &verts, &tris, Cull::None, &m, &o)
        };
        let one = frame(1, false);
        for threads in [1, 2, 3] {
            for capture in [false, true] {
                assert_eq!(
                    frame(threads, capture).color,
                    one.color,
                    "{m:?} {threads} {capture}"
                );
            }
        }
        // Span by span with a fresh scratch, as a band of one row would.
        for s in spans(&t, 64) {
            let a = intensities(&m, &s, &mut CoarseScratch::default());
            let mut shared = CoarseScratch::default();
            for r in spans(&t, 64).iter().filter(|r| r.y <= s.y) {
                intensities(&m, r, &mut shared);
            }
            assert_eq!(a, intensities(&m, &s, &mut shared));
        }
    }
}
