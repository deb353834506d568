//! `gouraud`: lighting at the vertices only (paper, Gouraud's step 3), the
//! intensities interpolated linearly along the edges and the span (step 4).
//! The shader lights each vertex for the rasterizer
//! ([`SpanShader::light_vertex`](segshade_raster::SpanShader::light_vertex):
//! [`Lighting::shade_vertex`] of the vertex normal), which interpolates the
//! vertex intensities into each span's `c` and `dc`.

use glam::Vec3;
use segshade_raster::{ScreenVertex, Span};
use segshade_scene::Lighting;

use crate::pixels::{Pixels, Shade, span_shader};

/// Gouraud shading.
#[derive(Clone, Copy, Debug, Default)]
pub struct Gouraud {
    lighting: Lighting,
}

impl Gouraud {
    /// Gouraud shading for `lighting`, applied at the vertices.
    pub fn new(lighting: Lighting) -> Gouraud {
        Gouraud { lighting }
    }

    /// Light and material.
    pub fn lighting(&self) -> &Lighting {
        &self.lighting
    }

    /// The intensity of vertex `v` (step 3): its normal lit at its screen
    /// point ([`Lighting::shade_vertex_at`]).
    #[inline]
    pub fn light_vertex(&self, v: &ScreenVertex) -> Vec3 {
        self.lighting.shade_vertex_at(v.n, Vec3::new(v.x, v.y, v.z))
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
