//! `segshade compare`: times and scores methods, with the project's one
//! timing protocol ([`segshade::timing`], `docs/method.md` §5).
//!
//! Every requested method runs on each requested backend that has it. The
//! error against `exact` (scalar, rendered once on the same scene and
//! coverage) comes from an untimed render that keeps the float intensities;
//! the times come from the protocol: warm-up, interleaved rounds, the
//! quiet gate, and the ratio `T(first method) / T(this method)` formed
//! within each round for every later method of the same backend, each with a
//! 95 % interval. A method may name a SIMD variant (`hybrid:8@b4+estimate`);
//! such a method runs on the SIMD backend only.

use clap::Args;
use segshade::metrics::flip::PixelsPerDegree;
use segshade::metrics::{Errors, compare_with_flip};
use segshade::timing::{Measurement, Protocol, Subject};
use segshade::{Backend, Method, RenderSubject, SharedFrame, Variant};
use serde::Serialize;

use crate::{SceneArgs, parse_backend};

#[derive(Args)]
pub struct CompareArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Methods, comma-separated, each optionally with a SIMD variant after
    /// `@` (tokens joined by `+`: estimate|newton|sqrt, b4|b8|b16, span|triangle;
    /// `exact`, the former spelling of `sqrt`, is read with a note). The
    /// rsqrt applies to phong, hybrid, adaptive, hermite and coarse, the
    /// batch width to phong, hybrid and adaptive, the strategy to hybrid and
    /// adaptive; a token for a choice the method does not make is an error.
    /// `null` shades nothing: the frame's fixed cost; `floor` is its memory
    /// traffic alone (clearing plus a depth-tested write of the covered pixels),
    /// `floor@spans` the same pixels written as the pipeline's spans.
    #[arg(long, value_delimiter = ',', value_parser = parse_variant,
          default_value = "exact,phong,gouraud,hybrid:2,hybrid:4,hybrid:8,hybrid:16")]
    methods: Vec<Variant>,
    /// Backends, comma-separated; each method runs on each backend that has it.
    #[arg(long, value_delimiter = ',', value_parser = parse_backend, default_value = "scalar")]
    backend: Vec<Backend>,
    /// A quick look, not a published figure: exactly this many timed rounds,
    /// no stopping rule and no quiet gate (the load is still recorded;
    /// fewer than 6 rounds give no 95 % interval, only the range).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=10_000))]
    repeat: Option<u32>,
    /// Stop when every ratio's 95 % interval is within this share of it.
    #[arg(long, default_value_t = 0.03, value_parser = parse_share)]
    target: f64,
    /// Redo rounds in which other processes used more than this many cores.
    #[arg(long, default_value_t = 0.25, value_parser = parse_cores)]
    quiet: f64,
    /// Give up the stopping rule after this many seconds (the rows say so).
    #[arg(long, default_value_t = 300.0, value_parser = parse_seconds)]
    max_time: f64,
    /// Threads (1 = the calling thread); several, comma-separated
    /// (`1,2`), time every row at each count in the same rounds, and rows
    /// after the first count get `speedup`: T(first count) / T(this),
    /// within rounds.
    #[arg(long, value_delimiter = ',', default_value = "1", value_parser = clap::value_parser!(u32).range(1..=256))]
    threads: Vec<u32>,
    /// Print one JSON array of rows instead of a table.
    #[arg(long)]
    json: bool,
}

