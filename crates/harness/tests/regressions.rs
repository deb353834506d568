//! Crashes and wrong results the harness found, each pinned in the
//! smallest form that shows it (the fuzz inputs themselves are replayed
//! from `fuzz/regressions/` by `corpus.rs`).

use glam::Vec3;
use segshade::{Backend, Figure, Method, RenderOptions, Scene};
use segshade_raster::{Cull, ScreenVertex};

fn vertex(x: f32, y: f32) -> ScreenVertex {
    ScreenVertex {
        x,
        y,
        z: 0.5,
        n: Vec3::Z,
        c: Vec3::ONE,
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
    let one = segshade_raster::draw(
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
        let many = segshade_raster::draw(16, 16, &verts, &tris, Cull::None, &shader, &options);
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
        let plain = segshade::render(&scene, m, Backend::Scalar, 2).unwrap();
        let options = RenderOptions {
            threads: 2,
            intensity: true,
        };
        let captured = segshade::render_with(&scene, m, Backend::Scalar, &options).unwrap();
        let differ = (0..plain.color.len())
            .filter(|&i| plain.color[i] != captured.color[i])
            .count();
        assert_eq!(differ, 0, "{m}: {differ} pixels changed");
    }
}
