//! SIMD `coarse(L)` against its scalar twin on whole triangles.
//!
//! Both light the same grid normals (the plane's unfused
//! `Span::plane_normal`), so a sample differs only as a SIMD Phong value
//! differs from the scalar one — by at most `twin_tolerance` (derived in
//! docs/method.md §3.5) — and a pixel is a convex combination of samples
//! (bilinear weights, or one sample), so it differs by at most the same
//! plus the fill's rounding (covered by that tolerance's 1e-3 level).
//! Depths follow the shared rule, so they are identical.

use glam::Vec3;
use proptest::prelude::*;
use segshade_raster::{Cull, RenderOptions, ScreenVertex, draw};
use segshade_scene::{Light, Lighting, Material, Viewer};
use segshade_simd::{Rsqrt, twin_tolerance, twin_tolerance_sample};
use segshade_testkit::local_lighting;

fn arb_unit() -> impl Strategy<Value = Vec3> {
    (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0)
        .prop_filter("non-zero", |(x, y, z)| x * x + y * y + z * z > 1e-3)
        .prop_map(|(x, y, z)| Vec3::new(x, y, z).normalize())
}

fn frames(
    lit: Lighting,
    l: u32,
    replicate: bool,
    r: Rsqrt,
    verts: &[ScreenVertex],
    tris: &[[u32; 3]],
    threads: usize,
) -> (segshade_raster::Frame, segshade_raster::Frame) {
    let o = RenderOptions {
        threads,
        intensity: true,
    };
    let scalar = match replicate {
        false => segshade_reference::Coarse::new(lit, l),
        true => segshade_reference::Coarse::replicate(lit, l),
    };
    let simd = segshade_simd::Coarse::with_rsqrt(lit, l, replicate, r);
    (
        draw(40, 40, verts, tris, Cull::None, &scalar, &o),
        draw(40, 40, verts, tris, Cull::None, &simd, &o),
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(
        std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(256)))]

    #[test]
    fn simd_coarse_is_within_the_twin_tolerance(
        p in prop::array::uniform6((-4.0f32..44.0, -4.0f32..44.0)),
        n in prop::array::uniform6(arb_unit()),
        light in arb_unit(), shininess in 1u32..256,
        l in prop::sample::select(vec![1u32, 2, 3, 4, 8]),
        replicate in any::<bool>(),
        r in prop::sample::select(Rsqrt::all()),
        threads in 1usize..3,
    ) {
        let lit = Lighting::new(light, Material::with_shininess(shininess as f32)).unwrap();
        let verts: Vec<ScreenVertex> = (0..6)
            .map(|k| ScreenVertex { x: p[k].0, y: p[k].1, z: 0.2 + 0.1 * k as f32, n: n[k] })
            .collect();
        let tris = [[0, 1, 2], [3, 4, 5]];
        let (a, b) = frames(lit, l, replicate, r, &verts, &tris, threads);
        prop_assert_eq!(&a.depth, &b.depth);
        let tol = twin_tolerance(r, &lit) / 255.0;
        let (ia, ib) = (a.intensity.unwrap(), b.intensity.unwrap());
        for (k, (x, y)) in ia.iter().zip(&ib).enumerate() {
            let d = (*x - *y).abs().max_element() as f64;
            prop_assert!(d <= tol, "pixel {}: {} vs {} ({} > {} levels)", k, x, y, d * 255.0, tol * 255.0);
        }
    }
}

/// Records, at every pixel a span of the frame `depth` shows, the largest
/// twin tolerance (levels) of the grid samples its value is made of.
struct Tolerances<'a> {
    lit: Lighting,
    l: u32,
    replicate: bool,
    r: Rsqrt,
    width: usize,
    depth: &'a [f32],
    out: std::sync::Mutex<Vec<f64>>,
}

