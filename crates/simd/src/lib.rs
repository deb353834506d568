//! The SIMD backend of segshade: the twin of `segshade-reference`, method for
//! method and name for name ([`Phong`], [`Gouraud`], [`Hybrid`], [`Flat`]; the
//! `f64` ground truth `exact` stays scalar), each a
//! [`SpanShader`](segshade_raster::SpanShader) on `wide` lanes.
//!
//! ## Layout
//!
//! - `lanes` — the only module that names `wide`: the lane vocabulary
//!   (`f32x4`/`f32x8`/`f32x16` behind one trait), the reciprocal square root
//!   in its three variants ([`Rsqrt`]), powers by squaring, tail and depth
//!   masks, and the pack of 8-bit levels to RGBA8.
//! - `light` — the lighting model for a batch of normals in SoA form
//!   (lane `j` = normal `j`).
//! - `pixels` — 8 pixels at a time into the frame: depth test with `<`,
//!   blends, whole-vector stores, one tail through a stack copy, and the
//!   intensity capture.
//! - [`flat`], [`gouraud`], [`phong`], [`hybrid`], [`hermite`] — the methods.
//!
//! ## Conventions shared with the scalar reference
//!
//! Coverage and visibility must be identical across backends, so pixel `i` of
//! a span has depth `z + dz·i` and normal `n + dn·i`, each an unfused `f32`
//! multiply and add: the rasterizer's rule
//! (`segshade_raster::Span::{depth_at, normal_at}`), evaluated lane by lane
//! and tested equal to it bit for bit; the hybrid's endpoints are those of
//! `segshade_raster::Segments`. FMA is used only after that (dot products,
//! interpolation inside segments, the Newton step). Normals of squared length at most `MIN_NORMAL_LEN2`, or
//! not finite, light as the zero vector (ambient only). The frame's rounding
//! is `segshade_raster::quantize`'s, bit for bit: [`Flat`] and [`Gouraud`]
//! produce exactly the scalar frames; [`Phong`] and [`Hybrid`] differ from
//! theirs only by the rounding of the fused dot products and the reciprocal
//! square root (bounds in `docs/method.md`).
//!
//! ## What is measured and kept (see `docs/method.md` for the numbers)
//!
//! [`Hybrid`] lights segment endpoints in batches of 4, 8 or 16 lanes
//! ([`Batch`]) and either per span or after collecting the endpoints of all
//! spans of a triangle ([`Strategy`]); both exist so that both can be measured.
//!
//! ## `unsafe`
//!
//! One island: the AVX-512 reciprocal square root estimate (`vrsqrt14ps`,
//! `Rsqrt::Rsqrt14`) is reached through `core::arch`, whose AVX-512
//! functions are safe to call only from functions that enable the feature
//! themselves, even in a build that enables it everywhere; `lanes::avx512`
//! wraps each in one commented `unsafe` call, and exists only in builds with
//! AVX-512F and AVX-512VL. Everything else is safe code.
#![deny(unsafe_code)]
#![warn(missing_docs)]

/// Calls `$self.$f::<R>(args)` for the reciprocal square root.
macro_rules! by_rsqrt {
    ($self:ident . $f:ident ( $($arg:expr),* )) => {
        match $self.rsqrt {
            $crate::Rsqrt::Estimate => $self.$f::<$crate::lanes::Estimate>($($arg),*),
            $crate::Rsqrt::Newton => $self.$f::<$crate::lanes::Newton>($($arg),*),
            $crate::Rsqrt::Sqrt => $self.$f::<$crate::lanes::Sqrt>($($arg),*),
            #[cfg(all(target_arch = "x86_64", target_feature = "avx512f", target_feature = "avx512vl"))]
            $crate::Rsqrt::Rsqrt14 => $self.$f::<$crate::lanes::Rsqrt14>($($arg),*),
        }
    };
}

pub mod adaptive;
pub mod coarse;
pub mod flat;
pub mod gouraud;
pub mod hermite;
pub mod hybrid;
mod lanes;
mod light;
pub mod phong;
mod pixels;
pub mod taylor;

use std::fmt;
use std::str::FromStr;

pub use adaptive::Adaptive;
pub use coarse::{Coarse, CoarseScratch};
pub use flat::Flat;
pub use gouraud::Gouraud;
pub use hermite::{Hermite, HermiteScratch};
pub use hybrid::{Hybrid, HybridScratch};
pub use lanes::POW_ABS_ERR;
pub use phong::Phong;
pub use taylor::{Taylor, taylor_tolerance};

