//! Accuracy against the ground truth, on the same coverage (docs/design.md §5).
//!
//! Errors are per colour channel, in 8-bit levels, over the pixels the
//! reference frame covers. A pixel that one frame covers and the other does
//! not counts as a coverage mismatch (and is excluded from the error figures);
//! with the shared rasterizer there are none.
//!
//! Beside them, a perceptual figure: the mean of LDR-FLIP ([`flip`]) over
//! the whole image, filled in by [`compare_with_flip`].

use crate::Frame;

pub mod flip;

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
    /// The mean LDR-FLIP of the 8-bit colours, in `[0, 1]`, over the whole
    /// image (coverage and background alike, as FLIP is defined): filled
    /// in by [`compare_with_flip`], `None` from [`compare`].
    pub flip_mean: Option<f64>,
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

/// Two frames of different sizes, which [`compare`] cannot score.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SizeMismatch {
    /// The frame's width and height.
    pub frame: (u32, u32),
    /// The reference's width and height.
    pub reference: (u32, u32),
}

impl std::fmt::Display for SizeMismatch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let ((w, h), (rw, rh)) = (self.frame, self.reference);
        write!(
            f,
            "cannot compare a {w}×{h} frame with a {rw}×{rh} reference"
        )
    }
}

impl std::error::Error for SizeMismatch {}

/// [`compare`], and the mean FLIP of `frame` against `reference` seen at
/// `ppd` ([`flip::mean`]) in [`Errors::flip_mean`].
///
/// ```
/// use segshade::metrics::{compare_with_flip, flip::PixelsPerDegree};
/// use segshade::{Backend, Figure, Method, RenderOptions, Scene, render};
/// let scene = Scene::new(&Figure::Sphere.mesh(200), 64, 32.0)?;
/// let o = RenderOptions::default();
/// let exact = render(&scene, Method::Exact, Backend::Scalar, &o)?;
/// let hybrid = render(&scene, Method::Hybrid(8), Backend::Scalar, &o)?;
/// let gouraud = render(&scene, Method::Gouraud, Backend::Scalar, &o)?;
/// let flip = |f| compare_with_flip(f, &exact, PixelsPerDegree::DEFAULT).map(|e| e.flip_mean);
/// assert_eq!(flip(&exact)?, Some(0.0));
/// assert!(flip(&hybrid)? < flip(&gouraud)?);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn compare_with_flip(
    frame: &Frame,
    reference: &Frame,
    ppd: flip::PixelsPerDegree,
) -> Result<Errors, SizeMismatch> {
    let mut e = compare(frame, reference)?;
    e.flip_mean = Some(flip::mean(frame, reference, ppd)?);
    Ok(e)
}

/// Compares `frame` against `reference` over the reference's coverage;
/// [`SizeMismatch`] when their sizes differ. [`Errors::flip_mean`] is left
/// `None` (FLIP filters the whole image: [`compare_with_flip`]).
pub fn compare(frame: &Frame, reference: &Frame) -> Result<Errors, SizeMismatch> {
    if (frame.width, frame.height) != (reference.width, reference.height) {
        return Err(SizeMismatch {
            frame: (frame.width, frame.height),
            reference: (reference.width, reference.height),
        });
    }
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
    Ok(e)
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
        let e = compare(&a, &a).unwrap();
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
        let e = compare(&f, &r).unwrap();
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
        assert_eq!(compare(&f, &r).unwrap().coverage_mismatch, 1);
    }

    #[test]
    fn frames_of_different_sizes_are_an_error() {
        let (a, b) = (Frame::new(3, 2), Frame::new(2, 3));
        let e = compare(&a, &b).unwrap_err();
        assert_eq!((e.frame, e.reference), ((3, 2), (2, 3)));
        assert_eq!(
            e.to_string(),
            "cannot compare a 3×2 frame with a 2×3 reference"
        );
    }
}

/// The spans of `scene`'s frame by width: `widths[w]` is the number of spans
/// of `w` pixels (rendered once on one thread, shading nothing). With the
/// frame's [`RenderStats`](crate::RenderStats) this gives the counts a cost
/// model needs: spans, pixels and, for `hybrid:L`, lit endpoints
/// (`⌈(w − 1)/L⌉ + 1` a span of `w ≥ 1` pixels).
pub fn span_widths(scene: &crate::Scene) -> Vec<u64> {
    let counter = crate::shaders::SpanCounter::default();
    let _ = segshade_raster::render(scene, &counter, &crate::RenderOptions::default());
    counter
        .widths
        .into_inner()
        .unwrap_or_else(|e| e.into_inner())
}

