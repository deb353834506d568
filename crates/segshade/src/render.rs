//! Rendering a scene: one call for every method and backend.

use segshade_raster::{SpanShader, render_into as raster_into};

use crate::floor::Coverage;
use crate::shaders::{ShaderVisitor, with_shader};
use crate::{Backend, Frame, Lighting, Method, RenderOptions, Scene, Variant, timing};
use std::fmt;

/// Why a frame could not be rendered.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum RenderError {
    /// The backend does not implement the method.
    Unsupported(Method, Backend),
    /// The method assumes a directional light and an infinite viewer
    /// ([`Method::needs_constant_light`]) and the lighting is local.
    Lighting(Method),
    /// The image size is zero or too large.
    Size(u32, u32),
    /// The frame's buffers could not be allocated.
    Memory {
        /// Width of the frame.
        width: u32,
        /// Height of the frame.
        height: u32,
        /// Bytes the buffers needed.
        bytes: u64,
    },
}

impl fmt::Display for RenderError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RenderError::Unsupported(m, b) => write!(f, "the {b} backend has no method {m}"),
            RenderError::Lighting(m) => write!(
                f,
                "method {m} assumes a directional light and an infinite viewer (its \
                 derivation holds for a constant L and H); a point light or a local \
                 viewer is shaded by exact, phong, gouraud, hybrid:L, coarse:L, flat, null, floor and floor@spans"
            ),
            RenderError::Size(w, h) => {
                write!(
                    f,
                    "image size {w}×{h} is outside 1..={MAX_SIZE} pixels a side"
                )
            }
            RenderError::Memory {
                width,
                height,
                bytes,
            } => write!(
                f,
                "could not allocate {bytes} bytes for a {width}×{height} frame"
            ),
        }
    }
}

impl std::error::Error for RenderError {}

/// The largest image side accepted (the rasterizer's guard band is 2^19).
pub const MAX_SIZE: u32 = 16384;

/// Whether `backend` renders `method` under `lighting`: `Ok`, or
/// [`RenderError::Unsupported`] when the backend lacks the method, or
/// [`RenderError::Lighting`] when the lighting is local and the method
/// assumes a constant `L` and `H` ([`Method::needs_constant_light`]). The
/// one check behind [`render`], [`RenderSubject`] and the shader dispatch.
pub fn runnable(method: Method, backend: Backend, lighting: &Lighting) -> Result<(), RenderError> {
    if !backend.supports(method) {
        return Err(RenderError::Unsupported(method, backend));
    }
    if lighting.is_local() && method.needs_constant_light() {
        return Err(RenderError::Lighting(method));
    }
    Ok(())
}

/// Renders `scene` with `method` on `backend` (the SIMD backend in the
/// variant it carries) into a new frame. `options` sets the threads (0 or 1:
/// the calling thread; frames are bit-identical for every count) and
/// whether the float intensities before quantisation are kept (for
/// [`metrics::compare`](crate::metrics::compare)'s float error).
///
/// Errors: an image side outside `1..=MAX_SIZE`, a method the backend
/// lacks, buffers that cannot be allocated.
pub fn render(
    scene: &Scene,
    method: Method,
    backend: Backend,
    options: &RenderOptions,
) -> Result<Frame, RenderError> {
    let mut frame = Frame::new(0, 0);
    render_into(scene, method, backend, options, &mut frame)?;
    Ok(frame)
}

/// [`render`] into an existing frame, which is cleared and resized first.
/// Repeated renders (benchmarks, `compare --repeat`) reuse its memory, so
/// that they time the clearing of the buffers — part of every frame —
/// rather than the page faults of freshly allocated ones.
pub fn render_into(
    scene: &Scene,
    method: Method,
    backend: Backend,
    options: &RenderOptions,
    frame: &mut Frame,
) -> Result<(), RenderError> {
    let (w, h) = (scene.width, scene.height);
    check_size(w, h)?;
    if let Some(coverage) = Coverage::for_method(scene, method)? {
        return draw_floor(&coverage, options, frame);
    }
    /// Renders the scene with whichever shader the pair names.
    struct Into<'a> {
        scene: &'a Scene,
        options: &'a RenderOptions,
        frame: &'a mut Frame,
    }
    impl ShaderVisitor for Into<'_> {
        type Output = Result<(), RenderError>;
        fn visit<S: SpanShader>(self, shader: &S) -> Result<(), RenderError> {
            let (w, h, intensity) = (self.scene.width, self.scene.height, self.options.intensity);
            // Allocate fallibly here, so that the rasterizer's reset of the
            // frame allocates nothing and a size the machine cannot hold is
            // an error.
            reserve(self.frame, w, h, intensity)?;
            raster_into(self.scene, shader, self.options, self.frame);
            Ok(())
        }
    }
    let visitor = Into {
        scene,
        options,
        frame,
    };
    // A local lighting takes the pixels' world positions through the
    // scene's camera (the default lighting needs neither).
    let lighting = match scene.lighting.is_local() {
        true => scene.lighting.seen_by(&scene.camera, w, h),
        false => scene.lighting,
    };
    with_shader(method, backend, &lighting, visitor)?
}

