//! `segshade compare` end to end.

use std::process::Command;

/// `segshade compare` with the whitespace-separated `args`; the run must
/// succeed. Returns its stdout and stderr.
fn compare(args: &str) -> (String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_segshade"))
        .arg("compare")
        .args(args.split_whitespace())
        .output()
        .expect("run the segshade binary");
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(0), "{args}: stderr: {err}");
    (String::from_utf8_lossy(&o.stdout).into_owned(), err)
}

/// Regression: `compare` renders each method once more with intensity
/// capture and refuses frames that capture changed. Scalar hybrid's captured
/// colours were quantised from `levels · (1/255)` instead of `levels`, so
/// rounding ties came out one level apart and the default 1024² teapot
/// failed with "capturing intensities changed the frame".
#[test]
fn compare_accepts_the_default_teapot_at_1024() {
    let (out, _) = compare("--size 1024 --repeat 1 --methods exact,hybrid:2 --json");
    assert!(out.contains("\"method\": \"hybrid\""), "{out}");
}

/// The JSON rows of `compare` on the sphere (n = 200, 64², 6 rounds) for
/// `--methods` and the arguments after it.
fn compare_rows(methods_and_more: &str) -> Vec<serde_json::Value> {
    let (out, _) = compare(&format!(
        "--figure sphere --n 200 --size 64 --repeat 6 --json --methods {methods_and_more}"
    ));
    serde_json::from_str(&out).unwrap()
}

/// The protocol's keys: every row has its times with an interval, the
/// rounds and the load; every row after the first of its backend has the
/// ratio against it with its interval; the errors sit beside.
#[test]
fn compare_json_rows_carry_the_protocols_figures() {
    let rows = compare_rows("phong,hybrid:8,null,floor,floor@spans --backend scalar,simd");
    assert_eq!(rows.len(), 10);
    for (i, r) in rows.iter().enumerate() {
        for k in [
            "median_ms",
            "min_ms",
            "ci_lo_ms",
            "ci_hi_ms",
            "rounds",
            "redone",
            "load",
            "capped",
            "pixels",
            "max_err",
            "share_over_1",
            "float_rmse",
            "flip_mean",
        ] {
            assert!(r.get(k).is_some(), "row {i} lacks {k}: {r}");
        }
        let t = |k: &str| r[k].as_f64().unwrap();
        assert!(t("min_ms") <= t("median_ms") && t("ci_lo_ms") <= t("median_ms"));
        assert!(t("median_ms") <= t("ci_hi_ms"));
        assert_eq!(r["rounds"], 6);
        let first_of_backend = i % 5 == 0;
        assert_eq!(r.get("ratio").is_none(), first_of_backend, "{r}");
        if !first_of_backend {
            assert!(
                t("ratio_lo") <= t("ratio") && t("ratio") <= t("ratio_hi"),
                "{r}"
            );
            assert_eq!(
                r["ratio_to"],
                format!("phong/{}", r["backend"].as_str().unwrap())
            );
        }
        // null draws nothing and the floors light nothing, so none has an
        // error against exact; the floors cover what every method covers.
        let unlit = ["null", "floor", "floor@spans"].contains(&r["method"].as_str().unwrap());
        assert_eq!(unlit, r["max_err"].is_null(), "{r}");
        assert_eq!(unlit, r["flip_mean"].is_null(), "{r}");
        if let Some(f) = r["flip_mean"].as_f64() {
            assert!((0.0..1.0).contains(&f), "{r}");
        }
        if r["method"] == "floor" || r["method"] == "floor@spans" {
            assert!(r["pixels"].as_u64().unwrap() > 1000, "{r}");
        }
    }
}

/// The rsqrt variant once spelled `exact` is `sqrt`: the old token is still
/// read, runs the same variant, and `compare` says on stderr how it is
/// spelled now; the new one runs without a note.
#[test]
fn the_former_spelling_of_the_sqrt_variant_is_read_with_a_note() {
    let run = |method: &str| {
        compare(&format!(
            "--figure sphere --n 100 --size 32 --repeat 1 --methods {method} --backend simd --json"
        ))
    };
    let (old, note) = run("hybrid:8@b4+exact");
    assert!(
        note.contains("'exact' in 'hybrid:8@b4+exact' is now spelled 'sqrt'"),
        "{note}"
    );
    assert!(old.contains("b4+triangle+sqrt"), "{old}");
    let (new, quiet) = run("hybrid:8@b4+sqrt");
    assert!(!quiet.contains("now spelled"), "{quiet}");
    assert!(new.contains("b4+triangle+sqrt"), "{new}");
}

/// Several thread counts in one run: every row at each count, the ratios
/// within each count, and the rows after the first count carry the speedup
/// over the same row at the first count, with its interval.
#[test]
fn compare_times_several_thread_counts_in_the_same_rounds() {
    let rows = compare_rows("flat,hybrid:8 --backend simd --threads 1,2");
    let got: Vec<(String, u64, bool, bool)> = rows
        .iter()
        .map(|r| {
            (
                r["method"].as_str().unwrap().to_string(),
                r["threads"].as_u64().unwrap(),
                r.get("ratio").is_some(),
                r.get("speedup").is_some(),
            )
        })
        .collect();
    let want = [
        ("flat", 1, false, false),
        ("hybrid", 1, true, false),
        ("flat", 2, false, true),
        ("hybrid", 2, true, true),
    ]
    .map(|(m, t, r, s)| (m.to_string(), t, r, s));
    assert_eq!(got, want);
    for r in rows.iter().filter(|r| r.get("speedup").is_some()) {
        let t = |k: &str| r[k].as_f64().unwrap();
        assert!(
            t("speedup_lo") <= t("speedup") && t("speedup") <= t("speedup_hi"),
            "{r}"
        );
    }
    // The same frame at every thread count.
    assert_eq!(rows[0]["max_err"], rows[2]["max_err"]);
}
