//! Case 7: temporal flicker — a figure turning by small steps.
//!
//! The teapot turns about `y` by a small angle per frame ([`Scene::model`]).
//! For each method `m` and frame `t`, over the pixels covered in frames
//! `t − 1` and `t`:
//!
//! - the frame-to-frame change `D_m(t)`: mean `|I_m(t) − I_m(t − 1)|`;
//! - the excess over exact, `X_m(t) = D_m(t) − D_exact(t)`: how much more
//!   (or less) the method's image changes than the truth's;
//! - the flicker `F_m(t)`: RMS of `ΔI_m − ΔI_exact`, the part of the
//!   change that is not the motion — the change of the error pattern
//!   `e_m(t) − e_m(t − 1)` itself.
//!
//! all in 8-bit levels (float intensities). Theory: `F ≤ E(t) + E(t − 1)`
//! (RMS errors of the two frames) always; `F ≈ 0` when the error pattern
//! moves with the surface, `F ≈ √2·E` when it decorrelates between frames.
//! Gouraud's error is tied to the vertices, which move with the surface;
//! hybrid's segments are anchored to each span's start and step `L`
//! pixels in screen space, so as the triangle turns they slide over the
//! surface and the error pattern crawls.

use glam::Mat3;
use segshade::{Backend, Frame, Method, Scene};

use crate::measure::{self, METHODS};
use crate::plot::{self, Labels, Series};
use crate::{Atlas, num};

/// Per method: the per-frame change, excess and flicker, and the RMS error.
#[derive(Clone, Debug)]
pub struct Motion {
    /// The method.
    pub method: Method,
    /// The backend.
    pub backend: Backend,
    /// `D_m(t)` for `t = 1 .. frames`.
    pub change: Vec<f64>,
    /// `X_m(t)`.
    pub excess: Vec<f64>,
    /// `F_m(t)`.
    pub flicker: Vec<f64>,
    /// RMS error against exact at each frame `t = 0 .. frames`.
    pub error: Vec<f64>,
}

fn intensity(f: &Frame) -> &[glam::Vec3] {
    f.intensity.as_deref().expect("captured")
}

