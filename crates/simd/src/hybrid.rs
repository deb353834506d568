//! `hybrid(L)`: the paper's method on lanes. Phong at the ends of digital
//! segments of `L` pixels, linear interpolation between, with the segment
//! layout of `segshade_reference::hybrid`:
//!
//! - the segments lie where [`Segments`] places them: from the span's first
//!   pixel in steps of `L`, the last one ending at the span's last pixel
//!   `w − 1`, possibly shorter; neighbouring segments share their endpoint,
//!   so a span of `w` pixels has [`Segments::endpoints`] endpoints, each lit
//!   once; the lanes below read `L`, the endpoints' pixels and the
//!   reciprocal lengths from it;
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
//! 2. **Fill** 8 pixels per vector, then one masked tail. With `L` a
//!    multiple of 8 a chunk lies in one segment: its level and slope
//!    `(I_{k+1} − I_k)·(1/len_k)` are computed from neighbouring endpoint
//!    levels and broadcast. Otherwise segment records `[I, slope]` are first
//!    computed for 8 segments per vector and transposed; a chunk then takes
//!    its lanes' records by a transpose (`L` = 1, 2, 4: `8/L` whole segments
//!    per chunk) or by counting lanes (any other `L`).
//!
//! Measured (docs/method.md §4): the per-span work (targets, the last
//! chunk and tail, batch set-up) and the memory traffic of the depth and
//! colour buffers, not the lighting, dominate a frame; collecting a
//! triangle's endpoints keeps batches full.

use segshade_raster::{Band, Segments, Span, SpanShader, SpanTarget};
use segshade_scene::Lighting;

use crate::lanes::{
    Estimate, F4, F8, F16, Lanes, Newton, RsqrtMode, Sqrt, f8, lerp, pixel_index, transpose8,
};
use crate::light::Light;
use crate::pixels::{Color, Kernel, Sink, depth, finish_last, normals, screens, with_sink};
use crate::{Batch, Rsqrt, SimdOptions, Strategy};

/// The hybrid method with segments of `segment` pixels, on lanes.
#[derive(Clone, Copy, Debug)]
pub struct Hybrid {
    lighting: Lighting,
    /// The segment length `L ≥ 1`.
    l: usize,
    options: SimdOptions,
    /// The lanes' view of `lighting`, derived from it.
    light: Light,
}

/// Most endpoints collected before lighting, with [`Strategy::Triangle`]: a
/// group's normals, levels and segment records (56 KiB) stay in L1/L2. A span
/// with more endpoints is a group of its own.
pub const BUDGET: usize = 1024;

/// Slack after the last endpoint of every array: whole-vector stores of a
/// batch of up to 16 lanes, and reads of 8 segments past the last one.
const PAD: usize = 32;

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
            l: segment.max(1),
            options,
            light: Light::new(&lighting),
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

    /// Batch width, batching strategy and reciprocal square root.
    pub fn options(&self) -> SimdOptions {
        self.options
    }
}

/// Per-band buffers of the endpoint phases (grown on demand, never shrunk).
#[derive(Debug, Default)]
pub struct HybridScratch {
    pub(crate) normals: [Vec<f32>; 3],
    /// The endpoints' screen points (`x`, `y`, depth), for a local lighting.
    pub(crate) screens: [Vec<f32>; 3],
    pub(crate) levels: [Vec<f32>; 3],
    pub(crate) records: Vec<[f32; 8]>,
    pub(crate) offsets: Vec<(usize, usize)>,
    /// A listed placement's endpoints (`u32`, as [`Segments::listed`]
    /// reads them), their pixels as `f32` and the segments' reciprocal
    /// lengths ([`Segments::write_soa`]), for the lanes to load.
    pub(crate) ends: Vec<u32>,
    pub(crate) pixels: Vec<f32>,
    pub(crate) inv: Vec<f32>,
    /// Per-group floors of an adaptive placement
    /// ([`segshade_reference::adaptive::Placer::admissible_over`]).
    pub(crate) floors: Vec<f64>,
    /// Endpoints every array has room for (beyond it, [`PAD`] more).
    room: usize,
    /// Per span of an adaptive triangle: its uniform step (1: shaded as
    /// Phong, [`crate::phong::shade_pixels`]), or 0 for a listed placement.
    pub(crate) steps: Vec<u32>,
}

