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

/// Bound on `|phong − exact|` at pixel `i` of `span` under a local
/// lighting (a point light or a local viewer, `docs/method.md` §3.11):
/// [`local`] for the one `f32` side.
pub fn phong_local(lit: &Lighting, span: &Span, i: usize) -> f64 {
    local(lit, span, i, 0.0, 1.0)
}

/// Bound, per channel, on how far an `f32` lighting of pixel `i` of `span`
/// under a local lighting may be from the exact one (`sides = 1`), or two
/// `f32` lightings from each other (`sides = 2`: a SIMD twin against the
/// scalar one), when each normalisation has a relative error of at most
/// `eps` beyond its `f32` rounding (`docs/method.md` §3.11).
///
/// With `u = 2^-24`: each normalisation errs by `e = eps + 8u` in length;
/// `N`'s own rounding turns it by `e_N = 4u·scale/r` (as in the
/// directional bound); the world position `p` errs by `δp`
/// ([`position_error`], per side), which turns `L = P − p` by
/// `δ_L = 2(δp + 2u(|P| + |p|))/|P − p|` and `V = eye − p` likewise. Then
/// `|δ(N̂·L̂)| ≤ 2e + e_N + δ_L + 4u`, and `H = normalize(L̂ + V̂)`, whose
/// direction a change `δ` of `L̂` or `V̂` moves by at most `δ/cos(θ/2)`
/// (`θ` the angle between them, `|L̂ + V̂| = 2cos(θ/2)`), gives
/// `|δ(N̂·Ĥ)| ≤ 2e + e_N + 4u + (2e + δ_L + δ_V)/cos(θ/2)`. A channel then moves by at most
/// `kd·C_max·δ(N̂·L̂) + ks·((1 + δ(N̂·Ĥ))^s − 1)` (the power's slope is
/// largest at 1) plus the power's rounding and the specular cut-off.
/// Where `p` is not finite, `N` or `L̂ + V̂` (nearly) vanishes, the bound is 1.
pub fn local(lit: &Lighting, span: &Span, i: usize, eps: f64, sides: f64) -> f64 {
    let t = i as f64;
    let (n, dn) = (span.n.as_dvec3(), span.dn.as_dvec3());
    let sp = span.screen_at_f64(i);
    // normal_at and depth_at: one product and one sum each, each rounded.
    let n_err = 2.0 * U * (n.length() + dn.length() * t);
    let dz = 2.0 * U * (span.z.abs() as f64 + (span.dz as f64 * t).abs());
    local_at(lit, n + dn * t, n_err, sp, dz, eps, sides)
}

/// [`local`] at any point of a triangle's plane: the exact normal `n`
/// there, the bound `n_err` on its `f32` value's error, the exact screen
/// point `sp` and the bound `dz` on its `f32` depth's error — for a coarse
/// sample off the span (`Span::plane_normal`, `Span::plane_screen`: two
/// products and two sums each, so `n_err = 4u·(|n_a| + |dn·Δx| + |dndy·Δy|)`).
pub fn local_at(
    lit: &Lighting,
    n: DVec3,
    n_err: f64,
    sp: DVec3,
    dz: f64,
    eps: f64,
    sides: f64,
) -> f64 {
    let r = n.length();
    if r.is_nan() || r <= 1e-6 || !n_err.is_finite() {
        return 1.0;
    }
    let m = lit.material();
    let (d, s, ks) = (
        (m.kd * m.color.max_element()) as f64,
        m.shininess as f64,
        m.ks as f64,
    );
    let e = eps + 8.0 * U;
    let en = 2.0 * n_err / r;
    let p = lit.position_f64(sp);
    let dp = sides * position_error(lit, sp, dz);
    if !p.is_finite() || !dp.is_finite() {
        return 1.0;
    }
    let turn = |target: DVec3| {
        let r = (target - p).length();
        2.0 * (dp + 2.0 * U * sides * (target.length() + p.length())) / r
    };
    let dl = lit.point().map_or(0.0, |lp| turn(lp.as_dvec3()));
    let (l, _) = lit.directions_f64(p);
    let v = lit.view_f64(p);
    let dv = match lit.viewer() {
        segshade_scene::Viewer::Local => turn(lit.eye().as_dvec3()),
        segshade_scene::Viewer::Infinite => 0.0,
    };
    let cos_half = (l + v).length() / 2.0;
    if !(cos_half > 1e-6 && dl.is_finite() && dv.is_finite()) || l == DVec3::ZERO {
        return 1.0;
    }
    let el = sides * (2.0 * e + en + 4.0 * U) + dl;
    let eh = sides * (2.0 * e + en + 4.0 * U) + (sides * 2.0 * e + dl + dv) / cos_half;
    let power = match lit.int_shininess() {
        Some(_) => (s + 12.0) * U,
        None => 4.0 * U,
    };
    let b =
        d * el + ks * ((1.0 + eh).powf(s) - 1.0 + sides * power) + sides * (8.0 * U + ks * 1e-7);
    if b.is_nan() { 1.0 } else { b.min(1.0) }
}

