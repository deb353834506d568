//! Colour and depth buffers, the band view that threads own, and statistics.

use crate::{Span, SpanTarget};

/// The colour of uncovered pixels: opaque black.
pub const BACKGROUND: u32 = 0xff00_0000;

/// Packs 8-bit channels into the frame's `u32` layout (bytes R, G, B, A in memory order).
#[inline]
pub fn pack_rgba(r: u8, g: u8, b: u8) -> u32 {
    u32::from_le_bytes([r, g, b, 255])
}

/// What happened to the triangles of one frame. The counts add up:
/// `triangles = drawn + culled + invalid + degenerate + offscreen + near + guard`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RenderStats {
    /// Triangles submitted.
    pub triangles: u64,
    /// Set up and scan-converted (possibly covering no pixel centre).
    pub drawn: u64,
    /// Back-facing, culled.
    pub culled: u64,
    /// Skipped: a vertex with a NaN or infinite coordinate.
    pub invalid: u64,
    /// Skipped: zero area after snapping to the sub-pixel grid.
    pub degenerate: u64,
    /// Skipped: entirely outside the image.
    pub offscreen: u64,
    /// Skipped: crossing or behind the near plane (not clipped).
    pub near: u64,
    /// Skipped: a vertex beyond the guard band (±2^19 pixels).
    pub guard: u64,
    /// Spans handed to the shader.
    pub spans: u64,
    /// Pixels covered (sum of span lengths; counts overdraw).
    pub pixels: u64,
}

impl RenderStats {
    /// Adds another band's span and pixel counts.
    pub(crate) fn add_spans(&mut self, other: &RenderStats) {
        self.spans += other.spans;
        self.pixels += other.pixels;
    }
}

/// A rendered image: packed RGBA8 colour and depth, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width × height` packed colours ([`pack_rgba`]).
    pub color: Vec<u32>,
    /// `width × height` depths; `f32::INFINITY` where nothing was drawn.
    pub depth: Vec<f32>,
    /// With [`crate::RenderOptions::intensity`]: each pixel's RGB intensity
    /// before quantisation (zero where nothing was drawn).
    pub intensity: Option<Vec<glam::Vec3>>,
    /// What the rasterizer did.
    pub stats: RenderStats,
    /// The pipeline's buffers, kept for the next render into this frame.
    pub(crate) reuse: crate::pipeline::Reuse,
}

impl Frame {
    /// A cleared frame: [`BACKGROUND`] colour, infinite depth.
    pub fn new(width: u32, height: u32) -> Frame {
        let n = width as usize * height as usize;
        Frame {
            width,
            height,
            color: vec![BACKGROUND; n],
            depth: vec![f32::INFINITY; n],
            intensity: None,
            stats: RenderStats::default(),
            reuse: Default::default(),
        }
    }

    /// Bytes a frame of `pixels` pixels holds: colour and depth, and the
    /// float intensities with `intensity`.
    pub fn bytes_for(pixels: u64, intensity: bool) -> u64 {
        let per = std::mem::size_of::<u32>()
            + std::mem::size_of::<f32>()
            + if intensity {
                std::mem::size_of::<glam::Vec3>()
            } else {
                0
            };
        pixels.saturating_mul(per as u64)
    }

    /// Makes room for a render of `width × height` (with or without the
    /// intensity buffer) without aborting when memory is short: the buffers
    /// are grown with `try_reserve_exact`, so that the [`Frame::reset`] of
    /// the render that follows allocates nothing. An error leaves the frame
    /// as it was, minus capacity it already had.
    pub fn try_reserve_for(
        &mut self,
        width: u32,
        height: u32,
        intensity: bool,
    ) -> Result<(), std::collections::TryReserveError> {
        let n = width as usize * height as usize;
        fn grow<T>(v: &mut Vec<T>, n: usize) -> Result<(), std::collections::TryReserveError> {
            v.try_reserve_exact(n.saturating_sub(v.len()))
        }
        grow(&mut self.color, n)?;
        grow(&mut self.depth, n)?;
        if intensity {
            grow(self.intensity.get_or_insert_with(Vec::new), n)?;
        }
        Ok(())
    }

    /// Clears the frame for a new render of `width × height`, reusing its
    /// memory where it is large enough; `intensity` keeps (or drops) the
    /// float intensity buffer.
    pub fn reset(&mut self, width: u32, height: u32, intensity: bool) {
        let n = width as usize * height as usize;
        (self.width, self.height) = (width, height);
        self.color.clear();
        self.color.resize(n, BACKGROUND);
        self.depth.clear();
        self.depth.resize(n, f32::INFINITY);
        if intensity {
            let v = self.intensity.get_or_insert_with(Vec::new);
            v.clear();
            v.resize(n, glam::Vec3::ZERO);
        } else {
            self.intensity = None;
        }
        self.stats = RenderStats::default();
    }