impl HybridScratch {
    /// Room for `n` endpoints and the padding in every array.
    #[inline(always)]
    pub(crate) fn reserve(&mut self, n: usize) {
        // `>=`: an empty scratch (room 0) grows even for no endpoints.
        if n >= self.room {
            self.grow(n);
        }
    }

    #[cold]
    fn grow(&mut self, n: usize) {
        let n = n.max(2 * self.room).max(BUDGET);
        let soa = [&mut self.pixels, &mut self.inv];
        let arrays = self.normals.iter_mut().chain(&mut self.screens);
        for v in arrays.chain(&mut self.levels).chain(soa) {
            v.resize(n + PAD, 0.0);
        }
        self.records.resize(n + PAD, [0.0; 8]);
        self.room = n;
    }
}

/// The pixels of endpoints `k0 .. k0 + N` of `seg` as lanes:
/// [`Segments::endpoint`] `= min(k·L, w − 1)` lane by lane (tested equal).
/// `k·L` is an integer below 2^24 wherever it is not clamped, so it is
/// exact in `f32` and equals the endpoint's `as f32`.
#[inline(always)]
pub(crate) fn endpoint_pixels<V: Lanes>(seg: &Segments, k0: usize) -> V {
    let last = V::splat(seg.width().saturating_sub(1) as u32 as f32);
    ((V::splat(k0 as u32 as f32) + V::iota()) * V::splat(seg.step() as u32 as f32)).min(last)
}

/// The (unnormalised) normals of endpoints `k0 .. k0 + N`:
/// [`Span::normal_at`] of their pixels, `n + dn·p` unfused, lane by lane
/// (what [`light_endpoints`] and [`collect_endpoints`] compute; tested).
#[cfg(test)]
fn endpoint_normals<V: Lanes>(span: &Span, seg: &Segments, k0: usize) -> [V; 3] {
    normals(span, endpoint_pixels::<V>(seg, k0))
}

/// Phase 1 per span: lights the `ne` endpoints into `levels[..][o..]`.
#[inline(always)]
fn light_span<V: Lanes, R: RsqrtMode>(
    light: &Light,
    span: &Span,
    seg: &Segments,
    levels: &mut [Vec<f32>; 3],
    o: usize,
) {
    light_endpoints::<V, R>(
        light,
        span,
        seg.endpoints(),
        |k| endpoint_pixels(seg, k),
        levels,
        o,
    );
}

/// Phase 1 per span for any placement: lights the `ne` endpoints whose
/// pixels `pixels(k)` gives for lanes `k .. k + N` into `levels[..][o..]`.
#[inline(always)]
pub(crate) fn light_endpoints<V: Lanes, R: RsqrtMode>(
    light: &Light,
    span: &Span,
    ne: usize,
    pixels: impl Fn(usize) -> V,
    levels: &mut [Vec<f32>; 3],
    o: usize,
) {
    let [lr, lg, lb] = levels;
    let m = ne + V::N;
    let mut out = [&mut lr[o..o + m], &mut lg[o..o + m], &mut lb[o..o + m]];
    let mut k = 0;
    // Decided once per span: the default lighting's loop is the one it
    // had before local lightings existed.
    if light.is_local() {
        while k < ne {
            let p = pixels(k);
            let lv = light.levels_at::<V, R>(normals(span, p), screens(span, p));
            for (dst, v) in out.iter_mut().zip(lv) {
                v.store(&mut dst[k..k + V::N]);
            }
            k += V::N;
        }
        return;
    }
    while k < ne {
        let [nx, ny, nz] = normals(span, pixels(k));
        let lv = light.levels::<V, R>(nx, ny, nz);
        for (dst, v) in out.iter_mut().zip(lv) {
            v.store(&mut dst[k..k + V::N]);
        }
        k += V::N;
    }
}

/// Phase 1 of the triangle strategy: the span's endpoint normals into
/// `normals[..][o..]` (whole vectors; the next span overwrites the spill).
#[inline(always)]
fn collect_normals<V: Lanes>(
    span: &Span,
    seg: &Segments,
    sc: &mut HybridScratch,
    local: bool,
    o: usize,
) {
    let screens = local.then_some(&mut sc.screens);
    collect_endpoints::<V>(
        span,
        seg.endpoints(),
        |k| endpoint_pixels(seg, k),
        &mut sc.normals,
        screens,
        o,
    );
}