/// One row of the comparison; the keys are a published format
/// (`docs/method.md` §5 lists them).
#[derive(Serialize)]
struct Row {
    figure: String,
    n: Option<u64>,
    triangles: usize,
    size: u32,
    shininess: f32,
    /// The light and the viewer, when not the default directional light
    /// and infinite viewer; absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    light: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    viewer: Option<String>,
    method: String,
    segment: Option<u32>,
    backend: String,
    /// The SIMD variant (`b8+triangle+estimate`) when one other than the
    /// default was asked for; absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    variant: Option<String>,
    threads: u32,
    median_ms: f64,
    min_ms: f64,
    ci_lo_ms: f64,
    ci_hi_ms: f64,
    frames_per_round: usize,
    rounds: usize,
    redone: usize,
    /// Mean CPU use of other processes during the kept rounds, in cores.
    load: Option<f64>,
    /// The stopping rule was not met before the caps.
    capped: bool,
    /// Too few quiet rounds: noisy ones were kept.
    noisy: bool,
    /// `T(reference) / T(this)` within rounds, for every method after the
    /// first one of its backend; `ratio_to` names the reference.
    #[serde(skip_serializing_if = "Option::is_none")]
    ratio_to: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    ratio: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    ratio_lo: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    ratio_hi: Option<f64>,
    /// With several thread counts, for the rows after the first count:
    /// `T(this row at the first count) / T(this)`, within rounds.
    #[serde(skip_serializing_if = "Option::is_none")]
    speedup: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    speedup_lo: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    speedup_hi: Option<f64>,
    pixels: u64,
    /// Errors against `exact` in 8-bit levels (`null` for the `null` method,
    /// which draws nothing).
    max_err: Option<u32>,
    mean_err: Option<f64>,
    rmse: Option<f64>,
    psnr_db: Option<f64>,
    share_over_1: Option<f64>,
    float_max_err: Option<f64>,
    float_mean_err: Option<f64>,
    float_rmse: Option<f64>,
    float_psnr_db: Option<f64>,
    /// Mean LDR-FLIP of the colours over the whole image, at the default
    /// 67.02 pixels per degree (`null` where the errors above are).
    flip_mean: Option<f64>,
}

/// Parses `METHOD[@VARIANT]`; a renamed variant token (`exact`, now `sqrt`)
/// is still read, with a note on stderr naming its new spelling.
pub(crate) fn parse_variant(s: &str) -> Result<Variant, String> {
    let v = s
        .parse()
        .map_err(|e: segshade::ParseMethodError| e.to_string())?;
    if let Some((_, tokens)) = s.split_once('@') {
        for (old, new) in segshade::renamed_tokens(tokens) {
            eprintln!("note: the SIMD variant '{old}' in '{s}' is now spelled '{new}'");
        }
    }
    Ok(v)
}

fn parse_positive(s: &str, what: &str, max: f64) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 && v <= max => Ok(v),
        Ok(v) => Err(format!("{what} {v} is outside (0, {max}]")),
        Err(_) => Err(format!("'{s}' is not a number")),
    }
}

fn parse_share(s: &str) -> Result<f64, String> {
    parse_positive(s, "target", 1.0)
}

fn parse_cores(s: &str) -> Result<f64, String> {
    parse_positive(s, "quiet threshold", 1024.0)
}

fn parse_seconds(s: &str) -> Result<f64, String> {
    parse_positive(s, "time cap", 86_400.0)
}

/// One row: a variant on a backend at a thread count.
type Job = (Variant, Backend, usize);

/// The `(variant, backend, threads)` rows asked for, in table order (thread
/// count, then backend, then method); an error when none of the
/// method and backend combinations exists.
fn plan(a: &CompareArgs) -> Result<Vec<Job>, String> {
    let pairs = plan_pairs(a)?;
    let mut threads: Vec<usize> = Vec::new();
    for &t in &a.threads {
        if !threads.contains(&(t as usize)) {
            threads.push(t as usize);
        }
    }
    Ok(threads
        .iter()
        .flat_map(|&t| pairs.iter().map(move |&(v, b)| (v, b, t)))
        .collect())
}

/// The `(variant, backend)` combinations asked for, in table order; an
/// error when none of them exists.
fn plan_pairs(a: &CompareArgs) -> Result<Vec<(Variant, Backend)>, String> {
    let mut rows = Vec::new();
    let mut dropped = Vec::new();
    for &backend in &a.backend {
        for &variant in &a.methods {
            let method = variant.method;
            if !backend.supports(method) {
                dropped.push(format!(
                    "{method} on {backend}: the {backend} backend has no {method}"
                ));
            } else if backend == Backend::Scalar && !variant.is_default() {
                dropped.push(format!(
                    "{variant} on scalar: variants are SIMD options (use --backend simd)"
                ));
            } else if !rows.contains(&(variant, backend)) {
                rows.push((variant, backend));
            }
        }
    }
    if rows.is_empty() {
        return Err(format!(
            "no method and backend combination to run: {}",
            dropped.join("; ")
        ));
    }
    for d in &dropped {
        eprintln!("segshade: note: skipped {d}");
    }
    Ok(rows)
}

