//! Writes `results/` (docs/method.md §5, §7) from one run on one machine.
//!
//! Every time comes from the timing protocol ([`segshade::timing`]): one
//! protocol measurement per scene ([`crate::protocol`]) gives Table 1 under
//! both readings of `n`, the frame times, and the chart's points. Beside
//! it: criterion's own estimates of the same Table 1 configurations
//! (`cargo bench`'s harness, with its intervals), callgrind's instruction
//! counts ([`crate::instructions`], when `table1-instructions.csv` is
//! present), a cost model fitted to the cells ([`crate::model`]), the
//! accuracy sweep (errors only), the teapot's images and error maps, and
//! `env.txt`. [`reproduce`] runs the protocol's Table 1 again and sets the
//! two runs side by side.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use indicatif::{ProgressBar, ProgressStyle};
use segshade::image;
use segshade::metrics::compare_with_flip;
use segshade::metrics::flip::PixelsPerDegree;
use segshade::timing::{Protocol, Ratio};
use segshade::{Backend, Figure, Method, RenderOptions, Scene, SimdOptions, Variant};

use crate::chart::{self, Point};
use crate::env;
use crate::model;
use crate::protocol::{self, Config as Cfg, Cost, Group, Reading};
use crate::table1::{self, Plan, SEGMENTS, bench_id};

/// The accuracy sweep: every method × backend × figure × n × shininess.
#[derive(Clone, Debug)]
pub struct Accuracy {
    /// Figures.
    pub figures: Vec<Figure>,
    /// Triangle counts.
    pub ns: Vec<usize>,
    /// Image side.
    pub size: u32,
    /// Shininess values.
    pub shininess: Vec<f32>,
}

/// Everything one report run does.
#[derive(Clone, Debug)]
pub struct Config {
    /// Table 1's figures, rows, size, shininess, backends, and criterion's
    /// settings for its pass over the same configurations.
    pub table1: Plan,
    /// The readings of `n` Table 1 is measured under.
    pub readings: Vec<Reading>,
    /// The timing protocol of every published time.
    pub protocol: Protocol,
    /// Run criterion over Table 1 too (its estimates are published beside).
    pub criterion: bool,
    /// The accuracy sweep.
    pub accuracy: Accuracy,
    /// Image side of the teapot renders and error maps.
    pub image_size: u32,
    /// Where criterion keeps its data for this run (emptied first).
    pub criterion_dir: PathBuf,
    /// Draw progress bars.
    pub progress: bool,
}

impl Config {
    /// The full report, as committed to `results/`.
    pub fn full(criterion_dir: PathBuf) -> Config {
        Config {
            table1: Plan::full(),
            readings: Reading::ALL.to_vec(),
            protocol: Protocol::standard(),
            criterion: true,
            accuracy: Accuracy {
                figures: Figure::ALL.to_vec(),
                ns: table1::NS.to_vec(),
                size: 1024,
                shininess: vec![8.0, 32.0, 128.0, 1024.0],
            },
            image_size: 1024,
            criterion_dir,
            progress: true,
        }
    }

    /// A quick report for CI: small sizes, six rounds, no quiet gate; every
    /// file is produced and well-formed, the timings mean nothing.
    pub fn quick(criterion_dir: PathBuf) -> Config {
        Config {
            table1: Plan::quick(),
            protocol: Protocol::quick(),
            accuracy: Accuracy {
                ns: vec![50],
                size: 64,
                ..Config::full(PathBuf::new()).accuracy
            },
            image_size: 96,
            criterion_dir,
            progress: false,
            ..Config::full(PathBuf::new())
        }
    }

    /// The row `n` of the chart's scenes: the table's largest.
    fn chart_n(&self) -> usize {
        self.table1.ns.iter().copied().max().unwrap_or(1000)
    }
}

fn bar(len: usize, what: &str, show: bool) -> ProgressBar {
    if !show {
        return ProgressBar::hidden();
    }
    let b = ProgressBar::new(len as u64);
    b.set_style(
        ProgressStyle::with_template(
            "{msg:<28} [{bar:40}] {pos}/{len} {elapsed_precise} (eta {eta})",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    b.set_message(what.to_string());
    b
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> String + '_ {
    move |e| format!("{}: {e}", path.display())
}

/// Runs everything in `cfg` and writes the results into `out`.
pub fn run(cfg: &Config, out: &Path) -> Result<(), String> {
    std::fs::create_dir_all(out.join("images")).map_err(io(out))?;
    let instr = read_instructions(&out.join("table1-instructions.csv"))?;
    let (groups, costs) = split(measure_groups(cfg, true)?);
    check_instructions(&instr, &groups)?;
    write_timings(&groups, &out.join("timings.csv"))?;
    write_timings(&costs, &out.join("lighting-timings.csv"))?;
    let crit = if cfg.criterion {
        run_criterion(cfg)?
    } else {
        HashMap::new()
    };
    write_table1(cfg, &groups, &crit, &instr, out)?;
    write_accuracy(cfg, out)?;
    write_images(cfg, out)?;
    write_chart(cfg, &groups, out)?;
    write_lighting(cfg, &groups, &costs, out)?;
    let path = out.join("env.txt");
    std::fs::write(
        &path,
        env::describe(1, &settings(cfg, &[groups.clone(), costs.clone()].concat())),
    )
    .map_err(io(&path))?;
    Ok(())
}

/// The settings and the load of a run, for `env.txt`.
fn settings(cfg: &Config, groups: &[Group]) -> String {
    let p = &cfg.table1;
    let pr = &cfg.protocol;
    let loads: Vec<f64> = groups
        .iter()
        .map(|g| g.m.load)
        .filter(|x| x.is_finite())
        .collect();
    let (rounds, redone): (usize, usize) = groups
        .iter()
        .fold((0, 0), |(a, b), g| (a + g.m.rounds, b + g.m.redone));
    format!(
        "protocol: warm-up {:?}, blocks of {:?}, rounds of at least {:?}, {}..{} rounds, stop at a 95 % half-width of {} %, quiet gate {} cores, cap {:?} per scene; scenes interleaved, {} kept rounds a visit, each scene's configurations sharing one frame\n\
         protocol load: {} scenes, {rounds} rounds kept, {redone} redone; other processes' mean CPU use per scene {}\n\
         criterion: {}, warm-up {:?}, measurement {:?}, {} samples per benchmark (median and its interval reported)\n\
         table1: figures {:?}, n {:?}, readings {:?} (triangles at {}²; pixels: n × n at 1000 triangles), shininess {}, one thread\n\
         accuracy: n {:?}, {}², shininess {:?} (errors only: untimed)\n\
         lighting costs: real-exponent (shininess 31.7) and point+local (a point light at (2, 2, 2), a local viewer) at n = {} triangles, timed among Table 1's scenes (the default is Table 1's own)\n",
        pr.warm_up,
        pr.block,
        pr.min_round,
        pr.min_rounds,
        pr.max_rounds,
        pr.target * 100.0,
        pr.quiet,
        pr.max_time,
        protocol::VISIT_ROUNDS,
        groups.len(),
        if loads.is_empty() {
            "not measured".to_string()
        } else {
            format!(
                "{:.3}..{:.3} cores",
                loads.iter().copied().fold(f64::INFINITY, f64::min),
                loads.iter().copied().fold(f64::NEG_INFINITY, f64::max)
            )
        },
        if cfg.criterion { "run" } else { "not run" },
        p.warm_up,
        p.measurement,
        p.samples,
        p.figures.iter().map(|f| f.name()).collect::<Vec<_>>(),
        p.ns,
        cfg.readings.iter().map(|r| r.name()).collect::<Vec<_>>(),
        p.size,
        p.shininess,
        cfg.accuracy.ns,
        cfg.accuracy.size,
        cfg.accuracy.shininess,
        cfg.chart_n(),
    )
}

/// Measures every Table 1 scene under the protocol; with `chart`, the
/// chart's variants join the scenes of the chart (triangles, the largest n)
/// so that their times come from the same rounds as the table's.
pub fn measure_groups(cfg: &Config, chart: bool) -> Result<Vec<Group>, String> {
    let p = &cfg.table1;
    let mut specs = Vec::new();
    for &reading in &cfg.readings {
        for &figure in &p.figures {
            for &n in &p.ns {
                let mut configs = protocol::table1_configs();
                configs.retain(|(_, b)| p.backends.contains(b));
                if chart && reading == Reading::Triangles && n == cfg.chart_n() {
                    for c in chart_variants() {
                        if !configs.contains(&c) && p.backends.contains(&c.1) {
                            configs.push(c);
                        }
                    }
                }
                specs.push(protocol::Spec {
                    reading,
                    figure,
                    n,
                    size: p.size,
                    shininess: p.shininess,
                    cost: Cost::Default,
                    configs,
                });
            }
        }
    }
    // The lighting-cost scenes (their default row is Table 1's chart
    // scene): interleaved with the table's, under the same protocol.
    if chart {
        for &figure in &p.figures {
            for cost in [Cost::RealExponent, Cost::PointLocal] {
                let mut configs = protocol::cost_configs();
                configs.retain(|(_, b)| p.backends.contains(b));
                specs.push(protocol::Spec {
                    reading: Reading::Triangles,
                    figure,
                    n: cfg.chart_n(),
                    size: p.size,
                    shininess: p.shininess,
                    cost,
                    configs,
                });
            }
        }
    }
    let progress = bar(specs.len(), "protocol: Table 1", cfg.progress);
    let groups = protocol::measure_all(&cfg.protocol, &specs, |i, done| {
        if done {
            let s = &specs[i];
            progress.println(format!("{}/{}/{}: done", s.figure, s.reading.name(), s.n));
            progress.inc(1);
        }
    })?;
    progress.finish();
    for g in &groups {
        progress.println(format!(
            "{}/{}/{}: {} rounds in {} visits, {} redone, load {:.2}{}",
            g.figure,
            g.reading.name(),
            g.n,
            g.m.rounds,
            g.m.visits,
            g.m.redone,
            g.m.load,
            if g.m.capped { ", capped" } else { "" }
        ));
    }
    Ok(groups)
}

/// Table 1's groups and the lighting-cost ones, apart.
fn split(groups: Vec<Group>) -> (Vec<Group>, Vec<Group>) {
    groups.into_iter().partition(|g| g.cost == Cost::Default)
}

/// The ratios of the lighting-cost table: `T(phong on a) / T(hybrid:8 on b)`.
const COST_PAIRS: [(Backend, Backend); 3] = [
    (Backend::Scalar, Backend::Scalar),
    (Backend::SIMD, Backend::SIMD),
    (Backend::Scalar, Backend::SIMD),
];

/// The scene of `figure` at lighting cost `cost`: Table 1's chart scene
/// for the default, the cost's own scene otherwise.
fn cost_group<'a>(
    cfg: &Config,
    groups: &'a [Group],
    costs: &'a [Group],
    figure: Figure,
    cost: Cost,
) -> Option<&'a Group> {
    let n = cfg.chart_n();
    groups.iter().chain(costs).find(|g| {
        g.cost == cost && g.figure == figure && g.reading == Reading::Triangles && g.n == n
    })
}

