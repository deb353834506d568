//! Table 1 and the chart under the timing protocol ([`segshade::timing`]):
//! one measurement per scene, every configuration of that scene in the same
//! interleaved rounds, every ratio formed within a round.
//!
//! Table 1 has two readings of the paper's `n`, which it never defines
//! (docs/report.md): [`Reading::Triangles`] — `n` triangles at 1024² — and
//! [`Reading::Pixels`] — an `n × n` image of the figure at its
//! 1000-triangle tessellation.

use segshade::metrics::flip::PixelsPerDegree;
use segshade::metrics::{compare_with_flip, span_widths};
use segshade::timing::{Measurement, Protocol, Ratio, Subject, Timing};
use segshade::{
    Backend, DEFAULT_POINT_LIGHT, Figure, Light, Method, RenderStats, RenderSubject, Scene,
    SharedFrame, Variant, Viewer,
};

use crate::table1::SEGMENTS;
use crate::verify::Verifier;

/// What the paper's `n` is taken to be.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Reading {
    /// `n` triangles, at a fixed image size.
    Triangles,
    /// An `n × n` image, of the figure's 1000-triangle tessellation.
    Pixels,
}

impl Reading {
    /// Both readings.
    pub const ALL: [Reading; 2] = [Reading::Triangles, Reading::Pixels];

    /// `triangles` or `pixels`.
    pub fn name(self) -> &'static str {
        match self {
            Reading::Triangles => "triangles",
            Reading::Pixels => "pixels",
        }
    }

    /// The triangle target and image side of row `n` under this reading,
    /// with `size` the fixed side of the triangle reading.
    pub fn scene_of(self, n: usize, size: u32) -> (usize, u32) {
        match self {
            Reading::Triangles => (n, size),
            Reading::Pixels => (1000, n as u32),
        }
    }
}

impl std::str::FromStr for Reading {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "triangles" => Ok(Reading::Triangles),
            "pixels" => Ok(Reading::Pixels),
            _ => Err(format!("unknown reading '{s}' (triangles or pixels)")),
        }
    }
}

/// A lighting cost of the lighting-cost table (`lighting.md`): what one
/// lit pixel costs, from the cheapest possible lighting up.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Cost {
    /// The default: a directional light, an infinite viewer, shininess 32
    /// (squaring) — `L` and `H` constant.
    Default,
    /// The same at shininess 31.7: a real exponent (`2^(s·log2 b)`).
    RealExponent,
    /// A point light at `(2, 2, 2)` and a local viewer at the camera's eye,
    /// shininess 32: `L`, `V` and `H` per pixel (three more normalisations
    /// and an unprojection).
    PointLocal,
}

impl Cost {
    /// From the cheapest up.
    pub const ALL: [Cost; 3] = [Cost::Default, Cost::RealExponent, Cost::PointLocal];

    /// `default`, `real-exponent` or `point+local`.
    pub fn name(self) -> &'static str {
        match self {
            Cost::Default => "default",
            Cost::RealExponent => "real-exponent",
            Cost::PointLocal => "point+local",
        }
    }

    /// The shininess of this cost, for a plan whose shininess is `plan`
    /// (31.7 for the real exponent).
    pub fn shininess(self, plan: f32) -> f32 {
        match self {
            Cost::RealExponent => 31.7,
            _ => plan,
        }
    }

    /// The light and the viewer.
    pub fn sources(self) -> (Light, Viewer) {
        match self {
            Cost::PointLocal => (Light::Point(DEFAULT_POINT_LIGHT), Viewer::Local),
            _ => (Light::DEFAULT, Viewer::Infinite),
        }
    }
}

/// The configurations of a lighting-cost row: `floor`, `null`, and flat,
/// Gouraud, Phong and hybrid:8 on both backends.
pub fn cost_configs() -> Vec<Config> {
    let mut v: Vec<Config> = vec![
        (Method::Floor.into(), Backend::Scalar),
        (Method::Null.into(), Backend::Scalar),
    ];
    for b in Backend::ALL {
        for m in [
            Method::Flat,
            Method::Gouraud,
            Method::Phong,
            Method::Hybrid(8),
        ] {
            v.push((m.into(), b));
        }
    }
    v
}

