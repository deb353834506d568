//! `hermite(L)` on lanes: the reference's cubic Hermite fill
//! (`segshade_reference::hermite`) with its placement: the hybrid's
//! uniform [`Segments`], or the listed one where the reference's
//! [`Splits`] cuts a segment (one home for the rule; most spans have
//! nothing to cut and keep the uniform path).
//!
//! 1. **Light** the endpoints of all spans of a triangle (up to
//!    [`BUDGET`] endpoints) in batches of 8 lanes, value and slope at once
//!    (`Light::levels_and_slopes`: the dot products' derivatives are a few
//!    more FMAs per lane than the hybrid's lighting).
//! 2. **Coefficients** of each segment's cubic, 8 segments per vector:
//!    `c2 = (3δ − 2m_a − m_b)/h`, `c3 = (m_a + m_b − 2δ)/h²`, per channel,
//!    stored as one 12-float record a segment.
//! 3. **Fill** 8 pixels per vector by Horner's rule,
//!    `c0 + t·(c1 + t·(c2 + t·c3))` (three FMAs per channel — fewer than
//!    forward differences of a cubic, which need three additions per
//!    channel plus the carried state, and do not round the same in every
//!    lane), clamped to `[0, 255]`. With `L` a multiple of 8 (and so every
//!    cut piece, [`FINE`](segshade_reference::hermite::FINE)) the fill walks
//!    the segments once: each one's record is broadcast once and `t` is
//!    stepped by 8 along its chunks, and the span's last pixel takes its
//!    endpoint's own value by a select. Otherwise each lane finds its
//!    segment by counting.

use segshade_raster::{Band, Segments, Span, SpanShader, SpanTarget};
use segshade_reference::hermite::Splits;
use segshade_scene::Lighting;

use crate::Rsqrt;
use crate::lanes::{F8, Lanes, RsqrtMode, clamp0, f8, pixel_index};
use crate::light::Light;
use crate::pixels::{Chunks, Color, Kernel, Sink, depth, for_chunks, normals};

/// Cubic Hermite interpolation between the ends of segments of `segment`
/// pixels, on lanes.
///
/// Its derivation assumes a constant `L` and `H` (a directional light and
/// an infinite viewer): `segshade`'s facade refuses it a local lighting
/// (`Method::needs_constant_light`). Given one directly, it uses the
/// lighting's constant `l()` and `h()`, and its error claims do not hold.
#[derive(Clone, Copy, Debug)]
pub struct Hermite {
    lighting: Lighting,
    l: usize,
    rsqrt: Rsqrt,
    light: Light,
    /// The reference's placement rule (one home for it).
    splits: Splits,
}

/// Most endpoints collected before lighting: the hybrid's budget (a span
/// with more is a group of its own).
pub use crate::hybrid::BUDGET;

/// Slack after the last endpoint of every array: whole-vector stores of a
/// batch and reads of 8 segments past the last one.
const PAD: usize = 32;

impl Hermite {
    /// The Hermite method for `lighting` with segments of `segment` pixels
    /// and the default reciprocal square root.
    pub fn new(lighting: Lighting, segment: usize) -> Hermite {
        Hermite::with_rsqrt(lighting, segment, Rsqrt::default())
    }

    /// The Hermite method with the given reciprocal square root.
    pub fn with_rsqrt(lighting: Lighting, segment: usize, rsqrt: Rsqrt) -> Hermite {
        Hermite {
            lighting,
            l: segment.max(1),
            rsqrt,
            light: Light::directional(&lighting),
            splits: Splits::new(&lighting),
        }
    }

    /// Light and material.
    pub fn lighting(&self) -> &Lighting {
        &self.lighting
    }

    /// Segment length `L ≥ 1`.
    pub fn segment(&self) -> usize {
        self.l
    }
}

/// Per-band buffers (grown on demand, never shrunk), SoA by channel.
#[derive(Debug, Default)]
pub struct HermiteScratch {
    /// Endpoint normals and their spans' `dn`.
    normals: [Vec<f32>; 6],
    /// Endpoint levels and slopes (R, G, B each).
    lit: [Vec<f32>; 6],
    /// Segment records: coefficients `c0..c3` per channel (`coef[k][4·c +
    /// q]` for segment `k`), one record a segment, so that the fill reads
    /// a segment's 12 with one lookup.
    coef: Vec<[f32; 12]>,
    /// Endpoint pixels of the spans placed as a list (a split segment),
    /// at the same offsets as their endpoints.
    ends: Vec<u32>,
    /// The last placement ([`Splits::place`]).
    place: Vec<u32>,
    /// Each span's first endpoint, and its endpoint count if its placement
    /// is listed (0 if uniform).
    offsets: Vec<(usize, usize)>,
    room: usize,
}

