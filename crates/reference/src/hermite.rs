//! `hermite(L)`: cubic Hermite interpolation of the lit intensity between
//! the endpoints of the hybrid's digital segments.
//!
//! The segments are the hybrid's ([`Segments`], uniform `L`, the same
//! placement), and each endpoint is lit by Phong as in [`crate::Hybrid`].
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
//! 0. A kink *inside* a segment is not looked for: the cubic keeps the
//! one-sided slopes of its two endpoints, which still match the values and
//! slopes there, and its error is then first order (`K·h`, with `K` the
//! intensity's Lipschitz constant; docs/method.md §3.7) instead of the
//! smooth case's `h⁴/384·max|I''''|`.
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

use glam::Vec3;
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
}

impl Hermite {
    /// The Hermite method for `lighting` with segments of `segment` pixels
    /// (`segment` is raised to at least 1), as [`Hybrid::new`].
    pub fn new(lighting: Lighting, segment: usize) -> Hermite {
        Hermite {
            hybrid: Hybrid::new(lighting, segment),
        }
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
        for seg in Segments::new(w, self.segment()).iter() {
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
