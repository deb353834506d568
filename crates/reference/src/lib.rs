//! The scalar reference: every shading method of segshade, written to be read.
//!
//! This crate is the executable spec (in the manner of BLAKE3's
//! `reference_impl`): plain `f32`/`f64` code, no `unsafe`, no tuning beyond
//! what keeps it honest as a baseline. The SIMD backend is tested against it.
//! Each method is a [`SpanShader`](segshade_raster::SpanShader); the comments
//! follow the paper's numbered steps (Romanyuk & Kozhukhovskyi):
//!
//! 1–2. face normals, vertex normals as their mean — `segshade_scene::Mesh`;
//! 3.   normals along the edges, per scanline — the rasterizer's attribute
//!      planes give each span its start normal `N1` and increment `ΔN`;
//! 4–6. per span: [`hybrid`] splits it into segments of `L = 2^k` pixels,
//!      lights their ends by Phong and fills between by Gouraud interpolation;
//!      [`hermite`] fills between by cubic Hermite interpolation of the
//!      endpoints' intensities and their analytic slopes.
//!      [`adaptive`] places the segments per span, as long as a derived bound
//!      on the interpolation error allows.
//!
//! The baselines are [`exact`] (the ground truth, `f64` throughout), [`phong`]
//! (classic per-pixel Phong in `f32`), [`taylor`] (Bishop & Weimer's fast
//! Phong: the normalised dot products expanded to second order along the
//! span, by forward differences), [`gouraud`] (intensities at the
//! vertices only) and [`flat`] (a constant colour with the same coverage and
//! depth test: the cost of touching the pixels at all).
//!
//! The rules shared by every method and backend are the rasterizer's, not
//! this crate's: pixel `i` of a span has depth
//! [`Span::depth_at`](segshade_raster::Span::depth_at) and normal
//! [`Span::normal_at`](segshade_raster::Span::normal_at) (one unfused `f32`
//! multiply and one add each), and the hybrid's segments lie where
//! [`Segments`](segshade_raster::Segments) says.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod adaptive;
pub mod bounds;
pub mod coarse;
pub mod exact;
pub mod flat;
pub mod gouraud;
pub mod hermite;
pub mod hybrid;
pub mod phong;
pub mod pixels;
pub mod taylor;

pub use adaptive::Adaptive;
pub use coarse::Coarse;
pub use exact::Exact;
pub use flat::Flat;
pub use gouraud::Gouraud;
pub use hermite::Hermite;
pub use hybrid::Hybrid;
pub use phong::Phong;
pub use taylor::Taylor;
