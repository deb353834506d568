//! Where 8 pixels at a time go: the depth-tested frame, with or without the
//! float intensity capture.
//!
//! Every method produces, per chunk of 8 pixels, their depths and either a
//! constant packed colour or three vectors of 8-bit levels ([`Color`]); a
//! [`Sink`] depth-tests them with `z < stored` (NaN never passes), blends and
//! stores whole vectors. Full chunks are loaded and stored in place. The one
//! tail of `rem < 8` pixels is, in a span of at least 8, rotated into the
//! span's last 8 pixels and masked to its own lanes (the others are rewritten
//! with what the previous chunk stored); where the chunks come from
//! [`for_chunks`], that previous chunk and the window are loaded together
//! before either is stored ([`Sink::put_with_tail`]), so that no load waits
//! on a store that overlaps it. In a shorter span the tail is tested pixel
//! by pixel. Nothing outside the span's slices is ever read or written.

use glam::Vec3;
use segshade_raster::{Span, SpanTarget};

use crate::lanes::{F8, Lanes, Rgba8, mask_bits, pack_levels, pixel_index, rotate};

/// The colour of 8 pixels.
#[derive(Clone, Copy)]
pub(crate) enum Color {
    /// One packed colour and its intensity in `[0, 1]` (the floor).
    Packed(u32, Vec3),
    /// Per-lane levels in `[0, 255]` (up to rounding), R, G, B.
    Levels([F8; 3]),
}

impl Color {
    #[inline(always)]
    fn packed(&self) -> Rgba8 {
        match *self {
            Color::Packed(c, _) => Rgba8::splat(c),
            Color::Levels([r, g, b]) => pack_levels(r, g, b),
        }
    }

    /// The intensity of lane `j`, clamped to `[0, 1]` like the scalar capture.
    #[inline(always)]
    fn intensity(&self, j: usize) -> Vec3 {
        match self {
            Color::Packed(_, rgb) => *rgb,
            Color::Levels(l) => {
                let v = Vec3::new(l[0].lane(j), l[1].lane(j), l[2].lane(j));
                (v * (1.0 / 255.0)).max(Vec3::ZERO).min(Vec3::ONE)
            }
        }
    }
}

/// A span's pixels, 8 at a time.
pub(crate) trait Sink {
    /// Number of pixels.
    fn len(&self) -> usize;
    /// Depth-tests and stores the 8 pixels `i0 .. i0 + 8` (all inside the span).
    fn put(&mut self, i0: usize, z: F8, c: Color);
    /// The same for the `n < 8` pixels `i0 .. i0 + n` that end the span.
    fn put_tail(&mut self, i0: usize, n: usize, z: F8, c: Color);
    /// [`Sink::put`] of the full chunk `i0 .. i0 + 8` and then
    /// [`Sink::put_tail`] of the `rem` pixels after it that end the span
    /// (`0 < rem < 8`), with every load before the first store.
    fn put_with_tail(&mut self, i0: usize, z: F8, c: Color, rem: usize, zt: F8, ct: Color);
}

/// Depth test and blend of the 8 pixels of `color`/`depth` (slices of at
/// least 8) for the lanes in `lanes` (all-ones for a full chunk); returns the
/// mask of kept lanes.
#[inline(always)]
fn blend(color: &mut [u32], depth: &mut [f32], z: F8, c: Rgba8, lanes: Option<F8>) -> F8 {
    let d = F8::load(depth);
    let keep = match lanes {
        None => z.lt(d),
        Some(m) => m & z.lt(d),
    };
    keep.select(z, d).store(depth);
    Rgba8::select(keep, c, Rgba8::load(color)).store(color);
    keep
}

/// Where the `rem < 8` pixels `i0 .. i0 + rem` that end a span go.
enum Tail {
    /// The span has at least 8 pixels: the chunk is rotated into the last 8
    /// pixels (`n − 8 .. n`) and masked to its own lanes there (the others
    /// were stored by the previous chunk and are rewritten unchanged).
    Window {
        /// First pixel of the window.
        base: usize,
        /// Window lane of the chunk's lane 0.
        shift: usize,
    },
    /// A span shorter than 8: through stack arrays.
    Short,
}

/// The window's lanes from `shift` on: those of the tail's own pixels.
#[inline(always)]
fn window_lanes(shift: usize) -> F8 {
    <F8 as Lanes>::iota().gt(F8::splat(shift as f32 - 0.5))
}

