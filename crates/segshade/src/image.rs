//! Images of frames and of their errors: an RGBA image type, PNG files, the
//! one colour ramp of every error heat map, and a colour bar to read it by.
//!
//! An error map ([`error_map`]) colours each pixel by the largest channel
//! error of a frame against a reference, in 8-bit levels, on a logarithmic
//! scale: the ramp covers [`OCTAVES`] octaves below a chosen `scale`, so that
//! with `scale = 64` it runs from 1 level to 64 levels and above. Exactly zero
//! error is black ([`ZERO`]), distinct from the ramp's darkest colour, and
//! pixels the reference does not cover are grey ([`UNCOVERED`]).
//! [`with_colour_bar`] appends a legend strip, its ticks labelled with their
//! levels in a small built-in bitmap font, so that an error map can be read
//! on its own.
//!
//! ```
//! use segshade::{Backend, Figure, Method, Scene, image, render};
//! let scene = Scene::new(&Figure::Sphere.mesh(200), 64, 32.0).unwrap();
//! let exact = render(&scene, Method::Exact, Backend::Scalar, &segshade::RenderOptions::default()).unwrap();
//! let hybrid = render(&scene, Method::Hybrid(8), Backend::Scalar, &segshade::RenderOptions::default()).unwrap();
//! let map = image::error_map_with_bar(&hybrid, &exact, 64.0);
//! assert_eq!(map.width, 160); // widened to fit the colour bar's labels
//! assert!(map.height > 64);
//! ```

use std::io::BufWriter;
use std::path::Path;

use crate::Frame;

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

    /// Fills the `w × h` rectangle at `(x, y)`, clipped to the image.
    pub fn fill_rect(&mut self, x: u32, y: u32, w: u32, h: u32, rgba: [u8; 4]) {
        for j in y..y.saturating_add(h).min(self.height) {
            for i in x..x.saturating_add(w).min(self.width) {
                self.set(i, j, rgba);
            }
        }
    }

    /// Copies `src` into this image with its top-left corner at `(x, y)`,
    /// clipped to the image.
    pub fn paste(&mut self, src: &Rgba, x: u32, y: u32) {
        for j in 0..src.height.min(self.height.saturating_sub(y)) {
            for i in 0..src.width.min(self.width.saturating_sub(x)) {
                self.set(x + i, y + j, src.get(i, j));
            }
        }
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

    /// Writes the image as a PNG file ([`write_png`]).
    pub fn write_png(&self, path: &Path) -> Result<(), String> {
        write_png(path, self.width, self.height, &self.data)
    }
}

/// Writes `width × height` RGBA bytes (row-major, e.g. [`Frame::rgba8`]) as
/// an 8-bit PNG file. Every error names the path.
pub fn write_png(path: &Path, width: u32, height: u32, rgba: &[u8]) -> Result<(), String> {
    let fail = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let expected = width as usize * height as usize * 4;
    if rgba.len() != expected {
        return Err(fail(&format!(
            "{} bytes of pixels for a {width}×{height} RGBA image (expected {expected})",
            rgba.len()
        )));
    }
    let file = std::fs::File::create(path).map_err(|e| fail(&e))?;
    let mut enc = png::Encoder::new(BufWriter::new(file), width, height);
    enc.set_color(png::ColorType::Rgba);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_compression(png::Compression::High);
    let mut w = enc.write_header().map_err(|e| fail(&e))?;
    w.write_image_data(rgba).map_err(|e| fail(&e))?;
    w.finish().map_err(|e| fail(&e))
}

/// Reads an 8-bit RGB or RGBA PNG file (as [`write_png`] and plotters'
/// bitmap charts write them) into an RGBA image. Every error names the path.
pub fn read_png(path: &Path) -> Result<Rgba, String> {
    let fail = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let file = std::fs::File::open(path).map_err(|e| fail(&e))?;
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .map_err(|e| fail(&e))?;
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| fail(&"the image is too large to decode"))?;
    let mut buf = vec![0; size];
    let info = reader.next_frame(&mut buf).map_err(|e| fail(&e))?;
    if info.bit_depth != png::BitDepth::Eight {
        return Err(fail(&format!(
            "bit depth {:?} (expected 8)",
            info.bit_depth
        )));
    }
    let pixels = info.width as usize * info.height as usize;
    let data = match info.color_type {
        png::ColorType::Rgba => buf[..pixels * 4].to_vec(),
        png::ColorType::Rgb => buf[..pixels * 3]
            .chunks_exact(3)
            .flat_map(|p| [p[0], p[1], p[2], 255])
            .collect(),
        c => return Err(fail(&format!("colour type {c:?} (expected RGB or RGBA)"))),
    };
    Ok(Rgba {
        width: info.width,
        height: info.height,
        data,
    })
}

