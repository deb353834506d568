//! Derived error bounds, in intensity units (1.0 = 255 levels), of the
//! `f32` methods against [`crate::Exact`] on the same span. The property
//! tests of every backend check against these; `docs/method.md` derives them.
//!
//! Notation: along a span the interpolated normal is `N(t) = n + dn·t`
//! (`t` in pixels), `r(t) = |N(t)|`, `u = N/r` the unit normal. For the
//! lighting `I = A + D·max(0, u·L) + S·max(0, u·H)^s` (clamped to `[0, 1]`):
//!
//! - `|u'| ≤ |dn|/r` and `|u''| ≤ 3|dn|²/r²` (from `u' = dn_⊥/r` and
//!   `u'' = −(2u'·r' + u·r'')/r` with `|r'| ≤ |dn|`, `r'' = |dn_⊥|²/r`);
//! - `u' ⊥ u`, so `|u'·H| ≤ |u'|·√(1 − x²)` with `x = u·H`: the specular
//!   lobe's slope vanishes at its peak;
//! - where `I` is smooth,
//!   `|I''| ≤ D|u''| + S(s(s−1)·max x^{s−2}(1 − x²)·|u'|² + s·max x^{s−1}·|u''|)`,
//!   the maxima over the range of `x` on the interval;
//! - everywhere, `|I'| ≤ K = (D + S·s·max x^{s−1}√(1 − x²))·|u'|`.
//!
//! Linear interpolation over a segment of `h` pixels errs by at most
//! `h²/8·max|I''|` where `I` is smooth, and by at most `K·h/2` in any case
//! (a clamp's kink — `u·L` or `u·H` crossing 0, or `I` crossing 1 — can lie
//! inside the segment). The bound used is the smaller one that applies.

use glam::DVec3;
use segshade_raster::Span;
use segshade_scene::Lighting;

/// `f32` unit roundoff, `2^-24`.
const U: f64 = f32::EPSILON as f64 / 2.0;

/// Shape of `N(t)` over `t ∈ [a, b]` of a span.
struct Interval {
    /// Smallest `|N(t)|`.
    r_min: f64,
    /// `|dn|`.
    dn: f64,
    /// Largest `|n| + |dn|·t`, the scale of the `f32` rounding of `N`.
    scale: f64,
    /// Exact `u·L` and `u·H` at both ends.
    ends: [[f64; 2]; 2],
}

fn interval(lit: &Lighting, span: &Span, a: f64, b: f64) -> Interval {
    let (n, dn) = (span.n.as_dvec3(), span.dn.as_dvec3());
    let d2 = dn.length_squared();
    let t_star = if d2 > 0.0 {
        (-n.dot(dn) / d2).clamp(a, b)
    } else {
        a
    };
    let r_min = [a, b, t_star]
        .iter()
        .map(|&t| (n + dn * t).length())
        .fold(f64::INFINITY, f64::min);
    let (l, h) = (lit.l().as_dvec3(), lit.h().as_dvec3());
    let unit = |t: f64| {
        let v = n + dn * t;
        let len = v.length();
        if len > 0.0 { v / len } else { DVec3::ZERO }
    };
    let ends = [a, b].map(|t| [unit(t).dot(l), unit(t).dot(h)]);
    Interval {
        r_min,
        dn: d2.sqrt(),
        scale: n.length() + d2.sqrt() * b.abs().max(a.abs()),
        ends,
    }
}

/// Bound on the error of one `f32` Phong evaluation at a point of the
/// interval (rounding of `n + dn·t`, of the normalisation, of the dots and
/// of the power), plus the specular cut-off.
fn phong_rounding(lit: &Lighting, iv: &Interval, x_max: f64) -> f64 {
    let m = lit.material();
    let (d, s, ks) = (
        (m.kd * m.color.max_element()) as f64,
        m.shininess as f64,
        m.ks as f64,
    );
    // |N_f32 − N| ≤ 2u(|n| + |dn|t); normalising a perturbed vector moves the
    // direction by at most twice the relative perturbation, plus the
    // normalisation's and the dot products' own rounding.
    let dx = 2.0 * 2.0 * U * iv.scale / iv.r_min + 16.0 * U;
    let x = x_max.clamp(0.0, 1.0);
    d * dx + ks * (s * x.powf(s - 1.0) * dx + (s + 12.0) * U) + 8.0 * U + ks * 1e-7
}