/// `lighting.md` and `lighting.csv`: Table 1's L = 8 column at three
/// lighting costs, per figure, with the frame times and the errors beside.
fn write_lighting(
    cfg: &Config,
    groups: &[Group],
    costs: &[Group],
    out: &Path,
) -> Result<(), String> {
    let path = out.join("lighting.csv");
    let mut w = csv::Writer::from_path(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    w.write_record([
        "figure",
        "n",
        "size",
        "cost",
        "phong_backend",
        "hybrid_backend",
        "ratio",
        "ratio_lo",
        "ratio_hi",
    ])
    .map_err(|e| e.to_string())?;
    let mut md = format!(
        "# Table 1 at three lighting costs\n\n\
         `T(phong) / T(hybrid:8)` at {n} triangles, {s}², one thread, for three costs of a lit pixel: \
         **default** (directional light, infinite viewer, shininess {sh}: `L` and `H` constant, the power by squaring), \
         **real-exponent** (the same at shininess 31.7: a vector `2^(s·log2 b)`), and **point+local** (a point light at \
         (2, 2, 2) and a local viewer at the camera's eye, shininess {sh}: `L`, `V` and `H` per pixel). Each ratio is \
         formed within rounds (median and 95 % interval); the default row is Table 1's scene, the others were timed \
         in the same run, interleaved with it (`lighting-timings.csv`). Frame times in ms [95 % interval]; \
         errors are the 8-bit max against exact of the same lighting.\n\n\
         | figure | lighting | scalar phong / hybrid:8 | SIMD phong / hybrid:8 | scalar phong / SIMD hybrid:8 | SIMD flat | SIMD gouraud | SIMD phong | SIMD hybrid:8 | scalar phong | scalar hybrid:8 | max err phong / hybrid:8 (SIMD) |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|\n",
        n = cfg.chart_n(),
        s = cfg.table1.size,
        sh = cfg.table1.shininess,
    );
    for &figure in &cfg.table1.figures {
        for cost in Cost::ALL {
            let Some(g) = cost_group(cfg, groups, costs, figure, cost) else {
                continue;
            };
            let mut cells = Vec::new();
            for (bp, bh) in COST_PAIRS {
                let r = g.ratio(&(Method::Phong.into(), bp), &(Method::Hybrid(8).into(), bh));
                cells.push(fmt_ratio(r));
                if let Some(r) = r {
                    w.write_record([
                        figure.name().to_string(),
                        g.n.to_string(),
                        g.size.to_string(),
                        cost.name().to_string(),
                        bp.to_string(),
                        bh.to_string(),
                        format!("{:.4}", r.median),
                        format!("{:.4}", r.lo),
                        format!("{:.4}", r.hi),
                    ])
                    .map_err(|e| e.to_string())?;
                }
            }
            let time = |m: Method, b: Backend| {
                g.timing(m, b).map_or("–".to_string(), |t| {
                    format!("{:.3} [{:.3}, {:.3}]", t.median_ms, t.ci_lo_ms, t.ci_hi_ms)
                })
            };
            let err = |m: Method| {
                g.configs
                    .iter()
                    .position(|c| *c == (m.into(), Backend::SIMD))
                    .and_then(|i| g.errors[i])
                    .map_or("–".to_string(), |e| e.1.to_string())
            };
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} / {} |",
                figure.name(),
                cost.name(),
                cells[0],
                cells[1],
                cells[2],
                time(Method::Flat, Backend::SIMD),
                time(Method::Gouraud, Backend::SIMD),
                time(Method::Phong, Backend::SIMD),
                time(Method::Hybrid(8), Backend::SIMD),
                time(Method::Phong, Backend::Scalar),
                time(Method::Hybrid(8), Backend::Scalar),
                err(Method::Phong),
                err(Method::Hybrid(8)),
            );
        }
    }
    w.flush().map_err(io(&path))?;
    let p = out.join("lighting.md");
    std::fs::write(&p, md).map_err(io(&p))
}