impl segshade_raster::SpanShader for Tolerances<'_> {
    type Scratch = ();
    fn needs_depth_plane(&self) -> bool {
        true
    }
    fn shade_span(
        &self,
        s: &segshade_raster::Span,
        _: segshade_raster::SpanTarget<'_>,
        _: &mut (),
    ) {
        let l = self.l as i64;
        let mut out = self.out.lock().unwrap();
        for i in 0..s.len() {
            let k = s.y as usize * self.width + s.x0 as usize + i;
            if self.depth[k] != s.depth_at(i) {
                continue;
            }
            let (x, y) = (s.x0 as i64 + i as i64, s.y as i64);
            let (gx, gy) = (x.div_euclid(l) * l, y.div_euclid(l) * l);
            let corners: &[(i64, i64)] = if self.replicate {
                &[(0, 0)]
            } else {
                &[(0, 0), (l, 0), (0, l), (l, l)]
            };
            out[k] = corners
                .iter()
                .map(|&(ox, oy)| twin_tolerance_sample(self.r, &self.lit, s, (gx + ox, gy + oy)))
                .fold(0.0, f64::max);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(
        std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(256)))]

    /// Under a local lighting (a point light, a local viewer or both,
    /// seen by the default camera) each sample is within
    /// `twin_tolerance_sample` (docs/method.md §3.11) of the scalar one, so
    /// each pixel within the largest of its cell's.
    #[test]
    fn simd_coarse_is_within_the_local_twin_tolerance(
        p in prop::array::uniform6((-4.0f32..44.0, -4.0f32..44.0)),
        n in prop::array::uniform6(arb_unit()),
        dir in arb_unit(), radius in 1.3f32..5.0, point in any::<bool>(), local in any::<bool>(),
        shininess in prop_oneof![(1u32..=256).prop_map(|s| s as f32), 1.0f32..256.0],
        l in prop::sample::select(vec![1u32, 2, 3, 4, 8]),
        replicate in any::<bool>(),
        r in prop::sample::select(Rsqrt::all()),
        threads in 1usize..3,
    ) {
        let light = if point { Light::Point(dir * radius) } else { Light::Directional(dir) };
        let viewer = if local || !point { Viewer::Local } else { Viewer::Infinite };
        let lit = local_lighting(light, viewer, shininess);
        // Depths 0.95–0.99: view distances of about 1.9 to 9.
        let verts: Vec<ScreenVertex> = (0..6)
            .map(|k| ScreenVertex { x: p[k].0, y: p[k].1, z: 0.95 + 0.008 * k as f32, n: n[k] })
            .collect();
        let tris = [[0, 1, 2], [3, 4, 5]];
        let (a, b) = frames(lit, l, replicate, r, &verts, &tris, threads);
        prop_assert_eq!(&a.depth, &b.depth);
        let t = Tolerances { lit, l, replicate, r, width: 40, depth: &a.depth, out: std::sync::Mutex::new(vec![0.0; 1600]) };
        let _ = draw(40, 40, &verts, &tris, Cull::None, &t, &RenderOptions::default());
        let tol = t.out.into_inner().unwrap();
        let (ia, ib) = (a.intensity.unwrap(), b.intensity.unwrap());
        for (k, (x, y)) in ia.iter().zip(&ib).enumerate() {
            let d = (*x - *y).abs().max_element() as f64 * 255.0;
            prop_assert!(d <= tol[k], "pixel {}: {} vs {} ({} > {} levels)", k, x, y, d, tol[k]);
        }
    }
}

#[test]
fn simd_coarse_frames_do_not_depend_on_bands_or_threads() {
    let lit = Lighting::new(Vec3::new(1.0, 0.6, 1.0), Material::with_shininess(24.0)).unwrap();
    let v = |x, y, n: Vec3| ScreenVertex {
        x,
        y,
        z: 0.5,
        n: n.normalize(),
    };
    let verts = [
        v(2.0, 2.0, Vec3::new(-0.2, 0.1, 1.0)),
        v(38.0, 4.0, Vec3::new(0.2, 0.0, 1.0)),
        v(10.0, 39.0, Vec3::new(0.0, -0.2, 1.0)),
    ];
    for (l, rep) in [(4, false), (4, true), (3, false)] {
        let (_, one) = frames(lit, l, rep, Rsqrt::Newton, &verts, &[[0, 1, 2]], 1);
        for threads in [2, 3] {
            let (_, f) = frames(lit, l, rep, Rsqrt::Newton, &verts, &[[0, 1, 2]], threads);
            assert_eq!(
                f.color, one.color,
                "L {l} replicate {rep} threads {threads}"
            );
        }
    }
}