impl HermiteScratch {
    #[inline(always)]
    fn reserve(&mut self, n: usize) {
        if n >= self.room {
            self.grow(n);
        }
    }

    #[cold]
    fn grow(&mut self, n: usize) {
        let n = n.max(2 * self.room).max(BUDGET);
        let all = self.normals.iter_mut().chain(&mut self.lit);
        for v in all {
            v.resize(n + PAD, 0.0);
        }
        self.coef.resize(n + PAD, [0.0; 12]);
        self.ends.resize(n + PAD, 0);
        self.room = n;
    }
}

/// Stores the endpoint normals of `span` (and its `dn`) from `o` on.
#[inline(always)]
fn collect(span: &Span, seg: &Segments, out: &mut [Vec<f32>; 6], o: usize) {
    let ne = seg.endpoints();
    let dn = span.dn.to_array();
    let mut k = 0;
    while k < ne {
        let p = f8(std::array::from_fn(|j| {
            seg.endpoint((k + j).min(ne - 1)) as u32 as f32
        }));
        let n = normals(span, p);
        for c in 0..3 {
            n[c].store(&mut out[c][o + k..o + k + 8]);
            F8::splat(dn[c]).store(&mut out[3 + c][o + k..o + k + 8]);
        }
        k += 8;
    }
}

/// Lights `total` collected endpoints: levels and slopes.
#[inline(always)]
fn light_all<R: RsqrtMode>(
    light: &Light,
    normals: &[Vec<f32>; 6],
    lit: &mut [Vec<f32>; 6],
    total: usize,
) {
    let mut k = 0;
    while k < total {
        let n: [F8; 3] = std::array::from_fn(|c| F8::load(&normals[c][k..k + 8]));
        let dn: [F8; 3] = std::array::from_fn(|c| F8::load(&normals[3 + c][k..k + 8]));
        let (lv, sl) = light.levels_and_slopes::<F8, R>(n, dn);
        for c in 0..3 {
            lv[c].store(&mut lit[c][k..k + 8]);
            sl[c].store(&mut lit[3 + c][k..k + 8]);
        }
        k += 8;
    }
}

/// The cubics of one span's segments (endpoints from `o` on), 8 segments
/// per vector, and after the last one the constant "segment" of the last
/// endpoint (the span's last pixel).
#[inline(always)]
fn coefficients(lit: &[Vec<f32>; 6], coef: &mut [[f32; 12]], o: usize, seg: &Segments) {
    // Two copies: the uniform placement's lengths are one splat, a listed
    // one's are read segment by segment.
    if seg.is_uniform() {
        coefficients_of::<true>(lit, coef, o, seg)
    } else {
        coefficients_of::<false>(lit, coef, o, seg)
    }
}

#[inline(always)]
fn coefficients_of<const UNIFORM: bool>(
    lit: &[Vec<f32>; 6],
    coef: &mut [[f32; 12]],
    o: usize,
    seg: &Segments,
) {
    let (ne, segs) = (seg.endpoints(), seg.count());
    let inv_l = F8::splat(seg.inv_step());
    let last = F8::splat(segs.saturating_sub(1) as u32 as f32);
    let inv_last = F8::splat(if segs > 0 { seg.inv_len(segs - 1) } else { 0.0 });
    // Cut once: segments `k .. k + 8` of every batch are within `ne + 8`.
    let recs = &mut coef[o..o + ne + 8];
    let mut k = 0;
    while k < segs {
        let inv = if UNIFORM {
            pixel_index(k).eq(last).select(inv_last, inv_l)
        } else {
            f8(std::array::from_fn(|j| seg.inv_len((k + j).min(segs - 1))))
        };
        // Only the batch's real segments are stored (most spans have one
        // or two).
        let real = (segs - k).min(8);
        for c in 0..3 {
            let at = |v: &Vec<f32>, d: usize| F8::load(&v[o + k + d..o + k + d + 8]);
            let (ia, ib) = (at(&lit[c], 0), at(&lit[c], 1));
            let (ma, mb) = (at(&lit[3 + c], 0), at(&lit[3 + c], 1));
            let delta = (ib - ia) * inv;
            let c2 = (delta * F8::splat(3.0) - ma * F8::splat(2.0) - mb) * inv;
            let c3 = (ma + mb - delta * F8::splat(2.0)) * (inv * inv);
            for (q, v) in [ia, ma, c2, c3].into_iter().enumerate() {
                for (r, x) in recs[k..k + real].iter_mut().zip(v.to_array()) {
                    r[4 * c + q] = x;
                }
            }
        }
        k += 8;
    }
    let end = &mut coef[o + ne - 1];
    *end = [0.0; 12];
    for c in 0..3 {
        end[4 * c] = lit[c][o + ne - 1];
    }
}