/// `timings.csv`: every configuration of every scene, as the protocol timed
/// it, with the scene's lighting cost (`default` for Table 1's own).
fn write_timings(groups: &[Group], path: &Path) -> Result<(), String> {
    let mut w = csv::Writer::from_path(path).map_err(|e| format!("{}: {e}", path.display()))?;
    w.write_record([
        "reading",
        "figure",
        "n",
        "triangles",
        "size",
        "method",
        "backend",
        "median_ms",
        "ci_lo_ms",
        "ci_hi_ms",
        "min_ms",
        "frames_per_round",
        "rounds",
        "redone",
        "load",
        "capped",
        "noisy",
        "checksum",
        "visits",
        "cost",
    ])
    .map_err(|e| e.to_string())?;
    for g in groups {
        for (c, t) in g.configs.iter().zip(&g.m.timings) {
            w.write_record([
                g.reading.name().to_string(),
                g.figure.name().to_string(),
                g.n.to_string(),
                g.triangles.to_string(),
                g.size.to_string(),
                c.0.to_string(),
                c.1.to_string(),
                format!("{:.5}", t.median_ms),
                format!("{:.5}", t.ci_lo_ms),
                format!("{:.5}", t.ci_hi_ms),
                format!("{:.5}", t.min_ms),
                t.frames_per_round.to_string(),
                g.m.rounds.to_string(),
                g.m.redone.to_string(),
                format!("{:.3}", g.m.load),
                g.m.capped.to_string(),
                g.m.noisy.to_string(),
                format!("{:016x}", t.checksum),
                g.m.visits.to_string(),
                g.cost.name().to_string(),
            ])
            .map_err(|e| e.to_string())?;
        }
    }
    w.flush().map_err(io(path))
}

/// Criterion's estimate of a benchmark: median and its interval, ns.
#[derive(Clone, Copy, Debug)]
pub struct Estimate {
    /// Median of the samples' per-iteration times.
    pub median: f64,
    /// Lower end of criterion's interval of the median.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

/// Runs Table 1's benchmarks through criterion.
fn run_criterion(cfg: &Config) -> Result<HashMap<String, Estimate>, String> {
    let dir = &cfg.criterion_dir;
    if dir.exists() {
        std::fs::remove_dir_all(dir).map_err(io(dir))?;
    }
    let mut c = cfg.table1.criterion().output_directory(dir);
    table1::register(&mut c, &cfg.table1);
    read_estimates(dir)
}

/// Reads criterion's `new/benchmark.json` and `new/estimates.json` pairs:
/// full benchmark id → median with its interval (ns).
pub fn read_estimates(dir: &Path) -> Result<HashMap<String, Estimate>, String> {
    let mut out = HashMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).map_err(io(&d))? {
            let p = entry.map_err(io(&d))?.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.file_name().is_some_and(|n| n == "benchmark.json")
                && p.parent().is_some_and(|q| q.ends_with("new"))
            {
                let json = |q: &Path| -> Result<serde_json::Value, String> {
                    let text = std::fs::read_to_string(q).map_err(io(q))?;
                    serde_json::from_str(&text).map_err(|e| format!("{}: {e}", q.display()))
                };
                let id = json(&p)?["full_id"]
                    .as_str()
                    .ok_or("benchmark.json without full_id")?
                    .to_string();
                let est = json(&p.with_file_name("estimates.json"))?;
                let m = &est["median"];
                let get = |v: &serde_json::Value| {
                    v.as_f64()
                        .ok_or_else(|| format!("{id}: estimates.json without a median"))
                };
                out.insert(
                    id.clone(),
                    Estimate {
                        median: get(&m["point_estimate"])?,
                        lo: get(&m["confidence_interval"]["lower_bound"])?,
                        hi: get(&m["confidence_interval"]["upper_bound"])?,
                    },
                );
            }
        }
    }
    Ok(out)
}

/// A counted configuration: reading, figure, n, image side, method, backend.
type InstrKey = (String, String, usize, u32, String, String);

/// Instruction counts per frame, with the counted frame's checksum.
pub type Instructions = HashMap<InstrKey, (f64, u64)>;

/// Reads `table1-instructions.csv` if it exists (empty otherwise); counts
/// taken at another revision than this binary's are refused.
pub fn read_instructions(path: &Path) -> Result<Instructions, String> {
    let mut out = HashMap::new();
    if !path.exists() {
        return Ok(out);
    }
    let mut r = csv::Reader::from_path(path).map_err(|e| format!("{}: {e}", path.display()))?;
    for (k, rec) in r.records().enumerate() {
        let rec = rec.map_err(|e| format!("{}: {e}", path.display()))?;
        let f = |i: usize| rec.get(i).unwrap_or("").to_string();
        let bad = |what: &str| format!("{}:{}: bad {what}", path.display(), k + 2);
        if f(8) != env::git_revision() {
            return Err(format!(
                "{}:{}: counted at revision {}, this report is {}: run `report --instructions` again",
                path.display(),
                k + 2,
                f(8),
                env::git_revision()
            ));
        }
        out.insert(
            (
                f(0),
                f(1),
                f(2).parse().map_err(|_| bad("n"))?,
                f(3).parse().map_err(|_| bad("size"))?,
                f(4),
                f(5),
            ),
            (
                f(6).parse().map_err(|_| bad("instruction count"))?,
                u64::from_str_radix(&f(7), 16).map_err(|_| bad("checksum"))?,
            ),
        );
    }
    Ok(out)
}

fn instr_of(instr: &Instructions, g: &Group, m: Method, b: Backend) -> Option<f64> {
    instr.get(&instr_key(g, m, b)).map(|v| v.0)
}

fn instr_key(g: &Group, m: Method, b: Backend) -> InstrKey {
    (
        g.reading.name().to_string(),
        g.figure.name().to_string(),
        g.n,
        g.size,
        m.to_string(),
        b.to_string(),
    )
}

/// Every count must be of the very frame the protocol timed.
fn check_instructions(instr: &Instructions, groups: &[Group]) -> Result<(), String> {
    for g in groups {
        for (c, t) in g.configs.iter().zip(&g.m.timings) {
            if let Some(&(_, sum)) = instr.get(&instr_key(g, c.0.method, c.1))
                && c.0.simd == SimdOptions::default()
                && sum != t.checksum
            {
                return Err(format!(
                    "{}/{}/{}: the frame counted for {} on {} is not the one timed",
                    g.figure,
                    g.reading.name(),
                    g.n,
                    c.0,
                    c.1
                ));
            }
        }
    }
    Ok(())
}

fn fmt_ratio(r: Option<Ratio>) -> String {
    r.map_or("–".into(), |r| {
        format!("{:.2} [{:.2}, {:.2}]", r.median, r.lo, r.hi)
    })
}

/// A Table 1 cell with the marks of its scene: † capped (interval wider
/// than the target when a cap ended the run), ‡ noisy rounds kept.
fn fmt_cell(g: Option<&Group>, r: Option<Ratio>, target: f64) -> String {
    let mut s = fmt_ratio(r);
    if let (Some(g), Some(r)) = (g, r) {
        if g.m.capped && r.half_width() > target {
            s.push('†');
        }
        if g.m.noisy {
            s.push('‡');
        }
    }
    s
}

fn section_heading(bp: Backend, bh: Backend) -> String {
    if bp == bh {
        format!("{bp} phong / {bh} hybrid")
    } else {
        format!("end to end: {bp} phong / {bh} hybrid")
    }
}

const SECTIONS: [(Backend, Backend); 3] = [
    (Backend::Scalar, Backend::Scalar),
    (Backend::SIMD, Backend::SIMD),
    (Backend::Scalar, Backend::SIMD),
];

