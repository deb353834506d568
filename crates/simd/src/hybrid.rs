//! `hybrid(L)`: the paper's method on lanes. Phong at the ends of digital
//! segments of `L` pixels, linear interpolation between, with the segment
//! layout of `segshade_reference::hybrid`:
//!
//! - segments start at the span's first pixel and step by `L`; the last one
//!   ends at the span's last pixel `w − 1` and may be shorter; neighbouring
//!   segments share their endpoint, so a span of `w` pixels has
//!   [`endpoints`]`(w, L)` endpoints, each lit once;
//! - endpoint `k`'s normal is `n + dn·(k·L)`, the last one's `n + dn·(w − 1)`
//!   (unfused, as in the reference);
//! - pixel `a + t` of the segment `[a, b]` gets `I_a + (I_b − I_a)·(1/(b − a))·t`
//!   in 8-bit levels; the span's last pixel gets its endpoint's own value.
//!
//! Three phases, each on full vectors:
//!
//! 1. **Light** the endpoints in SoA batches of 4, 8 or 16 lanes (lane `j` =
//!    endpoint `j`; [`Batch`]) into per-endpoint level arrays. With
//!    [`Strategy::Span`] each span's endpoints make their own batches (short
//!    spans leave lanes idle); with [`Strategy::Triangle`] the endpoint normals
//!    of all spans of a triangle (up to [`BUDGET`] endpoints) are collected
//!    first and lit back to back in full batches — independent work that the
//!    out-of-order core overlaps, instead of one dependent chain per span
//!    (rsqrt → Newton → dots → squarings → clamp → store).
//! 2. **Slopes**: `(I_{k+1} − I_k)·(1/len_k)` for 8 segments per vector.
//! 3. **Fill** 8 pixels per vector, then one masked tail: each lane's segment
//!    value and slope are broadcast (`L` a multiple of 8: a chunk lies in one
//!    segment), gathered by constant shuffles (`L` = 1, 2, 4: a chunk holds
//!    `8/L` whole segments) or, for any other `L`, assembled lane by lane.

use segshade_raster::{Band, Span, SpanShader, SpanTarget};
use segshade_scene::Lighting;

use crate::lanes::{Estimate, Exact, F4, F8, F16, Lanes, Newton, RsqrtMode, f8, lerp, pixel_index};
use crate::light::Light;
use crate::pixels::{Color, Kernel, Sink, depth, for_chunks, with_sink};
use crate::{Batch, Rsqrt, SimdOptions, Strategy};

/// The hybrid method with segments of `segment` pixels, on lanes.
#[derive(Clone, Copy, Debug)]
pub struct Hybrid {
    /// Light and material.
    pub lighting: Lighting,
    /// Segment length `L ≥ 1` (0 is treated as 1).
    pub segment: usize,
    /// Batch width, batching strategy and reciprocal square root.
    pub options: SimdOptions,
    light: Light,
}

/// Most endpoints collected before lighting, with [`Strategy::Triangle`]: the
/// nine `f32` arrays of a group (normals, levels, slopes; 36 KiB) stay in L1/L2.
/// A span with more endpoints is a group of its own.
pub const BUDGET: usize = 1024;

/// Slack after the last endpoint of every array: whole-vector stores of a
/// batch of up to 16 lanes, and reads of 8 segments past the last one.
const PAD: usize = 32;

/// Number of segment endpoints of a span of `w` pixels with segments of `l`
/// pixels: `⌈(w − 1)/l⌉ + 1` for `w ≥ 1`, 0 for an empty span.
pub fn endpoints(w: usize, l: usize) -> usize {
    match w {
        0 | 1 => w,
        _ => (w - 1).div_ceil(l.max(1)) + 1,
    }
}

impl Hybrid {
    /// The hybrid method for `lighting` with segments of `segment` pixels and
    /// the default [`SimdOptions`].
    pub fn new(lighting: Lighting, segment: usize) -> Hybrid {
        Hybrid::with_options(lighting, segment, SimdOptions::default())
    }

    /// The hybrid method with the given variant.
    pub fn with_options(lighting: Lighting, segment: usize, options: SimdOptions) -> Hybrid {
        Hybrid {
            lighting,
            segment: segment.max(1),
            options,
            light: Light::new(&lighting),
        }
    }
}

