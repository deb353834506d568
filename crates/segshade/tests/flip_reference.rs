//! `segshade::metrics::flip` against NVIDIA's C++ FLIP (the `NVlabs/flip`
//! code, through the `nv-flip` crate's bindings), per pixel and in the mean,
//! on identical images, renders of every figure (exact against hybrid:8 and
//! against Gouraud), random noise, constant colour shifts, odd and tiny
//! sizes and several viewing distances.
//!
//! **Tolerance.** Both sides evaluate the same sequence of `f32` operations:
//! the same filters, taps summed in the same order, the same colour
//! transforms and the same library functions (`powf`, `expf`, `sqrt`). What
//! may still differ is the last bit of an operation: a library function
//! rounding the other way, or the C++ compiler fusing a multiply and an add.
//! A last-bit difference in a step changes a value in `[0, 1]` by one unit
//! in the last place, at most 2⁻²⁴; the pipeline has fewer than 16 steps
//! between its last filter sum and the result (the colour transforms back to
//! L\*a\*b\*, HyAB, the power `q_c`, the compression, the feature
//! magnitudes, the power `q_f`, and the final power), so a pixel may differ
//! by [`PIXEL`] = 16 · 2⁻²⁴ = 2⁻²⁰. The mean is a mean of those differences
//! plus the rounding of an `f64` sum: [`PIXEL`] too. (A last-bit difference
//! right before the two steps that are not Lipschitz, `d^0.7` at a colour
//! distance near 0 and `x^0.5` at a feature difference near 0, could be
//! amplified beyond that; the test would then fail and say where.) The
//! largest differences seen are printed (`--nocapture`).

use segshade::metrics::flip::{self, Image, PixelsPerDegree};
use segshade::{Backend, Figure, Frame, Method, RenderOptions, Scene, render};

/// The tolerance per pixel and for the mean (see the module's comment).
const PIXEL: f64 = 1.0 / (1u32 << 20) as f64;

/// nv-flip's map of `test` against `reference` (RGB bytes).
fn reference_map(w: u32, h: u32, test: &[u8], reference: &[u8], ppd: f32) -> Vec<f32> {
    let r = nv_flip::FlipImageRgb8::with_data(w, h, reference);
    let t = nv_flip::FlipImageRgb8::with_data(w, h, test);
    nv_flip::flip(r, t, ppd).to_vec()
}

fn rgb(f: &Frame) -> Vec<u8> {
    f.color
        .iter()
        .flat_map(|c| {
            let [r, g, b, _] = c.to_le_bytes();
            [r, g, b]
        })
        .collect()
}

/// The largest differences of one pair: mean, pixel.
#[derive(Default)]
struct Worst {
    mean: f64,
    pixel: f64,
    differ: usize,
    pixels: usize,
}

/// Compares one pair; returns the differences after checking them.
fn check(
    name: &str,
    (w, h): (u32, u32),
    test: &[u8],
    reference: &[u8],
    ppd: PixelsPerDegree,
) -> (f64, Worst) {
    let ours = flip::map(
        Image::from_rgb8(w, h, test).unwrap(),
        Image::from_rgb8(w, h, reference).unwrap(),
        ppd,
    )
    .unwrap();
    let theirs = reference_map(w, h, test, reference, ppd.get());
    let n = theirs.len();
    let mean = theirs.iter().map(|&v| v as f64).sum::<f64>() / n as f64;
    let mut worst = Worst {
        mean: (ours.mean - mean).abs(),
        pixels: n,
        ..Worst::default()
    };
    for (i, (&a, &b)) in ours.values.iter().zip(&theirs).enumerate() {
        let d = (a as f64 - b as f64).abs();
        worst.differ += usize::from(a != b);
        worst.pixel = worst.pixel.max(d);
        assert!(
            (0.0..=1.0).contains(&a),
            "{name}: pixel {i} = {a} is outside [0, 1]"
        );
        assert!(
            d <= PIXEL,
            "{name}: pixel ({}, {}): {a} here, {b} in the reference",
            i % w as usize,
            i / w as usize
        );
    }
    assert!(
        worst.mean <= PIXEL,
        "{name}: mean {} here, {mean} in the reference",
        ours.mean
    );
    // `mean` gives `map`'s mean, bit for bit.
    assert_eq!(
        flip::mean(
            Image::from_rgb8(w, h, test).unwrap(),
            Image::from_rgb8(w, h, reference).unwrap(),
            ppd
        )
        .unwrap(),
        ours.mean
    );
    eprintln!(
        "{name}: mean {:.6} (reference {mean:.6}, |Δ| {:.1e}), largest pixel |Δ| {:.1e}, {} of {} pixels differ",
        ours.mean, worst.mean, worst.pixel, worst.differ, worst.pixels
    );
    (ours.mean, worst)
}

/// xorshift64: noise without a dependency.
struct Noise(u64);

impl Noise {
    fn bytes(&mut self, n: usize) -> Vec<u8> {
        (0..n)
            .map(|_| {
                self.0 ^= self.0 << 13;
                self.0 ^= self.0 >> 7;
                self.0 ^= self.0 << 17;
                (self.0 >> 32) as u8
            })
            .collect()
    }
}