/// Turns `scene` by `step` radians per frame for `frames` frames and
/// measures every method's motion.
pub fn measure(scene: &Scene, step: f32, frames: usize) -> Vec<Motion> {
    let pairs = measure::pairs(&METHODS);
    let mut out: Vec<Motion> = pairs
        .iter()
        .map(|&(method, backend)| Motion {
            method,
            backend,
            change: Vec::new(),
            excess: Vec::new(),
            flicker: Vec::new(),
            error: Vec::new(),
        })
        .collect();
    let mut prev: Option<Vec<measure::Run>> = None;
    for t in 0..=frames {
        let mut s = scene.clone();
        s.model = Mat3::from_rotation_y(step * t as f32);
        let runs = measure::render_all(&s, &METHODS);
        let truth = measure::truth(&runs).clone();
        for (k, r) in runs.iter().enumerate() {
            let e = measure::score(r, &truth).float.unwrap_or_default();
            out[k].error.push(e.rmse);
        }
        if let Some(p) = &prev {
            let pt = measure::truth(p);
            let (et0, et1) = (intensity(pt), intensity(&truth));
            let both: Vec<usize> = (0..truth.color.len())
                .filter(|&i| truth.covered(i) && pt.covered(i))
                .collect();
            let n = both.len().max(1) as f64;
            let de: f64 = both
                .iter()
                .map(|&i| ((et1[i] - et0[i]).abs().element_sum() as f64) / 3.0)
                .sum::<f64>()
                / n
                * 255.0;
            for (k, r) in runs.iter().enumerate() {
                let (a0, a1) = (intensity(&p[k].frame), intensity(&r.frame));
                let dm: f64 = both
                    .iter()
                    .map(|&i| ((a1[i] - a0[i]).abs().element_sum() as f64) / 3.0)
                    .sum::<f64>()
                    / n
                    * 255.0;
                let f2: f64 = both
                    .iter()
                    .map(|&i| {
                        let d = ((a1[i] - a0[i]) - (et1[i] - et0[i])).as_dvec3() * 255.0;
                        d.length_squared() / 3.0
                    })
                    .sum::<f64>()
                    / n;
                out[k].change.push(dm);
                out[k].excess.push(dm - de);
                out[k].flicker.push(f2.sqrt());
            }
        }
        prev = Some(runs);
    }
    out
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

fn max(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}

/// Writes case 7's figures and numbers.
pub fn generate(atlas: &mut Atlas) -> Result<(), String> {
    let (step_deg, frames) = (0.5f32, 72usize);
    let scene = Scene::new(&segshade::Figure::Teapot.mesh(1000), 256, 32.0).unwrap();
    let motion = measure(&scene, step_deg.to_radians(), frames);
    let mut t = String::from(
        "| method | mean change D | mean excess X | max abs X | mean flicker F | max F | mean RMS error E | F / E |\n|---|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for m in &motion {
        let label = if m.backend == Backend::Scalar {
            m.method.to_string()
        } else {
            format!("{}/{}", m.method, m.backend)
        };
        let e = mean(&m.error);
        t += &format!(
            "| {label} | {} | {} | {} | {} | {} | {} | {} |\n",
            num(mean(&m.change), 3),
            num(mean(&m.excess), 3),
            num(m.excess.iter().map(|x| x.abs()).fold(0.0, f64::max), 3),
            num(mean(&m.flicker), 3),
            num(max(&m.flicker), 3),
            num(e, 3),
            if e > 0.01 {
                num(mean(&m.flicker) / e, 2)
            } else {
                "—".into()
            }
        );
    }
    atlas.set("case7.table", t);
    let find = |m: Method| {
        motion
            .iter()
            .find(|x| x.method == m && x.backend == Backend::Scalar)
    };
    let ratio = |x: &Motion| mean(&x.flicker) / mean(&x.error).max(1e-12);
    let hybrids: Vec<&Motion> = motion
        .iter()
        .filter(|m| matches!(m.method, Method::Hybrid(_)))
        .collect();
    let fe: Vec<f64> = hybrids.iter().map(|m| ratio(m)).collect();
    atlas.set(
        "case7.fe_hybrid",
        format!(
            "{} to {}",
            num(fe.iter().copied().fold(f64::INFINITY, f64::min), 2),
            num(fe.iter().copied().fold(0.0, f64::max), 2)
        ),
    );
    if let Some(g) = find(Method::Gouraud) {
        atlas.set("case7.fe_gouraud", num(ratio(g), 2));
        let e: Vec<f64> = hybrids
            .iter()
            .map(|m| mean(&g.error) / mean(&m.error))
            .collect();
        atlas.set(
            "case7.smaller",
            format!(
                "{} to {}",
                num(e.iter().copied().fold(f64::INFINITY, f64::min), 1),
                num(e.iter().copied().fold(0.0, f64::max), 1)
            ),
        );
    }
    atlas.set("case7.setup", format!("{frames} steps of {step_deg}°"));
    for (key, title, pick) in [
        (
            "case7.excess",
            "Frame-to-frame change minus exact's, X_m(t)",
            0,
        ),
        (
            "case7.flicker",
            "Flicker F_m(t): RMS of the change not explained by the motion",
            1,
        ),
    ] {
        let series: Vec<Series> = motion
            .iter()
            .filter(|m| m.method != Method::Exact && m.backend == Backend::Scalar)
            .enumerate()
            .map(|(i, m)| Series {
                name: m.method.to_string(),
                points: (if pick == 0 { &m.excess } else { &m.flicker })
                    .iter()
                    .enumerate()
                    .map(|(t, v)| ((t + 1) as f64, *v))
                    .collect(),
                color: i + 1,
                markers: false,
            })
            .collect();
        let (path, link) = atlas.path(&format!("{}.svg", key.replace('.', "-")));
        plot::line_chart(
            &path,
            Labels {
                title,
                x: "frame",
                y: "8-bit levels",
            },
            &series,
        )?;
        atlas.written(&path);
        atlas.set(key, format!("![{title}]({link})"));
    }
    Ok(())
}