/// Per-band buffers of the endpoint phases (grown on demand, never shrunk).
#[derive(Debug, Default)]
pub struct HybridScratch {
    normals: [Vec<f32>; 3],
    levels: [Vec<f32>; 3],
    slopes: [Vec<f32>; 3],
    offsets: Vec<usize>,
}

impl HybridScratch {
    /// Room for `n` endpoints (and the padding); normals only when collecting.
    fn reserve(&mut self, n: usize, normals: bool) {
        let n = n + PAD;
        let grow = |v: &mut Vec<f32>| {
            if v.len() < n {
                v.resize(n, 0.0);
            }
        };
        self.levels.iter_mut().for_each(grow);
        self.slopes.iter_mut().for_each(grow);
        if normals {
            self.normals.iter_mut().for_each(grow);
        }
    }
}

/// The (unnormalised) normals of endpoints `k0 .. k0 + N` of a span of `w`
/// pixels: at pixel `min(k·L, w − 1)`, as `n + dn·p`, unfused. `k·L` is an
/// integer below 2^24 wherever it is not clamped, so it is exact in `f32`
/// and equals the reference's `(k·L) as f32`.
#[inline(always)]
fn endpoint_normals<V: Lanes>(span: &Span, w: usize, l: usize, k0: usize) -> [V; 3] {
    let last = V::splat(w.saturating_sub(1) as f32);
    let p = ((V::splat(k0 as f32) + V::iota()) * V::splat(l as f32)).min(last);
    let (n, dn) = (span.n.to_array(), span.dn.to_array());
    std::array::from_fn(|c| V::splat(n[c]) + V::splat(dn[c]) * p)
}

/// Phase 1 per span: lights the `ne` endpoints into `levels[..][o..]`.
#[inline(always)]
fn light_span<V: Lanes, R: RsqrtMode>(
    light: &Light,
    span: &Span,
    (w, l, ne): (usize, usize, usize),
    levels: &mut [Vec<f32>; 3],
    o: usize,
) {
    let mut k = 0;
    while k < ne {
        let [nx, ny, nz] = endpoint_normals::<V>(span, w, l, k);
        let lv = light.levels::<V, R>(nx, ny, nz);
        for (c, v) in lv.into_iter().enumerate() {
            v.store(&mut levels[c][o + k..]);
        }
        k += V::N;
    }
}

/// Phase 1 of the triangle strategy: the span's endpoint normals into
/// `normals[..][o..]` (whole vectors; the next span overwrites the spill).
#[inline(always)]
fn collect_normals<V: Lanes>(
    span: &Span,
    (w, l, ne): (usize, usize, usize),
    normals: &mut [Vec<f32>; 3],
    o: usize,
) {
    let mut k = 0;
    while k < ne {
        let n = endpoint_normals::<V>(span, w, l, k);
        for (c, v) in n.into_iter().enumerate() {
            v.store(&mut normals[c][o + k..]);
        }
        k += V::N;
    }
}

/// Phase 1 of the triangle strategy: lights `total` collected normals.
#[inline(always)]
fn light_all<V: Lanes, R: RsqrtMode>(
    light: &Light,
    normals: &[Vec<f32>; 3],
    levels: &mut [Vec<f32>; 3],
    total: usize,
) {
    let mut k = 0;
    while k < total {
        let n: [V; 3] = std::array::from_fn(|c| V::load(&normals[c][k..]));
        let lv = light.levels::<V, R>(n[0], n[1], n[2]);
        for (c, v) in lv.into_iter().enumerate() {
            v.store(&mut levels[c][k..]);
        }
        k += V::N;
    }
}

/// Phase 2: the slope of each of the span's `ne − 1` segments, 8 at a time.
/// Every segment is `l` pixels long but the last, which ends at `w − 1`.
#[inline(always)]
fn slopes(
    levels: &[Vec<f32>; 3],
    slopes: &mut [Vec<f32>; 3],
    o: usize,
    (w, l, ne): (usize, usize, usize),
) {
    if ne < 2 {
        return;
    }
    let segs = ne - 1;
    let inv_l = F8::splat(1.0 / l as f32);
    let inv_last = F8::splat(1.0 / ((w - 1) - (segs - 1) * l) as f32);
    let last = F8::splat((segs - 1) as f32);
    let mut k = 0;
    while k < segs {
        let inv = pixel_index(k).eq(last).select(inv_last, inv_l);
        for c in 0..3 {
            let a = F8::load(&levels[c][o + k..]);
            let b = F8::load(&levels[c][o + k + 1..]);
            ((b - a) * inv).store(&mut slopes[c][o + k..]);
        }
        k += 8;
    }
}

