//! `adaptive(T)`: the hybrid method with error-bounded digital segments.
//! Instead of one segment length `L` per frame, the spans get segments as
//! long as a derived, conservative bound on the linear-interpolation error
//! of the lit intensity allows: at most `T` 8-bit levels
//! (docs/method.md §3.10). The endpoints are lit and the pixels between
//! filled exactly as in [`crate::hybrid`]; only the placement differs: a
//! uniform [`Segments`] of a step chosen per group of spans
//! ([`Placer::step`], *Groups* below), or a listed one built by
//! [`Placer::place`]. The SIMD backend calls the same [`Placer`] (one home
//! for the rule).
//!
//! The placement of a span on its own, of `w` pixels (`t ∈ [0, w − 1]`,
//! `N(t) = n + dn·t`):
//!
//! 1. **Kinks.** `N(t)·L` is linear in `t`, so the diffuse clamp's kink
//!    (`N̂·L` crossing 0) is at the closed-form root `t = −n·L/(dn·L)`; the
//!    pixels either side of it become endpoints, so no segment has the kink
//!    inside. The specular clamp `max(0, N̂·H)^s` is smooth enough for the
//!    `h²/8` bound when `s ≥ 2` (its second derivative is continuous); for
//!    `s < 2` its root is bracketed the same way.
//! 2. **Pieces.** Between the kinks, a piece `[a, b]` gets the bound of
//!    [`Placer::admissible`]: the longest `h` such that every segment of at
//!    most `h` pixels inside the piece interpolates within `T`. If the piece
//!    fits one segment it is one; if it needs [`MIN_SEGMENTS_HALVED`] or
//!    more, it is halved and each half bounded again (up to [`DEPTH`]
//!    times), so that segments shrink only where the bound is tight;
//!    otherwise the piece is cut into
//!    `⌈(b − a)/⌊h⌋⌉` segments of near-equal length (any length: the listed
//!    placement has no shifts to keep).
//! 3. **Degenerate normals.** Where `|N|` may come within `1e-6` of 0 inside
//!    a piece, its direction is noise and the piece is lit at every pixel
//!    (`L = 1`).
//!
//! **Groups.** That is the placement of a span on its own. In a frame, a
//! triangle's spans are placed in groups: the spans of one [`STRIP`] of
//! screen rows (`y / STRIP` equal; the pipeline's bands hold whole strips,
//! so a group is the same for every band height and thread count). Each
//! group is bounded once ([`Placer::admissible_over`]: the bound on the
//! union of its spans' ranges, so at most each one's own, and valid for
//! every segment of that length in any of them, kinks included through
//! the first-order term). Under a floor of at least one pixel every span of
//! the group takes *uniform* segments ([`Placer::step`]): one segment if it
//! fits, else a step of `8·⌊h/8⌋` pixels (4, 2 or 1 below 8), so that the
//! SIMD fill broadcasts one segment per vector (or spreads whole ones) as
//! for `hybrid:L`. Only a group without such a floor (normals through zero,
//! values that are not finite, a lighting outside the bound's domain)
//! places its spans one by one by the rule above. A span shaded alone is a
//! group of one ([`Placer::place_alone`]).
//!
//! **Costs.** Lighting every pixel of a group (steps of one pixel) is
//! within any budget, so where that is cheaper than bounding and
//! interpolating it is a choice of cost, which differs by backend
//! ([`Costs`]): the scalar reference ([`Costs::SCALAR`], [`Placer::new`])
//! bounds every group and keeps steps of 2 and 4; the SIMD backend's
//! [`Costs::LANES`] lights narrow groups without a bound and every group
//! whose step would be below 8 pixels. [`Adaptive::with_costs`] gives the
//! reference frames of either.

use std::cell::Cell;

use glam::DVec3;
use segshade_raster::{Band, Segments, Span, SpanShader, SpanTarget};
use segshade_scene::Lighting;

use crate::hybrid::fill_segments;
use crate::pixels::{Pixels, Shade, shade_target};

/// The default interpolation budget, in hundredths of an 8-bit level: half a
/// level, leaving the other half for the endpoints' `f32` lighting and the
/// fill's rounding, so that the 8-bit result is within 1 level of `exact`
/// (docs/method.md §3.10).
pub const DEFAULT_BUDGET: u32 = 50;

/// How many times a piece is halved at most.
pub const DEPTH: u32 = 8;

/// Pieces shorter than this are not halved: bounding two halves costs more
/// than the endpoints it could save.
pub const MIN_HALVED: usize = 16;

