//! `hybrid(L)`: the paper's method. Phong at the ends of digital segments of
//! `L` pixels along the span, Gouraud (linear) interpolation between them.
//!
//! Step 4 — the segments lie where [`Segments`] places them: from the span's
//! first pixel `x0` in steps of `L`, the last one ending at the span's last
//! pixel `x1 − 1` and possibly shorter. Neighbouring segments share their
//! common endpoint, so a span of `w` pixels is lit at `⌈(w − 1)/L⌉ + 1`
//! points.
//!
//! Step 5 — the normal at endpoint `x0 + k·L` is `N1 + ΔN·(k·L)` (the paper's
//! accumulated `ΔN·2^k`, as a product: [`Span::normal_at`]), the last endpoint's is the
//! span's end normal `N1 + ΔN·(w − 1)`; each is normalised and lit.
//!
//! Step 6 — inside a segment from `a` to `b`, pixel `a + t` gets
//! `I_a + (I_b − I_a)/(b − a) · t` (the paper's `I_v = I1 + (I2 − I1)/2^k · (v − x1)`,
//! with `x1` the segment's start).
//!
//! `L = 1` lights every pixel with the same normals as [`crate::Phong`], so
//! `hybrid(1)` equals `phong` pixel for pixel.

use glam::Vec3;
use segshade_raster::{Segments, Span};
use segshade_scene::{Lighting, normalize_or_zero};

use crate::pixels::{Pixels, Shade, span_shader};

/// The hybrid method with segments of `segment` pixels.
#[derive(Clone, Copy, Debug)]
pub struct Hybrid {
    lighting: Lighting,
    segment: usize,
}

impl Hybrid {
    /// The hybrid method for `lighting` with segments of `segment` pixels
    /// (`segment` is raised to at least 1).
    pub fn new(lighting: Lighting, segment: usize) -> Hybrid {
        Hybrid {
            lighting,
            segment: segment.max(1),
        }
    }

    /// Light and material.
    pub fn lighting(&self) -> &Lighting {
        &self.lighting
    }

    /// Segment length `L ≥ 1` (the paper uses powers of two, 2 to 16).
    pub fn segment(&self) -> usize {
        self.segment
    }
}

impl Shade for Hybrid {
    fn shade<P: Pixels>(&self, span: &Span, px: &mut P) {
        fill_segments(
            &self.lighting,
            span,
            &Segments::new(span.len(), self.segment),
            px,
        );
    }
}

/// Steps 4–6 for any placement: lights the endpoints of `segs` (the
/// placement of `span`'s first `segs.width()` pixels) and fills between
/// them — the hybrid's rule, shared by every placement ([`crate::adaptive`]).
#[inline(always)]
pub(crate) fn fill_segments<P: Pixels>(
    lighting: &Lighting,
    span: &Span,
    segs: &Segments,
    px: &mut P,
) {
    // The lighting's kind is decided once per span: the default one keeps
    // its endpoints free of the local lighting's positions.
    if lighting.is_local() {
        return fill_local(lighting, span, segs, px);
    }
    let light = |i: usize| lighting.shade(normalize_or_zero(span.normal_at(i)));
    fill_lit(span, segs, px, light);
}

/// [`fill_segments`] under a local lighting: each endpoint lit at its
/// screen point. Out of line, so that the default lighting's code stays as
/// it was.
#[inline(never)]
fn fill_local<P: Pixels>(lighting: &Lighting, span: &Span, segs: &Segments, px: &mut P) {
    let light =
        |i: usize| lighting.shade_at(normalize_or_zero(span.normal_at(i)), span.screen_at(i));
    fill_lit(span, segs, px, light);
}

/// [`fill_segments`] with the endpoints lit by `light(i)`.
#[inline(always)]
fn fill_lit<P: Pixels>(span: &Span, segs: &Segments, px: &mut P, light: impl Fn(usize) -> Vec3) {
    let w = segs.width();
    if w == 0 {
        return;
    }
    let last = w - 1;
    // Step 4: walk the segments [a, b] where `Segments` places them.
    // Intensities are kept in 8-bit levels (× 255) so that the fill
    // rounds without a clamp: between clamped endpoints it cannot leave
    // [0, 255].
    let mut la = light(0) * 255.0;
    for seg in segs.iter() {
        // Step 5: light the segment's far end (its near end is shared).
        let lb = light(seg.b) * 255.0;
        // Step 6: linear interpolation for the pixels a .. b − 1.
        let slope = (lb - la) * seg.inv_len;
        px.fill_levels(span, seg.a, seg.b, la, slope);
        la = lb;
    }
    // The span's last pixel is an endpoint: its own Phong value.
    if px.test(last, span.depth_at(last)) {
        px.put_levels(last, la);
    }
}

span_shader!(Hybrid, vertex_intensity = false);
