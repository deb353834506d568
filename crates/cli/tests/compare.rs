//! `segshade compare` end to end.

use std::process::Command;

/// Regression: `compare` renders each method once more with intensity
/// capture and refuses frames that capture changed. Scalar hybrid's captured
/// colours were quantised from `levels · (1/255)` instead of `levels`, so
/// rounding ties came out one level apart and the default 1024² teapot
/// failed with "capturing intensities changed the frame".
#[test]
fn compare_accepts_the_default_teapot_at_1024() {
    let o = Command::new(env!("CARGO_BIN_EXE_segshade"))
        .args([
            "compare",
            "--size",
            "1024",
            "--repeat",
            "1",
            "--methods",
            "exact,hybrid:2",
            "--json",
        ])
        .output()
        .expect("run the segshade binary");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "stderr: {err}");
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("\"method\": \"hybrid\""), "{out}");
}
