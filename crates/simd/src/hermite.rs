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
//! 2. **Coefficients** of every segment of the group in one pass, 8
//!    endpoints per vector across its spans (the group's endpoints are
//!    contiguous, each with the reciprocal length of the segment from it):
//!    `c2 = (3δ − 2m_a − m_b)/h`, `c3 = (m_a + m_b − 2δ)/h²`, per channel,
//!    transposed into one 16-float record an endpoint with its level `c0`
//!    and slope `c1`. A span's last endpoint's record is junk but for its
//!    level (its "segment" runs into the next span).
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
use crate::hybrid::endpoint_pixels;
use crate::lanes::{F8, Lanes, RsqrtMode, clamp0, f8, pixel_index, transpose8};
use crate::light::Light;
use crate::pixels::{Chunks, Color, Kernel, Sink, depth, finish_last, for_chunks, normals};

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

/// Per-band buffers (grown on demand, never shrunk), SoA by channel, one
/// entry an endpoint of the group's spans in order.
#[derive(Debug, Default)]
pub struct HermiteScratch {
    /// Endpoint normals and their spans' `dn`.
    normals: [Vec<f32>; 6],
    /// Endpoint levels and slopes (R, G, B each): the cubics' `c0` and
    /// `c1` of the segment from each endpoint.
    lit: [Vec<f32>; 6],
    /// `1/len` of the segment from each endpoint (finite junk after a
    /// span's last one).
    inv: Vec<f32>,
    /// Endpoint pixels of the spans placed as a list, as `f32`
    /// ([`Segments::write_soa`]).
    at: Vec<f32>,
    /// One record an endpoint: the cubic of the segment from it,
    /// `[c0 (R, G, B), c1, c2, c3, 0, 0, 0, 0]` (`c0` its level, `c1` its
    /// slope), computed for the whole group in one pass, so that the fill
    /// reads a segment's 12 coefficients with one lookup. At a span's last
    /// endpoint only `c0` is meant (the rest is finite junk: its
    /// "segment" runs into the next span).
    coef: Vec<[f32; 16]>,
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
        for v in all.chain([&mut self.inv, &mut self.at]) {
            v.resize(n + PAD, 0.0);
        }
        self.coef.resize(n + PAD, [0.0; 16]);
        self.ends.resize(n + PAD, 0);
        self.room = n;
    }
}

/// Stores the endpoint normals of `span` (and its `dn`) from `o` on, and
/// the reciprocal lengths of its segments. A uniform placement's pixels
/// and lengths are computed in lanes ([`endpoint_pixels`]: the same
/// values as [`Segments::endpoint`] and [`Segments::inv_len`]); a listed
/// one's are written from its list by [`Segments::write_soa`].
#[inline(always)]
fn collect(span: &Span, seg: &Segments, sc: &mut HermiteScratch, o: usize) {
    let ne = seg.endpoints();
    if ne == 0 {
        return;
    }
    let dn = span.dn.to_array();
    let segs = ne - 1;
    let m = ne + 8;
    let uniform = seg.is_uniform();
    if !uniform {
        // A listed placement's pixels and lengths, from its list.
        seg.write_soa(&mut sc.at[o..o + m], &mut sc.inv[o..o + m]);
    }
    let at = &sc.at[o..o + m];
    let inv = &mut sc.inv[o..o + m];
    // Cut once, without closures (an `each_mut().map` was left as a call).
    let [n0, n1, n2, d0, d1, d2] = &mut sc.normals;
    let r = o..o + m;
    let out = [
        &mut n0[r.clone()],
        &mut n1[r.clone()],
        &mut n2[r.clone()],
        &mut d0[r.clone()],
        &mut d1[r.clone()],
        &mut d2[r],
    ];
    let inv_l = seg.inv_step();
    let inv_last = if segs > 0 { seg.inv_len(segs - 1) } else { 0.0 };
    let last = F8::splat(segs.saturating_sub(1) as u32 as f32);
    let mut k = 0;
    while k < ne {
        // Lanes past the span's last endpoint hold finite junk (a pixel of
        // an earlier span's list, or 0: a normal on this span's line).
        let p = if uniform {
            let r = pixel_index(k)
                .eq(last)
                .select(F8::splat(inv_last), F8::splat(inv_l));
            r.store(&mut inv[k..k + 8]);
            endpoint_pixels::<F8>(seg, k)
        } else {
            F8::load(&at[k..k + 8])
        };
        let n = normals(span, p);
        for c in 0..3 {
            n[c].store(&mut out[c][k..k + 8]);
            F8::splat(dn[c]).store(&mut out[3 + c][k..k + 8]);
        }
        k += 8;
    }
}

