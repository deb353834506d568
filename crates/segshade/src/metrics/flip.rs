//! LDR-FLIP, a perceptual difference between two sRGB images
//! (docs/design.md §5).
//!
//! FLIP is defined in P. Andersson, J. Nilsson, T. Akenine-Möller,
//! M. Oskarsson, K. Åström and M. D. Fairchild, "FLIP: A Difference Evaluator
//! for Alternating Images", *Proc. ACM Comput. Graph. Interact. Tech.* 3(2),
//! High-Performance Graphics 2020. Its constants, its separable filters and
//! the order of its floating-point operations follow NVIDIA's reference
//! implementation (the `NVlabs/flip` repository, version 1.2 and later), so
//! that the two agree to the last bits of `f32` (checked against it, through
//! the `nv-flip` crate's bindings, in `crates/segshade/tests/flip_reference.rs`).
//!
//! Per pixel, FLIP is `ΔE_c^(1 − ΔE_f)` in `[0, 1]`:
//!
//! - **colour** `ΔE_c`: both images go from sRGB to linear RGB, to XYZ (D65)
//!   and to the opponent space YCxCz; each channel is filtered by the
//!   contrast sensitivity of the eye at the viewing distance (the paper's
//!   sums of Gaussians, one for the achromatic, one for the red–green and two
//!   for the blue–yellow channel, in degrees of visual angle: hence
//!   [`PixelsPerDegree`]); the filtered colour goes back to linear RGB,
//!   clamped to `[0, 1]`, and on to CIE L\*a\*b\*, where the Hunt effect
//!   scales a\* and b\* by `L*/100`; the HyAB distance
//!   `|ΔL*| + ‖(Δa*, Δb*)‖` between the images, raised to `q_c = 0.7`, is
//!   compressed to `[0, 1]`: linearly to `[0, p_t]` below `p_c · c_max`, and
//!   from there linearly to `(p_t, 1]`, with `p_c = 0.4`, `p_t = 0.95` and
//!   `c_max` the distance (to the power `q_c`) between pure green and pure
//!   blue.
//! - **features** `ΔE_f`: on the achromatic channel (linear luminance in
//!   `[0, 1]`), edges are the magnitude of the gradient of a Gaussian and
//!   points that of its second derivatives, with standard deviation
//!   `σ = ½ · 0.082°` (in pixels, `0.041 · ppd`) over `±⌈3σ⌉` pixels, the
//!   positive and negative weights of each derivative normalised to sum to
//!   `±1`; `ΔE_f = (max(|Δedge|, |Δpoint|) / √2)^q_f` with `q_f = 0.5`.
//!
//! Filters clamp at the image borders (the border pixel is repeated). The
//! mean of the per-pixel values over the whole image is the single figure
//! the paper recommends ([`mean`]); [`map`] keeps the values.
//!
//! The images are processed row by row, keeping only the rows the filters
//! reach (`2R + 1` rows of seven channels filtered along x, per image, with
//! `R = 10` pixels at the default distance), so the working memory is about
//! 1.3 KB per pixel of width, whatever the height ([`map`] adds 4 bytes per
//! pixel for the values).

use super::SizeMismatch;
use crate::Frame;

/// Pixels per degree of visual angle: the viewing distance, the size of
/// the display and its resolution in one number, which sets the scale of
/// FLIP's filters. Always within `[MIN, MAX]`.
#[derive(Clone, Copy, Debug, PartialEq, PartialOrd)]
pub struct PixelsPerDegree(f32);

impl PixelsPerDegree {
    /// FLIP's default, about 67.02: a 0.7 m wide monitor of 3840 pixels
    /// across, seen from 0.7 m (`0.7 · 3840 / 0.7 · π / 180`).
    pub const DEFAULT: PixelsPerDegree =
        PixelsPerDegree((3840.0 * std::f64::consts::PI / 180.0) as f32);
    /// The smallest value accepted: below about 2, the feature filter's
    /// taps beside its centre underflow `f32` and its normalisation divides
    /// zero by zero.
    pub const MIN: f32 = 2.0;
    /// The largest value accepted (a colour filter of 273 taps).
    pub const MAX: f32 = 1000.0;

    /// `ppd` if it is finite and within `[MIN, MAX]`.
    pub fn new(ppd: f32) -> Option<PixelsPerDegree> {
        (ppd.is_finite() && (Self::MIN..=Self::MAX).contains(&ppd)).then_some(Self(ppd))
    }

