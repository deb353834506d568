//! segshade: the one API that users, the CLI and the benches call.
//!
//! It names the methods ([`Method`]) and backends ([`Backend`]), renders a
//! [`Scene`] with any of them in one call ([`render`], or [`render_into`] a
//! reused frame) and scores a frame against the ground truth
//! ([`metrics::compare`]). Nothing below this crate knows more than one
//! backend exists.
//!
//! The SIMD backend's variants (reciprocal square root, endpoint batch width
//! and batching strategy: [`SimdOptions`]) are an option of the backend,
//! [`Backend::Simd`]; [`Backend::SIMD`] is its default variant. A
//! [`Variant`] spells a method and its variant in one string, e.g.
//! `hybrid:8@b4+span+estimate`.
//!
//! ```
//! use segshade::{Backend, Figure, Method, RenderOptions, Rsqrt, Scene, SimdOptions};
//! use segshade::{metrics, render};
//! let scene = Scene::new(&Figure::Sphere.mesh(200), 128, 32.0)?;
//! let options = RenderOptions::default();
//! let exact = render(&scene, Method::Exact, Backend::Scalar, &options)?;
//! // The paper's method on the SIMD backend, with the raw rsqrt estimate.
//! let estimate = Backend::Simd(SimdOptions { rsqrt: Rsqrt::Estimate, ..SimdOptions::default() });
//! let hybrid = render(&scene, Method::Hybrid(8), estimate, &options)?;
//! let gouraud = render(&scene, Method::Gouraud, Backend::Scalar, &options)?;
//! // The paper's claim: more realistic than Gouraud.
//! let (h, g) = (metrics::compare(&hybrid, &exact)?, metrics::compare(&gouraud, &exact)?);
//! assert!(h.rmse < g.rmse);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod backend;
pub mod floor;
pub mod image;
mod method;
pub mod metrics;
mod render;
pub mod shaders;
pub mod timing;

pub use backend::{Backend, Variant};
pub use method::{DEFAULT_BUDGET, MAX_BUDGET, MAX_SEGMENT, Method, ParseMethodError};
pub use render::{
    MAX_SIZE, RenderError, RenderSubject, SharedFrame, render, render_into, runnable,
};

pub use segshade_raster::{Frame, RenderOptions, RenderStats};
pub use segshade_scene::{
    Camera, Cull, DEFAULT_POINT_LIGHT, Figure, InputError, Light, Lighting, MAX_SHININESS,
    Material, Mesh, MeshError, ParseFigureError, Scene, SceneError, Viewer, Winding, obj,
};

pub use segshade_simd::{
    Batch, ParseOptionsError, RENAMED_TOKENS, Rsqrt, SimdOptions, Strategy, renamed_tokens,
    twin_tolerance,
};

/// The rasterizer's seam, for code that drives it with span shaders of its
/// own or without a scene (the robustness harness, the stability atlas):
/// spans and what a shader writes them into, the placement of the hybrid's
/// segments in a span ([`seam::Segments`]), screen-space vertices, the
/// raster entry points and the triangle setup. [`shaders`]
/// names the span shader of any method and backend.
pub mod seam {
    pub use segshade_raster::setup;
    pub use segshade_raster::{
        BACKGROUND, Band, Cull, ScreenVertex, Segment, Segments, Span, SpanShader, SpanTarget,
        draw, quantize, render as render_with_shader,
    };
    /// The adaptive method's placement (per group of spans, segments as
    /// long as its error bound allows), for code that draws where its
    /// segments lie.
    pub use segshade_reference::adaptive::Placer;
}
