//! A cost model of frame time, fitted per figure and backend to the
//! protocol's Table 1 cells of both readings (docs/report.md):
//!
//! `T = c₀ + c_A·A + c_T·tris + c_S·spans + c_P·P_phong + c_F·P_fill + c_E·E + c_PS·spans_phong + c_HS·spans_hybrid`
//!
//! with `A` the image's pixels (clearing), `tris` the mesh's triangles
//! (transform, setup), `spans` the spans drawn, `P_phong` the covered pixels
//! of a Phong frame (each lit), `P_fill` those of a hybrid frame (each
//! interpolated), `E` the points a hybrid frame lights, and `spans_phong`,
//! `spans_hybrid` the spans again for a Phong and for a hybrid frame: what
//! shading a span costs beyond generating it (its set-up and last, partial
//! vector). The two methods get a per-span term each because their spans
//! cost differently: a SIMD hybrid span collects its endpoints into the
//! triangle's batches and sets up its segments, ~200 instructions of glue,
//! against little for a Phong span (docs/method.md §4.3); with one shared
//! term, fitted to the timings of revision `b38f777`, the SIMD fits'
//! worst cells were off by 12.1–13.3 %; with two, by 8.1–9.5 %.
//! `null` frames (shading nothing) have only the first four terms. The
//! fit minimises the squared *relative* error, so every cell counts alike.
//!
//! For the SIMD backend, `P_phong` and `P_fill` count 8-pixel vectors
//! instead of pixels ([`vectors`]: a span of `w` pixels is `⌈w/8⌉` of
//! them), since that is the unit its fills and its per-pixel lighting work
//! in.
//!
//! An approximation, stated: `P` is the frame's shaded-pixel count
//! (`RenderStats::pixels`, overdraw included), while Phong lights only the
//! pixels that pass the depth test when drawn, and `null` does no depth
//! test at all; the depth test's cost and the overdraw's lighting are thus
//! folded into `c_P` and `c_F`.

// Index loops read as the linear algebra they are.
#![allow(clippy::needless_range_loop)]

use segshade::{Backend, Method};

use crate::protocol::Group;

/// Names of the model's terms, in coefficient order.
pub const TERMS: [&str; 9] = [
    "fixed",
    "per image pixel",
    "per triangle",
    "per span",
    "per Phong pixel",
    "per hybrid fill pixel",
    "per lit endpoint",
    "per Phong span",
    "per hybrid span",
];

/// Number of terms.
const K: usize = TERMS.len();

/// One cell the model is fitted to.
#[derive(Clone, Debug)]
pub struct Sample {
    /// `figure/reading/n/method`.
    pub name: String,
    /// The terms' counts.
    pub x: [f64; K],
    /// The measured value: median frame time in ms (or, for a model of
    /// instructions, the instructions per frame).
    pub ms: f64,
}

/// A fitted model and how well it predicts its cells.
#[derive(Clone, Debug)]
pub struct Fit {
    /// Coefficients, ms per unit of each term.
    pub c: [f64; K],
    /// Per cell: name, measured ms, predicted ms.
    pub cells: Vec<(String, f64, f64)>,
}

impl Fit {
    /// The largest relative error of a prediction, and its cell.
    pub fn worst(&self) -> (f64, &str) {
        self.cells
            .iter()
            .map(|(n, t, p)| ((p - t).abs() / t, n.as_str()))
            .fold((0.0, ""), |a, b| if b.0 > a.0 { b } else { a })
    }
}

/// The samples of `backend` in `groups`, valued by their median frame
/// time (null frames included for both backends: the same shader runs on
/// either).
pub fn samples(groups: &[Group], backend: Backend) -> Vec<Sample> {
    samples_of(groups, backend, |g, m, b| {
        g.timing(m, b).map(|t| t.median_ms)
    })
}

/// The samples of `backend` in `groups`, each valued by `value(group,
/// method, backend)` (a time, or an instruction count), where it has one.
pub fn samples_of(
    groups: &[Group],
    backend: Backend,
    value: impl Fn(&Group, Method, Backend) -> Option<f64>,
) -> Vec<Sample> {
    let mut out = Vec::new();
    for g in groups {
        let area = g.size as f64 * g.size as f64;
        let spans: f64 = g.widths.iter().skip(1).sum::<u64>() as f64;
        // The SIMD backend shades a span in 8-pixel vectors (the last one
        // partly masked), so its per-pixel terms count vectors: a span of
        // `w` pixels costs ⌈w/8⌉, which is w/8 on wide spans and 1 on the
        // narrow spans of small images and fine meshes.
        let pixels = match backend {
            Backend::Scalar => g.stats.pixels as f64,
            Backend::Simd(_) => vectors(&g.widths) as f64,
        };
        let base = [1.0, area, g.triangles as f64, spans];
        let mut push = |m: Method, b: Backend, rest: [f64; 3]| {
            if let Some(v) = value(g, m, b) {
                let mut x = [0.0; K];
                x[..4].copy_from_slice(&base);
                x[4..7].copy_from_slice(&rest);
                // What shading a span costs beyond generating it (its
                // set-up, its last vector), one term per method.
                match m {
                    Method::Phong => x[7] = spans,
                    Method::Hybrid(_) => x[8] = spans,
                    _ => {}
                }
                out.push(Sample {
                    name: format!("{}/{}/{}/{m}", g.figure, g.reading.name(), g.n),
                    x,
                    ms: v,
                });
            }
        };
        push(Method::Null, Backend::Scalar, [0.0; 3]);
        push(Method::Phong, backend, [pixels, 0.0, 0.0]);
        for l in crate::table1::SEGMENTS {
            push(
                Method::Hybrid(l),
                backend,
                [0.0, pixels, g.lit_points(l) as f64],
            );
        }
    }
    out
}

