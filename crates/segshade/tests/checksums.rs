//! Frame checksums pinned across refactors of the rasterizer and the
//! shaders: every figure × every method × both backends × every SIMD
//! variant × one and two threads, back faces culled and not, at 128² with
//! 500 triangles. Each line of `tests/checksums.txt` holds the colour
//! buffer's [`Frame::checksum`], an FNV-1a hash of the depth buffer's bits
//! and one of the statistics, and, for the two-thread run, a hash of the
//! captured intensities. A refactor that claims to leave behaviour
//! unchanged must leave this file unchanged; `SEGSHADE_BLESS=1` rewrites
//! it (only on purpose).
//!
//! The SIMD Phong and hybrid frames with the `estimate` and `newton`
//! reciprocal square roots start from the CPU's `vrsqrtps`, whose
//! approximation (relative error < 1.5·2^-12) is the vendor's own: Intel
//! and AMD return different bits, so those frames differ in some pixels
//! between CPUs while staying within their tolerances. Each pin file
//! therefore names the CPU it was recorded on in a header line: the
//! vendor, and the fingerprint of its `recip_sqrt` (an FNV-1a hash of its
//! bits over 4096 inputs). The file for this machine is the one whose
//! fingerprint matches, else the one of the same vendor recorded without a
//! fingerprint; every line is compared with it. On a CPU no file was
//! recorded on, the lines that do not depend on `vrsqrtps` (all but those
//! SIMD frames) are compared with `checksums.txt` and a note says how to
//! record the rest; `SEGSHADE_BLESS=1` then writes
//! `checksums-VENDOR-FINGERPRINT.txt`.

use std::fmt::Write;
use std::path::PathBuf;

use segshade::{
    Backend, Batch, Cull, Figure, Frame, Method, RenderOptions, Rsqrt, Scene, SimdOptions,
    Strategy, render,
};

/// Every method, `hybrid` at the segment lengths 1 (equal to `phong`), 2,
/// 3 (not a power of two), 4, 8 and 16; `hermite` at 8 (nothing cut),
/// 12 (not a multiple of 8: the fill counts each lane's segment) and 32
/// (cut segments, the fill walking them); `adaptive` at its default budget;
/// `coarse` at 4, bilinear and replicated.
fn methods() -> Vec<Method> {
    use Method::*;
    let hybrids = [1, 2, 3, 4, 8, 16].map(Hybrid);
    let others = [Exact, Phong, Gouraud, Flat, Null, Taylor, Floor];
    let beyond = [
        Hermite(8),
        Hermite(12),
        Hermite(32),
        Adaptive(segshade::DEFAULT_BUDGET),
        Coarse(4),
        CoarseReplicate(4),
    ];
    others.into_iter().chain(hybrids).chain(beyond).collect()
}

/// What a pin file holds in place of a line's checksums where they were
/// not recorded on its CPU: frames that start from `vrsqrtps`
/// ([`uses_rsqrt_estimate`]) of methods pinned after the file was
/// recorded on that CPU. Such a line is compared by its name only.
const UNRECORDED: &str = "unrecorded";