/// The fill of one span from its coefficients.
struct Fill<'a> {
    span: &'a Span,
    seg: Segments<'a>,
    /// Every segment but the last is a whole number of chunks (`L` a
    /// multiple of 8, and so are the pieces of a split one): the fill
    /// walks the segments ([`Fill::wide`]).
    walk: bool,
    /// The span's segment records, from its first segment on.
    coef: &'a [[f32; 12]],
}

impl Fill<'_> {
    #[inline(always)]
    fn horner(c: [F8; 4], t: F8) -> F8 {
        clamp0(c[3].fma(t, c[2]).fma(t, c[1]).fma(t, c[0]), 255.0)
    }
}

impl Chunks for Fill<'_> {
    #[inline(always)]
    fn chunk(&mut self, i0: usize) -> (F8, Color) {
        let w = self.seg.width();
        let lv = if self.walk {
            // The chunk lies in one segment (the one of its first pixel,
            // or the last segment for the chunk that ends on the span's
            // last pixel), whose coefficients are broadcast; the span's
            // last pixel takes its endpoint's own value.
            let (k, t0) = self.seg.locate(i0.min(w.saturating_sub(2)));
            let t = pixel_index(t0 + i0 - i0.min(w.saturating_sub(2)));
            let end = self.seg.count();
            let at_last = <F8 as Lanes>::iota().eq(F8::splat((w - 1 - i0) as u32 as f32));
            std::array::from_fn(|c| {
                let v = Fill::horner(
                    std::array::from_fn(|q| F8::splat(self.coef[k][4 * c + q])),
                    t,
                );
                at_last.select(F8::splat(self.coef[end][4 * c]), v)
            })
        } else {
            let last = self.seg.count();
            let mut tt = [0f32; 8];
            let mut kk = [0usize; 8];
            for j in 0..8 {
                let i = i0 + j;
                (kk[j], tt[j]) = if i + 1 >= w {
                    (last, 0.0)
                } else {
                    let (k, t) = self.seg.locate(i);
                    (k, t as u32 as f32)
                };
            }
            let t = f8(tt);
            std::array::from_fn(|c| {
                let cf = std::array::from_fn(|q| f8(kk.map(|k| self.coef[k][4 * c + q])));
                Fill::horner(cf, t)
            })
        };
        (depth(self.span, i0), Color::Levels(lv))
    }
}

impl Fill<'_> {
    /// Every segment a whole number of chunks ([`Fill::walk`]): walks the
    /// segments once, each one's 12 coefficients broadcast once and `t`
    /// stepped by 8 along its chunks (the same `t`, exact integers, as
    /// [`Chunks::chunk`] finds by [`Segments::locate`], so the same bits).
    /// Stores every chunk before the one holding the span's last pixel
    /// (`plain` of them) and returns that one's levels, for
    /// [`Fill::finish`].
    #[inline(always)]
    fn wide<S: Sink>(&self, px: &mut S, plain: usize) -> [F8; 3] {
        if self.seg.is_uniform() {
            self.wide_of::<S, true>(px, plain)
        } else {
            self.wide_of::<S, false>(px, plain)
        }
    }

    #[inline(always)]
    fn wide_of<S: Sink, const UNIFORM: bool>(&self, px: &mut S, plain: usize) -> [F8; 3] {
        let step = self.seg.step() / 8;
        let segs = self.seg.count();
        // Cut once: the records of segments `0 .. segs`, and after them the
        // constant "segment" of the span's last pixel.
        let (coef, end) = self.coef[..segs + 1].split_at(segs);
        let mut c = 0;
        for (k, r) in coef.iter().enumerate() {
            // Chunks of this segment; the last segment may be shorter,
            // and its walk ends at chunk `plain`.
            let per = if UNIFORM {
                step
            } else {
                (self.seg.endpoint(k + 1) - self.seg.endpoint(k)).div_ceil(8)
            };
            // Plain loops, not `array::from_fn`: these run once a segment,
            // and nested `from_fn` closures were left as calls.
            let mut cf = [[F8::splat(0.0); 4]; 3];
            for (ch, row) in cf.iter_mut().enumerate() {
                for (q, v) in row.iter_mut().enumerate() {
                    *v = F8::splat(r[4 * ch + q]);
                }
            }
            let mut t = <F8 as Lanes>::iota();
            for _ in 0..per {
                let out = [0, 1, 2].map(|ch| Fill::horner(cf[ch], t));
                if c == plain {
                    return out;
                }
                px.put(8 * c, depth(self.span, 8 * c), Color::Levels(out));
                t += F8::splat(8.0);
                c += 1;
            }
        }
        // The last chunk holds only the span's last pixel.
        [0, 1, 2].map(|ch| F8::splat(end[0][4 * ch]))
    }

    /// The chunk holding the span's last pixel: that pixel takes its
    /// endpoint's own value; then the store, full or tail.
    #[inline(always)]
    fn finish<S: Sink>(&self, px: &mut S, w: usize, i0: usize, mut lv: [F8; 3]) {
        let end = self.seg.count();
        let at_last = <F8 as Lanes>::iota().eq(F8::splat((w - 1 - i0) as u32 as f32));
        for (ch, v) in lv.iter_mut().enumerate() {
            *v = at_last.select(F8::splat(self.coef[end][4 * ch]), *v);
        }
        let (z, c) = (depth(self.span, i0), Color::Levels(lv));
        match w - i0 {
            8 => px.put(i0, z, c),
            rem => px.put_tail(i0, rem, z, c),
        }
    }
}

