//! The lanes: the only module that names `wide`.
//!
//! Everything the methods need from SIMD goes through here, in the manner of
//! tiny-skia's `wide/` module and memchr's `Vector` trait:
//!
//! - [`Lanes`], one vocabulary over `f32x4`, `f32x8` and `f32x16`, so that the
//!   endpoint lighting is written once and monomorphised for each batch width;
//!   a mask is a vector of the same type whose lanes are all-ones or all-zeros;
//! - the reciprocal square root in three variants ([`RsqrtMode`]), the
//!   normalisation rule of [`segshade_scene::MIN_NORMAL_LEN2`] as a lane mask,
//!   and integer powers by squaring ([`powi`]);
//! - 8-pixel helpers over [`F8`]: the pixel index vector, lane masks (depth
//!   tests, the span's last pixel), and the saturating pack of 8-bit levels into the frame's
//!   RGBA8 words ([`pack_levels`]), rounding exactly like
//!   [`segshade_raster::quantize`].
//!
//! The ISA is a build setting: with `-C target-cpu=x86-64-v3` (the workspace's
//! `.cargo/config.toml`) an `f32x8` is one ymm register, `mul_add` is one FMA
//! and `recip_sqrt` is `vrsqrtps`; with the plain x86-64 target the same code
//! compiles to pairs of SSE operations without FMA (docs/design.md §8).

use std::ops::{Add, BitAnd, BitOr, Div, Mul, Sub};

use segshade_scene::MIN_NORMAL_LEN2;
use wide::{f32x4, f32x8, f32x16, u32x4, u32x8, u32x16};

/// Eight `f32` lanes: one vector of pixels.
pub(crate) type F8 = f32x8;

/// Eight packed RGBA8 colours (the frame's `u32` layout, see
/// [`segshade_raster::pack_rgba`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Rgba8(u32x8);

/// A vector of `N` `f32` lanes, the operations the methods use and nothing more.
///
/// Masks are vectors of the same type (each lane all-ones or all-zeros), as
/// `wide` makes them, chosen between with the vector's own `select`; `mask & v` keeps `v` where the mask is set and gives
/// `+0.0` elsewhere, which is how invalid lanes are zeroed without a branch.
pub(crate) trait Lanes:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + BitAnd<Output = Self>
    + BitOr<Output = Self>
{
    /// Number of lanes.
    const N: usize;
    /// All lanes `v`.
    fn splat(v: f32) -> Self;
    /// Lane `j` holds `j as f32`.
    fn iota() -> Self;
    /// The first `N` values of `s` (`s.len() ≥ N`, which callers guarantee by
    /// padding their buffers).
    fn load(s: &[f32]) -> Self;
    /// Stores all `N` lanes into the first `N` values of `s`.
    fn store(self, s: &mut [f32]);
    /// `self · a + b`, fused (one rounding).
    fn fma(self, a: Self, b: Self) -> Self;
    /// `b − self · a`, fused.
    fn fnma(self, a: Self, b: Self) -> Self;
    /// Lanes where `self < o` (ordered: NaN gives false).
    fn lt(self, o: Self) -> Self;
    /// Lanes where `self > o` (ordered: NaN gives false).
    fn gt(self, o: Self) -> Self;
    /// Lanes where `self == o`.
    fn eq(self, o: Self) -> Self;
    /// `max(self, o)`, returning `o` when `self` is NaN (`maxps` semantics):
    /// with `o = 0` this maps NaN to 0 like [`segshade_raster::quantize`].
    fn max_or(self, o: Self) -> Self;
    /// `min(self, o)` for non-NaN `self`.
    fn min(self, o: Self) -> Self;
    /// The hardware reciprocal square root estimate (`vrsqrtps`: relative
    /// error ≤ 1.5·2^-12; exact on AVX-512 builds for `f32x16`, see [`F16`]).
    fn rsqrt_estimate(self) -> Self;
    /// Square root (correctly rounded).
    fn sqrt(self) -> Self;
    /// `self^e` for positive `self` (`wide`'s `powf_simd`: full range, slow),
    /// for non-integer shininess below 1, whose bases may be subnormal.
    fn powf(self, e: Self) -> Self;
    /// For positive normal `self`: `(e, m)` with `self = m·2^e`, `e` an
    /// integer (as `f32`) and `m ∈ [1, 2)` — the exponent and mantissa
    /// fields, read off the bits (exact).
    fn split_exponent(self) -> (Self, Self);
    /// `2^k` for lanes holding `k + 1.5·2^23` (what adding [`ROUND_MAGIC`]
    /// to `k`'s real value leaves, `k` an integer in `[-126, 127]`), built
    /// from the bits (exact): `k` sits in the low mantissa bits, so
    /// `(bits + 127) << 23` is `2^k`'s biased exponent in place.
    fn pow2_from_magic(self) -> Self;
    /// AVX-512's reciprocal square root estimate (`vrsqrt14ps`).
    #[cfg(all(
        target_arch = "x86_64",
        target_feature = "avx512f",
        target_feature = "avx512vl"
    ))]
    fn rsqrt14(self) -> Self;
    /// Lane `j` (`j < N`).
    fn lane(self, j: usize) -> f32;
    /// For a mask (each lane all ones or all zeros, as [`Lanes::gt`]
    /// gives): whether any lane is set (a move-mask of the sign bits).
    fn any(self) -> bool;
}

