//! Accuracy against the ground truth, on the same coverage (DESIGN §5).
//!
//! Errors are per colour channel, in 8-bit levels, over the pixels the
//! reference frame covers. A pixel that one frame covers and the other does
//! not counts as a coverage mismatch (and is excluded from the error figures);
//! with the shared rasterizer there are none.

use crate::Frame;

/// Error of a frame against a reference frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Errors {
    /// Covered pixels compared.
    pub pixels: u64,
    /// Largest absolute channel difference, in levels.
    pub max_err: u32,
    /// Mean absolute channel difference, in levels.
    pub mean_err: f64,
    /// Root mean square channel difference, in levels.
    pub rmse: f64,
    /// Peak signal-to-noise ratio for a 255 peak, in dB; [`PSNR_IDENTICAL`] for identical frames.
    pub psnr_db: f64,
    /// Share of pixels with any channel off by more than 1 level.
    pub share_over_1: f64,
    /// Pixels covered in exactly one of the two frames.
    pub coverage_mismatch: u64,
    /// The same figures on the float intensity before quantisation, when
    /// both frames captured it ([`crate::RenderOptions::intensity`]).
    pub float: Option<FloatErrors>,
}

/// Error of the float intensity before quantisation, in 8-bit levels
/// (intensity × 255), per channel, over the same pixels as [`Errors`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FloatErrors {
    /// Largest absolute difference.
    pub max_err: f64,
    /// Mean absolute difference.
    pub mean_err: f64,
    /// Root mean square difference.
    pub rmse: f64,
    /// PSNR for a 255 peak, in dB ([`PSNR_IDENTICAL`] when identical).
    pub psnr_db: f64,
}

fn psnr(rmse: f64) -> f64 {
    if rmse == 0.0 {
        PSNR_IDENTICAL
    } else {
        20.0 * (255.0 / rmse).log10()
    }
}

/// The PSNR reported for identical frames (where it is infinite).
pub const PSNR_IDENTICAL: f64 = 999.0;

/// Compares `frame` against `reference` over the reference's coverage.
pub fn compare(frame: &Frame, reference: &Frame) -> Errors {
    assert_eq!(
        (frame.width, frame.height),
        (reference.width, reference.height),
        "frames of different sizes"
    );
    let mut e = Errors::default();
    let (mut sum, mut sum2, mut over) = (0u64, 0u64, 0u64);
    let floats = frame
        .intensity
        .as_deref()
        .zip(reference.intensity.as_deref());
    let mut f = FloatErrors::default();
    let (mut fsum, mut fsum2) = (0f64, 0f64);
    for i in 0..reference.color.len() {
        match (reference.covered(i), frame.covered(i)) {
            (true, true) => {}
            (false, false) => continue,
            _ => {
                e.coverage_mismatch += 1;
                continue;
            }
        }
        e.pixels += 1;
        let (a, b) = (
            frame.color[i].to_le_bytes(),
            reference.color[i].to_le_bytes(),
        );
        let mut worst = 0;
        for c in 0..3 {
            let d = (a[c] as i32 - b[c] as i32).unsigned_abs();
            worst = worst.max(d);
            sum += d as u64;
            sum2 += (d * d) as u64;
        }
        e.max_err = e.max_err.max(worst);
        over += (worst > 1) as u64;
        if let Some((a, b)) = floats {
            let d = ((a[i] - b[i]).as_dvec3() * 255.0).abs();
            f.max_err = f.max_err.max(d.max_element());
            fsum += d.element_sum();
            fsum2 += d.length_squared();
        }
    }
    if e.pixels > 0 {
        let samples = (3 * e.pixels) as f64;
        e.mean_err = sum as f64 / samples;
        e.rmse = (sum2 as f64 / samples).sqrt();
        e.share_over_1 = over as f64 / e.pixels as f64;
        f.mean_err = fsum / samples;
        f.rmse = (fsum2 / samples).sqrt();
    }
    e.psnr_db = psnr(e.rmse);
    f.psnr_db = psnr(f.rmse);
    e.float = floats.map(|_| f);
    e
}

#[cfg(test)]
mod tests {
    use super::*;
    use segshade_raster::pack_rgba;

    fn frame(colors: &[u32], covered: &[bool]) -> Frame {
        let mut f = Frame::new(colors.len() as u32, 1);
        f.color.copy_from_slice(colors);
        for (d, &c) in f.depth.iter_mut().zip(covered) {
            if c {
                *d = 0.5;
            }
        }
        f
    }

    #[test]
    fn identical_frames_score_zero_and_999_db() {
        let a = frame(&[pack_rgba(10, 20, 30); 4], &[true; 4]);
        let e = compare(&a, &a);
        assert_eq!(
            (e.max_err, e.rmse, e.psnr_db, e.pixels),
            (0, 0.0, PSNR_IDENTICAL, 4)
        );
    }

    #[test]
    fn figures_follow_their_definitions() {
        let r = frame(
            &[pack_rgba(0, 0, 0), pack_rgba(0, 0, 0), 0],
            &[true, true, false],
        );
        let f = frame(
            &[pack_rgba(3, 0, 0), pack_rgba(1, 1, 1), 0],
            &[true, true, false],
        );
        let e = compare(&f, &r);
        assert_eq!(e.pixels, 2);
        assert_eq!(e.max_err, 3);
        assert!((e.mean_err - 6.0 / 6.0).abs() < 1e-12);
        assert!((e.rmse - (12.0f64 / 6.0).sqrt()).abs() < 1e-12);
        assert!((e.share_over_1 - 0.5).abs() < 1e-12);
        assert!((e.psnr_db - 20.0 * (255.0 / 2f64.sqrt()).log10()).abs() < 1e-9);
    }

    #[test]
    fn coverage_mismatches_are_counted_not_scored() {
        let r = frame(&[0, 0], &[true, false]);
        let f = frame(&[0, pack_rgba(9, 9, 9)], &[true, true]);
        assert_eq!(compare(&f, &r).coverage_mismatch, 1);
    }
}