/// [`collect_normals`] for any placement: the normals at the pixels that
/// `pixels(k)` gives for lanes `k .. k + N`, and their screen points into
/// `screens_out` when given (a local lighting's).
#[inline(always)]
pub(crate) fn collect_endpoints<V: Lanes>(
    span: &Span,
    ne: usize,
    pixels: impl Fn(usize) -> V,
    normals_out: &mut [Vec<f32>; 3],
    screens_out: Option<&mut [Vec<f32>; 3]>,
    o: usize,
) {
    if ne == 0 {
        return;
    }
    if let Some(screens_out) = screens_out {
        return collect_at::<V>(span, ne, pixels, normals_out, screens_out, o);
    }
    let [nx, ny, nz] = normals_out;
    let m = ne + V::N;
    let mut out = [&mut nx[o..o + m], &mut ny[o..o + m], &mut nz[o..o + m]];
    let mut k = 0;
    while k < ne {
        let n = normals(span, pixels(k));
        for (dst, v) in out.iter_mut().zip(n) {
            v.store(&mut dst[k..k + V::N]);
        }
        k += V::N;
    }
}

/// [`collect_endpoints`] with the screen points: out of line, so that the
/// default lighting's loop stays as it was.
#[inline(never)]
fn collect_at<V: Lanes>(
    span: &Span,
    ne: usize,
    pixels: impl Fn(usize) -> V,
    normals_out: &mut [Vec<f32>; 3],
    [sx, sy, sz]: &mut [Vec<f32>; 3],
    o: usize,
) {
    let [nx, ny, nz] = normals_out;
    let m = ne + V::N;
    let mut out = [&mut nx[o..o + m], &mut ny[o..o + m], &mut nz[o..o + m]];
    let mut sout = [&mut sx[o..o + m], &mut sy[o..o + m], &mut sz[o..o + m]];
    let mut k = 0;
    while k < ne {
        let p = pixels(k);
        for (dst, v) in out.iter_mut().zip(normals(span, p)) {
            v.store(&mut dst[k..k + V::N]);
        }
        for (dst, v) in sout.iter_mut().zip(screens(span, p)) {
            v.store(&mut dst[k..k + V::N]);
        }
        k += V::N;
    }
}

/// Phase 1 of the triangle strategy: lights `total` collected normals.
#[inline(always)]
pub(crate) fn light_all<V: Lanes, R: RsqrtMode>(
    light: &Light,
    normals: &[Vec<f32>; 3],
    screens: &[Vec<f32>; 3],
    levels: &mut [Vec<f32>; 3],
    total: usize,
) {
    if light.is_local() {
        return light_all_at::<V, R>(light, normals, screens, levels, total);
    }
    let m = total + V::N;
    let src: [&[f32]; 3] = std::array::from_fn(|c| &normals[c][..m]);
    let [lr, lg, lb] = levels;
    let mut out = [&mut lr[..m], &mut lg[..m], &mut lb[..m]];
    let mut k = 0;
    while k < total {
        let n: [V; 3] = std::array::from_fn(|c| V::load(&src[c][k..k + V::N]));
        let lv = light.levels::<V, R>(n[0], n[1], n[2]);
        for (dst, v) in out.iter_mut().zip(lv) {
            v.store(&mut dst[k..k + V::N]);
        }
        k += V::N;
    }
}

/// [`light_all`] under a local lighting: the collected screen points too.
/// Out of line, so that the default lighting's loop stays as it was.
#[inline(never)]
fn light_all_at<V: Lanes, R: RsqrtMode>(
    light: &Light,
    normals: &[Vec<f32>; 3],
    screens: &[Vec<f32>; 3],
    levels: &mut [Vec<f32>; 3],
    total: usize,
) {
    let m = total + V::N;
    let src: [&[f32]; 3] = std::array::from_fn(|c| &normals[c][..m]);
    let sp: [&[f32]; 3] = std::array::from_fn(|c| &screens[c][..m]);
    let [lr, lg, lb] = levels;
    let mut out = [&mut lr[..m], &mut lg[..m], &mut lb[..m]];
    let mut k = 0;
    while k < total {
        let n: [V; 3] = std::array::from_fn(|c| V::load(&src[c][k..k + V::N]));
        let s: [V; 3] = std::array::from_fn(|c| V::load(&sp[c][k..k + V::N]));
        let lv = light.levels_at::<V, R>(n, s);
        for (dst, v) in out.iter_mut().zip(lv) {
            v.store(&mut dst[k..k + V::N]);
        }
        k += V::N;
    }
}

