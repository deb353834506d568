//! `hermite(L)`: cubic Hermite interpolation of the lit intensity between
//! the endpoints of the hybrid's digital segments.
//!
//! The segments are the hybrid's ([`Segments`], uniform `L`, the same
//! placement), except where a segment meets a highlight too narrow for
//! it or holds the diffuse kink: that segment is cut into pieces of
//! [`FINE`] pixels ([`Splits`]). Each endpoint is lit by Phong as in
//! [`crate::Hybrid`].
//! Each endpoint also gets the intensity's analytic derivative along the
//! span, `dI/dx` ([`light_with_slope`]), so that between two endpoints a
//! cubic can match both values and both slopes (a C¹ fill instead of the
//! hybrid's C⁰ one). With `N(x) = n + dn·x`, `r = |N|`, `N̂ = N/r`:
//!
//! ```text
//! dN̂/dx   = (dn − N̂·(N̂·dn)) / r
//! d(N̂·V)/dx = (dn·V − (N̂·V)·(N̂·dn)) / r
//! dI/dx   = kd·C·d(N̂·L)/dx            where N̂·L > 0, else 0
//!         + ks·s·(N̂·H)^(s−1)·d(N̂·H)/dx  where N̂·H > cutoff, else 0
//! ```
//!
//! and 0 for a channel that the clamp to `[0, 1]` holds at 1: on the
//! clamped side of each kink the derivative is that of the clamped branch,
//! 0. Across a kink inside a segment the cubic keeps the one-sided slopes
//! of its two endpoints, which still match the values and slopes there,
//! and its error is then first order (`K·h`, with `K` the intensity's
//! Lipschitz constant; docs/method.md §3.7) instead of the smooth case's
//! `h⁴/384·max|I''''|`: so the diffuse kink's segment is cut to [`FINE`]
//! pixels (the other kinks, the clamp at 1 and the specular cutoff, lie
//! in or at the edge of the highlight, whose segments are cut too when it
//! is narrow).
//!
//! On segment `[a, b]` (`h = b − a`, `δ = (I_b − I_a)/h`), pixel `a + t` gets
//!
//! ```text
//! p(t) = I_a + t·(m_a + t·(c2 + t·c3)),
//! c2 = (3δ − 2m_a − m_b)/h,   c3 = (m_a + m_b − 2δ)/h²
//! ```
//!
//! by Horner's rule, in 8-bit levels like the hybrid. A cubic can overshoot
//! the range of its endpoint values (unlike the hybrid's line), so its value
//! is clamped to `[0, 255]` — which never moves it away from the true
//! intensity, itself in that range. The span's last pixel gets its
//! endpoint's own value, and `hermite(1)` equals `phong`.

use glam::{DVec3, Vec3};
use segshade_raster::{Segments, Span};
use segshade_scene::{Lighting, normalize_or_zero};

use crate::Hybrid;
use crate::pixels::{Pixels, Shade, span_shader};

/// Cubic Hermite interpolation between the ends of segments of `segment` pixels.
///
/// Its derivation assumes a constant `L` and `H` (a directional light and
/// an infinite viewer): `segshade`'s facade refuses it a local lighting
/// (`Method::needs_constant_light`). Given one directly, it uses the
/// lighting's constant `l()` and `h()`, and its error claims do not hold.
#[derive(Clone, Copy, Debug)]
pub struct Hermite {
    /// Light, material and segment length: the hybrid's, whose endpoints
    /// these are.
    hybrid: Hybrid,
    /// Where segments are split (the highlight and the diffuse kink).
    splits: Splits,
}

impl Hermite {
    /// The Hermite method for `lighting` with segments of `segment` pixels
    /// (`segment` is raised to at least 1), as [`Hybrid::new`].
    pub fn new(lighting: Lighting, segment: usize) -> Hermite {
        Hermite {
            hybrid: Hybrid::new(lighting, segment),
            splits: Splits::new(&lighting),
        }
    }