/// One timed configuration: a method (with its SIMD variant) on a backend.
pub type Config = (Variant, Backend);

/// The configurations of a Table 1 row: `floor` (the frame's memory
/// traffic alone), `null` (the frame's fixed cost), Phong and the hybrid's
/// columns, on both backends.
pub fn table1_configs() -> Vec<Config> {
    let mut v: Vec<Config> = vec![
        (Method::Floor.into(), Backend::Scalar),
        (Method::Null.into(), Backend::Scalar),
    ];
    for b in Backend::ALL {
        v.push((Method::Phong.into(), b));
        for l in SEGMENTS {
            v.push((Method::Hybrid(l).into(), b));
        }
    }
    v
}

/// A scene measured under the protocol.
#[derive(Clone, Debug)]
pub struct Group {
    /// The reading of `n`.
    pub reading: Reading,
    /// The figure.
    pub figure: Figure,
    /// The row's `n` (triangles or image side, by the reading).
    pub n: usize,
    /// Image side.
    pub size: u32,
    /// Triangles of the mesh.
    pub triangles: usize,
    /// The lighting cost ([`Cost::Default`] for Table 1's scenes).
    pub cost: Cost,
    /// The configurations, in the order of [`Measurement::timings`].
    pub configs: Vec<Config>,
    /// What the protocol measured.
    pub m: Measurement,
    /// The frame's statistics (from `exact`'s render).
    pub stats: RenderStats,
    /// Spans by width ([`span_widths`]).
    pub widths: Vec<u64>,
    /// Untimed error of each configuration against exact (8-bit RMSE and
    /// max, mean FLIP).
    pub errors: Vec<Option<(f64, u32, f64)>>,
}

impl Group {
    fn index(&self, c: &Config) -> Option<usize> {
        self.configs.iter().position(|x| x == c)
    }

    /// The timing of a configuration.
    pub fn timing(&self, method: Method, backend: Backend) -> Option<&Timing> {
        self.index(&(method.into(), backend))
            .map(|i| &self.m.timings[i])
    }

    /// `T(a) / T(b)` within rounds, if that pair was measured.
    pub fn ratio(&self, a: &Config, b: &Config) -> Option<Ratio> {
        let (ia, ib) = (self.index(a)?, self.index(b)?);
        self.m
            .ratios
            .iter()
            .copied()
            .find(|r| r.a == ia && r.b == ib)
    }

    /// The ratio of a Table 1 cell: `T(phong on bp) / T(hybrid:L on bh)`.
    pub fn cell(&self, l: u32, bp: Backend, bh: Backend) -> Option<Ratio> {
        self.ratio(&(Method::Phong.into(), bp), &(Method::Hybrid(l).into(), bh))
    }

    /// Points a `hybrid:L` frame lights: `⌈(w − 1)/L⌉ + 1` per span of `w ≥ 1`.
    pub fn lit_points(&self, l: u32) -> u64 {
        lit_points(&self.widths, l)
    }
}

/// Points a `hybrid:L` frame with these span widths lights.
pub fn lit_points(widths: &[u64], l: u32) -> u64 {
    let l = l.max(1) as u64;
    widths
        .iter()
        .enumerate()
        .skip(1)
        .map(|(w, &k)| k * ((w as u64 - 1).div_ceil(l) + 1))
        .sum()
}

/// The pairs whose ratios a group reports: Table 1's cells (scalar/scalar,
/// SIMD/SIMD, scalar Phong / SIMD hybrid) first, then every other
/// configuration against scalar Phong, then every configuration against
/// the floor (`T(x) / T(floor)`); and how many of them are the
/// table's (the stopping rule watches those).
fn pairs(configs: &[Config]) -> (Vec<(usize, usize)>, usize) {
    let at = |m: Method, b: Backend| configs.iter().position(|c| *c == (m.into(), b));
    let mut p = Vec::new();
    for l in SEGMENTS {
        for (bp, bh) in [
            (Backend::Scalar, Backend::Scalar),
            (Backend::SIMD, Backend::SIMD),
            (Backend::Scalar, Backend::SIMD),
        ] {
            if let (Some(a), Some(b)) = (at(Method::Phong, bp), at(Method::Hybrid(l), bh)) {
                p.push((a, b));
            }
        }
    }
    let table = p.len();
    if let Some(a) = at(Method::Phong, Backend::Scalar) {
        for b in 0..configs.len() {
            if b != a && !p.contains(&(a, b)) {
                p.push((a, b));
            }
        }
    }
    // Every frame against its floor.
    if let Some(f) = at(Method::Floor, Backend::Scalar) {
        for a in 0..configs.len() {
            if a != f && !p.contains(&(a, f)) {
                p.push((a, f));
            }
        }
    }
    (p, table)
}