/// The exact value of `span`'s triangle at the plane point `(gx, gy)` and
/// [`local_at`]'s bound (with `eps` and `sides` as in [`local`]) for its
/// `f32` lighting there (a coarse sample): the normal
/// `n_a + dn·Δx + dndy·Δy` and the depth `z_a + dz·Δx + dzdy·Δy` in
/// `f64`, at the pixel centre.
pub fn plane_sample(
    lit: &Lighting,
    span: &Span,
    (gx, gy): (i64, i64),
    eps: f64,
    sides: f64,
) -> (DVec3, f64) {
    let dx = (gx - span.anchor[0] as i64) as f64;
    let dy = (gy - span.anchor[1] as i64) as f64;
    let (na, dn, dndy) = (
        span.n_anchor.as_dvec3(),
        span.dn.as_dvec3(),
        span.dndy.as_dvec3(),
    );
    let n = na + dn * dx + dndy * dy;
    let n_err = 4.0 * U * (na.length() + dn.length() * dx.abs() + dndy.length() * dy.abs());
    let (za, dz, dzdy) = (span.z_anchor as f64, span.dz as f64, span.dzdy as f64);
    let z = za + dz * dx + dzdy * dy;
    let z_err = 4.0 * U * (za.abs() + (dz * dx).abs() + (dzdy * dy).abs());
    let sp = DVec3::new(gx as f64 + 0.5, gy as f64 + 0.5, z);
    let exact = lit.shade_f64_at(n, sp);
    (exact, local_at(lit, n, n_err, sp, z_err, eps, sides))
}

/// Bound on `|coarse − exact|` at pixel `i` of `span` under a local
/// lighting (`docs/method.md` §3.11): the pixel's value is a convex
/// combination of its grid cell's samples (bilinear weights; one sample
/// with `replicate`), so it is no farther from the exact value `E_i` than
/// the farthest sample's exact value, plus the largest sample bound
/// ([`plane_sample`]) and the fill's rounding.
pub fn coarse_local(lit: &Lighting, span: &Span, i: usize, l: u32, replicate: bool) -> f64 {
    let l = l.max(1) as i64;
    let (x, y) = (span.x0 as i64 + i as i64, span.y as i64);
    let (gx, gy) = (x.div_euclid(l) * l, y.div_euclid(l) * l);
    let corners: &[(i64, i64)] = if replicate {
        &[(0, 0)]
    } else {
        &[(0, 0), (l, 0), (0, l), (l, l)]
    };
    let ei = crate::exact::exact_at(lit, span, i);
    let (mut spread, mut b) = (0.0f64, 0.0f64);
    for &(ox, oy) in corners {
        let (e, bk) = plane_sample(lit, span, (gx + ox, gy + oy), 0.0, 1.0);
        spread = spread.max((e - ei).abs().max_element());
        b = b.max(bk);
    }
    let bound = spread + b + 1e-3 / 255.0;
    if bound.is_nan() { 1.0 } else { bound.min(1.0) }
}

