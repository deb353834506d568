//! Small RGBA images: frames, error heat maps, crops, montages and PNG files.

use std::io::BufWriter;
use std::path::Path;

use segshade::Frame;

/// An 8-bit RGBA image, row-major, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Rgba {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width × height × 4` bytes.
    pub data: Vec<u8>,
}

/// The colour of pixels that no triangle covers, in error maps: a dark
/// blue-grey, so that "no error" (black) and "nothing drawn" differ.
pub const UNCOVERED: [u8; 4] = [28, 34, 44, 255];

impl Rgba {
    /// An image filled with `rgba`.
    pub fn filled(width: u32, height: u32, rgba: [u8; 4]) -> Rgba {
        Rgba {
            width,
            height,
            data: rgba.repeat(width as usize * height as usize),
        }
    }

    /// The frame's colours.
    pub fn from_frame(frame: &Frame) -> Rgba {
        Rgba {
            width: frame.width,
            height: frame.height,
            data: frame.rgba8(),
        }
    }

    /// Pixel `(x, y)`.
    pub fn get(&self, x: u32, y: u32) -> [u8; 4] {
        let i = (y as usize * self.width as usize + x as usize) * 4;
        [
            self.data[i],
            self.data[i + 1],
            self.data[i + 2],
            self.data[i + 3],
        ]
    }

    /// Sets pixel `(x, y)`.
    pub fn set(&mut self, x: u32, y: u32, rgba: [u8; 4]) {
        let i = (y as usize * self.width as usize + x as usize) * 4;
        self.data[i..i + 4].copy_from_slice(&rgba);
    }

    /// The `w × h` region at `(x, y)`, clipped to the image.
    pub fn crop(&self, x: u32, y: u32, w: u32, h: u32) -> Rgba {
        let (w, h) = (
            w.min(self.width.saturating_sub(x)),
            h.min(self.height.saturating_sub(y)),
        );
        let mut out = Rgba::filled(w, h, [0; 4]);
        for j in 0..h {
            for i in 0..w {
                out.set(i, j, self.get(x + i, y + j));
            }
        }
        out
    }

    /// Each pixel repeated `k × k` times (for tiny images).
    pub fn enlarge(&self, k: u32) -> Rgba {
        let mut out = Rgba::filled(self.width * k, self.height * k, [0; 4]);
        for y in 0..out.height {
            for x in 0..out.width {
                out.set(x, y, self.get(x / k, y / k));
            }
        }
        out
    }

    /// The mean of each `k × k` block (for huge images).
    pub fn shrink(&self, k: u32) -> Rgba {
        let (w, h) = (self.width / k, self.height / k);
        let mut out = Rgba::filled(w, h, [0; 4]);
        for y in 0..h {
            for x in 0..w {
                let mut sum = [0u32; 4];
                for j in 0..k {
                    for i in 0..k {
                        let p = self.get(x * k + i, y * k + j);
                        for c in 0..4 {
                            sum[c] += p[c] as u32;
                        }
                    }
                }
                out.set(x, y, sum.map(|s| (s / (k * k)) as u8));
            }
        }
        out
    }

    /// Writes the image as a PNG file.
    pub fn write_png(&self, path: &Path) -> Result<(), String> {
        let fail = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
        let file = std::fs::File::create(path).map_err(|e| fail(&e))?;
        let mut enc = png::Encoder::new(BufWriter::new(file), self.width, self.height);
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::High);
        let mut w = enc.write_header().map_err(|e| fail(&e))?;
        w.write_image_data(&self.data).map_err(|e| fail(&e))?;
        w.finish().map_err(|e| fail(&e))
    }
}

/// The heat-map colour of `t ∈ [0, 1]`: black, violet, red, orange, pale
/// yellow (monotone in brightness, so it also reads in grey).
pub fn heat(t: f64) -> [u8; 4] {
    const STOPS: [[f64; 3]; 5] = [
        [0.0, 0.0, 0.0],
        [70.0, 20.0, 130.0],
        [200.0, 40.0, 70.0],
        [250.0, 150.0, 20.0],
        [255.0, 250.0, 200.0],
    ];
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) } * 4.0;
    let k = (t.floor() as usize).min(3);
    let f = t - k as f64;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    let c = |i: usize| (a[i] + (b[i] - a[i]) * f).round() as u8;
    [c(0), c(1), c(2), 255]
}

/// Per pixel, the largest channel error of `frame` against `truth` in
/// 8-bit levels: from the float intensities when both frames kept them,
/// else from the 8-bit colours. `None` where `truth` covers nothing.
pub fn errors(frame: &Frame, truth: &Frame) -> Vec<Option<f64>> {
    let floats = frame.intensity.as_deref().zip(truth.intensity.as_deref());
    (0..truth.color.len())
        .map(|i| {
            if !truth.covered(i) || !frame.covered(i) {
                return None;
            }
            Some(match floats {
                Some((a, b)) => ((a[i] - b[i]).abs().max_element() as f64) * 255.0,
                None => {
                    let (a, b) = (frame.color[i].to_le_bytes(), truth.color[i].to_le_bytes());
                    (0..3)
                        .map(|c| a[c].abs_diff(b[c]) as f64)
                        .fold(0.0, f64::max)
                }
            })
        })
        .collect()
}

/// The error heat map of `frame` against `truth`: black at 0, pale yellow
/// at `scale` levels and above, [`UNCOVERED`] where nothing is drawn.
pub fn error_map(frame: &Frame, truth: &Frame, scale: f64) -> Rgba {
    let e = errors(frame, truth);
    let mut out = Rgba::filled(truth.width, truth.height, UNCOVERED);
    for (i, e) in e.iter().enumerate() {
        if let Some(e) = e {
            let (x, y) = (i as u32 % truth.width, i as u32 / truth.width);
            out.set(x, y, heat(e / scale));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heat_is_monotone_in_brightness() {
        let lum = |c: [u8; 4]| 0.3 * c[0] as f64 + 0.59 * c[1] as f64 + 0.11 * c[2] as f64;
        let mut last = -1.0;
        for k in 0..=100 {
            let l = lum(heat(k as f64 / 100.0));
            assert!(l > last, "{k}: {l} after {last}");
            last = l;
        }
        assert_eq!(heat(f64::NAN), heat(0.0));
    }

    #[test]
    fn crop_shrink_and_enlarge_keep_pixels() {
        let mut a = Rgba::filled(4, 4, [0, 0, 0, 255]);
        a.set(1, 2, [200, 100, 40, 255]);
        assert_eq!(a.crop(1, 2, 9, 9).get(0, 0), [200, 100, 40, 255]);
        assert_eq!(a.enlarge(3).get(4, 7), [200, 100, 40, 255]);
        assert_eq!(a.shrink(2).get(0, 1), [50, 25, 10, 255]);
    }
}
