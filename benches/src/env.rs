//! The environment a result was measured in (docs/design.md §6): CPU, compiler,
//! flags, threads, revision, date.

use std::process::Command;

fn run(cmd: &str, args: &[&str]) -> String {
    Command::new(cmd)
        .args(args)
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_else(|| format!("({cmd} not available)"))
}

/// The CPU's model name and flags, from `/proc/cpuinfo`.
pub fn cpu() -> (String, String) {
    let info = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
    let field = |name: &str| {
        info.lines()
            .find(|l| l.starts_with(name))
            .and_then(|l| l.split_once(':'))
            .map(|(_, v)| v.trim().to_string())
            .unwrap_or_else(|| "unknown".into())
    };
    (field("model name"), field("flags"))
}

/// The SIMD features this binary was compiled for.
pub fn target_features() -> Vec<&'static str> {
    let mut v = Vec::new();
    macro_rules! feat {
        ($($f:literal),*) => { $( if cfg!(target_feature = $f) { v.push($f); } )* };
    }
    feat!(
        "sse2", "sse4.1", "avx", "avx2", "fma", "avx512f", "avx512vl", "avx512bw"
    );
    v
}

/// The git revision the report was compiled from, with `-dirty` if tracked
/// files outside `results/` had changes then.
pub fn git_revision() -> &'static str {
    env!("SEGSHADE_GIT_REVISION")
}

/// `env.txt`: everything a figure must be reported with.
pub fn describe(threads: usize, extra: &str) -> String {
    let (model, flags) = cpu();
    format!(
        "date: {}\ncpu: {model}\ncores: {}\ncpu flags: {flags}\nrustc -Vv:\n{}\nRUSTFLAGS (as compiled): {}\ncompiled target features: {}\nprofile: {}\nthreads: {threads}\ngit revision: {}\n{extra}",
        run("date", &["-u", "+%Y-%m-%dT%H:%M:%SZ"]),
        std::thread::available_parallelism().map_or(0, |n| n.get()),
        run("rustc", &["-Vv"])
            .lines()
            .map(|l| format!("  {l}"))
            .collect::<Vec<_>>()
            .join("\n"),
        env!("SEGSHADE_RUSTFLAGS"),
        target_features().join(" "),
        env!("SEGSHADE_PROFILE"),
        git_revision(),
    )
}