/// `table1.md` and `table1.csv`.
fn write_table1(
    cfg: &Config,
    groups: &[Group],
    crit: &HashMap<String, Estimate>,
    instr: &Instructions,
    out: &Path,
) -> Result<(), String> {
    let plan = &cfg.table1;
    let find = |r: Reading, f: Figure, n: usize| {
        groups
            .iter()
            .find(|g| g.reading == r && g.figure == f && g.n == n)
    };
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Table 1, regenerated\n\n\
         Ratios of frame times `T(phong) / T(hybrid(L))`, whole frames, shininess {}, one thread. \
         Each cell: the median over the protocol's rounds of the ratio formed within each round, \
         its 95 % order-statistic interval in brackets, and the paper's value in parentheses. \
         The protocol (warm-up, rotating interleaved rounds, quiet gate, stop at a half-width of {} %) \
         is `docs/method.md` §5; the settings, the machine and the revision are in `env.txt`; \
         every configuration's times are in `timings.csv`. † marks a cell whose run hit a cap with its interval \
         wider than the target, ‡ one whose scene had too few quiet rounds (noisy rounds kept); the paper's \
         `n` is undefined, so its values sit beside both readings.\n",
        plan.shininess,
        cfg.protocol.target * 100.0
    );
    let header = |md: &mut String| {
        let mut h = String::from("| n |");
        let mut sep = String::from("|---|");
        for &f in &plan.figures {
            for (k, l) in SEGMENTS.iter().enumerate() {
                let _ = write!(
                    h,
                    " {} |",
                    if k == 0 {
                        format!("{} {l}", title(f))
                    } else {
                        l.to_string()
                    }
                );
                sep.push_str("---|");
            }
        }
        let _ = writeln!(md, "{h}\n{sep}");
    };
    let (mut within, mut cells) = (0usize, 0usize);
    for &reading in &cfg.readings {
        let _ = writeln!(
            md,
            "## n = {}\n\n{}\n",
            match reading {
                Reading::Triangles => "triangles",
                Reading::Pixels => "image side",
            },
            match reading {
                Reading::Triangles => format!(
                    "`n` is the target triangle count (real counts in `table1.csv`), images of {0}×{0}.",
                    plan.size
                ),
                Reading::Pixels => {
                    "`n` is the image side: `n × n` pixels, each figure at its 1000-triangle tessellation."
                        .to_string()
                }
            }
        );
        for (bp, bh) in SECTIONS {
            if !plan.backends.contains(&bp) || !plan.backends.contains(&bh) {
                continue;
            }
            let _ = writeln!(md, "### {}\n", section_heading(bp, bh));
            header(&mut md);
            for &n in &plan.ns {
                let mut row = format!("| {n} |");
                for &f in &plan.figures {
                    for &l in &SEGMENTS {
                        let g = find(reading, f, n);
                        let r = g.and_then(|g| g.cell(l, bp, bh));
                        if let Some(r) = r {
                            cells += 1;
                            within += usize::from(r.half_width() <= cfg.protocol.target);
                        }
                        let paper =
                            table1::paper(f, n, l).map_or("–".into(), |p| format!("{p:.2}"));
                        let _ = write!(row, " {} ({paper}) |", fmt_cell(g, r, cfg.protocol.target));
                    }
                }
                let _ = writeln!(md, "{row}");
            }
            let _ = writeln!(md);
        }
    }
    let _ = writeln!(
        md,
        "{within} of {cells} cells have a 95 % interval within ±{} % of their ratio.\n",
        cfg.protocol.target * 100.0
    );
    trends(&mut md, cfg, groups);
    instructions_section(&mut md, cfg, groups, instr);
    times_section(&mut md, groups);
    floors_section(&mut md, groups);
    criterion_section(&mut md, cfg, groups, crit);
    model_section(&mut md, cfg, groups, instr);

    // table1.csv: the published columns first, then the protocol's.
    let csv_path = out.join("table1.csv");
    let mut w =
        csv::Writer::from_path(&csv_path).map_err(|e| format!("{}: {e}", csv_path.display()))?;
    w.write_record([
        "figure",
        "n",
        "triangles",
        "segment",
        "backend",
        "ratio",
        "paper",
        "phong_ms",
        "hybrid_ms",
        "e2e_ratio",
        "reading",
        "size",
        "ratio_lo",
        "ratio_hi",
        "e2e_lo",
        "e2e_hi",
        "phong_lo_ms",
        "phong_hi_ms",
        "hybrid_lo_ms",
        "hybrid_hi_ms",
        "instr_ratio",
        "rounds",
        "redone",
        "load",
        "capped",
        "criterion_phong_ms",
        "criterion_hybrid_ms",
        "noisy",
    ])
    .map_err(|e| e.to_string())?;
    for g in groups {
        for &b in &plan.backends {
            for &l in &SEGMENTS {
                let (Some(p), Some(h)) =
                    (g.timing(Method::Phong, b), g.timing(Method::Hybrid(l), b))
                else {
                    continue;
                };
                let r = g.cell(l, b, b);
                let e2e = g.cell(l, Backend::Scalar, b);
                let f4 = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v:.4}"));
                let instr_ratio = match (
                    instr_of(instr, g, Method::Phong, b),
                    instr_of(instr, g, Method::Hybrid(l), b),
                ) {
                    (Some(a), Some(c)) => Some(a / c),
                    _ => None,
                };
                let crit_ms = |m: Method| {
                    (g.reading == Reading::Triangles)
                        .then(|| crit.get(&bench_id(g.figure, g.n, m, b)))
                        .flatten()
                        .map(|e| e.median / 1e6)
                };
                // The paper's n is undefined, so its value sits beside both readings.
                let paper = table1::paper(g.figure, g.n, l);
                w.write_record([
                    g.figure.name().to_string(),
                    g.n.to_string(),
                    g.triangles.to_string(),
                    l.to_string(),
                    b.to_string(),
                    f4(r.map(|r| r.median)),
                    paper.map_or(String::new(), |p| format!("{p:.2}")),
                    format!("{:.4}", p.median_ms),
                    format!("{:.4}", h.median_ms),
                    f4(e2e.map(|r| r.median)),
                    g.reading.name().to_string(),
                    g.size.to_string(),
                    f4(r.map(|r| r.lo)),
                    f4(r.map(|r| r.hi)),
                    f4(e2e.map(|r| r.lo)),
                    f4(e2e.map(|r| r.hi)),
                    format!("{:.4}", p.ci_lo_ms),
                    format!("{:.4}", p.ci_hi_ms),
                    format!("{:.4}", h.ci_lo_ms),
                    format!("{:.4}", h.ci_hi_ms),
                    f4(instr_ratio),
                    g.m.rounds.to_string(),
                    g.m.redone.to_string(),
                    format!("{:.3}", g.m.load),
                    g.m.capped.to_string(),
                    f4(crit_ms(Method::Phong)),
                    f4(crit_ms(Method::Hybrid(l))),
                    g.m.noisy.to_string(),
                ])
                .map_err(|e| e.to_string())?;
            }
        }
    }
    w.flush().map_err(io(&csv_path))?;
    let md_path = out.join("table1.md");
    std::fs::write(&md_path, md).map_err(io(&md_path))
}

