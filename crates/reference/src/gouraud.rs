//! `gouraud`: lighting at the vertices only (paper, Gouraud's step 3), the
//! intensities interpolated linearly along the edges and the span (step 4).
//! The rasterizer interpolates the vertex intensities into each span's `c`
//! and `dc`; the vertex intensities are [`Lighting::shade`] of the vertex normals.

use segshade_raster::Span;
use segshade_scene::Lighting;

use crate::pixels::{Pixels, Shade, span_shader};

/// Gouraud shading.
#[derive(Clone, Copy, Debug, Default)]
pub struct Gouraud;

impl Gouraud {
    /// Gouraud shading (the lighting is applied at the vertices, by the rasterizer).
    pub fn new(_lighting: Lighting) -> Gouraud {
        Gouraud
    }
}

impl Shade for Gouraud {
    fn shade<P: Pixels>(&self, span: &Span, px: &mut P) {
        for i in 0..span.len() {
            if px.test(i, span.depth_at(i)) {
                px.put(i, span.intensity_at(i));
            }
        }
    }
}

span_shader!(Gouraud, vertex_intensity = true);
