//! Instruction counts of Table 1's frames (`valgrind --tool=callgrind`):
//! the repeatable companion of every time ratio (`docs/method.md` §4).
//!
//! For each configuration of each scene the `report` binary re-runs itself
//! under callgrind in its frame mode (`report --frames …`), once rendering
//! one frame and once two: the difference is one frame's instructions,
//! without start-up, scene building or the first frame's allocations.
//! callgrind cannot decode AVX-512, so counts come from x86-64-v3 builds.

use std::fmt::Write as _;
use std::path::Path;
use std::process::Command;

use segshade::{Backend, Figure, Frame, RenderOptions, Scene, Variant};

use crate::protocol::{Config, Reading, table1_configs};

/// Renders `frames` frames of one configuration into one reused frame and
/// returns the last frame's checksum (the frame mode that callgrind runs).
pub fn render_frames(
    reading: Reading,
    figure: Figure,
    n: usize,
    size: u32,
    config: &Config,
    frames: usize,
) -> Result<u64, String> {
    let (tris, side) = reading.scene_of(n, size);
    let scene = Scene::new(&figure.mesh(tris), side, 32.0).map_err(|e| e.to_string())?;
    let mut frame = Frame::new(0, 0);
    let opts = RenderOptions::default();
    for _ in 0..frames {
        segshade::render_into(
            &scene,
            config.0.method,
            config.1,
            &config.0.simd,
            &opts,
            &mut frame,
        )
        .map_err(|e| e.to_string())?;
    }
    Ok(frame.checksum())
}

/// Instructions of `exe --frames … k` under callgrind.
fn count(exe: &Path, args: &[String], frames: usize) -> Result<u64, String> {
    let o = Command::new("valgrind")
        .args(["--tool=callgrind", "--callgrind-out-file=/dev/null"])
        .arg(exe)
        .arg("--frames")
        .args(args)
        .arg(frames.to_string())
        .output()
        .map_err(|e| format!("valgrind: {e} (is valgrind installed?)"))?;
    let err = String::from_utf8_lossy(&o.stderr);
    if !o.status.success() {
        return Err(format!("valgrind {}: {err}", args.join(" ")));
    }
    err.lines()
        .find_map(|l| {
            l.split_once("Collected :")
                .map(|(_, v)| v.trim().parse().ok())
        })
        .flatten()
        .ok_or_else(|| format!("valgrind {}: no 'Collected' line in {err}", args.join(" ")))
}

/// Counts every Table 1 configuration of every scene (`workers` valgrind
/// processes at a time) and writes `table1-instructions.csv`.
pub fn write(
    exe: &Path,
    readings: &[Reading],
    figures: &[Figure],
    ns: &[usize],
    size: u32,
    workers: usize,
    path: &Path,
) -> Result<(), String> {
    let mut jobs: Vec<(Reading, Figure, usize, Config)> = Vec::new();
    for &r in readings {
        for &f in figures {
            for &n in ns {
                for c in table1_configs() {
                    jobs.push((r, f, n, c));
                }
            }
        }
    }
    let next = std::sync::atomic::AtomicUsize::new(0);
    let results: std::sync::Mutex<Vec<Option<Result<u64, String>>>> =
        std::sync::Mutex::new(vec![None; jobs.len()]);
    std::thread::scope(|s| {
        for _ in 0..workers.max(1) {
            s.spawn(|| {
                loop {
                    let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    let Some((r, f, n, c)) = jobs.get(i) else {
                        break;
                    };
                    let args = vec![
                        r.name().to_string(),
                        f.name().to_string(),
                        n.to_string(),
                        size.to_string(),
                        c.0.to_string(),
                        c.1.to_string(),
                    ];
                    let one = count(exe, &args, 1)
                        .and_then(|a| count(exe, &args, 2).map(|b| b.saturating_sub(a)));
                    eprintln!("instructions {}: {:?}", args.join(" "), one);
                    results.lock().unwrap_or_else(|e| e.into_inner())[i] = Some(one);
                }
            });
        }
    });
    let results = results.into_inner().unwrap_or_else(|e| e.into_inner());
    let mut csv = String::from("reading,figure,n,size,method,backend,instructions\n");
    for ((r, f, n, c), res) in jobs.iter().zip(results) {
        let ir = res.unwrap_or_else(|| Err("not run".into()))?;
        let (_, side) = r.scene_of(*n, size);
        let _ = writeln!(
            csv,
            "{},{},{n},{side},{},{},{ir}",
            r.name(),
            f.name(),
            c.0,
            c.1
        );
    }
    std::fs::write(path, csv).map_err(|e| format!("{}: {e}", path.display()))
}

/// Parses the frame mode's arguments: reading, figure, n, size, method, backend, frames.
pub fn parse_frames_args(
    a: &[String],
) -> Result<(Reading, Figure, usize, u32, Config, usize), String> {
    if a.len() != 7 {
        return Err("--frames needs READING FIGURE N SIZE METHOD BACKEND FRAMES".into());
    }
    let num = |s: &str| {
        s.parse::<usize>()
            .map_err(|_| format!("'{s}' is not a count"))
    };
    let reading: Reading = a[0].parse()?;
    let figure: Figure = a[1]
        .parse()
        .map_err(|e: segshade::ParseFigureError| e.to_string())?;
    let variant: Variant = a[4]
        .parse()
        .map_err(|e: segshade::ParseMethodError| e.to_string())?;
    let backend: Backend = a[5]
        .parse()
        .map_err(|e: segshade::ParseMethodError| e.to_string())?;
    Ok((
        reading,
        figure,
        num(&a[2])?,
        num(&a[3])? as u32,
        (variant, backend),
        num(&a[6])?,
    ))
}