/// Which reading shows the paper's trends: ratios rising with L along a
/// row, and with n down a column.
fn trends(md: &mut String, cfg: &Config, groups: &[Group]) {
    let plan = &cfg.table1;
    let _ = writeln!(
        md,
        "## The paper's trends under each reading\n\n\
         The paper's table rises along every row (with L: 36 of 36 steps) and, but for 4 steps, down every column (with n: 20 of 24). \
         Here: steps counted as rising when the later ratio is higher; \"clearly\" when the two 95 % intervals do not overlap.\n\n\
         | reading | backends | rising with L | clearly rising with L | rising with n | clearly rising with n |\n|---|---|---|---|---|---|"
    );
    for &reading in &cfg.readings {
        for (bp, bh) in SECTIONS {
            if !plan.backends.contains(&bp) || !plan.backends.contains(&bh) {
                continue;
            }
            let cell = |f: Figure, n: usize, l: u32| {
                groups
                    .iter()
                    .find(|g| g.reading == reading && g.figure == f && g.n == n)
                    .and_then(|g| g.cell(l, bp, bh))
            };
            let (mut up_l, mut clear_l, mut steps_l) = (0, 0, 0);
            let (mut up_n, mut clear_n, mut steps_n) = (0, 0, 0);
            let step = |a: Option<Ratio>,
                        b: Option<Ratio>,
                        up: &mut i32,
                        clear: &mut i32,
                        steps: &mut i32| {
                if let (Some(a), Some(b)) = (a, b) {
                    *steps += 1;
                    *up += i32::from(b.median > a.median);
                    *clear += i32::from(b.lo > a.hi);
                }
            };
            for &f in &plan.figures {
                for &n in &plan.ns {
                    for w in SEGMENTS.windows(2) {
                        step(
                            cell(f, n, w[0]),
                            cell(f, n, w[1]),
                            &mut up_l,
                            &mut clear_l,
                            &mut steps_l,
                        );
                    }
                }
                for w in plan.ns.windows(2) {
                    for &l in &SEGMENTS {
                        step(
                            cell(f, w[0], l),
                            cell(f, w[1], l),
                            &mut up_n,
                            &mut clear_n,
                            &mut steps_n,
                        );
                    }
                }
            }
            let _ = writeln!(
                md,
                "| {} | {} | {up_l} of {steps_l} | {clear_l} of {steps_l} | {up_n} of {steps_n} | {clear_n} of {steps_n} |",
                reading.name(),
                section_heading(bp, bh)
            );
        }
    }
    let _ = writeln!(md);
}

fn instructions_section(md: &mut String, cfg: &Config, groups: &[Group], instr: &Instructions) {
    let _ = writeln!(
        md,
        "## Instructions per frame (callgrind)\n\n\
         The repeatable companion of every time ratio: instructions of one frame \
         (`Ir(2 frames) − Ir(1 frame)`, `valgrind --tool=callgrind`, x86-64-v3 build), from \
         `table1-instructions.csv` ({}). Each cell: `I(phong) / I(hybrid)` of the whole frame; \
         in brackets the same for shading only (frame minus the `null` frame).\n",
        if instr.is_empty() {
            "absent in this run: `report --instructions` writes it"
        } else {
            "`report --instructions`"
        }
    );
    if instr.is_empty() {
        return;
    }
    let _ = writeln!(
        md,
        "| reading | figure | n | null (M) | scalar phong (M) | simd phong (M) | scalar 2 | 4 | 8 | 16 | simd 2 | 4 | 8 | 16 |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for g in groups {
        let null = instr_of(instr, g, Method::Null, Backend::Scalar);
        let mut row = format!(
            "| {} | {} | {} | {} |",
            g.reading.name(),
            g.figure,
            g.n,
            null.map_or("–".into(), |v| format!("{:.2}", v / 1e6))
        );
        for b in Backend::ALL {
            let _ = write!(
                row,
                " {} |",
                instr_of(instr, g, Method::Phong, b)
                    .map_or("–".into(), |v| format!("{:.2}", v / 1e6))
            );
        }
        for b in Backend::ALL {
            for l in SEGMENTS {
                let (p, h) = (
                    instr_of(instr, g, Method::Phong, b),
                    instr_of(instr, g, Method::Hybrid(l), b),
                );
                let _ = write!(
                    row,
                    " {} |",
                    match (p, h, null) {
                        (Some(p), Some(h), Some(z)) =>
                            format!("{:.2} [{:.2}]", p / h, (p - z) / (h - z)),
                        (Some(p), Some(h), None) => format!("{:.2}", p / h),
                        _ => "–".into(),
                    }
                );
            }
        }
        let _ = writeln!(md, "{row}");
    }
    let _ = writeln!(md);
    let _ = cfg;
}

fn times_section(md: &mut String, groups: &[Group]) {
    let _ = writeln!(
        md,
        "## Frame times (ms): median [95 % interval], min\n\n\
         | reading | figure | n | size | triangles | rounds (redone) | load | method | scalar | simd |\n|---|---|---|---|---|---|---|---|---|---|"
    );
    for g in groups {
        let mut methods = vec![Method::Floor, Method::Null, Method::Phong];
        methods.extend(SEGMENTS.map(Method::Hybrid));
        for m in methods {
            let cell = |b: Backend| {
                g.timing(m, b).map_or("–".into(), |t| {
                    format!(
                        "{:.3} [{:.3}, {:.3}], {:.3}",
                        t.median_ms, t.ci_lo_ms, t.ci_hi_ms, t.min_ms
                    )
                })
            };
            let _ = writeln!(
                md,
                "| {} | {} | {} | {}² | {} | {} ({}){} | {:.2} | {m} | {} | {} |",
                g.reading.name(),
                g.figure,
                g.n,
                g.size,
                g.triangles,
                g.m.rounds,
                g.m.redone,
                if g.m.capped { ", capped" } else { "" },
                g.m.load,
                cell(Backend::Scalar),
                if !m.is_lit() {
                    "(no backend)".into()
                } else {
                    cell(Backend::SIMD)
                },
            );
        }
    }
    let _ = writeln!(md);
}

fn criterion_section(
    md: &mut String,
    cfg: &Config,
    groups: &[Group],
    crit: &HashMap<String, Estimate>,
) {
    let _ = writeln!(
        md,
        "## criterion beside the protocol (n = triangles)\n\n\
         `cargo bench -p segshade-benches --bench table1` times the same configurations with criterion \
         (each benchmark alone, one after another; the median of its samples' mean frame times, with \
         criterion's bootstrap interval). The table above comes from the protocol only. Here both \
         medians, ms, and whether their intervals overlap.\n"
    );
    if crit.is_empty() {
        let _ = writeln!(md, "(criterion was not run in this report.)\n");
        return;
    }
    let _ = writeln!(
        md,
        "| figure | n | method | backend | protocol | criterion | criterion / protocol | overlap |\n|---|---|---|---|---|---|---|---|"
    );
    let (mut agree, mut total) = (0, 0);
    for g in groups.iter().filter(|g| g.reading == Reading::Triangles) {
        for m in cfg.table1.methods() {
            for &b in &cfg.table1.backends {
                let (Some(t), Some(e)) = (g.timing(m, b), crit.get(&bench_id(g.figure, g.n, m, b)))
                else {
                    continue;
                };
                let (lo, mid, hi) = (e.lo / 1e6, e.median / 1e6, e.hi / 1e6);
                let overlap = lo <= t.ci_hi_ms && t.ci_lo_ms <= hi;
                total += 1;
                agree += usize::from(overlap);
                let _ = writeln!(
                    md,
                    "| {} | {} | {m} | {b} | {:.3} [{:.3}, {:.3}] | {mid:.3} [{lo:.3}, {hi:.3}] | {:.3} | {} |",
                    g.figure,
                    g.n,
                    t.median_ms,
                    t.ci_lo_ms,
                    t.ci_hi_ms,
                    mid / t.median_ms,
                    if overlap { "yes" } else { "**no**" }
                );
            }
        }
    }
    let _ = writeln!(
        md,
        "\n{agree} of {total} configurations: criterion's interval overlaps the protocol's.\n"
    );
}

