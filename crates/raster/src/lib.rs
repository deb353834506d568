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
//!   per-pixel increments — what the paper's incremental formulas consume —
//!   and the stepping rule every method shares ([`Span::depth_at`],
//!   [`Span::normal_at`]).
//! - [`Segments`]: where the hybrid method's digital segments lie in a span
//!   (the placement; the fill stays with each backend).
//! - [`SpanShader`]: the seam every method implements. It receives exactly
//!   the pixels of its span ([`SpanTarget`]), so it cannot write elsewhere;
//!   a shader that interpolates vertex intensities (Gouraud) lights the
//!   vertices itself ([`SpanShader::light_vertex`]).
//! - [`pipeline`]: projection of a [`segshade_scene::Scene`], each triangle
//!   set up once per frame, skipping and counting invalid triangles, and
//!   bands of rows for threads (each thread owns its rows; frames are
//!   bit-identical for any thread count).
#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod frame;
pub mod pipeline;
pub mod setup;
mod span;

pub use frame::{
    BACKGROUND, Band, Frame, RenderStats, pack_rgba, quantize, quantize_levels, quantize_rgb,
    quantize_rgb_f64,
};
pub use pipeline::{Cull, RenderOptions, STRIP, clear_and_draw_bands, draw, render, render_into};
pub use span::{ScreenVertex, Segment, Segments, Span, SpanTarget};

use glam::Vec3;

/// A shading method, applied span by span: the seam between the shared
/// rasterizer and every method of every backend.
///
/// Implementations must write only through the [`SpanTarget`] they are given
/// (which the types enforce), depth-test with `<`, and produce finite, in-range
/// colours for any span, including empty ones, NaN or infinite values and
/// zero-length normals (docs/design.md §4).
pub trait SpanShader: Sync {
    /// Scratch memory (e.g. endpoint batches), one per drawing thread, kept
    /// with the frame between renders ([`render_into`]).
    type Scratch: Default + Send + Sync + 'static;

    /// Whether spans must carry Gouraud vertex intensities (`c`, `dc`). If
    /// so, the pipeline lights every vertex with
    /// [`SpanShader::light_vertex`] and interpolates the results; otherwise
    /// it lights nothing and spans carry zero intensity.
    fn needs_vertex_intensity(&self) -> bool {
        false
    }

    /// Whether spans must carry the triangle's depth plane
    /// ([`Span::z_anchor`], [`Span::dzdy`]), for a shader that takes depths
    /// off the span (coarse shading's grid samples under a local lighting).
    /// Otherwise the pipeline leaves them zero: computing them in every
    /// triangle's setup cost SIMD flat 1 % more instructions, and a few
    /// percent of its time, at 10^6 small triangles (docs/method.md §4.5).
    fn needs_depth_plane(&self) -> bool {
        false
    }

    /// The intensity (RGB) of vertex `v` (its normal `v.n` in world space,
    /// any length; its screen position and depth for a lighting that needs
    /// the world position), for a shader that [needs vertex
    /// intensities](SpanShader::needs_vertex_intensity): Gouraud's lighting
    /// at the vertices. Called by the pipeline only for such shaders; the
    /// default is zero.
    fn light_vertex(&self, v: &ScreenVertex) -> Vec3 {
        let _ = v;
        Vec3::ZERO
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
