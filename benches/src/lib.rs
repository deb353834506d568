//! segshade's benchmarks and the generator of `results/` (docs/design.md §6, §7).
//!
//! - [`table1`]: the paper's Table 1 — figures × `n` × methods × backends,
//!   whole frames, one thread — as criterion benchmarks with ids
//!   `<figure>/<n>/<method>/<backend>`, each verified before it is timed.
//! - [`report`]: runs Table 1 through criterion, the accuracy sweep, the
//!   speed-against-error chart and the images, and writes `results/`.
//! - [`env`](mod@env): the environment every figure is reported with.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod chart;
pub mod env;
pub mod instructions;
pub mod model;
pub mod protocol;
pub mod report;
pub mod table1;
pub mod verify;

use std::time::{Duration, Instant};

use criterion::Bencher;
use criterion::measurement::WallTime;
use segshade::{Backend, Frame, Method, RenderOptions, Scene, SimdOptions};

/// Times whole frames of `method` on `backend` into one reused frame (so
/// that a sample times frames, clearing included, not the page faults of
/// fresh buffers) and checks the last frame of every sample against
/// `expected`, untimed: a fast wrong frame cannot pass as a result. Panics
/// (failing the bench) on a mismatch.
pub fn bench_frames(
    b: &mut Bencher<'_, WallTime>,
    scene: &Scene,
    method: Method,
    backend: Backend,
    simd: &SimdOptions,
    threads: usize,
    expected: u64,
) {
    let opts = RenderOptions {
        threads,
        intensity: false,
    };
    let mut frame = Frame::new(0, 0);
    b.iter_custom(|iters| {
        let t = Instant::now();
        for _ in 0..iters {
            segshade::render_into(
                std::hint::black_box(scene),
                method,
                backend.with_simd(*simd),
                &opts,
                &mut frame,
            )
            .expect("a verified scene renders");
        }
        let elapsed: Duration = t.elapsed();
        assert_eq!(
            frame.checksum(),
            expected,
            "{method} on {backend}: a timed frame is not the verified one"
        );
        elapsed
    });
}
