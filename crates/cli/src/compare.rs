//! `segshade compare`: the one place that times and scores methods.
//!
//! Each method runs `--repeat` times on each requested backend that has it;
//! the median frame time is reported beside the error against `exact`
//! (scalar, rendered once on the same scene and coverage). A method may name
//! a SIMD variant (`hybrid:8@b4+span+estimate`); such a method runs on the
//! SIMD backend only, since the scalar backend has no variants.

use std::time::Instant;

use clap::Args;
use segshade::metrics::{Errors, compare};
use segshade::{Backend, Method, Variant};
use serde::Serialize;

use crate::{SceneArgs, parse_backend};

#[derive(Args)]
pub struct CompareArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Methods, comma-separated, each optionally with a SIMD variant after
    /// `@` (tokens joined by `+`: estimate|newton|exact, b4|b8|b16, span|triangle).
    #[arg(long, value_delimiter = ',', value_parser = parse_variant,
          default_value = "exact,phong,gouraud,hybrid:2,hybrid:4,hybrid:8,hybrid:16")]
    methods: Vec<Variant>,
    /// Backends, comma-separated; each method runs on each backend that has it.
    #[arg(long, value_delimiter = ',', value_parser = parse_backend, default_value = "scalar")]
    backend: Vec<Backend>,
    /// Renders per method; the median time is reported.
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=10_000))]
    repeat: u32,
    /// Threads (1 = the calling thread).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=256))]
    threads: u32,
    /// Print one JSON array of rows instead of a table.
    #[arg(long)]
    json: bool,
}

/// One row of the comparison; the keys are a published format.
#[derive(Serialize)]
struct Row {
    figure: String,
    n: Option<u64>,
    triangles: usize,
    size: u32,
    shininess: f32,
    method: String,
    segment: Option<u32>,
    backend: String,
    /// The SIMD variant (`b8+triangle+estimate`) when one other than the
    /// default was asked for; absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    variant: Option<String>,
    threads: u32,
    median_ms: f64,
    pixels: u64,
    max_err: u32,
    mean_err: f64,
    rmse: f64,
    psnr_db: f64,
}

fn parse_variant(s: &str) -> Result<Variant, String> {
    s.parse()
        .map_err(|e: segshade::ParseMethodError| e.to_string())
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        (v[m - 1] + v[m]) / 2.0
    }
}

pub fn run(a: &CompareArgs) -> Result<(), String> {
    crate::limits::check_rows(&a.methods, &a.backend)?;
    let (scene, figure, n) = a.scene.build(crate::limits::COMPARE_BYTES_PER_PIXEL)?;
    let threads = a.threads as usize;
    let capture = segshade::RenderOptions {
        threads,
        intensity: true,
    };
    let truth = segshade::render_with(&scene, Method::Exact, Backend::Scalar, &capture)
        .map_err(|e| e.to_string())?;
    crate::warn_skipped(&truth.stats);
    let mut floats = Vec::new();
    let mut rows = Vec::new();
    for &backend in &a.backend {
        for &variant in &a.methods {
            let method = variant.method;
            if !backend.supports(method) || (backend == Backend::Scalar && !variant.is_default()) {
                continue;
            }
            let render = |options: &segshade::RenderOptions| {
                segshade::render_variant(&scene, method, backend, &variant.simd, options)
                    .map_err(|e| e.to_string())
            };
            let timed = segshade::RenderOptions {
                threads,
                intensity: false,
            };
            // One frame reused by every repeat: each render clears it, so the
            // time is that of a frame, not of fresh memory's page faults.
            let mut times = Vec::with_capacity(a.repeat as usize);
            let mut frame = segshade::Frame::new(0, 0);
            for _ in 0..a.repeat {
                let t = Instant::now();
                segshade::render_into(&scene, method, backend, &variant.simd, &timed, &mut frame)
                    .map_err(|e| e.to_string())?;
                times.push(t.elapsed().as_secs_f64() * 1e3);
            }
            let e: Errors = compare(&frame, &truth);
            // The float figures come from one more, untimed render that keeps intensities.
            let captured = render(&capture)?;
            if captured.color != frame.color {
                return Err(format!(
                    "{method} on {backend}: capturing intensities changed the frame"
                ));
            }
            floats.push(compare(&captured, &truth).float.unwrap_or_default());
            if e.coverage_mismatch != 0 {
                return Err(format!(
                    "{method} on {backend}: coverage differs from exact in {} pixels",
                    e.coverage_mismatch
                ));
            }
            rows.push(Row {
                figure: figure.clone(),
                n,
                triangles: scene.mesh.triangles.len(),
                size: scene.width,
                shininess: scene.lighting.material.shininess,
                method: method.family().to_string(),
                segment: method.segment(),
                backend: backend.to_string(),
                // Only a variant asked for by name (`hybrid:8@estimate`) adds
                // this key: the default rows keep exactly the published keys.
                variant: (backend == Backend::Simd
                    && !variant.is_default()
                    && matches!(method, Method::Phong | Method::Hybrid(_)))
                .then(|| variant.simd.to_string()),
                threads: a.threads,
                median_ms: median(times),
                pixels: e.pixels,
                max_err: e.max_err,
                mean_err: e.mean_err,
                rmse: e.rmse,
                psnr_db: e.psnr_db,
            });
        }
    }
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&rows).map_err(|e| e.to_string())?
        );
    } else {
        let s = truth.stats;
        println!(
            "{figure}: {} triangles ({} drawn, {} culled, {}), {}×{} px, shininess {}, {} covered pixels, {} thread(s), median of {}",
            s.triangles,
            s.drawn,
            s.culled,
            crate::skipped(&s),
            scene.width,
            scene.height,
            scene.lighting.material.shininess,
            rows.first().map_or(0, |r| r.pixels),
            a.threads,
            a.repeat
        );
        println!(
            "{:<28} {:<7} {:>10} {:>8} {:>9} {:>8} {:>9}   {:>9} {:>8} {:>9}",
            "method",
            "backend",
            "median ms",
            "max err",
            "mean err",
            "rmse",
            "psnr dB",
            "float max",
            "rmse",
            "psnr dB"
        );
        for (r, f) in rows.iter().zip(&floats) {
            let mut m = match r.segment {
                Some(l) => format!("{}:{l}", r.method),
                None => r.method.clone(),
            };
            if let Some(v) = r
                .variant
                .as_ref()
                .filter(|v| **v != segshade::SimdOptions::default().to_string())
            {
                m = format!("{m}@{v}");
            }
            println!(
                "{:<28} {:<7} {:>10.2} {:>8} {:>9.4} {:>8.4} {:>9.2}   {:>9.3} {:>8.4} {:>9.2}",
                m,
                r.backend,
                r.median_ms,
                r.max_err,
                r.mean_err,
                r.rmse,
                r.psnr_db,
                f.max_err,
                f.rmse,
                f.psnr_db
            );
        }
        println!(
            "(error in 8-bit levels against exact; float: the intensity before quantisation, ×255)"
        );
    }
    Ok(())
}