/// How the reciprocal square root of a normal's squared length is computed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Rsqrt {
    /// The raw hardware estimate (`vrsqrtps`): relative error ≤ 1.5·2^-12.
    Estimate,
    /// The estimate and one Newton–Raphson step: relative error ~2.5e-7.
    #[default]
    Newton,
    /// `1 / sqrt(x)`: correctly rounded square root and division. Spelled
    /// `sqrt`; the former spelling `exact` is still read ([`RENAMED_TOKENS`]).
    Sqrt,
    /// AVX-512's estimate (`vrsqrt14ps`, every batch width): relative error
    /// below `2^-14`, four times tighter than [`Rsqrt::Estimate`], and fast
    /// at 16 lanes, where `wide`'s `f32x16` has no estimate. Exists only in
    /// builds with AVX-512F and AVX-512VL (`-C target-cpu=native` on such a
    /// CPU); elsewhere the token `rsqrt14` is refused with a message.
    #[cfg(all(
        target_arch = "x86_64",
        target_feature = "avx512f",
        target_feature = "avx512vl"
    ))]
    Rsqrt14,
}

/// Whether this build has `Rsqrt::Rsqrt14` (AVX-512F and AVX-512VL).
pub const HAS_RSQRT14: bool = cfg!(all(
    target_arch = "x86_64",
    target_feature = "avx512f",
    target_feature = "avx512vl"
));

/// Variant tokens that were renamed, as `(old, new)`: [`SimdOptions`]'s
/// parser still reads the old spelling, and front ends can name the new one.
/// `exact` meant the correctly rounded `1/sqrt`, and was renamed `sqrt` so
/// that it is not confused with the `exact` method (the `f64` ground truth).
pub const RENAMED_TOKENS: [(&str, &str); 1] = [("exact", "sqrt")];

/// The renamed tokens of a variant spelling (`b4+exact` → `[("exact", "sqrt")]`),
/// for a front end's note that the old spelling is deprecated.
pub fn renamed_tokens(s: &str) -> Vec<(&'static str, &'static str)> {
    s.split('+')
        .filter_map(|t| RENAMED_TOKENS.iter().find(|(old, _)| *old == t).copied())
        .collect()
}

impl Rsqrt {
    /// The largest relative error of the variant: the estimate's is Intel's
    /// documented `1.5·2^-12`; Newton's and `sqrt`'s are checked by this
    /// crate's unit tests.
    pub fn relative_error(self) -> f64 {
        match self {
            Rsqrt::Estimate => 1.5 / 4096.0,
            Rsqrt::Newton => 5e-7,
            Rsqrt::Sqrt => 1.2e-7,
            // Intel's documented bound for VRSQRT14PS.
            #[cfg(all(
                target_arch = "x86_64",
                target_feature = "avx512f",
                target_feature = "avx512vl"
            ))]
            Rsqrt::Rsqrt14 => 1.0 / 16384.0,
        }
    }

    /// Every variant this build has.
    pub fn all() -> Vec<Rsqrt> {
        #[allow(unused_mut)]
        let mut v = vec![Rsqrt::Estimate, Rsqrt::Newton, Rsqrt::Sqrt];
        #[cfg(all(
            target_arch = "x86_64",
            target_feature = "avx512f",
            target_feature = "avx512vl"
        ))]
        v.push(Rsqrt::Rsqrt14);
        v
    }

    /// The variant's token.
    pub fn name(self) -> &'static str {
        match self {
            Rsqrt::Estimate => "estimate",
            Rsqrt::Newton => "newton",
            Rsqrt::Sqrt => "sqrt",
            #[cfg(all(
                target_arch = "x86_64",
                target_feature = "avx512f",
                target_feature = "avx512vl"
            ))]
            Rsqrt::Rsqrt14 => "rsqrt14",
        }
    }
}

/// How far the float intensity of the SIMD `phong` or `hybrid` with the
/// reciprocal square root `rsqrt` may be from its scalar twin's under
/// `lighting`, in 8-bit levels (derived in `docs/method.md` §3.5).
///
/// Both sides light the *same* normals (`n + dn·i`, unfused on both) and
/// differ only in the reciprocal square root and the rounding of fused dot
/// products. A relative error `ε` of the normalisation scales `N̂·L` and
/// `N̂·H` by `1 + ε`, so a channel moves by at most
/// `255·(kd·C_max·ε + ks·((1 + ε)^s − 1))` levels — `(N̂·H)^s` amplifies it
/// about `s` times. `ε` is the variant's error plus `4e-7` for the two
/// sides' `f32` rounding of the normalisation and the dot products; a
/// further `1e-3` level covers the power's and the fill's rounding, and for
/// a non-integer `s` the vector power's own error ([`POW_ABS_ERR`],
/// `docs/method.md` §3.6) is added to the specular term. Two
/// values that close quantise at most `⌊tolerance⌋ + 1` levels apart. The
/// derivation holds for shininess `s ≥ 1`. `flat` and `gouraud` compute
/// exactly what the scalar code computes: their tolerance is 0.
pub fn twin_tolerance(rsqrt: Rsqrt, lighting: &segshade_scene::Lighting) -> f64 {
    let m = lighting.material();
    let eps = rsqrt.relative_error() + 4e-7;
    let s = m.shininess as f64;
    let power = vector_power_error(lighting);
    255.0
        * ((m.kd * m.color.max_element()) as f64 * eps
            + m.ks as f64 * ((1.0 + eps).powf(s) - 1.0 + power))
        + 1e-3
}

