//! `flat`: a constant colour with the same coverage and depth test — not a
//! shading method but the floor every method is measured against: the cost
//! of touching the pixels at all (DESIGN §6).

use glam::Vec3;
use segshade_raster::{Span, SpanShader, SpanTarget, quantize_rgb};
use segshade_scene::Lighting;

use crate::depth_at;

/// Constant-colour fill with depth test.
#[derive(Clone, Copy, Debug)]
pub struct Flat {
    /// The packed colour written to every visible pixel.
    pub color: u32,
}

impl Flat {
    /// Fills with the material's ambient + diffuse colour under full light.
    pub fn new(lighting: Lighting) -> Flat {
        Flat { color: quantize_rgb(lighting.ambient + lighting.diffuse + Vec3::ZERO) }
    }
}

impl SpanShader for Flat {
    type Scratch = ();
    fn shade_span(&self, span: &Span, target: SpanTarget<'_>, _: &mut ()) {
        for (i, (c, d)) in target.color.iter_mut().zip(target.depth.iter_mut()).enumerate() {
            let z = depth_at(span, i);
            if z < *d {
                *d = z;
                *c = self.color;
            }
        }
    }
}
