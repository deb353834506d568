//! Where a method's pixels go: the depth-tested frame, or plain intensities.
//!
//! Each method is written once ([`Shade::shade`]), generic over [`Pixels`],
//! and monomorphised for each sink: [`DepthTested`] (the frame: depth test
//! with `<`, then 8-bit quantisation), [`Captured`] (the same, also keeping
//! the float intensity) and [`Intensities`] (every pixel, no depth test, the
//! float intensity before quantisation — what the error-bound tests read).

use glam::{DVec3, Vec3};
use segshade_raster::{Span, SpanTarget, quantize_levels, quantize_rgb, quantize_rgb_f64};

/// A sink for the pixels of one span, indexed from the span's start.
pub trait Pixels {
    /// Depth test for pixel `i`: whether the fragment at depth `z` is kept
    /// (if so its depth is recorded).
    fn test(&mut self, i: usize, z: f32) -> bool;
    /// Stores the `f32` intensity of pixel `i`.
    fn put(&mut self, i: usize, rgb: Vec3);
    /// Stores the `f64` intensity of pixel `i`.
    fn put_f64(&mut self, i: usize, rgb: DVec3);
    /// Stores pixel `i` given in 8-bit levels (intensity × 255), already in
    /// `[0, 255]` up to rounding: the fill between clamped endpoints.
    fn put_levels(&mut self, i: usize, levels: Vec3) {
        self.put(i, levels * (1.0 / 255.0));
    }
    /// The depth-tested linear fill of pixels `a..b` of `span`: pixel `a + t`
    /// gets `la + slope·t` levels ([`Pixels::put_levels`]). A sink may
    /// override it with a tighter loop that computes the same values.
    fn fill_levels(&mut self, span: &Span, a: usize, b: usize, la: Vec3, slope: Vec3) {
        for (t, i) in (a..b).enumerate() {
            if self.test(i, span.depth_at(i)) {
                self.put_levels(i, la + slope * t as f32);
            }
        }
    }
}

/// A method written once over any [`Pixels`] sink.
pub trait Shade {
    /// Shades the pixels of `span` into `px`.
    fn shade<P: Pixels>(&self, span: &Span, px: &mut P);
}

/// Shades a span into the frame, capturing intensities if the frame asks.
pub fn shade_target<M: Shade>(method: &M, span: &Span, target: SpanTarget<'_>) {
    let mut frame = DepthTested {
        color: target.color,
        depth: target.depth,
    };
    match target.intensity {
        None => method.shade(span, &mut frame),
        Some(intensity) => method.shade(span, &mut Captured { frame, intensity }),
    }
}

/// The float intensities of every pixel of `span` (no depth test).
pub fn intensities<M: Shade>(method: &M, span: &Span) -> Vec<DVec3> {
    let mut out = vec![DVec3::ZERO; span.len()];
    method.shade(span, &mut Intensities(&mut out));
    out
}

/// The frame's pixels of a span: depth-tested, quantised to RGBA8.
pub struct DepthTested<'a> {
    /// Colours of the span's pixels.
    pub color: &'a mut [u32],
    /// Depths of the span's pixels.
    pub depth: &'a mut [f32],
}

impl Pixels for DepthTested<'_> {
    #[inline]
    fn test(&mut self, i: usize, z: f32) -> bool {
        let keep = z < self.depth[i];
        if keep {
            self.depth[i] = z;
        }
        keep
    }
    #[inline]
    fn put(&mut self, i: usize, rgb: Vec3) {
        self.color[i] = quantize_rgb(rgb);
    }
    #[inline]
    fn put_f64(&mut self, i: usize, rgb: DVec3) {
        self.color[i] = quantize_rgb_f64(rgb);
    }
    #[inline]
    fn put_levels(&mut self, i: usize, levels: Vec3) {
        self.color[i] = quantize_levels(levels);
    }
    #[inline]
    fn fill_levels(&mut self, span: &Span, a: usize, b: usize, la: Vec3, slope: Vec3) {
        // The same values as the default, over slices instead of indices.
        let pixels = self.color[a..b].iter_mut().zip(&mut self.depth[a..b]);
        for (t, (c, d)) in pixels.enumerate() {
            let z = span.depth_at(a + t);
            if z < *d {
                *d = z;
                *c = quantize_levels(la + slope * t as f32);
            }
        }
    }
}

/// Like [`DepthTested`], also keeping each kept pixel's intensity (clamped to `[0, 1]`).
pub struct Captured<'a> {
    /// The span's pixels in the frame, tested and quantised as without capture.
    pub frame: DepthTested<'a>,
    /// Intensities of the span's pixels.
    pub intensity: &'a mut [Vec3],
}

impl Pixels for Captured<'_> {
    #[inline]
    fn test(&mut self, i: usize, z: f32) -> bool {
        self.frame.test(i, z)
    }
    #[inline]
    fn put(&mut self, i: usize, rgb: Vec3) {
        self.frame.put(i, rgb);
        self.intensity[i] = rgb.max(Vec3::ZERO).min(Vec3::ONE);
    }
    #[inline]
    fn put_f64(&mut self, i: usize, rgb: DVec3) {
        self.frame.put_f64(i, rgb);
        self.intensity[i] = rgb.max(DVec3::ZERO).min(DVec3::ONE).as_vec3();
    }
    #[inline]
    fn put_levels(&mut self, i: usize, levels: Vec3) {
        // Quantised from the levels themselves, as `DepthTested` does:
        // `levels · (1/255)` then `× 255` is not always `levels` again, and
        // capturing must not change the frame.
        self.frame.put_levels(i, levels);
        self.intensity[i] = (levels * (1.0 / 255.0)).max(Vec3::ZERO).min(Vec3::ONE);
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

/// Implements [`segshade_raster::SpanShader`] for a [`Shade`] method.
macro_rules! span_shader {
    ($t:ty, vertex_intensity = true) => {
        impl segshade_raster::SpanShader for $t {
            type Scratch = ();
            fn needs_vertex_intensity(&self) -> bool {
                true
            }
            fn light_vertex(&self, v: &segshade_raster::ScreenVertex) -> glam::Vec3 {
                <$t>::light_vertex(self, v)
            }
            fn shade_span(&self, span: &Span, target: segshade_raster::SpanTarget<'_>, _: &mut ()) {
                $crate::pixels::shade_target(self, span, target);
            }
        }
    };
    ($t:ty, vertex_intensity = false) => {
        impl segshade_raster::SpanShader for $t {
            type Scratch = ();
            fn shade_span(&self, span: &Span, target: segshade_raster::SpanTarget<'_>, _: &mut ()) {
                $crate::pixels::shade_target(self, span, target);
            }
        }
    };
}
pub(crate) use span_shader;
