//! segshade: the one API that users, the CLI and the benches call.
//!
//! It names the methods ([`Method`]) and backends ([`Backend`]), renders a
//! [`Scene`] with any of them ([`render`]) and scores a frame against the
//! ground truth ([`metrics::compare`]). Nothing below this crate knows more
//! than one backend exists.
//!
//! The SIMD backend's variants (reciprocal square root, endpoint batch width
//! and batching strategy: [`SimdOptions`]) are chosen with [`render_simd`];
//! [`render`] uses their defaults. A [`Variant`] spells a method and its
//! variant in one string, e.g. `hybrid:8@b4+span+estimate`.
//!
//! ```
//! use segshade::{Backend, Figure, Method, Scene, render, metrics};
//! let scene = Scene::new(&Figure::Sphere.mesh(200), 128, 32.0).unwrap();
//! let exact = render(&scene, Method::Exact, Backend::Scalar, 1).unwrap();
//! let hybrid = render(&scene, Method::Hybrid(8), Backend::Scalar, 1).unwrap();
//! let gouraud = render(&scene, Method::Gouraud, Backend::Scalar, 1).unwrap();
//! // The paper's claim: more realistic than Gouraud.
//! let (h, g) = (metrics::compare(&hybrid, &exact)?, metrics::compare(&gouraud, &exact)?);
//! assert!(h.rmse < g.rmse);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod image;
pub mod metrics;
pub mod shaders;
pub mod timing;

use std::fmt;
use std::str::FromStr;

pub use segshade_raster::{Frame, RenderOptions, RenderStats};
pub use segshade_scene::{
    Camera, Cull, Figure, InputError, Lighting, MAX_SHININESS, Material, Mesh, MeshError,
    ParseFigureError, Scene, SceneError, Winding, obj,
};

pub use segshade_simd::{
    Batch, ParseOptionsError, RENAMED_TOKENS, Rsqrt, SimdOptions, Strategy, renamed_tokens,
    twin_tolerance,
};

use segshade_raster::{SpanShader, render_into as raster_into};

/// A shading method (docs/design.md §4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Method {
    /// Per-pixel Phong in `f64`: the ground truth (scalar only).
    Exact,
    /// Classic per-pixel Phong in `f32`.
    Phong,
    /// Lighting at the vertices, linear interpolation.
    Gouraud,
    /// The paper's method: Phong at the ends of segments of `L ≥ 1` pixels, Gouraud between.
    Hybrid(u32),
    /// Constant colour with the same coverage and depth test: the floor.
    Flat,
    /// The whole pipeline with a shader that writes nothing: the frame's
    /// fixed cost (clearing, transform, setup, span generation), to set
    /// every other method against. Its frames stay empty, so it has no error.
    Null,
}

impl Method {
    /// The segment length of a hybrid method.
    pub fn segment(self) -> Option<u32> {
        match self {
            Method::Hybrid(l) => Some(l),
            _ => None,
        }
    }

    /// The method's name without its parameter (`hybrid` for `hybrid:8`).
    pub fn family(self) -> &'static str {
        match self {
            Method::Exact => "exact",
            Method::Phong => "phong",
            Method::Gouraud => "gouraud",
            Method::Hybrid(_) => "hybrid",
            Method::Flat => "flat",
            Method::Null => "null",
        }
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Method::Hybrid(l) => write!(f, "hybrid:{l}"),
            m => f.write_str(m.family()),
        }
    }
}

/// Why a method name was not understood.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ParseMethodError(pub String);

impl fmt::Display for ParseMethodError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ParseMethodError {}

/// The longest segment accepted: longer ones are allowed by the method but
/// make no sense on images of at most 2^16 pixels a row.
pub const MAX_SEGMENT: u32 = 1 << 16;