/// [`twin_tolerance`] at pixel `i` of `span` under a local lighting (a
/// point light or a local viewer), in 8-bit levels: the bound
/// `segshade_reference::bounds::local` for two `f32` sides, one of them
/// normalising with `rsqrt`, plus the vector power's error for a
/// non-integer shininess and `1e-3` level for the fill (`docs/method.md`
/// §3.11). A hybrid pixel between two endpoints is within the larger of
/// their tolerances (plus the `1e-3`): the fill is a convex combination.
pub fn twin_tolerance_local(
    rsqrt: Rsqrt,
    lighting: &segshade_scene::Lighting,
    span: &segshade_raster::Span,
    i: usize,
) -> f64 {
    let b = segshade_reference::bounds::local(lighting, span, i, rsqrt.relative_error(), 2.0);
    local_levels(lighting, b)
}

/// [`twin_tolerance_local`] for a coarse sample at the plane point `g` of
/// `span`'s triangle (`segshade_reference::bounds::plane_sample`); a coarse
/// pixel is within the largest of its cell's samples' tolerances.
pub fn twin_tolerance_sample(
    rsqrt: Rsqrt,
    lighting: &segshade_scene::Lighting,
    span: &segshade_raster::Span,
    g: (i64, i64),
) -> f64 {
    let (_, b) =
        segshade_reference::bounds::plane_sample(lighting, span, g, rsqrt.relative_error(), 2.0);
    local_levels(lighting, b)
}

/// The error of the vector power `2^(s·log2 b)` ([`POW_ABS_ERR`]) for a
/// real exponent; 0 for an integer one, which both sides take by the same
/// squarings. Every SIMD-against-scalar tolerance adds it to the specular
/// term.
pub(crate) fn vector_power_error(lighting: &segshade_scene::Lighting) -> f64 {
    match lighting.int_shininess() {
        Some(_) => 0.0,
        None => POW_ABS_ERR,
    }
}

/// A local lighting's twin tolerance in levels from the two sides' bound
/// `b`: plus the vector power's error on the specular term and `1e-3`
/// level for the fill.
fn local_levels(lighting: &segshade_scene::Lighting, b: f64) -> f64 {
    255.0 * (b + lighting.material().ks as f64 * vector_power_error(lighting)) + 1e-3
}

/// How many segment endpoints are lit at once (lane `j` = endpoint `j`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Batch {
    /// `f32x4`: one xmm register.
    Four,
    /// `f32x8`: one ymm register.
    #[default]
    Eight,
    /// `f32x16`: one zmm register on AVX-512 builds (whose `wide` rsqrt is
    /// exact, i.e. slow), two ymm halves otherwise.
    Sixteen,
}

impl Batch {
    /// Lanes per batch.
    pub fn lanes(self) -> usize {
        match self {
            Batch::Four => 4,
            Batch::Eight => 8,
            Batch::Sixteen => 16,
        }
    }
}

/// Which endpoints share a batch.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Strategy {
    /// Each span's endpoints are lit in their own batches, then the span is
    /// filled: short spans leave lanes empty.
    Span,
    /// The endpoints of all spans of a triangle (up to a budget) are collected
    /// first and lit in full batches, then every span is filled.
    #[default]
    Triangle,
}

/// The variant of the SIMD methods: what the measurements compare.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SimdOptions {
    /// Reciprocal square root (Phong, Hybrid, Adaptive, Hermite, Coarse).
    pub rsqrt: Rsqrt,
    /// Lanes per lighting batch: the endpoints' (Hybrid, Adaptive) or the
    /// pixels' (Phong).
    pub batch: Batch,
    /// Endpoint batching strategy (Hybrid, Adaptive).
    pub strategy: Strategy,
}

impl SimdOptions {
    /// The default variant, as a constant: each field's default
    /// (`b8+triangle+newton`).
    pub const DEFAULT: SimdOptions = SimdOptions {
        rsqrt: Rsqrt::Newton,
        batch: Batch::Eight,
        strategy: Strategy::Triangle,
    };
}

impl Default for SimdOptions {
    fn default() -> Self {
        SimdOptions::DEFAULT
    }
}