/// Phase 2: one record per segment, `[I_r, I_g, I_b, s_r, s_g, s_b, 0, 0]`
/// with the slope `s = (I_{k+1} − I_k)·(1/len_k)`, for 8 segments per vector
/// (then transposed into records), with the reciprocal lengths of
/// [`Segments`]: `1/L` for every segment but the last, which ends at
/// `w − 1`. Records past the last segment get finite junk.
#[inline(always)]
fn records(levels: &[Vec<f32>; 3], records: &mut [[f32; 8]], o: usize, seg: &Segments) {
    let segs = seg.count();
    if segs == 0 {
        return;
    }
    let inv_l = F8::splat(seg.inv_step());
    let inv_last = F8::splat(seg.inv_len(segs - 1));
    let last = F8::splat((segs - 1) as u32 as f32);
    let inv = |k| pixel_index(k).eq(last).select(inv_last, inv_l);
    records_with(levels, records, o, segs, inv);
}

/// [`records`] for any placement: `inv(k)` gives the reciprocal lengths of
/// segments `k .. k + 8`.
#[inline(always)]
pub(crate) fn records_with(
    levels: &[Vec<f32>; 3],
    records: &mut [[f32; 8]],
    o: usize,
    segs: usize,
    inv: impl Fn(usize) -> F8,
) {
    let zero = F8::splat(0.0);
    // Cut once, so that the loop's indexing needs no checks.
    let n = segs + 9;
    let lv: [&[f32]; 3] = std::array::from_fn(|c| &levels[c][o..o + n]);
    let records = &mut records[o..o + n];
    let mut k = 0;
    while k < segs {
        let inv = inv(k);
        let a: [F8; 3] = std::array::from_fn(|c| F8::load(&lv[c][k..k + 8]));
        let b: [F8; 3] = std::array::from_fn(|c| F8::load(&lv[c][k + 1..k + 9]));
        let s: [F8; 3] = std::array::from_fn(|c| (b[c] - a[c]) * inv);
        let rows = transpose8([a[0], a[1], a[2], s[0], s[1], s[2], zero, zero]);
        for (r, v) in records[k..k + 8].iter_mut().zip(rows) {
            v.store(r);
        }
        k += 8;
    }
}

/// Phase 3: the depth-tested fill of one span from its endpoint levels
/// (`L` a multiple of 8) or its segment records (any other `L`), each slice
/// starting at the span's first endpoint and padded past its last.
pub(crate) struct Fill<'a> {
    span: &'a Span,
    w: usize,
    seg: Segments<'a>,
    /// Endpoints of the span.
    ne: usize,
    /// Endpoint levels from the span's first endpoint on (at least `ne`).
    levels: [&'a [f32]; 3],
    /// `1/L` and `1/len` of the last segment (uniform placements).
    inv: [f32; 2],
    /// Segment records (only for `L` not a multiple of 8).
    records: &'a [[f32; 8]],
    last: [f32; 3],
}