impl FromStr for Method {
    type Err = ParseMethodError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let err = |m: String| Err(ParseMethodError(m));
        match s {
            "exact" => Ok(Method::Exact),
            "phong" => Ok(Method::Phong),
            "gouraud" => Ok(Method::Gouraud),
            "flat" => Ok(Method::Flat),
            "null" => Ok(Method::Null),
            _ => match s.strip_prefix("hybrid:") {
                Some(l) => match l.parse::<u32>() {
                    Ok(l) if (1..=MAX_SEGMENT).contains(&l) => Ok(Method::Hybrid(l)),
                    Ok(l) => err(format!(
                        "segment length {l} in '{s}' is outside 1..={MAX_SEGMENT}"
                    )),
                    Err(_) => err(format!(
                        "bad segment length in '{s}' (expected e.g. hybrid:8)"
                    )),
                },
                None => err(format!(
                    "unknown method '{s}' (expected exact, phong, gouraud, flat, null or hybrid:L)"
                )),
            },
        }
    }
}

/// Which implementation of a method runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Backend {
    /// The scalar reference (`segshade-reference`), the executable spec.
    Scalar,
    /// The SIMD twin (`segshade-simd`, on `wide`): every method but `exact`.
    Simd,
}

impl Backend {
    /// All backends.
    pub const ALL: [Backend; 2] = [Backend::Scalar, Backend::Simd];

    /// The backend's name.
    pub fn name(self) -> &'static str {
        match self {
            Backend::Scalar => "scalar",
            Backend::Simd => "simd",
        }
    }

    /// Whether this backend implements `method`.
    pub fn supports(self, method: Method) -> bool {
        match self {
            Backend::Scalar => true,
            Backend::Simd => method != Method::Exact,
        }
    }
}

impl fmt::Display for Backend {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Backend {
    type Err = ParseMethodError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "scalar" => Ok(Backend::Scalar),
            "simd" => Ok(Backend::Simd),
            _ => Err(ParseMethodError(format!(
                "unknown backend '{s}' (expected scalar or simd)"
            ))),
        }
    }
}

/// Why a frame could not be rendered.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum RenderError {
    /// The backend does not implement the method.
    Unsupported(Method, Backend),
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

/// Renders `scene` with `method` on `backend`, with `threads` threads
/// (0 or 1: the calling thread). Frames are bit-identical for every thread count.
pub fn render(
    scene: &Scene,
    method: Method,
    backend: Backend,
    threads: usize,
) -> Result<Frame, RenderError> {
    render_with(
        scene,
        method,
        backend,
        &RenderOptions {
            threads,
            intensity: false,
        },
    )
}

/// [`render`] with all options, e.g. keeping the float intensities for
/// [`metrics::compare`]'s error before quantisation. The SIMD backend runs
/// its default variant ([`SimdOptions::default`]).
pub fn render_with(
    scene: &Scene,
    method: Method,
    backend: Backend,
    options: &RenderOptions,
) -> Result<Frame, RenderError> {
    render_variant(scene, method, backend, &SimdOptions::default(), options)
}

/// Renders `scene` with `method` on the SIMD backend in the variant `simd`.
pub fn render_simd(
    scene: &Scene,
    method: Method,
    simd: &SimdOptions,
    options: &RenderOptions,
) -> Result<Frame, RenderError> {
    render_variant(scene, method, Backend::Simd, simd, options)
}

/// [`render_with`] with the SIMD variant given (ignored by the scalar backend).
pub fn render_variant(
    scene: &Scene,
    method: Method,
    backend: Backend,
    simd: &SimdOptions,
    options: &RenderOptions,
) -> Result<Frame, RenderError> {
    let mut frame = Frame::new(0, 0);
    render_into(scene, method, backend, simd, options, &mut frame)?;
    Ok(frame)
}