fn fnv(words: impl Iterator<Item = u64>) -> u64 {
    words.fold(0xcbf2_9ce4_8422_2325u64, |h, w| {
        (h ^ w).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

fn backends() -> Vec<Backend> {
    let mut v = vec![Backend::Scalar];
    for rsqrt in [Rsqrt::Estimate, Rsqrt::Newton, Rsqrt::Sqrt] {
        for batch in [Batch::Four, Batch::Eight, Batch::Sixteen] {
            for strategy in [Strategy::Span, Strategy::Triangle] {
                v.push(Backend::Simd(SimdOptions {
                    rsqrt,
                    batch,
                    strategy,
                }));
            }
        }
    }
    v
}

fn line(f: &Frame) -> String {
    let s = &f.stats;
    let stats = fnv([
        s.triangles,
        s.drawn,
        s.culled,
        s.invalid,
        s.degenerate,
        s.offscreen,
        s.near,
        s.guard,
        s.spans,
        s.pixels,
    ]
    .into_iter());
    let depth = fnv(f.depth.iter().map(|d| d.to_bits() as u64));
    format!("{:016x} {depth:016x} {stats:016x}", f.checksum())
}

fn all_lines() -> String {
    let mut out = String::new();
    for fig in Figure::ALL {
        for cull in [Cull::Back, Cull::None] {
            let mut scene = Scene::new(&fig.mesh(500), 128, 32.0).unwrap();
            scene.cull = cull;
            for backend in backends() {
                for m in methods().into_iter().filter(|&m| backend.supports(m)) {
                    let one = RenderOptions {
                        threads: 1,
                        intensity: false,
                    };
                    let two = RenderOptions {
                        threads: 2,
                        intensity: true,
                    };
                    let f1 = render(&scene, m, backend, &one).unwrap();
                    let f2 = render(&scene, m, backend, &two).unwrap();
                    let it = f2.intensity.as_ref().unwrap();
                    let ih = fnv(it
                        .iter()
                        .flat_map(|v| v.to_array().map(|c| c.to_bits() as u64)));
                    let name = match backend {
                        Backend::Scalar => "scalar".to_string(),
                        Backend::Simd(o) => format!("simd@{o}"),
                    };
                    writeln!(
                        out,
                        "{fig} {cull:?} {m} {name} t1 {} t2 {} i {ih:016x}",
                        line(&f1),
                        line(&f2)
                    )
                    .unwrap();
                }
            }
        }
    }
    out
}

/// The CPU's vendor string (`vendor_id` in `/proc/cpuinfo`), or `unknown`.
fn vendor() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|c| {
            c.lines()
                .find(|l| l.starts_with("vendor_id"))
                .and_then(|l| l.split(':').nth(1))
                .map(|v| v.trim().to_string())
        })
        .unwrap_or_else(|| "unknown".to_string())
}

/// The fingerprint of the 8-lane reciprocal square root estimate the SIMD
/// backend starts from: its bits over 4096 inputs spanning two octaves
/// (the estimate's table repeats with every factor of 4).
fn rsqrt_fingerprint() -> String {
    let bits = (0..4096u32).flat_map(|i| {
        let x = 1.0 + 3.0 * i as f32 / 4096.0;
        wide::f32x8::splat(x)
            .recip_sqrt()
            .to_array()
            .map(|v| v.to_bits() as u64)
    });
    format!("{:016x}", fnv(bits))
}

/// Whether a line's frame starts from `vrsqrtps`: SIMD Phong, hybrid,
/// hermite, adaptive or coarse with the `estimate` or `newton` square
/// root.
fn uses_rsqrt_estimate(line: &str) -> bool {
    let mut w = line.split(' ');
    let (m, b) = (w.nth(2).unwrap_or(""), w.next().unwrap_or(""));
    let lit = ["hybrid:", "hermite:", "adaptive", "coarse"];
    (m == "phong" || lit.iter().any(|p| m.starts_with(p)))
        && b.starts_with("simd@")
        && (b.ends_with("+estimate") || b.ends_with("+newton"))
}

/// A line's name: figure, culling, method and backend.
fn name(line: &str) -> String {
    line.split(' ').take(4).collect::<Vec<_>>().join(" ")
}

/// Whether the pinned line `want` holds for `now`: equal, or
/// [`UNRECORDED`] under the same name.
fn holds(want: &str, now: &str) -> bool {
    want == now
        || want
            .strip_suffix(UNRECORDED)
            .is_some_and(|w| w.trim_end() == name(now))
}

/// A pin file: its header's fields and its lines.
struct Pins {
    path: PathBuf,
    vendor: String,
    rsqrt: Option<String>,
    lines: Vec<String>,
}

fn read_pins(path: PathBuf) -> Pins {
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let (mut vendor, mut rsqrt) = (String::new(), None);
    let mut lines = Vec::new();
    for l in text.lines() {
        if let Some(h) = l.strip_prefix("# ") {
            let f: Vec<&str> = h.split(' ').collect();
            for kv in f.chunks(2) {
                match kv {
                    ["vendor", v] => vendor = v.to_string(),
                    ["rsqrt", r] => rsqrt = Some(r.to_string()),
                    _ => {}
                }
            }
        } else {
            lines.push(l.to_string());
        }
    }
    Pins {
        path,
        vendor,
        rsqrt,
        lines,
    }
}

fn differences<'a>(want: &'a [String], now: &'a [&'a str]) -> Vec<(&'a str, &'a str)> {
    want.iter()
        .map(String::as_str)
        .zip(now.iter().copied())
        .filter(|(a, b)| !holds(a, b))
        .take(10)
        .collect()
}

