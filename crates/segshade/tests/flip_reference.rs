//! FLIP against NVIDIA's C++ implementation (through the `nv-flip` crate).

use segshade::metrics::flip::{self, Image, PixelsPerDegree};
use segshade::{Backend, Figure, Method, RenderOptions, Scene, render};

/// nv-flip's map of `test` against `reference` (RGB bytes).
fn reference_map(w: u32, h: u32, test: &[u8], reference: &[u8], ppd: f32) -> Vec<f32> {
    let r = nv_flip::FlipImageRgb8::with_data(w, h, reference);
    let t = nv_flip::FlipImageRgb8::with_data(w, h, test);
    nv_flip::flip(r, t, ppd).to_vec()
}

fn rgb(f: &segshade::Frame) -> Vec<u8> {
    f.color
        .iter()
        .flat_map(|c| {
            let b = c.to_le_bytes();
            [b[0], b[1], b[2]]
        })
        .collect()
}

fn check(name: &str, w: u32, h: u32, test: &[u8], reference: &[u8], ppd: PixelsPerDegree) {
    let ours = flip::map(
        Image::from_rgb8(w, h, test).unwrap(),
        Image::from_rgb8(w, h, reference).unwrap(),
        ppd,
    )
    .unwrap();
    let theirs = reference_map(w, h, test, reference, ppd.get());
    let mean: f64 = theirs.iter().map(|&v| v as f64).sum::<f64>() / theirs.len() as f64;
    let (mut worst, mut at, mut differ) = (0f32, 0, 0);
    for (i, (a, b)) in ours.values.iter().zip(&theirs).enumerate() {
        let d = (a - b).abs();
        differ += (a != b) as usize;
        if d > worst {
            worst = d;
            at = i;
        }
    }
    eprintln!(
        "{name}: mean {:.6} vs {:.6} (diff {:.3e}), worst pixel {:.3e} at {at} ({} vs {}), {differ}/{} pixels differ",
        ours.mean,
        mean,
        (ours.mean - mean).abs(),
        worst,
        ours.values[at],
        theirs[at],
        theirs.len()
    );
}

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u8 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 32) as u8
    }
}

#[test]
fn explore() {
    let ppd = PixelsPerDegree::DEFAULT;
    for size in [64, 128] {
        for fig in Figure::ALL {
            let scene = Scene::new(&fig.mesh(500), size, 32.0).unwrap();
            let o = RenderOptions::default();
            let e = render(&scene, Method::Exact, Backend::Scalar, &o).unwrap();
            let hy = render(&scene, Method::Hybrid(8), Backend::Scalar, &o).unwrap();
            let g = render(&scene, Method::Gouraud, Backend::Scalar, &o).unwrap();
            check(
                &format!("{fig} {size} hybrid8"),
                size,
                size,
                &rgb(&hy),
                &rgb(&e),
                ppd,
            );
            check(
                &format!("{fig} {size} gouraud"),
                size,
                size,
                &rgb(&g),
                &rgb(&e),
                ppd,
            );
            check(
                &format!("{fig} {size} same"),
                size,
                size,
                &rgb(&e),
                &rgb(&e),
                ppd,
            );
        }
    }
    let mut rng = Rng(0x9e3779b97f4a7c15);
    for (w, h) in [(64, 64), (37, 23), (1, 1), (3, 5), (200, 7)] {
        let a: Vec<u8> = (0..w * h * 3).map(|_| rng.next()).collect();
        let b: Vec<u8> = (0..w * h * 3).map(|_| rng.next()).collect();
        check(&format!("noise {w}x{h}"), w, h, &a, &b, ppd);
    }
    let a = vec![100u8; 64 * 64 * 3];
    let b: Vec<u8> = a
        .iter()
        .enumerate()
        .map(|(i, &v)| [v + 10, v - 5, v + 20][i % 3])
        .collect();
    check("shift", 64, 64, &b, &a, ppd);
    for p in [2.0, 10.0, 30.0, 150.0] {
        let a: Vec<u8> = (0..64 * 48 * 3).map(|_| rng.next()).collect();
        let b: Vec<u8> = (0..64 * 48 * 3).map(|_| rng.next()).collect();
        check(
            &format!("noise ppd {p}"),
            64,
            48,
            &a,
            &b,
            PixelsPerDegree::new(p).unwrap(),
        );
    }
}
