//! `gouraud`: the vertex intensities interpolated along the span, 8 pixels
//! per vector. `c + dc·i` (`Span::intensity_at`) is evaluated unfused like the scalar reference and
//! quantised with the same clamp and rounding, so the frames are identical.

use segshade_raster::{Span, SpanShader, SpanTarget};
use segshade_scene::Lighting;

use crate::lanes::{F8, clamp0};
use crate::pixels::{Chunks, Color, Kernel, Sink, for_chunks, with_sink};
use crate::pixels::{depth, intensities};

/// Gouraud shading.
#[derive(Clone, Copy, Debug, Default)]
pub struct Gouraud;

impl Gouraud {
    /// Gouraud shading (the lighting is applied at the vertices, by the rasterizer).
    pub fn new(_lighting: Lighting) -> Gouraud {
        Gouraud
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
    fn shade_span(&self, span: &Span, target: SpanTarget<'_>, _: &mut ()) {
        with_sink(target, &Run(span));
    }
}