/// Phase 3: the depth-tested fill of one span from its endpoint levels and
/// segment slopes (slices starting at the span's first endpoint).
struct Fill<'a> {
    span: &'a Span,
    w: usize,
    l: usize,
    ne: usize,
    levels: [&'a [f32]; 3],
    slopes: [&'a [f32]; 3],
}

impl Fill<'_> {
    /// The chunk's depths and colours; the span's last pixel takes its
    /// endpoint's own level, as in the reference.
    #[inline(always)]
    fn finish(&self, i0: usize, mut lv: [F8; 3]) -> (F8, Color) {
        if i0 + 8 >= self.w {
            let at_last = <F8 as Lanes>::iota().eq(F8::splat((self.w - 1 - i0) as f32));
            for (c, v) in lv.iter_mut().enumerate() {
                *v = at_last.select(F8::splat(self.levels[c][self.ne - 1]), *v);
            }
        }
        (depth(self.span, i0), Color::Levels(lv))
    }

    /// `L` a multiple of 8: every chunk lies in one segment.
    #[inline(always)]
    fn run_wide<S: Sink>(&self, px: &mut S) {
        let (mut k, mut t0) = (0usize, 0usize);
        for_chunks(px, self.w, |i0| {
            let t = F8::splat(t0 as f32) + <F8 as Lanes>::iota();
            let lv = std::array::from_fn(|c| {
                lerp(
                    F8::splat(self.levels[c][k]),
                    F8::splat(self.slopes[c][k]),
                    t,
                )
            });
            t0 += 8;
            if t0 == self.l {
                (k, t0) = (k + 1, 0);
            }
            self.finish(i0, lv)
        });
    }

    /// `L` divides 8: a chunk holds `8/L` whole segments.
    #[inline(always)]
    fn run_small<S: Sink, const L: usize>(&self, px: &mut S) {
        let t = f8(std::array::from_fn(|j| (j % L) as f32));
        for_chunks(px, self.w, |i0| {
            let k0 = i0 / L;
            let lv = std::array::from_fn(|c| {
                let (a, s) = (&self.levels[c][k0..k0 + 8], &self.slopes[c][k0..k0 + 8]);
                let a = f8(std::array::from_fn(|j| a[j / L]));
                let s = f8(std::array::from_fn(|j| s[j / L]));
                lerp(a, s, t)
            });
            self.finish(i0, lv)
        });
    }

    /// Any other `L`: each lane's segment assembled in the lane loop.
    #[inline(always)]
    fn run_any<S: Sink>(&self, px: &mut S) {
        let (mut k, mut t) = (0usize, 0usize);
        for_chunks(px, self.w, |i0| {
            let (mut a, mut s, mut tt) = ([[0f32; 8]; 3], [[0f32; 8]; 3], [0f32; 8]);
            for j in 0..8 {
                for c in 0..3 {
                    a[c][j] = self.levels[c][k];
                    s[c][j] = self.slopes[c][k];
                }
                tt[j] = t as f32;
                t += 1;
                if t == self.l {
                    (k, t) = (k + 1, 0);
                }
            }
            let tt = f8(tt);
            let lv = std::array::from_fn(|c| lerp(f8(a[c]), f8(s[c]), tt));
            self.finish(i0, lv)
        });
    }
}

impl Kernel for Fill<'_> {
    #[inline(always)]
    fn run<S: Sink>(&self, px: &mut S) {
        match self.l {
            1 => self.run_small::<S, 1>(px),
            2 => self.run_small::<S, 2>(px),
            4 => self.run_small::<S, 4>(px),
            l if l.is_multiple_of(8) => self.run_wide(px),
            _ => self.run_any(px),
        }
    }
}

/// Slices of the three channels from `o` on.
fn from(v: &[Vec<f32>; 3], o: usize) -> [&[f32]; 3] {
    std::array::from_fn(|c| &v[c][o..])
}

