//! Where 8 pixels at a time go: the depth-tested frame, with or without the
//! float intensity capture.
//!
//! Every method produces, per chunk of 8 pixels, their depths and either a
//! constant packed colour or three vectors of 8-bit levels ([`Color`]); a
//! [`Sink`] depth-tests them with `z < stored` (NaN never passes), blends and
//! stores whole vectors. Full chunks are loaded and stored in place; the one
//! tail of `n < 8` pixels is copied into stack arrays and back, so nothing
//! outside the span's slices is ever read or written.

use glam::Vec3;
use segshade_raster::SpanTarget;

use crate::lanes::{F8, Lanes, Rgba8, mask_bits, pack_levels};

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
}

/// Depth test and blend of one chunk held in arrays of 8; returns the mask
/// of kept lanes.
#[inline(always)]
fn blend(color: &mut [u32], depth: &mut [f32], z: F8, c: &Color) -> F8 {
    let d = F8::load(depth);
    let keep = z.lt(d);
    keep.select(z, d).store(depth);
    Rgba8::select(keep, c.packed(), Rgba8::load(color)).store(color);
    keep
}

/// The frame's pixels of one span.
pub(crate) struct Frame<'a> {
    color: &'a mut [u32],
    depth: &'a mut [f32],
}

impl Sink for Frame<'_> {
    #[inline(always)]
    fn len(&self) -> usize {
        self.color.len().min(self.depth.len())
    }

    #[inline(always)]
    fn put(&mut self, i0: usize, z: F8, c: Color) {
        blend(
            &mut self.color[i0..i0 + 8],
            &mut self.depth[i0..i0 + 8],
            z,
            &c,
        );
    }

    #[inline(always)]
    fn put_tail(&mut self, i0: usize, n: usize, z: F8, c: Color) {
        let (mut cc, mut dd) = ([0u32; 8], [f32::INFINITY; 8]);
        cc[..n].copy_from_slice(&self.color[i0..i0 + n]);
        dd[..n].copy_from_slice(&self.depth[i0..i0 + n]);
        blend(&mut cc, &mut dd, z, &c);
        self.color[i0..i0 + n].copy_from_slice(&cc[..n]);
        self.depth[i0..i0 + n].copy_from_slice(&dd[..n]);
    }
}

/// The frame's pixels, also keeping each kept pixel's intensity.
pub(crate) struct Captured<'a> {
    frame: Frame<'a>,
    intensity: &'a mut [Vec3],
}

impl Captured<'_> {
    #[inline(always)]
    fn keep(&mut self, i0: usize, n: usize, keep: F8, c: &Color) {
        let bits = mask_bits(keep);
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
        let f = &mut self.frame;
        let keep = blend(&mut f.color[i0..i0 + 8], &mut f.depth[i0..i0 + 8], z, &c);
        self.keep(i0, 8, keep, &c);
    }

    #[inline(always)]
    fn put_tail(&mut self, i0: usize, n: usize, z: F8, c: Color) {
        let f = &mut self.frame;
        let (mut cc, mut dd) = ([0u32; 8], [f32::INFINITY; 8]);
        cc[..n].copy_from_slice(&f.color[i0..i0 + n]);
        dd[..n].copy_from_slice(&f.depth[i0..i0 + n]);
        let keep = blend(&mut cc, &mut dd, z, &c);
        f.color[i0..i0 + n].copy_from_slice(&cc[..n]);
        f.depth[i0..i0 + n].copy_from_slice(&dd[..n]);
        self.keep(i0, n, keep, &c);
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

/// Walks the span in chunks of 8 — full lanes, then one tail — calling
/// `chunk(i0)` for each chunk's depth and colour.
#[inline(always)]
pub(crate) fn for_chunks<S: Sink>(
    px: &mut S,
    n: usize,
    mut chunk: impl FnMut(usize) -> (F8, Color),
) {
    let n = n.min(px.len());
    let mut i0 = 0;
    while i0 + 8 <= n {
        let (z, c) = chunk(i0);
        px.put(i0, z, c);
        i0 += 8;
    }
    if i0 < n {
        let (z, c) = chunk(i0);
        px.put_tail(i0, n - i0, z, c);
    }
}

/// Depths of pixels `i0 .. i0 + 8` of `span`: `z + dz·i`, an unfused multiply
/// and add like `segshade_reference::depth_at`, so that visibility is
/// identical across backends.
#[inline(always)]
pub(crate) fn depth(span: &segshade_raster::Span, i0: usize) -> F8 {
    F8::splat(span.z) + F8::splat(span.dz) * crate::lanes::pixel_index(i0)
}
