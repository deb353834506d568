//! Writes `results/` (DESIGN §7) from one run on one machine:
//! `table1.md`/`.csv` from criterion's estimates, `accuracy.csv`,
//! `speed_vs_error.svg`, `images/` and `env.txt`.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use indicatif::{ProgressBar, ProgressStyle};
use segshade::metrics::compare;
use segshade::{Backend, Figure, Frame, Method, RenderOptions, Scene, SimdOptions, Variant};

use crate::chart::{self, Point};
use crate::table1::{self, Plan, SEGMENTS, bench_id};
use crate::{env, time_frames};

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
    /// Timed renders per row (the median is reported).
    pub repeat: usize,
}

/// Everything one report run does.
#[derive(Clone, Debug)]
pub struct Config {
    /// Table 1 through criterion.
    pub table1: Plan,
    /// The accuracy sweep.
    pub accuracy: Accuracy,
    /// Image side of the teapot renders and error maps.
    pub image_size: u32,
    /// The chart's scenes: figures at n = 1000 (or the table's largest n).
    pub chart_size: u32,
    /// Timed renders per chart point.
    pub chart_repeat: usize,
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
            accuracy: Accuracy {
                figures: Figure::ALL.to_vec(),
                ns: table1::NS.to_vec(),
                size: 1024,
                shininess: vec![8.0, 32.0, 128.0, 1024.0],
                repeat: 5,
            },
            image_size: 1024,
            chart_size: 1024,
            chart_repeat: 7,
            criterion_dir,
            progress: true,
        }
    }

    /// A quick report for CI: small sizes, few samples; every file is
    /// produced and well-formed, the timings mean nothing.
    pub fn quick(criterion_dir: PathBuf) -> Config {
        Config {
            table1: Plan::quick(),
            accuracy: Accuracy {
                ns: vec![50],
                size: 64,
                repeat: 1,
                ..Config::full(PathBuf::new()).accuracy
            },
            image_size: 96,
            chart_size: 96,
            chart_repeat: 1,
            criterion_dir,
            progress: false,
        }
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
    let medians = run_table1(cfg)?;
    write_table1(&cfg.table1, &medians, out)?;
    write_accuracy(cfg, out)?;
    write_images(cfg, out)?;
    write_chart(cfg, out)?;
    let p = &cfg.table1;
    let settings = format!(
        "criterion: warm-up {:?}, measurement {:?}, {} samples per benchmark, median of the samples reported\n\
         table1: figures {:?}, n {:?}, {}², shininess {}, one thread\n\
         accuracy: n {:?}, {}², shininess {:?}, median of {} frames\n",
        p.warm_up,
        p.measurement,
        p.samples,
        p.figures.iter().map(|f| f.name()).collect::<Vec<_>>(),
        p.ns,
        p.size,
        p.shininess,
        cfg.accuracy.ns,
        cfg.accuracy.size,
        cfg.accuracy.shininess,
        cfg.accuracy.repeat
    );
    let path = out.join("env.txt");
    std::fs::write(&path, env::describe(1, &settings)).map_err(io(&path))?;
    Ok(())
}

/// Runs Table 1's benchmarks and returns the median time (ns) of each id.
fn run_table1(cfg: &Config) -> Result<HashMap<String, f64>, String> {
    let dir = &cfg.criterion_dir;
    if dir.exists() {
        std::fs::remove_dir_all(dir).map_err(io(dir))?;
    }
    let mut c = cfg.table1.criterion().output_directory(dir);
    table1::register(&mut c, &cfg.table1);
    read_estimates(dir)
}

/// Reads criterion's `new/benchmark.json` and `new/estimates.json` pairs:
/// full benchmark id → median (ns).
pub fn read_estimates(dir: &Path) -> Result<HashMap<String, f64>, String> {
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
                let median = est["median"]["point_estimate"]
                    .as_f64()
                    .ok_or("estimates.json without a median")?;
                out.insert(id, median);
            }
        }
    }
    Ok(out)
}

fn title(f: Figure) -> &'static str {
    match f {
        Figure::Sphere => "Sphere",
        Figure::Teapot => "Teapot",
        Figure::Robot => "Robot",
    }
}