/// Bound on `|p_f32 − p|`, the `f32` world position of screen point `sp`
/// ([`Lighting::position`]) against the exact one, when its depth is
/// already off by up to `dz`: each row `q_r = Σ_j m_rj·s_j` of the
/// unprojection errs by `5u·Σ_j|m_rj·s_j| + |m_r2|·dz` (four products and
/// three sums, fused or not), and `p_r = q_r·(1/q_w)` by
/// `(δq_r + |p_r|·δq_w)/(|q_w| − δq_w) + 3u|p_r|`; the bound is the sum
/// over the three components. Infinite where `|q_w| ≤ δq_w`.
pub fn position_error(lit: &Lighting, sp: DVec3, dz: f64) -> f64 {
    let m = lit.unproject().as_dmat4();
    let s4 = sp.extend(1.0).to_array();
    let cols = [m.x_axis, m.y_axis, m.z_axis, m.w_axis].map(|c| c.to_array());
    let row = |r: usize| {
        let q: f64 = (0..4).map(|j| cols[j][r] * s4[j]).sum();
        let mag: f64 = (0..4).map(|j| (cols[j][r] * s4[j]).abs()).sum();
        (q, 5.0 * U * mag + cols[2][r].abs() * dz)
    };
    let (qw, ew) = row(3);
    if qw.abs() <= ew {
        return f64::INFINITY;
    }
    (0..3)
        .map(|r| {
            let (q, e) = row(r);
            let p = q / qw;
            (e + p.abs() * ew) / (qw.abs() - ew) + 3.0 * U * p.abs()
        })
        .sum()
}

/// What the interpolating methods' bounds share on the segment `[a, b]`.
struct Segment {
    /// Segment length `h` in pixels.
    h: f64,
    iv: Interval,
    /// `D = kd·C_max`.
    d: f64,
    /// The shininess `s`.
    s: f64,
    /// `ks`.
    ks: f64,
    /// `ω = |dn|/r_min`, the largest `|u'|`.
    u1: f64,
    /// Whether a kink may lie on the segment.
    kink: bool,
    /// The range of `x = u·H` on the segment, clamped to `[0, 1]`.
    lo: f64,
    hi: f64,
    /// Its unclamped top.
    x_max: f64,
    /// `K`, the Lipschitz constant of `I` on the segment.
    k: f64,
}

/// [`Segment`] for pixels `a..=b` of `span`, or `None` when a normal on it
/// is (nearly) zero (its direction is noise: the bound is then 1).
fn segment(lit: &Lighting, span: &Span, a: usize, b: usize) -> Option<Segment> {
    let h = (b - a) as f64;
    let iv = interval(lit, span, a as f64, b as f64);
    if iv.r_min.is_nan() || iv.r_min <= 1e-6 {
        return None;
    }
    let m = lit.material();
    let (d, s, ks) = (
        (m.kd * m.color.max_element()) as f64,
        m.shininess as f64,
        m.ks as f64,
    );
    let u1 = iv.dn / iv.r_min;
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
    Some(Segment {
        h,
        iv,
        d,
        s,
        ks,
        u1,
        kink,
        lo,
        hi,
        x_max,
        k,
    })
}

/// `max |d^j/dx^j x^s|` for `x ∈ [lo, hi] ⊂ [0, 1]`:
/// `|s(s−1)…(s−j+1)|·max x^(s−j)` (infinite when `s − j < 0` and `lo = 0`).
fn power_derivative(s: f64, j: i32, lo: f64, hi: f64) -> f64 {
    let falling: f64 = (0..j).map(|i| (s - i as f64).abs()).product();
    if falling == 0.0 {
        return 0.0;
    }
    let e = s - j as f64;
    let top = if e >= 0.0 { hi.powf(e) } else { lo.powf(e) };
    if top.is_nan() {
        f64::INFINITY
    } else {
        falling * top
    }
}

