//! The shared rasterizer of segshade (docs/design.md §3): every shading method plugs
//! into the same coverage, so comparisons isolate shading.
//!
//! ```text
//! mesh ─► transform & project ─► triangle setup ─► spans ─► span shader ─► frame
//!         (pipeline)               (setup)          (Span)   (SpanShader)    (Frame)
//! ```
//!
//! - [`setup`]: fixed-point triangle setup with the top-left fill rule at pixel
//!   centres (watertight: pixels on a shared edge belong to exactly one
//!   triangle), back-face culling, and attribute planes for depth, normal and
//!   Gouraud intensity, affine in screen space.
//! - [`Span`]: one row of one triangle, `y, x0..x1` with start values and
//!   per-pixel increments — what the paper's incremental formulas consume.
//! - [`SpanShader`]: the seam every method implements. It receives exactly
//!   the pixels of its span ([`SpanTarget`]), so it cannot write elsewhere.
//! - [`pipeline`]: projection of a [`segshade_scene::Scene`], skipping and
//!   counting invalid triangles, and bands of rows for threads (each thread
//!   owns its rows; frames are bit-identical for any thread count).
#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod frame;
pub mod pipeline;
pub mod setup;

pub use frame::{
    BACKGROUND, Band, Frame, RenderStats, pack_rgba, quantize, quantize_levels, quantize_rgb,
    quantize_rgb_f64,
};
pub use pipeline::{Cull, RenderOptions, ScreenVertex, draw, render, render_into};

use glam::Vec3;

/// One row of one triangle: pixels `x0..x1` (half-open) of row `y`, with the
/// attribute values at the centre of pixel `x0` and their per-pixel increments.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Span {
    /// Row (0 at the top).
    pub y: u32,
    /// First pixel.
    pub x0: u32,
    /// One past the last pixel.
    pub x1: u32,
    /// Depth at `x0` (NDC depth mapped to `[0, 1]`; smaller is nearer).
    pub z: f32,
    /// Depth increment per pixel.
    pub dz: f32,
    /// Interpolated (not normalised) vertex normal at `x0`.
    pub n: Vec3,
    /// Normal increment per pixel (the paper's `ΔN`).
    pub dn: Vec3,
    /// Gouraud intensity (RGB) at `x0`; zero unless the shader asked for it.
    pub c: Vec3,
    /// Gouraud intensity increment per pixel.
    pub dc: Vec3,
}

impl Span {
    /// Number of pixels, `x1 - x0` (0 when `x1 ≤ x0`).
    #[inline]
    pub fn len(&self) -> usize {
        self.x1.saturating_sub(self.x0) as usize
    }

    /// Whether the span has no pixels.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Exactly the pixels of one span: `color[i]` and `depth[i]` are pixel `x0 + i`.
pub struct SpanTarget<'a> {
    /// Packed RGBA8 colours ([`pack_rgba`]).
    pub color: &'a mut [u32],
    /// Depth buffer; a fragment is kept where its depth is `<` the stored one.
    pub depth: &'a mut [f32],
    /// When the frame captures intensities: the RGB intensity of each kept
    /// pixel before quantisation (clamped to `[0, 1]`).
    pub intensity: Option<&'a mut [Vec3]>,
}

/// A shading method, applied span by span: the seam between the shared
/// rasterizer and every method of every backend.
///
/// Implementations must write only through the [`SpanTarget`] they are given
/// (which the types enforce), depth-test with `<`, and produce finite, in-range
/// colours for any span, including empty ones, NaN or infinite values and
/// zero-length normals (docs/design.md §4).
pub trait SpanShader: Sync {
    /// Per-band scratch memory (e.g. endpoint batches), created once per band.
    type Scratch: Default + Send;

    /// Whether spans must carry Gouraud vertex intensities (`c`, `dc`).
    fn needs_vertex_intensity(&self) -> bool {
        false
    }

    /// Shades one span.
    fn shade_span(&self, span: &Span, target: SpanTarget<'_>, scratch: &mut Self::Scratch);

    /// Shades all spans of one triangle that fall in `band`, in row order. The
    /// default calls [`SpanShader::shade_span`] for each; a backend may batch
    /// across spans instead.
    fn shade_spans(&self, spans: &[Span], band: &mut Band<'_>, scratch: &mut Self::Scratch) {
        for s in spans {
            self.shade_span(s, band.span_target(s), scratch);
        }
    }
}