impl Hybrid {
    /// The span strategy: light, slopes, fill, for one span.
    fn span<V: Lanes, R: RsqrtMode>(
        &self,
        span: &Span,
        target: SpanTarget<'_>,
        sc: &mut HybridScratch,
    ) {
        let w = span.len().min(target.color.len()).min(target.depth.len());
        if w == 0 {
            return;
        }
        let l = self.segment.max(1);
        let geo = (w, l, endpoints(w, l));
        sc.reserve(geo.2, false);
        light_span::<V, R>(&self.light, span, geo, &mut sc.levels, 0);
        slopes(&sc.levels, &mut sc.slopes, 0, geo);
        let fill = Fill {
            span,
            w,
            l,
            ne: geo.2,
            levels: from(&sc.levels, 0),
            slopes: from(&sc.slopes, 0),
        };
        with_sink(target, &fill);
    }

    /// The triangle strategy: collect the endpoint normals of up to
    /// [`BUDGET`] endpoints' worth of spans, light them all, then fill each span.
    fn triangle<V: Lanes, R: RsqrtMode>(
        &self,
        spans: &[Span],
        band: &mut Band<'_>,
        sc: &mut HybridScratch,
    ) {
        let l = self.segment.max(1);
        let mut rest = spans;
        while !rest.is_empty() {
            sc.offsets.clear();
            let mut total = 0;
            for s in rest {
                let ne = endpoints(s.len(), l);
                if !sc.offsets.is_empty() && total + ne > BUDGET {
                    break;
                }
                sc.reserve(total + ne, true);
                collect_normals::<V>(s, (s.len(), l, ne), &mut sc.normals, total);
                sc.offsets.push(total);
                total += ne;
            }
            light_all::<V, R>(&self.light, &sc.normals, &mut sc.levels, total);
            let taken = sc.offsets.len();
            for (s, &o) in rest[..taken].iter().zip(&sc.offsets) {
                let w = s.len();
                if w == 0 {
                    continue;
                }
                let geo = (w, l, endpoints(w, l));
                slopes(&sc.levels, &mut sc.slopes, o, geo);
                let fill = Fill {
                    span: s,
                    w,
                    l,
                    ne: geo.2,
                    levels: from(&sc.levels, o),
                    slopes: from(&sc.slopes, o),
                };
                with_sink(band.span_target(s), &fill);
            }
            rest = &rest[taken..];
        }
    }
}

/// Calls `$self.$f::<V, R>(args)` for the options' batch width and rsqrt.
macro_rules! dispatch {
    ($self:ident . $f:ident ( $($arg:expr),* )) => {
        match ($self.options.batch, $self.options.rsqrt) {
            (Batch::Four, Rsqrt::Estimate) => $self.$f::<F4, Estimate>($($arg),*),
            (Batch::Four, Rsqrt::Newton) => $self.$f::<F4, Newton>($($arg),*),
            (Batch::Four, Rsqrt::Exact) => $self.$f::<F4, Exact>($($arg),*),
            (Batch::Eight, Rsqrt::Estimate) => $self.$f::<F8, Estimate>($($arg),*),
            (Batch::Eight, Rsqrt::Newton) => $self.$f::<F8, Newton>($($arg),*),
            (Batch::Eight, Rsqrt::Exact) => $self.$f::<F8, Exact>($($arg),*),
            (Batch::Sixteen, Rsqrt::Estimate) => $self.$f::<F16, Estimate>($($arg),*),
            (Batch::Sixteen, Rsqrt::Newton) => $self.$f::<F16, Newton>($($arg),*),
            (Batch::Sixteen, Rsqrt::Exact) => $self.$f::<F16, Exact>($($arg),*),
        }
    };
}

impl SpanShader for Hybrid {
    type Scratch = HybridScratch;

    fn shade_span(&self, span: &Span, target: SpanTarget<'_>, scratch: &mut HybridScratch) {
        dispatch!(self.span(span, target, scratch))
    }

    fn shade_spans(&self, spans: &[Span], band: &mut Band<'_>, scratch: &mut HybridScratch) {
        match self.options.strategy {
            Strategy::Span => {
                for s in spans {
                    self.shade_span(s, band.span_target(s), scratch);
                }
            }
            Strategy::Triangle => dispatch!(self.triangle(spans, band, scratch)),
        }
    }
}