/// The colour of pixels that the reference does not cover: a neutral grey,
/// which no colour of the ramp comes close to (they are all saturated).
pub const UNCOVERED: [u8; 4] = [118, 118, 118, 255];

/// The colour of exactly zero error: black, darker than the ramp's darkest
/// colour ([`ramp`]`(0)`, a deep violet).
pub const ZERO: [u8; 4] = [0, 0, 0, 255];

/// How many octaves the ramp spans below an error map's scale: with
/// `scale = 64` levels the ramp runs from 1 level to 64 levels.
pub const OCTAVES: u32 = 6;

/// The ramp's stops, equally spaced: samples of matplotlib's perceptually
/// uniform "inferno" colour map (public domain, CC0) at entries 32, 48, …,
/// 240 and 255 of its 256. Its lightness rises monotonically from a deep
/// violet through red and orange to pale yellow, so the ramp also reads in
/// grey and to most colour-blind readers; its first eighth (near black) is
/// left out so that the smallest error differs from [`ZERO`].
const STOPS: [[u8; 3]; 15] = [
    [33, 12, 74],
    [61, 9, 101],
    [87, 16, 110],
    [113, 25, 110],
    [138, 34, 106],
    [163, 44, 97],
    [188, 55, 84],
    [210, 70, 68],
    [228, 90, 49],
    [241, 115, 29],
    [249, 142, 9],
    [252, 172, 17],
    [249, 203, 53],
    [242, 234, 105],
    [252, 255, 164],
];

/// The ramp's colour at `t ∈ [0, 1]` (clamped), interpolated linearly
/// between its stops: deep violet at 0, pale yellow at 1. NaN counts as off
/// the scale (1): an undefined error must not look like a small one.
pub fn ramp(t: f64) -> [u8; 4] {
    let t = if t.is_nan() { 1.0 } else { t.clamp(0.0, 1.0) };
    let x = t * (STOPS.len() - 1) as f64;
    let k = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - k as f64;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    let c = |i: usize| (a[i] as f64 + (b[i] as f64 - a[i] as f64) * f).round() as u8;
    [c(0), c(1), c(2), 255]
}

/// Where an error of `e` levels falls on the ramp of an error map of scale
/// `scale` levels: 0 at `scale / 2^OCTAVES` and below, 1 at `scale` and
/// above, linear in `log2 e` between. NaN and infinite errors give 1.
pub fn ramp_position(e: f64, scale: f64) -> f64 {
    if e.is_nan() {
        return 1.0;
    }
    let t = ((e / scale).log2() + OCTAVES as f64) / OCTAVES as f64;
    if t.is_nan() { 1.0 } else { t.clamp(0.0, 1.0) }
}

/// The colour of an error of `e` levels in an error map of scale `scale`:
/// [`ZERO`] for exactly 0, else the [`ramp`] at [`ramp_position`].
pub fn error_colour(e: f64, scale: f64) -> [u8; 4] {
    if e == 0.0 {
        ZERO
    } else {
        ramp(ramp_position(e, scale))
    }
}

