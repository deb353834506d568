//! The span shader behind a `(Method, Backend)` pair, for code that drives
//! the rasterizer or a shader directly (robustness harnesses, stability
//! experiments) instead of rendering a [`Scene`](crate::Scene).
//!
//! [`SpanShader`] has an associated scratch type and generic methods, so it
//! cannot be a trait object; callers pass a [`ShaderVisitor`] instead, which
//! is monomorphised for each concrete shader. [`with_shader`]'s match is the
//! one dispatch from `(Method, Backend)` to a shader (`render` and
//! `render_into` go through it too): adding a backend adds arms to it, and
//! every visitor covers it without a change.

use segshade_raster::{Cull, ScreenVertex, Span, SpanShader, SpanTarget};
use segshade_reference as reference;
use segshade_scene::Lighting;
use segshade_simd as simd;

use crate::{Backend, Frame, Method, RenderError, RenderOptions};

/// Something to do with a span shader, whatever its concrete type.
pub trait ShaderVisitor {
    /// What the visit returns.
    type Output;
    /// Runs with the shader of the requested method and backend.
    fn visit<S: SpanShader>(self, shader: &S) -> Self::Output;
}

/// Draws screen-space triangles into a new frame with the visited shader
/// ([`seam::draw`](crate::seam::draw)): for driving the rasterizer without a scene.
#[derive(Clone, Copy, Debug)]
pub struct Draw<'a> {
    /// Image width and height.
    pub size: (u32, u32),
    /// Vertices (Gouraud lights them through its shader).
    pub verts: &'a [ScreenVertex],
    /// Triangles as indices into `verts` (out of range: skipped as invalid).
    pub tris: &'a [[u32; 3]],
    /// Facing rule.
    pub cull: Cull,
    /// Threads and intensity capture.
    pub options: RenderOptions,
}

impl ShaderVisitor for Draw<'_> {
    type Output = Frame;
    fn visit<S: SpanShader>(self, shader: &S) -> Frame {
        segshade_raster::draw(
            self.size.0,
            self.size.1,
            self.verts,
            self.tris,
            self.cull,
            shader,
            &self.options,
        )
    }
}

/// Builds the shader of `method` on `backend` (the SIMD backend in the
/// variant it carries) for `lighting` and hands it to `visitor`;
/// [`RenderError::Unsupported`] when the backend lacks the method,
/// [`RenderError::Lighting`] when the lighting is local and the method
/// assumes a constant `L` and `H`.
pub fn with_shader<V: ShaderVisitor>(
    method: Method,
    backend: Backend,
    lighting: &Lighting,
    visitor: V,
) -> Result<V::Output, RenderError> {
    crate::render::runnable(method, backend, lighting)?;
    let lit = *lighting;
    Ok(match (backend, method) {
        // Shades nothing, so both backends share it.
        (_, Method::Null) => visitor.visit(&Null),
        // Not a shader: the floor's frame has no pipeline (crate::floor).
        (_, Method::Floor | Method::FloorSpans) => {
            return Err(RenderError::Unsupported(method, backend));
        }
        (Backend::Scalar, Method::Exact) => visitor.visit(&reference::Exact::new(lit)),
        (Backend::Scalar, Method::Phong) => visitor.visit(&reference::Phong::new(lit)),
        (Backend::Scalar, Method::Gouraud) => visitor.visit(&reference::Gouraud::new(lit)),
        (Backend::Scalar, Method::Hybrid(l)) => {
            visitor.visit(&reference::Hybrid::new(lit, l as usize))
        }
        (Backend::Scalar, Method::Hermite(l)) => {
            visitor.visit(&reference::Hermite::new(lit, l as usize))
        }
        (Backend::Simd(o), Method::Hermite(l)) => {
            visitor.visit(&simd::Hermite::with_rsqrt(lit, l as usize, o.rsqrt))
        }
        (Backend::Scalar, Method::Adaptive(t)) => visitor.visit(&reference::Adaptive::new(lit, t)),
        (Backend::Scalar, Method::Flat) => visitor.visit(&reference::Flat::new(lit)),
        (Backend::Scalar, Method::Taylor) => visitor.visit(&reference::Taylor::new(lit)),
        (Backend::Simd(_), Method::Taylor) => visitor.visit(&simd::Taylor::new(lit)),
        // Refused by `runnable` above; the arm keeps the match whole.
        (Backend::Simd(_), Method::Exact) => {
            return Err(RenderError::Unsupported(method, backend));
        }
        (Backend::Simd(o), Method::Phong) => visitor.visit(&simd::Phong::with_options(lit, o)),
        (Backend::Simd(_), Method::Gouraud) => visitor.visit(&simd::Gouraud::new(lit)),
        (Backend::Simd(o), Method::Hybrid(l)) => {
            visitor.visit(&simd::Hybrid::with_options(lit, l as usize, o))
        }
        (Backend::Simd(o), Method::Adaptive(t)) => {
            visitor.visit(&simd::Adaptive::with_options(lit, t, o))
        }
        (Backend::Simd(_), Method::Flat) => visitor.visit(&simd::Flat::new(lit)),
        (Backend::Scalar, Method::Coarse(l)) => visitor.visit(&reference::Coarse::new(lit, l)),
        (Backend::Scalar, Method::CoarseReplicate(l)) => {
            visitor.visit(&reference::Coarse::replicate(lit, l))
        }
        (Backend::Simd(o), Method::Coarse(l)) => {
            visitor.visit(&simd::Coarse::with_rsqrt(lit, l, false, o.rsqrt))
        }
        (Backend::Simd(o), Method::CoarseReplicate(l)) => {
            visitor.visit(&simd::Coarse::with_rsqrt(lit, l, true, o.rsqrt))
        }
    })
}