impl fmt::Display for SimdOptions {
    /// `b8+triangle+newton`: the tokens [`SimdOptions::from_str`] reads.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let r = self.rsqrt.name();
        let s = match self.strategy {
            Strategy::Span => "span",
            Strategy::Triangle => "triangle",
        };
        write!(f, "b{}+{s}+{r}", self.batch.lanes())
    }
}

/// Why a variant spelling was not understood.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ParseOptionsError(pub String);

impl fmt::Display for ParseOptionsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ParseOptionsError {}

impl FromStr for SimdOptions {
    type Err = ParseOptionsError;
    /// `+`-separated tokens in any order, each setting one field over the
    /// default: `estimate`, `newton`, `sqrt`, `rsqrt14` (AVX-512 builds
    /// only; an error elsewhere); `b4`, `b8`, `b16`; `span`,
    /// `triangle`. The empty string is the default. The former spelling
    /// `exact` of `sqrt` is read as `sqrt` ([`RENAMED_TOKENS`]).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let mut o = SimdOptions::default();
        for t in s.split('+').filter(|t| !t.is_empty()) {
            let t = RENAMED_TOKENS
                .iter()
                .find(|(old, _)| *old == t)
                .map_or(t, |(_, new)| new);
            match t {
                "estimate" => o.rsqrt = Rsqrt::Estimate,
                "newton" => o.rsqrt = Rsqrt::Newton,
                "sqrt" => o.rsqrt = Rsqrt::Sqrt,
                #[cfg(all(
                    target_arch = "x86_64",
                    target_feature = "avx512f",
                    target_feature = "avx512vl"
                ))]
                "rsqrt14" => o.rsqrt = Rsqrt::Rsqrt14,
                #[cfg(not(all(
                    target_arch = "x86_64",
                    target_feature = "avx512f",
                    target_feature = "avx512vl"
                )))]
                "rsqrt14" => {
                    return Err(ParseOptionsError(format!(
                        "the SIMD variant 'rsqrt14' in '{s}' needs a build with AVX-512F and AVX-512VL \
                         (e.g. RUSTFLAGS=\"-C target-cpu=native\" on a CPU that has them); this build has neither"
                    )));
                }
                "b4" => o.batch = Batch::Four,
                "b8" => o.batch = Batch::Eight,
                "b16" => o.batch = Batch::Sixteen,
                "span" => o.strategy = Strategy::Span,
                "triangle" => o.strategy = Strategy::Triangle,
                _ => {
                    return Err(ParseOptionsError(format!(
                        "unknown SIMD variant '{t}' in '{s}' (expected estimate, newton, sqrt, rsqrt14, b4, b8, b16, span or triangle)"
                    )));
                }
            }
        }
        Ok(o)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `rsqrt14` parses on AVX-512 builds and is refused, with a message
    /// that says why, on the others.
    #[test]
    fn rsqrt14_is_there_exactly_on_avx512_builds() {
        let r = "b16+rsqrt14".parse::<SimdOptions>();
        if HAS_RSQRT14 {
            let o = r.unwrap();
            assert_eq!(o.to_string(), "b16+triangle+rsqrt14");
            assert_eq!(Rsqrt::all().len(), 4);
        } else {
            let e = r.unwrap_err().to_string();
            assert!(e.contains("AVX-512"), "{e}");
            assert_eq!(Rsqrt::all().len(), 3);
        }
    }

    #[test]
    fn options_round_trip() {
        assert_eq!("".parse::<SimdOptions>().unwrap(), SimdOptions::default());
        for r in [Rsqrt::Estimate, Rsqrt::Newton, Rsqrt::Sqrt] {
            for b in [Batch::Four, Batch::Eight, Batch::Sixteen] {
                for s in [Strategy::Span, Strategy::Triangle] {
                    let o = SimdOptions {
                        rsqrt: r,
                        batch: b,
                        strategy: s,
                    };
                    assert_eq!(o.to_string().parse::<SimdOptions>().unwrap(), o);
                }
            }
        }
        assert!("b5".parse::<SimdOptions>().is_err());
    }

    #[test]
    fn the_default_variant_is_each_fields_default() {
        let each = SimdOptions {
            rsqrt: Rsqrt::default(),
            batch: Batch::default(),
            strategy: Strategy::default(),
        };
        assert_eq!(SimdOptions::DEFAULT, each);
        assert_eq!(SimdOptions::default(), each);
    }

    #[test]
    fn the_former_spelling_of_sqrt_is_still_read() {
        let old: SimdOptions = "b4+exact".parse().unwrap();
        assert_eq!(old, "b4+sqrt".parse().unwrap());
        assert_eq!(old.rsqrt, Rsqrt::Sqrt);
        assert_eq!(old.to_string(), "b4+triangle+sqrt");
        assert_eq!(renamed_tokens("b4+exact"), [("exact", "sqrt")]);
        assert!(renamed_tokens("b4+sqrt").is_empty());
    }
}
