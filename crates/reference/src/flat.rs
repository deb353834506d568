//! `flat`: a constant colour with the same coverage and depth test — not a
//! shading method but the floor every method is measured against: the cost
//! of touching the pixels at all (docs/design.md §6).

use glam::Vec3;
use segshade_raster::{Span, SpanShader, SpanTarget, quantize_rgb};
use segshade_scene::Lighting;

use crate::pixels::{Pixels, Shade, shade_target};

/// Constant-colour fill with depth test.
#[derive(Clone, Copy, Debug)]
pub struct Flat {
    rgb: Vec3,
    color: u32,
}

impl Flat {
    /// Fills with the material's ambient + diffuse colour under full light.
    pub fn new(lighting: Lighting) -> Flat {
        let rgb = lighting.flat_color();
        Flat {
            rgb,
            color: quantize_rgb(rgb),
        }
    }

    /// The colour written to every visible pixel.
    #[inline]
    pub fn rgb(&self) -> Vec3 {
        self.rgb
    }

    /// The same, packed.
    #[inline]
    pub fn color(&self) -> u32 {
        self.color
    }
}

impl Shade for Flat {
    fn shade<P: Pixels>(&self, span: &Span, px: &mut P) {
        for i in 0..span.len() {
            if px.test(i, span.depth_at(i)) {
                px.put(i, self.rgb);
            }
        }
    }
}

impl SpanShader for Flat {
    type Scratch = ();
    fn shade_span(&self, span: &Span, mut target: SpanTarget<'_>, _: &mut ()) {
        if target.intensity.is_some() {
            return shade_target(self, span, target);
        }
        // The floor's own loop: the packed colour is stored as it is.
        target.fill_tested(span, self.color);
    }
}
