//! Times whole frames of the SIMD shaders alone (no ground truth), for
//! profiling under `perf` or `valgrind --tool=callgrind`:
//!
//! ```text
//! cargo run --release -p segshade-simd --example frames -- sphere 1000 1024 hybrid:8 20
//! ```
//!
//! Arguments: figure, triangle count, image size, method (`phong`,
//! `gouraud`, `flat`, `hybrid:L`, optionally `@variant`; `scalar:` before
//! the name runs the scalar reference instead; `null` shades nothing, the
//! frame's fixed cost), frames.
use std::time::Instant;

use segshade_raster::{RenderOptions, SpanShader, render};
use segshade_scene::{Figure, Scene};
use segshade_simd::{Flat, Gouraud, Hybrid, Phong, SimdOptions};

fn time<S: SpanShader>(scene: &Scene, s: &S, frames: usize) {
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..frames.max(1) {
        let t = Instant::now();
        let f = render(scene, s, &RenderOptions::default());
        times.push(t.elapsed().as_secs_f64() * 1e3);
        last = Some(f);
    }
    times.sort_by(f64::total_cmp);
    let f = last.expect("one frame");
    let (st, sum) = (f.stats, f.checksum());
    println!(
        "median {:.3} ms, min {:.3} ms; {} spans, {} pixels ({:.1} px/span), checksum {sum:016x}",
        times[times.len() / 2],
        times[0],
        st.spans,
        st.pixels,
        st.pixels as f64 / st.spans.max(1) as f64
    );
}

/// Shades nothing: the frame's fixed cost (allocation, projection, setup,
/// span generation), to subtract from the others.
struct Null;

impl SpanShader for Null {
    type Scratch = ();
    fn shade_span(
        &self,
        _: &segshade_raster::Span,
        _: segshade_raster::SpanTarget<'_>,
        _: &mut (),
    ) {
    }
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let arg = |i: usize, d: &str| a.get(i).cloned().unwrap_or_else(|| d.to_string());
    let figure: Figure = arg(1, "sphere").parse().expect("figure");
    let n: usize = arg(2, "1000").parse().expect("n");
    let size: u32 = arg(3, "1024").parse().expect("size");
    let method = arg(4, "hybrid:8");
    let frames: usize = arg(5, "20").parse().expect("frames");
    let scene = Scene::new(&figure.mesh(n), size, 32.0).expect("scene");
    let lit = scene.lighting;
    if method == "null" {
        return time(&scene, &Null, frames);
    }
    if let Some(m) = method.strip_prefix("scalar:") {
        use segshade_reference as r;
        return match m {
            "phong" => time(&scene, &r::Phong::new(lit), frames),
            "gouraud" => time(&scene, &r::Gouraud::new(lit), frames),
            "flat" => time(&scene, &r::Flat::new(lit), frames),
            "exact" => time(&scene, &r::Exact::new(lit), frames),
            _ => {
                let l = m
                    .strip_prefix("hybrid:")
                    .expect("method")
                    .parse()
                    .expect("L");
                time(&scene, &r::Hybrid::new(lit, l), frames)
            }
        };
    }
    let (m, v) = method.split_once('@').unwrap_or((&method, ""));
    let o: SimdOptions = v.parse().expect("variant");
    match m {
        "phong" => time(&scene, &Phong::with_rsqrt(lit, o.rsqrt), frames),
        "gouraud" => time(&scene, &Gouraud::new(lit), frames),
        "flat" => time(&scene, &Flat::new(lit), frames),
        _ => {
            let l = m
                .strip_prefix("hybrid:")
                .expect("method")
                .parse()
                .expect("L");
            time(&scene, &Hybrid::with_options(lit, l, o), frames)
        }
    }
}