#[inline(always)]
fn tail(n: usize, rem: usize) -> Tail {
    if n >= 8 {
        Tail::Window {
            base: n - 8,
            shift: 8 - rem,
        }
    } else {
        Tail::Short
    }
}

/// The frame's pixels of one span.
pub(crate) struct Frame<'a> {
    color: &'a mut [u32],
    depth: &'a mut [f32],
}

impl Frame<'_> {
    /// [`Sink::put`], returning the mask of kept lanes.
    #[inline(always)]
    fn put_kept(&mut self, i0: usize, z: F8, c: Color) -> F8 {
        let (cs, ds) = (&mut self.color[i0..i0 + 8], &mut self.depth[i0..i0 + 8]);
        blend(cs, ds, z, c.packed(), None)
    }

    /// [`Sink::put_with_tail`]; returns the kept lanes of the chunk and of
    /// the tail.
    ///
    /// The tail's window `n − 8 .. n` overlaps the chunk, and a load that
    /// partly overlaps a store still in flight cannot take its data from
    /// the store: it waits for the store to reach the cache (a
    /// store-forwarding stall, once per span and buffer). So both are
    /// loaded before either is stored, and the window's lanes that are the
    /// chunk's pixels take what the chunk stores.
    #[inline(always)]
    fn pair(&mut self, i0: usize, z: F8, c: Rgba8, rem: usize, zt: F8, ct: Rgba8) -> (u32, u32) {
        let n = self.len();
        if i0 + 8 + rem != n || rem == 0 || rem >= 8 {
            let kept = blend(
                &mut self.color[i0..i0 + 8],
                &mut self.depth[i0..i0 + 8],
                z,
                c,
                None,
            );
            return (mask_bits(kept), self.tail(i0 + 8, rem, zt, ct));
        }
        let (base, shift) = (n - 8, 8 - rem);
        let (d_old, c_old) = (
            F8::load(&self.depth[i0..i0 + 8]),
            Rgba8::load(&self.color[i0..i0 + 8]),
        );
        let (dw, cw) = (
            F8::load(&self.depth[base..n]),
            Rgba8::load(&self.color[base..n]),
        );
        let keep = z.lt(d_old);
        let (d, c) = (keep.select(z, d_old), Rgba8::select(keep, c, c_old));
        d.store(&mut self.depth[i0..i0 + 8]);
        c.store(&mut self.color[i0..i0 + 8]);
        let lanes = window_lanes(shift);
        let (zt, ct) = (rotate(zt, rem), ct.rotate(rem));
        let kt = lanes & zt.lt(dw);
        let ours = kt.select(zt, dw);
        lanes
            .select(ours, rotate(d, rem))
            .store(&mut self.depth[base..n]);
        let ours = Rgba8::select(kt, ct, cw);
        Rgba8::select(lanes, ours, c.rotate(rem)).store(&mut self.color[base..n]);
        (mask_bits(keep), mask_bits(kt) >> shift)
    }

    /// The tail's depth test; returns which lanes of the chunk were kept.
    #[inline(always)]
    fn tail(&mut self, i0: usize, rem: usize, z: F8, c: Rgba8) -> u32 {
        let n = self.len();
        match tail(n, rem) {
            Tail::Window { base, shift } => {
                let lanes = window_lanes(shift);
                let (z, c) = (rotate(z, rem), c.rotate(rem));
                let (cs, ds) = (&mut self.color[base..n], &mut self.depth[base..n]);
                mask_bits(blend(cs, ds, z, c, Some(lanes))) >> shift
            }
            Tail::Short => {
                // Pixel by pixel from the chunk's lanes, spilled once: a
                // pixel load contained in one earlier store takes its data
                // from it, whereas a vector assembled on the stack from the
                // pixels' smaller stores would wait for them to reach the
                // cache (a store-forwarding stall per buffer).
                let (z, c) = (z.to_array(), c.to_array());
                let mut bits = 0;
                let (cs, ds) = (&mut self.color[i0..n], &mut self.depth[i0..n]);
                for (j, (cp, dp)) in cs.iter_mut().zip(ds.iter_mut()).enumerate().take(rem) {
                    let keep = z[j] < *dp;
                    *dp = if keep { z[j] } else { *dp };
                    *cp = if keep { c[j] } else { *cp };
                    bits |= (keep as u32) << j;
                }
                bits
            }
        }
    }
}