    /// Where this method splits its segments ([`Splits`]).
    pub fn splits(&self) -> &Splits {
        &self.splits
    }

    /// Light and material.
    pub fn lighting(&self) -> &Lighting {
        self.hybrid.lighting()
    }

    /// Segment length `L ≥ 1`.
    pub fn segment(&self) -> usize {
        self.hybrid.segment()
    }
}

/// The Phong intensity of the normal `n` and its derivative along a span
/// whose normal changes by `dn` per pixel, both in 8-bit levels (module
/// docs). The intensity is exactly [`Lighting::shade`]'s, × 255; the
/// derivative is 0 on the clamped side of every clamp, for a normal too
/// short to normalise, and wherever it would not be finite.
pub fn light_with_slope(lit: &Lighting, n: Vec3, dn: Vec3) -> (Vec3, Vec3) {
    let u = normalize_or_zero(n);
    let value = lit.shade(u) * 255.0;
    if u == Vec3::ZERO {
        return (value, Vec3::ZERO);
    }
    let r_inv = 1.0 / n.length();
    let (nl, nh, udn) = (u.dot(lit.l()), u.dot(lit.h()), u.dot(dn));
    // d(N̂·V)/dx for V = L and V = H.
    let dnl = (dn.dot(lit.l()) - nl * udn) * r_inv;
    let dnh = (dn.dot(lit.h()) - nh * udn) * r_inv;
    let m = lit.material();
    let d_diff = if nl > 0.0 { dnl } else { 0.0 };
    let power = lit.specular_power(nh);
    // (N̂·H)^(s−1) as (N̂·H)^s / N̂·H: the base is above the cutoff (> 0)
    // wherever the power is not 0.
    let d_spec = if power > 0.0 {
        m.ks * m.shininess * (power / nh) * dnh
    } else {
        0.0
    };
    let slope = lit.diffuse() * d_diff + Vec3::splat(d_spec);
    // The unclamped intensity decides which channels the clamp holds.
    let raw = lit.ambient() + lit.diffuse() * nl.max(0.0) + Vec3::splat(m.ks * power);
    let free = |c: f32, s: f32| {
        if c < 1.0 && s.is_finite() {
            s * 255.0
        } else {
            0.0
        }
    };
    let slope = Vec3::new(
        free(raw.x, slope.x),
        free(raw.y, slope.y),
        free(raw.z, slope.z),
    );
    (value, slope)
}

/// Sub-segment length of a split segment, in pixels: one vector of the
/// SIMD fill, and the hybrid's `L = 8`.
pub const FINE: usize = 8;

/// The specular term below which the highlight's window ends, in
/// intensity units (one 8-bit level).
pub const HIGHLIGHT_FLOOR: f64 = 1.0 / 255.0;

/// The error, in 8-bit levels, that the highlight's model allows a cubic
/// before its segment is split ([`Splits`]).
pub const HIGHLIGHT_BUDGET: f64 = 0.5;