fn model_section(md: &mut String, cfg: &Config, groups: &[Group], instr: &Instructions) {
    let _ = writeln!(
        md,
        "## A cost model of the frame\n\n\
         Fitted per figure and backend to every timed cell of both readings (`null`, Phong, hybrid:2…16; \
         least squares on the relative error; `benches/src/model.rs`): \
         `T = c₀ + c_A·image pixels + c_T·triangles + c_S·spans + c_P·Phong pixels + c_F·hybrid fill pixels + c_E·lit endpoints + c_PS·Phong spans + c_HS·hybrid spans` \
         (Phong and hybrid spans: the spans again, in a Phong and in a hybrid frame, for what shading a span costs beyond \
         generating it; two terms, because a SIMD hybrid span's glue costs far more than a Phong span's); \
         for the SIMD backend the Phong and fill terms count 8-pixel vectors (`Σ ⌈w/8⌉` over the spans' widths `w`), \
         the unit it shades in. Coefficients in ns per unit (c₀ in µs).\n\n\
         | figure | backend | {} | worst cell | its error |\n|---|---|{}---|---|",
        model::TERMS.join(" | "),
        "---|".repeat(model::TERMS.len())
    );
    model_rows(md, cfg, groups, &|gs, b| model::samples(gs, b), &|k, c| {
        if k == 0 {
            format!("{:.1}", c * 1e3)
        } else {
            format!("{:.3}", c * 1e6)
        }
    });
    let _ = writeln!(
        md,
        "\n### The same model of instructions\n\n\
         The nine terms fitted, per figure and backend, to callgrind's instructions per frame of the same \
         cells (`table1-instructions.csv`; repeatable, so a misfit here is the model's, not the machine's). \
         Coefficients in instructions per unit (c₀ in thousands).\n\n\
         | figure | backend | {} | worst cell | its error |\n|---|---|{}---|---|",
        model::TERMS.join(" | "),
        "---|".repeat(model::TERMS.len())
    );
    model_rows(
        md,
        cfg,
        groups,
        &|gs, b| model::samples_of(gs, b, |g, m, b| instr_of(instr, g, m, b)),
        &|k, c| {
            if k == 0 {
                format!("{:.1}", c / 1e3)
            } else {
                format!("{c:.2}")
            }
        },
    );
    let _ = writeln!(
        md,
        "\n### What a row's ratios imply\n\n\
         Reading a row by the simplest model, `1/R(L) = a + b/L`: `b` is lighting one endpoint per `L` pixels \
         as a share of a Phong frame, `a` the rest of a hybrid frame. Fitted to the paper's rows and to ours \
         (n = triangles, both backends):\n\n\
         | figure | n | paper a | paper b | scalar a | scalar b | simd a | simd b |\n|---|---|---|---|---|---|---|---|"
    );
    for &f in &cfg.table1.figures {
        for &n in &cfg.table1.ns {
            let paper: Option<Vec<f64>> =
                SEGMENTS.iter().map(|&l| table1::paper(f, n, l)).collect();
            let ours = |b: Backend| -> Option<(f64, f64)> {
                let g = groups
                    .iter()
                    .find(|g| g.reading == Reading::Triangles && g.figure == f && g.n == n)?;
                let r: Option<Vec<f64>> = SEGMENTS
                    .iter()
                    .map(|&l| g.cell(l, b, b).map(|r| r.median))
                    .collect();
                Some(model::inverse_fit(&SEGMENTS, &r?))
            };
            let ab = |x: Option<(f64, f64)>| {
                x.map_or("– | –".into(), |(a, b)| format!("{a:.2} | {b:.2}"))
            };
            let _ = writeln!(
                md,
                "| {f} | {n} | {} | {} | {} |",
                ab(paper.map(|p| model::inverse_fit(&SEGMENTS, &p))),
                ab(ours(Backend::Scalar)),
                ab(ours(Backend::SIMD))
            );
        }
    }
    let _ = writeln!(md);
}

/// A first run's ratios by the values of its key columns.
type FirstRun = HashMap<Vec<String>, (f64, f64, f64)>;

/// The ratios of a first run's CSV (`table1.csv`, `lighting.csv`): the
/// values of the columns `keys` → `(ratio, ratio_lo, ratio_hi)`.
fn read_ratios(path: &Path, keys: &[&str]) -> Result<FirstRun, String> {
    let bad = |e: csv::Error| format!("{}: {e}", path.display());
    let mut r = csv::Reader::from_path(path).map_err(bad)?;
    let head: Vec<String> = r.headers().map_err(bad)?.iter().map(String::from).collect();
    let col = |name: &str| {
        head.iter()
            .position(|h| h == name)
            .ok_or_else(|| format!("{}: no column {name}", path.display()))
    };
    let key_cols: Vec<usize> = keys.iter().map(|k| col(k)).collect::<Result<_, _>>()?;
    let (cx, clo, chi) = (col("ratio")?, col("ratio_lo")?, col("ratio_hi")?);
    let mut first = FirstRun::new();
    for rec in r.records() {
        let rec = rec.map_err(bad)?;
        let g = |i: usize| rec.get(i).unwrap_or("").to_string();
        let num = |i: usize| {
            g(i).parse::<f64>()
                .map_err(|_| format!("{}: bad number '{}'", path.display(), g(i)))
        };
        first.insert(
            key_cols.iter().map(|&i| g(i)).collect(),
            (num(cx)?, num(clo)?, num(chi)?),
        );
    }
    Ok(first)
}

/// Whether a second run's ratio's interval overlaps the first's `(lo, hi)`.
fn overlap_of((lo, hi): (f64, f64), two: &Ratio) -> bool {
    lo <= two.hi && two.lo <= hi
}

/// Runs the protocol's Table 1 again (both readings) and writes
/// `reproducibility.md` (and the second run's `reproducibility.csv`)
/// beside the `table1.csv` already in `out`: per cell both ratios and
/// whether their intervals overlap.
pub fn reproduce(cfg: &Config, out: &Path) -> Result<(), String> {
    let first = read_ratios(
        &out.join("table1.csv"),
        &["reading", "figure", "n", "segment", "backend"],
    )?;
    // The same design as the first run: the chart's variants in their
    // scenes too, and the lighting-cost scenes.
    let all = measure_groups(cfg, true)?;
    write_timings(&all, &out.join("reproducibility-timings.csv"))?;
    let (groups, costs) = split(all);
    let mut md = String::from(
        "# Two runs of Table 1\n\nThe protocol's Table 1 (both readings, both backends) measured twice on the same \
         committed code: the first run is `table1.csv`, the second `reproducibility-timings.csv` (its frame times). \
         Per cell: both ratios with their 95 % intervals, and whether the intervals overlap. Settings and \
         machine: `env.txt`.\n\n",
    );
    let mut rows = String::new();
    let (mut overlap, mut total, mut worst) = (0usize, 0usize, (0.0f64, String::new()));
    for g in &groups {
        for &b in &cfg.table1.backends {
            for &l in &SEGMENTS {
                let Some(two) = g.cell(l, b, b) else { continue };
                let key = [
                    g.reading.name().to_string(),
                    g.figure.name().to_string(),
                    g.n.to_string(),
                    l.to_string(),
                    b.to_string(),
                ];
                let Some(&(m1, lo1, hi1)) = first.get(&key[..]) else {
                    continue;
                };
                let ok = overlap_of((lo1, hi1), &two);
                total += 1;
                overlap += usize::from(ok);
                let diff = (two.median / m1 - 1.0).abs();
                let name = format!("{}/{}/{}/hybrid:{l}/{b}", key[0], key[1], key[2]);
                if diff > worst.0 {
                    worst = (diff, name.clone());
                }
                let _ = writeln!(
                    rows,
                    "| {} | {} | {} | {l} | {b} | {m1:.3} [{lo1:.3}, {hi1:.3}] | {:.3} [{:.3}, {:.3}] | {:+.1} % | {} |",
                    key[0],
                    key[1],
                    key[2],
                    two.median,
                    two.lo,
                    two.hi,
                    (two.median / m1 - 1.0) * 100.0,
                    if ok { "yes" } else { "**no**" }
                );
            }
        }
    }
    if total == 0 {
        return Err(format!(
            "{}: no cell of this run matches the first run's (another plan?)",
            out.join("table1.csv").display()
        ));
    }
    let _ = writeln!(
        md,
        "**{overlap} of {total} cells ({:.1} %) have overlapping intervals**; the largest difference of medians is {:.1} % ({}).\n\n\
         | reading | figure | n | L | backend | run 1 | run 2 | run 2 / run 1 | overlap |\n|---|---|---|---|---|---|---|---|---|\n{rows}",
        100.0 * overlap as f64 / total.max(1) as f64,
        worst.0 * 100.0,
        worst.1
    );
    md.push_str(&reproduce_lighting(cfg, &groups, &costs, out)?);
    let p = out.join("reproducibility.md");
    std::fs::write(&p, md).map_err(io(&p))
}

