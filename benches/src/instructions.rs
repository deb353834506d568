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

use segshade::timing::Subject;
use segshade::{Backend, Figure, RenderSubject, Scene, Variant};

use crate::protocol::{Config, Reading, table1_configs};

/// Renders `frames` frames of one configuration into one reused frame and
/// returns the last frame's checksum (the frame mode that callgrind runs).
pub fn render_frames(
    reading: Reading,
    figure: Figure,
    n: usize,
    size: u32,
    shininess: f32,
    config: &Config,
    frames: usize,
) -> Result<u64, String> {
    let (tris, side) = reading.scene_of(n, size);
    let scene = Scene::new(&figure.mesh(tris), side, shininess).map_err(|e| e.to_string())?;
    // The subject the protocol times (a floor's coverage is found when it
    // is made, before the first frame).
    let mut subject =
        RenderSubject::new(&scene, config.0, config.1, 1).map_err(|e| e.to_string())?;
    for _ in 0..frames {
        subject.frame()?;
    }
    Ok(subject.checksum())
}

/// Instructions of `exe --frames … k` under callgrind, and the checksum of
/// the last frame it rendered.
fn count(exe: &Path, args: &[String], frames: usize) -> Result<(u64, u64), String> {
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
    let ir: u64 = err
        .lines()
        .find_map(|l| {
            l.split_once("Collected :")
                .map(|(_, v)| v.trim().parse().ok())
        })
        .flatten()
        .ok_or_else(|| format!("valgrind {}: no 'Collected' line in {err}", args.join(" ")))?;
    let out = String::from_utf8_lossy(&o.stdout);
    let sum = u64::from_str_radix(out.trim(), 16)
        .map_err(|_| format!("valgrind {}: no checksum in '{out}'", args.join(" ")))?;
    Ok((ir, sum))
}

/// Counts every Table 1 configuration of every scene (`workers` valgrind
/// processes at a time) and writes `table1-instructions.csv`, with each
/// counted frame's checksum and the revision, so that the report can check
/// the counts belong to the frames it times.
#[allow(clippy::too_many_arguments)]
pub fn write(
    exe: &Path,
    readings: &[Reading],
    figures: &[Figure],
    ns: &[usize],
    size: u32,
    shininess: f32,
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
    type Counted = Result<(u64, u64), String>;
    let results: std::sync::Mutex<Vec<Option<Counted>>> =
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
                        shininess.to_string(),
                        c.0.to_string(),
                        c.1.to_string(),
                    ];
                    let one = count(exe, &args, 1).and_then(|(a, sum1)| {
                        let (b, sum2) = count(exe, &args, 2)?;
                        if sum1 != sum2 {
                            return Err(format!("{}: the two runs' frames differ", args.join(" ")));
                        }
                        b.checked_sub(a).map(|d| (d, sum2)).ok_or_else(|| {
                            format!(
                                "{}: two frames counted fewer instructions than one",
                                args.join(" ")
                            )
                        })
                    });
                    eprintln!("instructions {}: {:?}", args.join(" "), one);
                    results.lock().unwrap_or_else(|e| e.into_inner())[i] = Some(one);
                }
            });
        }
    });
    let results = results.into_inner().unwrap_or_else(|e| e.into_inner());
    let mut csv =
        String::from("reading,figure,n,size,method,backend,instructions,checksum,revision\n");
    for ((r, f, n, c), res) in jobs.iter().zip(results) {
        let (ir, sum) = res.unwrap_or_else(|| Err("not run".into()))?;
        let (_, side) = r.scene_of(*n, size);
        let _ = writeln!(
            csv,
            "{},{},{n},{side},{},{},{ir},{sum:016x},{}",
            r.name(),
            f.name(),
            c.0,
            c.1,
            crate::env::git_revision()
        );
    }
    std::fs::write(path, csv).map_err(|e| format!("{}: {e}", path.display()))
}

/// The frame mode's arguments.
pub struct FramesArgs {
    /// The reading of `n`.
    pub reading: Reading,
    /// The figure.
    pub figure: Figure,
    /// The row's `n`.
    pub n: usize,
    /// The triangle reading's image side.
    pub size: u32,
    /// Shininess.
    pub shininess: f32,
    /// What to render.
    pub config: Config,
    /// Frames to render.
    pub frames: usize,
}

/// Parses the frame mode's arguments: reading, figure, n, size, shininess,
/// method, backend, frames.
pub fn parse_frames_args(a: &[String]) -> Result<FramesArgs, String> {
    if a.len() != 8 {
        return Err("--frames needs READING FIGURE N SIZE SHININESS METHOD BACKEND FRAMES".into());
    }
    let num = |s: &str| {
        s.parse::<usize>()
            .map_err(|_| format!("'{s}' is not a count"))
    };
    let reading: Reading = a[0].parse()?;
    let figure: Figure = a[1]
        .parse()
        .map_err(|e: segshade::ParseFigureError| e.to_string())?;
    let shininess: f32 = a[4]
        .parse()
        .map_err(|_| format!("'{}' is not a shininess", a[4]))?;
    let variant: Variant = a[5]
        .parse()
        .map_err(|e: segshade::ParseMethodError| e.to_string())?;
    let backend: Backend = a[6]
        .parse()
        .map_err(|e: segshade::ParseMethodError| e.to_string())?;
    Ok(FramesArgs {
        reading,
        figure,
        n: num(&a[2])?,
        size: u32::try_from(num(&a[3])?).map_err(|_| format!("size '{}' too large", a[3]))?,
        shininess,
        config: (variant, backend),
        frames: num(&a[7])?,
    })
}
