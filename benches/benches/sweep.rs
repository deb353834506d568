//! `cargo bench -p segshade-benches --bench sweep`: how the cost grows, with
//! the floors beside it. Groups:
//!
//! - `sweep/n`: the teapot from 50 to 10^6 triangles at 1024² (setup takes
//!   over once triangles are smaller than segments);
//! - `sweep/size`: the sphere (n = 1000) from 256² to 4096²;
//! - `sweep/segment`: the sphere, hybrid with L = 1 … 64;
//! - `sweep/shininess`: the sphere, n_s = 8 … 1024;
//! - `sweep/threads`: 1 and 2 threads;
//! - every group has the floors: `flat` (constant colour, same coverage and
//!   depth test) and `memset` (clearing the colour and depth buffers).
//!
//! Ids read `<group>/<parameter>/<method>/<backend>`. Each frame is verified
//! once before it is timed and the last frame of every sample after, as in
//! `table1`.

use std::time::Duration;

use criterion::{BenchmarkGroup, BenchmarkId, Criterion, measurement::WallTime};
use segshade::{Backend, Figure, Frame, Method, Scene, SimdOptions};
use segshade_benches::verify::Verifier;

fn methods() -> Vec<Method> {
    vec![Method::Phong, Method::Hybrid(8), Method::Flat]
}

fn bench_scene(
    g: &mut BenchmarkGroup<'_, WallTime>,
    param: &str,
    scene: &Scene,
    methods: &[Method],
    threads: usize,
) {
    // Built on the first benchmark that runs, so `--list` and filters
    // render nothing they do not time.
    let mut verifier: Option<Verifier> = None;
    for &m in methods {
        for b in Backend::ALL {
            if !b.supports(m) {
                continue;
            }
            let simd = SimdOptions::default();
            let mut expected = None;
            g.bench_function(BenchmarkId::new(format!("{param}/{m}"), b), |bench| {
                let sum = *expected.get_or_insert_with(|| {
                    verifier
                        .get_or_insert_with(|| Verifier::new(scene))
                        .check(m, b, &simd)
                        .unwrap_or_else(|e| panic!("{param}: {e}"))
                });
                segshade_benches::bench_frames(bench, scene, m, b, &simd, threads, sum)
            });
        }
    }
    // The memset floor: clearing the colour and depth buffers of a frame
    // (checked: every pixel is the background again).
    let mut frame = Frame::new(0, 0);
    let cleared = Frame::new(scene.width, scene.height).checksum();
    g.bench_function(BenchmarkId::new(format!("{param}/memset"), "-"), |bench| {
        bench.iter_custom(|iters| {
            let t = std::time::Instant::now();
            for _ in 0..iters {
                frame.reset(scene.width, scene.height, false);
            }
            let e = t.elapsed();
            assert_eq!(
                frame.checksum(),
                cleared,
                "memset: the frame is not cleared"
            );
            e
        })
    });
}

fn main() {
    let mut c = Criterion::default()
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
        .sample_size(10)
        .configure_from_args();

    let mut g = c.benchmark_group("sweep/n");
    for n in [50usize, 1000, 10_000, 100_000, 1_000_000] {
        let scene = Scene::new(&Figure::Teapot.mesh(n), 1024, 32.0).expect("valid");
        // Verifying renders exact once: at 10^6 triangles that takes seconds.
        bench_scene(&mut g, &n.to_string(), &scene, &methods(), 1);
    }
    g.finish();

    let sphere = Figure::Sphere.mesh(1000);
    let mut g = c.benchmark_group("sweep/size");
    for size in [256u32, 1024, 4096] {
        let scene = Scene::new(&sphere, size, 32.0).expect("valid");
        bench_scene(&mut g, &size.to_string(), &scene, &methods(), 1);
    }
    g.finish();

    let scene = Scene::new(&sphere, 1024, 32.0).expect("valid");
    let mut g = c.benchmark_group("sweep/segment");
    for l in [1u32, 2, 4, 8, 16, 32, 64] {
        bench_scene(&mut g, &l.to_string(), &scene, &[Method::Hybrid(l)], 1);
    }
    g.finish();

    let mut g = c.benchmark_group("sweep/shininess");
    for s in [8.0f32, 32.0, 128.0, 1024.0] {
        let scene = Scene::new(&sphere, 1024, s).expect("valid");
        bench_scene(
            &mut g,
            &s.to_string(),
            &scene,
            &[Method::Phong, Method::Hybrid(8)],
            1,
        );
    }
    g.finish();

    let mut g = c.benchmark_group("sweep/threads");
    for t in [1usize, 2] {
        bench_scene(&mut g, &t.to_string(), &scene, &methods(), t);
    }
    g.finish();
    c.final_summary();
}
