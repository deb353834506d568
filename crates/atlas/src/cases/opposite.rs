//! Case 2: opposite and near-opposite normals across a span.
//!
//! With `N1 = A` at pixel 0 and `N2 = −A` at pixel `2c`, the interpolated
//! normal `N(x) = A·(1 − x/c)` keeps the direction `A` up to `x = c`, is
//! the zero vector there, and is `−A` beyond: the true intensity is a step.
//! The paper's closed form `|N_i| = √((x2−i)² + (i−x1)² + 2(N1·N2)(x2−i)(i−x1))
//! / (x2−x1)` is `0/0` at `i = c`. Every method here normalises `N_i`
//! directly and treats `|N|² < 10⁻²⁴` as the zero vector (ambient light).
//!
//! `hybrid(L)` with `c` on a segment end lights that end with the zero
//! normal, so only the `L − 1` pixels before it lerp across the step: its
//! error is `step·k/L` at the `k`-th of them and zero elsewhere. Gouraud
//! lerps across the whole span.
//!
//! Near-opposite: `N2 = −A` turned by `ε` toward `P ⊥ A`. `N` then passes
//! the origin at a distance of about `ε/2`, and its direction swings from
//! `A` through `P` to `−A` within `Δx ≈ c·ε` pixels of the middle: a
//! feature of width `c·ε` that shrinks below a pixel, then below a sample.

use glam::{Quat, Vec3};
use segshade::seam::ScreenVertex;
use segshade::{Backend, Method};

use crate::cases::highlight::{lighting, tangent};
use crate::measure::{self, METHODS};
use crate::{Atlas, num};

/// Half the span: the zero crossing's pixel.
pub const C: u32 = 32;

/// The span from `a` at pixel 0 to `b` at pixel `2C` (`2C + 1` pixels).
pub fn span(lighting: &segshade::Lighting, a: Vec3, b: Vec3) -> segshade::seam::Span {
    measure::span_from(lighting, 2 * C + 1, a, (b - a) / (2 * C) as f32)
}

/// `−a` turned by `eps` radians toward `p`.
pub fn near_opposite(a: Vec3, p: Vec3, eps: f32) -> Vec3 {
    let axis = a.cross(p).normalize();
    Quat::from_axis_angle(axis, eps) * -a
}

/// Per pixel, `|method − exact|` in levels (largest channel).
pub fn span_errors(method: Method, backend: Backend, s: &segshade::seam::Span, n: f32) -> Vec<f64> {
    let lit = lighting(n);
    let exact = measure::shade_span(Method::Exact, Backend::Scalar, &lit, s);
    let got = measure::shade_span(method, backend, &lit, s);
    exact
        .iter()
        .zip(&got)
        .map(|(e, g)| ((*e - *g).abs().max_element() as f64) * 255.0)
        .collect()
}

/// The paper's closed-form length `|N_i|` for unit `n1`, `n2` on a span
/// `x1 .. x2`, evaluated in `f32` as written, and its radicand.
pub fn closed_form_f32(n1: Vec3, n2: Vec3, x1: f32, x2: f32, i: f32) -> (f32, f32) {
    let (a, b) = (x2 - i, i - x1);
    let rad = a * a + b * b + 2.0 * n1.dot(n2) * a * b;
    (rad.sqrt() / (x2 - x1), rad)
}

/// The unit normal from the closed form (`(N1·(x2−i) + N2·(i−x1)) / √rad`), in `f32`.
pub fn closed_form_unit(n1: Vec3, n2: Vec3, x1: f32, x2: f32, i: f32) -> Vec3 {
    let (_, rad) = closed_form_f32(n1, n2, x1, x2, i);
    (n1 * (x2 - i) + n2 * (i - x1)) / rad.sqrt()
}

/// The vertices of a `w × h` strip, normal `a` on its left edge and `b` on its right.
pub fn strip(w: f32, h: f32, a: Vec3, b: Vec3) -> (Vec<ScreenVertex>, Vec<[u32; 3]>) {
    let v = |x: f32, y: f32, n: Vec3| ScreenVertex { x, y, z: 0.5, n };
    (
        vec![v(0.0, 0.0, a), v(w, 0.0, b), v(w, h, b), v(0.0, h, a)],
        vec![[0, 1, 2], [0, 2, 3]],
    )
}

