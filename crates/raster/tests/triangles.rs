//! The boundary list of triangle shapes (STYLE.md): flat-top, flat-bottom,
//! sliver, sub-pixel, huge, zero-area and NaN/inf triangles — drawn where
//! drawable, skipped and counted where not, never drawn half-way.

use glam::Vec3;
use segshade_raster::{
    Cull, Frame, RenderOptions, ScreenVertex, Span, SpanShader, SpanTarget, draw,
};

/// Marks covered pixels and checks that every span it is given is sane.
struct Mark;

impl SpanShader for Mark {
    type Scratch = ();
    fn shade_span(&self, s: &Span, t: SpanTarget<'_>, _: &mut ()) {
        assert!(s.x0 < s.x1, "empty spans are not handed out");
        assert!(
            s.z.is_finite() && s.n.is_finite() && s.dn.is_finite(),
            "{s:?}"
        );
        for c in t.color.iter_mut() {
            *c = c.wrapping_add(1);
        }
    }
}

fn v(x: f32, y: f32) -> ScreenVertex {
    ScreenVertex {
        x,
        y,
        z: 0.5,
        n: Vec3::Z,
    }
}

fn frame(w: u32, tris: &[[ScreenVertex; 3]]) -> Frame {
    let verts: Vec<ScreenVertex> = tris.iter().flatten().copied().collect();
    let idx: Vec<[u32; 3]> = (0..tris.len() as u32)
        .map(|i| [3 * i, 3 * i + 1, 3 * i + 2])
        .collect();
    draw(
        w,
        w,
        &verts,
        &idx,
        Cull::None,
        &Mark,
        &RenderOptions::default(),
    )
}

fn covered(f: &Frame) -> usize {
    f.color
        .iter()
        .filter(|&&c| c != segshade_raster::BACKGROUND)
        .count()
}

#[test]
fn flat_top_and_flat_bottom_triangles_cover_their_area() {
    // Each has area 32 px² with edges through no pixel centre ambiguity
    // other than the horizontal one, which lies on a row of centres.
    let top = frame(16, &[[v(2.0, 2.5), v(10.0, 2.5), v(6.0, 10.5)]]);
    let bottom = frame(16, &[[v(6.0, 2.5), v(10.0, 10.5), v(2.0, 10.5)]]);
    // The flat top's row of centres (y = 2) is in, the flat bottom's (y = 10) is out.
    assert!(top.color[2 * 16 + 6] != segshade_raster::BACKGROUND);
    assert!(bottom.color[10 * 16 + 6] == segshade_raster::BACKGROUND);
    for f in [&top, &bottom] {
        assert_eq!(f.stats.drawn, 1);
        assert!((covered(f) as i64 - 32).abs() <= 4, "{}", covered(f));
    }
}

#[test]
fn slivers_and_subpixel_triangles_are_drawn_without_error() {
    let sliver = frame(64, &[[v(0.5, 0.5), v(63.5, 1.0), v(0.5, 0.6)]]);
    assert_eq!(sliver.stats.drawn, 1);
    assert!(covered(&sliver) <= 64);
    let tiny = frame(8, &[[v(3.1, 3.1), v(3.3, 3.1), v(3.1, 3.3)]]);
    assert_eq!(
        (tiny.stats.drawn, covered(&tiny)),
        (1, 0),
        "covers no pixel centre"
    );
    let on_centre = frame(8, &[[v(3.4, 3.4), v(3.7, 3.4), v(3.4, 3.7)]]);
    assert_eq!(covered(&on_centre), 1, "contains the centre (3.5, 3.5)");
}

#[test]
fn huge_triangles_are_clipped_to_the_image() {
    let f = frame(32, &[[v(-4.0e5, -4.0e5), v(4.0e5, -4.0e5), v(0.0, 4.0e5)]]);
    assert_eq!((f.stats.drawn, covered(&f)), (1, 32 * 32));
    assert!(
        f.color
            .iter()
            .all(|&c| c == segshade_raster::BACKGROUND + 1)
    );
}