/// The protocol the arguments ask for.
fn protocol(a: &CompareArgs) -> Protocol {
    let mut p = Protocol {
        target: a.target,
        quiet: a.quiet,
        max_time: std::time::Duration::from_secs_f64(a.max_time),
        ..Protocol::standard()
    };
    if let Some(r) = a.repeat {
        p.min_rounds = r as usize;
        p.max_rounds = r as usize;
        p.quiet = f64::INFINITY;
    }
    p
}

/// The row's name in the table: `hybrid:8`, `hybrid:8@b4+estimate`.
fn display_name(v: &Variant, b: Backend) -> String {
    if matches!(b, Backend::Simd(_)) && !v.is_default() {
        v.to_string()
    } else {
        v.method.to_string()
    }
}

pub fn run(a: &CompareArgs) -> Result<(), String> {
    crate::limits::check_rows(&a.methods, &a.backend)?;
    let jobs = plan(a)?;
    let (scene, figure, n) = a.scene.build(crate::limits::COMPARE_BYTES_PER_PIXEL)?;
    // Frames are bit-identical for every thread count, so the untimed
    // renders use the first.
    let capture = segshade::RenderOptions {
        threads: jobs[0].2,
        intensity: true,
    };
    let truth = segshade::render(&scene, Method::Exact, Backend::Scalar, &capture)
        .map_err(|e| e.to_string())?;
    crate::warn_skipped(&truth.stats);

    // Accuracy first, from untimed renders that keep the float intensity.
    let mut scores: Vec<Option<Errors>> = Vec::with_capacity(jobs.len());
    let mut sums = Vec::with_capacity(jobs.len());
    for (v, b, _) in &jobs {
        let captured = segshade::render(&scene, v.method, b.with_simd(v.simd), &capture)
            .map_err(|e| e.to_string())?;
        sums.push(captured.checksum());
        if !v.method.is_lit() {
            scores.push(None);
            continue;
        }
        let e = compare_with_flip(&captured, &truth, PixelsPerDegree::DEFAULT)
            .map_err(|e| e.to_string())?;
        if e.coverage_mismatch != 0 {
            return Err(format!(
                "{v} on {b}: coverage differs from exact in {} pixels",
                e.coverage_mismatch
            ));
        }
        scores.push(Some(e));
    }

    // Times: one protocol run over every row, ratios against the first row
    // of each backend; every row renders into one shared frame, so that each
    // block starts with the buffers warm, as the previous block left them.
    let frame = SharedFrame::new(segshade::Frame::new(0, 0).into());
    let mut subjects: Vec<RenderSubject<'_>> = jobs
        .iter()
        .map(|&(v, b, t)| {
            RenderSubject::sharing(&scene, v, b, t, &frame).map_err(|e| e.to_string())
        })
        .collect::<Result<_, _>>()?;
    // Ratios: against the first row of the same backend and thread count;
    // speedups: against the same row at the first thread count.
    let reference: Vec<usize> = jobs
        .iter()
        .map(|&(_, b, t)| {
            jobs.iter()
                .position(|&(_, c, u)| c == b && u == t)
                .unwrap_or(0)
        })
        .collect();
    let first_threads = jobs[0].2;
    let single: Vec<Option<usize>> = jobs
        .iter()
        .map(|&(v, b, t)| {
            (t != first_threads)
                .then(|| {
                    jobs.iter()
                        .position(|&(w, c, u)| w == v && c == b && u == first_threads)
                })
                .flatten()
        })
        .collect();
    let pairs: Vec<(usize, usize)> = (0..jobs.len())
        .filter(|&i| reference[i] != i)
        .map(|i| (reference[i], i))
        .chain((0..jobs.len()).filter_map(|i| single[i].map(|s| (s, i))))
        .collect();
    let mut dyns: Vec<&mut dyn Subject> =
        subjects.iter_mut().map(|s| s as &mut dyn Subject).collect();
    let m: Measurement = protocol(a).measure(&mut dyns, &pairs)?;
    for (i, t) in m.timings.iter().enumerate() {
        if t.checksum != sums[i] {
            let (v, b, _) = &jobs[i];
            return Err(format!(
                "{v} on {b}: the timed frame differs from the scored one (capturing intensities changed the frame)"
            ));
        }
    }

    let rows: Vec<Row> = jobs
        .iter()
        .enumerate()
        .map(|(i, (v, b, threads))| {
            let t = &m.timings[i];
            let r = m.ratios.iter().find(|r| r.b == i && r.a == reference[i]);
            let sp = single[i].and_then(|s| m.ratios.iter().find(|r| r.b == i && r.a == s));
            let e = scores[i];
            let fl = e.and_then(|e| e.float);
            // A ratio's median and 95 % interval, or three nulls.
            let [ratio, ratio_lo, ratio_hi] =
                r.map_or([None; 3], |r| [r.median, r.lo, r.hi].map(Some));
            let [speedup, speedup_lo, speedup_hi] =
                sp.map_or([None; 3], |r| [r.median, r.lo, r.hi].map(Some));
            Row {
                figure: figure.clone(),
                n,
                triangles: scene.mesh.triangles.len(),
                size: scene.width,
                shininess: scene.lighting.material().shininess,
                light: scene
                    .lighting
                    .is_local()
                    .then(|| scene.lighting.light().to_string()),
                viewer: scene
                    .lighting
                    .is_local()
                    .then(|| scene.lighting.viewer().to_string()),
                method: v.method.family().to_string(),
                segment: v.method.segment(),
                backend: b.to_string(),
                // Only a variant asked for by name (`hybrid:8@estimate`) adds
                // this key: the default rows keep exactly the published keys.
                variant: (matches!(b, Backend::Simd(_))
                    && !v.is_default()
                    && matches!(v.method, Method::Phong | Method::Hybrid(_)))
                .then(|| v.simd.to_string()),
                threads: *threads as u32,
                median_ms: t.median_ms,
                min_ms: t.min_ms,
                ci_lo_ms: t.ci_lo_ms,
                ci_hi_ms: t.ci_hi_ms,
                frames_per_round: t.frames_per_round,
                rounds: m.rounds,
                redone: m.redone,
                load: m.load.is_finite().then_some(m.load),
                capped: m.capped,
                noisy: m.noisy,
                ratio_to: r.map(|r| {
                    let (rv, rb, _) = &jobs[r.a];
                    format!("{}/{rb}", display_name(rv, *rb))
                }),
                ratio,
                ratio_lo,
                ratio_hi,
                speedup,
                speedup_lo,
                speedup_hi,
                pixels: truth.stats.pixels,
                max_err: e.map(|e| e.max_err),
                mean_err: e.map(|e| e.mean_err),
                rmse: e.map(|e| e.rmse),
                psnr_db: e.map(|e| e.psnr_db),
                share_over_1: e.map(|e| e.share_over_1),
                float_max_err: fl.map(|f| f.max_err),
                float_mean_err: fl.map(|f| f.mean_err),
                float_rmse: fl.map(|f| f.rmse),
                float_psnr_db: fl.map(|f| f.psnr_db),
                flip_mean: e.and_then(|e| e.flip_mean),
            }
        })
        .collect();

    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&rows).map_err(|e| e.to_string())?
        );
        return Ok(());
    }
    let s = truth.stats;
    println!(
        "{figure}: {} triangles ({} drawn, {} culled, {}), {}×{} px, shininess {}{}, {} covered pixels, {} thread(s)",
        s.triangles,
        s.drawn,
        s.culled,
        crate::skipped(&s),
        scene.width,
        scene.height,
        scene.lighting.material().shininess,
        match scene.lighting.is_local() {
            true => format!(
                ", light {}, viewer {}",
                scene.lighting.light(),
                scene.lighting.viewer()
            ),
            false => String::new(),
        },
        s.pixels,
        a.threads
            .iter()
            .map(|t| t.to_string())
            .collect::<Vec<_>>()
            .join(", "),
    );
    let load = if m.load.is_finite() {
        format!("{:.2} cores (max {:.2})", m.load, m.load_max)
    } else {
        "not measured".into()
    };
    println!(
        "timing: {} rounds ({}), other processes' load {load}{}{}",
        m.rounds,
        if a.repeat.is_some() {
            "--repeat: no stopping rule, no quiet gate".to_string()
        } else {
            format!("{} redone by the quiet gate", m.redone)
        },
        if m.capped {
            "; CAPPED: the 95 % intervals did not reach the target"
        } else {
            ""
        },
        if m.noisy {
            "; NOISY: too few quiet rounds, noisy ones kept"
        } else {
            ""
        }
    );
    print!("{}", table(&jobs, &rows, m.rounds));
    println!(
        "(times: median over rounds of each round's median frame, [95 % interval]; ratio: T(first method of the backend) / T(this), within rounds;\n speedup (several thread counts): T(this row at the first count) / T(this), within rounds;\n errors in 8-bit levels against exact; float: the intensity before quantisation, ×255;\n flip: mean LDR-FLIP over the whole image at 67.02 pixels per degree, 0 = identical)"
    );
    Ok(())
}

