//! The report machinery, end to end at small sizes: every file of `results/`
//! is produced and well-formed (not the timings, which mean nothing here).

use std::path::Path;

use segshade::{Backend, Figure};
use segshade_benches::report::{Config, run};
use segshade_benches::table1::{self, SEGMENTS};

fn records(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    let head = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|x| x.unwrap().iter().map(String::from).collect())
        .collect();
    (head, rows)
}

fn col(head: &[String], name: &str) -> usize {
    head.iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name}"))
}

#[test]
fn a_quick_report_writes_every_file_well_formed() {
    let out = std::env::temp_dir().join(format!("segshade-report-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let cfg = Config::quick(out.join(".criterion"));
    run(&cfg, &out).unwrap();

    // table1.csv: one row per cell and backend, positive ratios, the paper beside.
    let (head, rows) = records(&out.join("table1.csv"));
    for c in [
        "figure",
        "n",
        "segment",
        "backend",
        "ratio",
        "paper",
        "reading",
        "ratio_lo",
        "ratio_hi",
        "instr_ratio",
        "e2e_ratio",
    ] {
        col(&head, c);
    }
    let p = &cfg.table1;
    assert_eq!(
        rows.len(),
        cfg.readings.len() * p.figures.len() * p.ns.len() * SEGMENTS.len() * p.backends.len()
    );
    for r in &rows {
        let ratio: f64 = r[col(&head, "ratio")].parse().unwrap();
        assert!(ratio.is_finite() && ratio > 0.0, "{r:?}");
        let fig: Figure = r[col(&head, "figure")].parse().unwrap();
        let (n, l): (usize, u32) = (
            r[col(&head, "n")].parse().unwrap(),
            r[col(&head, "segment")].parse().unwrap(),
        );
        let (lo, hi): (f64, f64) = (
            r[col(&head, "ratio_lo")].parse().unwrap(),
            r[col(&head, "ratio_hi")].parse().unwrap(),
        );
        assert!(lo <= ratio && ratio <= hi, "{r:?}");
        // The paper's value sits beside both readings' cells.
        let paper: f64 = r[col(&head, "paper")].parse().unwrap();
        assert_eq!(Some(paper), table1::paper(fig, n, l));
        assert!(["triangles", "pixels"].contains(&r[col(&head, "reading")].as_str()));
        assert!(["scalar", "simd"].contains(&r[col(&head, "backend")].as_str()));
    }
    let md = std::fs::read_to_string(out.join("table1.md")).unwrap();
    assert!(md.contains("| n | Sphere 2 |") && md.contains("(1.70)"));
    for section in [
        "## n = triangles",
        "## n = image side",
        "## The paper's trends",
        "## criterion beside the protocol",
        "## A cost model",
    ] {
        assert!(md.contains(section), "table1.md lacks {section}");
    }
    // Every configuration's times, with intervals and the verified checksum.
    let (head, rows) = records(&out.join("timings.csv"));
    assert!(!rows.is_empty());
    for r in &rows {
        let t = |c: &str| r[col(&head, c)].parse::<f64>().unwrap();
        assert!(
            t("min_ms") <= t("median_ms") && t("ci_lo_ms") <= t("median_ms"),
            "{r:?}"
        );
        assert!(t("median_ms") <= t("ci_hi_ms"), "{r:?}");
    }

    // lighting.csv: the L = 8 ratios (three pairs) per figure at the three
    // lighting costs, each inside its interval; lighting.md beside it.
    let (head, rows) = records(&out.join("lighting.csv"));
    assert_eq!(rows.len(), p.figures.len() * 3 * 3, "{rows:?}");
    for r in &rows {
        let x = |c: &str| r[col(&head, c)].parse::<f64>().unwrap();
        assert!(
            x("ratio") > 0.0 && x("ratio_lo") <= x("ratio") && x("ratio") <= x("ratio_hi"),
            "{r:?}"
        );
        assert!(
            ["default", "real-exponent", "point+local"].contains(&r[col(&head, "cost")].as_str())
        );
    }
    let md = std::fs::read_to_string(out.join("lighting.md")).unwrap();
    assert!(md.contains("| sphere | point+local |"), "{md}");
    let (head, rows) = records(&out.join("lighting-timings.csv"));
    assert_eq!(
        rows.len(),
        p.figures.len() * 2 * 10,
        "two costs × ten configurations per figure"
    );
    for cost in ["real-exponent", "point+local"] {
        let of_cost = rows.iter().filter(|r| r[col(&head, "cost")] == cost);
        assert_eq!(of_cost.count(), p.figures.len() * 10, "{cost}");
    }
    let (head, rows) = records(&out.join("timings.csv"));
    assert!(rows.iter().all(|r| r[col(&head, "cost")] == "default"));

    // accuracy.csv: every method × backend × figure × n × shininess.
    let (head, rows) = records(&out.join("accuracy.csv"));
    let a = &cfg.accuracy;
    // exact and 12 more on scalar (hermite:32, coarse:4, coarse:4@replicate
    // and adaptive among them), the 12 on simd.
    let methods_per_scene = 13 + 12;
    assert_eq!(Backend::ALL.len(), 2);
    assert_eq!(
        rows.len(),
        a.figures.len() * a.ns.len() * a.shininess.len() * methods_per_scene
    );
    for r in &rows {
        let psnr: f64 = r[col(&head, "psnr_db")].parse().unwrap();
        let rmse: f64 = r[col(&head, "float_rmse")].parse().unwrap();
        assert!(psnr > 0.0 && rmse.is_finite() && rmse >= 0.0, "{r:?}");
        let flip: f64 = r[col(&head, "flip_mean")].parse().unwrap();
        assert!((0.0..1.0).contains(&flip), "{r:?}");
        if r[col(&head, "method")] == "exact" {
            assert_eq!(r[col(&head, "max_err")], "0");
        }
    }

    // The chart and its data.
    assert!(out.join("speed_vs_error.png").exists());
    let svg = std::fs::read_to_string(out.join("speed_vs_error.svg")).unwrap();
    assert!(svg.trim_start().starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    assert!(svg.contains("Pareto front") && svg.contains("hybrid:8"));
    let (_, points) = records(&out.join("speed_vs_error.csv"));
    assert!(points.len() >= 30, "{}", points.len());

    // Images: each method's render at the size asked, and its error map
    // with the colour bar below (at least as wide, taller).
    let images: Vec<_> = std::fs::read_dir(out.join("images"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    // One render per method and backend of the sweep (25), an error map
    // for each but exact (24).
    assert_eq!(images.len(), 25 + 24, "{images:?}");
    for p in &images {
        let d = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(p).unwrap()));
        let info = d.read_info().unwrap();
        let (w, h) = (info.info().width, info.info().height);
        if p.to_string_lossy().ends_with("-error.png") {
            let bw = segshade::image::colour_bar_width(cfg.image_size);
            let bh = segshade::image::colour_bar_height(bw);
            assert_eq!((w, h), (bw, cfg.image_size + bh), "{}", p.display());
        } else {
            assert_eq!((w, h), (cfg.image_size, cfg.image_size), "{}", p.display());
        }
    }

    let env = std::fs::read_to_string(out.join("env.txt")).unwrap();
    for key in [
        "cpu:",
        "rustc -Vv:",
        "RUSTFLAGS",
        "threads: 1",
        "git revision:",
        "criterion:",
        "protocol:",
        "protocol load:",
    ] {
        assert!(env.contains(key), "env.txt lacks {key}");
    }
    std::fs::remove_dir_all(&out).unwrap();
}