/// Writes case 2's figures and numbers.
pub fn generate(atlas: &mut Atlas) -> Result<(), String> {
    let lit = lighting(32.0);
    let (a, p) = (lit.h(), tangent(&lit));
    let s = span(&lit, a, -a);
    let shade = |n: Vec3| lit.shade_f64(n.as_dvec3());
    let step = (shade(a) - shade(-a)).abs().max_element() * 255.0;
    atlas.set("case2.step", num(step, 1));

    // Exactly opposite.
    let mut t = String::from(
        "| method | max error | pixels > 1 level | where | predicted |\n|---|---:|---:|---|---|\n",
    );
    for (m, b) in measure::pairs(&METHODS) {
        if m == Method::Exact {
            continue;
        }
        let e = span_errors(m, b, &s, 32.0);
        let bad: Vec<usize> = (0..e.len()).filter(|&i| e[i] > 1.0).collect();
        let max = e.iter().copied().fold(0.0, f64::max);
        let predicted = match m {
            Method::Hybrid(l) => format!(
                "{} at pixel {}, only pixels {}..{}",
                num(step * (l - 1) as f64 / l as f64, 1),
                C - l + 1,
                C - l + 1,
                C - 1
            ),
            Method::Phong => "0 (same normals)".into(),
            _ => "about step/2 mid-span".into(),
        };
        let place = match (bad.first(), bad.last()) {
            (Some(a), Some(b)) => format!("{a}..{b}"),
            _ => "—".into(),
        };
        t += &format!(
            "| {} | {} | {} | {place} | {predicted} |\n",
            crate::label(m, b),
            num(max, 2),
            bad.len()
        );
    }
    atlas.set("case2.opposite", t);

    // Near-opposite: the feature's width and each method's error.
    let mut t =
        String::from("| ε (rad) | feature width c·ε (px) | exact's peak in the span (blue) |");
    let shown = [
        Method::Phong,
        Method::Gouraud,
        Method::Hybrid(2),
        Method::Hybrid(8),
        Method::Hybrid(16),
    ];
    for m in shown {
        t += &format!(" {m} max error |");
    }
    t += "\n|---:|---:|---:|";
    t += &"---:|".repeat(shown.len());
    t += "\n";
    for eps in [1.0f32, 0.3, 0.1, 0.03, 0.01, 0.001] {
        let s = span(&lit, a, near_opposite(a, p, eps));
        let exact = measure::shade_span(Method::Exact, Backend::Scalar, &lit, &s);
        let peak = exact.iter().map(|c| c.z).fold(0.0, f32::max) * 255.0;
        t += &format!(
            "| {eps} | {} | {} |",
            num((C as f32 * eps) as f64, 2),
            num(peak as f64, 1)
        );
        for m in shown {
            let e = span_errors(m, Backend::Scalar, &s, 32.0);
            t += &format!(" {} |", num(e.iter().copied().fold(0.0, f64::max), 1));
        }
        t += "\n";
    }
    atlas.set("case2.near", t);

    // The paper's closed form in f32 at the midpoint.
    let mut t = String::from(
        "| ε (rad) | 1 + N1·N2 (f64) | radicand f32 | radicand exact | closed-form unit normal f32 | its length |\n|---:|---:|---:|---:|---|---:|\n",
    );
    let (x1, x2, i) = (0.0, (2 * C) as f32, C as f32);
    let mut first_nan = None;
    for eps in [1e-1f32, 1e-2, 1e-3, 3e-4, 1e-4, 0.0] {
        let n2 = if eps == 0.0 {
            -a
        } else {
            near_opposite(a, p, eps)
        };
        let (_, rad) = closed_form_f32(a, n2, x1, x2, i);
        let d = 1.0 + a.as_dvec3().dot(n2.as_dvec3());
        let exact_rad = 2.0 * (C as f64).powi(2) * d;
        let u = closed_form_unit(a, n2, x1, x2, i);
        if eps == 1e-3 {
            atlas.set(
                "case2.off1e3",
                format!("{:.0}%", 100.0 * (u.length() - 1.0).abs()),
            );
        }
        if !u.is_finite() && first_nan.is_none() {
            first_nan = Some(eps);
        }
        t += &format!(
            "| {eps} | {d:.3e} | {rad:.4e} | {exact_rad:.4e} | ({}, {}, {}) | {} |\n",
            num(u.x as f64, 3),
            num(u.y as f64, 3),
            num(u.z as f64, 3),
            num(u.length() as f64, 4)
        );
    }
    atlas.set("case2.closed", t);
    atlas.set("case2.nan", format!("{}", first_nan.unwrap_or(0.0)));

    // Strips: exactly opposite, and near-opposite with a narrow ridge.
    let mut g = String::new();
    for (name, b, eps) in [
        ("case2-opposite", -a, 0.0),
        ("case2-near", near_opposite(a, p, 0.05), 0.05),
    ] {
        let (verts, tris) = strip(256.0, 48.0, a, b);
        let runs = measure::draw_all((256, 48), &verts, &tris, &lit, &METHODS);
        g += &format!(
            "\n**{}** (right-hand normal {}):\n\n{}\n{}",
            if eps == 0.0 {
                "Exactly opposite"
            } else {
                "Near-opposite, ε = 0.05"
            },
            if eps == 0.0 {
                "−A".to_string()
            } else {
                "−A turned by 0.05 rad".to_string()
            },
            measure::error_table(&runs),
            atlas.gallery(name, &runs, 64.0, None, 1)?
        );
    }
    atlas.set("case2.strips", g);
    Ok(())
}