macro_rules! impl_lanes {
    ($t:ty, $u:ty, $n:literal, $r14:ident) => {
        impl Lanes for $t {
            const N: usize = $n;
            #[inline(always)]
            fn splat(v: f32) -> Self {
                <$t>::splat(v)
            }
            #[inline(always)]
            fn iota() -> Self {
                <$t>::new(std::array::from_fn(|j| j as f32))
            }
            #[inline(always)]
            fn load(s: &[f32]) -> Self {
                let a: [f32; $n] = s[..$n].try_into().expect("slice of N lanes");
                <$t>::new(a)
            }
            #[inline(always)]
            fn store(self, s: &mut [f32]) {
                s[..$n].copy_from_slice(&self.to_array());
            }
            #[inline(always)]
            fn fma(self, a: Self, b: Self) -> Self {
                self.mul_add(a, b)
            }
            #[inline(always)]
            fn fnma(self, a: Self, b: Self) -> Self {
                self.mul_neg_add(a, b)
            }
            #[inline(always)]
            fn lt(self, o: Self) -> Self {
                self.simd_lt(o)
            }
            #[inline(always)]
            fn gt(self, o: Self) -> Self {
                self.simd_gt(o)
            }
            #[inline(always)]
            fn eq(self, o: Self) -> Self {
                self.simd_eq(o)
            }
            #[inline(always)]
            fn max_or(self, o: Self) -> Self {
                self.fast_max(o)
            }
            #[inline(always)]
            fn min(self, o: Self) -> Self {
                self.fast_min(o)
            }
            #[inline(always)]
            fn rsqrt_estimate(self) -> Self {
                self.recip_sqrt()
            }
            #[inline(always)]
            fn sqrt(self) -> Self {
                <$t>::sqrt(self)
            }
            #[inline(always)]
            fn powf(self, e: Self) -> Self {
                self.powf_simd(e)
            }
            #[inline(always)]
            fn split_exponent(self) -> (Self, Self) {
                let bits = self.to_bits();
                // The biased exponent as a float: OR it into the mantissa of
                // 2^23 and subtract 2^23 + 127 (exact).
                let e = <$t>::from_bits((bits >> 23) | <$u>::splat(0x4b00_0000))
                    - <$t>::splat(8_388_608.0 + 127.0);
                let m =
                    <$t>::from_bits((bits & <$u>::splat(0x007f_ffff)) | <$u>::splat(0x3f80_0000));
                (e, m)
            }
            #[inline(always)]
            fn pow2_from_magic(self) -> Self {
                // The bits are 0x4B40_0000 + k; the shift drops the
                // constant (its low 9 bits are 0), leaving k + 127.
                <$t>::from_bits((self.to_bits() + <$u>::splat(127)) << 23)
            }
            #[cfg(all(
                target_arch = "x86_64",
                target_feature = "avx512f",
                target_feature = "avx512vl"
            ))]
            #[inline(always)]
            fn rsqrt14(self) -> Self {
                avx512::$r14(self)
            }
            #[inline(always)]
            fn lane(self, j: usize) -> f32 {
                self.as_array()[j]
            }
            #[inline(always)]
            fn any(self) -> bool {
                <$t>::any(self)
            }
        }
    };
}

