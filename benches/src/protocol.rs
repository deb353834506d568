//! Table 1 and the chart under the timing protocol ([`segshade::timing`]):
//! one measurement per scene, every configuration of that scene in the same
//! interleaved rounds, every ratio formed within a round.
//!
//! Table 1 has two readings of the paper's `n`, which it never defines
//! (docs/report.md): [`Reading::Triangles`] — `n` triangles at 1024² — and
//! [`Reading::Pixels`] — an `n × n` image of the figure at its
//! 1000-triangle tessellation.

use segshade::metrics::{compare, span_widths};
use segshade::timing::{Measurement, Protocol, Ratio, Subject, Timing};
use segshade::{Backend, Figure, Method, RenderStats, RenderSubject, Scene, Variant};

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

/// One timed configuration: a method (with its SIMD variant) on a backend.
pub type Config = (Variant, Backend);

/// The configurations of a Table 1 row: `null` (the frame's fixed cost),
/// Phong and the hybrid's columns, on both backends.
pub fn table1_configs() -> Vec<Config> {
    let mut v: Vec<Config> = vec![(Method::Null.into(), Backend::Scalar)];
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
    /// The configurations, in the order of [`Measurement::timings`].
    pub configs: Vec<Config>,
    /// What the protocol measured.
    pub m: Measurement,
    /// The frame's statistics (from `exact`'s render).
    pub stats: RenderStats,
    /// Spans by width ([`span_widths`]).
    pub widths: Vec<u64>,
    /// Untimed error of each configuration against exact (8-bit RMSE and max).
    pub errors: Vec<Option<(f64, u32)>>,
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
/// configuration against scalar Phong; and how many of them are the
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
    (p, table)
}

/// Verifies every configuration of `scene` (coverage, bounds, twins), then
/// times them all in one protocol run. A timed frame that is not the
/// verified one is an error.
#[allow(clippy::too_many_arguments)]
pub fn measure(
    protocol: &Protocol,
    reading: Reading,
    figure: Figure,
    n: usize,
    size: u32,
    shininess: f32,
    configs: &[Config],
) -> Result<Group, String> {
    let (tris, side) = reading.scene_of(n, size);
    let mesh = figure.mesh(tris);
    let scene = Scene::new(&mesh, side, shininess).map_err(|e| e.to_string())?;
    let name = format!("{figure}/{}/{n}", reading.name());
    let mut verifier = Verifier::new(&scene);
    let mut expected = Vec::with_capacity(configs.len());
    let mut errors = Vec::with_capacity(configs.len());
    for (v, b) in configs {
        expected.push(
            verifier
                .check(v.method, *b, &v.simd)
                .map_err(|e| format!("{name}: {e}"))?,
        );
        errors.push(if v.method == Method::Null {
            None
        } else {
            let f = segshade::render(
                &scene,
                v.method,
                b.with_simd(v.simd),
                &segshade::RenderOptions::default(),
            )
            .map_err(|e| e.to_string())?;
            let e = compare(&f, verifier.exact()).map_err(|e| e.to_string())?;
            Some((e.rmse, e.max_err))
        });
    }
    let mut subjects: Vec<RenderSubject<'_>> = configs
        .iter()
        .map(|&(v, b)| RenderSubject::new(&scene, v, b, 1).map_err(|e| e.to_string()))
        .collect::<Result<_, _>>()?;
    let mut dyns: Vec<&mut dyn Subject> =
        subjects.iter_mut().map(|s| s as &mut dyn Subject).collect();
    let (pairs, watched) = pairs(configs);
    let m = protocol
        .measure_watching(&mut dyns, &pairs, watched)
        .map_err(|e| format!("{name}: {e}"))?;
    for (i, t) in m.timings.iter().enumerate() {
        if t.checksum != expected[i] {
            let (v, b) = &configs[i];
            return Err(format!(
                "{name}: {v} on {b}: the timed frame is not the verified one"
            ));
        }
    }
    Ok(Group {
        reading,
        figure,
        n,
        size: side,
        triangles: mesh.triangles.len(),
        configs: configs.to_vec(),
        m,
        stats: verifier.exact().stats,
        widths: span_widths(&scene),
        errors,
    })
}
