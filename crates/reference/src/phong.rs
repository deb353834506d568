//! `phong`: classic Phong shading in `f32` — the paper's baseline. Per pixel:
//! interpolate the normal, normalise it (`1 / sqrt`), light it — at the
//! pixel's world position when the lighting is local.

use segshade_raster::Span;
use segshade_scene::{Lighting, normalize_or_zero};

use crate::pixels::{Pixels, Shade, span_shader};

/// Per-pixel Phong in `f32`.
#[derive(Clone, Copy, Debug)]
pub struct Phong {
    lighting: Lighting,
}

impl Phong {
    /// Classic Phong for `lighting`.
    pub fn new(lighting: Lighting) -> Phong {
        Phong { lighting }
    }

    /// Light and material.
    pub fn lighting(&self) -> &Lighting {
        &self.lighting
    }
}

impl Shade for Phong {
    fn shade<P: Pixels>(&self, span: &Span, px: &mut P) {
        // The lighting's kind is decided once per span: the default one
        // keeps its loop free of the local lighting's positions.
        let lit = &self.lighting;
        if lit.is_local() {
            return shade_local(lit, span, px);
        }
        for i in 0..span.len() {
            if px.test(i, span.depth_at(i)) {
                px.put(i, lit.shade(normalize_or_zero(span.normal_at(i))));
            }
        }
    }
}

/// [`Phong`] under a local lighting: each pixel lit at its screen point.
/// Out of line, so that the default lighting's loop stays as it was.
#[inline(never)]
fn shade_local<P: Pixels>(lit: &Lighting, span: &Span, px: &mut P) {
    for i in 0..span.len() {
        if px.test(i, span.depth_at(i)) {
            let n = normalize_or_zero(span.normal_at(i));
            px.put(i, lit.shade_at(n, span.screen_at(i)));
        }
    }
}

span_shader!(Phong, vertex_intensity = false);