impl_lanes!(f32x4, u32x4, 4, rsqrt14_4);
impl_lanes!(f32x8, u32x8, 8, rsqrt14_8);
impl_lanes!(f32x16, u32x16, 16, rsqrt14_16);

/// Four lanes (one xmm register): the narrow endpoint batch.
pub(crate) type F4 = f32x4;

/// Sixteen lanes: one zmm register on AVX-512 builds, two ymm halves
/// otherwise. Its `recip_sqrt` in `wide` 1.7 is the *exact* `1/sqrt` on
/// AVX-512, so `Estimate` and `Newton` cost a square root and a division
/// on that build (docs/design.md §8); `Rsqrt14` is the estimate that
/// width has (`vrsqrt14ps`, through the `avx512` island).
pub(crate) type F16 = f32x16;

/// How a reciprocal square root is computed (see [`crate::Rsqrt`]).
pub(crate) trait RsqrtMode {
    /// `≈ 1/sqrt(x)` for positive finite `x`.
    fn rsqrt<V: Lanes>(x: V) -> V;
}

/// The raw hardware estimate.
pub(crate) struct Estimate;
/// The estimate refined by one Newton–Raphson step.
pub(crate) struct Newton;
/// `1 / sqrt(x)`, correctly rounded twice.
pub(crate) struct Sqrt;

impl RsqrtMode for Estimate {
    #[inline(always)]
    fn rsqrt<V: Lanes>(x: V) -> V {
        x.rsqrt_estimate()
    }
}

impl RsqrtMode for Newton {
    #[inline(always)]
    fn rsqrt<V: Lanes>(x: V) -> V {
        // y1 = y0 · (3 − x·y0²) / 2: squares the relative error (ε → 1.5·ε²).
        let y = x.rsqrt_estimate();
        let hx = x * V::splat(0.5);
        y * (hx * y).fnma(y, V::splat(1.5))
    }
}

/// AVX-512's `vrsqrt14ps` estimate (relative error below `2^-14`).
#[cfg(all(
    target_arch = "x86_64",
    target_feature = "avx512f",
    target_feature = "avx512vl"
))]
pub(crate) struct Rsqrt14;

#[cfg(all(
    target_arch = "x86_64",
    target_feature = "avx512f",
    target_feature = "avx512vl"
))]
impl RsqrtMode for Rsqrt14 {
    #[inline(always)]
    fn rsqrt<V: Lanes>(x: V) -> V {
        x.rsqrt14()
    }
}

/// The island of `unsafe` (crate docs): AVX-512's reciprocal square root
/// estimate on each lane width, compiled only where the build enables the
/// features.
#[cfg(all(
    target_arch = "x86_64",
    target_feature = "avx512f",
    target_feature = "avx512vl"
))]
#[allow(unsafe_code)]
pub(crate) mod avx512 {
    use core::arch::x86_64::{
        __m128, __m256, __m512, _mm_rsqrt14_ps, _mm256_rsqrt14_ps, _mm512_rsqrt14_ps,
    };
    use wide::{f32x4, f32x8, f32x16};

    #[target_feature(enable = "avx512f,avx512vl")]
    fn r4(x: __m128) -> __m128 {
        _mm_rsqrt14_ps(x)
    }
    #[target_feature(enable = "avx512f,avx512vl")]
    fn r8(x: __m256) -> __m256 {
        _mm256_rsqrt14_ps(x)
    }
    #[target_feature(enable = "avx512f")]
    fn r16(x: __m512) -> __m512 {
        _mm512_rsqrt14_ps(x)
    }

