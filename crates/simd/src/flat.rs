//! `flat`: a constant colour with the same coverage and depth test — the
//! floor every method is measured against (docs/design.md §6). Eight pixels per
//! vector: depths, one compare, two blends, two stores.

use glam::Vec3;
use segshade_raster::{Span, SpanShader, SpanTarget};
use segshade_scene::Lighting;

use crate::lanes::F8;
use crate::pixels::depth;
use crate::pixels::{Chunks, Color, Kernel, Sink, for_chunks, with_sink};

/// Constant-colour fill with depth test: the scalar
/// [`segshade_reference::Flat`]'s colour, 8 pixels per vector.
#[derive(Clone, Copy, Debug)]
pub struct Flat(segshade_reference::Flat);

impl Flat {
    /// Fills with the material's ambient + diffuse colour under full light
    /// (the scalar method's colour).
    pub fn new(lighting: Lighting) -> Flat {
        Flat(segshade_reference::Flat::new(lighting))
    }

    /// The colour written to every visible pixel.
    #[inline]
    pub fn rgb(&self) -> Vec3 {
        self.0.rgb()
    }

    /// The same, packed.
    #[inline]
    pub fn color(&self) -> u32 {
        self.0.color()
    }
}

struct Run<'a>(&'a Flat, &'a Span);

struct Fill<'a>(&'a Span, Color);

impl Chunks for Fill<'_> {
    #[inline(always)]
    fn chunk(&mut self, i0: usize) -> (F8, Color) {
        (depth(self.0, i0), self.1)
    }
}

impl Kernel for Run<'_> {
    #[inline(always)]
    fn run<S: Sink>(&self, px: &mut S) {
        let (flat, span) = (self.0, self.1);
        let c = Color::Packed(flat.color(), flat.rgb());
        for_chunks(px, span.len(), &mut Fill(span, c));
    }
}

impl SpanShader for Flat {
    type Scratch = ();
    // Inlined into the loop over a triangle's spans: a span's call costs
    // more than its few chunks on small triangles.
    #[inline(always)]
    fn shade_span(&self, span: &Span, target: SpanTarget<'_>, _: &mut ()) {
        with_sink(target, &Run(self, span));
    }
}
