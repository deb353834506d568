//! Frame checksums pinned across refactors of the rasterizer and the
//! shaders: every figure × every method × both backends × every SIMD
//! variant × one and two threads, back faces culled and not, at 128² with
//! 500 triangles. Each line of `tests/checksums.txt` holds the colour
//! buffer's [`Frame::checksum`], an FNV-1a hash of the depth buffer's bits
//! and one of the statistics, and, for the two-thread run, a hash of the
//! captured intensities. A refactor that claims to leave behaviour
//! unchanged must leave this file unchanged; `SEGSHADE_BLESS=1` rewrites
//! it (only on purpose).

use std::fmt::Write;
use std::path::PathBuf;

use segshade::{
    Backend, Batch, Cull, Figure, Frame, Method, RenderOptions, Rsqrt, Scene, SimdOptions,
    Strategy, render,
};

/// Every method, `hybrid` at the segment lengths 1 (equal to `phong`), 2,
/// 3 (not a power of two), 4, 8 and 16.
fn methods() -> Vec<Method> {
    use Method::*;
    let hybrids = [1, 2, 3, 4, 8, 16].map(Hybrid);
    let others = [Exact, Phong, Gouraud, Flat, Null, Taylor, Floor];
    others.into_iter().chain(hybrids).collect()
}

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

#[test]
fn frames_keep_their_checksums() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/checksums.txt");
    let now = all_lines();
    if std::env::var_os("SEGSHADE_BLESS").is_some() {
        std::fs::write(&path, &now).unwrap();
        return;
    }
    let want = std::fs::read_to_string(&path).expect("tests/checksums.txt");
    let diff: Vec<_> = want
        .lines()
        .zip(now.lines())
        .filter(|(a, b)| a != b)
        .take(10)
        .collect();
    assert!(
        diff.is_empty() && want.lines().count() == now.lines().count(),
        "checksums changed (want, now): {diff:#?}"
    );
}