/// One scene to measure: a Table 1 row's scene with its configurations.
#[derive(Clone, Debug)]
pub struct Spec {
    /// The reading of `n`.
    pub reading: Reading,
    /// The figure.
    pub figure: Figure,
    /// The row's `n`.
    pub n: usize,
    /// Image side of the triangle reading.
    pub size: u32,
    /// Shininess (of the default cost: [`Cost::shininess`] gives the scene's).
    pub shininess: f32,
    /// The lighting cost.
    pub cost: Cost,
    /// The configurations.
    pub configs: Vec<Config>,
}

impl Spec {
    fn name(&self) -> String {
        match self.cost {
            Cost::Default => format!("{}/{}/{}", self.figure, self.reading.name(), self.n),
            c => format!(
                "{}/{}/{}/{}",
                self.figure,
                self.reading.name(),
                self.n,
                c.name()
            ),
        }
    }
}

/// Kept rounds per visit of a scene in [`measure_all`]: the first look of
/// the stopping rule (12 rounds) comes after three visits, so that even a
/// scene that stops at its first look has its rounds taken at three times
/// spread over the run.
pub const VISIT_ROUNDS: usize = 4;

/// A scene verified and ready to time.
struct Prepared {
    spec: Spec,
    side: u32,
    triangles: usize,
    scene: Scene,
    expected: Vec<u64>,
    errors: Vec<Option<(f64, u32, f64)>>,
    stats: RenderStats,
    widths: Vec<u64>,
}

/// Verifies every configuration of the spec's scene (coverage, bounds,
/// twins) and scores it against exact, untimed.
fn prepare(spec: &Spec) -> Result<Prepared, String> {
    let (tris, side) = spec.reading.scene_of(spec.n, spec.size);
    let mesh = spec.figure.mesh(tris);
    let (light, viewer) = spec.cost.sources();
    let scene = Scene::new(&mesh, side, spec.cost.shininess(spec.shininess))
        .and_then(|s| s.lit_by(light, viewer))
        .map_err(|e| e.to_string())?;
    let name = spec.name();
    let mut verifier = Verifier::new(&scene);
    let mut expected = Vec::with_capacity(spec.configs.len());
    let mut errors = Vec::with_capacity(spec.configs.len());
    for (v, b) in &spec.configs {
        expected.push(
            verifier
                .check(v.method, *b, &v.simd)
                .map_err(|e| format!("{name}: {e}"))?,
        );
        errors.push(if !v.method.is_lit() {
            None
        } else {
            let f = segshade::render(
                &scene,
                v.method,
                b.with_simd(v.simd),
                &segshade::RenderOptions::default(),
            )
            .map_err(|e| e.to_string())?;
            let e = compare_with_flip(&f, verifier.exact(), PixelsPerDegree::DEFAULT)
                .map_err(|e| e.to_string())?;
            Some((e.rmse, e.max_err, e.flip_mean.unwrap_or(f64::NAN)))
        });
    }
    let stats = verifier.exact().stats;
    drop(verifier);
    Ok(Prepared {
        spec: spec.clone(),
        side,
        triangles: mesh.triangles.len(),
        widths: span_widths(&scene),
        scene,
        expected,
        errors,
        stats,
    })
}