impl Sink for Frame<'_> {
    #[inline(always)]
    fn len(&self) -> usize {
        self.color.len().min(self.depth.len())
    }

    #[inline(always)]
    fn put(&mut self, i0: usize, z: F8, c: Color) {
        self.put_kept(i0, z, c);
    }

    #[inline(always)]
    fn put_tail(&mut self, i0: usize, rem: usize, z: F8, c: Color) {
        self.tail(i0, rem, z, c.packed());
    }

    #[inline(always)]
    fn put_with_tail(&mut self, i0: usize, z: F8, c: Color, rem: usize, zt: F8, ct: Color) {
        self.pair(i0, z, c.packed(), rem, zt, ct.packed());
    }
}

/// The frame's pixels, also keeping each kept pixel's intensity.
pub(crate) struct Captured<'a> {
    frame: Frame<'a>,
    intensity: &'a mut [Vec3],
}

impl Captured<'_> {
    /// Records the intensities of the chunk's kept lanes (`bits`, lane `j`
    /// being pixel `i0 + j`).
    #[inline(always)]
    fn keep(&mut self, i0: usize, n: usize, bits: u32, c: &Color) {
        for j in 0..n {
            if bits >> j & 1 == 1 {
                self.intensity[i0 + j] = c.intensity(j);
            }
        }
    }
}

impl Sink for Captured<'_> {
    #[inline(always)]
    fn len(&self) -> usize {
        self.frame.len().min(self.intensity.len())
    }

    #[inline(always)]
    fn put(&mut self, i0: usize, z: F8, c: Color) {
        let keep = self.frame.put_kept(i0, z, c);
        self.keep(i0, 8, mask_bits(keep), &c);
    }

    #[inline(always)]
    fn put_tail(&mut self, i0: usize, rem: usize, z: F8, c: Color) {
        let bits = self.frame.tail(i0, rem, z, c.packed());
        self.keep(i0, rem, bits, &c);
    }

    #[inline(always)]
    fn put_with_tail(&mut self, i0: usize, z: F8, c: Color, rem: usize, zt: F8, ct: Color) {
        let (bits, tail) = self.frame.pair(i0, z, c.packed(), rem, zt, ct.packed());
        self.keep(i0, 8, bits, &c);
        self.keep(i0 + 8, rem, tail, &ct);
    }
}

/// Something that shades one span into any [`Sink`].
pub(crate) trait Kernel {
    /// Shades the span's pixels into `px`.
    fn run<S: Sink>(&self, px: &mut S);
}

/// Runs `k` on the target, monomorphised for the sink the target needs.
#[inline(always)]
pub(crate) fn with_sink<K: Kernel>(target: SpanTarget<'_>, k: &K) {
    let frame = Frame {
        color: target.color,
        depth: target.depth,
    };
    match target.intensity {
        None => k.run(&mut { frame }),
        Some(intensity) => k.run(&mut Captured { frame, intensity }),
    }
}

/// A method's pixels, chunk by chunk.
pub(crate) trait Chunks {
    /// Depths and colours of the 8 pixels from `i0`; called with `i0 = 0, 8,
    /// 16, …` in order (a chunk past the span's end has lanes to ignore).
    fn chunk(&mut self, i0: usize) -> (F8, Color);
}

/// Walks the span's `n` pixels in chunks of 8 — full lanes, then one tail.
#[inline(always)]
pub(crate) fn for_chunks<S: Sink, C: Chunks>(px: &mut S, n: usize, src: &mut C) {
    for_chunks_from(px, 0, n, src);
}

/// [`for_chunks`] from pixel `from` (a multiple of 8) on, for a source
/// whose chunks do not depend on the ones before (SIMD Phong's, after its
/// wider batches).
#[inline(always)]
pub(crate) fn for_chunks_from<S: Sink, C: Chunks>(px: &mut S, from: usize, n: usize, src: &mut C) {
    let n = n.min(px.len());
    let rem = n.saturating_sub(from) % 8;
    // With a tail, the last full chunk goes with it (`put_with_tail`).
    let paired = rem > 0 && n >= from + 8 + rem;
    let plain = if paired { n - rem - 8 } else { n - rem };
    let mut i0 = from;
    while i0 + 8 <= plain {
        let (z, c) = src.chunk(i0);
        px.put(i0, z, c);
        i0 += 8;
    }
    if paired {
        let (z, c) = src.chunk(i0);
        let (zt, ct) = src.chunk(i0 + 8);
        px.put_with_tail(i0, z, c, rem, zt, ct);
    } else if i0 < n {
        let (z, c) = src.chunk(i0);
        px.put_tail(i0, n - i0, z, c);
    }
}

