//! Replays the committed fuzz corpus (`fuzz/corpus/<target>/`) and the
//! inputs of past crashes (`fuzz/regressions/<target>/`) through the
//! harness, so that CI checks them on stable Rust without a fuzzer; then
//! a few hundred deterministic pseudo-random inputs per target.

use std::path::PathBuf;

fn inputs(dir: &str, target: &str) -> Vec<(PathBuf, Vec<u8>)> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fuzz")
        .join(dir)
        .join(target);
    let Ok(entries) = std::fs::read_dir(&root) else {
        return Vec::new();
    };
    let mut v: Vec<(PathBuf, Vec<u8>)> = entries
        .map(|e| e.expect("a corpus entry").path())
        .filter(|p| p.is_file())
        .map(|p| {
            let bytes = std::fs::read(&p).expect("a readable corpus file");
            (p, bytes)
        })
        .collect();
    v.sort();
    v
}

fn replay(target: &str, run: fn(&[u8])) {
    let corpus = inputs("corpus", target);
    assert!(
        corpus.len() >= 10,
        "fuzz/corpus/{target} holds {} files; the committed corpus is missing",
        corpus.len()
    );
    for (path, bytes) in corpus.iter().chain(&inputs("regressions", target)) {
        let outcome = std::panic::catch_unwind(|| run(bytes));
        assert!(
            outcome.is_ok(),
            "{} fails the {target} harness",
            path.display()
        );
    }
}

/// Deterministic pseudo-random inputs of lengths 0 to 255.
fn noise(count: usize, seed: u64, run: fn(&[u8])) {
    let mut x = seed;
    for k in 0..count {
        let len = k % 256;
        let bytes: Vec<u8> = (0..len)
            .map(|_| {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                (x >> 24) as u8
            })
            .collect();
        let outcome = std::panic::catch_unwind(|| run(&bytes));
        assert!(
            outcome.is_ok(),
            "pseudo-random input {k} (seed {seed}): {bytes:?}"
        );
    }
}

#[test]
fn obj_corpus() {
    replay("obj", segshade_harness::obj);
}

#[test]
fn triangles_corpus() {
    replay("triangles", segshade_harness::triangles);
}

#[test]
fn span_corpus() {
    replay("span", segshade_harness::span);
}

#[test]
fn scene_corpus() {
    replay("scene", segshade_harness::scene);
}

#[test]
fn scene_noise() {
    noise(2000, 0x6a09_e667_f3bc_c909, segshade_harness::scene);
}

#[test]
fn triangles_noise() {
    noise(300, 0x2545_f491_4f6c_dd1d, segshade_harness::triangles);
}

#[test]
fn span_noise() {
    noise(2000, 0x9e37_79b9_7f4a_7c15, segshade_harness::span);
}