/// The 8-pixel vectors that cover spans of these widths (`widths[w]`
/// spans of `w` pixels): `Σ widths[w]·⌈w/8⌉`.
pub fn vectors(widths: &[u64]) -> u64 {
    widths
        .iter()
        .enumerate()
        .map(|(w, &k)| k * (w as u64).div_ceil(8))
        .sum()
}

/// Least squares on the relative error; `None` when the samples cannot
/// determine the terms.
pub fn fit(samples: &[Sample]) -> Option<Fit> {
    // Columns scaled to unit size so that the normal equations stay well
    // conditioned; a tiny ridge keeps unobserved terms at zero.
    let mut scale = [0.0f64; K];
    for s in samples {
        for k in 0..K {
            scale[k] = scale[k].max(s.x[k] / s.ms);
        }
    }
    let mut a = [[0.0f64; K]; K];
    let mut b = [0.0f64; K];
    for s in samples {
        let row: Vec<f64> = (0..K)
            .map(|k| {
                if scale[k] > 0.0 {
                    s.x[k] / s.ms / scale[k]
                } else {
                    0.0
                }
            })
            .collect();
        for i in 0..K {
            for j in 0..K {
                a[i][j] += row[i] * row[j];
            }
            b[i] += row[i];
        }
    }
    for (i, r) in a.iter_mut().enumerate() {
        r[i] += 1e-9;
    }
    let y = solve(a, b)?;
    let mut c = [0.0; K];
    for k in 0..K {
        c[k] = if scale[k] > 0.0 { y[k] / scale[k] } else { 0.0 };
    }
    let cells = samples
        .iter()
        .map(|s| {
            let p: f64 = c.iter().zip(&s.x).map(|(c, x)| c * x).sum();
            (s.name.clone(), s.ms, p)
        })
        .collect();
    Some(Fit { c, cells })
}

/// Gaussian elimination with partial pivoting.
fn solve<const K: usize>(mut a: [[f64; K]; K], mut b: [f64; K]) -> Option<[f64; K]> {
    for col in 0..K {
        let p = (col..K).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[p][col].abs() < 1e-300 {
            return None;
        }
        a.swap(col, p);
        b.swap(col, p);
        for r in col + 1..K {
            let f = a[r][col] / a[col][col];
            for k in col..K {
                a[r][k] -= f * a[col][k];
            }
            b[r] -= f * b[col];
        }
    }
    let mut x = [0.0; K];
    for r in (0..K).rev() {
        let s: f64 = (r + 1..K).map(|k| a[r][k] * x[k]).sum();
        x[r] = (b[r] - s) / a[r][r];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// `1/R(L) = a + b/L` fitted by least squares to ratios `R` at segment
/// lengths `L`: `b` is what lighting one endpoint per `L` pixels costs as a
/// share of a Phong frame, `a` the rest of a hybrid frame as that share
/// (fixed costs, fill) — the reading of a Table 1 row by the simplest model.
pub fn inverse_fit(ls: &[u32], ratios: &[f64]) -> (f64, f64) {
    let n = ls.len() as f64;
    let xs: Vec<f64> = ls.iter().map(|&l| 1.0 / l as f64).collect();
    let ys: Vec<f64> = ratios.iter().map(|r| 1.0 / r).collect();
    let (mx, my) = (xs.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
    let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = xs.iter().map(|x| (x - mx).powi(2)).sum();
    let b = sxy / sxx;
    (my - b * mx, b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_model_that_generated_the_data_is_recovered() {
        let truth = [0.5, 2e-7, 1e-4, 5e-5, 1.5e-5, 3e-6, 1.4e-5, 2e-5, 4e-5];
        let mut samples = Vec::new();
        let mut k = 0u64;
        for area in [2500.0f64, 250_000.0, 1_048_576.0] {
            for tris in [50.0, 500.0, 1000.0] {
                let spans = tris * 3.0 + area.sqrt();
                let px = area * 0.6;
                for kind in 0..6 {
                    let mut x = [1.0, area, tris, spans, 0.0, 0.0, 0.0, 0.0, 0.0];
                    match kind {
                        0 => {}
                        1 => {
                            x[4] = px;
                            x[7] = spans;
                        }
                        l => {
                            x[5] = px;
                            x[6] = px / (1 << (l - 1)) as f64 + spans;
                            x[8] = spans;
                        }
                    }
                    let ms: f64 = truth.iter().zip(&x).map(|(c, x)| c * x).sum();
                    k += 1;
                    samples.push(Sample {
                        name: k.to_string(),
                        x,
                        ms,
                    });
                }
            }
        }
        let f = fit(&samples).unwrap();
        for (c, t) in f.c.iter().zip(&truth) {
            assert!((c - t).abs() <= 1e-6 * t.abs() + 1e-12, "{:?}", f.c);
        }
        assert!(f.worst().0 < 1e-9);
    }

    #[test]
    fn vectors_round_each_span_up_to_whole_vectors() {
        // Widths 1, 8, 9 and 17: one span each, 1 + 1 + 2 + 3 vectors.
        let mut w = vec![0u64; 18];
        for i in [1, 8, 9, 17] {
            w[i] = 1;
        }
        assert_eq!(vectors(&w), 7);
        w[8] = 3;
        assert_eq!(vectors(&w), 9);
    }

    #[test]
    fn the_inverse_fit_reads_the_papers_sphere_row() {
        // The paper's sphere at n = 1000: 1.76, 2.08, 2.38, 2.64.
        let (a, b) = inverse_fit(&[2, 4, 8, 16], &[1.76, 2.08, 2.38, 2.64]);
        assert!((b - 0.43).abs() < 0.02, "{b}");
        assert!((a - 0.35).abs() < 0.03, "{a}");
    }
}