/// Measures several scenes under the protocol, **interleaved**: every
/// scene is verified and warmed up first, then the scenes are visited in
/// turn, [`VISIT_ROUNDS`] kept rounds a visit, until each one's stopping
/// rule is met or its cap reached. A scene's rounds are thus spread over
/// the whole run, so a slow spell of the machine (a neighbour's memory
/// traffic, which no gate sees) falls on a few rounds of every scene
/// rather than on all rounds of one. Within a scene, all configurations
/// render into one shared frame ([`SharedFrame`]), so every block starts
/// with the buffers the previous block left warm — the cache state of a
/// benchmark of one configuration. `visited(i, done)` is called after each
/// visit of scene `i`.
pub fn measure_all(
    protocol: &Protocol,
    specs: &[Spec],
    mut visited: impl FnMut(usize, bool),
) -> Result<Vec<Group>, String> {
    let prepared: Vec<Prepared> = specs.iter().map(prepare).collect::<Result<_, _>>()?;
    let frames: Vec<SharedFrame> = prepared
        .iter()
        .map(|_| SharedFrame::new(segshade::Frame::new(0, 0).into()))
        .collect();
    let mut subjects: Vec<Vec<RenderSubject<'_>>> = prepared
        .iter()
        .zip(&frames)
        .map(|(p, f)| {
            p.spec
                .configs
                .iter()
                .map(|&(v, b)| RenderSubject::sharing(&p.scene, v, b, 1, f))
                .collect::<Result<Vec<_>, _>>()
                .map_err(|e| format!("{}: {e}", p.spec.name()))
        })
        .collect::<Result<_, _>>()?;
    let plans: Vec<(Vec<(usize, usize)>, usize)> =
        prepared.iter().map(|p| pairs(&p.spec.configs)).collect();
    let mut runs = Vec::with_capacity(prepared.len());
    for (i, s) in subjects.iter_mut().enumerate() {
        let mut dyns: Vec<&mut dyn Subject> = s.iter_mut().map(|s| s as &mut dyn Subject).collect();
        runs.push(
            protocol
                .start(&mut dyns, &plans[i].0, plans[i].1)
                .map_err(|e| format!("{}: {e}", prepared[i].spec.name()))?,
        );
    }
    let mut first = vec![true; runs.len()];
    while runs.iter().any(|r| !r.is_done()) {
        for (i, run) in runs.iter_mut().enumerate() {
            if run.is_done() {
                continue;
            }
            let mut dyns: Vec<&mut dyn Subject> = subjects[i]
                .iter_mut()
                .map(|s| s as &mut dyn Subject)
                .collect();
            // Fresh buffers for every visit, grown by its untimed first
            // frame while the old ones are still held (so at other
            // addresses, on other physical pages): where a run's buffers
            // happen to lie is then one more thing that varies from round
            // to round, inside the intervals, instead of a constant of the
            // run that two runs disagree on.
            // (Not before the first visit, which has no untimed frame: the
            // warm-up grew its buffers.)
            let old = if std::mem::take(&mut first[i]) {
                None
            } else {
                Some(std::mem::replace(
                    &mut *frames[i].borrow_mut(),
                    segshade::Frame::new(0, 0),
                ))
            };
            let done = run
                .advance(&mut dyns, VISIT_ROUNDS)
                .map_err(|e| format!("{}: {e}", prepared[i].spec.name()))?;
            drop(old);
            visited(i, done);
        }
    }
    drop(subjects);
    let mut groups = Vec::with_capacity(prepared.len());
    for (p, run) in prepared.into_iter().zip(runs) {
        let name = p.spec.name();
        let m = run.finish().map_err(|e| format!("{name}: {e}"))?;
        for (i, t) in m.timings.iter().enumerate() {
            if t.checksum != p.expected[i] {
                let (v, b) = &p.spec.configs[i];
                return Err(format!(
                    "{name}: {v} on {b}: the timed frame is not the verified one"
                ));
            }
        }
        groups.push(Group {
            reading: p.spec.reading,
            figure: p.spec.figure,
            n: p.spec.n,
            size: p.side,
            triangles: p.triangles,
            cost: p.spec.cost,
            configs: p.spec.configs,
            m,
            stats: p.stats,
            widths: p.widths,
            errors: p.errors,
        });
    }
    Ok(groups)
}