/// Where `hermite(L)` splits the hybrid's segments into pieces of [`FINE`]
/// pixels (docs/method.md §3.7): the two places along a span where the
/// cubic of a long segment cannot follow the intensity, both found from
/// the span's `n` and `dn` alone, in closed form.
///
/// 1. **The highlight.** A segment is split where the specular term
///    `ks·(N̂·H)^s` is above [`HIGHLIGHT_FLOOR`] somewhere on it, that is
///    where `x(t) = N̂(t)·H` exceeds `x_ε = (HIGHLIGHT_FLOOR/ks)^(1/s)`,
///    and the highlight is too narrow for the segment. A highlight
///    narrower than a segment is otherwise invisible to its endpoints:
///    values and slopes small at both ends, the peak between. "Too
///    narrow" is a model, not a bound: the bump `ks·cos^s(Δφ)` is about
///    a Gaussian of width `σ = 1/(ω√s)` pixels where `N̂` turns by `ω` a
///    pixel, on which a cubic of `h` pixels errs by about
///    `A·(hω√s)⁴/128` for an amplitude `A ≤ 255·ks` levels; with `ω` the
///    fastest turn on the span's line, `|dn|/ρ`, a segment is too long
///    where that exceeds [`HIGHLIGHT_BUDGET`].
///    `N(t) = n + dn·t` runs on a line, so `N̂(t)` runs on half a great
///    circle, monotonically in angle, and `x` is a cosine of that angle:
///    it has at most one critical point on the line, at the root of
///    `(x²)' `, `t* = (a·d − b·c)/(b·d − a·e)` with `a = n·H`, `b = dn·H`,
///    `c = n·n`, `d = n·dn`, `e = dn·dn`. So `x` exceeds `x_ε` somewhere
///    on `[p, q]` exactly when it does at `p`, at `q`, or at `t*` if
///    `t* ∈ (p, q)`; each test is `a + b·t > 0` and
///    `(a + b·t)² > x_ε²·(c + 2d·t + e·t²)`, without a square root.
/// 2. **The diffuse kink.** `N·L` is linear in `t`: the segment holding
///    its root `t = −n·L/(dn·L)` is split, so the kink's first-order error
///    is that of a segment of [`FINE`] pixels, not of `L`.
///
/// The placement is computed in `f64` from the span alone, so both
/// backends place the same segments. With `L ≤ FINE` nothing is split.
#[derive(Clone, Copy, Debug)]
pub struct Splits {
    /// Unit light and halfway vectors.
    l: DVec3,
    h: DVec3,
    /// `x_ε²`, with `x_ε = (HIGHLIGHT_FLOOR/ks)^(1/s)` (∞ without a
    /// specular term that can reach the floor).
    x_eps2: f64,
    /// `Ω²`: a segment of `h` pixels is too long for the highlight where
    /// `h·ω > Ω`.
    rate2: f64,
    /// Whether the diffuse term is not 0 (a kink to split at).
    diffuse: bool,
}

/// `N̂·H` along a span: the numerator `a + b·t` and the squared length
/// `c + 2d·t + e·t²` of `N(t)` ([`Splits`]).
#[derive(Clone, Copy, Debug)]
struct Halfway {
    a: f64,
    b: f64,
    c: f64,
    d: f64,
    e: f64,
}

impl Halfway {
    /// Whether a segment of `h` pixels is too long for a highlight on
    /// this line: `h·ω > Ω`, with `ω² = e/ρ²` (`ρ² = c − d²/e`) the
    /// fastest turn of `N̂` on it and `rate2 = Ω²`.
    #[inline]
    fn steep(&self, rate2: f64, h: f64) -> bool {
        self.e * self.e * h * h > rate2 * (self.c * self.e - self.d * self.d)
    }
}

/// The features of one span that [`Splits::place`] cuts at
/// ([`Splits::features`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Features {
    /// Some segment meets a highlight too narrow for it.
    pub shiny: bool,
    /// The diffuse kink, strictly inside the span.
    pub kink: Option<f64>,
}

impl Splits {
    /// The splits of `lit`.
    pub fn new(lit: &Lighting) -> Splits {
        let m = lit.material();
        let (ks, s) = (m.ks as f64, m.shininess as f64);
        let x_eps = (HIGHLIGHT_FLOOR / ks).powf(1.0 / s);
        Splits {
            l: lit.l().as_dvec3(),
            h: lit.h().as_dvec3(),
            // NaN (no specular term) and x_ε ≥ 1 (a floor the term never
            // reaches) split nothing.
            x_eps2: if x_eps < 1.0 {
                x_eps * x_eps
            } else {
                f64::INFINITY
            },
            rate2: (128.0 * HIGHLIGHT_BUDGET / (255.0 * ks)).sqrt() / s,
            diffuse: lit.diffuse().max_element() > 0.0,
        }
    }

    #[inline(always)]
    fn line(&self, n: Vec3, dn: Vec3) -> Halfway {
        let (n, dn) = (n.as_dvec3(), dn.as_dvec3());
        Halfway {
            a: n.dot(self.h),
            b: dn.dot(self.h),
            c: n.dot(n),
            d: n.dot(dn),
            e: dn.dot(dn),
        }
    }