/// Per pixel, the largest channel error of `frame` against `reference` in
/// 8-bit levels: from the float intensities when both frames kept them
/// (`RenderOptions::intensity`), else from the 8-bit colours. `None` where
/// either frame covers nothing. The frames must have the same size.
pub fn errors(frame: &Frame, reference: &Frame) -> Vec<Option<f64>> {
    assert_eq!(
        (frame.width, frame.height),
        (reference.width, reference.height),
        "frames of different sizes"
    );
    let floats = frame
        .intensity
        .as_deref()
        .zip(reference.intensity.as_deref());
    (0..reference.color.len())
        .map(|i| {
            if !reference.covered(i) || !frame.covered(i) {
                return None;
            }
            Some(match floats {
                Some((a, b)) => ((a[i] - b[i]).abs().max_element() as f64) * 255.0,
                None => {
                    let (a, b) = (
                        frame.color[i].to_le_bytes(),
                        reference.color[i].to_le_bytes(),
                    );
                    (0..3)
                        .map(|c| a[c].abs_diff(b[c]) as f64)
                        .fold(0.0, f64::max)
                }
            })
        })
        .collect()
}

/// The error heat map of `frame` against `reference` ([`errors`]): [`ZERO`]
/// where they agree exactly, the [`ramp`] from `scale / 2^OCTAVES` levels
/// to `scale` levels and above on a log scale, [`UNCOVERED`] where nothing
/// is drawn. A `scale` of 64 suits 8-bit errors (1 to ≥ 64 levels).
pub fn error_map(frame: &Frame, reference: &Frame, scale: f64) -> Rgba {
    let mut out = Rgba::filled(reference.width, reference.height, UNCOVERED);
    for (i, e) in errors(frame, reference).iter().enumerate() {
        if let Some(e) = e {
            let (x, y) = (i as u32 % reference.width, i as u32 / reference.width);
            out.set(x, y, error_colour(*e, scale));
        }
    }
    out
}

/// [`error_map`] with its colour bar appended ([`with_colour_bar`]).
pub fn error_map_with_bar(frame: &Frame, reference: &Frame, scale: f64) -> Rgba {
    with_colour_bar(&error_map(frame, reference, scale), scale)
}

/// The colour bar's background and text colours.
const PAPER: [u8; 4] = [255, 255, 255, 255];
const INK: [u8; 4] = [0, 0, 0, 255];

/// The narrowest colour bar, in glyph-scale units (pixels at scale 1).
const BAR_MIN_WIDTH: u32 = 160;

/// The glyph scale of a colour bar `width` pixels wide: 1, or 2 from 480
/// pixels on, so that labels stay readable beside large images.
fn glyph_scale(width: u32) -> u32 {
    if width >= 480 { 2 } else { 1 }
}

/// The height of the colour bar [`with_colour_bar`] appends to a map
/// `width` pixels wide.
pub fn colour_bar_height(width: u32) -> u32 {
    // gap, band, tick, gap, digits, gap
    glyph_scale(width) * (4 + 10 + 3 + 2 + GLYPH_H + 4)
}

/// The width of the image [`with_colour_bar`] returns for a map `width`
/// pixels wide: the map's, or the bar's narrowest if the map is narrower.
pub fn colour_bar_width(width: u32) -> u32 {
    width.max(BAR_MIN_WIDTH * glyph_scale(width))
}

