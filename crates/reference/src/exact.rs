//! `exact`: the ground truth of every error figure. The interpolated normal
//! `n + dn·i`, its normalisation and the lighting are all evaluated in `f64`,
//! with `powf` for the specular term, from the same span as every method; a
//! local lighting's position is unprojected in `f64` from the pixel's centre
//! and its depth `z + dz·i` taken in `f64`.

use glam::DVec3;
use segshade_raster::Span;
use segshade_scene::Lighting;

use crate::pixels::{Pixels, Shade, span_shader};

/// Per-pixel Phong in `f64` (scalar only).
#[derive(Clone, Copy, Debug)]
pub struct Exact {
    lighting: Lighting,
}

impl Exact {
    /// The exact method for `lighting`.
    pub fn new(lighting: Lighting) -> Exact {
        Exact { lighting }
    }

    /// Light and material.
    pub fn lighting(&self) -> &Lighting {
        &self.lighting
    }
}

impl Shade for Exact {
    fn shade<P: Pixels>(&self, span: &Span, px: &mut P) {
        for i in 0..span.len() {
            if px.test(i, span.depth_at(i)) {
                px.put_f64(i, exact_at(&self.lighting, span, i));
            }
        }
    }
}

/// The exact intensity of pixel `i` of `span`: the normal `n + dn·i` in
/// `f64`, lit by [`Lighting::shade_f64_at`] at the pixel's centre and depth
/// `z + dz·i` (in `f64`). What [`Exact`] writes, for bound checks that need
/// it at pixels another span hides.
pub fn exact_at(lighting: &Lighting, span: &Span, i: usize) -> DVec3 {
    let t = i as f64;
    let normal = span.n.as_dvec3() + span.dn.as_dvec3() * t;
    if !lighting.is_local() {
        return lighting.shade_f64(normal);
    }
    lighting.shade_f64_at(normal, span.screen_at_f64(i))
}

span_shader!(Exact, vertex_intensity = false);