    /// Whether `N̂(t)·H > x_ε`.
    #[inline]
    fn above(&self, g: &Halfway, t: f64) -> bool {
        let f = g.a + g.b * t;
        f > 0.0 && f * f > self.x_eps2 * (g.c + (2.0 * g.d + g.e * t) * t)
    }

    /// Whether the specular term is above the floor somewhere on `[p, q]`.
    #[inline]
    fn highlight_on(&self, g: &Halfway, p: f64, q: f64) -> bool {
        if self.above(g, p) || self.above(g, q) {
            return true;
        }
        let t = (g.a * g.d - g.b * g.c) / (g.b * g.d - g.a * g.e);
        t > p && t < q && self.above(g, t)
    }

    /// Whether the specular term of `N(t) = n + dn·t` is above
    /// [`HIGHLIGHT_FLOOR`] somewhere on `t ∈ [p, q]`.
    pub fn highlight(&self, n: Vec3, dn: Vec3, p: f64, q: f64) -> bool {
        self.x_eps2.is_finite() && self.highlight_on(&self.line(n, dn), p, q)
    }

    /// The root of `N(t)·L` (the diffuse kink), if `N·L` changes along the
    /// span and the diffuse term is not 0.
    pub fn kink(&self, n: Vec3, dn: Vec3) -> Option<f64> {
        let (a, b) = (n.as_dvec3().dot(self.l), dn.as_dvec3().dot(self.l));
        let t = -a / b;
        (self.diffuse && t.is_finite()).then_some(t)
    }

    /// The placement of `hermite(l)` on the first `w` pixels of `span`: the
    /// hybrid's uniform [`Segments`], or, where a segment meets the
    /// highlight or holds the diffuse kink, a listed placement in `buf`
    /// with those segments cut into pieces of [`FINE`] pixels.
    pub fn place<'b>(
        &self,
        span: &Span,
        w: usize,
        l: usize,
        buf: &'b mut Vec<u32>,
    ) -> Segments<'b> {
        let uniform = Segments::new(w, l);
        let Some(features) = self.features(span, w, l) else {
            return uniform;
        };
        self.cut(span, w, l, features, buf).unwrap_or(uniform)
    }

    /// What [`Splits::place`] would cut on the first `w` pixels of `span`:
    /// `None` where it keeps the uniform placement without looking
    /// further (nothing to cut), else whether the span is shiny (a
    /// highlight too narrow for some segment) and where its kink is.
    #[inline(always)]
    pub fn features(&self, span: &Span, w: usize, l: usize) -> Option<Features> {
        if l <= FINE || w <= FINE + 1 {
            return None;
        }
        let last = (w - 1) as f64;
        let kink = self.kink(span.n, span.dn).filter(|&t| t > 0.0 && t < last);
        let shiny = self.x_eps2.is_finite() && {
            // The steepness first: it needs only the normal's own terms,
            // and rejects most spans.
            let line = self.line(span.n, span.dn);
            line.steep(self.rate2, l as f64) && self.highlight_on(&line, 0.0, last)
        };
        (shiny || kink.is_some()).then_some(Features { shiny, kink })
    }

    /// Whether [`Splits::place`] cuts a segment from pixel `p` to pixel
    /// `q` of a span from `n` by `dn` a pixel: it meets a highlight too
    /// narrow for it, or holds the diffuse kink strictly inside.
    pub fn cuts(&self, n: Vec3, dn: Vec3, p: usize, q: usize) -> bool {
        let kink = self.kink(n, dn);
        self.cuts_on(&self.line(n, dn), self.x_eps2.is_finite(), kink, p, q)
    }

    #[inline]
    fn cuts_on(&self, line: &Halfway, shiny: bool, kink: Option<f64>, p: usize, q: usize) -> bool {
        let (p, q) = (p as f64, q as f64);
        (shiny && line.steep(self.rate2, q - p) && self.highlight_on(line, p, q))
            || kink.is_some_and(|t| p < t && t < q)
    }

    /// The listed placement of [`Splits::place`] for `features`, or `None`
    /// if nothing was cut after all (the features fell on endpoints).
    #[cold]
    fn cut<'b>(
        &self,
        span: &Span,
        w: usize,
        l: usize,
        f: Features,
        buf: &'b mut Vec<u32>,
    ) -> Option<Segments<'b>> {
        let (line, kink, shiny) = (self.line(span.n, span.dn), f.kink, f.shiny);
        let uniform = Segments::new(w, l);
        buf.clear();
        for g in uniform.iter() {
            buf.push(g.a as u32);
            if g.b - g.a > FINE && self.cuts_on(&line, shiny, kink, g.a, g.b) {
                buf.extend((g.a + FINE..g.b).step_by(FINE).map(|e| e as u32));
            }
        }
        if buf.len() == uniform.count() {
            return None;
        }
        buf.push((w - 1) as u32);
        Segments::listed(buf)
    }
}