    /// `vrsqrt14ps` on 4 lanes.
    #[inline(always)]
    pub(crate) fn rsqrt14_4(x: f32x4) -> f32x4 {
        // SAFETY: this module exists only in builds that enable avx512f and
        // avx512vl for the whole crate (the cfg above), so any CPU running
        // this code has them, which is all `r4` requires.
        unsafe { r4(x.into()) }.into()
    }
    /// `vrsqrt14ps` on 8 lanes.
    #[inline(always)]
    pub(crate) fn rsqrt14_8(x: f32x8) -> f32x8 {
        // SAFETY: as in `rsqrt14_4`: the build enables avx512f and avx512vl.
        unsafe { r8(x.into()) }.into()
    }
    /// `vrsqrt14ps` on 16 lanes.
    #[inline(always)]
    pub(crate) fn rsqrt14_16(x: f32x16) -> f32x16 {
        // SAFETY: as in `rsqrt14_4`: the build enables avx512f.
        unsafe { r16(x.into()) }.into()
    }
}

impl RsqrtMode for Sqrt {
    #[inline(always)]
    fn rsqrt<V: Lanes>(x: V) -> V {
        V::splat(1.0) / x.sqrt()
    }
}

/// The reciprocal length of normals of squared length `len2`, and the mask of
/// the lanes where it applies: [`segshade_scene::normalize_or_zero`]'s rule
/// (`len2 > MIN_NORMAL_LEN2` and finite; NaN fails both compares). Elsewhere
/// the normal lights as the zero vector, and the caller must zero the lanes
/// with the mask: `rsqrt(0) = inf` and NaN components would otherwise leak.
#[inline(always)]
pub(crate) fn inv_length<V: Lanes, R: RsqrtMode>(len2: V) -> (V, V) {
    let valid = len2.gt(V::splat(MIN_NORMAL_LEN2)) & len2.lt(V::splat(f32::INFINITY));
    (R::rsqrt(len2), valid)
}

/// `b^e` by repeated squaring, the order of
/// [`segshade_scene::Lighting::specular_power`]'s `powi_by_squaring` (`e ≥ 1`;
/// `e = 0` gives 1). Callers zero bases below the specular cutoff first, so
/// no lane enters the (slow) denormal range: every partial product of a base
/// above the cutoff is at least `b^e ≥ 1e-7`.
#[inline(always)]
pub(crate) fn powi<V: Lanes>(b: V, mut e: u32) -> V {
    let mut base = b;
    let mut acc: Option<V> = None;
    while e > 0 {
        if e & 1 == 1 {
            acc = Some(match acc {
                Some(a) => a * base,
                None => base,
            });
        }
        e >>= 1;
        if e > 0 {
            base = base * base;
        }
    }
    acc.unwrap_or(V::splat(1.0))
}