fn write_table1(plan: &Plan, ns_of: &HashMap<String, f64>, out: &Path) -> Result<(), String> {
    let t = |f: Figure, n: usize, m: Method, b: Backend| -> Result<f64, String> {
        let id = bench_id(f, n, m, b);
        ns_of
            .get(&id)
            .copied()
            .ok_or_else(|| format!("no criterion estimate for {id}"))
    };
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
    ])
    .map_err(|e| e.to_string())?;
    let mut md = String::new();
    let tri: HashMap<(Figure, usize), usize> = plan
        .figures
        .iter()
        .flat_map(|&f| {
            plan.ns
                .iter()
                .map(move |&n| ((f, n), f.mesh(n).triangles.len()))
        })
        .collect();
    let _ = writeln!(
        md,
        "# Table 1, regenerated\n\nRatio of frame times `T(phong) / T(hybrid(L))`, whole frames of {0}×{0}, shininess {1}, one thread; \
         each cell is ours with the paper's value in parentheses. `n` is the target triangle count (the real counts are in `table1.csv`). \
         Medians of criterion samples from one run on one machine (`env.txt`).\n",
        plan.size, plan.shininess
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
    let sections: Vec<(String, Backend, Backend)> = {
        let mut s: Vec<(String, Backend, Backend)> = plan
            .backends
            .iter()
            .map(|&b| (format!("## {b} phong / {b} hybrid"), b, b))
            .collect();
        if plan.backends.contains(&Backend::Scalar) && plan.backends.contains(&Backend::Simd) {
            s.push((
                "## End to end: scalar phong / simd hybrid".into(),
                Backend::Scalar,
                Backend::Simd,
            ));
        }
        s
    };
    for (heading, bp, bh) in &sections {
        let _ = writeln!(md, "{heading}\n");
        header(&mut md);
        for &n in &plan.ns {
            let mut row = format!("| {n} |");
            for &f in &plan.figures {
                for &l in &SEGMENTS {
                    let ratio = t(f, n, Method::Phong, *bp)? / t(f, n, Method::Hybrid(l), *bh)?;
                    let paper = table1::paper(f, n, l).map_or("–".into(), |p| format!("{p:.2}"));
                    let _ = write!(row, " {ratio:.2} ({paper}) |");
                }
            }
            let _ = writeln!(md, "{row}");
        }
        let _ = writeln!(md);
    }
    let _ = writeln!(
        md,
        "## Median frame times (ms)\n\n| figure | n | triangles | method | {} |\n|---|---|---|---|{}",
        plan.backends
            .iter()
            .map(|b| b.name())
            .collect::<Vec<_>>()
            .join(" | "),
        "---|".repeat(plan.backends.len())
    );
    for &f in &plan.figures {
        for &n in &plan.ns {
            for m in plan.methods() {
                let cells: Result<Vec<String>, String> = plan
                    .backends
                    .iter()
                    .map(|&b| Ok(format!("{:.3}", t(f, n, m, b)? / 1e6)))
                    .collect();
                let _ = writeln!(
                    md,
                    "| {f} | {n} | {} | {m} | {} |",
                    tri[&(f, n)],
                    cells?.join(" | ")
                );
            }
        }
    }
    for &b in &plan.backends {
        for &f in &plan.figures {
            for &n in &plan.ns {
                for &l in &SEGMENTS {
                    let (p, h) = (t(f, n, Method::Phong, b)?, t(f, n, Method::Hybrid(l), b)?);
                    let e2e = if plan.backends.contains(&Backend::Scalar) {
                        t(f, n, Method::Phong, Backend::Scalar)? / h
                    } else {
                        f64::NAN
                    };
                    let paper = table1::paper(f, n, l).map_or(String::new(), |p| format!("{p:.2}"));
                    w.write_record([
                        f.name().to_string(),
                        n.to_string(),
                        tri[&(f, n)].to_string(),
                        l.to_string(),
                        b.to_string(),
                        format!("{:.4}", p / h),
                        paper,
                        format!("{:.4}", p / 1e6),
                        format!("{:.4}", h / 1e6),
                        format!("{e2e:.4}"),
                    ])
                    .map_err(|e| e.to_string())?;
                }
            }
        }
    }
    w.flush().map_err(io(&csv_path))?;
    let md_path = out.join("table1.md");
    std::fs::write(&md_path, md).map_err(io(&md_path))
}