/// The cubic of one segment in the offset `t` from its first pixel:
/// `p(t) = c0 + t·(c1 + t·(c2 + t·c3))` per channel, in levels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cubic {
    /// `I_a`.
    pub c0: Vec3,
    /// `m_a`.
    pub c1: Vec3,
    /// `(3δ − 2m_a − m_b)/h`.
    pub c2: Vec3,
    /// `(m_a + m_b − 2δ)/h²`.
    pub c3: Vec3,
}

impl Cubic {
    /// The Hermite cubic through `(0, ia)` and `(h, ib)` with slopes `ma`
    /// and `mb` there, given `inv_h = 1/h`.
    #[inline(always)]
    pub fn new(ia: Vec3, ma: Vec3, ib: Vec3, mb: Vec3, inv_h: f32) -> Cubic {
        let delta = (ib - ia) * inv_h;
        Cubic {
            c0: ia,
            c1: ma,
            c2: (delta * 3.0 - ma * 2.0 - mb) * inv_h,
            c3: (ma + mb - delta * 2.0) * (inv_h * inv_h),
        }
    }

    /// `p(t)` by Horner's rule, clamped to `[0, 255]` (NaN gives 0).
    #[inline(always)]
    pub fn at(&self, t: f32) -> Vec3 {
        let p = self.c0 + (self.c1 + (self.c2 + self.c3 * t) * t) * t;
        p.max(Vec3::ZERO).min(Vec3::splat(255.0))
    }
}

impl Shade for Hermite {
    fn shade<P: Pixels>(&self, span: &Span, px: &mut P) {
        let w = span.len();
        if w == 0 {
            return;
        }
        let lit = self.lighting();
        let ends = |i: usize| light_with_slope(lit, span.normal_at(i), span.dn);
        let (mut ia, mut ma) = ends(0);
        let mut buf = Vec::new();
        let segments = self.splits.place(span, w, self.segment(), &mut buf);
        for seg in segments.iter() {
            let (ib, mb) = ends(seg.b);
            let cubic = Cubic::new(ia, ma, ib, mb, seg.inv_len);
            for (t, i) in (seg.a..seg.b).enumerate() {
                if px.test(i, span.depth_at(i)) {
                    px.put_levels(i, cubic.at(t as f32));
                }
            }
            (ia, ma) = (ib, mb);
        }
        let last = w - 1;
        if px.test(last, span.depth_at(last)) {
            px.put_levels(last, ia);
        }
    }
}