/// The lighting-cost table's ratios of this run against `lighting.csv`'s:
/// a section of `reproducibility.md`.
fn reproduce_lighting(
    cfg: &Config,
    groups: &[Group],
    costs: &[Group],
    out: &Path,
) -> Result<String, String> {
    let first = read_ratios(
        &out.join("lighting.csv"),
        &["figure", "cost", "phong_backend", "hybrid_backend"],
    )?;
    let (mut rows, mut overlap, mut total) = (String::new(), 0usize, 0usize);
    for &figure in &cfg.table1.figures {
        for cost in Cost::ALL {
            let Some(g) = cost_group(cfg, groups, costs, figure, cost) else {
                continue;
            };
            for (bp, bh) in COST_PAIRS {
                let Some(two) =
                    g.ratio(&(Method::Phong.into(), bp), &(Method::Hybrid(8).into(), bh))
                else {
                    continue;
                };
                let key = [
                    figure.name().to_string(),
                    cost.name().to_string(),
                    bp.to_string(),
                    bh.to_string(),
                ];
                let Some(&(m1, lo1, hi1)) = first.get(&key[..]) else {
                    continue;
                };
                let ok = overlap_of((lo1, hi1), &two);
                total += 1;
                overlap += usize::from(ok);
                let _ = writeln!(
                    rows,
                    "| {} | {} | phong {bp} / hybrid:8 {bh} | {m1:.3} [{lo1:.3}, {hi1:.3}] | {:.3} [{:.3}, {:.3}] | {:+.1} % | {} |",
                    key[0],
                    key[1],
                    two.median,
                    two.lo,
                    two.hi,
                    (two.median / m1 - 1.0) * 100.0,
                    if ok { "yes" } else { "**no**" }
                );
            }
        }
    }
    Ok(format!(
        "\n## The lighting-cost table (`lighting.md`)\n\n**{overlap} of {total} ratios have overlapping intervals.**\n\n\
         | figure | lighting | ratio | run 1 | run 2 | run 2 / run 1 | overlap |\n|---|---|---|---|---|---|---|\n{rows}"
    ))
}
fn title(f: Figure) -> &'static str {
    match f {
        Figure::Sphere => "Sphere",
        Figure::Teapot => "Teapot",
        Figure::Robot => "Robot",
    }
}

/// The methods of the accuracy sweep, on every backend that has them.
fn sweep_methods() -> Vec<Method> {
    let mut v = vec![
        Method::Exact,
        Method::Phong,
        Method::Taylor,
        Method::Gouraud,
    ];
    v.extend(SEGMENTS.map(Method::Hybrid));
    v.extend([
        Method::Hermite(32),
        Method::Coarse(4),
        Method::CoarseReplicate(4),
        Method::Adaptive(segshade::DEFAULT_BUDGET),
    ]);
    v.push(Method::Flat);
    v
}