impl Kernel for Fill<'_> {
    #[inline(always)]
    fn run<S: Sink>(&self, px: &mut S) {
        let w = self.seg.width().min(px.len());
        if w == 0 {
            return;
        }
        if self.walk && w == self.seg.width() {
            // Every chunk before the one holding the last pixel is full.
            let plain = (w - 1) / 8;
            let lv = self.wide(px, plain);
            return self.finish(px, w, 8 * plain, lv);
        }
        let mut me = Fill { ..*self };
        for_chunks(px, self.seg.width(), &mut me);
    }
}

impl Hermite {
    fn triangle<R: RsqrtMode>(&self, spans: &[Span], band: &mut Band<'_>, sc: &mut HermiteScratch) {
        let mut rest = spans;
        while !rest.is_empty() {
            sc.offsets.clear();
            let mut total = 0;
            for s in rest {
                let uniform = Segments::new(s.len(), self.l);
                // Most spans have nothing to cut: the uniform placement,
                // as the hybrid's, without a list.
                let (ne, listed) = match self.splits.features(s, s.len(), self.l) {
                    None => (uniform.endpoints(), false),
                    Some(_) => {
                        let seg = self.splits.place(s, s.len(), self.l, &mut sc.place);
                        (seg.endpoints(), !seg.is_uniform())
                    }
                };
                if !sc.offsets.is_empty() && total + ne > BUDGET {
                    break;
                }
                sc.reserve(total + ne);
                let seg = if listed {
                    let ends = &mut sc.ends[total..total + ne];
                    ends.copy_from_slice(&sc.place);
                    Segments::listed(ends).unwrap_or(uniform)
                } else {
                    uniform
                };
                collect(s, &seg, &mut sc.normals, total);
                sc.offsets.push((total, if listed { ne } else { 0 }));
                total += ne;
            }
            light_all::<R>(&self.light, &sc.normals, &mut sc.lit, total);
            let taken = sc.offsets.len();
            for (j, s) in rest[..taken].iter().enumerate() {
                let (o, listed) = sc.offsets[j];
                if s.is_empty() {
                    continue;
                }
                let uniform = Segments::new(s.len(), self.l);
                let seg = match listed {
                    0 => uniform,
                    ne => Segments::listed(&sc.ends[o..o + ne]).unwrap_or(uniform),
                };
                coefficients(&sc.lit, &mut sc.coef, o, &seg);
                let fill = Fill {
                    span: s,
                    seg,
                    walk: self.l.is_multiple_of(8),
                    coef: &sc.coef[o..],
                };
                crate::pixels::with_sink(band.span_target(s), &fill);
            }
            rest = &rest[taken..];
        }
    }