/// What [`check_bounds`] found.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BoundCheck {
    /// Visible pixels checked.
    pub pixels: u64,
    /// Pixels whose error exceeds their derived bound.
    pub violations: u64,
    /// The largest error minus its bound over all pixels (≤ 0 when every
    /// pixel holds; −∞ when none was checked), in 8-bit levels.
    pub worst_excess: f64,
}

/// Checks, pixel by pixel on the float intensities, that a frame of
/// `method` on the scalar backend is within the derived error bound of
/// `segshade_reference::bounds` against `exact`: [`bounds::phong`] for
/// `phong`, [`bounds::hybrid_segment`] for each segment of `hybrid:L`,
/// the budget plus [`bounds::fill_rounding`] for each segment of
/// `adaptive:T` (docs/method.md §3.10).
/// Both frames must have captured intensities ([`crate::RenderOptions::intensity`])
/// of the same scene. A pixel is checked for the span that is visible there
/// (its depth is the frame's), and the bound is widened by the `f32`
/// storage of the two intensities (2·2⁻²⁴).
///
/// [`bounds::phong`]: segshade_reference::bounds::phong
/// [`bounds::hybrid_segment`]: segshade_reference::bounds::hybrid_segment
/// [`bounds::fill_rounding`]: segshade_reference::bounds::fill_rounding
pub fn check_bounds(
    scene: &crate::Scene,
    method: crate::Method,
    frame: &Frame,
    exact: &Frame,
) -> Result<BoundCheck, String> {
    use segshade_reference::adaptive::Placer;
    use segshade_reference::bounds;
    /// Which bound a span's pixels take.
    enum Rule {
        Phong,
        Hybrid(usize),
        Adaptive(Placer),
        /// Under a local lighting only (docs/method.md §3.11).
        Coarse(u32, bool),
    }
    let local = scene.lighting.is_local();
    if local && method.needs_constant_light() {
        return Err(crate::RenderError::Lighting(method).to_string());
    }
    let rule = match method {
        crate::Method::Phong => Rule::Phong,
        crate::Method::Hybrid(l) => Rule::Hybrid(l.max(1) as usize),
        crate::Method::Adaptive(t) => Rule::Adaptive(Placer::new(&scene.lighting, t)),
        crate::Method::Coarse(l) if local => Rule::Coarse(l, false),
        crate::Method::CoarseReplicate(l) if local => Rule::Coarse(l, true),
        m => return Err(format!("{m} has no derived bound")),
    };
    let (Some(fi), Some(ei)) = (&frame.intensity, &exact.intensity) else {
        return Err("both frames must capture intensities".into());
    };
    if (frame.width, frame.height) != (scene.width, scene.height)
        || (exact.width, exact.height) != (scene.width, scene.height)
    {
        return Err("the frames are not of this scene's size".into());
    }
    struct Checker<'a> {
        lit: crate::Lighting,
        local: bool,
        rule: Rule,
        width: usize,
        depth: &'a [f32],
        fi: &'a [glam::Vec3],
        ei: &'a [glam::Vec3],
        out: std::sync::Mutex<BoundCheck>,
    }
    use segshade_raster::{Segments, Span, SpanShader, SpanTarget};
    impl SpanShader for Checker<'_> {
        type Scratch = ();
        fn needs_depth_plane(&self) -> bool {
            matches!(self.rule, Rule::Coarse(..))
        }
        fn shade_span(&self, s: &Span, _: SpanTarget<'_>, _: &mut ()) {
            self.check(s, None);
        }
        /// The adaptive placement groups a triangle's spans by strip of
        /// rows, as the shaders do ([`Placer::floors`]).
        fn shade_spans(&self, spans: &[Span], _: &mut segshade_raster::Band<'_>, _: &mut ()) {
            match &self.rule {
                Rule::Adaptive(placer) => {
                    for (group, floor) in placer.floors(spans) {
                        group.iter().for_each(|s| self.check(s, Some(floor)));
                    }
                }
                _ => spans.iter().for_each(|s| self.check(s, None)),
            }
        }
    }
    impl Checker<'_> {
        /// Checks span `s`'s visible pixels against their bounds; `floor`
        /// is its group's, for the adaptive placement (`None`: a group of
        /// one).
        fn check(&self, s: &Span, floor: Option<f64>) {
            let w = s.len();
            if w == 0 {
                return;
            }
            let row = s.y as usize * self.width + s.x0 as usize;
            let mut acc = BoundCheck {
                worst_excess: f64::NEG_INFINITY,
                ..BoundCheck::default()
            };
            let mut visit = |i: usize, bound: f64| {
                let k = row + i;
                if self.depth[k] != s.depth_at(i) {
                    return; // another span is in front here
                }
                let e = (self.fi[k] - self.ei[k]).abs().max_element() as f64;
                let excess = e - (bound + 2.0 * 2f64.powi(-24));
                acc.pixels += 1;
                acc.violations += u64::from(excess > 0.0);
                acc.worst_excess = acc.worst_excess.max(excess * 255.0);
            };
            // The placement's segments, each with its bound.
            let mut per_segment = |segs: Segments<'_>, b: &dyn Fn(usize, usize) -> f64| {
                for seg in segs.iter() {
                    let (p, q) = (seg.a, seg.b);
                    let b = b(p, q);
                    // Pixel q belongs to the next segment, or is the last.
                    let end = if q == w - 1 { q + 1 } else { q };
                    (p..end).for_each(|i| visit(i, b));
                }
            };
            if self.local {
                // docs/method.md §3.11: phong within `bounds::phong_local`; a
                // hybrid pixel between two endpoints no farther from exact
                // than the farther endpoint's exact value, plus that
                // endpoint's bound and the fill's rounding.
                let pb = |i: usize| bounds::phong_local(&self.lit, s, i);
                let ex = |i: usize| segshade_reference::exact::exact_at(&self.lit, s, i);
                match &self.rule {
                    Rule::Coarse(l, r) => {
                        (0..w).for_each(|i| visit(i, bounds::coarse_local(&self.lit, s, i, *l, *r)))
                    }
                    Rule::Hybrid(l) if w > 1 => {
                        for seg in Segments::new(w, *l).iter() {
                            let (p, q) = (seg.a, seg.b);
                            let (ep, eq, bp) = (ex(p), ex(q), pb(p).max(pb(q)));
                            let end = if q == w - 1 { q + 1 } else { q };
                            for i in p..end {
                                let ei = ex(i);
                                let spread = (ep - ei).abs().max((eq - ei).abs()).max_element();
                                visit(i, spread + bp + 1e-3 / 255.0);
                            }
                        }
                    }
                    _ => (0..w).for_each(|i| visit(i, pb(i))),
                }
                let mut out = self.out.lock().unwrap_or_else(|e| e.into_inner());
                out.pixels += acc.pixels;
                out.violations += acc.violations;
                out.worst_excess = out.worst_excess.max(acc.worst_excess);
                return;
            }
            match &self.rule {
                Rule::Phong => (0..w).for_each(|i| visit(i, bounds::phong(&self.lit, s, i))),
                // A one-pixel span is its own endpoint: Phong's value.
                _ if w == 1 => visit(0, bounds::phong(&self.lit, s, 0)),
                // The hybrid's segments, where `Segments` places them.
                Rule::Hybrid(l) => per_segment(Segments::new(w, *l), &|p, q| {
                    bounds::hybrid_segment(&self.lit, s, p, q)
                }),
                // The adaptive placement's, within the budget plus rounding.
                Rule::Adaptive(placer) => {
                    let mut buf = Vec::new();
                    let segs = match floor {
                        Some(f) => placer.place_in_group(s, w, f, &mut buf),
                        None => placer.place_alone(s, w, &mut buf),
                    };
                    per_segment(segs, &|p, q| {
                        placer.budget() + bounds::fill_rounding(&self.lit, s, p, q)
                    })
                }
                // Built only under a local lighting, handled above.
                Rule::Coarse(..) => {}
            }
            let mut out = self.out.lock().unwrap_or_else(|e| e.into_inner());
            out.pixels += acc.pixels;
            out.violations += acc.violations;
            out.worst_excess = out.worst_excess.max(acc.worst_excess);
        }
    }
    let checker = Checker {
        lit: match local {
            true => scene
                .lighting
                .seen_by(&scene.camera, scene.width, scene.height),
            false => scene.lighting,
        },
        local,
        rule,
        width: scene.width as usize,
        depth: &frame.depth,
        fi,
        ei,
        out: std::sync::Mutex::new(BoundCheck {
            worst_excess: f64::NEG_INFINITY,
            ..BoundCheck::default()
        }),
    };
    let _ = segshade_raster::render(scene, &checker, &crate::RenderOptions::default());
    Ok(checker.out.into_inner().unwrap_or_else(|e| e.into_inner()))
}