/// Nor are pieces that need fewer segments than this: halving saves
/// endpoints only where the bound over the whole piece is much looser
/// than over one of its halves, and that takes a long piece; on the
/// figures' short spans two more bounds cost more than the few endpoints
/// they could save, on both backends (docs/method.md §3.10).
pub const MIN_SEGMENTS_HALVED: usize = 10;

/// The screen rows whose spans of one triangle share one bound and one
/// uniform step ([`Placer::floors`]): fewer bounds for more rows, tighter
/// ones for fewer (docs/method.md §3.10). The pipeline's bands are whole
/// strips (`segshade_raster`'s band heights are multiples of it), so the
/// groups do not depend on the band height or the thread count.
pub const STRIP: u32 = segshade_raster::STRIP;

/// Below this `|N|` the interpolated normal's direction is noise (as in
/// [`crate::bounds`]); such pieces are lit at every pixel.
const DEGENERATE: f64 = 1e-6;

/// Relative slack on every bound, for the `f64` rounding of its own
/// evaluation (a few dozen operations, each within `2^-53`).
const SLACK: f64 = 1.0 + 1e-9;

/// `1/SLACK`, rounded down, so that lower bounds shrink by a multiplication
/// instead of a division (the one extra rounding is within [`SLACK`]).
const SHRINK: f64 = 1.0 - 1e-9;

/// The per-lighting constants of the placement: material terms, the
/// exponent's maxima, the budget.
#[derive(Clone, Copy, Debug)]
pub struct Placer {
    /// Unit light and halfway vectors, as [`Lighting::shade_f64`] uses them.
    l: DVec3,
    h: DVec3,
    /// `ka·C` and `kd·C` per channel.
    ambient: [f64; 3],
    diffuse: [f64; 3],
    /// `ks` and the exponent `s`.
    ks: f64,
    s: f64,
    /// `max_{x∈[0,1]} x^{s−2}(1 − x²)` and `max x^{s−1}·√(1 − x²)`.
    peak2: f64,
    peak1: f64,
    /// For `s ≥ 2`: `⌊s − 2⌋` and `⌈s⌉`, so that on `[0, 1]`
    /// `x^{s−2} ≤ x^{⌊s−2⌋}` and `x^s ≥ x^{⌈s⌉}` by squaring, without `powf`.
    floor2: u32,
    ceil0: u32,
    /// The budget `T` in intensity units (1 = 255 levels).
    t: f64,
    /// Whether the bound is monotone in its ranges, which the floor of
    /// [`Placer::admissible_over`] relies on: a positive, finite exponent,
    /// budget and light, and non-negative, finite coefficients (what
    /// [`Lighting::new`] accepts; a lighting built unchecked may break it,
    /// e.g. a negative exponent turns the bound's terms negative).
    monotone: bool,
    /// Which groups are lit at every pixel rather than placed.
    costs: Costs,
}

/// Where a backend lights every pixel of a group instead of interpolating:
/// a choice of cost only, as a one-pixel segment interpolates nothing, so
/// either choice holds the budget (docs/method.md §3.10). The scalar
/// reference lights a pixel at about twice the cost of filling one, so it
/// bounds every group and keeps steps down to 2 pixels; the SIMD backend
/// lights 8 pixels at about the cost of bounding, lighting and filling the
/// endpoints that would stand for them, so it lights short steps and
/// narrow groups at every pixel (by its Phong kernel).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Costs {
    /// A group whose spans are all at most this many pixels wide is lit
    /// at every pixel without being bounded (its floor is
    /// [`Placer::ONE_PIXEL`]); 0 bounds every group.
    pub narrow: usize,
    /// A group whose floor is below this many pixels (and at least one) is
    /// lit at every pixel: steps of one pixel instead of 2 or 4.
    pub pixels_below: usize,
}

impl Costs {
    /// The scalar reference's ([`Placer::new`]): every group bounded,
    /// steps of 2 and 4 kept.
    pub const SCALAR: Costs = Costs {
        narrow: 0,
        pixels_below: 2,
    };
    /// The SIMD backend's (docs/method.md §3.10 gives the measurements
    /// behind them).
    pub const LANES: Costs = Costs {
        narrow: 128,
        pixels_below: 8,
    };
}

impl Placer {
    /// The floor of a group lit at every pixel without a bound: one pixel,
    /// which holds for any group (a one-pixel segment interpolates nothing).
    pub const ONE_PIXEL: f64 = 1.0;

    /// The placement for `lighting` with a budget of `hundredths / 100`
    /// 8-bit levels and the scalar reference's [`Costs::SCALAR`].
    pub fn new(lighting: &Lighting, hundredths: u32) -> Placer {
        Placer::with_costs(lighting, hundredths, Costs::SCALAR)
    }