/// [`render_variant`] into an existing frame, which is cleared and resized
/// first. Repeated renders (benchmarks, `compare --repeat`) reuse its
/// memory, so that they time the clearing of the buffers — part of every
/// frame — rather than the page faults of freshly allocated ones.
pub fn render_into(
    scene: &Scene,
    method: Method,
    backend: Backend,
    simd: &SimdOptions,
    options: &RenderOptions,
    frame: &mut Frame,
) -> Result<(), RenderError> {
    let (w, h) = (scene.width, scene.height);
    if !(1..=MAX_SIZE).contains(&w) || !(1..=MAX_SIZE).contains(&h) {
        return Err(RenderError::Size(w, h));
    }
    if !backend.supports(method) {
        return Err(RenderError::Unsupported(method, backend));
    }
    // Allocate fallibly here, so that the rasterizer's reset of the frame
    // allocates nothing and a size the machine cannot hold is an error.
    frame
        .try_reserve_for(w, h, options.intensity)
        .map_err(|_| RenderError::Memory {
            width: w,
            height: h,
            bytes: Frame::bytes_for(w as u64 * h as u64, options.intensity),
        })?;
    /// Renders the scene with whichever shader the pair names.
    struct Into<'a> {
        scene: &'a Scene,
        options: &'a RenderOptions,
        frame: &'a mut Frame,
    }
    impl shaders::ShaderVisitor for Into<'_> {
        type Output = ();
        fn visit<S: SpanShader>(self, shader: &S) {
            raster_into(self.scene, shader, self.options, self.frame)
        }
    }
    let visitor = Into {
        scene,
        options,
        frame,
    };
    shaders::with_shader_variant(method, backend, simd, &scene.lighting, visitor)?;
    Ok(())
}

/// A method with a SIMD variant, spelled `METHOD[@VARIANT]`: `hybrid:8`
/// (the default variant), `hybrid:8@b4+span+estimate`, `phong@sqrt`. The
/// variant's tokens are [`SimdOptions`]'s (`estimate|newton|sqrt`,
/// `b4|b8|b16`, `span|triangle`, any order, `+`-separated; `exact`, the
/// former spelling of `sqrt`, is still read: [`RENAMED_TOKENS`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Variant {
    /// The method.
    pub method: Method,
    /// The SIMD variant (the scalar backend has none).
    pub simd: SimdOptions,
}

impl Variant {
    /// Whether the variant is the SIMD default (the one [`render`] uses).
    pub fn is_default(&self) -> bool {
        self.simd == SimdOptions::default()
    }
}

impl From<Method> for Variant {
    fn from(method: Method) -> Variant {
        Variant {
            method,
            simd: SimdOptions::default(),
        }
    }
}

impl fmt::Display for Variant {
    /// The method alone for the default variant, else `METHOD@VARIANT`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_default() {
            write!(f, "{}", self.method)
        } else {
            write!(f, "{}@{}", self.method, self.simd)
        }
    }
}

impl FromStr for Variant {
    type Err = ParseMethodError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let (m, v) = s.split_once('@').unwrap_or((s, ""));
        Ok(Variant {
            method: m.parse()?,
            simd: v
                .parse()
                .map_err(|e: ParseOptionsError| ParseMethodError(e.0))?,
        })
    }
}

/// A scene rendered by one method on one backend into a reused frame: the
/// [`timing::Subject`] of every timed figure.
pub struct RenderSubject<'a> {
    scene: &'a Scene,
    variant: Variant,
    backend: Backend,
    options: RenderOptions,
    frame: Frame,
}

impl<'a> RenderSubject<'a> {
    /// The subject rendering `scene` with `variant` on `backend` (no
    /// intensity capture); [`RenderError::Unsupported`] up front when the
    /// backend lacks the method.
    pub fn new(
        scene: &'a Scene,
        variant: Variant,
        backend: Backend,
        threads: usize,
    ) -> Result<RenderSubject<'a>, RenderError> {
        if !backend.supports(variant.method) {
            return Err(RenderError::Unsupported(variant.method, backend));
        }
        Ok(RenderSubject {
            scene,
            variant,
            backend,
            options: RenderOptions {
                threads,
                intensity: false,
            },
            frame: Frame::new(0, 0),
        })
    }

    /// The last frame rendered.
    pub fn last_frame(&self) -> &Frame {
        &self.frame
    }
}

impl timing::Subject for RenderSubject<'_> {
    fn frame(&mut self) -> Result<(), String> {
        render_into(
            self.scene,
            self.variant.method,
            self.backend,
            &self.variant.simd,
            &self.options,
            &mut self.frame,
        )
        .map_err(|e| e.to_string())
    }

    fn checksum(&self) -> u64 {
        self.frame.checksum()
    }
}