    fn span<R: RsqrtMode>(&self, span: &Span, target: SpanTarget<'_>, sc: &mut HermiteScratch) {
        let w = target.width(span);
        if w == 0 {
            return;
        }
        let uniform = Segments::new(w, self.l);
        let (ne, listed) = {
            let seg = self.splits.place(span, w, self.l, &mut sc.place);
            (seg.endpoints(), !seg.is_uniform())
        };
        sc.reserve(ne);
        // The placement is placed once; a listed one is read back from
        // `sc.place`, which `reserve` does not touch.
        let seg = if listed {
            Segments::listed(&sc.place).unwrap_or(uniform)
        } else {
            uniform
        };
        collect(span, &seg, &mut sc.normals, 0);
        light_all::<R>(&self.light, &sc.normals, &mut sc.lit, ne);
        coefficients(&sc.lit, &mut sc.coef, 0, &seg);
        let fill = Fill {
            span,
            seg,
            walk: self.l.is_multiple_of(8),
            coef: &sc.coef[..],
        };
        crate::pixels::with_sink(target, &fill);
    }
}

impl SpanShader for Hermite {
    type Scratch = HermiteScratch;

    fn shade_span(&self, span: &Span, target: SpanTarget<'_>, scratch: &mut HermiteScratch) {
        by_rsqrt!(self.span(span, target, scratch))
    }

    fn shade_spans(&self, spans: &[Span], band: &mut Band<'_>, scratch: &mut HermiteScratch) {
        by_rsqrt!(self.triangle(spans, band, scratch))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    /// The chunk-by-chunk fill ([`Chunks::chunk`], each chunk locating its
    /// segment), the form [`Fill::wide`] replaces for `L` a multiple of 8.
    struct PerChunk<'a>(Fill<'a>);

    impl Kernel for PerChunk<'_> {
        fn run<S: Sink>(&self, px: &mut S) {
            let mut me = Fill { ..self.0 };
            for_chunks(px, self.0.seg.width(), &mut me);
        }
    }

    /// Colours and captured intensities of one span by the given fill, and
    /// whether its placement was listed (a segment cut).
    fn shade(span: &Span, l: usize, per_chunk: bool) -> (Vec<u32>, Vec<Vec3>, bool) {
        let w = span.len();
        let (mut color, mut depth, mut lit) = (vec![0u32; w], vec![1.0f32; w], vec![Vec3::ZERO; w]);
        let hermite = Hermite::new(Lighting::default(), l);
        let mut sc = HermiteScratch::default();
        let mut place = Vec::new();
        let seg = hermite.splits.place(span, w, l, &mut place);
        let listed = !seg.is_uniform();
        sc.reserve(seg.endpoints());
        collect(span, &seg, &mut sc.normals, 0);
        light_all::<crate::lanes::Newton>(
            &hermite.light,
            &sc.normals,
            &mut sc.lit,
            seg.endpoints(),
        );
        coefficients(&sc.lit, &mut sc.coef, 0, &seg);
        let fill = Fill {
            span,
            seg,
            walk: true,
            coef: &sc.coef[..],
        };
        let target = SpanTarget {
            color: &mut color,
            depth: &mut depth,
            intensity: Some(&mut lit),
        };
        if per_chunk {
            crate::pixels::with_sink(target, &PerChunk(fill));
        } else {
            crate::pixels::with_sink(target, &fill);
        }
        (color, lit, listed)
    }

    /// The segment-walking fill gives the chunk-by-chunk fill's pixels bit
    /// for bit, for every multiple-of-8 `L` and every span width up to
    /// several segments (the last chunk full, partial, or holding only the
    /// last pixel), uniform and cut placements (the span crosses the
    /// highlight).
    #[test]
    fn walking_the_segments_gives_the_per_chunk_fill_bit_for_bit() {
        let mut cut = 0;
        for l in [8, 16, 32, 64] {
            for w in (1..=300).chain([517, 1031]) {
                let span = Span {
                    x1: w as u32,
                    z: 0.5,
                    dz: -1e-4,
                    n: Vec3::new(-0.8, 0.3, 0.5),
                    dn: Vec3::new(1.6 / w as f32, -0.2 / w as f32, 0.4 / w as f32),
                    ..Span::default()
                };
                let (c0, i0, listed) = shade(&span, l, true);
                let (c1, i1, _) = shade(&span, l, false);
                cut += listed as usize;
                assert_eq!(c0, c1, "colours, L {l}, w {w}");
                for (a, b) in i0.iter().zip(&i1) {
                    for c in 0..3 {
                        assert_eq!(a[c].to_bits(), b[c].to_bits(), "intensities, L {l}, w {w}");
                    }
                }
                assert!(
                    c1.iter().all(|&p| p != 0),
                    "every pixel drawn, L {l}, w {w}"
                );
            }
        }
        assert!(cut > 100, "{cut} cut placements");
    }
}