#[cfg(test)]
mod bound_tests {
    use super::*;
    use crate::{Backend, Figure, Method, RenderOptions, Scene, render};

    fn captured(scene: &Scene, m: Method) -> Frame {
        let o = RenderOptions {
            threads: 1,
            intensity: true,
        };
        render(scene, m, Backend::Scalar, &o).unwrap()
    }

    #[test]
    fn local_lightings_hold_their_bounds_and_refuse_methods_without_one() {
        use crate::{Light, Viewer};
        let base = Scene::new(&Figure::Teapot.mesh(300), 96, 32.0).unwrap();
        for (light, viewer) in [
            (Light::Point(crate::DEFAULT_POINT_LIGHT), Viewer::Infinite),
            (Light::Directional(glam::Vec3::ONE), Viewer::Local),
            (Light::Point(glam::Vec3::new(0.2, 1.2, 1.0)), Viewer::Local),
        ] {
            let scene = base.clone().lit_by(light, viewer).unwrap();
            let exact = captured(&scene, Method::Exact);
            for m in [
                Method::Phong,
                Method::Hybrid(4),
                Method::Hybrid(16),
                Method::Coarse(2),
                Method::Coarse(8),
                Method::CoarseReplicate(4),
            ] {
                let c = check_bounds(&scene, m, &captured(&scene, m), &exact).unwrap();
                assert!(c.pixels > 1000, "{m}: {c:?}");
                assert_eq!(c.violations, 0, "{m} under {light}, {viewer}: {c:?}");
            }
            // The directional lighting's frame breaks the local bound.
            let wrong = captured(&base, Method::Hybrid(4));
            let c = check_bounds(&scene, Method::Hybrid(4), &wrong, &exact).unwrap();
            assert!(c.violations > 100, "{c:?}");
            assert!(check_bounds(&scene, Method::Adaptive(50), &wrong, &exact).is_err());
            let wrong = captured(&base, Method::Coarse(4));
            let c = check_bounds(&scene, Method::Coarse(4), &wrong, &exact).unwrap();
            assert!(c.violations > 0, "coarse: {c:?}");
        }
    }