/// The table, with every column as wide as its widest cell.
fn table(jobs: &[Job], rows: &[Row], rounds: usize) -> String {
    // Fewer than 6 rounds have no 95 % order-statistic interval: the range.
    let iv = if rounds >= 6 { "95% interval" } else { "range" };
    let opt = |v: Option<f64>, p: usize| v.map_or("–".to_string(), |x| format!("{x:.p$}"));
    let header = [
        "method",
        "backend",
        "threads",
        "median ms",
        iv,
        "min ms",
        "ratio",
        iv,
        "max err",
        "mean err",
        "rmse",
        "psnr dB",
        ">1 lvl",
        "float max",
        "float rmse",
        "float psnr",
        "flip",
        "speedup",
        iv,
    ];
    let mut cells: Vec<Vec<String>> = vec![header.iter().map(|s| s.to_string()).collect()];
    for ((v, b, _), r) in jobs.iter().zip(rows) {
        cells.push(vec![
            display_name(v, *b),
            r.backend.clone(),
            r.threads.to_string(),
            format!("{:.3}", r.median_ms),
            format!("[{:.3}, {:.3}]", r.ci_lo_ms, r.ci_hi_ms),
            format!("{:.3}", r.min_ms),
            opt(r.ratio, 3),
            match (r.ratio_lo, r.ratio_hi) {
                (Some(lo), Some(hi)) => format!("[{lo:.3}, {hi:.3}]"),
                _ => "–".into(),
            },
            r.max_err.map_or("–".into(), |e| e.to_string()),
            opt(r.mean_err, 4),
            opt(r.rmse, 4),
            opt(r.psnr_db, 2),
            r.share_over_1
                .map_or("–".into(), |s| format!("{:.2}%", s * 100.0)),
            opt(r.float_max_err, 3),
            opt(r.float_rmse, 4),
            opt(r.float_psnr_db, 2),
            opt(r.flip_mean, 5),
            opt(r.speedup, 3),
            match (r.speedup_lo, r.speedup_hi) {
                (Some(lo), Some(hi)) => format!("[{lo:.3}, {hi:.3}]"),
                _ => "–".into(),
            },
        ]);
    }
    // Without a second thread count, no speedup columns.
    if rows.iter().all(|r| r.speedup.is_none()) {
        for row in &mut cells {
            row.truncate(row.len() - 2);
        }
    }
    // Over the columns kept (the speedup ones may have been dropped).
    let widths: Vec<usize> = (0..cells[0].len())
        .map(|c| {
            cells
                .iter()
                .map(|r| r[c].chars().count())
                .max()
                .unwrap_or(0)
        })
        .collect();
    let mut out = String::new();
    for row in &cells {
        let line: Vec<String> = row
            .iter()
            .enumerate()
            .map(|(c, s)| {
                let pad = widths[c] - s.chars().count();
                // Names left-aligned, figures right-aligned.
                if c < 2 {
                    format!("{s}{}", " ".repeat(pad))
                } else {
                    format!("{}{s}", " ".repeat(pad))
                }
            })
            .collect();
        out.push_str(line.join("  ").trim_end());
        out.push('\n');
    }
    out
}