    /// [`Placer::new`] with a backend's `costs`.
    pub fn with_costs(lighting: &Lighting, hundredths: u32, costs: Costs) -> Placer {
        let m = lighting.material();
        let l = lighting.l().as_dvec3().normalize();
        let h = (l + DVec3::Z).normalize();
        let s = m.shininess as f64;
        let c = m.color.as_dvec3();
        // x^{s−2}(1 − x²) peaks at x² = (s − 2)/s; x^{s−1}√(1 − x²) at
        // x² = (s − 1)/s. Below s = 2 (s = 1) the first (second) is unbounded
        // or 1 at x = 0.
        let peak2 = if s > 2.0 {
            let x2 = (s - 2.0) / s;
            x2.powf((s - 2.0) / 2.0) * (2.0 / s)
        } else if s == 2.0 {
            1.0
        } else {
            f64::INFINITY
        };
        let peak1 = if s > 1.0 {
            let x2 = (s - 1.0) / s;
            x2.powf((s - 1.0) / 2.0) * (1.0 / s).sqrt()
        } else if s == 1.0 {
            1.0
        } else {
            f64::INFINITY
        };
        let (ambient, diffuse) = ((c * m.ka as f64).to_array(), (c * m.kd as f64).to_array());
        let t = hundredths as f64 / 100.0 / 255.0;
        let ks = m.ks as f64;
        let non_negative = |x: f64| x.is_finite() && x >= 0.0;
        let monotone = s.is_finite()
            && s > 0.0
            && t.is_finite()
            && t > 0.0
            && l.is_finite()
            && h.is_finite()
            && non_negative(ks)
            && ambient.iter().chain(&diffuse).all(|&x| non_negative(x));
        Placer {
            l,
            h,
            ambient,
            diffuse,
            ks,
            s,
            peak2: peak2 * SLACK,
            peak1: peak1 * SLACK,
            floor2: if s >= 2.0 {
                (s - 2.0).floor().min(1e5) as u32
            } else {
                0
            },
            ceil0: if s >= 2.0 {
                s.ceil().min(1e5) as u32
            } else {
                0
            },
            t,
            monotone,
            costs,
        }
    }

    /// Which groups it lights at every pixel.
    pub fn costs(&self) -> Costs {
        self.costs
    }

    /// The budget `T` in intensity units.
    pub fn budget(&self) -> f64 {
        self.t
    }