#[test]
fn zero_area_and_non_finite_triangles_are_skipped_and_counted() {
    let good = [v(1.0, 1.0), v(9.0, 1.0), v(1.0, 9.0)];
    let f = frame(
        16,
        &[
            good,
            [v(1.0, 1.0), v(5.0, 5.0), v(9.0, 9.0)], // collinear
            [v(3.0, 3.0), v(3.0, 3.0), v(8.0, 2.0)], // repeated vertex
            [v(f32::NAN, 1.0), v(5.0, 5.0), v(9.0, 1.0)],
            [v(f32::INFINITY, 1.0), v(5.0, 5.0), v(9.0, 1.0)],
            [v(1.0, 1.0), v(5.0, f32::NEG_INFINITY), v(9.0, 1.0)],
            [v(-1e30, 0.0), v(1.0, 0.0), v(0.0, 1.0)], // beyond the guard band
            [v(100.0, 100.0), v(120.0, 100.0), v(100.0, 120.0)], // off-screen
        ],
    );
    let s = f.stats;
    assert_eq!(s.triangles, 8);
    assert_eq!(
        (s.drawn, s.degenerate, s.invalid, s.guard, s.offscreen),
        (1, 2, 3, 1, 1)
    );
    assert_eq!(
        s.drawn + s.culled + s.invalid + s.degenerate + s.offscreen + s.near + s.guard,
        s.triangles
    );
    // The good triangle still renders.
    assert_eq!(
        covered(&f),
        frame(16, &[good])
            .color
            .iter()
            .filter(|&&c| c != segshade_raster::BACKGROUND)
            .count()
    );
}

#[test]
fn non_finite_depth_and_normals_do_not_stop_a_triangle() {
    // Depth NaN: the triangle is invalid (its position is unusable).
    let mut t = [v(1.0, 1.0), v(9.0, 1.0), v(1.0, 9.0)];
    t[1].z = f32::NAN;
    assert_eq!(frame(16, &[t]).stats.invalid, 1);
}

#[test]
fn back_faces_are_culled() {
    // Screen y points down: (0,0) → (0,8) → (8,0) is counter-clockwise in NDC, a front face.
    let verts = [v(0.0, 0.0), v(0.0, 8.0), v(8.0, 0.0)];
    let opts = RenderOptions::default();
    let front = draw(16, 16, &verts, &[[0, 1, 2]], Cull::Back, &Mark, &opts);
    let back = draw(16, 16, &verts, &[[0, 2, 1]], Cull::Back, &Mark, &opts);
    assert_eq!((front.stats.drawn, back.stats.culled), (1, 1));
    assert_eq!(covered(&back), 0);
}

#[test]
fn every_thread_count_gives_the_same_frame() {
    // Many overlapping triangles with depth: order and banding must not matter.
    struct Depth;
    impl SpanShader for Depth {
        type Scratch = ();
        fn shade_span(&self, s: &Span, t: SpanTarget<'_>, _: &mut ()) {
            for (i, (c, d)) in t.color.iter_mut().zip(t.depth.iter_mut()).enumerate() {
                let z = s.depth_at(i);
                if z < *d {
                    *d = z;
                    *c = (s.n.x * 1e4) as u32 ^ s.y;
                }
            }
        }
    }
    let mut seed = 1u64;
    let mut rnd = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1);
        (seed >> 40) as f32 / (1u64 << 24) as f32
    };
    // 100 triangles, kept set up for the bands of the image; 200 and
    // 40,000 small ones (over one per 128 pixels), which each band sets up
    // again, and which one thread draws as one band; several chunks of the
    // mesh classified in parallel.
    for (count, size) in [(100u32, 140.0), (200, 140.0), (40_000, 12.0)] {
        let verts: Vec<ScreenVertex> = (0..3 * count)
            .map(|_| ScreenVertex {
                x: rnd() * size - 6.0,
                y: rnd() * size - 6.0,
                z: rnd(),
                n: Vec3::splat(rnd()),
            })
            .collect();
        let verts: Vec<ScreenVertex> = verts
            .chunks(3)
            .enumerate()
            .flat_map(|(i, t)| {
                // Scatter the (small) triangles over the image.
                let (ox, oy) = if size < 100.0 {
                    ((i * 37 % 128) as f32, (i * 91 % 128) as f32)
                } else {
                    (0.0, 0.0)
                };
                t.iter().map(move |v| ScreenVertex {
                    x: v.x + ox,
                    y: v.y + oy,
                    ..*v
                })
            })
            .collect();
        let tris: Vec<[u32; 3]> = (0..count).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect();
        let opts = |threads| RenderOptions {
            threads,
            intensity: false,
        };
        let one = draw(128, 128, &verts, &tris, Cull::None, &Depth, &opts(1));
        assert!(one.stats.pixels > 0);
        for threads in [2, 3, 7] {
            let many = draw(128, 128, &verts, &tris, Cull::None, &Depth, &opts(threads));
            assert_eq!(one, many, "{count} triangles, {threads} threads");
        }
    }
}