    #[test]
    fn scalar_frames_hold_their_bounds_and_a_wrong_one_does_not() {
        let scene = Scene::new(&Figure::Sphere.mesh(200), 96, 32.0).unwrap();
        let exact = captured(&scene, Method::Exact);
        for m in [
            Method::Phong,
            Method::Hybrid(4),
            Method::Hybrid(16),
            Method::Adaptive(crate::DEFAULT_BUDGET),
            Method::Adaptive(400),
        ] {
            let c = check_bounds(&scene, m, &captured(&scene, m), &exact).unwrap();
            assert!(c.pixels > 1000, "{m}: {c:?}");
            assert_eq!(c.violations, 0, "{m}: {c:?}");
        }
        // Hybrid:16's frame checked as if it were hybrid:2 breaks the
        // tighter bound: the check can fail.
        let c = check_bounds(
            &scene,
            Method::Hybrid(2),
            &captured(&scene, Method::Hybrid(16)),
            &exact,
        )
        .unwrap();
        assert!(c.violations > 0, "{c:?}");
        // So does adaptive:4's frame checked against a tenth of its budget.
        let c = check_bounds(
            &scene,
            Method::Adaptive(40),
            &captured(&scene, Method::Adaptive(400)),
            &exact,
        )
        .unwrap();
        assert!(c.violations > 0, "{c:?}");
        assert!(check_bounds(&scene, Method::Flat, &exact, &exact).is_err());
    }
}
