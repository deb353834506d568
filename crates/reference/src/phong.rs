//! `phong`: classic Phong shading in `f32` — the paper's baseline. Per pixel:
//! interpolate the normal, normalise it (`1 / sqrt`), light it.

use segshade_raster::{Span, SpanShader, SpanTarget};
use segshade_scene::{Lighting, normalize_or_zero};

use crate::pixels::{DepthTested, Pixels};
use crate::{depth_at, normal_at};

/// Per-pixel Phong in `f32`.
#[derive(Clone, Copy, Debug)]
pub struct Phong {
    /// Light and material.
    pub lighting: Lighting,
}

impl Phong {
    /// Classic Phong for `lighting`.
    pub fn new(lighting: Lighting) -> Phong {
        Phong { lighting }
    }

    /// Shades the pixels of `span` into `px`. Only pixels that pass the depth
    /// test are lit, as in any z-buffered Phong renderer.
    pub fn shade<P: Pixels>(&self, span: &Span, px: &mut P) {
        for i in 0..span.len() {
            if px.test(i, depth_at(span, i)) {
                px.put(i, self.lighting.shade(normalize_or_zero(normal_at(span, i))));
            }
        }
    }
}

impl SpanShader for Phong {
    type Scratch = ();
    fn shade_span(&self, span: &Span, target: SpanTarget<'_>, _: &mut ()) {
        self.shade(span, &mut DepthTested(target));
    }
}