/// Whether `I` may have a kink on the interval, and the range of `u·H`,
/// given that `u·L` and `u·H` stay within `slack` of their endpoints' range.
fn kinks(lit: &Lighting, iv: &Interval, slack: f64) -> (bool, f64, f64) {
    let m = lit.material();
    let range = |k: usize| {
        let (a, b) = (iv.ends[0][k], iv.ends[1][k]);
        (a.min(b) - slack, a.max(b) + slack)
    };
    let (dl, dh) = (range(0), range(1));
    let crosses = |r: (f64, f64)| r.0 <= 0.0 && r.1 >= 0.0;
    // The unclamped intensity's range per channel; a kink where it crosses 1.
    let s = m.shininess as f64;
    let hi_spec = m.ks as f64 * dh.1.clamp(0.0, 1.0).powf(s);
    let lo_spec = m.ks as f64 * dh.0.clamp(0.0, 1.0).powf(s);
    let saturates = (0..3).any(|c| {
        let (a, d) = ((m.ka * m.color[c]) as f64, (m.kd * m.color[c]) as f64);
        let lo = a + d * dl.0.max(0.0) + lo_spec;
        let hi = a + d * dl.1.clamp(0.0, 1.0) + hi_spec;
        lo <= 1.0 && hi >= 1.0
    });
    (crosses(dl) || crosses(dh) || saturates, dh.0, dh.1.min(1.0))
}

/// The largest value of `f` on `[lo, hi]`, for a function whose only
/// interior maximum can be at `peak`.
fn max_on(lo: f64, hi: f64, f: impl Fn(f64) -> f64, peak: f64) -> f64 {
    let mut m = f(lo).max(f(hi));
    if lo < peak && peak < hi {
        m = m.max(f(peak));
    }
    if m.is_nan() { f64::INFINITY } else { m }
}

/// Bound on `|phong − exact|` at pixel `i` of `span`, per channel.
pub fn phong(lit: &Lighting, span: &Span, i: usize) -> f64 {
    let iv = interval(lit, span, i as f64, i as f64);
    if iv.r_min.is_nan() || iv.r_min <= 1e-6 {
        return 1.0; // A (nearly) zero normal: its direction is noise.
    }
    let x_max = iv.ends[0][1].max(iv.ends[1][1]);
    phong_rounding(lit, &iv, x_max)
}

/// Bound on `|hybrid − exact|` for the pixels of the segment from pixel `a`
/// to pixel `b` of `span` (interpolation plus the endpoints' rounding).
pub fn hybrid_segment(lit: &Lighting, span: &Span, a: usize, b: usize) -> f64 {
    let h = (b - a) as f64;
    let iv = interval(lit, span, a as f64, b as f64);
    if iv.r_min.is_nan() || iv.r_min <= 1e-6 {
        return 1.0;
    }
    let m = lit.material();
    let (d, s, ks) = (
        (m.kd * m.color.max_element()) as f64,
        m.shininess as f64,
        m.ks as f64,
    );
    let u1 = iv.dn / iv.r_min;
    let u2 = 3.0 * iv.dn * iv.dn / (iv.r_min * iv.r_min);
    // u·V is Lipschitz with constant |u'| ≤ u1, so on [a, b] it stays within
    // h/2·u1 of its endpoints' range.
    let (kink, x_lo, x_max) = kinks(lit, &iv, h / 2.0 * u1);
    let (lo, hi) = (x_lo.clamp(0.0, 1.0), x_max.clamp(0.0, 1.0));
    let slope = max_on(
        lo,
        hi,
        |x| x.powf(s - 1.0) * (1.0 - x * x).max(0.0).sqrt(),
        ((s - 1.0) / s).sqrt(),
    );
    let k = (d + ks * s * slope) * u1;
    let lipschitz = k * h / 2.0;
    let interp = if kink {
        lipschitz
    } else {
        // Without a kink the range of u·H lies on one side of 0; where it
        // is below 0 the specular term is identically 0.
        let curve = if hi <= 0.0 {
            0.0
        } else {
            let peak = ((s - 2.0) / s).max(0.0).sqrt();
            s * (s - 1.0) * max_on(lo, hi, |x| x.powf(s - 2.0) * (1.0 - x * x), peak)
        };
        let i2 = d * u2 + ks * (curve * u1 * u1 + s * hi.powf(s - 1.0) * u2);
        (h * h / 8.0 * i2).min(lipschitz)
    };
    interp + fill_rounding_of(lit, &iv, x_max)
}

/// The endpoints are f32 Phong values, and the fill adds a few roundings
/// of values up to 255 levels.
fn fill_rounding_of(lit: &Lighting, iv: &Interval, x_max: f64) -> f64 {
    phong_rounding(lit, iv, x_max) + 8.0 * U
}

/// Bound on what the `f32` arithmetic adds to the interpolation error of a
/// fill between pixels `a` and `b` of `span` (the endpoints' Phong
/// rounding and the fill's own, as in [`hybrid_segment`]); 1 where the
/// normal's direction is noise (`|N| ≤ 1e-6` on the segment). The adaptive
/// method's error is at most its budget plus this (docs/method.md §3.7).
pub fn fill_rounding(lit: &Lighting, span: &Span, a: usize, b: usize) -> f64 {
    let iv = interval(lit, span, a as f64, b as f64);
    if iv.r_min.is_nan() || iv.r_min <= 1e-6 {
        return 1.0;
    }
    // u·H on the segment is at most its largest value at the ends plus
    // h/2·|u'| (Lipschitz), as in `hybrid_segment`.
    let h = (b - a) as f64;
    let (_, _, x_max) = kinks(lit, &iv, h / 2.0 * iv.dn / iv.r_min);
    fill_rounding_of(lit, &iv, x_max)
}