    /// The placement of the first `w` pixels of `span` in a group whose
    /// floor ([`Placer::admissible_over`] the group) is `floor`: uniform
    /// segments of [`Placer::step`], or, without a step, the span's own
    /// placement ([`Placer::place_within`], endpoints into `buf`).
    pub fn place_in_group<'a>(
        &self,
        span: &Span,
        w: usize,
        floor: f64,
        buf: &'a mut Vec<u32>,
    ) -> Segments<'a> {
        match self.step(w, floor) {
            Some(l) => Segments::new(w, l),
            None => self.place_within(span, w, floor, buf),
        }
    }

    /// The floor of a span shaded alone: a group of one.
    pub fn floor_alone(&self, span: &Span) -> f64 {
        self.floor_of(std::slice::from_ref(span))
    }

    /// The floor of a group of spans: [`Placer::ONE_PIXEL`] if the costs
    /// make it narrow ([`Costs::narrow`]), else its bound
    /// ([`Placer::admissible_over`]).
    pub fn floor_of(&self, group: &[Span]) -> f64 {
        let narrow = self.costs.narrow;
        if narrow > 0 && group.iter().all(|s| s.len() <= narrow) {
            Placer::ONE_PIXEL
        } else {
            self.admissible_over(group)
        }
    }

    /// Whether a group with this `floor` is lit at every pixel (a step of
    /// one pixel for each of its spans): a floor of at least one pixel and
    /// below [`Costs::pixels_below`].
    #[inline]
    pub fn every_pixel(&self, floor: f64) -> bool {
        floor >= 1.0 && floor * SHRINK < self.costs.pixels_below as f64
    }

    /// The placement of a span shaded alone ([`Placer::floor_alone`]).
    pub fn place_alone<'a>(&self, span: &Span, w: usize, buf: &'a mut Vec<u32>) -> Segments<'a> {
        self.place_in_group(span, w, self.floor_alone(span), buf)
    }

    /// The uniform step of a span of `w` pixels in a group with this
    /// `floor`, or `None` (a floor below one pixel, or NaN) for the span's
    /// own placement. One pixel where the costs light every pixel
    /// ([`Placer::every_pixel`]); else one segment where `w − 1 ≤ floor`
    /// (its step rounded up to a multiple of 8, which changes nothing but
    /// lets the SIMD fill broadcast it); else the longest multiple of 8
    /// within the floor, or 4, 2 or 1 below 8 — lengths the SIMD fill
    /// handles a vector at a time. Every segment is then one pixel or at
    /// most `floor` long, so within the budget (the floor bounds every such
    /// segment of every span of the group).
    #[inline]
    pub fn step(&self, w: usize, floor: f64) -> Option<usize> {
        // NaN takes the span's own placement too.
        if floor.is_nan() || floor < 1.0 {
            return None;
        }
        if self.every_pixel(floor) {
            return Some(1);
        }
        let h = floor * SHRINK;
        let last = w.saturating_sub(1);
        Some(if h >= last as f64 {
            last.next_multiple_of(8).max(8)
        } else if h >= 8.0 {
            // h < last < w: no overflow.
            8 * (h / 8.0) as usize
        } else if h >= 4.0 {
            4
        } else if h >= 2.0 {
            2
        } else {
            1
        })
    }

    /// The adaptive placement of the first `w` pixels of `span`, its
    /// endpoints written into `buf` (cleared first).
    pub fn place<'a>(&self, span: &Span, w: usize, buf: &'a mut Vec<u32>) -> Segments<'a> {
        self.place_within(span, w, 0.0, buf)
    }

    /// [`Placer::place`] given a `floor` ([`Placer::place_into_within`]).
    pub fn place_within<'a>(
        &self,
        span: &Span,
        w: usize,
        floor: f64,
        buf: &'a mut Vec<u32>,
    ) -> Segments<'a> {
        buf.clear();
        self.place_into_within(span, w, floor, buf);
        // The endpoints increase from 0 by construction; the check cannot
        // fail, and the uniform L = 1 is the safe answer if it did.
        match Segments::listed(buf) {
            Some(s) if s.width() == w => s,
            _ => Segments::new(w, 1),
        }
    }

    /// Appends the endpoints of the adaptive placement of the first `w`
    /// pixels of `span` to `buf` (0, then increasing to `w − 1`; none for
    /// `w = 0`) and returns how many: for callers that keep the placements
    /// of several spans in one buffer ([`Segments::listed`] reads each).
    pub fn place_into(&self, span: &Span, w: usize, buf: &mut Vec<u32>) -> usize {
        self.place_into_within(span, w, 0.0, buf)
    }

    /// [`Placer::place_into`] given `floor`, a lower bound on the span's
    /// admissible length over its first `w` pixels — such as
    /// [`Placer::admissible_over`] a group of spans that includes it: the
    /// same endpoints, without bounding the span again when it fits one
    /// segment under `floor` and has no kink inside. (The bound only
    /// shrinks as its ranges widen, operation by operation, so the span's
    /// own bound is at least `floor`; `0` always bounds the span itself.)
    pub fn place_into_within(
        &self,
        span: &Span,
        w: usize,
        floor: f64,
        buf: &mut Vec<u32>,
    ) -> usize {
        let start = buf.len();
        if w == 0 {
            return 0;
        }
        buf.push(0);
        if w > 1 {
            let last = (w - 1) as f64;
            let (dl, dh) = (Line::new(span, self.l), Line::new(span, self.h));
            // The kinks' brackets, in order: at most two roots.
            let mut cuts = [f64::NAN; 2];
            cuts[0] = dl.root();
            if self.s < 2.0 {
                cuts[1] = dh.root();
            }
            if cuts[1] < cuts[0] {
                cuts.swap(0, 1);
            }
            // NaN (no root) fails the test.
            let inside = |c: f64| c > 0.0 && c < last;
            if floor * SHRINK >= last && !inside(cuts[0]) && !inside(cuts[1]) {
                // One piece [0, w − 1] whose bound covers it: one segment.
                buf.push((w - 1) as u32);
                return buf.len() - start;
            }
            let shape = Shape::with_lines(span, dl, dh);
            let mut a = 0usize;
            for c in cuts {
                if inside(c) {
                    let (lo, hi) = (c.floor() as usize, c.ceil() as usize);
                    for p in [lo, hi] {
                        if p > a {
                            self.piece(&shape, a, p, buf);
                            a = p;
                        }
                    }
                }
            }
            if w - 1 > a {
                self.piece(&shape, a, w - 1, buf);
            }
        }
        buf.len() - start
    }

    /// Places the segments of piece `[a, b]` (`a < b`, endpoint `a` already
    /// in `buf`), pushing its endpoints after `a`.
    fn piece(&self, shape: &Shape, a: usize, b: usize, buf: &mut Vec<u32>) {
        if b - a > 1 {
            let h = self.admissible(shape, a as f64, b as f64);
            self.split(shape, a, b, h, 0, buf);
        } else {
            buf.push(b as u32);
        }
    }

    /// [`Placer::piece`] with the piece's admissible length `h` known: one
    /// segment if it fits; for a piece of at least [`MIN_HALVED`] pixels
    /// that needs at least [`MIN_SEGMENTS_HALVED`] segments, the two halves'
    /// placements if they need no more segments than the whole (their
    /// bounds may shrink further); else `⌈(b − a)/⌊h⌋⌉` near-equal ones.
    fn split(&self, shape: &Shape, a: usize, b: usize, h: f64, depth: u32, buf: &mut Vec<u32>) {
        let len = b - a;
        let n = segments_needed(len, h);
        if n >= MIN_SEGMENTS_HALVED && len >= MIN_HALVED && depth < DEPTH {
            let mid = a + len / 2;
            let h1 = self.admissible(shape, a as f64, mid as f64);
            let h2 = self.admissible(shape, mid as f64, b as f64);
            if segments_needed(mid - a, h1) + segments_needed(b - mid, h2) <= n {
                self.split(shape, a, mid, h1, depth + 1, buf);
                self.split(shape, mid, b, h2, depth + 1, buf);
                return;
            }
        }
        // n segments of q or q + 1 pixels (the first r longer): at most ⌊h⌋.
        let (q, r) = (len / n, len % n);
        let mut p = a;
        for k in 0..n {
            p += q + usize::from(k < r);
            buf.push(p as u32);
        }
    }

    /// The longest segment length `h` (pixels) such that linear
    /// interpolation of the lit intensity over any segment of at most `h`
    /// pixels inside `[a, b]` errs by at most the budget `T`, per channel:
    /// `h²/8·M ≤ T` with `M ≥ max|I''|` where `I` is smooth on `[a, b]`,
    /// `K·h/2 ≤ T` with `K ≥ max|I'|` in any case (docs/method.md §3.10).
    /// 0 where `|N|` may come within `1e-6` of 0; NaN on NaN input.
    pub fn admissible(&self, shape: &Shape, a: f64, b: f64) -> f64 {
        self.bound_ranges(
            shape.squared_radii(a, b),
            shape.dd,
            shape.dl.ends(a, b),
            shape.dh.ends(a, b),
        )
    }

    /// The admissible length over every pixel of `spans` at once (each span
    /// over its whole length; all from one triangle, so one `dn`): the
    /// bound of [`Placer::admissible`] on the union of the spans' ranges.
    /// At most each span's own bound over `[0, len − 1]` (every operation of
    /// the bound is monotone in the ranges), so it is a `floor` for
    /// [`Placer::place_into_within`]. 0 when a value is not finite, the
    /// spans do not share `dn`, `|N|` may come within `1e-6` of 0, or the
    /// lighting is outside the bound's domain (`monotone`).
    pub fn admissible_over(&self, spans: &[Span]) -> f64 {
        let Some(first) = spans.first().filter(|_| self.monotone) else {
            return 0.0;
        };
        let (mut r2_lo, mut r2_hi) = (f64::INFINITY, 0.0f64);
        let (mut l_lo, mut l_hi) = (f64::INFINITY, f64::NEG_INFINITY);
        let (mut h_lo, mut h_hi) = (f64::INFINITY, f64::NEG_INFINITY);
        let mut finite = first.dn.is_finite();
        for s in spans {
            finite &= s.n.is_finite() && s.dn == first.dn;
            // Each span's ranges on [0, last] exactly as its own bound
            // evaluates them, then their union.
            let last = s.len().saturating_sub(1) as f64;
            let shape = Shape::new(self, s);
            let (lo, hi) = shape.squared_radii(0.0, last);
            (r2_lo, r2_hi) = (r2_lo.min(lo), r2_hi.max(hi));
            let (lo, hi) = shape.dl.ends(0.0, last);
            (l_lo, l_hi) = (l_lo.min(lo), l_hi.max(hi));
            let (lo, hi) = shape.dh.ends(0.0, last);
            (h_lo, h_hi) = (h_lo.min(lo), h_hi.max(hi));
        }
        // NaN anywhere (f64::min and max skip it): no floor.
        if !finite {
            return 0.0;
        }
        self.bound_ranges(
            (r2_lo, r2_hi),
            first.dn.as_dvec3().length_squared(),
            (l_lo, l_hi),
            (h_lo, h_hi),
        )
    }

    /// A triangle's `spans` (in row order, as the pipeline gives them) in
    /// groups of one [`STRIP`] of rows each, with each group's floor
    /// ([`Placer::floor_of`] the group), in order. Both backends'
    /// `shade_spans`, the bound check and the atlas take their groups from
    /// here.
    pub fn floors<'a>(&'a self, spans: &'a [Span]) -> impl Iterator<Item = (&'a [Span], f64)> + 'a {
        spans
            .chunk_by(|a, b| a.y / STRIP == b.y / STRIP)
            .map(|g| (g, self.floor_of(g)))
    }

    /// The bound from a piece's ranges of `|N|²` and of the numerators
    /// `N·L` and `N·H`, and `|dn|² = dd`: one path for a span's piece and
    /// for the union over spans. 0 where `|N|` may come within `1e-6` of 0.
    #[inline(always)]
    fn bound_ranges(&self, r2: (f64, f64), dd: f64, dl: (f64, f64), dh: (f64, f64)) -> f64 {
        let (inv_min, inv_max) = inverse_radii(r2);
        if degenerate(inv_min) {
            return 0.0;
        }
        self.bound(
            inv_min,
            dd.sqrt(),
            range_of(dl, inv_min, inv_max),
            range_of(dh, inv_min, inv_max),
        )
    }

    /// The admissible length from the ranges of `N̂·L` and `N̂·H` on a
    /// piece, `1/min|N|` there and `|dn|` (docs/method.md §3.10).
    fn bound(&self, inv_min: f64, dn: f64, dl: (f64, f64), dh: (f64, f64)) -> f64 {
        let ((dl_lo, dl_hi), (x_lo, x_hi)) = (dl, dh);
        let s = self.s;
        // The clamps' kinks: u·L or (for s < 2) u·H crossing 0 inside.
        let kink = (dl_lo < 0.0 && dl_hi > 0.0) || (s < 2.0 && x_lo < 0.0 && x_hi > 0.0);
        let diffuse_on = dl_hi > 0.0;
        let spec_on = x_hi > 0.0;
        let (xl, xh) = (x_lo.max(0.0), x_hi.max(0.0));
        // x^{s−2} over [xl, xh]: its largest value (the end it grows toward).
        let p2 = if !spec_on {
            0.0
        } else if s >= 2.0 {
            powi(xh, self.floor2) * SLACK
        } else {
            xl.powf(s - 2.0) * SLACK
        };
        let p1 = if s >= 1.0 {
            p2 * xh
        } else {
            xl.powf(s - 1.0) * SLACK
        };
        let spec_hi = self.ks * p1 * xh;
        let spec_lo = if xl <= 0.0 {
            0.0
        } else if s >= 2.0 {
            self.ks * powi(xl, self.ceil0) * SHRINK
        } else {
            self.ks * xl.powf(s) * SHRINK
        };
        // The clamp at 1, per channel: a channel whose unclamped range
        // straddles 1 may have a kink; one entirely above is constant.
        let mut d = 0.0f64;
        let mut live = false;
        // How far a straddling channel may rise above 1.
        let mut over = 0.0f64;
        for c in 0..3 {
            let (a_c, d_c) = (self.ambient[c], self.diffuse[c]);
            let lo = a_c + d_c * dl_lo.max(0.0) + spec_lo;
            let hi = a_c + d_c * dl_hi.max(0.0) + spec_hi;
            if lo >= 1.0 {
                continue;
            }
            live = true;
            over = over.max(hi - 1.0);
            d = d.max(d_c);
        }
        if !live {
            return f64::INFINITY;
        }
        if !diffuse_on {
            d = 0.0;
        }
        let u1 = dn * inv_min;
        let u2 = 3.0 * u1 * u1;
        let (g2, g1, gk) = if spec_on {
            let (one_lo, root_lo) = (1.0 - xl * xl, (1.0 - xl * xl).sqrt());
            (
                (p2 * one_lo).min(self.peak2),
                p1,
                (p1 * root_lo).min(self.peak1),
            )
        } else {
            (0.0, 0.0, 0.0)
        };
        let k = (d + self.ks * s * gk) * u1 * SLACK;
        let m = (d * u2 + self.ks * (s * (s - 1.0).abs() * g2 * u1 * u1 + s * g1 * u2)) * SLACK;
        let h_kink = 2.0 * self.t / k;
        if kink {
            return h_kink;
        }
        // The clamp at 1 errs by at most the overshoot of the clamped
        // endpoint beyond the smooth bound (docs/method.md §3.10).
        let room = self.t - over.max(0.0) * SLACK;
        if room > 0.0 {
            h_kink.max((8.0 * room / m).sqrt())
        } else {
            h_kink
        }
    }
}

