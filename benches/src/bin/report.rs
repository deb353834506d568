//! `report`: regenerates `results/` from scratch — Table 1 under the timing
//! protocol (both readings of n) with criterion's estimates beside, the
//! accuracy sweep, the speed-against-error chart, the teapot's images and
//! error maps, and the environment.
//!
//!     cargo run --release -p segshade-benches --bin report -- [--quick] [--out DIR]
//!     … --bin report -- --instructions   # callgrind counts first (table1-instructions.csv)
//!     … --bin report -- --reproduce      # a second protocol run → reproducibility.md

use std::path::PathBuf;
use std::process::ExitCode;

use segshade_benches::instructions;
use segshade_benches::report::{Config, reproduce, run};

fn main() -> ExitCode {
    let mut out = PathBuf::from("results");
    let (mut quick, mut instr, mut repro) = (false, false, false);
    let all: Vec<String> = std::env::args().skip(1).collect();
    if all.first().map(String::as_str) == Some("--frames") {
        return match instructions::parse_frames_args(&all[1..])
            .and_then(|(r, f, n, s, c, k)| instructions::render_frames(r, f, n, s, &c, k))
        {
            Ok(sum) => {
                println!("{sum:016x}");
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("report: error: {e}");
                ExitCode::FAILURE
            }
        };
    }
    let mut args = all.into_iter();
    while let Some(a) = args.next() {
        match a.as_str() {
            "--quick" => quick = true,
            "--instructions" => instr = true,
            "--reproduce" => repro = true,
            "--out" => match args.next() {
                Some(d) => out = PathBuf::from(d),
                None => return usage("--out needs a directory"),
            },
            "-h" | "--help" => {
                println!(
                    "report [--quick] [--out DIR]: regenerate DIR (default: results)\n\
                     report --instructions [--quick] [--out DIR]: callgrind counts of Table 1's frames → DIR/table1-instructions.csv\n\
                     report --reproduce [--quick] [--out DIR]: Table 1 again → DIR/reproducibility.md"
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
    let result = if instr {
        std::env::current_exe()
            .map_err(|e| e.to_string())
            .and_then(|exe| {
                std::fs::create_dir_all(&out).map_err(|e| e.to_string())?;
                instructions::write(
                    &exe,
                    &cfg.readings,
                    &cfg.table1.figures,
                    &cfg.table1.ns,
                    cfg.table1.size,
                    2,
                    &out.join("table1-instructions.csv"),
                )
            })
    } else if repro {
        reproduce(&cfg, &out)
    } else {
        run(&cfg, &out)
    };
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