/// Lights `total` collected endpoints: levels and slopes.
#[inline(always)]
fn light_all<R: RsqrtMode>(light: &Light, sc: &mut HermiteScratch, total: usize) {
    let m = total + 8;
    let src: [&[f32]; 6] = std::array::from_fn(|c| &sc.normals[c][..m]);
    let [l0, l1, l2, s0, s1, s2] = &mut sc.lit;
    let out = [
        &mut l0[..m],
        &mut l1[..m],
        &mut l2[..m],
        &mut s0[..m],
        &mut s1[..m],
        &mut s2[..m],
    ];
    let mut k = 0;
    while k < total {
        let n: [F8; 3] = std::array::from_fn(|c| F8::load(&src[c][k..k + 8]));
        let dn: [F8; 3] = std::array::from_fn(|c| F8::load(&src[3 + c][k..k + 8]));
        let (lv, sl) = light.levels_and_slopes::<F8, R>(n, dn);
        for c in 0..3 {
            lv[c].store(&mut out[c][k..k + 8]);
            sl[c].store(&mut out[3 + c][k..k + 8]);
        }
        k += 8;
    }
}

/// The cubics of the segments from the `total` endpoints of a group, 8 at
/// a time across its spans: `c2 = (3δ − 2m_a − m_b)/h`,
/// `c3 = (m_a + m_b − 2δ)/h²` per channel, with `δ = (I_b − I_a)/h`,
/// transposed into one record an endpoint ([`HermiteScratch::coef`]).
#[inline(always)]
fn coefficients(sc: &mut HermiteScratch, total: usize) {
    let m = total + 9;
    let lit: [&[f32]; 6] = std::array::from_fn(|c| &sc.lit[c][..m]);
    let inv = &sc.inv[..m];
    let recs = &mut sc.coef[..m];
    let (zero, two, three) = (F8::splat(0.0), F8::splat(2.0), F8::splat(3.0));
    let mut k = 0;
    while k < total {
        let inv = F8::load(&inv[k..k + 8]);
        let mut cf = [[zero; 3]; 4];
        for c in 0..3 {
            let at = |v: &[f32], d: usize| F8::load(&v[k + d..k + d + 8]);
            let (ia, ib) = (at(lit[c], 0), at(lit[c], 1));
            let (ma, mb) = (at(lit[3 + c], 0), at(lit[3 + c], 1));
            let delta = (ib - ia) * inv;
            cf[0][c] = ia;
            cf[1][c] = ma;
            cf[2][c] = (delta * three - ma * two - mb) * inv;
            cf[3][c] = (ma + mb - delta * two) * (inv * inv);
        }
        let [a, b, c, d] = cf;
        let lo = transpose8([a[0], a[1], a[2], b[0], b[1], b[2], c[0], c[1]]);
        let hi = transpose8([c[2], d[0], d[1], d[2], zero, zero, zero, zero]);
        for (r, (lo, hi)) in recs[k..k + 8].iter_mut().zip(lo.into_iter().zip(hi)) {
            let (r0, r1) = r.split_at_mut(8);
            lo.store(r0);
            hi.store(r1);
        }
        k += 8;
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
    /// The span's records from its first endpoint on
    /// ([`HermiteScratch::coef`]): coefficient `q` of channel `c` of
    /// segment `k` is `coef[k][3·q + c]`.
    coef: &'a [[f32; 16]],
}

impl<'a> Fill<'a> {
    /// The fill of `span` placed as `seg`, whose endpoints start at `o`.
    #[inline(always)]
    fn new(
        span: &'a Span,
        seg: Segments<'a>,
        walk: bool,
        sc: &'a HermiteScratch,
        o: usize,
    ) -> Self {
        Fill {
            span,
            seg,
            walk,
            coef: &sc.coef[o..],
        }
    }

    /// The 12 coefficients of segment `k`, broadcast: `[channel][q]`.
    #[inline(always)]
    fn broadcast(r: &[f32; 16]) -> [[F8; 4]; 3] {
        // Plain loops, not `array::from_fn`: nested `from_fn` closures
        // were left as calls.
        let mut cf = [[F8::splat(0.0); 4]; 3];
        for (ch, row) in cf.iter_mut().enumerate() {
            for (q, v) in row.iter_mut().enumerate() {
                *v = F8::splat(r[3 * q + ch]);
            }
        }
        cf
    }

    #[inline(always)]
    fn horner(c: [F8; 4], t: F8) -> F8 {
        clamp0(c[3].fma(t, c[2]).fma(t, c[1]).fma(t, c[0]), 255.0)
    }

    /// The span's last pixel's levels: its endpoint's own.
    #[inline(always)]
    fn end(&self) -> [f32; 3] {
        let r = &self.coef[self.seg.count()];
        [r[0], r[1], r[2]]
    }
}

impl Chunks for Fill<'_> {
    #[inline(always)]
    fn chunk(&mut self, i0: usize) -> (F8, Color) {
        let w = self.seg.width();
        let end = self.end();
        let at_last = <F8 as Lanes>::iota().eq(F8::splat((w - 1 - i0) as u32 as f32));
        let lv = if self.walk {
            // The chunk lies in one segment (the one of its first pixel,
            // or the last segment for the chunk that ends on the span's
            // last pixel), whose coefficients are broadcast; the span's
            // last pixel takes its endpoint's own value.
            let (k, t0) = self.seg.locate(i0.min(w.saturating_sub(2)));
            let t = pixel_index(t0 + i0 - i0.min(w.saturating_sub(2)));
            let cf = Fill::broadcast(&self.coef[k]);
            std::array::from_fn(|c| at_last.select(F8::splat(end[c]), Fill::horner(cf[c], t)))
        } else {
            // Each lane's segment by counting; the lanes from the span's
            // last pixel on take the last endpoint as a constant cubic.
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
                let cf = std::array::from_fn(|q| {
                    f8(kk.map(|k| match q > 0 && k == last {
                        true => 0.0,
                        false => self.coef[k][3 * q + c],
                    }))
                });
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
        // Cut once: the records of segments `0 .. segs`.
        let mut c = 0;
        for (k, r) in self.coef[..segs].iter().enumerate() {
            // Chunks of this segment; the last segment may be shorter,
            // and its walk ends at chunk `plain`.
            let per = if UNIFORM {
                step
            } else {
                (self.seg.endpoint(k + 1) - self.seg.endpoint(k)).div_ceil(8)
            };
            let cf = Fill::broadcast(r);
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
        self.end().map(F8::splat)
    }

    /// The chunk holding the span's last pixel: that pixel takes its
    /// endpoint's own value; then the store, full or tail.
    #[inline(always)]
    fn finish<S: Sink>(&self, px: &mut S, w: usize, i0: usize, lv: [F8; 3]) {
        finish_last(px, self.span, w, i0, lv, self.end())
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
        let walk = self.l.is_multiple_of(8);
        // Out of the scratch while the group is collected into it.
        let mut place = std::mem::take(&mut sc.place);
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
                        let seg = self.splits.place(s, s.len(), self.l, &mut place);
                        (seg.endpoints(), !seg.is_uniform())
                    }
                };
                if !sc.offsets.is_empty() && total + ne > BUDGET {
                    break;
                }
                sc.reserve(total + ne);
                if listed {
                    sc.ends[total..total + ne].copy_from_slice(&place);
                    let seg = Segments::listed(&place).unwrap_or(uniform);
                    collect(s, &seg, sc, total);
                } else {
                    collect(s, &uniform, sc, total);
                }
                sc.offsets.push((total, if listed { ne } else { 0 }));
                total += ne;
            }
            light_all::<R>(&self.light, sc, total);
            coefficients(sc, total);
            let taken = sc.offsets.len();
            for (j, s) in rest[..taken].iter().enumerate() {
                let (o, listed) = sc.offsets[j];
                if s.is_empty() {
                    continue;
                }
                let seg = match listed {
                    0 => Segments::new(s.len(), self.l),
                    ne => Segments::listed(&sc.ends[o..o + ne])
                        .unwrap_or(Segments::new(s.len(), self.l)),
                };
                let fill = Fill::new(s, seg, walk, sc, o);
                crate::pixels::with_sink(band.span_target(s), &fill);
            }
            rest = &rest[taken..];
        }
        sc.place = place;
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
        let place = std::mem::take(&mut sc.place);
        let seg = if listed {
            Segments::listed(&place).unwrap_or(uniform)
        } else {
            uniform
        };
        collect(span, &seg, sc, 0);
        light_all::<R>(&self.light, sc, ne);
        coefficients(sc, ne);
        let fill = Fill::new(span, seg, self.l.is_multiple_of(8), sc, 0);
        crate::pixels::with_sink(target, &fill);
        sc.place = place;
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
        collect(span, &seg, &mut sc, 0);
        light_all::<crate::lanes::Newton>(&hermite.light, &mut sc, seg.endpoints());
        coefficients(&mut sc, seg.endpoints());
        let fill = Fill::new(span, seg, true, &sc, 0);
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