impl Fill<'_> {
    /// Depth-tests and stores the full chunk from `i0`.
    #[inline(always)]
    fn emit<S: Sink>(&self, px: &mut S, i0: usize, lv: [F8; 3]) {
        px.put(i0, depth(self.span, i0), Color::Levels(lv));
    }

    /// Levels of the chunk from `i0` whose lanes lie in the segments of
    /// `rows` (lane `j` in `rows[j]`), at offsets `t` into them.
    #[inline(always)]
    fn spread(rows: [F8; 8], t: F8) -> [F8; 3] {
        let v = transpose8(rows);
        std::array::from_fn(|c| lerp(v[c], v[c + 3], t))
    }

    /// The levels of chunk `i0` (a multiple of 8) from the segment records
    /// (`L` not a multiple of 8), with checked indexing: for the chunk that
    /// ends the span.
    #[inline(always)]
    fn chunk_at(&self, i0: usize) -> [F8; 3] {
        let l = self.seg.step();
        let (mut k, mut t) = self.seg.locate(i0);
        let mut tt = [0f32; 8];
        let rows = std::array::from_fn(|j| {
            let r = F8::new(self.records[k]);
            tt[j] = t as u32 as f32;
            t += 1;
            if t == l {
                (k, t) = (k + 1, 0);
            }
            r
        });
        Fill::spread(rows, f8(tt))
    }

    /// `L` a multiple of 8: every chunk lies in one segment, whose level and
    /// slope are broadcast.
    #[inline(always)]
    fn wide<S: Sink>(&self, px: &mut S, plain: usize) -> [F8; 3] {
        let per = self.seg.step() / 8;
        let segs = self.ne.saturating_sub(1);
        // Cut once: every load below is within `segs + 9` endpoints (the
        // arrays are padded), so the loop needs no further checks.
        let lv: [&[f32]; 3] = self.levels.map(|v| &v[..segs + 9]);
        let last_seg = F8::splat(segs.saturating_sub(1) as u32 as f32);
        let (inv_l, inv_last) = (F8::splat(self.inv[0]), F8::splat(self.inv[1]));
        let mut c = 0;
        let mut k0 = 0;
        while k0 < segs {
            // Levels and slopes of 8 segments at once, kept in arrays that
            // the chunks below broadcast from (one load each).
            let inv = pixel_index(k0).eq(last_seg).select(inv_last, inv_l);
            let (mut a, mut s) = ([[0f32; 8]; 3], [[0f32; 8]; 3]);
            for ch in 0..3 {
                let x = F8::load(&lv[ch][k0..k0 + 8]);
                let y = F8::load(&lv[ch][k0 + 1..k0 + 9]);
                x.store(&mut a[ch]);
                ((y - x) * inv).store(&mut s[ch]);
            }
            for j in 0..(segs - k0).min(8) {
                let av = [a[0][j], a[1][j], a[2][j]].map(F8::splat);
                let sv = [s[0][j], s[1][j], s[2][j]].map(F8::splat);
                let mut t = <F8 as Lanes>::iota();
                for _ in 0..per {
                    let out = std::array::from_fn(|ch| lerp(av[ch], sv[ch], t));
                    if c == plain {
                        // The last chunk: returned for the caller's blend and tail.
                        return out;
                    }
                    self.emit(px, 8 * c, out);
                    t += F8::splat(8.0);
                    c += 1;
                }
            }
            k0 += 8;
        }
        // The last chunk holds only the last endpoint.
        self.last.map(F8::splat)
    }

    /// `L` divides 8: a chunk holds `8/L` whole segments, spread over the
    /// lanes by a transpose of their records.
    #[inline(always)]
    fn small<S: Sink, const L: usize>(&self, px: &mut S, plain: usize) {
        let t = f8(std::array::from_fn(|j| (j % L) as f32));
        let recs = self.records[..plain * (8 / L)].chunks_exact(8 / L);
        for (c, r) in recs.enumerate() {
            let rows = std::array::from_fn(|j| F8::new(r[j / L]));
            self.emit(px, 8 * c, Fill::spread(rows, t));
        }
    }

    /// Any other `L`: each lane's segment found by counting.
    #[inline(always)]
    fn any<S: Sink>(&self, px: &mut S, plain: usize) {
        for c in 0..plain {
            self.emit(px, 8 * c, self.chunk_at(8 * c));
        }
    }

    /// A listed placement: each lane's segment found by walking the
    /// endpoints along the chunks (segments of any length); returns the
    /// levels of the last chunk, for the caller's blend and tail. A chunk
    /// inside one segment (or in the last one) broadcasts that segment's
    /// record instead: the same `I + s·t` in every lane, so the same bits.
    #[inline(always)]
    fn listed<S: Sink>(&self, px: &mut S, plain: usize) -> [F8; 3] {
        let last_seg = self.seg.count().saturating_sub(1);
        let (mut k, mut a, mut b) = (0, 0, self.seg.endpoint(1));
        let mut c = 0;
        loop {
            let i0 = 8 * c;
            while i0 >= b && k < last_seg {
                (k, a) = (k + 1, b);
                b = self.seg.endpoint(k + 1);
            }
            let lv = if i0 + 8 <= b || k == last_seg {
                let r = &self.records[k];
                let t = <F8 as Lanes>::iota() + F8::splat((i0 - a) as u32 as f32);
                std::array::from_fn(|ch| lerp(F8::splat(r[ch]), F8::splat(r[ch + 3]), t))
            } else {
                let mut tt = [0f32; 8];
                let rows = std::array::from_fn(|j| {
                    let i = i0 + j;
                    // Lanes past the span's last pixel stay in the last segment.
                    while i >= b && k < last_seg {
                        (k, a) = (k + 1, b);
                        b = self.seg.endpoint(k + 1);
                    }
                    tt[j] = (i - a) as u32 as f32;
                    F8::new(self.records[k])
                });
                Fill::spread(rows, f8(tt))
            };
            if c == plain {
                return lv;
            }
            self.emit(px, 8 * c, lv);
            c += 1;
        }
    }
}

