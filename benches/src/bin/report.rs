//! `report`: regenerates `results/` from scratch — Table 1 under the timing
//! protocol (both readings of n) with criterion's estimates beside, the
//! accuracy sweep, the speed-against-error chart, the teapot's images and
//! error maps, and the environment.
//!
//!     cargo run --release -p segshade-benches --bin report -- [--quick] [--out DIR]
//!
//! does three stages in turn: callgrind's instruction counts
//! (`table1-instructions.csv`; skipped with a note where valgrind is
//! missing), the timed report, and a second protocol run of Table 1 in a
//! process of its own (`reproducibility.md`). `--instructions`, `--timed`
//! and `--reproduce` run one stage alone; `--accuracy` runs the timed
//! report's untimed parts alone: the accuracy sweep and the images.

use std::path::PathBuf;
use std::process::ExitCode;

use segshade_benches::instructions;
use segshade_benches::report::{Config, reproduce, run, write_accuracy, write_images};

fn main() -> ExitCode {
    let mut out = PathBuf::from("results");
    let mut quick = false;
    let mut only: Option<&'static str> = None;
    let all: Vec<String> = std::env::args().skip(1).collect();
    if all.first().map(String::as_str) == Some("--frames") {
        return match instructions::parse_frames_args(&all[1..]).and_then(|a| {
            instructions::render_frames(
                a.reading,
                a.figure,
                a.n,
                a.size,
                a.shininess,
                &a.config,
                a.frames,
            )
        }) {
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
            "--instructions" => only = Some("instructions"),
            "--timed" => only = Some("timed"),
            "--reproduce" => only = Some("reproduce"),
            "--accuracy" => only = Some("accuracy"),
            "--out" => match args.next() {
                Some(d) => out = PathBuf::from(d),
                None => return usage("--out needs a directory"),
            },
            "-h" | "--help" => {
                println!(
                    "report [--quick] [--out DIR]: regenerate DIR (default: results): instructions, timed report, reproducibility\n\
                     report --instructions [--quick] [--out DIR]: callgrind counts of Table 1's frames → DIR/table1-instructions.csv\n\
                     report --timed [--quick] [--out DIR]: the timed report alone (reads DIR/table1-instructions.csv if present)\n\
                     report --reproduce [--quick] [--out DIR]: Table 1 again → DIR/reproducibility.md (after a timed report)\n\
                     report --accuracy [--quick] [--out DIR]: the accuracy sweep and the images alone (untimed) → DIR/accuracy.csv, DIR/images"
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
    let stage = |name: &str| only.is_none_or(|o| o == name);
    let result = (|| -> Result<(), String> {
        std::fs::create_dir_all(&out).map_err(|e| format!("{}: {e}", out.display()))?;
        if stage("instructions") {
            let have_valgrind = std::process::Command::new("valgrind")
                .arg("--version")
                .output()
                .is_ok_and(|o| o.status.success());
            if have_valgrind || only.is_some() {
                eprintln!("report: instruction counts (callgrind)");
                let exe = std::env::current_exe().map_err(|e| e.to_string())?;
                let counted = instructions::write(
                    &exe,
                    &cfg.readings,
                    &cfg.table1.figures,
                    &cfg.table1.ns,
                    cfg.table1.size,
                    cfg.table1.shininess,
                    2,
                    &out.join("table1-instructions.csv"),
                );
                match counted {
                    Ok(()) => {}
                    Err(e) if only.is_none() => {
                        // E.g. an AVX-512 build, which valgrind cannot decode:
                        // the timed report goes on without counts.
                        eprintln!("report: note: no instruction counts: {e}");
                        let _ = std::fs::remove_file(out.join("table1-instructions.csv"));
                    }
                    Err(e) => return Err(e),
                }
            } else {
                eprintln!("report: note: valgrind not found, no instruction counts");
            }
        }
        if stage("timed") {
            eprintln!("report: the timed report");
            run(&cfg, &out)?;
        }
        if only == Some("accuracy") {
            // Untimed: the same accuracy sweep and images the timed report
            // writes, for a change that moves errors and no time.
            std::fs::create_dir_all(out.join("images"))
                .map_err(|e| format!("{}: {e}", out.display()))?;
            write_accuracy(&cfg, &out)?;
            write_images(&cfg, &out)?;
        }
        if only == Some("reproduce") {
            reproduce(&cfg, &out)?;
        } else if only.is_none() {
            // A second process, so the two runs share no warm state (caches,
            // allocator, page mappings): what reproducibility.md measures is
            // agreement between processes, as a reader rerunning it would see.
            eprintln!("report: Table 1 again in a new process, for reproducibility.md");
            let exe = std::env::current_exe().map_err(|e| e.to_string())?;
            let mut again = std::process::Command::new(exe);
            again.arg("--reproduce").arg("--out").arg(&out);
            if quick {
                again.arg("--quick");
            }
            let status = again
                .status()
                .map_err(|e| format!("report --reproduce: {e}"))?;
            if !status.success() {
                return Err(format!("report --reproduce: {status}"));
            }
        }
        Ok(())
    })();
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