/// `b^s` for bases `b` in `[1e-7^(1/s), 1 + 2^-10]` and real `s ≥ 1` (other
/// lanes give finite garbage the caller masks), as `2^(s·log2 b)`
/// (docs/method.md §3.6 derives the error bound, [`POW_ABS_ERR`]):
///
/// - `log2 b = e + log2 m` with `m ∈ [√½, √2)` from the bits, and
///   `log2 m = (2/ln 2)·atanh(t)`, `t = (m − 1)/(m + 1)`, `|t| ≤ 0.1716`,
///   by its odd series to `t^7` (truncation below `4.3e-8`, which moves
///   the power by at most `3.5e-8`);
/// - `2^y = 2^k · 2^f`, `k = round(y)` (ties to even, by [`ROUND_MAGIC`]),
///   `f ∈ [−½, ½]`, with `2^f = exp(f·ln 2)` by its Taylor series to
///   degree 6 (truncation below `1.7e-7` relative) and `2^k` from the bits.
///
/// `y = s·log2 b` lies in `[log2 1e-7, s·2^-10·1.45]`; it is clamped to
/// `[−100, 100]` so that no lane, masked or not, builds an exponent out of
/// range or a subnormal result: lanes below the cutoff (a zero base gives
/// `y = −127·s`) would otherwise come out as `2^-126·e^g < 2^-126`, and a
/// subnormal would cost a microcode assist per lane.
#[inline(always)]
pub(crate) fn pow_real<V: Lanes>(b: V, s: f32) -> V {
    let c = V::splat;
    let (e, m) = b.split_exponent();
    // m ∈ [1, 2) → [√½, √2): halve the mantissas above √2.
    let big = m.gt(c(std::f32::consts::SQRT_2));
    let half = big & c(0.5);
    let m = m.fnma(half, m); // m − m/2 where big: exact
    let e = e + (big & c(1.0));
    let t = (m - c(1.0)) / (m + c(1.0));
    let t2 = t * t;
    let t4 = t2 * t2;
    // (2/ln 2)·(t + t³/3 + t⁵/5 + t⁷/7) by Estrin's scheme in t²:
    // (K + K/3·t²) + t⁴·(K/5 + K/7·t²), one FMA deep after t⁴ instead of
    // Horner's three.
    const K: f32 = 2.0 * std::f32::consts::LOG2_E;
    let lo = t2.fma(c(K / 3.0), c(K));
    let hi = t2.fma(c(K / 7.0), c(K / 5.0));
    let p = t4.fma(hi, lo);
    let log2b = t.fma(p, e);
    let y = (log2b * c(s)).max_or(c(-100.0)).min(c(100.0));
    // k = round(y), ties to even: adding 1.5·2^23 leaves it in the low
    // mantissa bits (|y| ≤ 100), subtracting gives it back exactly, and
    // the sum's bits give 2^k (`pow2_from_magic`).
    let r = y + c(ROUND_MAGIC);
    let k = r - c(ROUND_MAGIC);
    let g = (y - k) * c(std::f32::consts::LN_2);
    // exp(g), |g| ≤ ln2/2, to g⁶/6! by Estrin's scheme: pairs
    // (1 + g), (½ + g/6), (1/24 + g/120), joined by g² and g⁴ with the last
    // term 1/720·g⁶ — one FMA deep after g⁴ instead of Horner's six.
    let g2 = g * g;
    let g4 = g2 * g2;
    let a0 = g + c(1.0);
    let a1 = g.fma(c(1.0 / 6.0), c(0.5));
    let a2 = g.fma(c(1.0 / 120.0), c(1.0 / 24.0));
    let q = g4.fma(g2.fma(c(1.0 / 720.0), a2), g2.fma(a1, a0));
    q * r.pow2_from_magic()
}

/// `1.5·2^23`: added to a real `y` with `|y| < 2^22`, the sum is
/// rounded to an integer (ties to even) that sits in its low mantissa bits.
pub(crate) const ROUND_MAGIC: f32 = 12_582_912.0;

/// The largest error of the vector power (`pow_real`) against the exact `b^s`, for every `s ≥ 1`
/// and `b` in `[1e-7^(1/s), 1]`, in units of the power (whose largest
/// value is 1), derived in docs/method.md §3.6: the roundings of `log2 b`
/// and of `s·log2 b` move `y` by at most `4.3e-7·|y|`, which moves `2^y`
/// by `ln 2·4.3e-7·2^y·|y| ≤ 1.6e-7` (as `2^y·|y| ≤ 1/(e·ln 2)`); the
/// exponential's series and its roundings add `4.0e-7`; the logarithm's
/// truncation, at most `3.5e-8` whatever `s` (it is of order `t^9`, and
/// where `t` is large the power is small).
pub const POW_ABS_ERR: f64 = 6e-7;

/// Linear interpolation in slope form, `a + slope · t` (fused).
#[inline(always)]
pub(crate) fn lerp<V: Lanes>(a: V, slope: V, t: V) -> V {
    slope.fma(t, a)
}