span_shader!(Hermite, vertex_intensity = false);

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    /// The analytic slope is the derivative of the `f64` intensity: checked
    /// against central differences away from the kinks.
    #[test]
    fn the_slope_is_the_derivative_of_the_intensity() {
        let lit = Lighting::new(
            Vec3::new(0.3, 0.4, 1.0),
            segshade_scene::Material::with_shininess(20.0),
        )
        .unwrap();
        let n = Vec3::new(0.1, 0.2, 0.9);
        for dn in [Vec3::new(0.01, -0.004, 0.002), Vec3::new(-0.02, 0.01, 0.0)] {
            let f = |x: f64| lit.shade_f64(n.as_dvec3() + dn.as_dvec3() * x) * 255.0;
            let (v, m) = light_with_slope(&lit, n, dn);
            let h = 1e-3;
            let fd = (f(h) - f(-h)) / (2.0 * h);
            assert!((v.as_dvec3() - f(0.0)).abs().max_element() < 1e-3);
            let e: DVec3 = m.as_dvec3() - fd;
            assert!(e.abs().max_element() < 1e-3, "{m} against {fd}");
            assert!(m.abs().max_element() > 0.1, "{m}");
        }
        // A normal facing away: only the ambient term, slope 0.
        let (v, m) = light_with_slope(&lit, -Vec3::Z, Vec3::X * 0.01);
        assert_eq!(m, Vec3::ZERO);
        assert_eq!(v, lit.ambient() * 255.0);
    }

    /// Degenerate and non-finite normals get a valid placement (the
    /// segments tile the span, in order, none longer than `L`) and finite
    /// levels: the rule's comparisons are false on NaN, and a line through
    /// 0 counts as turning fast.
    #[test]
    fn degenerate_spans_get_a_valid_placement() {
        let lit = Lighting::default();
        let splits = Splits::new(&lit);
        let nan = Vec3::splat(f32::NAN);
        let big = Vec3::splat(f32::MAX);
        let h = lit.h();
        let cases = [
            (Vec3::ZERO, Vec3::ZERO),
            (nan, Vec3::X),
            (Vec3::Z, nan),
            (big, big),
            (Vec3::Z, Vec3::splat(f32::INFINITY)),
            // Through 0 (the line's closest point is the origin).
            (-h * 20.0, h),
            (h, Vec3::ZERO),
            (h * 1e-30, h * 1e-32),
        ];
        let mut cut = 0;
        for (n, dn) in cases {
            for w in [1usize, 2, 9, 10, 33, 100, 1031] {
                for l in [8usize, 16, 32, 64] {
                    let span = Span {
                        x1: w as u32,
                        n,
                        dn,
                        ..Span::default()
                    };
                    let mut buf = Vec::new();
                    let seg = splits.place(&span, w, l, &mut buf);
                    cut += !seg.is_uniform() as usize;
                    assert_eq!(seg.width(), w, "{n} {dn} w {w} L {l}");
                    let mut at = 0;
                    for g in seg.iter() {
                        assert!(
                            g.a == at && g.b > g.a && g.b - g.a <= l,
                            "{n} {dn} w {w} L {l}"
                        );
                        at = g.b;
                    }
                    assert_eq!(at, w.saturating_sub(1), "{n} {dn} w {w} L {l}");
                }
            }
            let span = Span {
                x1: 100,
                n,
                dn,
                ..Span::default()
            };
            let levels = crate::pixels::intensities(&Hermite::new(lit, 32), &span);
            assert!(levels.iter().all(|v| v.is_finite()), "{n} {dn}");
        }
        assert!(cut > 0, "the line through 0 is cut");
    }

    /// The cubic matches both values and both slopes.
    #[test]
    fn the_cubic_interpolates_values_and_slopes() {
        let (ia, ma, ib, mb) = (
            Vec3::splat(40.0),
            Vec3::splat(3.0),
            Vec3::splat(90.0),
            Vec3::splat(-1.0),
        );
        let c = Cubic::new(ia, ma, ib, mb, 1.0 / 16.0);
        assert!((c.at(0.0) - ia).abs().max_element() < 1e-4);
        assert!((c.at(16.0) - ib).abs().max_element() < 1e-3);
        let d = |t: f32| (c.at(t + 1e-2) - c.at(t - 1e-2)) / 2e-2;
        assert!((d(0.5e-2 + 0.01) - ma).abs().max_element() < 0.05);
        assert!((d(16.0 - 0.02) - mb).abs().max_element() < 0.05);
    }
}