/// `x^e` by squaring, in `f64` (`x ∈ [0, 1]`; its rounding, at most
/// `2·log2 e` relative roundings of `2^-53`, is within [`SLACK`]).
#[inline]
fn powi(x: f64, mut e: u32) -> f64 {
    let (mut base, mut acc) = (x, 1.0);
    while e > 0 {
        if e & 1 == 1 {
            acc *= base;
        }
        base *= base;
        e >>= 1;
    }
    acc
}

/// Segments of at most `⌊h⌋` pixels (at least 1) that a piece of `len ≥ 1`
/// pixels needs; `!(h ≥ 1)` (NaN too) means 1-pixel segments.
#[inline]
fn segments_needed(len: usize, h: f64) -> usize {
    let h = if h >= 1.0 {
        h.min(len as f64) as usize
    } else {
        1
    };
    len.div_ceil(h)
}

/// A linear function `p + q·t` of the span's pixel: `N(t)·V` for a fixed `V`.
#[derive(Clone, Copy, Debug)]
struct Line {
    p: f64,
    q: f64,
}

impl Line {
    /// Where it crosses 0 (NaN if it does not).
    fn root(&self) -> f64 {
        let t = -self.p / self.q;
        if t.is_finite() { t } else { f64::NAN }
    }

    /// Smallest and largest value on `[a, b]`: its ends'.
    fn ends(&self, a: f64, b: f64) -> (f64, f64) {
        let (na, nb) = (self.p + self.q * a, self.p + self.q * b);
        (na.min(nb), na.max(nb))
    }

