//! Table 1 of the paper: `T(phong) / T(hybrid(L))` for the three figures at
//! `n ≈ 50, 500, 1000` triangles and `L = 2, 4, 8, 16`, as criterion benchmarks.

use std::time::Duration;

use criterion::{BenchmarkId, Criterion};

use segshade::{Backend, Figure, Method, Scene, SimdOptions};

use crate::verify::Verifier;

/// The segment lengths of the paper's columns.
pub const SEGMENTS: [u32; 4] = [2, 4, 8, 16];
/// The paper's rows.
pub const NS: [usize; 3] = [50, 500, 1000];

/// The paper's Table 1: `PAPER[figure][row][column]` for figures in
/// [`Figure::ALL`] order, rows [`NS`], columns [`SEGMENTS`].
pub const PAPER: [[[f64; 4]; 3]; 3] = [
    [
        [1.70, 2.01, 2.32, 2.52],
        [1.74, 2.05, 2.35, 2.59],
        [1.76, 2.08, 2.38, 2.64],
    ],
    [
        [1.48, 1.60, 1.81, 1.86],
        [1.52, 1.66, 1.88, 2.04],
        [1.61, 1.70, 1.91, 2.13],
    ],
    [
        [1.28, 1.37, 1.41, 1.49],
        [1.34, 1.43, 1.53, 1.56],
        [1.35, 1.41, 1.49, 1.57],
    ],
];

/// The paper's value for a cell.
pub fn paper(figure: Figure, n: usize, segment: u32) -> Option<f64> {
    let f = Figure::ALL.iter().position(|&x| x == figure)?;
    let r = NS.iter().position(|&x| x == n)?;
    let c = SEGMENTS.iter().position(|&x| x == segment)?;
    Some(PAPER[f][r][c])
}

/// What a Table 1 run measures and how long criterion may take.
#[derive(Clone, Debug)]
pub struct Plan {
    /// Figures (rows of the paper's table are per figure).
    pub figures: Vec<Figure>,
    /// Triangle counts.
    pub ns: Vec<usize>,
    /// Image side (the paper's table: 1024).
    pub size: u32,
    /// Shininess (32).
    pub shininess: f32,
    /// Backends.
    pub backends: Vec<Backend>,
    /// Criterion warm-up per benchmark.
    pub warm_up: Duration,
    /// Criterion measurement time per benchmark.
    pub measurement: Duration,
    /// Criterion samples per benchmark.
    pub samples: usize,
}

impl Plan {
    /// The full table: all figures, `n ∈ {50, 500, 1000}`, 1024², both
    /// backends. 1 s warm-up and 3 s of measurement in 20 samples: a frame
    /// takes 1–20 ms, so every sample holds several frames and the median of
    /// 20 samples is stable to about 1% on a quiet core; 90 benchmarks then
    /// take about 7 minutes on this machine.
    pub fn full() -> Plan {
        Plan {
            figures: Figure::ALL.to_vec(),
            ns: NS.to_vec(),
            size: 1024,
            shininess: 32.0,
            backends: Backend::ALL.to_vec(),
            warm_up: Duration::from_secs(1),
            measurement: Duration::from_secs(3),
            samples: 20,
        }
    }

    /// A quick run for CI: checks the machinery, not the timings.
    pub fn quick() -> Plan {
        Plan {
            ns: vec![50],
            size: 96,
            warm_up: Duration::from_millis(20),
            measurement: Duration::from_millis(60),
            samples: 10,
            ..Plan::full()
        }
    }

    /// The methods of each row: classic Phong and the hybrid's columns.
    pub fn methods(&self) -> Vec<Method> {
        std::iter::once(Method::Phong)
            .chain(SEGMENTS.map(Method::Hybrid))
            .collect()
    }

    /// The scene of one row.
    pub fn scene(&self, figure: Figure, n: usize) -> Scene {
        Scene::new(&figure.mesh(n), self.size, self.shininess).expect("figures are valid meshes")
    }

    /// Criterion configured with this plan's times.
    pub fn criterion(&self) -> Criterion {
        Criterion::default()
            .warm_up_time(self.warm_up)
            .measurement_time(self.measurement)
            .sample_size(self.samples)
    }
}

/// The benchmark id of a cell: `<figure>/<n>/<method>/<backend>`.
pub fn bench_id(figure: Figure, n: usize, method: Method, backend: Backend) -> String {
    format!("{figure}/{n}/{method}/{backend}")
}

/// Registers every benchmark of `plan` with `c`. Each frame is verified
/// (coverage and error against `exact`, scalar frames against their derived
/// bounds, the SIMD frame against its scalar twin) before it is timed, and
/// the last frame of every sample is checked against the verified checksum
/// ([`crate::bench_frames`]). Benchmarks that a name filter or `--list`
/// leaves out are neither verified nor timed.
pub fn register(c: &mut Criterion, plan: &Plan) {
    for &figure in &plan.figures {
        for &n in &plan.ns {
            let scene = plan.scene(figure, n);
            // Built on the first benchmark that runs: `--list` and filtered
            // runs render nothing they do not time.
            let mut verifier: Option<Verifier> = None;
            let mut group = c.benchmark_group(format!("{figure}/{n}"));
            for method in plan.methods() {
                for &backend in &plan.backends {
                    let simd = SimdOptions::default();
                    let mut expected = None;
                    let id = BenchmarkId::new(method.to_string(), backend);
                    group.bench_function(id, |b| {
                        let sum = *expected.get_or_insert_with(|| {
                            verifier
                                .get_or_insert_with(|| Verifier::new(&scene))
                                .check(method, backend, &simd)
                                .unwrap_or_else(|e| panic!("{e}"))
                        });
                        crate::bench_frames(b, &scene, method, backend, &simd, 1, sum)
                    });
                }
            }
            group.finish();
        }
    }
}