/// The shader of [`Method::Null`]: visits every span and writes nothing.
#[derive(Clone, Copy, Debug, Default)]
pub struct Null;

impl SpanShader for Null {
    type Scratch = ();
    fn shade_span(&self, _: &Span, _: SpanTarget<'_>, _: &mut ()) {}
}

/// Counts spans by width as it visits them (writes nothing).
#[derive(Debug, Default)]
pub(crate) struct SpanCounter {
    pub(crate) widths: std::sync::Mutex<Vec<u64>>,
}

impl SpanShader for SpanCounter {
    type Scratch = ();
    fn shade_span(&self, s: &Span, _: SpanTarget<'_>, _: &mut ()) {
        let w = s.len();
        // A poisoned lock only means another band panicked; counts stay usable.
        let mut v = self.widths.lock().unwrap_or_else(|e| e.into_inner());
        if v.len() <= w {
            v.resize(w + 1, 0);
        }
        v[w] += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Batch, Figure, RenderOptions, Rsqrt, Scene, SimdOptions, Strategy, render};

    /// Both backends, and the SIMD one also in a variant far from its default.
    fn backends() -> [Backend; 3] {
        let far = SimdOptions {
            rsqrt: Rsqrt::Estimate,
            batch: Batch::Four,
            strategy: Strategy::Span,
        };
        [Backend::Scalar, Backend::SIMD, Backend::Simd(far)]
    }

    /// Visits and does nothing: tells a dispatched shader from a refusal.
    struct Visited;

    impl ShaderVisitor for Visited {
        type Output = ();
        fn visit<S: SpanShader>(self, _: &S) {}
    }

    #[test]
    fn the_dispatch_refuses_exactly_what_supports_denies() {
        let lit = Lighting::default();
        for backend in backends() {
            for method in [
                Method::Exact,
                Method::Phong,
                Method::Gouraud,
                Method::Hybrid(3),
                Method::Hermite(8),
                Method::Coarse(4),
                Method::CoarseReplicate(4),
                Method::Adaptive(50),
                Method::Flat,
                Method::Null,
            ] {
                let r = with_shader(method, backend, &lit, Visited);
                assert_eq!(r.is_ok(), backend.supports(method), "{method} on {backend}");
                if let Err(e) = r {
                    assert_eq!(e, RenderError::Unsupported(method, backend));
                }
            }
        }
    }

    /// Renders through the visitor, to check it against [`render`].
    struct RenderScene<'a>(&'a Scene, RenderOptions);

    impl ShaderVisitor for RenderScene<'_> {
        type Output = crate::Frame;
        fn visit<S: SpanShader>(self, shader: &S) -> crate::Frame {
            segshade_raster::render(self.0, shader, &self.1)
        }
    }

    #[test]
    fn the_visited_shader_is_the_one_render_uses() {
        let scene = Scene::new(&Figure::Sphere.mesh(200), 48, 32.0).unwrap();
        let options = RenderOptions::default();
        for backend in backends() {
            for method in [
                Method::Exact,
                Method::Phong,
                Method::Gouraud,
                Method::Hybrid(4),
                Method::Hermite(8),
                Method::Coarse(4),
                Method::CoarseReplicate(2),
                Method::Adaptive(50),
                Method::Flat,
            ] {
                if !backend.supports(method) {
                    continue;
                }
                let via = with_shader(
                    method,
                    backend,
                    &scene.lighting,
                    RenderScene(&scene, options),
                )
                .unwrap();
                let direct = render(&scene, method, backend, &options).unwrap();
                assert_eq!(via, direct, "{method} on {backend}");
            }
        }
    }
}