impl Kernel for Fill<'_> {
    #[inline(always)]
    fn run<S: Sink>(&self, px: &mut S) {
        let w = self.w.min(px.len());
        if w == 0 {
            return;
        }
        // The chunks before the one holding the span's last pixel are full
        // and plain; that last one is full or the tail, and its last pixel
        // takes the endpoint's own level, as in the reference.
        let plain = (w - 1) / 8;
        let i0 = 8 * plain;
        if !self.seg.is_uniform() {
            let lv = self.listed(px, plain);
            return self.finish(px, w, i0, lv);
        }
        if self.seg.step().is_multiple_of(8) {
            let lv = self.wide(px, plain);
            return self.finish(px, w, i0, lv);
        }
        match self.seg.step() {
            1 => self.small::<S, 1>(px, plain),
            2 => self.small::<S, 2>(px, plain),
            4 => self.small::<S, 4>(px, plain),
            _ => self.any(px, plain),
        }
        let lv = self.chunk_at(i0);
        self.finish(px, w, i0, lv)
    }
}

impl Fill<'_> {
    /// The chunk holding the span's last pixel: that pixel takes its
    /// endpoint's own level, as in the reference; then the store, full or tail.
    #[inline(always)]
    fn finish<S: Sink>(&self, px: &mut S, w: usize, i0: usize, lv: [F8; 3]) {
        finish_last(px, self.span, w, i0, lv, self.last)
    }
}

/// Phase 2 and the fill's view for a listed placement whose endpoints are
/// `sc.ends[e..e + ne]` (lit into the level arrays from `o`, their
/// reciprocal lengths in `sc.inv` from `o`).
#[inline(always)]
pub(crate) fn prepare_listed<'a>(
    span: &'a Span,
    sc: &'a mut HybridScratch,
    e: usize,
    ne: usize,
    o: usize,
) -> Option<Fill<'a>> {
    let segs = ne.saturating_sub(1);
    if segs > 0 {
        let inv = &sc.inv[o..o + segs + 8];
        records_with(&sc.levels, &mut sc.records, o, segs, |k| {
            F8::load(&inv[k..k + 8])
        });
    }
    let sc = &*sc;
    let seg = Segments::listed(&sc.ends[e..e + ne])?;
    if ne == 0 {
        return None;
    }
    Some(Fill {
        span,
        w: seg.width(),
        seg,
        ne,
        levels: std::array::from_fn(|c| &sc.levels[c][o..]),
        inv: [0.0; 2],
        records: &sc.records[o..],
        last: std::array::from_fn(|c| sc.levels[c][o + ne - 1]),
    })
}

impl Hybrid {
    /// The span strategy: light, slopes, fill, for the first `w > 0` pixels
    /// of one span.
    fn span<V: Lanes, R: RsqrtMode>(
        &self,
        span: &Span,
        target: SpanTarget<'_>,
        w: usize,
        sc: &mut HybridScratch,
    ) {
        let seg = Segments::new(w, self.l);
        sc.reserve(seg.endpoints());
        light_span::<V, R>(&self.light, span, &seg, &mut sc.levels, 0);
        let fill = prepare_uniform(span, seg, sc, 0);
        with_sink(target, &fill);
    }
}