/// Bound on `|hybrid − exact|` for the pixels of the segment from pixel `a`
/// to pixel `b` of `span` (interpolation plus the endpoints' rounding).
pub fn hybrid_segment(lit: &Lighting, span: &Span, a: usize, b: usize) -> f64 {
    let Some(g) = segment(lit, span, a, b) else {
        return 1.0;
    };
    let (h, d, s, ks, u1, lo, hi) = (g.h, g.d, g.s, g.ks, g.u1, g.lo, g.hi);
    let u2 = 3.0 * g.iv.dn * g.iv.dn / (g.iv.r_min * g.iv.r_min);
    let lipschitz = g.k * h / 2.0;
    let interp = if g.kink {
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
    // The endpoints are f32 Phong values, and the fill adds a few roundings
    // of values up to 255 levels.
    interp + fill_rounding_of(lit, &g.iv, g.x_max)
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
/// method's error is at most its budget plus this (docs/method.md §3.10).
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

/// Bound on `|hermite − exact|` for the pixels of the segment from pixel
/// `a` to pixel `b` of `span` (docs/method.md §3.7).
///
/// Where `I` is smooth on the segment, the cubic Hermite interpolant errs by
/// at most `h⁴/384·max|I⁗|`. Along the span `u·V = C·cos(θ(t) − φ)` with
/// `|C| ≤ 1` and `θ` the angle of `N(t)` along its great circle, whose
/// derivatives obey `|θ^(k)| ≤ (k−1)!·ω^k` (`ω = |dn|/r`, from those of
/// `atan`), so by Faà di Bruno `|(u·V)^(k)| ≤ k!·ω^k` and
/// `|I⁗| ≤ ω⁴·(24·D + S·G)`, `G` from `specular_fourth`. Where a kink may lie on
/// the segment the cubic is only as good as its slopes: it is the chord plus
/// `h·(h10·(m_a − δ) + h11·(m_b − δ))` with `|h10| + |h11| = σ(1 − σ) ≤ 1/4`
/// and `|m − δ| ≤ 2K`, which adds `K·h/2` to the chord's own `K·h/2`: `K·h`
/// in all. The smaller bound that applies is used. Rounding: the endpoint
/// values' (weights summing to 1), the slopes' error `δm` times `h/4`, the
/// clamp's nothing (it moves a value toward `[0, 1]`, where the true value
/// is), and Horner's few roundings.
pub fn hermite_segment(lit: &Lighting, span: &Span, a: usize, b: usize) -> f64 {
    let Some(g) = segment(lit, span, a, b) else {
        return 1.0;
    };
    let (h, d, s, ks, w, lo, hi) = (g.h, g.d, g.s, g.ks, g.u1, g.lo, g.hi);
    let lipschitz = g.k * h;
    let interp = if g.kink {
        lipschitz
    } else {
        let i4 = w.powi(4) * (24.0 * d + ks * specular_fourth(s, lo, hi));
        (h.powi(4) / 384.0 * i4).min(lipschitz)
    };
    (interp + phong_rounding(lit, &g.iv, g.x_max) + slope_rounding(lit, &g) * h / 4.0 + horner(&g))
        .min(1.0)
}

/// `max |d⁴(x^s)/dt⁴| / ω⁴` over `x ∈ [lo, hi]`, by Faà di Bruno,
/// `g'·x⁗ + g''·(4x'x‴ + 3x''²) + 6g‴·x'²x'' + g⁗·x'⁴` with `g = x^s`,
/// and the bounds on the derivatives of `x = u·H` along the span
/// (`σ = √(1 − x²)`, docs/method.md §3.7): `|x'| ≤ σω` (`u' ⊥ u`),
/// `|x''| ≤ (x + σ)ω² ≤ √2·ω²`, `|x‴| ≤ 6ω³`, `|x⁗| ≤ 24ω⁴`. Each product
/// of a power and a power of `σ` is maximised at its one interior peak or
/// an end. 0 where the range lies at or below 0 (the term is then 0).
fn specular_fourth(s: f64, lo: f64, hi: f64) -> f64 {
    if hi <= 0.0 {
        return 0.0;
    }
    let falling = |j: i32| -> f64 { (0..j).map(|i| (s - i as f64).abs()).product() };
    // max x^e·(1 − x²)^k on [lo, hi], whose peak is at x² = e/(e + 2k).
    let peak = |e: f64, k: f64| {
        let f = |x: f64| {
            let p = if e == 0.0 { 1.0 } else { x.powf(e) };
            p * (1.0 - x * x).max(0.0).powf(k)
        };
        let at = if e + 2.0 * k > 0.0 {
            (e / (e + 2.0 * k)).max(0.0).sqrt()
        } else {
            0.0
        };
        max_on(lo, hi, f, at)
    };
    let term = |j: i32, k: f64| {
        let c = falling(j);
        if c == 0.0 {
            0.0
        } else {
            c * peak(s - j as f64, k)
        }
    };
    let t1 = 24.0 * term(1, 0.0);
    // 4|x'x‴| + 3x''² ≤ (24σ + 6)·ω⁴.
    let t2 = 24.0 * term(2, 0.5) + 6.0 * term(2, 0.0);
    // 6x'²·|x''| ≤ 6√2·σ²·ω⁴.
    let t3 = 6.0 * std::f64::consts::SQRT_2 * term(3, 1.0);
    let t4 = term(4, 2.0);
    let sum = t1 + t2 + t3 + t4;
    if sum.is_nan() { f64::INFINITY } else { sum }
}

/// Bound on the error of one `f32` slope `dI/dx` at a point of the segment
/// (docs/method.md §3.7): `d(u·V)/dx = (dn·V − (u·V)(u·dn))/r` has two terms
/// up to `ω` each, computed from a direction off by `dx` (as in
/// [`phong_rounding`]) plus a few roundings; the power's slope
/// `s·x^(s−1)·x'` moves with `x` by `s(s−1)x^(s−2)·ω·dx` and rounds by
/// `(s + 16)u` relative; the cutoff drops a slope of at most
/// `s·1e-7/x_cut·ω`.
fn slope_rounding(lit: &Lighting, g: &Segment) -> f64 {
    let (d, s, ks, w) = (g.d, g.s, g.ks, g.u1);
    let dx = 2.0 * 2.0 * U * g.iv.scale / g.iv.r_min + 16.0 * U;
    let xm1 = power_derivative(s, 1, g.lo, g.hi) / s.max(f64::MIN_POSITIVE);
    let xm2 = power_derivative(s, 2, g.lo, g.hi) / (s * (s - 1.0)).abs().max(f64::MIN_POSITIVE);
    let dot_slope = 2.0 * w * (dx + 8.0 * U);
    let cut = (lit.spec_cutoff() as f64).max(1e-3);
    let dm = (d + ks * s * xm1) * dot_slope
        + ks * s * w * ((s - 1.0).abs() * xm2 * dx + xm1 * (s + 16.0) * U)
        + ks * s * 1e-7 / cut * w;
    if dm.is_nan() { f64::INFINITY } else { dm }
}

/// Horner's rounding on a segment: four roundings of terms up to
/// `1 + 2K·h` (intensity units) each.
fn horner(g: &Segment) -> f64 {
    8.0 * U * (1.0 + 2.0 * g.k * g.h)
}

/// A span of pixels `0..=h` from normal `n` in steps of `dn`: a line of
/// the normal plane, for the 1-D bounds along rows and columns.
fn line(n: glam::Vec3, dn: glam::Vec3, h: u32) -> Span {
    Span {
        x1: h + 1,
        n,
        dn,
        ..Span::default()
    }
}

/// Bound on `|coarse − exact|` at pixel `i` of `span` for the grid of
/// spacing `l`, bilinear or (`replicate`) the cell's top-left sample
/// (docs/method.md §3.8).
///
/// Pixel `p = (x, y)` in the cell with corner `(X, Y)`, `h = l`. Bilinear:
/// with `g` the linear interpolant along the row of `p` between `(X, y)`
/// and `(X + h, y)`, `f(p) − Πf(p) = [f(p) − g(x)] + [g(x) − Πf(p)]`; the
/// first is a 1-D linear interpolation error along the row (the hybrid's
/// bound, [`hybrid_segment`], on that line of the plane), the second a
/// convex combination of the 1-D errors along the columns `X` and `X + h`
/// (the same bound with `dn` replaced by the row gradient `dndy`): the
/// `h²/8·(max|I_xx| + max|I_yy|)` of bilinear interpolation, each term with
/// its kink fallback `K·h/2`. Replicate: `|f(p) − f(X, Y)| ≤ K_row·(x − X)
/// + K_col·(y − Y)` (first order, `h·max|∇I|`), from the Lipschitz
/// constants along the row of `p` and the column `X`. Both add the samples'
/// `f32` rounding (in the 1-D bounds) and the rounding of the plane's
/// extrapolation from the anchor: the normal there is off by at most
/// `2u·(|n_a| + |dn|·|Δx| + |dndy|·|Δy|)` plus the span's own `u·|N|`,
/// which turns the direction by that over `|N|` and moves `I` by at most
/// `(D + S·s)` times it.
pub fn coarse_pixel(lit: &Lighting, span: &Span, i: usize, l: u32, replicate: bool) -> f64 {
    let h = l.max(1) as i64;
    let (x, y) = (span.x0 as i64 + i as i64, span.y as i64);
    let (gx, gy) = (x.div_euclid(h) * h, y.div_euclid(h) * h);
    let (fx, fy) = ((x - gx) as u32, (y - gy) as u32);
    let pn = |x: i64, y: i64| span.plane_normal(x, y);
    let interp = if replicate {
        let k = |s: Span, b: usize| segment(lit, &s, 0, b).map_or(f64::INFINITY, |g| g.k);
        let row = k(line(pn(gx, y), span.dn, fx), fx as usize);
        let col = k(line(pn(gx, gy), span.dndy, fy), fy as usize);
        let at = phong(lit, &line(pn(gx, gy), span.dn, 0), 0);
        row * fx as f64 + col * fy as f64 + at
    } else {
        let hh = h as u32;
        let row = hybrid_segment(lit, &line(pn(gx, y), span.dn, hh), 0, hh as usize);
        let col = |x| hybrid_segment(lit, &line(pn(x, gy), span.dndy, hh), 0, hh as usize);
        row + col(gx).max(col(gx + h))
    };
    let m = lit.material();
    let (d, s) = ((m.kd * m.color.max_element()) as f64, m.shininess as f64);
    let far = |v: glam::Vec3| v.as_dvec3().length();
    let (ax, ay) = (
        (x - span.anchor[0] as i64)
            .abs()
            .max((gx + h - span.anchor[0] as i64).abs()) as f64,
        (y - span.anchor[1] as i64)
            .abs()
            .max((gy + h - span.anchor[1] as i64).abs()) as f64,
    );
    let dn_err = 2.0 * U * (far(span.n_anchor) + far(span.dn) * ax + far(span.dndy) * ay)
        + U * far(span.normal_at(i));
    let r = far(span.normal_at(i)) - dn_err;
    let plane = if r > 0.0 {
        (d + m.ks as f64 * s) * 2.0 * dn_err / r
    } else {
        1.0
    };
    (interp + plane).min(1.0)
}