/// `accuracy.csv`: the error of every method × backend × figure × n ×
/// shininess against exact, from untimed renders (the times are the
/// protocol's, in `table1.csv`, `timings.csv` and `speed_vs_error.csv`).
pub fn write_accuracy(cfg: &Config, out: &Path) -> Result<(), String> {
    let a = &cfg.accuracy;
    let path = out.join("accuracy.csv");
    let mut w = csv::Writer::from_path(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    w.write_record([
        "figure",
        "n",
        "triangles",
        "size",
        "shininess",
        "method",
        "segment",
        "backend",
        "pixels",
        "max_err",
        "mean_err",
        "rmse",
        "psnr_db",
        "share_over_1",
        "float_max_err",
        "float_mean_err",
        "float_rmse",
        "float_psnr_db",
        "flip_mean",
    ])
    .map_err(|e| e.to_string())?;
    let scenes = a.figures.len() * a.ns.len() * a.shininess.len();
    let progress = bar(scenes, "accuracy sweep", cfg.progress);
    let capture = RenderOptions {
        threads: 1,
        intensity: true,
    };
    for &f in &a.figures {
        for &n in &a.ns {
            let mesh = f.mesh(n);
            for &s in &a.shininess {
                let scene = Scene::new(&mesh, a.size, s).map_err(|e| e.to_string())?;
                let truth = segshade::render(&scene, Method::Exact, Backend::Scalar, &capture)
                    .map_err(|e| e.to_string())?;
                for b in Backend::ALL {
                    for m in sweep_methods().into_iter().filter(|&m| b.supports(m)) {
                        let frame =
                            segshade::render(&scene, m, b, &segshade::RenderOptions::default())
                                .map_err(|e| e.to_string())?;
                        let captured =
                            segshade::render(&scene, m, b, &capture).map_err(|e| e.to_string())?;
                        if captured.color != frame.color {
                            return Err(format!(
                                "{f}/{n}/{m}/{b}: capturing intensities changed the frame"
                            ));
                        }
                        let e = compare_with_flip(&captured, &truth, PixelsPerDegree::DEFAULT)
                            .map_err(|e| e.to_string())?;
                        let fl = e.float.unwrap_or_default();
                        w.write_record([
                            f.name().to_string(),
                            n.to_string(),
                            mesh.triangles.len().to_string(),
                            a.size.to_string(),
                            s.to_string(),
                            m.family().to_string(),
                            m.segment().map_or(String::new(), |l| l.to_string()),
                            b.to_string(),
                            e.pixels.to_string(),
                            e.max_err.to_string(),
                            format!("{:.6}", e.mean_err),
                            format!("{:.6}", e.rmse),
                            format!("{:.3}", e.psnr_db),
                            format!("{:.6}", e.share_over_1),
                            format!("{:.6}", fl.max_err),
                            format!("{:.6}", fl.mean_err),
                            format!("{:.6}", fl.rmse),
                            format!("{:.3}", fl.psnr_db),
                            format!("{:.6}", e.flip_mean.unwrap_or(f64::NAN)),
                        ])
                        .map_err(|e| e.to_string())?;
                    }
                }
                progress.inc(1);
            }
        }
    }
    progress.finish();
    w.flush().map_err(io(&path))
}

/// The teapot by every method of the accuracy sweep on each backend, and
/// each one's error map against exact, into `out/images` (untimed).
pub fn write_images(cfg: &Config, out: &Path) -> Result<(), String> {
    let n = cfg.chart_n();
    let scene =
        Scene::new(&Figure::Teapot.mesh(n), cfg.image_size, 32.0).map_err(|e| e.to_string())?;
    let truth = segshade::render(
        &scene,
        Method::Exact,
        Backend::Scalar,
        &segshade::RenderOptions::default(),
    )
    .map_err(|e| e.to_string())?;
    let jobs: Vec<(Method, Backend)> = Backend::ALL
        .iter()
        .flat_map(|&b| {
            sweep_methods()
                .into_iter()
                .filter(move |&m| b.supports(m))
                .map(move |m| (m, b))
        })
        .collect();
    let progress = bar(jobs.len(), "images", cfg.progress);
    for (m, b) in jobs {
        let f = segshade::render(&scene, m, b, &segshade::RenderOptions::default())
            .map_err(|e| e.to_string())?;
        let stem = format!("teapot-{}-{b}", m.to_string().replace(':', ""));
        image::write_png(
            &out.join("images").join(format!("{stem}.png")),
            f.width,
            f.height,
            &f.rgba8(),
        )?;
        if m != Method::Exact {
            image::error_map_with_bar(&f, &truth, 64.0)
                .write_png(&out.join("images").join(format!("{stem}-error.png")))?;
        }
        progress.inc(1);
    }
    progress.finish();
    Ok(())
}
/// Every variant on the chart: all methods and segment lengths on both
/// backends, and the SIMD backend's rsqrt variants, batch widths and strategies.
pub fn chart_variants() -> Vec<Cfg> {
    let mut v: Vec<(Variant, Backend)> = Vec::new();
    let segments = [2u32, 4, 8, 16, 32, 64];
    for m in [
        Method::Exact,
        Method::Phong,
        Method::Taylor,
        Method::Gouraud,
        Method::Flat,
        Method::Adaptive(segshade::DEFAULT_BUDGET),
    ]
    .into_iter()
    .chain(segments.map(Method::Hybrid))
    .chain([
        Method::Hermite(16),
        Method::Hermite(32),
        Method::Coarse(2),
        Method::Coarse(4),
        Method::CoarseReplicate(4),
    ]) {
        v.push((m.into(), Backend::Scalar));
    }
    let parse = |s: &str| s.parse::<Variant>().expect("known variant");
    for r in ["estimate", "newton", "sqrt"] {
        v.push((parse(&format!("phong@{r}")), Backend::SIMD));
        for l in segments {
            v.push((parse(&format!("hybrid:{l}@{r}")), Backend::SIMD));
        }
    }
    for extra in [
        "gouraud",
        "flat",
        "taylor",
        "hermite:16",
        "hermite:32",
        "coarse:2",
        "coarse:4",
        "coarse:4@replicate",
        "adaptive",
        "adaptive:4",
        "hybrid:8@b4",
        "hybrid:8@b16",
        "hybrid:8@span",
    ] {
        v.push((parse(extra), Backend::SIMD));
    }
    v.retain(|(m, b)| b.supports(m.method) && Backend::ALL.contains(b));
    v
}

/// A short label (`hybrid:8 b4`) and the series (colour) of a chart point.
fn short_label(v: &Variant, b: Backend) -> (String, String) {
    if b == Backend::Scalar {
        return (v.method.to_string(), "scalar".into());
    }
    let d = SimdOptions::default();
    let mut label = v.method.to_string();
    if v.simd.batch != d.batch {
        let tokens = v.simd.to_string();
        let _ = write!(label, " {}", tokens.split('+').next().unwrap_or(""));
    }
    if v.simd.strategy != d.strategy {
        label.push_str(" per-span");
    }
    let series = match v.simd.rsqrt {
        segshade::Rsqrt::Newton => "simd newton".to_string(),
        segshade::Rsqrt::Estimate => "simd estimate".to_string(),
        segshade::Rsqrt::Sqrt => "simd sqrt rsqrt".to_string(),
        // AVX-512 builds have one more.
        #[allow(unreachable_patterns)]
        other => format!("simd {}", other.name()),
    };
    (label, series)
}

/// The chart's points: every chart variant of the chart's scenes, timed in
/// the same protocol rounds as Table 1's row there.
fn write_chart(cfg: &Config, groups: &[Group], out: &Path) -> Result<(), String> {
    let n = cfg.chart_n();
    let mut points = Vec::new();
    for g in groups
        .iter()
        .filter(|g| g.reading == Reading::Triangles && g.n == n)
    {
        for (i, c) in g.configs.iter().enumerate() {
            let (v, b) = c;
            let Some((rmse, max_err, flip)) = g.errors[i] else {
                continue; // null: nothing drawn, no error
            };
            if !chart_variants().contains(c) {
                continue;
            }
            let t = &g.m.timings[i];
            let (label, series) = short_label(v, *b);
            points.push(Point {
                figure: format!("{} (n = {n}, {}²)", g.figure, g.size),
                label,
                series,
                backend: b.to_string(),
                ms: t.median_ms,
                ms_lo: t.ci_lo_ms,
                ms_hi: t.ci_hi_ms,
                rmse,
                max_err: max_err as f64,
                flip,
                paper: *b == Backend::Scalar && matches!(v.method, Method::Hybrid(_)),
            });
        }
    }
    chart::draw(&points, &out.join("speed_vs_error"))?;
    // The chart's data, so that it can be redrawn or checked.
    let path = out.join("speed_vs_error.csv");
    let mut w = csv::Writer::from_path(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    w.write_record([
        "figure",
        "variant",
        "series",
        "backend",
        "median_ms",
        "ci_lo_ms",
        "ci_hi_ms",
        "rmse",
        "max_err",
        "paper_method",
        "flip_mean",
    ])
    .map_err(|e| e.to_string())?;
    for p in &points {
        w.write_record([
            &p.figure,
            &p.label,
            &p.series,
            &p.backend,
            &format!("{:.4}", p.ms),
            &format!("{:.4}", p.ms_lo),
            &format!("{:.4}", p.ms_hi),
            &format!("{:.6}", p.rmse),
            &p.max_err.to_string(),
            &p.paper.to_string(),
            &format!("{:.6}", p.flip),
        ])
        .map_err(|e| e.to_string())?;
    }
    w.flush().map_err(io(&path))
}

/// Every frame against its floor: `T(x) / T(floor)` within rounds, for the
/// frame's fixed cost (`null`) and the Table 1 methods.
fn floors_section(md: &mut String, groups: &[Group]) {
    let _ = writeln!(
        md,
        "## Frames against their floor\n\n\
         `T(x) / T(floor)` formed within rounds, median [95 % interval]: `floor` is the frame's memory \
         traffic alone (clearing plus a depth-tested constant write of the covered pixels), `null` the \
         whole pipeline shading nothing (`docs/method.md` §5.2).\n\n\
         | reading | figure | n | floor ms | null | scalar phong | scalar hybrid:8 | simd phong | simd hybrid:8 |\n|---|---|---|---|---|---|---|---|---|"
    );
    let floor: Cfg = (Method::Floor.into(), Backend::Scalar);
    for g in groups {
        let r = |m: Method, b: Backend| fmt_ratio(g.ratio(&(m.into(), b), &floor));
        let t = g.timing(Method::Floor, Backend::Scalar);
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            g.reading.name(),
            g.figure,
            g.n,
            t.map_or("–".into(), |t| format!(
                "{:.3} [{:.3}, {:.3}]",
                t.median_ms, t.ci_lo_ms, t.ci_hi_ms
            )),
            r(Method::Null, Backend::Scalar),
            r(Method::Phong, Backend::Scalar),
            r(Method::Hybrid(8), Backend::Scalar),
            r(Method::Phong, Backend::SIMD),
            r(Method::Hybrid(8), Backend::SIMD),
        );
    }
    let _ = writeln!(md);
}

/// The rows of a cost-model table: per figure and backend, the model fitted
/// to `samples`, its coefficients as `coef` writes them, and its worst cell.
fn model_rows(
    md: &mut String,
    cfg: &Config,
    groups: &[Group],
    samples: &dyn Fn(&[Group], Backend) -> Vec<model::Sample>,
    coef: &dyn Fn(usize, f64) -> String,
) {
    for &f in &cfg.table1.figures {
        let gs: Vec<Group> = groups.iter().filter(|g| g.figure == f).cloned().collect();
        for &b in &cfg.table1.backends {
            let Some(fit) = model::fit(&samples(&gs, b)) else {
                let _ = writeln!(md, "| {f} | {b} | (too few cells to fit) |");
                continue;
            };
            let (worst, cell) = fit.worst();
            let cs: Vec<String> = fit.c.iter().enumerate().map(|(k, &c)| coef(k, c)).collect();
            let _ = writeln!(
                md,
                "| {f} | {b} | {} | {cell} | {:.1} % |",
                cs.join(" | "),
                worst * 100.0
            );
        }
    }
}