/// Phase 2 (records, when the fill needs them) and the fill's view of
/// one span's uniform endpoints, stored from `o` on.
#[inline(always)]
pub(crate) fn prepare_uniform<'a>(
    span: &'a Span,
    seg: Segments<'a>,
    sc: &'a mut HybridScratch,
    o: usize,
) -> Fill<'a> {
    if !seg.step().is_multiple_of(8) {
        records(&sc.levels, &mut sc.records, o, &seg);
    }
    let (ne, segs) = (seg.endpoints(), seg.count());
    let inv_last = match segs {
        0 => 0.0,
        _ => seg.inv_len(segs - 1),
    };
    let sc = &*sc;
    Fill {
        span,
        w: seg.width(),
        seg,
        ne,
        levels: std::array::from_fn(|c| &sc.levels[c][o..]),
        inv: [seg.inv_step(), inv_last],
        records: &sc.records[o..],
        last: std::array::from_fn(|c| sc.levels[c][o + ne - 1]),
    }
}

impl Hybrid {
    /// The triangle strategy: collect the endpoint normals of up to
    /// [`BUDGET`] endpoints' worth of spans, light them all, then fill each span.
    fn triangle<V: Lanes, R: RsqrtMode>(
        &self,
        spans: &[Span],
        band: &mut Band<'_>,
        sc: &mut HybridScratch,
    ) {
        let l = self.l;
        let local = self.light.is_local();
        in_groups::<V, R, _>(
            &self.light,
            spans,
            band,
            sc,
            |_, s, _, _| {
                let seg = Segments::new(s.len(), l);
                (seg.endpoints(), seg)
            },
            |s, sc, at, ne, seg| {
                sc.reserve(at + ne);
                collect_normals::<V>(s, &seg, sc, local, at);
            },
            #[inline(always)]
            |s, sc, at, _, band| {
                let w = s.len();
                if w == 0 {
                    return;
                }
                let fill = prepare_uniform(s, Segments::new(w, l), sc, at);
                with_sink(band.span_target(s), &fill);
            },
        );
    }
}