/// The floor's frame into `frame`, allocated fallibly.
fn draw_floor(
    coverage: &Coverage,
    options: &RenderOptions,
    frame: &mut Frame,
) -> Result<(), RenderError> {
    let (w, h) = coverage.size();
    reserve(frame, w, h, options.intensity)?;
    coverage.draw(frame, options);
    Ok(())
}

/// [`RenderError::Size`] unless both sides are in `1..=MAX_SIZE`.
pub(crate) fn check_size(w: u32, h: u32) -> Result<(), RenderError> {
    match (1..=MAX_SIZE).contains(&w) && (1..=MAX_SIZE).contains(&h) {
        true => Ok(()),
        false => Err(RenderError::Size(w, h)),
    }
}

/// `frame`'s buffers reserved, fallibly, for a `w × h` frame (with the
/// intensities if `intensity`): a size the machine cannot hold is
/// [`RenderError::Memory`], not an abort.
pub(crate) fn reserve(
    frame: &mut Frame,
    w: u32,
    h: u32,
    intensity: bool,
) -> Result<(), RenderError> {
    frame
        .try_reserve_for(w, h, intensity)
        .map_err(|_| RenderError::Memory {
            width: w,
            height: h,
            bytes: Frame::bytes_for(w as u64 * h as u64, intensity),
        })
}

/// A frame several [`RenderSubject`]s render into in turn: the
/// configurations of one scene timed together share it, so that every
/// block starts with the frame buffers the previous block left in the
/// cache (as a benchmark of one configuration has them), not with buffers
/// of its own that the other configurations evicted.
pub type SharedFrame = std::rc::Rc<std::cell::RefCell<Frame>>;

/// A scene rendered by one method on one backend into a reused frame: the
/// [`timing::Subject`] of every timed figure.
pub struct RenderSubject<'a> {
    scene: &'a Scene,
    method: Method,
    /// The backend in the variant's options.
    backend: Backend,
    options: RenderOptions,
    frame: SharedFrame,
    /// The coverage of [`Method::Floor`] or [`Method::FloorSpans`], found
    /// once (untimed) when the subject is made.
    coverage: Option<Coverage>,
}

impl<'a> RenderSubject<'a> {
    /// The subject rendering `scene` with `variant` on `backend` (no
    /// intensity capture) into a frame of its own;
    /// [`RenderError::Unsupported`] up front when the backend lacks the
    /// method.
    pub fn new(
        scene: &'a Scene,
        variant: Variant,
        backend: Backend,
        threads: usize,
    ) -> Result<RenderSubject<'a>, RenderError> {
        RenderSubject::sharing(
            scene,
            variant,
            backend,
            threads,
            &SharedFrame::new(Frame::new(0, 0).into()),
        )
    }

    /// The subject rendering into `frame`, which other subjects may share
    /// (each frame is checksummed before the next subject renders). A
    /// floor's subject finds its coverage here, untimed.
    pub fn sharing(
        scene: &'a Scene,
        variant: Variant,
        backend: Backend,
        threads: usize,
        frame: &SharedFrame,
    ) -> Result<RenderSubject<'a>, RenderError> {
        let backend = variant.on(backend);
        runnable(variant.method, backend, &scene.lighting)?;
        Ok(RenderSubject {
            scene,
            method: variant.method,
            backend,
            options: RenderOptions {
                threads,
                intensity: false,
            },
            frame: frame.clone(),
            coverage: Coverage::for_method(scene, variant.method)?,
        })
    }

    /// The last frame rendered into this subject's frame (by it, or by a
    /// subject sharing the frame).
    pub fn last_frame(&self) -> std::cell::Ref<'_, Frame> {
        self.frame.borrow()
    }
}

impl timing::Subject for RenderSubject<'_> {
    fn frame(&mut self) -> Result<(), String> {
        if let Some(c) = &self.coverage {
            return draw_floor(c, &self.options, &mut self.frame.borrow_mut())
                .map_err(|e| e.to_string());
        }
        render_into(
            self.scene,
            self.method,
            self.backend,
            &self.options,
            &mut self.frame.borrow_mut(),
        )
        .map_err(|e| e.to_string())
    }

    fn checksum(&self) -> u64 {
        self.frame.borrow().checksum()
    }
}