/// `v` clamped to `[0, hi]`, NaN to 0 (the order of
/// [`segshade_raster::quantize`]: `max` with 0 first, then `min`).
#[inline(always)]
pub(crate) fn clamp0<V: Lanes>(v: V, hi: f32) -> V {
    v.max_or(V::splat(0.0)).min(V::splat(hi))
}

/// Eight lanes from an array.
#[inline(always)]
pub(crate) fn f8(a: [f32; 8]) -> F8 {
    F8::new(a)
}

/// Eight rows of 8 lanes, transposed: lane `j` of output `i` is lane `i` of
/// row `j`. Turns 8 segment records into per-channel vectors and back.
#[inline(always)]
pub(crate) fn transpose8(rows: [F8; 8]) -> [F8; 8] {
    F8::transpose(rows)
}

/// The pixel indices `i0 .. i0 + 8` as floats (exact below 2^24).
#[inline(always)]
pub(crate) fn pixel_index(i0: usize) -> F8 {
    // Through `u32`: one conversion instruction, where `usize` needs a
    // sign fix-up (spans are far shorter than 2^32 pixels).
    F8::splat(i0 as u32 as f32) + <F8 as Lanes>::iota()
}

/// The bits of a mask, lane `j` in bit `j`.
#[inline(always)]
pub(crate) fn mask_bits(m: F8) -> u32 {
    m.to_bitmask()
}

/// 8-bit levels (in `[0, 255]` up to rounding far below half a level) to
/// packed RGBA8, rounding to nearest-even like [`segshade_raster::quantize`]:
/// one `vcvtps2dq` per channel (the current rounding mode, nearest-even),
/// whose integers are ORed into place with no mask. Values in
/// `[-0.5, 255.5)` round into `0..=255`; callers clamp or interpolate
/// between clamped values. A lane outside that range gets a wrong colour
/// (its level spills into the next channel), which only lanes that no sink
/// stores ever hold: those past a span's last pixel, where a fill
/// extrapolates its last segment.
#[inline(always)]
pub(crate) fn pack_levels(r: F8, g: F8, b: F8) -> Rgba8 {
    let bits = |x: F8| -> u32x8 { wide::bytemuck::cast(x.fast_round_int()) };
    let (r, g, b) = (bits(r), bits(g), bits(b));
    Rgba8(r | (g << 8) | (b << 16) | u32x8::splat(0xff00_0000))
}

/// Lane `j` of the result is lane `(j + r) mod 8` of `v`: moves the first
/// lanes of a computed chunk to the end of an overlapping window (`vpermd`).
#[inline(always)]
pub(crate) fn rotate(v: F8, r: usize) -> F8 {
    let idx = (u32x8::new([0, 1, 2, 3, 4, 5, 6, 7]) + u32x8::splat(r as u32)) & u32x8::splat(7);
    wide::bytemuck::cast(wide::bytemuck::cast::<F8, u32x8>(v).shuffle(idx))
}

impl Rgba8 {
    /// [`rotate`] for colours.
    #[inline(always)]
    pub(crate) fn rotate(self, r: usize) -> Rgba8 {
        let idx = (u32x8::new([0, 1, 2, 3, 4, 5, 6, 7]) + u32x8::splat(r as u32)) & u32x8::splat(7);
        Rgba8(self.0.shuffle(idx))
    }

    /// The 8 colours, lane `j` at index `j`.
    #[inline(always)]
    pub(crate) fn to_array(self) -> [u32; 8] {
        self.0.to_array()
    }

    /// Eight copies of one packed colour.
    #[inline(always)]
    pub(crate) fn splat(c: u32) -> Rgba8 {
        Rgba8(u32x8::splat(c))
    }

    /// The first 8 colours of `s`.
    #[inline(always)]
    pub(crate) fn load(s: &[u32]) -> Rgba8 {
        let a: [u32; 8] = s[..8].try_into().expect("slice of 8 colours");
        Rgba8(u32x8::new(a))
    }

    /// Stores the 8 colours into the first 8 of `s`.
    #[inline(always)]
    pub(crate) fn store(self, s: &mut [u32]) {
        s[..8].copy_from_slice(&self.0.to_array());
    }

