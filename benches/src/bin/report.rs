//! `report`: regenerates `results/` from scratch — Table 1 through
//! criterion, the accuracy sweep, the speed-against-error chart, the teapot's
//! images and error maps, and the environment.
//!
//!     cargo run --release -p segshade-benches --bin report -- [--quick] [--out DIR]

use std::path::PathBuf;
use std::process::ExitCode;

use segshade_benches::report::{Config, run};

fn main() -> ExitCode {
    let mut out = PathBuf::from("results");
    let mut quick = false;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--quick" => quick = true,
            "--out" => match args.next() {
                Some(d) => out = PathBuf::from(d),
                None => return usage("--out needs a directory"),
            },
            "-h" | "--help" => {
                println!(
                    "report [--quick] [--out DIR]: regenerate results/ (default DIR: results)"
                );
                return ExitCode::SUCCESS;
            }
            other => return usage(&format!("unknown argument '{other}'")),
        }
    }
    let crit = out.join(".criterion");
    let cfg = if quick {
        Config::quick(crit.clone())
    } else {
        Config::full(crit.clone())
    };
    let result = run(&cfg, &out);
    let _ = std::fs::remove_dir_all(&crit);
    match result {
        Ok(()) => {
            eprintln!("wrote {}", out.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("report: error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn usage(msg: &str) -> ExitCode {
    eprintln!("report: {msg} (see --help)");
    ExitCode::from(2)
}