    /// `N(t)·v` of `span`'s normal.
    fn new(span: &Span, v: DVec3) -> Line {
        Line {
            p: span.n.as_dvec3().dot(v),
            q: span.dn.as_dvec3().dot(v),
        }
    }
}

/// Bounds on `N·V/|N|` where the numerator lies in `(lo, hi)` and `1/|N|` in
/// `[inv_max, inv_min]` (the numerator's range on a piece is its ends', as
/// it is linear). Only the signs of the negative bounds are used, and the
/// slack keeps them.
#[inline]
fn range_of((lo, hi): (f64, f64), inv_min: f64, inv_max: f64) -> (f64, f64) {
    let hi = hi * if hi > 0.0 { inv_min } else { inv_max };
    let lo = lo * if lo >= 0.0 { inv_max } else { inv_min };
    (lo.max(-1.0) * SHRINK, hi.min(1.0) * SLACK)
}

/// A span's normal as the placement sees it: `|N(t)|² = nn + 2·nd·t + dd·t²`
/// and the two dot products, in `f64` from the span's `f32` values.
#[derive(Clone, Copy, Debug)]
pub struct Shape {
    nn: f64,
    nd: f64,
    dd: f64,
    /// Where `|N(t)|²` is smallest on the whole line (`−∞` if `dn = 0`).
    t_star: f64,
    /// `N(t)·L` and `N(t)·H`.
    dl: Line,
    dh: Line,
}