    /// `self` in the lanes where `mask` is set, `other` elsewhere.
    #[inline(always)]
    pub(crate) fn select(mask: F8, t: Rgba8, f: Rgba8) -> Rgba8 {
        let m = wide::bytemuck::cast::<F8, u32x8>(mask);
        Rgba8(m.select(t.0, f.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `vrsqrt14ps` within Intel's documented `2^-14` on every lane width,
    /// over a wide range of squared lengths.
    #[cfg(all(
        target_arch = "x86_64",
        target_feature = "avx512f",
        target_feature = "avx512vl"
    ))]
    #[test]
    fn rsqrt14_meets_its_documented_error() {
        fn check<V: Lanes>() {
            let bound = crate::Rsqrt::Rsqrt14.relative_error();
            let mut worst = 0.0f64;
            for k in 0..20_000 {
                let x = 10f32.powf(-20.0 + 40.0 * k as f32 / 20_000.0);
                let got = Rsqrt14::rsqrt(V::splat(x)).lane(0) as f64;
                let want = 1.0 / (x as f64).sqrt();
                worst = worst.max((got / want - 1.0).abs());
            }
            assert!(worst < bound, "{worst:e} ≥ {bound:e}");
            // It is an estimate, not the correctly rounded value.
            assert!(worst > 1e-7, "{worst:e}");
        }
        check::<F4>();
        check::<F8>();
        check::<f32x16>();
    }

    /// [`pow_real`] against `f64` on every lane width, over the whole base
    /// range of each exponent (bases from the cutoff to 1, geometric and
    /// near 1), within [`POW_ABS_ERR`]; and where the base exceeds 1 (an
    /// rsqrt's error), within its relative form.
    #[test]
    fn the_real_power_is_within_its_derived_bound() {
        fn check<V: Lanes>() {
            for s in [1.0f32, 1.5, 2.7, 7.5, 31.7, 100.3, 1000.1, 12345.6, 65535.5] {
                let cutoff = (1e-7f64).powf(1.0 / s as f64);
                let bound = POW_ABS_ERR;
                let mut bases: Vec<f32> = (0..20_000)
                    .map(|i| (cutoff.powf(1.0 - i as f64 / 20_000.0)) as f32)
                    .collect();
                bases.extend((0..4_000).map(|i| 1.0 - i as f32 * f32::EPSILON / 2.0));
                bases.extend((1..200).map(|i| 1.0 + i as f32 * f32::EPSILON));
                for chunk in bases.chunks(V::N) {
                    let mut lanes = vec![chunk[0]; V::N];
                    lanes[..chunk.len()].copy_from_slice(chunk);
                    let got = pow_real(V::load(&lanes), s);
                    for (j, &b) in lanes.iter().enumerate() {
                        let exact = (b as f64).powf(s as f64);
                        let g = got.lane(j) as f64;
                        let err = (g - exact).abs();
                        let allowed = if b <= 1.0 {
                            bound
                        } else {
                            bound * exact.max(1.0)
                        };
                        assert!(
                            err <= allowed,
                            "s = {s}, b = {b}: {g} against {exact} ({err:e} > {allowed:e})"
                        );
                    }
                }
            }
        }
        check::<F4>();
        check::<F8>();
        check::<f32x16>();
    }

    /// Lanes below the cutoff, zero, negative or NaN give finite values
    /// (the caller masks them) or NaN, never a trap or an out-of-range
    /// exponent: the clamp of `y` keeps `2^k` built from valid bits.
    #[test]
    fn the_real_power_stays_finite_where_it_is_masked() {
        let v = F8::new([0.0, -1.0, 1e-30, f32::MIN_POSITIVE, 1e-45, 2.0, 1e30, 0.5]);
        let got = pow_real(v, 31.7);
        for j in [0usize, 1, 2, 3, 4, 7] {
            assert!(
                got.lane(j).is_finite() || got.lane(j).is_nan(),
                "{j}: {}",
                got.lane(j)
            );
        }
        assert!(got.lane(5).is_finite() && got.lane(5) > 1e9);
    }
    use segshade_raster::{pack_rgba, quantize, quantize_levels};

