//! Crashes and wrong results the harness found, each pinned in the
//! smallest form that shows it (the fuzz inputs themselves are replayed
//! from `fuzz/regressions/` by `corpus.rs`).

use glam::Vec3;
use segshade::seam::{Cull, ScreenVertex};
use segshade::{Backend, Figure, Method, RenderOptions, Scene};

fn vertex(x: f32, y: f32) -> ScreenVertex {
    ScreenVertex {
        x,
        y,
        z: 0.5,
        n: Vec3::Z,
    }
}

/// Found by the `triangles` target: with more than one thread the pipeline
/// bins triangles by band with `(r1 − 1) / rows`, and a triangle that is
/// drawn (inside the image, non-zero area) but covers no row of pixel
/// centres at the top of the image has `r1 = 0`: a subtraction overflow
/// (debug) or a bin index out of range (release).
#[test]
fn a_triangle_above_the_first_row_centre_draws_on_several_threads() {
    let verts = [
        vertex(0.0, 0.1),
        vertex(10.0, 0.1),
        vertex(5.0, 0.4),
        vertex(0.0, 2.0),
        vertex(9.0, 9.0),
    ];
    let tris = [[0, 1, 2], [0, 4, 3]];
    let shader = segshade_reference::Phong::new(segshade::Lighting::default());
    let one = segshade::seam::draw(
        16,
        16,
        &verts,
        &tris,
        Cull::None,
        &shader,
        &RenderOptions::default(),
    );
    for threads in [2, 3, 8] {
        let options = RenderOptions {
            threads,
            intensity: false,
        };
        let many = segshade::seam::draw(16, 16, &verts, &tris, Cull::None, &shader, &options);
        assert!(many == one, "{threads} threads gave another frame");
    }
    assert_eq!(one.stats.drawn, 2);
}

/// Found by the span harness (and by `segshade compare` on the default
/// 1024² teapot): scalar hybrid's colours changed when intensities were
/// captured, because the capture quantised `levels · (1/255)` instead of
/// `levels`, which rounds the other way on ties.
#[test]
fn capturing_intensities_does_not_change_hybrid_colours() {
    let scene = Scene::new(&Figure::Teapot.mesh(1000), 1024, 32.0).unwrap();
    for l in [2, 8] {
        let m = Method::Hybrid(l);
        let plain = segshade::render(
            &scene,
            m,
            Backend::Scalar,
            &RenderOptions {
                threads: 2,
                intensity: false,
            },
        )
        .unwrap();
        let options = RenderOptions {
            threads: 2,
            intensity: true,
        };
        let captured = segshade::render(&scene, m, Backend::Scalar, &options).unwrap();
        let differ = (0..plain.color.len())
            .filter(|&i| plain.color[i] != captured.color[i])
            .count();
        assert_eq!(differ, 0, "{m}: {differ} pixels changed");
    }
}

/// Found by the `span` target once the SIMD backend landed: with shininess
/// 0.5 and `N·H` ≈ 0 (normal `−(1, 1, 1)`, light `−x`), SIMD and scalar
/// Phong differed by 0.014 level, ten times the SIMD twin tests' tolerance,
/// which is derived for shininess ≥ 1. Not a bug in either: `x^s` for
/// `s < 1` has an infinite slope at 0, so the backends' different rounding
/// of the dot product (an ulp or so, with or without FMA) is amplified to
/// `ulp^s`. The bound that does hold is Hölder's, `|a^s − b^s| ≤ |a − b|^s`,
/// with `|a − b| ≤ 8ε` for the two roundings of `N̂·H` (unit vectors): at
/// most `255·ks·(8ε)^s` levels apart; the harness compares backends only
/// for `s ≥ 1`.
#[test]
fn below_shininess_1_backends_differ_by_a_hoelder_bound() {
    use segshade::seam::{Span, SpanShader, SpanTarget};
    use segshade::shaders::{ShaderVisitor, with_shader};
    struct One<'a>(&'a Span);
    impl ShaderVisitor for One<'_> {
        type Output = Vec<(u32, Vec3)>;
        fn visit<S: SpanShader>(self, shader: &S) -> Self::Output {
            let n = self.0.len();
            let (mut c, mut d, mut i) = (vec![0; n], vec![f32::INFINITY; n], vec![Vec3::ZERO; n]);
            let target = SpanTarget {
                color: &mut c,
                depth: &mut d,
                intensity: Some(&mut i),
            };
            shader.shade_span(self.0, target, &mut S::Scratch::default());
            c.into_iter().zip(i).collect()
        }
    }
    let v = Vec3::splat(-8.0);
    let span = Span {
        y: 0,
        x0: 0,
        x1: 43,
        z: -0.25,
        dz: -8.0,
        n: v,
        dn: v,
        c: v,
        dc: v,
        ..Span::default()
    };
    for s in [0.25f32, 0.5, 0.9] {
        let lit = segshade::Lighting::new(-Vec3::X, segshade::Material::with_shininess(s))
            .expect("a valid lighting");
        let scalar = with_shader(Method::Phong, Backend::Scalar, &lit, One(&span)).unwrap();
        let bound = 255.0 * 0.5 * (8.0 * f32::EPSILON as f64).powf(s as f64);
        for b in Backend::ALL.into_iter().filter(|b| *b != Backend::Scalar) {
            let other = with_shader(Method::Phong, b, &lit, One(&span)).unwrap();
            for ((ca, ia), (cb, ib)) in other.iter().zip(&scalar) {
                let d = ((*ia - *ib).abs().max_element() * 255.0) as f64;
                assert!(
                    d <= bound,
                    "{b}, s = {s}: {d} levels apart, Hölder bound {bound}"
                );
                let (x, y) = (ca.to_le_bytes(), cb.to_le_bytes());
                assert!(
                    x.iter().zip(&y).all(|(p, q)| p.abs_diff(*q) <= 1),
                    "{b}, s = {s}: {x:?} vs {y:?}"
                );
            }
        }
    }
}