    /// Resizes the frame for a render of `width × height` *without*
    /// clearing what it held: the rasterizer clears each band just before
    /// it draws it ([`Band::clear`]), so that the clear and the drawing
    /// touch a band's rows while they are in the cache, and the bands of
    /// several threads clear in parallel. Grown memory is cleared.
    pub(crate) fn resize_for_bands(&mut self, width: u32, height: u32, intensity: bool) {
        let n = width as usize * height as usize;
        (self.width, self.height) = (width, height);
        self.color.resize(n, BACKGROUND);
        self.depth.resize(n, f32::INFINITY);
        if intensity {
            self.intensity
                .get_or_insert_with(Vec::new)
                .resize(n, glam::Vec3::ZERO);
        } else {
            self.intensity = None;
        }
        self.stats = RenderStats::default();
    }

    /// A cleared frame that also captures float intensities.
    pub fn with_intensity(width: u32, height: u32) -> Frame {
        let n = width as usize * height as usize;
        Frame {
            intensity: Some(vec![glam::Vec3::ZERO; n]),
            ..Frame::new(width, height)
        }
    }

    /// Whether pixel `i` (row-major) was drawn.
    #[inline]
    pub fn covered(&self, i: usize) -> bool {
        self.depth[i] != f32::INFINITY
    }

    /// The colour as bytes, RGBA, row-major (for PNG encoders).
    pub fn rgba8(&self) -> Vec<u8> {
        self.color.iter().flat_map(|c| c.to_le_bytes()).collect()
    }

    /// [`Frame::rgba8`], allocated fallibly.
    pub fn try_rgba8(&self) -> Result<Vec<u8>, std::collections::TryReserveError> {
        let mut v = Vec::new();
        v.try_reserve_exact(self.color.len() * 4)?;
        v.extend(self.color.iter().flat_map(|c| c.to_le_bytes()));
        Ok(v)
    }

    /// A 64-bit FNV-1a checksum of the colour buffer, for benches that must
    /// check what they compute.
    pub fn checksum(&self) -> u64 {
        self.color.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &c| {
            (h ^ c as u64).wrapping_mul(0x0000_0100_0000_01b3)
        })
    }

    /// Splits the frame into bands of `rows` rows, each owning its pixels.
    pub(crate) fn bands(&mut self, rows: u32) -> Vec<Band<'_>> {
        let w = self.width as usize;
        let chunk = (w * rows.max(1) as usize).max(1);
        let mut intensity = self.intensity.as_mut().map(|v| v.chunks_mut(chunk));
        self.color
            .chunks_mut(chunk)
            .zip(self.depth.chunks_mut(chunk))
            .enumerate()
            .map(|(i, (color, depth))| Band {
                width: w,
                y0: i as u32 * rows.max(1),
                y1: i as u32 * rows.max(1) + (color.len() / w.max(1)) as u32,
                color,
                depth,
                intensity: intensity.as_mut().and_then(|it| it.next()),
            })
            .collect()
    }
}

/// The rows `y0 .. y0 + color.len() / width` of a frame, owned by one thread.
pub struct Band<'a> {
    width: usize,
    y0: u32,
    y1: u32,
    color: &'a mut [u32],
    depth: &'a mut [f32],
    intensity: Option<&'a mut [glam::Vec3]>,
}

impl<'a> Band<'a> {
    /// A band over whole rows of the given buffers, starting at row `y0`.
    ///
    /// Panics if the buffers differ in length or are not whole rows.
    pub fn new(width: usize, y0: u32, color: &'a mut [u32], depth: &'a mut [f32]) -> Band<'a> {
        assert_eq!(
            color.len(),
            depth.len(),
            "colour and depth differ in length"
        );
        assert!(
            width > 0 && color.len().is_multiple_of(width),
            "a band holds whole rows"
        );
        Band {
            width,
            y0,
            y1: y0 + (color.len() / width) as u32,
            color,
            depth,
            intensity: None,
        }
    }

    /// Clears the band's pixels: [`BACKGROUND`], infinite depth, zero
    /// intensity ([`Frame::reset`]'s values).
    pub fn clear(&mut self) {
        self.color.fill(BACKGROUND);
        self.depth.fill(f32::INFINITY);
        if let Some(v) = self.intensity.as_mut() {
            v.fill(glam::Vec3::ZERO);
        }
    }

    /// First row.
    pub fn y0(&self) -> u32 {
        self.y0
    }

    /// One past the last row.
    pub fn y1(&self) -> u32 {
        self.y1
    }

    /// Width in pixels.
    pub fn width(&self) -> usize {
        self.width
    }

    /// The pixels `x0..x1` of the span's row.
    ///
    /// Panics if the span is not inside the band: spans come from the
    /// rasterizer, which clips them to it, so that would be a bug.
    #[inline]
    pub fn span_target(&mut self, s: &Span) -> SpanTarget<'_> {
        self.target(s.y, s.x0, s.x1)
    }

    /// The pixels `x0..x1` of row `y` (empty if `x1 ≤ x0`).
    ///
    /// Panics if they are not inside the band, as [`Band::span_target`].
    #[inline]
    pub fn target(&mut self, y: u32, x0: u32, x1: u32) -> SpanTarget<'_> {
        let row = (y - self.y0) as usize * self.width;
        let (a, b) = (row + x0 as usize, row + (x1.max(x0) as usize));
        // A span past the band's last row fails the slicing below; one past
        // the row's end would spill into the next row, so it is checked here.
        assert!(
            x1 as usize <= self.width && y >= self.y0,
            "span outside its band"
        );
        SpanTarget {
            color: &mut self.color[a..b],
            depth: &mut self.depth[a..b],
            intensity: self.intensity.as_mut().map(|v| &mut v[a..b]),
        }
    }
}