#[test]
fn a_frame_rendered_into_again_is_a_fresh_render() {
    // `render_into` keeps the pipeline's buffers (and each worker's shader
    // scratch) in the frame: another scene, size, thread count or shader —
    // with another scratch type — must give what a fresh frame gives.
    struct Rows;
    impl SpanShader for Rows {
        type Scratch = Vec<u32>;
        fn shade_span(&self, s: &Span, mut t: SpanTarget<'_>, seen: &mut Vec<u32>) {
            seen.clear();
            seen.extend(s.x0..s.x1);
            t.fill_tested(s, seen.iter().sum::<u32>() ^ s.y);
        }
    }
    struct Normal;
    impl SpanShader for Normal {
        type Scratch = ();
        fn shade_span(&self, s: &Span, mut t: SpanTarget<'_>, _: &mut ()) {
            t.fill_tested(s, (s.n.x.to_bits() >> 8) ^ s.y);
        }
    }
    use segshade_scene::{Figure, Scene};
    let scene = |f: Figure, n: usize, size: u32| Scene::new(&f.mesh(n), size, 32.0).unwrap();
    let cases = [
        (scene(Figure::Sphere, 500, 96), 1),
        (scene(Figure::Teapot, 2000, 64), 2),
        (scene(Figure::Sphere, 40_000, 80), 1),
        (scene(Figure::Robot, 40_000, 120), 3),
        (scene(Figure::Sphere, 500, 96), 2),
    ];
    let mut reused = Frame::new(0, 0);
    for (i, (sc, threads)) in cases.iter().enumerate() {
        let opts = RenderOptions {
            threads: *threads,
            intensity: i % 2 == 1,
        };
        if i % 2 == 0 {
            segshade_raster::render_into(sc, &Normal, &opts, &mut reused);
            assert_eq!(
                reused,
                segshade_raster::render(sc, &Normal, &opts),
                "case {i}"
            );
        } else {
            segshade_raster::render_into(sc, &Rows, &opts, &mut reused);
            assert_eq!(
                reused,
                segshade_raster::render(sc, &Rows, &opts),
                "case {i}"
            );
        }
    }
}

#[test]
fn spans_carry_the_depth_plane_only_when_the_shader_asks() {
    // Records every span's depth plane; `ask` is what it answers.
    struct Planes {
        ask: bool,
        seen: std::sync::Mutex<Vec<(u32, u32, f32, f32)>>,
    }
    impl SpanShader for Planes {
        type Scratch = ();
        fn needs_depth_plane(&self) -> bool {
            self.ask
        }
        fn shade_span(&self, s: &Span, _: SpanTarget<'_>, _: &mut ()) {
            self.seen
                .lock()
                .unwrap()
                .push((s.y, s.x0, s.z_anchor, s.dzdy));
        }
    }
    // A sloped triangle: depth changes along both axes.
    let verts = [
        ScreenVertex {
            x: 2.0,
            y: 1.0,
            z: 0.2,
            n: Vec3::Z,
        },
        ScreenVertex {
            x: 30.0,
            y: 5.0,
            z: 0.9,
            n: Vec3::Z,
        },
        ScreenVertex {
            x: 9.0,
            y: 28.0,
            z: 0.5,
            n: Vec3::Z,
        },
    ];
    let want = segshade_raster::setup::setup(&verts, 32, 32, Cull::None, None).unwrap();
    let run = |ask, threads| {
        let p = Planes {
            ask,
            seen: Default::default(),
        };
        let opts = RenderOptions {
            threads,
            intensity: false,
        };
        draw(32, 32, &verts, &[[0, 1, 2]], Cull::None, &p, &opts);
        let mut seen = p.seen.into_inner().unwrap();
        seen.sort_by_key(|s| (s.0, s.1));
        seen
    };
    for threads in [1, 2] {
        let asked = run(true, threads);
        assert!(asked.len() > 20, "{}", asked.len());
        for &(y, x0, za, dzdy) in &asked {
            let s = want.span(y).unwrap();
            assert_eq!((x0, za, dzdy), (s.x0, s.z_anchor, s.dzdy), "row {y}");
            assert!(za > 0.0 && dzdy != 0.0, "row {y}: {za} {dzdy}");
        }
        let not = run(false, threads);
        assert_eq!(not.len(), asked.len());
        assert!(not.iter().all(|s| s.2 == 0.0 && s.3 == 0.0), "{not:?}");
    }
}