/// A level as a tick label: `64`, `1`, `0.5`, `0.0625`.
fn level_label(v: f64) -> String {
    if v >= 1.0 && v.fract() == 0.0 {
        format!("{v:.0}")
    } else {
        let s = format!("{v:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// The colour bar of the ramp at scale `scale`, `width` pixels wide: on a
/// white strip, a black swatch labelled `0` (exactly zero error), then the
/// ramp from `scale / 2^OCTAVES` to `scale` levels with a tick at every
/// octave, labelled with its level (`+` after the top one: "and above")
/// wherever the label fits beside its neighbours. The strip is
/// [`colour_bar_height`] high.
pub fn colour_bar(width: u32, scale: f64) -> Rgba {
    let k = glyph_scale(width);
    let h = colour_bar_height(width);
    let mut bar = Rgba::filled(width, h, PAPER);
    let (band_y, band_h) = (4 * k, 10 * k);
    let tick_y = band_y + band_h;
    let text_y = tick_y + 5 * k;
    let margin = 4 * k;
    // The zero swatch, with a thin grey frame so that it reads on any page.
    let sw = 10 * k;
    bar.fill_rect(margin, band_y, sw, band_h, [160, 160, 160, 255]);
    bar.fill_rect(margin + 1, band_y + 1, sw - 2, band_h - 2, ZERO);
    let zero_w = text_width("0", k);
    draw_text(&mut bar, margin + (sw - zero_w) / 2, text_y, "0", k, INK);
    // The ramp, leaving room for the top label's overhang on the right.
    let top = format!("{}+", level_label(scale));
    let x0 = margin + sw + 8 * k;
    let x1 = width
        .saturating_sub(margin + text_width(&top, k) / 2)
        .max(x0 + 2);
    let span = x1 - x0;
    for x in x0..x1 {
        let t = (x - x0) as f64 / (span - 1).max(1) as f64;
        bar.fill_rect(x, band_y, 1, band_h, ramp(t));
    }
    // Ticks at every octave; labels placed top first, then upwards from the
    // bottom, skipping any that would touch one already placed.
    let tick_x = |j: u32| x0 + ((span - 1) as f64 * j as f64 / OCTAVES as f64).round() as u32;
    let mut placed: Vec<(u32, u32)> = vec![(margin, margin + sw)];
    let mut labels: Vec<(u32, String)> = Vec::new();
    let order = std::iter::once(OCTAVES).chain(0..OCTAVES);
    for j in order {
        let x = tick_x(j);
        bar.fill_rect(x.saturating_sub(k / 2), tick_y, k, 3 * k, INK);
        let v = scale * (2.0f64).powi(j as i32 - OCTAVES as i32);
        let text = if j == OCTAVES {
            top.clone()
        } else {
            level_label(v)
        };
        let w = text_width(&text, k);
        // The bottom label starts at its tick, clear of the zero swatch.
        let lx = if j == 0 { x } else { x.saturating_sub(w / 2) };
        let lx = lx.min(width.saturating_sub(w));
        let (a, b) = (lx, lx + w);
        let gap = 3 * k;
        if placed.iter().all(|&(c, d)| b + gap <= c || d + gap <= a) {
            placed.push((a, b));
            labels.push((lx, text));
        }
    }
    for (x, text) in labels {
        draw_text(&mut bar, x, text_y, &text, k, INK);
    }
    bar
}

/// `map` (an [`error_map`] of scale `scale`, possibly cropped or enlarged)
/// with its [`colour_bar`] appended below. A map narrower than the bar is
/// centred on a white background; the result is
/// [`colour_bar_width`]`(map.width)` wide and
/// `map.height + `[`colour_bar_height`] high.
pub fn with_colour_bar(map: &Rgba, scale: f64) -> Rgba {
    let w = colour_bar_width(map.width);
    let bar = colour_bar(w, scale);
    let mut out = Rgba::filled(w, map.height + bar.height, PAPER);
    out.paste(map, (w - map.width) / 2, 0);
    out.paste(&bar, 0, map.height);
    out
}

/// Glyph height of the built-in font, in pixels at scale 1.
const GLYPH_H: u32 = 7;
/// Glyph width; glyphs advance by one more.
const GLYPH_W: u32 = 5;

/// The built-in 5 × 7 font: each row's five bits, most significant on the
/// left. Only what tick labels need: digits, `.`, `+`, `-`.
fn glyph(c: char) -> Option<[u8; 7]> {
    Some(match c {
        '0' => [0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E],
        '1' => [0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E],
        '2' => [0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F],
        '3' => [0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E],
        '4' => [0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02],
        '5' => [0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E],
        '6' => [0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E],
        '7' => [0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08],
        '8' => [0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E],
        '9' => [0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C],
        '.' => [0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C],
        '+' => [0x00, 0x04, 0x04, 0x1F, 0x04, 0x04, 0x00],
        '-' => [0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00],
        _ => return None,
    })
}

/// The width of `text` in the built-in font at scale `k`; a narrow `.`
/// takes three columns, every other glyph six.
fn text_width(text: &str, k: u32) -> u32 {
    let w: u32 = text.chars().map(advance).sum();
    (w.saturating_sub(1)) * k
}

fn advance(c: char) -> u32 {
    if c == '.' { 3 } else { GLYPH_W + 1 }
}

/// Draws `text` with its top-left corner at `(x, y)`, clipped to the image.
/// Characters the font lacks are left blank.
fn draw_text(img: &mut Rgba, x: u32, y: u32, text: &str, k: u32, rgba: [u8; 4]) {
    let mut cx = x;
    for c in text.chars() {
        if let Some(rows) = glyph(c) {
            // `.` is drawn from its two middle columns.
            let shift = if c == '.' { 1 } else { 0 };
            for (r, bits) in rows.iter().enumerate() {
                for col in 0..GLYPH_W {
                    if bits >> (GLYPH_W - 1 - col) & 1 == 1 && col >= shift {
                        let px = cx + (col - shift) * k;
                        img.fill_rect(px, y + r as u32 * k, k, k, rgba);
                    }
                }
            }
        }
        cx += advance(c) * k;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Backend, Figure, Method, Scene, render};

    /// Relative luminance (Rec. 709 weights on the 8-bit values).
    fn lum(c: [u8; 4]) -> f64 {
        0.2126 * c[0] as f64 + 0.7152 * c[1] as f64 + 0.0722 * c[2] as f64
    }

    #[test]
    fn the_ramp_rises_in_brightness_and_zero_and_uncovered_stand_apart() {
        // Strictly brighter from stop to stop, never darker in between.
        let mut last = lum(ZERO);
        for k in 0..STOPS.len() {
            let l = lum(ramp(k as f64 / (STOPS.len() - 1) as f64));
            assert!(l > last, "stop {k}: {l} after {last}");
            last = l;
        }
        let mut last = lum(ZERO);
        for k in 0..=1000 {
            let l = lum(ramp(k as f64 / 1000.0));
            assert!(l >= last - 1.0, "{k}: {l} after {last}");
            last = l;
        }
        let dist = |a: [u8; 4], b: [u8; 4]| {
            (0..3)
                .map(|i| (a[i] as f64 - b[i] as f64).powi(2))
                .sum::<f64>()
                .sqrt()
        };
        assert!(dist(ZERO, ramp(0.0)) > 60.0);
        for k in 0..=100 {
            assert!(dist(UNCOVERED, ramp(k as f64 / 100.0)) > 60.0, "{k}");
        }
        assert!(dist(UNCOVERED, ZERO) > 60.0);
    }

    #[test]
    fn errors_are_placed_by_octaves_and_nan_is_off_the_scale() {
        assert_eq!(ramp_position(1.0, 64.0), 0.0);
        assert_eq!(ramp_position(0.25, 64.0), 0.0);
        assert_eq!(ramp_position(8.0, 64.0), 0.5);
        assert_eq!(ramp_position(64.0, 64.0), 1.0);
        assert_eq!(ramp_position(1000.0, 64.0), 1.0);
        assert_eq!(ramp_position(f64::NAN, 64.0), 1.0);
        assert_eq!(ramp_position(f64::INFINITY, 64.0), 1.0);
        assert_eq!(ramp(f64::NAN), ramp(1.0));
        assert_eq!(error_colour(f64::NAN, 8.0), ramp(1.0));
        assert_eq!(error_colour(0.0, 8.0), ZERO);
        assert_eq!(error_colour(1e-9, 8.0), ramp(0.0));
        assert_ne!(error_colour(2.0, 64.0), error_colour(4.0, 64.0));
    }

    #[test]
    fn an_error_map_tells_zero_error_from_uncovered_and_from_error() {
        let scene = Scene::new(&Figure::Sphere.mesh(200), 48, 32.0).unwrap();
        let exact = render(
            &scene,
            Method::Exact,
            Backend::Scalar,
            &crate::RenderOptions::default(),
        )
        .unwrap();
        let gouraud = render(
            &scene,
            Method::Gouraud,
            Backend::Scalar,
            &crate::RenderOptions::default(),
        )
        .unwrap();
        let same = error_map(&exact, &exact, 64.0);
        let diff = error_map(&gouraud, &exact, 64.0);
        let count = |m: &Rgba, c: [u8; 4]| m.data.chunks_exact(4).filter(|p| **p == c).count();
        let covered = (0..exact.color.len()).filter(|&i| exact.covered(i)).count();
        assert!(covered > 0 && covered < exact.color.len());
        assert_eq!(count(&same, ZERO), covered);
        assert_eq!(count(&same, UNCOVERED), exact.color.len() - covered);
        assert!(count(&diff, ZERO) < covered, "Gouraud errs somewhere");
        assert_eq!(count(&diff, UNCOVERED), exact.color.len() - covered);
    }

    #[test]
    fn the_colour_bar_has_its_size_and_the_ramps_colours() {
        for (w, h, scale) in [(320u32, 200u32, 64.0), (48, 48, 8.0), (1024, 64, 4.0)] {
            let map = Rgba::filled(w, h, UNCOVERED);
            let out = with_colour_bar(&map, scale);
            assert_eq!(out.width, colour_bar_width(w));
            assert!(out.width >= w && out.width >= 160);
            assert_eq!(out.height, h + colour_bar_height(w));
            // The map is pasted unchanged, centred.
            let dx = (out.width - w) / 2;
            assert_eq!(out.get(dx, 0), UNCOVERED);
            assert_eq!(out.get(dx + w - 1, h - 1), UNCOVERED);
            // The band holds both ends of the ramp, zero's swatch and ink.
            let k = glyph_scale(out.width);
            let y = h + 4 * k + 5 * k;
            let row: Vec<[u8; 4]> = (0..out.width).map(|x| out.get(x, y)).collect();
            assert!(row.contains(&ramp(0.0)), "{w}");
            assert!(row.contains(&ramp(1.0)), "{w}");
            assert!(row.contains(&ZERO));
            // Left to right the band only brightens, from ramp(0) to ramp(1).
            let a = row.iter().position(|c| *c == ramp(0.0)).unwrap();
            let b = row.iter().rposition(|c| *c == ramp(1.0)).unwrap();
            assert!(b > a + 100, "{w}: the ramp spans the bar");
            for x in a..b {
                assert!(lum(row[x + 1]) >= lum(row[x]) - 1.0, "{w}: {x}");
            }
            let text = (h + colour_bar_height(w) - (GLYPH_H + 4) * k)..out.height;
            let inked = text
                .flat_map(|y| (0..out.width).map(move |x| (x, y)))
                .filter(|&(x, y)| out.get(x, y) == INK)
                .count();
            assert!(inked > 20, "labels are drawn");
        }
    }

    #[test]
    fn labels_read_as_levels() {
        assert_eq!(level_label(64.0), "64");
        assert_eq!(level_label(1.0), "1");
        assert_eq!(level_label(0.5), "0.5");
        assert_eq!(level_label(0.0625), "0.0625");
        assert_eq!(text_width("64", 1), 11);
        assert_eq!(text_width("0.5", 2), 2 * (6 + 3 + 6 - 1));
        assert!("0123456789.+-".chars().all(|c| glyph(c).is_some()));
    }

    #[test]
    fn pngs_round_trip_and_errors_name_the_path() {
        let dir = std::env::temp_dir().join(format!("segshade-image-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut img = Rgba::filled(7, 5, [1, 2, 3, 255]);
        img.set(6, 4, [200, 100, 50, 128]);
        let path = dir.join("a.png");
        img.write_png(&path).unwrap();
        assert_eq!(read_png(&path).unwrap(), img);
        let bad = dir.join("no-such-dir").join("b.png");
        let e = img.write_png(&bad).unwrap_err();
        assert!(e.contains("no-such-dir"), "{e}");
        let e = write_png(&path, 8, 5, &img.data).unwrap_err();
        assert!(e.contains("a.png") && e.contains("expected"), "{e}");
        let e = read_png(&bad).unwrap_err();
        assert!(e.contains("no-such-dir"), "{e}");
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn crop_shrink_and_enlarge_keep_pixels() {
        let mut a = Rgba::filled(4, 4, [0, 0, 0, 255]);
        a.set(1, 2, [200, 100, 40, 255]);
        assert_eq!(a.crop(1, 2, 9, 9).get(0, 0), [200, 100, 40, 255]);
        assert_eq!(a.enlarge(3).get(4, 7), [200, 100, 40, 255]);
        assert_eq!(a.shrink(2).get(0, 1), [50, 25, 10, 255]);
        let mut b = Rgba::filled(3, 3, [9; 4]);
        b.paste(&a, 2, 2);
        assert_eq!(b.get(2, 2), [0, 0, 0, 255]);
        assert_eq!(b.get(1, 1), [9; 4]);
    }
}