/// An intensity in `[0, 1]` to an 8-bit level, rounding to nearest; NaN and
/// values below 0 give 0, values above 1 give 255. Shared by every `f32`
/// method so that quantisation never differs between them.
///
/// Adding 1.5·2^23 puts the rounded integer in the low mantissa bits, which
/// avoids `f32 as u8`'s saturating conversion, a per-pixel branch that
/// compilers do not vectorise (docs/design.md §8).
#[inline]
#[allow(clippy::manual_clamp)] // `clamp` keeps NaN; `max` then `min` maps it to 0.
pub fn quantize(v: f32) -> u8 {
    let x = v.max(0.0).min(1.0) * 255.0;
    ((x + 12_582_912.0).to_bits() & 0xff) as u8
}

/// An 8-bit level for a value already in `[0, 255]` (up to rounding error far
/// below half a level): no clamp, just the rounding of [`quantize`]. For
/// linear interpolation between clamped endpoints, whose values cannot leave
/// the range.
#[inline]
pub fn quantize_levels(l: glam::Vec3) -> u32 {
    let q = |x: f32| (x + 12_582_912.0).to_bits() & 0xff;
    q(l.x) | q(l.y) << 8 | q(l.z) << 16 | 0xff00_0000
}

/// [`quantize`] of each channel, packed ([`pack_rgba`]).
#[inline]
pub fn quantize_rgb(c: glam::Vec3) -> u32 {
    pack_rgba(quantize(c.x), quantize(c.y), quantize(c.z))
}

/// The `f64` twin of [`quantize_rgb`], for the ground truth.
#[inline]
#[allow(clippy::manual_clamp)] // as in `quantize`: NaN gives 0.
pub fn quantize_rgb_f64(c: glam::DVec3) -> u32 {
    let q = |v: f64| (v.max(0.0).min(1.0) * 255.0).round() as u8;
    pack_rgba(q(c.x), q(c.y), q(c.z))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantize_rounds_to_nearest_and_saturates() {
        assert_eq!(quantize(0.0), 0);
        assert_eq!(quantize(1.0), 255);
        assert_eq!(quantize(2.0), 255);
        assert_eq!(quantize(-1.0), 0);
        assert_eq!(quantize(f32::NAN), 0);
        assert_eq!(quantize(f32::INFINITY), 255);
        for k in 0..=255u32 {
            let v = k as f32 / 255.0;
            assert_eq!(quantize(v) as u32, k);
            assert_eq!(quantize(v + 0.49 / 255.0) as u32, k);
            if k < 255 {
                assert_eq!(quantize(v + 0.51 / 255.0) as u32, k + 1);
            }
        }
    }

    #[test]
    fn quantize_levels_agrees_with_quantize_in_range() {
        for k in 0..=2550 {
            let v = k as f32 / 2550.0;
            let l = glam::Vec3::new(v, 1.0 - v, v * 0.5) * 255.0;
            assert_eq!(quantize_levels(l), quantize_rgb(l / 255.0), "{v}");
        }
        // Rounding error just outside the range stays at the ends.
        assert_eq!(
            quantize_levels(glam::Vec3::new(-1e-3, 255.001, 0.0)),
            pack_rgba(0, 255, 0)
        );
    }

    #[test]
    fn an_impossible_frame_is_an_error_not_an_abort() {
        let mut f = Frame::new(2, 2);
        assert!(f.try_reserve_for(u32::MAX, u32::MAX, true).is_err());
        assert!(f.try_reserve_for(64, 64, true).is_ok());
        assert!(
            f.color.capacity() >= 64 * 64 && f.intensity.as_ref().unwrap().capacity() >= 64 * 64
        );
        assert_eq!(Frame::bytes_for(10, false), 80);
        assert_eq!(Frame::bytes_for(10, true), 200);
        assert_eq!(Frame::bytes_for(u64::MAX, true), u64::MAX);
    }

    #[test]
    fn reset_clears_and_resizes() {
        let mut f = Frame::with_intensity(4, 4);
        f.color[3] = 7;
        f.depth[3] = 0.5;
        f.stats.drawn = 9;
        f.reset(2, 3, false);
        assert_eq!(f, Frame::new(2, 3));
        f.reset(5, 5, true);
        assert_eq!(f, Frame::with_intensity(5, 5));
    }

    #[test]
    fn packing_is_rgba_in_memory_order() {
        let f = Frame {
            color: vec![pack_rgba(1, 2, 3)],
            ..Frame::new(1, 1)
        };
        assert_eq!(f.rgba8(), vec![1, 2, 3, 255]);
    }
}