/// The methods of the accuracy sweep, on every backend that has them.
fn sweep_methods() -> Vec<Method> {
    let mut v = vec![Method::Exact, Method::Phong, Method::Gouraud];
    v.extend(SEGMENTS.map(Method::Hybrid));
    v.push(Method::Flat);
    v
}

fn write_accuracy(cfg: &Config, out: &Path) -> Result<(), String> {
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
        "median_ms",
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
                let truth = segshade::render_with(&scene, Method::Exact, Backend::Scalar, &capture)
                    .map_err(|e| e.to_string())?;
                for b in Backend::ALL {
                    for m in sweep_methods().into_iter().filter(|&m| b.supports(m)) {
                        let (frame, ms) =
                            time_frames(&scene, m, b, &SimdOptions::default(), a.repeat);
                        let captured = segshade::render_with(&scene, m, b, &capture)
                            .map_err(|e| e.to_string())?;
                        if captured.color != frame.color {
                            return Err(format!(
                                "{f}/{n}/{m}/{b}: capturing intensities changed the frame"
                            ));
                        }
                        let e = compare(&captured, &truth);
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
                            format!("{ms:.4}"),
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

fn write_png(path: &Path, w: u32, h: u32, rgba: &[u8]) -> Result<(), String> {
    let file = std::fs::File::create(path).map_err(io(path))?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w, h);
    enc.set_color(png::ColorType::Rgba);
    enc.set_depth(png::BitDepth::Eight);
    let mut wr = enc
        .write_header()
        .map_err(|e| format!("{}: {e}", path.display()))?;
    wr.write_image_data(rgba)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    wr.finish().map_err(|e| format!("{}: {e}", path.display()))
}

/// The heat map of `|frame − reference|` (largest channel, 8-bit levels):
/// uncovered black, exact dark grey, then a ramp on a log scale from 1 level
/// (blue) through 4 (magenta) and 16 (orange) to ≥ 64 (white).
pub fn heat_map(frame: &Frame, reference: &Frame) -> Vec<u8> {
    const STOPS: [(f64, [f64; 3]); 5] = [
        (0.0, [20.0, 30.0, 140.0]),
        (2.0, [200.0, 40.0, 200.0]),
        (4.0, [255.0, 140.0, 20.0]),
        (5.0, [255.0, 230.0, 80.0]),
        (6.0, [255.0, 255.0, 255.0]),
    ];
    let mut out = Vec::with_capacity(frame.color.len() * 4);
    for i in 0..frame.color.len() {
        let rgb = if !reference.covered(i) {
            [0u8, 0, 0]
        } else {
            let (a, b) = (
                frame.color[i].to_le_bytes(),
                reference.color[i].to_le_bytes(),
            );
            let d = (0..3)
                .map(|c| (a[c] as i32 - b[c] as i32).unsigned_abs())
                .max()
                .unwrap_or(0);
            if d == 0 {
                [48, 48, 48]
            } else {
                let x = (d as f64).log2().min(6.0);
                let k = STOPS
                    .iter()
                    .rposition(|s| s.0 <= x)
                    .unwrap_or(0)
                    .min(STOPS.len() - 2);
                let (lo, hi) = (STOPS[k], STOPS[k + 1]);
                let t = (x - lo.0) / (hi.0 - lo.0);
                std::array::from_fn(|c| (lo.1[c] + (hi.1[c] - lo.1[c]) * t).round() as u8)
            }
        };
        out.extend_from_slice(&[rgb[0], rgb[1], rgb[2], 255]);
    }
    out
}

fn write_images(cfg: &Config, out: &Path) -> Result<(), String> {
    let n = cfg.table1.ns.iter().copied().max().unwrap_or(1000);
    let scene =
        Scene::new(&Figure::Teapot.mesh(n), cfg.image_size, 32.0).map_err(|e| e.to_string())?;
    let truth =
        segshade::render(&scene, Method::Exact, Backend::Scalar, 1).map_err(|e| e.to_string())?;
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
        let f = segshade::render(&scene, m, b, 1).map_err(|e| e.to_string())?;
        let stem = format!("teapot-{}-{b}", m.to_string().replace(':', ""));
        write_png(
            &out.join("images").join(format!("{stem}.png")),
            f.width,
            f.height,
            &f.rgba8(),
        )?;
        if m != Method::Exact {
            write_png(
                &out.join("images").join(format!("{stem}-error.png")),
                f.width,
                f.height,
                &heat_map(&f, &truth),
            )?;
        }
        progress.inc(1);
    }
    progress.finish();
    Ok(())
}

/// Every variant on the chart: all methods and segment lengths on both
/// backends, and the SIMD backend's rsqrt variants, batch widths and strategies.
pub fn chart_variants() -> Vec<(Variant, Backend)> {
    let mut v: Vec<(Variant, Backend)> = Vec::new();
    let segments = [2u32, 4, 8, 16, 32, 64];
    for m in [Method::Exact, Method::Phong, Method::Gouraud, Method::Flat]
        .into_iter()
        .chain(segments.map(Method::Hybrid))
    {
        v.push((m.into(), Backend::Scalar));
    }
    let parse = |s: &str| s.parse::<Variant>().expect("known variant");
    for r in ["estimate", "newton", "exact"] {
        v.push((parse(&format!("phong@{r}")), Backend::Simd));
        for l in segments {
            v.push((parse(&format!("hybrid:{l}@{r}")), Backend::Simd));
        }
    }
    for extra in [
        "gouraud",
        "flat",
        "hybrid:8@b4",
        "hybrid:8@b16",
        "hybrid:8@span",
    ] {
        v.push((parse(extra), Backend::Simd));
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
        segshade::Rsqrt::Newton => "simd newton",
        segshade::Rsqrt::Estimate => "simd estimate",
        segshade::Rsqrt::Exact => "simd exact rsqrt",
    };
    (label, series.into())
}

fn write_chart(cfg: &Config, out: &Path) -> Result<(), String> {
    let n = cfg.table1.ns.iter().copied().max().unwrap_or(1000);
    let variants = chart_variants();
    let progress = bar(
        variants.len() * cfg.table1.figures.len(),
        "speed against error",
        cfg.progress,
    );
    let mut points = Vec::new();
    for &f in &cfg.table1.figures {
        let scene = Scene::new(&f.mesh(n), cfg.chart_size, 32.0).map_err(|e| e.to_string())?;
        let truth = segshade::render(&scene, Method::Exact, Backend::Scalar, 1)
            .map_err(|e| e.to_string())?;
        for (v, b) in &variants {
            let (frame, ms) = time_frames(&scene, v.method, *b, &v.simd, cfg.chart_repeat);
            let e = compare(&frame, &truth);
            let (label, series) = short_label(v, *b);
            points.push(Point {
                figure: format!("{f} (n = {n}, {}²)", cfg.chart_size),
                label,
                series,
                backend: b.to_string(),
                ms,
                ms_lo: ms,
                ms_hi: ms,
                rmse: e.rmse,
                max_err: e.max_err as f64,
                paper: *b == Backend::Scalar && matches!(v.method, Method::Hybrid(_)),
            });
            progress.inc(1);
        }
    }
    progress.finish();
    chart::draw(&points, &out.join("speed_vs_error.svg"))?;
    // The chart's data, so that it can be redrawn or checked.
    let path = out.join("speed_vs_error.csv");
    let mut w = csv::Writer::from_path(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    w.write_record([
        "figure",
        "variant",
        "series",
        "backend",
        "median_ms",
        "rmse",
        "max_err",
        "paper_method",
    ])
    .map_err(|e| e.to_string())?;
    for p in &points {
        w.write_record([
            &p.figure,
            &p.label,
            &p.series,
            &p.backend,
            &format!("{:.4}", p.ms),
            &format!("{:.6}", p.rmse),
            &p.max_err.to_string(),
            &p.paper.to_string(),
        ])
        .map_err(|e| e.to_string())?;
    }
    w.flush().map_err(io(&path))
}
