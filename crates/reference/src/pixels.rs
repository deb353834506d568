//! Where a method's pixels go: the depth-tested frame, or plain intensities.
//!
//! Each method is written once, generic over [`Pixels`], and monomorphised
//! for both sinks: [`DepthTested`] (the frame: depth test with `<`, then
//! 8-bit quantisation) and [`Intensities`] (every pixel, the float intensity
//! before quantisation — what the error-bound tests and float metrics read).

use glam::{DVec3, Vec3};
use segshade_raster::{SpanTarget, quantize_rgb, quantize_rgb_f64};

/// A sink for the pixels of one span, indexed from the span's start.
pub trait Pixels {
    /// Depth test for pixel `i`: whether the fragment at depth `z` is kept
    /// (if so its depth is recorded).
    fn test(&mut self, i: usize, z: f32) -> bool;
    /// Stores the `f32` intensity of pixel `i`.
    fn put(&mut self, i: usize, rgb: Vec3);
    /// Stores the `f64` intensity of pixel `i`.
    fn put_f64(&mut self, i: usize, rgb: DVec3);
}

/// The frame's pixels of a span: depth-tested, quantised to RGBA8.
pub struct DepthTested<'a>(pub SpanTarget<'a>);

impl Pixels for DepthTested<'_> {
    #[inline]
    fn test(&mut self, i: usize, z: f32) -> bool {
        let keep = z < self.0.depth[i];
        if keep {
            self.0.depth[i] = z;
        }
        keep
    }
    #[inline]
    fn put(&mut self, i: usize, rgb: Vec3) {
        self.0.color[i] = quantize_rgb(rgb);
    }
    #[inline]
    fn put_f64(&mut self, i: usize, rgb: DVec3) {
        self.0.color[i] = quantize_rgb_f64(rgb);
    }
}

/// Every pixel of a span (no depth test), as the intensity before quantisation.
pub struct Intensities<'a>(pub &'a mut [DVec3]);

impl Pixels for Intensities<'_> {
    #[inline]
    fn test(&mut self, _: usize, _: f32) -> bool {
        true
    }
    #[inline]
    fn put(&mut self, i: usize, rgb: Vec3) {
        self.0[i] = rgb.as_dvec3();
    }
    #[inline]
    fn put_f64(&mut self, i: usize, rgb: DVec3) {
        self.0[i] = rgb;
    }
}