impl Shape {
    /// The shape of `span`'s normal under `placer`'s light.
    pub fn new(placer: &Placer, span: &Span) -> Shape {
        Shape::with_lines(span, Line::new(span, placer.l), Line::new(span, placer.h))
    }

    fn with_lines(span: &Span, dl: Line, dh: Line) -> Shape {
        let (n, dn) = (span.n.as_dvec3(), span.dn.as_dvec3());
        let (dd, nd) = (dn.length_squared(), n.dot(dn));
        Shape {
            nn: n.length_squared(),
            nd,
            dd,
            t_star: if dd > 0.0 {
                -nd / dd
            } else {
                f64::NEG_INFINITY
            },
            dl,
            dh,
        }
    }

    /// Smallest and largest `|N(t)|²` on `[a, b]`: the quadratic is
    /// largest at an end, smallest at `t* = −nd/dd` clamped to `[a, b]`.
    fn squared_radii(&self, a: f64, b: f64) -> (f64, f64) {
        let r2 = |t: f64| (self.nn + (2.0 * self.nd + self.dd * t) * t).max(0.0);
        let (ra, rb) = (r2(a), r2(b));
        (ra.min(rb).min(r2(self.t_star.clamp(a, b))), ra.max(rb))
    }
}

/// Largest and smallest `1/|N|` (in that order) where `|N|²` lies in
/// `(lo, hi)`: reciprocals, so that the callers multiply.
#[inline]
fn inverse_radii((lo, hi): (f64, f64)) -> (f64, f64) {
    ((SLACK / lo).sqrt(), (SHRINK / hi).sqrt())
}

/// Whether `|N|` may come within `1e-6` of 0 (`1/|N|` reaches `1e6`); NaN
/// counts as degenerate.
#[inline]
fn degenerate(inv_min: f64) -> bool {
    inv_min.partial_cmp(&(1.0 / DEGENERATE)) != Some(std::cmp::Ordering::Less)
}