/// The triangle strategy's grouping, shared by [`Hybrid`] and
/// [`crate::Adaptive`]: spans are taken in order while their endpoints fit
/// in [`BUDGET`] (a span with more is a group of its own); each one's
/// endpoints are placed and their normals collected at the group's running
/// offset; the group is lit in one pass; then each span is filled.
///
/// `place(i, s, sc, at)` places span `s = spans[i]`'s endpoints at offset `at` and
/// returns their count and what `collect` needs of the placement (a span
/// that does not fit is placed again, at 0, in the next group);
/// `collect(s, sc, at, ne, placed)` collects their normals;
/// `fill(s, sc, at, ne, band)` fills the span from the lit levels.
#[inline(always)]
pub(crate) fn in_groups<V: Lanes, R: RsqrtMode, P>(
    light: &Light,
    spans: &[Span],
    band: &mut Band<'_>,
    sc: &mut HybridScratch,
    mut place: impl FnMut(usize, &Span, &mut HybridScratch, usize) -> (usize, P),
    mut collect: impl FnMut(&Span, &mut HybridScratch, usize, usize, P),
    mut fill: impl FnMut(&Span, &mut HybridScratch, usize, usize, &mut Band<'_>),
) {
    let mut rest = spans;
    while !rest.is_empty() {
        sc.offsets.clear();
        let mut total = 0;
        let done = spans.len() - rest.len();
        for (j, s) in rest.iter().enumerate() {
            let (ne, placed) = place(done + j, s, sc, total);
            if !sc.offsets.is_empty() && total + ne > BUDGET {
                break;
            }
            collect(s, sc, total, ne, placed);
            sc.offsets.push((total, ne));
            total += ne;
        }
        light_all::<V, R>(light, &sc.normals, &sc.screens, &mut sc.levels, total);
        let taken = sc.offsets.len();
        for (j, s) in rest[..taken].iter().enumerate() {
            let (at, ne) = sc.offsets[j];
            fill(s, sc, at, ne, band);
        }
        rest = &rest[taken..];
    }
}

/// Calls `$self.$f::<V, R>(args)` for the options' batch width and rsqrt.
macro_rules! dispatch {
    ($self:ident . $f:ident ( $($arg:expr),* )) => {
        match ($self.options.batch, $self.options.rsqrt) {
            (Batch::Four, Rsqrt::Estimate) => $self.$f::<F4, Estimate>($($arg),*),
            (Batch::Four, Rsqrt::Newton) => $self.$f::<F4, Newton>($($arg),*),
            (Batch::Four, Rsqrt::Sqrt) => $self.$f::<F4, Sqrt>($($arg),*),
            (Batch::Eight, Rsqrt::Estimate) => $self.$f::<F8, Estimate>($($arg),*),
            (Batch::Eight, Rsqrt::Newton) => $self.$f::<F8, Newton>($($arg),*),
            (Batch::Eight, Rsqrt::Sqrt) => $self.$f::<F8, Sqrt>($($arg),*),
            (Batch::Sixteen, Rsqrt::Estimate) => $self.$f::<F16, Estimate>($($arg),*),
            (Batch::Sixteen, Rsqrt::Newton) => $self.$f::<F16, Newton>($($arg),*),
            (Batch::Sixteen, Rsqrt::Sqrt) => $self.$f::<F16, Sqrt>($($arg),*),
            #[cfg(all(target_arch = "x86_64", target_feature = "avx512f", target_feature = "avx512vl"))]
            (Batch::Four, Rsqrt::Rsqrt14) => $self.$f::<F4, crate::lanes::Rsqrt14>($($arg),*),
            #[cfg(all(target_arch = "x86_64", target_feature = "avx512f", target_feature = "avx512vl"))]
            (Batch::Eight, Rsqrt::Rsqrt14) => $self.$f::<F8, crate::lanes::Rsqrt14>($($arg),*),
            #[cfg(all(target_arch = "x86_64", target_feature = "avx512f", target_feature = "avx512vl"))]
            (Batch::Sixteen, Rsqrt::Rsqrt14) => $self.$f::<F16, crate::lanes::Rsqrt14>($($arg),*),
        }
    };
}

pub(crate) use dispatch;

/// Implements [`SpanShader`] for a type with `options`, a `span` method
/// (the span strategy) and a `triangle` method (the triangle strategy),
/// both generic over the lanes and the rsqrt: the hybrid's (the adaptive
/// method writes its own, as its span strategy bounds groups of spans).
macro_rules! batched_span_shader {
    ($t:ty) => {
        impl SpanShader for $t {
            type Scratch = $crate::hybrid::HybridScratch;

            fn shade_span(
                &self,
                span: &segshade_raster::Span,
                target: segshade_raster::SpanTarget<'_>,
                scratch: &mut $crate::hybrid::HybridScratch,
            ) {
                // An empty span (or target) has nothing to light.
                let w = target.width(span);
                if w > 0 {
                    $crate::hybrid::dispatch!(self.span(span, target, w, scratch))
                }
            }

            fn shade_spans(
                &self,
                spans: &[segshade_raster::Span],
                band: &mut segshade_raster::Band<'_>,
                scratch: &mut $crate::hybrid::HybridScratch,
            ) {
                match self.options.strategy {
                    Strategy::Span => {
                        for s in spans {
                            self.shade_span(s, band.span_target(s), scratch);
                        }
                    }
                    Strategy::Triangle => {
                        $crate::hybrid::dispatch!(self.triangle(spans, band, scratch))
                    }
                }
            }
        }
    };
}

batched_span_shader!(Hybrid);

#[cfg(test)]
mod tests {
    use super::*;

    /// The endpoint lanes are `Segments`' endpoints, and their normals the
    /// span's, bit for bit, for every lane width.
    fn endpoints_match<V: Lanes>() {
        let span = Span {
            n: glam::Vec3::new(0.3, -0.2, 0.9),
            dn: glam::Vec3::new(1.0 / 7.0, -3e-3, 1.0 / 11.0),
            ..Span::default()
        };
        for l in [1, 2, 3, 4, 7, 8, 16, 64] {
            for w in 0..300 {
                let seg = Segments::new(w, l);
                for k0 in (0..seg.endpoints()).step_by(V::N) {
                    let p = endpoint_pixels::<V>(&seg, k0);
                    let n = endpoint_normals::<V>(&span, &seg, k0);
                    for j in 0..V::N.min(seg.endpoints() - k0) {
                        let e = seg.endpoint(k0 + j);
                        assert_eq!(p.lane(j), e as f32, "w {w}, L {l}, k {}", k0 + j);
                        let want = span.normal_at(e);
                        for c in 0..3 {
                            assert_eq!(n[c].lane(j).to_bits(), want[c].to_bits());
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn endpoint_lanes_are_the_placements() {
        endpoints_match::<F4>();
        endpoints_match::<F8>();
        endpoints_match::<F16>();
    }
}
