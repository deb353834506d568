//! `taylor`: Bishop & Weimer's fast Phong (SIGGRAPH '86) on lanes — the
//! expansions of `N̂·L` and `N̂·H` about each span's centre are the scalar
//! reference's ([`segshade_reference::taylor::expand`], in `f64` once per
//! span); each 8-pixel chunk evaluates both quadratics directly in `f32`
//! (`d0 + t·(d1 + d2/2·t)`, `t = i − c`, two fused multiply-adds each:
//! on lanes a direct evaluation is as cheap as forward differences and
//! does not accumulate rounding), then lights the dot products exactly as
//! `phong` does (`Light::levels_of_dots`).

use segshade_raster::{Span, SpanShader, SpanTarget};
use segshade_reference::taylor::Quadratic;
use segshade_scene::Lighting;

use crate::lanes::{F8, pixel_index};
use crate::light::Light;
use crate::pixels::depth;
use crate::pixels::{Chunks, Color, Kernel, Sink, for_chunks, with_sink};

/// Bishop & Weimer's second-order Taylor shading, 8 pixels per vector.
///
/// Its derivation assumes a constant `L` and `H` (a directional light and
/// an infinite viewer): `segshade`'s facade refuses it a local lighting
/// (`Method::needs_constant_light`). Given one directly, it uses the
/// lighting's constant `l()` and `h()`, and its error claims do not hold.
#[derive(Clone, Copy, Debug)]
pub struct Taylor {
    reference: segshade_reference::Taylor,
    light: Light,
}

impl Taylor {
    /// Taylor shading for `lighting`.
    pub fn new(lighting: Lighting) -> Taylor {
        Taylor {
            reference: segshade_reference::Taylor::new(lighting),
            light: Light::directional(&lighting),
        }
    }

    /// Light and material.
    pub fn lighting(&self) -> &Lighting {
        self.reference.lighting()
    }
}

/// A quadratic's coefficients in `f32` lanes, in the pixel index.
#[derive(Clone, Copy)]
struct Lanes3 {
    d0: F8,
    d1: F8,
    half_d2: F8,
    c: F8,
}

impl Lanes3 {
    fn of(q: &Quadratic) -> Lanes3 {
        Lanes3 {
            d0: F8::splat(q.d0 as f32),
            d1: F8::splat(q.d1 as f32),
            half_d2: F8::splat((0.5 * q.d2) as f32),
            c: F8::splat(q.c as f32),
        }
    }

    #[inline(always)]
    fn at(&self, i: F8) -> F8 {
        let t = i - self.c;
        t.mul_add(t.mul_add(self.half_d2, self.d1), self.d0)
    }
}

struct Run<'a> {
    light: &'a Light,
    span: &'a Span,
    nl: Lanes3,
    nh: Lanes3,
}

impl Chunks for Run<'_> {
    #[inline(always)]
    fn chunk(&mut self, i0: usize) -> (F8, Color) {
        let i = pixel_index(i0);
        let levels = self.light.levels_of_dots(self.nl.at(i), self.nh.at(i));
        (depth(self.span, i0), Color::Levels(levels))
    }
}

impl Kernel for Run<'_> {
    #[inline(always)]
    fn run<S: Sink>(&self, px: &mut S) {
        let mut me = Run { ..*self };
        for_chunks(px, self.span.len(), &mut me);
    }
}

impl SpanShader for Taylor {
    type Scratch = ();
    fn shade_span(&self, span: &Span, target: SpanTarget<'_>, _: &mut ()) {
        let (nl, nh) = self.reference.expansions(span);
        let run = Run {
            light: &self.light,
            span,
            nl: Lanes3::of(&nl),
            nh: Lanes3::of(&nh),
        };
        with_sink(target, &run);
    }
}

/// How far the SIMD `taylor`'s float intensity may be from the scalar
/// one's on `span`, in 8-bit levels. Both evaluate the same `f64`
/// expansions; the SIMD side rounds the coefficients and `t` to `f32` and
/// takes two fused multiply-adds, the scalar side steps in `f64` — so a dot
/// product differs by at most `δ = 4u·(|d0| + |d1|·T + |d2|/2·T²) + u·|q|`
/// (`u = 2^-24`, `T` the span's largest `|t|`), plus the scalar's own
/// `f64 → f32` rounding `u·|q|`. The diffuse term moves by `kd·C_max·δ`;
/// the specular one by `ks·s·max(1, h + δ)^(s−1)·δ` (mean value theorem on
/// `h^s`, `h` the largest `N̂·H` on the span), plus the vector power's own
/// error for a non-integer `s` ([`crate::POW_ABS_ERR`]); a further `1e-3`
/// level covers the cutoff's step (`≤ 1e-7`) and the final rounding.
pub fn taylor_tolerance(lighting: &Lighting, span: &Span) -> f64 {
    let (nl, nh) = segshade_reference::Taylor::new(*lighting).expansions(span);
    let m = lighting.material();
    let s = m.shininess as f64;
    let u = f32::EPSILON as f64 / 2.0;
    let w = span.len().max(1) as f64;
    let big_t = (w - 1.0) / 2.0 + 1.0;
    let delta = |q: &Quadratic| {
        let top = q.d0.abs() + q.d1.abs() * big_t + 0.5 * q.d2.abs() * big_t * big_t;
        6.0 * u * top
    };
    let (dl, dh) = (delta(&nl), delta(&nh));
    let h_max = (0..span.len())
        .map(|i| nh.at(i as f64))
        .fold(0.0f64, |a, b| a.max(b.abs()));
    let power = crate::vector_power_error(lighting);
    let spec = s * (h_max + dh).max(1.0).powf((s - 1.0).max(0.0)) * dh + power;
    255.0 * ((m.kd * m.color.max_element()) as f64 * dl + m.ks as f64 * spec) + 1e-3
}