fn shifted(px: &[u8], by: [i16; 3]) -> Vec<u8> {
    px.iter()
        .enumerate()
        .map(|(i, &v)| (v as i16 + by[i % 3]).clamp(0, 255) as u8)
        .collect()
}

#[test]
fn flip_matches_nvidias_implementation() {
    let ppd = PixelsPerDegree::DEFAULT;
    let mut all = Vec::new();
    let o = RenderOptions::default();
    for size in [64, 128] {
        for fig in Figure::ALL {
            let scene = Scene::new(&fig.mesh(500), size, 32.0).unwrap();
            let exact = rgb(&render(&scene, Method::Exact, Backend::Scalar, &o).unwrap());
            let hybrid = rgb(&render(&scene, Method::Hybrid(8), Backend::Scalar, &o).unwrap());
            let gouraud = rgb(&render(&scene, Method::Gouraud, Backend::Scalar, &o).unwrap());
            let sz = (size, size);
            let (m, w) = check(&format!("{fig} {size}² identical"), sz, &exact, &exact, ppd);
            assert_eq!(m, 0.0);
            all.push(w);
            let (h, w) = check(&format!("{fig} {size}² hybrid:8"), sz, &hybrid, &exact, ppd);
            all.push(w);
            let (g, w) = check(&format!("{fig} {size}² gouraud"), sz, &gouraud, &exact, ppd);
            all.push(w);
            assert!(0.0 < h && h < g, "{fig}: hybrid:8 {h}, gouraud {g}");
            let lit = shifted(&exact, [12, -7, 20]);
            all.push(check(&format!("{fig} {size}² shifted"), sz, &lit, &exact, ppd).1);
        }
    }
    let mut noise = Noise(0x9e37_79b9_7f4a_7c15);
    for (w, h) in [(64, 64), (128, 96), (37, 23), (200, 7), (3, 5), (1, 1)] {
        let n = (w * h * 3) as usize;
        let (a, b) = (noise.bytes(n), noise.bytes(n));
        all.push(check(&format!("noise {w}×{h}"), (w, h), &a, &b, ppd).1);
        let (m, _) = check(&format!("noise {w}×{h} identical"), (w, h), &a, &a, ppd);
        assert_eq!(m, 0.0);
    }
    for (colour, by) in [
        (100, [10, -5, 20]),
        (0, [1, 1, 1]),
        (250, [-40, 0, 5]),
        (30, [0, 90, 0]),
    ] {
        let a = vec![colour; 64 * 64 * 3];
        let name = format!("constant {colour} shifted by {by:?}");
        all.push(check(&name, (64, 64), &shifted(&a, by), &a, ppd).1);
    }
    for p in [2.0, 10.0, 30.0, 150.0, 400.0] {
        let ppd = PixelsPerDegree::new(p).unwrap();
        let (a, b) = (noise.bytes(96 * 64 * 3), noise.bytes(96 * 64 * 3));
        all.push(check(&format!("noise at {p} ppd"), (96, 64), &a, &b, ppd).1);
        let scene = Scene::new(&Figure::Teapot.mesh(500), 64, 32.0).unwrap();
        let exact = rgb(&render(&scene, Method::Exact, Backend::Scalar, &o).unwrap());
        let hybrid = rgb(&render(&scene, Method::Hybrid(8), Backend::Scalar, &o).unwrap());
        let name = format!("teapot hybrid:8 at {p} ppd");
        all.push(check(&name, (64, 64), &hybrid, &exact, ppd).1);
    }
    let max = |f: fn(&Worst) -> f64| all.iter().map(f).fold(0.0, f64::max);
    eprintln!(
        "worst over {} pairs: mean |Δ| {:.1e}, pixel |Δ| {:.1e}; {} of {} pixels differ at all",
        all.len(),
        max(|w| w.mean),
        max(|w| w.pixel),
        all.iter().map(|w| w.differ).sum::<usize>(),
        all.iter().map(|w| w.pixels).sum::<usize>(),
    );
}

#[test]
fn frames_and_their_bytes_score_alike() {
    let scene = Scene::new(&Figure::Robot.mesh(500), 64, 32.0).unwrap();
    let o = RenderOptions::default();
    let exact = render(&scene, Method::Exact, Backend::Scalar, &o).unwrap();
    let hybrid = render(&scene, Method::Hybrid(16), Backend::Scalar, &o).unwrap();
    let ppd = PixelsPerDegree::DEFAULT;
    let (he, ee) = (rgb(&hybrid), rgb(&exact));
    let bytes = flip::map(
        Image::from_rgb8(64, 64, &he).unwrap(),
        Image::from_rgb8(64, 64, &ee).unwrap(),
        ppd,
    )
    .unwrap();
    assert_eq!(flip::map(&hybrid, &exact, ppd).unwrap(), bytes);
    let e = segshade::metrics::compare_with_flip(&hybrid, &exact, ppd).unwrap();
    assert_eq!(e.flip_mean, Some(bytes.mean));
}
