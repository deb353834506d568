//! Records the flags the benches were compiled with, for `env.txt`.
fn main() {
    let flags = std::env::var("CARGO_ENCODED_RUSTFLAGS")
        .unwrap_or_default()
        .replace('\x1f', " ");
    println!("cargo:rustc-env=SEGSHADE_RUSTFLAGS={flags}");
    println!(
        "cargo:rustc-env=SEGSHADE_PROFILE={}",
        std::env::var("PROFILE").unwrap_or_default()
    );
    println!("cargo:rerun-if-env-changed=CARGO_ENCODED_RUSTFLAGS");
    // The revision of the code compiled (not of the tree when the report
    // ends), with `-dirty` for changes outside results/.
    let git = |args: &[&str]| {
        std::process::Command::new("git")
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    let rev = git(&["rev-parse", "HEAD"]).unwrap_or_else(|| "unknown".into());
    let dirty = git(&[
        "status",
        "--porcelain",
        "--untracked-files=no",
        "--",
        "..",
        ":!../results",
    ])
    .is_some_and(|s| !s.is_empty());
    println!(
        "cargo:rustc-env=SEGSHADE_GIT_REVISION={rev}{}",
        if dirty { "-dirty" } else { "" }
    );
    for f in ["../.git/HEAD", "../.git/index"] {
        if std::path::Path::new(f).exists() {
            println!("cargo:rerun-if-changed={f}");
        }
    }
}
