//! `taylor`: Bishop & Weimer's fast Phong shading (G. Bishop and D. M.
//! Weimer, "Fast Phong Shading", SIGGRAPH '86, Computer Graphics 20(4),
//! 103–106) — the classic fast-Phong competitor of the paper's method.
//!
//! Phong shading normalises the interpolated normal at every pixel. Bishop
//! and Weimer instead expand the *normalised* dot products `N̂·L` and `N̂·H`,
//! as functions of the screen position, in Taylor series to second order,
//! and evaluate the quadratics by forward differences: two additions per
//! pixel and dot product, no normalisation, no dot product. The specular
//! power is still taken per pixel (they used a table; here the same power as
//! [`phong`](crate::phong), so that only the expansion differs).
//!
//! Bishop and Weimer expand in two dimensions over a triangle; a scanline
//! renderer meets one span at a time, so here the expansion is one-dimensional,
//! along each span, about the span's centre `c = (w − 1)/2` (the point that
//! halves the largest distance to expand over). With `N(x) = N_c + ΔN·x`,
//! `a = N_c·N_c`, `f = N_c·ΔN`, `g = ΔN·ΔN` and `r = a^(−½)`, a normalised dot
//! product `D(x) = (N(x)·V)/|N(x)|` with `u = N_c·V`, `b = ΔN·V` has
//!
//! ```text
//! D(0)   = u·r
//! D'(0)  = b·r − u·f·r³
//! D''(0) = −2·b·f·r³ − u·g·r³ + 3·u·f²·r⁵
//! ```
//!
//! The expansion is exact for a constant normal and loses accuracy where
//! `N̂` turns fast along the span (wide spans across curved surfaces,
//! grazing normals), and the specular power amplifies an error `δ` of `N̂·H`
//! about `s·(N̂·H)^(s−1)·δ` — which is why the method fails at high
//! shininess (the stability atlas pictures where). The derivatives are
//! computed in `f64` once per span; the forward differences run in `f64`,
//! so that a long span does not accumulate `f32` rounding.

use glam::{DVec3, Vec3};
use segshade_raster::Span;
use segshade_scene::{Lighting, MIN_NORMAL_LEN2};

use crate::pixels::{Pixels, Shade, span_shader};

/// Bishop & Weimer's second-order Taylor shading along each span.
///
/// Its derivation assumes a constant `L` and `H` (a directional light and
/// an infinite viewer): `segshade`'s facade refuses it a local lighting
/// (`Method::needs_constant_light`). Given one directly, it uses the
/// lighting's constant `l()` and `h()`, and its error claims do not hold.
#[derive(Clone, Copy, Debug)]
pub struct Taylor {
    lighting: Lighting,
}

impl Taylor {
    /// Taylor shading for `lighting`.
    pub fn new(lighting: Lighting) -> Taylor {
        Taylor { lighting }
    }

    /// Light and material.
    pub fn lighting(&self) -> &Lighting {
        &self.lighting
    }
}

/// A quadratic `q(x) = d0 + d1·(x − c) + d2/2·(x − c)²` in the pixel index
/// `x`, stepped by forward differences from `x = 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quadratic {
    /// Value at the expansion point.
    pub d0: f64,
    /// First derivative there.
    pub d1: f64,
    /// Second derivative there.
    pub d2: f64,
    /// The expansion point (pixel index).
    pub c: f64,
}

impl Quadratic {
    /// `q(x)`, evaluated directly.
    pub fn at(&self, x: f64) -> f64 {
        let t = x - self.c;
        self.d0 + t * (self.d1 + 0.5 * self.d2 * t)
    }

    /// The forward-difference stepper from `x = 0`: `q(0)`, `q(1) − q(0)`
    /// and the constant second difference `d2`.
    pub fn stepper(&self) -> Stepper {
        let q0 = self.at(0.0);
        Stepper {
            q: q0,
            dq: self.at(1.0) - q0,
            ddq: self.d2,
        }
    }
}

/// Forward differences of a [`Quadratic`]: each [`Stepper::step`] returns
/// the current value and advances by one pixel with two additions.
#[derive(Clone, Copy, Debug)]
pub struct Stepper {
    q: f64,
    dq: f64,
    ddq: f64,
}

impl Stepper {
    /// The value at the current pixel; then steps to the next.
    #[inline]
    pub fn step(&mut self) -> f64 {
        let v = self.q;
        self.q += self.dq;
        self.dq += self.ddq;
        v
    }
}

/// The second-order expansion of `N̂(x)·v` about pixel `c` of a span whose
/// pixel `x` has the normal `n + dn·x` (module docs). A normal at `c` too
/// short to normalise ([`MIN_NORMAL_LEN2`]) lights as the zero vector, as
/// in every other method: the expansion is then 0.
pub fn expand(n: DVec3, dn: DVec3, c: f64, v: DVec3) -> Quadratic {
    let nc = n + dn * c;
    let a = nc.dot(nc);
    if !(a > MIN_NORMAL_LEN2 as f64 && a.is_finite()) {
        return Quadratic {
            d0: 0.0,
            d1: 0.0,
            d2: 0.0,
            c,
        };
    }
    let (f, g) = (nc.dot(dn), dn.dot(dn));
    let r = 1.0 / a.sqrt();
    let (r3, r5) = (r * r * r, r * r * r * r * r);
    let (u, b) = (nc.dot(v), dn.dot(v));
    Quadratic {
        d0: u * r,
        d1: b * r - u * f * r3,
        d2: -2.0 * b * f * r3 - u * g * r3 + 3.0 * u * f * f * r5,
        c,
    }
}

