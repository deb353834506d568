//! `gouraud`: the vertex intensities interpolated along the span, 8 pixels
//! per vector. `c + dc·i` (`Span::intensity_at`) is evaluated unfused like the scalar reference and
//! quantised with the same clamp and rounding, so the frames are identical.

use segshade_raster::{Span, SpanShader, SpanTarget};
use segshade_scene::Lighting;

use crate::lanes::{F8, clamp0};
use crate::pixels::{Chunks, Color, Kernel, Sink, for_chunks, with_sink};
use crate::pixels::{depth, intensities};

/// Gouraud shading: the scalar [`segshade_reference::Gouraud`]'s vertex
/// lighting, its interpolation 8 pixels per vector.
#[derive(Clone, Copy, Debug, Default)]
pub struct Gouraud(segshade_reference::Gouraud);

impl Gouraud {
    /// Gouraud shading for `lighting`, applied at the vertices (the
    /// scalar reference's vertex lighting,
    /// [`segshade_reference::Gouraud::light_vertex`]).
    pub fn new(lighting: Lighting) -> Gouraud {
        Gouraud(segshade_reference::Gouraud::new(lighting))
    }

    /// Light and material.
    pub fn lighting(&self) -> &Lighting {
        self.0.lighting()
    }
}

struct Run<'a>(&'a Span);

impl Chunks for Run<'_> {
    #[inline(always)]
    fn chunk(&mut self, i0: usize) -> (F8, Color) {
        let span = self.0;
        let levels = intensities(span, i0).map(|c| clamp0(c, 1.0) * F8::splat(255.0));
        (depth(span, i0), Color::Levels(levels))
    }
}

impl Kernel for Run<'_> {
    #[inline(always)]
    fn run<S: Sink>(&self, px: &mut S) {
        for_chunks(px, self.0.len(), &mut Run(self.0));
    }
}

impl SpanShader for Gouraud {
    type Scratch = ();
    fn needs_vertex_intensity(&self) -> bool {
        true
    }
    fn light_vertex(&self, v: &segshade_raster::ScreenVertex) -> glam::Vec3 {
        self.0.light_vertex(v)
    }
    // Inlined into the loop over a triangle's spans (as `Flat`'s).
    #[inline(always)]
    fn shade_span(&self, span: &Span, target: SpanTarget<'_>, _: &mut ()) {
        with_sink(target, &Run(span));
    }
}
