//! The span shader behind a `(Method, Backend)` pair, for code that drives
//! the rasterizer or a shader directly (robustness harnesses, stability
//! experiments) instead of rendering a [`Scene`](crate::Scene).
//!
//! [`SpanShader`] has an associated scratch type and generic methods, so it
//! cannot be a trait object; callers pass a [`ShaderVisitor`] instead, which
//! is monomorphised for each concrete shader. Adding a backend adds arms to
//! [`with_shader_variant`]'s match (which `render_into` also goes through), and every
//! visitor covers it without a change.

use segshade_raster::{Cull, ScreenVertex, SpanShader};
use segshade_reference as reference;
use segshade_scene::Lighting;
use segshade_simd as simd;

use crate::{Backend, Frame, Method, RenderError, RenderOptions, SimdOptions};

/// Something to do with a span shader, whatever its concrete type.
pub trait ShaderVisitor {
    /// What the visit returns.
    type Output;
    /// Runs with the shader of the requested method and backend.
    fn visit<S: SpanShader>(self, shader: &S) -> Self::Output;
}

/// Draws screen-space triangles into a new frame with the visited shader
/// ([`segshade_raster::draw`]): for driving the rasterizer without a scene.
#[derive(Clone, Copy, Debug)]
pub struct Draw<'a> {
    /// Image width and height.
    pub size: (u32, u32),
    /// Vertices (for Gouraud, `c` must hold their intensities).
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

/// Builds the shader of `method` on `backend` for `lighting` and hands it to
/// `visitor`; [`RenderError::Unsupported`] when the backend lacks the method.
/// The SIMD backend runs its default variant ([`SimdOptions::default`]).
pub fn with_shader<V: ShaderVisitor>(
    method: Method,
    backend: Backend,
    lighting: &Lighting,
    visitor: V,
) -> Result<V::Output, RenderError> {
    with_shader_variant(method, backend, &SimdOptions::default(), lighting, visitor)
}

/// [`with_shader`] with the SIMD variant given (ignored by the scalar backend).
pub fn with_shader_variant<V: ShaderVisitor>(
    method: Method,
    backend: Backend,
    variant: &SimdOptions,
    lighting: &Lighting,
    visitor: V,
) -> Result<V::Output, RenderError> {
    if !backend.supports(method) {
        return Err(RenderError::Unsupported(method, backend));
    }
    let lit = *lighting;
    Ok(match (backend, method) {
        (Backend::Scalar, Method::Exact) => visitor.visit(&reference::Exact::new(lit)),
        (Backend::Scalar, Method::Phong) => visitor.visit(&reference::Phong::new(lit)),
        (Backend::Scalar, Method::Gouraud) => visitor.visit(&reference::Gouraud::new(lit)),
        (Backend::Scalar, Method::Hybrid(l)) => {
            visitor.visit(&reference::Hybrid::new(lit, l as usize))
        }
        (Backend::Scalar, Method::Flat) => visitor.visit(&reference::Flat::new(lit)),
        (Backend::Simd, Method::Exact) => return Err(RenderError::Unsupported(method, backend)),
        (Backend::Simd, Method::Phong) => {
            visitor.visit(&simd::Phong::with_rsqrt(lit, variant.rsqrt))
        }
        (Backend::Simd, Method::Gouraud) => visitor.visit(&simd::Gouraud::new(lit)),
        (Backend::Simd, Method::Hybrid(l)) => {
            visitor.visit(&simd::Hybrid::with_options(lit, l as usize, *variant))
        }
        (Backend::Simd, Method::Flat) => visitor.visit(&simd::Flat::new(lit)),
        // Shades nothing, so both backends share it.
        (_, Method::Null) => visitor.visit(&Null),
    })
}

/// The shader of [`Method::Null`]: visits every span and writes nothing.
#[derive(Clone, Copy, Debug, Default)]
pub struct Null;

impl SpanShader for Null {
    type Scratch = ();
    fn shade_span(
        &self,
        _: &segshade_raster::Span,
        _: segshade_raster::SpanTarget<'_>,
        _: &mut (),
    ) {
    }
}

/// Counts spans by width as it visits them (writes nothing).
#[derive(Debug, Default)]
pub(crate) struct SpanCounter {
    pub(crate) widths: std::sync::Mutex<Vec<u64>>,
}

impl SpanShader for SpanCounter {
    type Scratch = ();
    fn shade_span(
        &self,
        s: &segshade_raster::Span,
        _: segshade_raster::SpanTarget<'_>,
        _: &mut (),
    ) {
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
    use crate::{Figure, RenderOptions, Scene, render_with};

    /// Renders through the visitor, to check it against [`render_with`].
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
        for backend in Backend::ALL {
            for method in [
                Method::Exact,
                Method::Phong,
                Method::Gouraud,
                Method::Hybrid(4),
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
                let direct = render_with(&scene, method, backend, &options).unwrap();
                assert_eq!(via, direct, "{method} on {backend}");
            }
        }
    }
}