/// The chunk from `i0` holding the last pixel of a span of `w` pixels:
/// that pixel takes `end`, its endpoint's own levels (as in the
/// reference), the others `lv`; then the store, full or tail.
#[inline(always)]
pub(crate) fn finish_last<S: Sink>(
    px: &mut S,
    span: &Span,
    w: usize,
    i0: usize,
    mut lv: [F8; 3],
    end: [f32; 3],
) {
    let at_last = <F8 as Lanes>::iota().eq(F8::splat((w - 1 - i0) as u32 as f32));
    for (v, e) in lv.iter_mut().zip(end) {
        *v = at_last.select(F8::splat(e), *v);
    }
    let (z, c) = (depth(span, i0), Color::Levels(lv));
    match w - i0 {
        8 => px.put(i0, z, c),
        rem => px.put_tail(i0, rem, z, c),
    }
}

/// Depths of pixels `i0 .. i0 + 8` of `span`: [`Span::depth_at`] lane by
/// lane (`z + dz·i`, an unfused multiply and add), so that visibility is
/// identical across backends (tested equal below).
#[inline(always)]
pub(crate) fn depth(span: &Span, i0: usize) -> F8 {
    F8::splat(span.z) + F8::splat(span.dz) * pixel_index(i0)
}

/// The (unnormalised) normals at the pixels `p` of `span` (lane `j` at
/// pixel `p_j`): [`Span::normal_at`] lane by lane, `n + dn·p` unfused.
#[inline(always)]
pub(crate) fn normals<V: Lanes>(span: &Span, p: V) -> [V; 3] {
    let (n, dn) = (span.n.to_array(), span.dn.to_array());
    std::array::from_fn(|c| V::splat(n[c]) + V::splat(dn[c]) * p)
}

/// The screen points of the pixels `p` of `span`: [`Span::screen_at`] lane
/// by lane (`(x0 + p) + 0.5`, `y + 0.5`, `z + dz·p` unfused).
#[inline(always)]
pub(crate) fn screens<V: Lanes>(span: &Span, p: V) -> [V; 3] {
    let s = V::splat;
    [
        (s(span.x0 as f32) + p) + s(0.5),
        s(span.y as f32 + 0.5),
        s(span.z) + s(span.dz) * p,
    ]
}