/// The adaptive method with a budget of `T` levels, scalar.
///
/// Its derivation assumes a constant `L` and `H` (a directional light and
/// an infinite viewer): `segshade`'s facade refuses it a local lighting
/// (`Method::needs_constant_light`). Given one directly, it uses the
/// lighting's constant `l()` and `h()` for the placement (its endpoints
/// are lit at their positions), and its error claims do not hold.
#[derive(Clone, Copy, Debug)]
pub struct Adaptive {
    lighting: Lighting,
    placer: Placer,
    hundredths: u32,
}

impl Adaptive {
    /// The adaptive method for `lighting` with an interpolation budget of
    /// `hundredths / 100` 8-bit levels ([`DEFAULT_BUDGET`]: half a level).
    pub fn new(lighting: Lighting, hundredths: u32) -> Adaptive {
        Adaptive::with_costs(lighting, hundredths, Costs::SCALAR)
    }

    /// [`Adaptive::new`] lighting at every pixel where a backend's `costs`
    /// do ([`Costs`]): with [`Costs::LANES`], the frames of the SIMD
    /// backend's placement.
    pub fn with_costs(lighting: Lighting, hundredths: u32, costs: Costs) -> Adaptive {
        Adaptive {
            lighting,
            placer: Placer::with_costs(&lighting, hundredths, costs),
            hundredths,
        }
    }

    /// Light and material.
    pub fn lighting(&self) -> &Lighting {
        &self.lighting
    }

    /// The budget in hundredths of a level.
    pub fn budget(&self) -> u32 {
        self.hundredths
    }

    /// The placement's constants.
    pub fn placer(&self) -> &Placer {
        &self.placer
    }

    /// Shades `span` into `px` as one of a group of spans whose floor
    /// ([`Placer::admissible_over`] the group) is `floor`: what
    /// [`SpanShader::shade_spans`] does for each span of a group.
    pub fn shade_in_group<P: Pixels>(&self, span: &Span, px: &mut P, floor: f64) {
        self.shade_with(span, px, floor, &mut Vec::new());
    }

    /// Shades `span` into `px` with `buf` for the endpoints, in a group
    /// whose floor is `floor` ([`Placer::place_in_group`]).
    fn shade_with<P: Pixels>(&self, span: &Span, px: &mut P, floor: f64, buf: &mut Vec<u32>) {
        let segs = self.placer.place_in_group(span, span.len(), floor, buf);
        fill_segments(&self.lighting, span, &segs, px);
    }

    /// [`SpanShader::shade_span`] given a `floor`.
    fn shade_target(&self, span: &Span, target: SpanTarget<'_>, floor: f64, buf: &mut Vec<u32>) {
        let b = Buffered {
            method: self,
            floor,
            buf: Cell::new(std::mem::take(buf)),
        };
        shade_target(&b, span, target);
        *buf = b.buf.take();
    }
}

impl Shade for Adaptive {
    /// A span alone: a group of one ([`Placer::place_alone`]).
    fn shade<P: Pixels>(&self, span: &Span, px: &mut P) {
        let floor = self.placer.floor_alone(span);
        self.shade_with(span, px, floor, &mut Vec::new());
    }
}

/// [`Adaptive`] with a floor and a borrowed endpoint buffer, as one [`Shade`].
struct Buffered<'a> {
    method: &'a Adaptive,
    floor: f64,
    buf: Cell<Vec<u32>>,
}

impl Shade for Buffered<'_> {
    fn shade<P: Pixels>(&self, span: &Span, px: &mut P) {
        let mut buf = self.buf.take();
        self.method.shade_with(span, px, self.floor, &mut buf);
        self.buf.set(buf);
    }
}

impl SpanShader for Adaptive {
    /// The endpoint buffer, reused from span to span.
    type Scratch = Vec<u32>;
    /// A span alone: a group of one ([`Placer::place_alone`]).
    fn shade_span(&self, span: &Span, target: SpanTarget<'_>, scratch: &mut Vec<u32>) {
        let floor = self.placer.floor_alone(span);
        self.shade_target(span, target, floor, scratch);
    }

    /// Each group of one [`STRIP`] of rows is bounded once
    /// ([`Placer::floors`]), then each span is placed in it
    /// ([`Placer::place_in_group`]).
    fn shade_spans(&self, spans: &[Span], band: &mut Band<'_>, scratch: &mut Vec<u32>) {
        for (group, floor) in self.placer.floors(spans) {
            for s in group {
                self.shade_target(s, band.span_target(s), floor, scratch);
            }
        }
    }
}
