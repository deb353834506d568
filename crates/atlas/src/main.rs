//! `segshade-atlas`: writes `docs/stability.md` and its figures.
//!
//! ```text
//! cargo run --release -p segshade-atlas -- --out docs/stability --page docs/stability.md
//! ```
//!
//! `--only NAME` runs one case and prints its page keys instead of writing
//! the page; `--template FILE` reads another template.
#![forbid(unsafe_code)]

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use segshade_atlas::{Atlas, cases};

const TEMPLATE: &str = include_str!("../template/stability.md");

fn run() -> Result<(), String> {
    let mut out = PathBuf::from("docs/stability");
    let mut page = Some(PathBuf::from("docs/stability.md"));
    let mut only = None;
    let mut template = TEMPLATE.to_string();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = || args.next().ok_or_else(|| format!("{a} needs a value"));
        match a.as_str() {
            "--out" => out = PathBuf::from(value()?),
            "--page" => page = Some(PathBuf::from(value()?)),
            "--only" => only = Some(value()?),
            "--template" => {
                let p = value()?;
                template = std::fs::read_to_string(&p).map_err(|e| format!("{p}: {e}"))?;
            }
            _ => {
                return Err(format!(
                    "unknown argument '{a}' (expected --out, --page, --only, --template)"
                ));
            }
        }
    }
    let mut atlas = Atlas::new(&out)?;
    for (name, generate) in cases::ALL {
        if only.as_deref().is_some_and(|o| o != *name) {
            continue;
        }
        let t = Instant::now();
        generate(&mut atlas)?;
        eprintln!(
            "{name}: {:.1} s, {} KiB of figures so far",
            t.elapsed().as_secs_f64(),
            atlas.bytes / 1024
        );
    }
    if only.is_some() {
        print!("{}", atlas.dump());
        return Ok(());
    }
    if let Some(page) = page {
        let text = atlas.fill(&template)?;
        std::fs::write(&page, text).map_err(|e| format!("{}: {e}", page.display()))?;
        eprintln!(
            "wrote {} and {} KiB of figures in {}",
            page.display(),
            atlas.bytes / 1024,
            out.display()
        );
    }
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("segshade-atlas: error: {e}");
            ExitCode::FAILURE
        }
    }
}