/// The Gouraud intensities of pixels `i0 .. i0 + 8` of `span`:
/// [`Span::intensity_at`] lane by lane, `c + dc·i` unfused.
#[inline(always)]
pub(crate) fn intensities(span: &Span, i0: usize) -> [F8; 3] {
    let (c, dc) = (span.c.to_array(), span.dc.to_array());
    let i = pixel_index(i0);
    std::array::from_fn(|k| F8::splat(c[k]) + F8::splat(dc[k]) * i)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A span's pixels end as a pixel-by-pixel depth test of the same
    /// chunks, in the same order, leaves them, for every length up to 27
    /// (short spans, tails in a window, spans of whole chunks) and the
    /// kept lanes are reported: with the chunks put one by one (in order,
    /// in reverse, with a chunk written over the tail's pixels before the
    /// tail) and as `for_chunks` walks them (the last full chunk paired
    /// with the tail).
    #[test]
    fn sinks_store_what_a_pixel_loop_would() {
        let z = |i: usize, off: f32| 0.5 + off + if i.is_multiple_of(5) { 0.375 } else { 0.0 };
        let level = |i: usize, off: f32| (i * 7 % 200) as f32 + if off != 0.0 { 40.0 } else { 0.0 };
        let chunk = |i0: usize, off: f32| {
            let zs = F8::new(std::array::from_fn(|j| z(i0 + j, off)));
            let r = F8::new(std::array::from_fn(|j| level(i0 + j, off)));
            (zs, Color::Levels([r, F8::splat(0.0), F8::splat(0.0)]))
        };
        for n in 1..=27usize {
            let (full, rem) = (n / 8, n % 8);
            let in_order: Vec<(usize, f32)> = (0..full).map(|k| (8 * k, 0.0)).collect();
            let mut orders = vec![in_order.clone(), in_order.iter().rev().copied().collect()];
            if n > 8 && rem > 0 {
                let mut over = in_order.clone();
                over.push((n - 8, -0.25));
                orders.push(over.clone());
                // The last full chunk again just before the tail, after
                // the chunk over the tail's pixels.
                over.push(in_order[full - 1]);
                orders.push(over);
            }
            let d0: Vec<f32> = (0..n)
                .map(|i| if i.is_multiple_of(3) { 0.25 } else { 0.75 })
                .collect();
            let c0: Vec<u32> = (0..n).map(|i| 0x1000 + i as u32).collect();
            // The pixel-by-pixel depth test of `len` pixels from `i0`,
            // returning the kept ones.
            let model =
                |want_d: &mut [f32], want_c: &mut [u32], i0: usize, len: usize, off: f32| {
                    let mut bits = 0;
                    for j in 0..len {
                        let i = i0 + j;
                        if z(i, off) < want_d[i] {
                            want_d[i] = z(i, off);
                            want_c[i] = 0xff00_0000 | level(i, off) as u32;
                            bits |= 1 << j;
                        }
                    }
                    bits
                };
            for chunks in orders {
                let (mut d, mut c) = (d0.clone(), c0.clone());
                let (mut want_d, mut want_c) = (d0.clone(), c0.clone());
                let mut sink = Frame {
                    color: &mut c,
                    depth: &mut d,
                };
                for &(i0, off) in &chunks {
                    let (zs, col) = chunk(i0, off);
                    let kept = mask_bits(sink.put_kept(i0, zs, col));
                    let want = model(&mut want_d, &mut want_c, i0, 8, off);
                    assert_eq!(kept, want, "n {n}, chunk {i0}");
                }
                if rem > 0 {
                    let (zs, col) = chunk(8 * full, 0.0);
                    let kept = sink.tail(8 * full, rem, zs, col.packed());
                    let want = model(&mut want_d, &mut want_c, 8 * full, rem, 0.0);
                    assert_eq!(kept, want, "n {n}, tail");
                }
                assert_eq!(d, want_d, "n {n}, {chunks:?}");
                assert_eq!(c, want_c, "n {n}, {chunks:?}");
            }
            // The chunks as `for_chunks` walks them: the last full one
            // with the tail, both loaded before either is stored.
            struct Src<F>(F);
            impl<F: FnMut(usize) -> (F8, Color)> Chunks for Src<F> {
                fn chunk(&mut self, i0: usize) -> (F8, Color) {
                    (self.0)(i0)
                }
            }
            let (mut d, mut c) = (d0.clone(), c0.clone());
            let (mut want_d, mut want_c) = (d0, c0);
            model(&mut want_d, &mut want_c, 0, n, 0.0);
            let mut sink = Frame {
                color: &mut c,
                depth: &mut d,
            };
            for_chunks(&mut sink, n, &mut Src(|i0| chunk(i0, 0.0)));
            assert_eq!((d, c), (want_d, want_c), "n {n}, for_chunks");
        }
    }

    /// The lanes step exactly as the rasterizer's rule, bit for bit.
    #[test]
    fn lanes_step_as_the_span_does() {
        let span = Span {
            z: 0.3,
            dz: -1.0 / 3.0e3,
            n: Vec3::new(0.1, -0.7, 0.4),
            dn: Vec3::new(1.0 / 7.0, 3e-3, -1.0 / 11.0),
            c: Vec3::new(0.2, 0.5, 0.9),
            dc: Vec3::new(1e-3, -1.0 / 13.0, 0.0),
            x1: 1 << 12,
            ..Span::default()
        };
        for i0 in (0..span.len()).step_by(8) {
            let (z, n, c) = (
                depth(&span, i0),
                normals(&span, pixel_index(i0)),
                intensities(&span, i0),
            );
            for j in 0..8 {
                let i = i0 + j;
                assert_eq!(z.lane(j).to_bits(), span.depth_at(i).to_bits());
                let (nn, cc) = (span.normal_at(i), span.intensity_at(i));
                for k in 0..3 {
                    assert_eq!(n[k].lane(j).to_bits(), nn[k].to_bits());
                    assert_eq!(c[k].lane(j).to_bits(), cc[k].to_bits());
                }
            }
        }
    }
}