    #[test]
    fn pack_rounds_like_quantize_levels() {
        for k in 0..=2550 {
            let v = k as f32 / 10.0;
            let l = [v, 255.0 - v, v * 0.5];
            let got = pack_levels(F8::splat(l[0]), F8::splat(l[1]), F8::splat(l[2]));
            let want = quantize_levels(glam::Vec3::from(l));
            assert!(got.0.to_array().iter().all(|&c| c == want), "{v}");
        }
        let q = clamp0(
            F8::new([f32::NAN, -1.0, 2.0, 0.5, f32::INFINITY, -0.0, 1.0, 1e-30]),
            1.0,
        ) * F8::splat(255.0);
        let got = pack_levels(q, q, q).0.to_array();
        for (j, v) in [f32::NAN, -1.0, 2.0, 0.5, f32::INFINITY, -0.0, 1.0, 1e-30]
            .into_iter()
            .enumerate()
        {
            let c = quantize(v);
            assert_eq!(got[j], pack_rgba(c, c, c), "{v}");
        }
    }

    #[test]
    fn rsqrt_variants_meet_their_error() {
        let mut worst = [0f64; 3];
        let mut x = 1e-20f32;
        while x < 1e30 {
            let v = F8::splat(x) * F8::new(std::array::from_fn(|j| 1.0 + j as f32 / 8.0));
            let want = v.to_array().map(|x| 1.0 / (x as f64).sqrt());
            let got = [
                Estimate::rsqrt(v).to_array(),
                Newton::rsqrt(v).to_array(),
                Sqrt::rsqrt(v).to_array(),
            ];
            for (w, g) in worst.iter_mut().zip(got) {
                for j in 0..8 {
                    *w = w.max((g[j] as f64 / want[j] - 1.0).abs());
                }
            }
            x *= 1.37;
        }
        // Intel documents |rel. err| ≤ 1.5·2^-12 ≈ 3.7e-4 for rsqrtps.
        assert!(worst[0] <= 3.7e-4, "{worst:?}");
        assert!(worst[1] <= 5e-7, "{worst:?}");
        eprintln!("rsqrt relative errors (estimate, newton, sqrt): {worst:?}");
        assert!(worst[2] <= 1.2e-7, "{worst:?}");
    }

    #[test]
    fn rotation_moves_lanes() {
        let v = F8::new([0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0]);
        assert_eq!(
            rotate(v, 3).to_array(),
            [3.0, 4.0, 5.0, 6.0, 7.0, 0.0, 1.0, 2.0]
        );
        let c = Rgba8(u32x8::new([0, 1, 2, 3, 4, 5, 6, 7]));
        assert_eq!(c.rotate(5).0.to_array(), [5, 6, 7, 0, 1, 2, 3, 4]);
    }

    #[test]
    fn zero_nan_and_inf_lengths_are_masked() {
        let len2 = F8::new([0.0, f32::NAN, f32::INFINITY, 1e-30, 1e-20, 1.0, 4.0, 1e38]);
        let (_, valid) = inv_length::<F8, Newton>(len2);
        assert_eq!(mask_bits(valid), 0b1111_0000);
    }

    #[test]
    fn powi_matches_scalar_squaring() {
        for e in [1u32, 2, 3, 5, 8, 31, 32, 33, 100, 1024] {
            let b = F8::new([0.3, 0.5, 0.9, 0.99, 0.999, 1.0, 0.0, 0.7]);
            let got = powi(b, e).to_array();
            for (j, &x) in b.to_array().iter().enumerate() {
                let mut want = 1.0f32;
                let (mut base, mut k) = (x, e);
                while k > 0 {
                    if k & 1 == 1 {
                        want *= base;
                    }
                    k >>= 1;
                    if k > 0 {
                        base *= base;
                    }
                }
                assert_eq!(got[j].to_bits(), want.to_bits(), "{x}^{e}");
            }
        }
    }
}