impl Taylor {
    /// The expansions of `N̂·L` and `N̂·H` along `span`.
    pub fn expansions(&self, span: &Span) -> (Quadratic, Quadratic) {
        let c = (span.len().max(1) - 1) as f64 / 2.0;
        let (n, dn) = (span.n.as_dvec3(), span.dn.as_dvec3());
        (
            expand(n, dn, c, self.lighting.l().as_dvec3()),
            expand(n, dn, c, self.lighting.h().as_dvec3()),
        )
    }
}

impl Shade for Taylor {
    fn shade<P: Pixels>(&self, span: &Span, px: &mut P) {
        let (dl, dh) = self.expansions(span);
        let (mut nl, mut nh) = (dl.stepper(), dh.stepper());
        let lit = &self.lighting;
        let ks = lit.material().ks;
        for i in 0..span.len() {
            // Both steppers advance at every pixel, drawn or not.
            let (d, h) = (nl.step() as f32, nh.step() as f32);
            if px.test(i, span.depth_at(i)) {
                // `max(0, ·)` also maps NaN to 0; the power's cutoff does too.
                let diff = d.max(0.0);
                let spec = ks * lit.specular_power(h);
                let rgb = lit.ambient() + lit.diffuse() * diff + Vec3::splat(spec);
                px.put(i, rgb.clamp(Vec3::ZERO, Vec3::ONE));
            }
        }
    }
}

span_shader!(Taylor, vertex_intensity = false);

#[cfg(test)]
mod tests {
    use super::*;

    fn lit(s: f32) -> Lighting {
        Lighting::new(
            Vec3::new(1.0, 1.0, 1.0),
            segshade_scene::Material::with_shininess(s),
        )
        .unwrap()
    }

    /// The expansion's derivatives are those of `N̂(x)·v`: checked against
    /// central differences of the exact `f64` function.
    #[test]
    fn the_derivatives_are_the_normalised_dot_products() {
        let v = DVec3::new(0.3, -0.5, 0.8).normalize();
        for (n, dn) in [
            (DVec3::new(0.2, 0.1, 0.9), DVec3::new(0.01, -0.004, 0.002)),
            (DVec3::new(-0.7, 0.6, 0.1), DVec3::new(0.03, 0.02, -0.01)),
            (DVec3::new(0.0, 0.0, 2.0), DVec3::new(0.1, 0.0, 0.0)),
        ] {
            let d = |x: f64| {
                let m = n + dn * x;
                m.dot(v) / m.length()
            };
            for c in [0.0, 3.5, 20.0] {
                let q = expand(n, dn, c, v);
                let h = 1e-3;
                let d1 = (d(c + h) - d(c - h)) / (2.0 * h);
                let d2 = (d(c + h) - 2.0 * d(c) + d(c - h)) / (h * h);
                assert!((q.d0 - d(c)).abs() < 1e-12, "{q:?}");
                assert!((q.d1 - d1).abs() < 1e-8, "{q:?} against {d1}");
                assert!((q.d2 - d2).abs() < 1e-5, "{q:?} against {d2}");
            }
        }
    }

    /// Forward differences reproduce the quadratic at every pixel.
    #[test]
    fn the_stepper_walks_the_quadratic() {
        let q = Quadratic {
            d0: 0.7,
            d1: -0.01,
            d2: 3e-4,
            c: 41.5,
        };
        let mut s = q.stepper();
        for x in 0..2000 {
            let v = s.step();
            assert!((v - q.at(x as f64)).abs() < 1e-9, "{x}: {v}");
        }
    }

    /// A second-order expansion: along a fixed path of the normal, a span
    /// half as wide has about an eighth of the largest error (the third-order
    /// remainder), and a constant normal is expanded exactly.
    #[test]
    fn the_error_is_third_order_in_the_span_width() {
        let l = lit(8.0);
        let t = Taylor::new(l);
        let v = l.l().as_dvec3();
        let span = |w: u32, dn: Vec3| Span {
            x0: 0,
            x1: w,
            n: Vec3::new(-0.4, 0.2, 0.9),
            dn,
            ..Span::default()
        };
        let err = |s: &Span| {
            let (q, _) = t.expansions(s);
            (0..s.len())
                .map(|i| {
                    let m = s.n.as_dvec3() + s.dn.as_dvec3() * i as f64;
                    (q.at(i as f64) - m.dot(v) / m.length()).abs()
                })
                .fold(0.0, f64::max)
        };
        let dn = Vec3::new(0.9, -0.1, 0.0) / 256.0;
        let e: Vec<f64> = [256, 128, 64, 32]
            .iter()
            .map(|&w| err(&span(w, dn)))
            .collect();
        assert!(e[0] > 1e-3, "{e:?}");
        for k in 1..e.len() {
            let r = e[k - 1] / e[k];
            assert!((6.0..11.0).contains(&r), "{e:?}: ratio {r}");
        }
        let (q, h) = t.expansions(&span(100, Vec3::ZERO));
        assert!(q.d1 == 0.0 && q.d2 == 0.0 && h.d1 == 0.0 && h.d2 == 0.0);
        assert!((q.d0 - l.l().dot(Vec3::new(-0.4, 0.2, 0.9).normalize()) as f64).abs() < 1e-6);
    }
}