#[test]
fn frames_keep_their_checksums() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests");
    let text = all_lines();
    let now: Vec<&str> = text.lines().collect();
    let (vendor, fp) = (vendor(), rsqrt_fingerprint());
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("tests/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("checksums") && n.ends_with(".txt"))
        })
        .collect();
    files.sort();
    let pins: Vec<Pins> = files.into_iter().map(read_pins).collect();
    let mine = pins
        .iter()
        .find(|p| p.rsqrt.as_deref() == Some(fp.as_str()))
        .or_else(|| {
            pins.iter()
                .find(|p| p.rsqrt.is_none() && p.vendor == vendor)
        });
    if std::env::var_os("SEGSHADE_BLESS").is_some() {
        let (path, header) = match mine {
            Some(p) => (
                p.path.clone(),
                match &p.rsqrt {
                    Some(r) => format!("# vendor {} rsqrt {r}\n", p.vendor),
                    None => format!("# vendor {}\n", p.vendor),
                },
            ),
            None => (
                dir.join(format!("checksums-{vendor}-{fp}.txt")),
                format!("# vendor {vendor} rsqrt {fp}\n"),
            ),
        };
        std::fs::write(&path, header + &text).unwrap();
        return;
    }
    match mine {
        Some(p) => {
            let diff = differences(&p.lines, &now);
            assert!(
                diff.is_empty() && p.lines.len() == now.len(),
                "{}: checksums changed (want, now; {} lines pinned, {} now): {diff:#?}",
                p.path.display(),
                p.lines.len(),
                now.len()
            );
        }
        None => {
            let base = pins
                .iter()
                .find(|p| p.path.ends_with("checksums.txt"))
                .expect("tests/checksums.txt");
            let keep = |l: &&str| !uses_rsqrt_estimate(l);
            let want: Vec<String> = base
                .lines
                .iter()
                .filter(|l| keep(&l.as_str()))
                .cloned()
                .collect();
            let now_kept: Vec<&str> = now.iter().copied().filter(keep).collect();
            let diff = differences(&want, &now_kept);
            assert!(
                diff.is_empty() && want.len() == now_kept.len(),
                "checksums.txt: checksums changed (want, now): {diff:#?}"
            );
            eprintln!(
                "note: no checksum pins were recorded on this CPU ({vendor}, rsqrt fingerprint {fp}): \
                 {} frames that start from vrsqrtps were not compared; SEGSHADE_BLESS=1 records them",
                now.len() - now_kept.len()
            );
        }
    }
}

#[test]
fn the_estimate_dependent_lines_are_told_apart() {
    assert!(uses_rsqrt_estimate(
        "sphere Back hybrid:8 simd@b4+span+estimate t1 0 0 0"
    ));
    assert!(uses_rsqrt_estimate(
        "teapot None phong simd@b16+triangle+newton t1"
    ));
    assert!(!uses_rsqrt_estimate(
        "teapot None phong simd@b8+triangle+sqrt t1"
    ));
    assert!(!uses_rsqrt_estimate(
        "teapot None gouraud simd@b8+triangle+newton t1"
    ));
    assert!(!uses_rsqrt_estimate("teapot None hybrid:8 scalar t1"));
    for m in ["hermite:32", "adaptive", "coarse:4", "coarse:4@replicate"] {
        assert!(uses_rsqrt_estimate(&format!(
            "robot Back {m} simd@b8+triangle+estimate t1"
        )));
        assert!(!uses_rsqrt_estimate(&format!(
            "robot Back {m} simd@b8+triangle+sqrt t1"
        )));
        assert!(!uses_rsqrt_estimate(&format!("robot Back {m} scalar t1")));
    }
}

#[test]
fn an_unrecorded_line_holds_for_its_name_only() {
    let now = "sphere Back hermite:32 simd@b8+triangle+newton t1 1 2 3 t2 4 5 6 i 7";
    assert!(holds(now, now));
    assert!(holds(
        "sphere Back hermite:32 simd@b8+triangle+newton unrecorded",
        now
    ));
    assert!(!holds(
        "sphere Back hermite:32 simd@b8+triangle+estimate unrecorded",
        now
    ));
    assert!(!holds(
        "sphere Back hermite:32 simd@b8+triangle+newton t1 1 2 3 t2 4 5 6 i 8",
        now
    ));
}