    /// The value for a display `width` metres wide with `resolution`
    /// pixels across, seen from `distance` metres, if within `[MIN, MAX]`.
    pub fn for_display(distance: f32, resolution: f32, width: f32) -> Option<PixelsPerDegree> {
        Self::new(distance * (resolution / width) * (std::f32::consts::PI / 180.0))
    }

    /// The value, in pixels per degree.
    pub fn get(self) -> f32 {
        self.0
    }
}

impl Default for PixelsPerDegree {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// An 8-bit sRGB image as FLIP reads it: a frame's colours (its alpha
/// ignored), or tightly packed RGB bytes, row-major from the top left.
#[derive(Clone, Copy, Debug)]
pub struct Image<'a> {
    width: u32,
    height: u32,
    pixels: Pixels<'a>,
}

#[derive(Clone, Copy, Debug)]
enum Pixels<'a> {
    /// A frame's packed colours, bytes R, G, B, A.
    Packed(&'a [u32]),
    /// R, G, B bytes.
    Rgb(&'a [u8]),
}

impl<'a> Image<'a> {
    /// A frame's colours, read as sRGB (as a PNG viewer shows them).
    pub fn from_frame(frame: &'a Frame) -> Image<'a> {
        Image {
            width: frame.width,
            height: frame.height,
            pixels: Pixels::Packed(&frame.color),
        }
    }

    /// `width × height` RGB pixels, 3 bytes each, row-major; `None` unless
    /// `data` holds exactly that many bytes.
    pub fn from_rgb8(width: u32, height: u32, data: &'a [u8]) -> Option<Image<'a>> {
        let n = (width as usize)
            .checked_mul(height as usize)?
            .checked_mul(3)?;
        (data.len() == n).then_some(Image {
            width,
            height,
            pixels: Pixels::Rgb(data),
        })
    }

    /// Width and height in pixels.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// Pixel `x` of row `y` as R, G, B bytes.
    fn rgb(&self, x: usize, y: usize) -> [u8; 3] {
        let i = y * self.width as usize + x;
        match self.pixels {
            Pixels::Packed(c) => {
                let [r, g, b, _] = c[i].to_le_bytes();
                [r, g, b]
            }
            Pixels::Rgb(d) => [d[3 * i], d[3 * i + 1], d[3 * i + 2]],
        }
    }
}

impl<'a> From<&'a Frame> for Image<'a> {
    fn from(frame: &'a Frame) -> Image<'a> {
        Image::from_frame(frame)
    }
}

/// FLIP's per-pixel values, row-major, each in `[0, 1]`.
#[derive(Clone, Debug, PartialEq)]
pub struct FlipMap {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width × height` values.
    pub values: Vec<f32>,
    /// Their mean ([`mean`]'s value).
    pub mean: f64,
}

/// The mean FLIP of `test` against `reference` over the whole image (0 for
/// an empty one), seen at `ppd`; [`SizeMismatch`] when their sizes differ.
///
/// FLIP is symmetric in its two images up to rounding; the reference's
/// role is a convention.
///
/// ```
/// use segshade::metrics::flip::{self, Image, PixelsPerDegree};
/// let grey = [128u8; 3 * 16 * 16];
/// let a = Image::from_rgb8(16, 16, &grey).unwrap();
/// assert_eq!(flip::mean(a, a, PixelsPerDegree::DEFAULT)?, 0.0);
/// # Ok::<(), segshade::metrics::SizeMismatch>(())
/// ```
pub fn mean<'t, 'r>(
    test: impl Into<Image<'t>>,
    reference: impl Into<Image<'r>>,
    ppd: PixelsPerDegree,
) -> Result<f64, SizeMismatch> {
    run(test.into(), reference.into(), ppd, None)
}

/// FLIP of `test` against `reference` per pixel, with its mean, seen at
/// `ppd`; [`SizeMismatch`] when their sizes differ.
pub fn map<'t, 'r>(
    test: impl Into<Image<'t>>,
    reference: impl Into<Image<'r>>,
    ppd: PixelsPerDegree,
) -> Result<FlipMap, SizeMismatch> {
    let (test, reference) = (test.into(), reference.into());
    let mut values = Vec::with_capacity(test.width as usize * test.height as usize);
    let mean = run(test, reference, ppd, Some(&mut values))?;
    Ok(FlipMap {
        width: test.width,
        height: test.height,
        values,
        mean,
    })
}

// ---------------------------------------------------------------------------
// Constants of the paper (and of the reference implementation).

/// Exponent of the colour distance, `q_c`.
const QC: f32 = 0.7;
/// Share of `c_max` below which distances are compressed to `[0, p_t]`, `p_c`.
const PC: f32 = 0.4;
/// The value at the knee of the compression, `p_t`.
const PT: f32 = 0.95;
/// Width of the feature detectors, in degrees, `w`.
const GW: f32 = 0.082;
/// Exponent of the feature difference, `q_f`.
const QF: f32 = 0.5;

/// The contrast sensitivity filters: `a · √(π/b) · exp(−π² x² / b)` per
/// Gaussian, `x` in degrees; the achromatic and red–green channels have one
/// Gaussian each, blue–yellow two.
const A_Y: f32 = 1.0;
const B_Y: f32 = 0.0047;
const A_CX: f32 = 1.0;
const B_CX: f32 = 0.0053;
const A_CZ1: f32 = 34.1;
const B_CZ1: f32 = 0.04;
const A_CZ2: f32 = 13.5;
const B_CZ2: f32 = 0.025;
/// The largest `b` of the filters' Gaussians, which sets their radius
/// (the reference also counts the unused second Gaussians of the achromatic
/// and red–green channels, `b = 10⁻⁵`, which never win).
const B_MAX: f32 = 0.04;

// The colour constants are written with the nine significant digits the
// reference implementation publishes (nine digits name an `f32` exactly),
// more than the shortest spelling of the same `f32`.

/// The D65 white point in XYZ and its reciprocal.
#[allow(clippy::excessive_precision)]
const WHITE: [f32; 3] = [0.950428545, 1.000000000, 1.088900371];
#[allow(clippy::excessive_precision)]
const INV_WHITE: [f32; 3] = [1.052156925, 1.000000000, 0.918357670];

/// Linear sRGB to XYZ (D65), as exact ratios.
const RGB_TO_XYZ: [[f32; 3]; 3] = [
    [
        10_135_552.0 / 24_577_794.0,
        8_788_810.0 / 24_577_794.0,
        4_435_075.0 / 24_577_794.0,
    ],
    [
        2_613_072.0 / 12_288_897.0,
        8_788_810.0 / 12_288_897.0,
        887_015.0 / 12_288_897.0,
    ],
    [
        1_425_312.0 / 73_733_382.0,
        8_788_810.0 / 73_733_382.0,
        70_074_185.0 / 73_733_382.0,
    ],
];

/// XYZ (D65) to linear sRGB.
#[allow(clippy::excessive_precision)]
const XYZ_TO_RGB: [[f32; 3]; 3] = [
    [3.241003275, -1.537398934, -0.498615861],
    [-0.969224334, 1.875930071, 0.041554224],
    [0.055639423, -0.204011202, 1.057148933],
];

fn mat(m: &[[f32; 3]; 3], v: [f32; 3]) -> [f32; 3] {
    m.map(|r| r[0] * v[0] + r[1] * v[1] + r[2] * v[2])
}

/// The sRGB transfer function inverted: an sRGB value in `[0, 1]` to linear.
fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// XYZ to YCxCz (the linear opponent space of the paper).
fn xyz_to_ycxcz(v: [f32; 3]) -> [f32; 3] {
    let (x, y, z) = (
        v[0] * INV_WHITE[0],
        v[1] * INV_WHITE[1],
        v[2] * INV_WHITE[2],
    );
    [116.0 * y - 16.0, 500.0 * (x - y), 200.0 * (y - z)]
}

/// YCxCz back to XYZ.
fn ycxcz_to_xyz(v: [f32; 3]) -> [f32; 3] {
    let y = (v[0] + 16.0) / 116.0;
    let (cx, cz) = (v[1] / 500.0, v[2] / 200.0);
    [(y + cx) * WHITE[0], y * WHITE[1], (y - cz) * WHITE[2]]
}

/// XYZ to CIE L\*a\*b\* (D65).
fn xyz_to_lab(v: [f32; 3]) -> [f32; 3] {
    let delta = 6.0f32 / 29.0;
    let delta2 = delta * delta;
    let delta3 = delta * delta2;
    let slope = 1.0 / (3.0 * delta2);
    let f = |t: f32| {
        if t > delta3 {
            t.powf(1.0 / 3.0)
        } else {
            slope * t + 4.0 / 29.0
        }
    };
    let (x, y, z) = (
        f(v[0] * INV_WHITE[0]),
        f(v[1] * INV_WHITE[1]),
        f(v[2] * INV_WHITE[2]),
    );
    [116.0 * y - 16.0, 500.0 * (x - y), 200.0 * (y - z)]
}

/// The Hunt effect: chroma scaled by `L*/100`.
fn hunt(lab: [f32; 3]) -> [f32; 3] {
    let k = 0.01 * lab[0];
    [lab[0], k * lab[1], k * lab[2]]
}

/// HyAB: city-block distance in lightness, Euclidean in chroma.
fn hyab(p: [f32; 3], q: [f32; 3]) -> f32 {
    let (da, db) = (p[1] - q[1], p[2] - q[2]);
    (p[0] - q[0]).abs() + (da * da + db * db).sqrt()
}

/// `c_max`: the distance, to the power `q_c`, between pure green and pure blue.
fn cmax() -> f32 {
    let lab = |rgb| hunt(xyz_to_lab(mat(&RGB_TO_XYZ, rgb)));
    hyab(lab([0.0, 1.0, 0.0]), lab([0.0, 0.0, 1.0])).powf(QC)
}

// ---------------------------------------------------------------------------
// Filters.

/// The one-dimensional filters, each of `2r + 1` taps from `−r` to `r`.
struct Filters {
    /// Radius of the colour filters.
    rs: usize,
    /// Achromatic, red–green, and the two blue–yellow colour filters. The
    /// blue–yellow Gaussians are separated one by one: each 1-D filter is
    /// the square root of its 2-D Gaussian's weight, and both are divided
    /// by the root of the sum of their squared sums, so that the 2-D sum of
    /// the two separable filters sums to 1.
    y: Vec<f32>,
    cx: Vec<f32>,
    cz1: Vec<f32>,
    cz2: Vec<f32>,
    /// Radius of the feature filters.
    rf: usize,
    /// Gaussian, first and second derivative.
    g: Vec<f32>,
    dg: Vec<f32>,
    ddg: Vec<f32>,
}

impl Filters {
    fn new(ppd: f32) -> Filters {
        let pi = std::f32::consts::PI;
        let pi2 = pi * pi;
        let rs = (3.0 * (B_MAX / (2.0 * pi2)).sqrt() * ppd).ceil() as usize;
        let dx = 1.0 / ppd;
        let x2 = |i: usize| {
            let x = (i as f32 - rs as f32) * dx;
            x * x
        };
        let gauss = |x2: f32, a: f32, b: f32| a * (pi / b).sqrt() * (-pi2 * x2 / b).exp();
        let root = |x2: f32, a: f32, b: f32| (a * (pi / b).sqrt()).sqrt() * (-pi2 * x2 / b).exp();
        let taps = 2 * rs + 1;
        let mut y: Vec<f32> = (0..taps).map(|i| gauss(x2(i), A_Y, B_Y)).collect();
        let mut cx: Vec<f32> = (0..taps).map(|i| gauss(x2(i), A_CX, B_CX)).collect();
        let mut cz1: Vec<f32> = (0..taps).map(|i| root(x2(i), A_CZ1, B_CZ1)).collect();
        let mut cz2: Vec<f32> = (0..taps).map(|i| root(x2(i), A_CZ2, B_CZ2)).collect();
        let sum = |v: &[f32]| v.iter().fold(0.0f32, |s, &w| s + w);
        let (ky, kcx) = (1.0 / sum(&y), 1.0 / sum(&cx));
        let (s1, s2) = (sum(&cz1), sum(&cz2));
        let kcz = 1.0 / (s1 * s1 + s2 * s2).sqrt();
        y.iter_mut().for_each(|w| *w *= ky);
        cx.iter_mut().for_each(|w| *w *= kcx);
        cz1.iter_mut().for_each(|w| *w *= kcz);
        cz2.iter_mut().for_each(|w| *w *= kcz);

        let sigma = 0.5 * GW * ppd;
        let rf = (3.0 * sigma).ceil() as usize;
        let taps = 2 * rf + 1;
        let (mut g, mut dg, mut ddg) = (vec![0.0; taps], vec![0.0; taps], vec![0.0; taps]);
        let (mut gs, mut dpos, mut dneg, mut ddpos, mut ddneg) = (0.0f32, 0.0f32, 0.0, 0.0, 0.0);
        for i in 0..taps {
            let x = i as f32 - rf as f32;
            let gi = (-(x * x) / (2.0 * sigma * sigma)).exp();
            let di = -x * gi;
            let ddi = (x * x / (sigma * sigma) - 1.0) * gi;
            gs += gi;
            if di > 0.0 {
                dpos += di;
            } else {
                dneg -= di;
            }
            if ddi > 0.0 {
                ddpos += ddi;
            } else {
                ddneg -= ddi;
            }
            (g[i], dg[i], ddg[i]) = (gi, di, ddi);
        }
        // The Gaussian sums to 1, each derivative's positive weights to 1
        // and its negative ones to −1.
        for i in 0..taps {
            g[i] /= gs;
            dg[i] /= if dg[i] > 0.0 { dpos } else { dneg };
            ddg[i] /= if ddg[i] > 0.0 { ddpos } else { ddneg };
        }
        Filters {
            rs,
            y,
            cx,
            cz1,
            cz2,
            rf,
            g,
            dg,
            ddg,
        }
    }
}

// ---------------------------------------------------------------------------
// The row pipeline.

/// The channels filtered along x, per image and row: four colour channels
/// (achromatic, red–green, blue–yellow by its two filters), then the
/// achromatic feature channel by the first and second derivative and the
/// Gaussian.
const CHANNELS: usize = 7;

/// Accumulates `Σ_t w[t] · src[x + t]` into `out[x]` for every `x`, taps in
/// order (so each output has the same sum, term by term, as a loop over
/// taps per pixel).
fn convolve(out: &mut [f32], src: &[f32], w: &[f32]) {
    out.fill(0.0);
    for (t, &wt) in w.iter().enumerate() {
        for (o, &s) in out.iter_mut().zip(&src[t..]) {
            *o += wt * s;
        }
    }
}

/// One image's rows as they pass through the filters.
struct Rows {
    /// YCxCz of the current row, each channel padded by `pad` border
    /// copies on both sides; then the normalised luminance, padded alike.
    padded: [Vec<f32>; 4],
    /// `2R + 1` rows of the channels filtered along x: row `j` in slot
    /// `j mod (2R + 1)`, channel `c` at `[c · width..(c + 1) · width]`.
    ring: Vec<Vec<f32>>,
}

impl Rows {
    fn new(width: usize, pad: usize, slots: usize) -> Rows {
        Rows {
            padded: std::array::from_fn(|_| vec![0.0; width + 2 * pad]),
            ring: (0..slots).map(|_| vec![0.0; CHANNELS * width]).collect(),
        }
    }

    /// Converts row `y` of `img` and filters it along x into its slot.
    fn push(&mut self, img: &Image<'_>, y: usize, f: &Filters, lut: &[f32; 256], pad: usize) {
        let w = img.width as usize;
        for x in 0..w {
            let [r, g, b] = img.rgb(x, y).map(|c| lut[c as usize]);
            let [l, cx, cz] = xyz_to_ycxcz(mat(&RGB_TO_XYZ, [r, g, b]));
            // The achromatic channel for the features: luminance, in [0, 1].
            let grey = l * (1.0 / 116.0) + 16.0 / 116.0;
            for (p, v) in self.padded.iter_mut().zip([l, cx, cz, grey]) {
                p[pad + x] = v;
            }
        }
        for p in &mut self.padded {
            let (first, last) = (p[pad], p[pad + w - 1]);
            p[..pad].fill(first);
            p[pad + w..].fill(last);
        }
        let n = self.ring.len();
        let slot = &mut self.ring[y % n];
        let mut out = slot.chunks_exact_mut(w);
        let (c, f0) = (pad - f.rs, pad - f.rf);
        let p = &self.padded;
        for (src, taps) in [
            (&p[0][c..], &f.y),
            (&p[1][c..], &f.cx),
            (&p[2][c..], &f.cz1),
            (&p[2][c..], &f.cz2),
            (&p[3][f0..], &f.dg),
            (&p[3][f0..], &f.ddg),
            (&p[3][f0..], &f.g),
        ] {
            convolve(out.next().expect("seven channels"), src, taps);
        }
    }
}

/// `out[x] += w · src[x]`.
fn axpy(out: &mut [f32], w: f32, src: &[f32]) {
    for (o, &s) in out.iter_mut().zip(src) {
        *o += w * s;
    }
}

/// The colour after the contrast sensitivity filters, from filtered
/// YCxCz, as Hunt-adjusted L\*a\*b\*.
fn filtered_lab(y: f32, cx: f32, cz: f32) -> [f32; 3] {
    let rgb = mat(&XYZ_TO_RGB, ycxcz_to_xyz([y, cx, cz])).map(|c| c.clamp(0.0, 1.0));
    hunt(xyz_to_lab(mat(&RGB_TO_XYZ, rgb)))
}

/// FLIP of `test` against `reference`: the mean, and the values into `map`
/// when given.
fn run(
    test: Image<'_>,
    reference: Image<'_>,
    ppd: PixelsPerDegree,
    mut map: Option<&mut Vec<f32>>,
) -> Result<f64, SizeMismatch> {
    if test.size() != reference.size() {
        return Err(SizeMismatch {
            frame: test.size(),
            reference: reference.size(),
        });
    }
    let (w, h) = (test.width as usize, test.height as usize);
    if w == 0 || h == 0 {
        return Ok(0.0);
    }
    let f = Filters::new(ppd.get());
    let lut: [f32; 256] = std::array::from_fn(|i| srgb_to_linear(i as f32 / 255.0));
    let cmax = cmax();
    let pccmax = PC * cmax;
    let half = 1.0 / 2f32.sqrt();
    let pad = f.rs.max(f.rf);
    let slots = 2 * pad + 1;
    let images = [reference, test];
    let mut rows = [Rows::new(w, pad, slots), Rows::new(w, pad, slots)];
    // Per image, the channels filtered along y: the colour channels (Y, Cx,
    // and Cz by its two filters), then the first and second x-derivatives
    // and the first and second y-derivatives of the luminance.
    let mut acc: [[Vec<f32>; 8]; 2] =
        std::array::from_fn(|_| std::array::from_fn(|_| vec![0.0; w]));
    let mut pushed = 0;
    let mut total = 0.0f64;
    for y in 0..h {
        while pushed <= (y + pad).min(h - 1) {
            for (r, img) in rows.iter_mut().zip(&images) {
                r.push(img, pushed, &f, &lut, pad);
            }
            pushed += 1;
        }
        let at = |t: usize, r: usize| (y + t).saturating_sub(r).min(h - 1) % slots;
        for (a, r) in acc.iter_mut().zip(&rows) {
            a.iter_mut().for_each(|v| v.fill(0.0));
            for t in 0..2 * f.rs + 1 {
                let s = &r.ring[at(t, f.rs)];
                axpy(&mut a[0], f.y[t], &s[..w]);
                axpy(&mut a[1], f.cx[t], &s[w..2 * w]);
                axpy(&mut a[2], f.cz1[t], &s[2 * w..3 * w]);
                axpy(&mut a[3], f.cz2[t], &s[3 * w..4 * w]);
            }
            for t in 0..2 * f.rf + 1 {
                let s = &r.ring[at(t, f.rf)];
                axpy(&mut a[4], f.g[t], &s[4 * w..5 * w]);
                axpy(&mut a[5], f.g[t], &s[5 * w..6 * w]);
                axpy(&mut a[6], f.dg[t], &s[6 * w..]);
                axpy(&mut a[7], f.ddg[t], &s[6 * w..]);
            }
        }
        let [r, t] = &acc;
        let mut row = 0.0f64;
        for x in 0..w {
            let lr = filtered_lab(r[0][x], r[1][x], r[2][x] + r[3][x]);
            let lt = filtered_lab(t[0][x], t[1][x], t[2][x] + t[3][x]);
            let d = hyab(lr, lt).powf(QC);
            let colour = if d < pccmax {
                d * (PT / pccmax)
            } else {
                PT + ((d - pccmax) / (cmax - pccmax)) * (1.0 - PT)
            };
            let edge = |a: &[Vec<f32>; 8]| (a[4][x] * a[4][x] + a[6][x] * a[6][x]).sqrt();
            let point = |a: &[Vec<f32>; 8]| (a[5][x] * a[5][x] + a[7][x] * a[7][x]).sqrt();
            let de = (edge(r) - edge(t)).abs();
            let dp = (point(r) - point(t)).abs();
            let feature = (half * de.max(dp)).powf(QF);
            let v = colour.powf(1.0 - feature);
            row += v as f64;
            if let Some(m) = map.as_deref_mut() {
                m.push(v);
            }
        }
        total += row;
    }
    Ok(total / (w * h) as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_distance_is_flips() {
        let d = PixelsPerDegree::DEFAULT.get();
        assert!((d - 67.020_64).abs() < 1e-4, "{d}");
        assert_eq!(PixelsPerDegree::default(), PixelsPerDegree::DEFAULT);
        let m = PixelsPerDegree::for_display(0.7, 3840.0, 0.7)
            .unwrap()
            .get();
        assert!((m - d).abs() < 1e-4, "{m}");
    }

    #[test]
    fn distances_outside_the_range_are_refused() {
        for p in [f32::NAN, f32::INFINITY, -1.0, 0.0, 1.9, 1000.5] {
            assert_eq!(PixelsPerDegree::new(p), None, "{p}");
        }
        for p in [PixelsPerDegree::MIN, 67.0, PixelsPerDegree::MAX] {
            assert_eq!(PixelsPerDegree::new(p).map(|p| p.get()), Some(p));
        }
    }

    #[test]
    fn the_filters_have_the_papers_sizes_and_sums() {
        // At 67.02 ppd: colour radius ⌈3 · √(0.04 / 2π²) · ppd⌉ = 10,
        // feature radius ⌈3 · 0.041 · ppd⌉ = 9.
        let f = Filters::new(PixelsPerDegree::DEFAULT.get());
        assert_eq!((f.rs, f.rf), (10, 9));
        let sum = |v: &[f32]| v.iter().map(|&w| w as f64).sum::<f64>();
        for v in [&f.y, &f.cx, &f.g] {
            assert!((sum(v) - 1.0).abs() < 1e-6);
        }
        let (s1, s2) = (sum(&f.cz1), sum(&f.cz2));
        assert!((s1 * s1 + s2 * s2 - 1.0).abs() < 1e-6);
        for v in [&f.dg, &f.ddg] {
            let pos: f64 = v.iter().filter(|&&w| w > 0.0).map(|&w| w as f64).sum();
            let neg: f64 = v.iter().filter(|&&w| w < 0.0).map(|&w| w as f64).sum();
            assert!((pos - 1.0).abs() < 1e-6 && (neg + 1.0).abs() < 1e-6);
        }
        // c_max: HyAB between Hunt-adjusted green and blue, to the power 0.7.
        // (About 41.28; the agreement with the reference implementation is
        // tested in tests/flip_reference.rs.)
        assert!((cmax() - 41.276).abs() < 1e-3, "{}", cmax());
    }

    #[test]
    fn sizes_and_lengths_are_checked() {
        let px = [0u8; 12];
        assert!(Image::from_rgb8(2, 2, &px).is_some());
        assert!(Image::from_rgb8(2, 3, &px).is_none());
        assert!(Image::from_rgb8(u32::MAX, u32::MAX, &px).is_none());
        let (a, b) = (Frame::new(3, 2), Frame::new(2, 3));
        let e = mean(&a, &b, PixelsPerDegree::DEFAULT).unwrap_err();
        assert_eq!((e.frame, e.reference), ((3, 2), (2, 3)));
        let empty = Frame::new(0, 0);
        assert_eq!(mean(&empty, &empty, PixelsPerDegree::DEFAULT), Ok(0.0));
    }

    #[test]
    fn flip_is_zero_on_identical_images_and_grows_with_a_difference() {
        let grey = vec![128u8; 3 * 40 * 30];
        let img = Image::from_rgb8(40, 30, &grey).unwrap();
        let ppd = PixelsPerDegree::DEFAULT;
        assert_eq!(mean(img, img, ppd), Ok(0.0));
        let mut last = 0.0;
        for d in [1u8, 4, 16, 64] {
            let lighter = vec![128 + d; 3 * 40 * 30];
            let m = map(Image::from_rgb8(40, 30, &lighter).unwrap(), img, ppd).unwrap();
            assert!(m.mean > last, "+{d}: {}", m.mean);
            assert!(m.values.iter().all(|v| (0.0..=1.0).contains(v)));
            // A uniform difference: the same value everywhere.
            assert!(m.values.iter().all(|&v| v == m.values[0]));
            last = m.mean;
        }
    }
}
