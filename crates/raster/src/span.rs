//! The rules every method and backend shares along a span, each written
//! once: what a span is ([`Span`]) and the pixels it may write
//! ([`SpanTarget`]); how depth, normal and Gouraud intensity step from pixel
//! to pixel ([`Span::depth_at`], [`Span::normal_at`], [`Span::intensity_at`]);
//! and where the digital segments of the hybrid method lie ([`Segments`]).
//! The screen-space vertex the triangle setup starts from ([`ScreenVertex`])
//! lives here too, so that setup and pipeline both depend on this module
//! and not on each other.

use glam::{DVec3, Vec3};

/// A vertex in screen space: pixel coordinates (row 0 at the top), depth in
/// `[0, 1]` and its normal. Gouraud's vertex intensities are not part of
/// it: the pipeline asks the shader for them
/// ([`SpanShader::light_vertex`](crate::SpanShader::light_vertex)).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ScreenVertex {
    /// Horizontal pixel coordinate.
    pub x: f32,
    /// Vertical pixel coordinate, down.
    pub y: f32,
    /// Depth, smaller is nearer.
    pub z: f32,
    /// Vertex normal (world space).
    pub n: Vec3,
}

/// One row of one triangle: pixels `x0..x1` (half-open) of row `y`, with the
/// attribute values at the centre of pixel `x0` and their per-pixel increments.
///
/// Pixel `i` of the span (`x0 + i`) has depth `z + dz·i` and normal
/// `n + dn·i`, each one unfused `f32` multiply and one add
/// ([`Span::depth_at`], [`Span::normal_at`]), in every method and backend,
/// so that coverage and visibility never differ between them. The paper
/// accumulates `ΔN·L` by repeated addition, which equals `n + dn·(k·L)` in
/// exact arithmetic; the product form avoids the addition's rounding drift
/// along long spans at the same cost.
// `repr(C)`, the row's own fields first and the triangle's after them, so
// that the span generator writes a row's values and copies the rest from
// one per-triangle template in a few wide moves.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C)]
pub struct Span {
    /// Row (0 at the top).
    pub y: u32,
    /// First pixel.
    pub x0: u32,
    /// One past the last pixel.
    pub x1: u32,
    /// Depth at `x0` (NDC depth mapped to `[0, 1]`; smaller is nearer).
    pub z: f32,
    /// Interpolated (not normalised) vertex normal at `x0`.
    pub n: Vec3,
    /// Gouraud intensity (RGB) at `x0`; zero unless the shader asked for it
    /// ([`SpanShader::needs_vertex_intensity`](crate::SpanShader::needs_vertex_intensity)).
    pub c: Vec3,
    /// Depth increment per pixel.
    pub dz: f32,
    /// Normal increment per pixel (the paper's `ΔN`).
    pub dn: Vec3,
    /// Gouraud intensity increment per pixel.
    pub dc: Vec3,
    /// Normal increment per row (the triangle's plane gradient in `y`),
    /// for shaders that sample the normal plane off the span.
    pub dndy: Vec3,
    /// A pixel `(x, y)` fixed for the whole triangle (the pixel holding its
    /// first snapped vertex), where the normal plane is [`Span::n_anchor`].
    pub anchor: [i32; 2],
    /// The normal plane at the centre of [`Span::anchor`], the same in every
    /// span of the triangle: with [`Span::plane_normal`], a shader computes
    /// the normal at any pixel centre from the triangle alone, whichever
    /// span (band, thread) it is in.
    pub n_anchor: Vec3,
    /// The depth plane at the centre of [`Span::anchor`] ([`Span::plane_depth`]);
    /// zero unless the shader asked for it
    /// ([`SpanShader::needs_depth_plane`](crate::SpanShader::needs_depth_plane)).
    pub z_anchor: f32,
    /// Depth increment per row (the depth plane's gradient in `y`); zero
    /// unless the shader asked for it, like [`Span::z_anchor`].
    pub dzdy: f32,
}

impl Span {
    /// Number of pixels, `x1 - x0` (0 when `x1 ≤ x0`).
    #[inline]
    pub fn len(&self) -> usize {
        self.x1.saturating_sub(self.x0) as usize
    }

    /// Whether the span has no pixels.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Depth of pixel `i`: `z + dz·i`, one unfused multiply and one add (the
    /// shared rule of visibility).
    #[inline(always)]
    pub fn depth_at(&self, i: usize) -> f32 {
        self.z + self.dz * i as f32
    }

    /// Interpolated (unnormalised) normal of pixel `i`: `n + dn·i`, one
    /// unfused multiply and one add per component.
    #[inline(always)]
    pub fn normal_at(&self, i: usize) -> Vec3 {
        self.n + self.dn * i as f32
    }

    /// The normal plane at the centre of pixel `(x, y)` of the image:
    /// `n_anchor + dn·(x − ax) + dndy·(y − ay)`, unfused, in that order
    /// (the same value from every span of the triangle).
    #[inline(always)]
    pub fn plane_normal(&self, x: i64, y: i64) -> Vec3 {
        let dx = (x - self.anchor[0] as i64) as f32;
        let dy = (y - self.anchor[1] as i64) as f32;
        (self.n_anchor + self.dn * dx) + self.dndy * dy
    }

    /// The screen point of pixel `i`: its centre `(x0 + i + 0.5, y + 0.5)`
    /// and its depth [`Span::depth_at`] — where a local lighting takes the
    /// pixel's world position (`segshade_scene::Lighting::position`).
    #[inline(always)]
    pub fn screen_at(&self, i: usize) -> Vec3 {
        Vec3::new(
            (self.x0 as usize + i) as f32 + 0.5,
            self.y as f32 + 0.5,
            self.depth_at(i),
        )
    }

    /// [`Span::screen_at`] in `f64`, its depth `z + dz·i` taken in `f64`: the
    /// screen point where the ground truth (and its bounds) unproject pixel `i`.
    #[inline]
    pub fn screen_at_f64(&self, i: usize) -> DVec3 {
        DVec3::new(
            (self.x0 as usize + i) as f64 + 0.5,
            self.y as f64 + 0.5,
            self.z as f64 + self.dz as f64 * i as f64,
        )
    }

    /// The depth plane at the centre of pixel `(x, y)` of the image:
    /// `z_anchor + dz·(x − ax) + dzdy·(y − ay)`, unfused, in that order —
    /// [`Span::plane_normal`]'s rule for the depth.
    #[inline(always)]
    pub fn plane_depth(&self, x: i64, y: i64) -> f32 {
        let dx = (x - self.anchor[0] as i64) as f32;
        let dy = (y - self.anchor[1] as i64) as f32;
        (self.z_anchor + self.dz * dx) + self.dzdy * dy
    }

    /// The screen point of the centre of pixel `(x, y)` on the triangle's
    /// plane: `(x + 0.5, y + 0.5, plane_depth(x, y))`, where a local
    /// lighting takes a sample's world position off the span.
    #[inline(always)]
    pub fn plane_screen(&self, x: i64, y: i64) -> Vec3 {
        Vec3::new(x as f32 + 0.5, y as f32 + 0.5, self.plane_depth(x, y))
    }

    /// Gouraud intensity of pixel `i`: `c + dc·i`, unfused like the others.
    #[inline(always)]
    pub fn intensity_at(&self, i: usize) -> Vec3 {
        self.c + self.dc * i as f32
    }
}

/// Exactly the pixels of one span: `color[i]` and `depth[i]` are pixel `x0 + i`.
pub struct SpanTarget<'a> {
    /// Packed RGBA8 colours ([`crate::pack_rgba`]).
    pub color: &'a mut [u32],
    /// Depth buffer; a fragment is kept where its depth is `<` the stored one.
    pub depth: &'a mut [f32],
    /// When the frame captures intensities: the RGB intensity of each kept
    /// pixel before quantisation (clamped to `[0, 1]`).
    pub intensity: Option<&'a mut [Vec3]>,
}

impl SpanTarget<'_> {
    /// How many of `span`'s pixels this target holds: `span.len()`, or fewer
    /// where the target is shorter. A shader shades only those.
    #[inline(always)]
    pub fn width(&self, span: &Span) -> usize {
        span.len().min(self.color.len()).min(self.depth.len())
    }

    /// Stores the packed colour `color` at every pixel `i` of `span` that
    /// passes the depth test (`span.depth_at(i) <` the stored depth, which
    /// it replaces): a constant, depth-tested fill. The intensity capture is
    /// left alone.
    #[inline]
    pub fn fill_tested(&mut self, span: &Span, color: u32) {
        let pixels = self.color.iter_mut().zip(self.depth.iter_mut());
        for (i, (c, d)) in pixels.enumerate() {
            let z = span.depth_at(i);
            if z < *d {
                *d = z;
                *c = color;
            }
        }
    }
}

/// Where the digital segments of one span lie: the placement of the hybrid
/// method (paper, step 4), kept apart from how the pixels between the
/// endpoints are filled, which stays with each backend.
///
/// Two placements, one type:
///
/// - **uniform** ([`Segments::new`]), the paper's, span-relative: segments
///   start at pixel 0 of the span and step by `L`; the last one ends at the
///   span's last pixel `w − 1` and may be shorter. Neighbouring segments
///   share their endpoint, so a span of `w ≥ 1` pixels has
///   `⌈(w − 1)/L⌉ + 1` endpoints, each lit once; endpoint `k` is pixel
///   `min(k·L, w − 1)`. A one-pixel span has one endpoint and no segment; an
///   empty span has neither.
/// - **listed** ([`Segments::listed`]): the endpoint pixels are given, in a
///   caller-owned buffer (an adaptive placement computes them per span):
///   strictly increasing from 0 to `w − 1`, so that the segments again
///   tile the span and share their endpoints.
///
/// Consumers read the placement through this type only: one
/// [`Segment`] at a time ([`Segments::iter`]), endpoint by endpoint
/// ([`Segments::endpoint`], [`Segments::inv_len`]), or as arrays of endpoint
/// pixels and reciprocal lengths that a SIMD backend loads in lanes
/// ([`Segments::write_soa`]). [`Segments::step`], [`Segments::div`] and
/// [`Segments::rem`] speak of the uniform placement's `L`
/// ([`Segments::is_uniform`]); [`Segments::locate`] serves both.
///
/// Divisions by `L` are shifts when `L` is a power of two (the paper's
/// point: `L = 2^k` turns divisions into shifts), so that the per-span
/// arithmetic has no `div` instruction.
///
/// ```
/// use segshade_raster::Segments;
/// let s = Segments::new(10, 4);
/// assert_eq!(s.endpoints(), 3 + 1);
/// let ends: Vec<_> = s.iter().map(|g| (g.a, g.b)).collect();
/// assert_eq!(ends, [(0, 4), (4, 8), (8, 9)]);
/// assert_eq!(s.inv_len(2), 1.0);
/// let buf = [0, 3, 4, 9];
/// let t = Segments::listed(&buf).unwrap();
/// let ends: Vec<_> = t.iter().map(|g| (g.a, g.b)).collect();
/// assert_eq!(ends, [(0, 3), (3, 4), (4, 9)]);
/// assert_eq!((t.width(), t.locate(5)), (10, (2, 1)));
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Segments<'a> {
    w: usize,
    /// The uniform `L` (0 for a listed placement).
    l: usize,
    /// `log2 L` if `L` is a power of two.
    shift: Option<u32>,
    /// The listed placement's endpoint pixels (empty for a uniform one).
    ends: &'a [u32],
}

/// One segment `[a, b]` of a span: pixels `a..b` are filled between the
/// endpoints `a` and `b` (pixel `b` belongs to the next segment, or is the
/// span's last pixel, lit as an endpoint).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// Index of the segment (its first endpoint's index).
    pub k: usize,
    /// First pixel (an endpoint), from the span's start.
    pub a: usize,
    /// Last pixel (the next endpoint); `b > a`.
    pub b: usize,
    /// `1 / (b − a)` in `f32`: the fill's slope is `(I_b − I_a)·inv_len`.
    pub inv_len: f32,
}

impl Segments<'static> {
    /// The paper's placement for a span of `w` pixels and segments of `l`
    /// pixels (`l` is raised to at least 1).
    #[inline(always)]
    pub fn new(w: usize, l: usize) -> Segments<'static> {
        let l = l.max(1);
        Segments {
            w,
            l,
            shift: l.is_power_of_two().then(|| l.trailing_zeros()),
            ends: &[],
        }
    }
}

impl<'a> Segments<'a> {
    /// A listed placement: endpoint `k` is pixel `ends[k]`. `ends` must
    /// start at 0 and increase strictly (the span is `ends[last] + 1`
    /// pixels wide, below 2^24); `None` otherwise. An empty list is the
    /// empty span's placement.
    #[inline]
    pub fn listed(ends: &'a [u32]) -> Option<Segments<'a>> {
        let w = ends.last().map_or(0, |&e| e as usize + 1);
        let ok = ends.first().is_none_or(|&e| e == 0)
            && w <= 1 << 24
            && ends.windows(2).all(|p| p[0] < p[1]);
        ok.then_some(Segments {
            w,
            l: 0,
            shift: None,
            ends,
        })
    }

    /// Whether this is the uniform placement ([`Segments::new`]).
    #[inline(always)]
    pub fn is_uniform(&self) -> bool {
        self.l != 0
    }

    /// The span's width `w`.
    #[inline(always)]
    pub fn width(&self) -> usize {
        self.w
    }

    /// The uniform segment length `L ≥ 1` (every segment's but the
    /// last's); 0 for a listed placement, whose segments have no common
    /// length.
    #[inline(always)]
    pub fn step(&self) -> usize {
        self.l
    }

    /// `x / L` for the uniform placement, a shift when `L` is a power of
    /// two; the segment holding pixel `x` for a listed one.
    #[inline(always)]
    pub fn div(&self, x: usize) -> usize {
        match self.shift {
            Some(s) => x >> s,
            None if self.l == 0 => self.locate_listed(x).0,
            None => x / self.l,
        }
    }

    /// `x mod L` for the uniform placement, a mask when `L` is a power of
    /// two; the offset of pixel `x` into its segment for a listed one.
    #[inline(always)]
    pub fn rem(&self, x: usize) -> usize {
        match self.shift {
            Some(_) => x & (self.l - 1),
            None if self.l == 0 => self.locate_listed(x).1,
            None => x % self.l,
        }
    }

    /// Number of endpoints: `⌈(w − 1)/L⌉ + 1` for `w ≥ 1` (uniform), the
    /// list's length (listed); 0 for an empty span.
    #[inline(always)]
    pub fn endpoints(&self) -> usize {
        if !self.is_uniform() {
            return self.ends.len();
        }
        match self.w {
            0 | 1 => self.w,
            w => self.div(w - 2 + self.l) + 1,
        }
    }

    /// Number of segments: one fewer than the endpoints (0 for `w ≤ 1`).
    #[inline(always)]
    pub fn count(&self) -> usize {
        self.endpoints().saturating_sub(1)
    }

    /// The pixel of endpoint `k` (`k <` [`Segments::endpoints`]):
    /// `min(k·L, w − 1)` (uniform), the list's `k`-th entry (listed).
    #[inline(always)]
    pub fn endpoint(&self, k: usize) -> usize {
        if !self.is_uniform() {
            return self
                .ends
                .get(k)
                .map_or(self.w.saturating_sub(1), |&e| e as usize);
        }
        (k * self.l).min(self.w.saturating_sub(1))
    }

    /// Whether pixel `i < w` of the span is an endpoint (lit, not filled).
    #[inline(always)]
    pub fn is_endpoint(&self, i: usize) -> bool {
        if !self.is_uniform() {
            return i < self.w && self.locate_listed(i).1 == 0;
        }
        i + 1 == self.w || (i < self.w && self.rem(i) == 0)
    }

    /// Segment `k` (`k <` [`Segments::count`]).
    #[inline(always)]
    pub fn segment(&self, k: usize) -> Segment {
        let (a, b) = (self.endpoint(k), self.endpoint(k + 1));
        Segment {
            k,
            a,
            b,
            inv_len: 1.0 / (b - a) as f32,
        }
    }

    /// `1 / len` of segment `k` in `f32`, as [`Segment::inv_len`]: `1/L`
    /// but for the last segment of a uniform placement.
    #[inline(always)]
    pub fn inv_len(&self, k: usize) -> f32 {
        1.0 / (self.endpoint(k + 1) - self.endpoint(k)) as f32
    }

    /// `1 / L` in `f32`: the reciprocal length of every segment but the
    /// last of a uniform placement (`inf` for a listed one).
    #[inline(always)]
    pub fn inv_step(&self) -> f32 {
        1.0 / self.l as f32
    }

    /// The segment holding pixel `i < w − 1` of the span and the offset of
    /// `i` into it: `(k, t)` with `i = endpoint(k) + t`, `t < len_k`.
    #[inline(always)]
    pub fn locate(&self, i: usize) -> (usize, usize) {
        (self.div(i), self.rem(i))
    }

    /// [`Segments::locate`] in a listed placement, by bisection: the last
    /// endpoint at or before `i` (endpoint 0 is pixel 0, so there is one).
    #[inline]
    fn locate_listed(&self, i: usize) -> (usize, usize) {
        let k = self
            .ends
            .partition_point(|&e| e as usize <= i)
            .saturating_sub(1);
        (k, i - self.endpoint(k).min(i))
    }

    /// The segments in order.
    pub fn iter(&self) -> impl Iterator<Item = Segment> + '_ {
        (0..self.count()).map(|k| self.segment(k))
    }

    /// The placement in SoA form, for lanes: `ends[k]` is endpoint `k`'s
    /// pixel as `f32` (exact: pixels are below 2^24 wherever a span is
    /// drawn) for every endpoint, and `inv_len[k]` segment `k`'s reciprocal
    /// length for every segment. Both slices must have room; returns the
    /// number of endpoints written.
    pub fn write_soa(&self, ends: &mut [f32], inv_len: &mut [f32]) -> usize {
        let ne = self.endpoints();
        if !self.is_uniform() {
            // The list itself, read without a per-endpoint dispatch (the
            // same values: `endpoint(k)` is `self.ends[k]`, and the integer
            // difference converts to the same `f32`).
            let e = self.ends;
            for (d, &p) in ends[..ne].iter_mut().zip(e) {
                *d = p as f32;
            }
            let inv = inv_len[..ne.saturating_sub(1)].iter_mut();
            for ((v, &a), &b) in inv.zip(e).zip(e.iter().skip(1)) {
                *v = 1.0 / (b - a) as f32;
            }
            return ne;
        }
        for (k, e) in ends[..ne].iter_mut().enumerate() {
            *e = self.endpoint(k) as u32 as f32;
        }
        for (k, v) in inv_len[..self.count()].iter_mut().enumerate() {
            *v = self.inv_len(k);
        }
        ne
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The placement as the paper states it, written independently.
    fn by_walking(w: usize, l: usize) -> Vec<(usize, usize)> {
        let mut v = Vec::new();
        let mut a = 0;
        while a + 1 < w {
            let b = (a + l).min(w - 1);
            v.push((a, b));
            a = b;
        }
        v
    }

    #[test]
    fn segments_tile_the_span_and_share_their_ends() {
        for l in 1..=20 {
            for w in 0..200 {
                let s = Segments::new(w, l);
                let got: Vec<_> = s.iter().map(|g| (g.a, g.b)).collect();
                assert_eq!(got, by_walking(w, l), "w {w}, L {l}");
                let want_ne = if w == 0 { 0 } else { (w - 1).div_ceil(l) + 1 };
                assert_eq!(s.endpoints(), want_ne, "w {w}, L {l}");
                let ends: Vec<_> = (0..w).filter(|&i| s.is_endpoint(i)).collect();
                assert_eq!(
                    ends,
                    (0..want_ne).map(|k| s.endpoint(k)).collect::<Vec<_>>()
                );
                for g in s.iter() {
                    assert_eq!(g.inv_len, 1.0 / (g.b - g.a) as f32);
                    assert_eq!(g.inv_len, s.inv_len(g.k));
                    assert_eq!(s.locate(g.a), (g.k, 0));
                    for t in 0..g.b - g.a {
                        assert_eq!(s.locate(g.a + t), (g.k, t));
                    }
                }
                let mut ends = vec![0.0; want_ne];
                let mut inv = vec![0.0; want_ne];
                assert_eq!(s.write_soa(&mut ends, &mut inv), want_ne);
                for (k, e) in ends.iter().enumerate() {
                    assert_eq!(*e, s.endpoint(k) as f32);
                }
                for g in s.iter() {
                    assert_eq!(inv[g.k], g.inv_len);
                }
            }
        }
        assert_eq!(Segments::new(5, 0), Segments::new(5, 1));
    }

    #[test]
    fn a_listed_placement_reads_like_a_uniform_one() {
        // Every uniform placement, listed, answers every question alike.
        for l in 1..=12 {
            for w in 0..80 {
                let u = Segments::new(w, l);
                let buf: Vec<u32> = (0..u.endpoints()).map(|k| u.endpoint(k) as u32).collect();
                let s = Segments::listed(&buf).unwrap();
                assert!(!s.is_uniform() && u.is_uniform());
                assert_eq!(
                    (s.width(), s.endpoints(), s.count()),
                    (w, u.endpoints(), u.count())
                );
                assert!(s.iter().eq(u.iter()), "w {w}, L {l}");
                for i in 0..w {
                    assert_eq!(s.is_endpoint(i), u.is_endpoint(i), "w {w}, L {l}, i {i}");
                    if i + 1 < w {
                        assert_eq!(s.locate(i), u.locate(i), "w {w}, L {l}, i {i}");
                    }
                }
                let (mut e1, mut v1) = (vec![0.0; w + 1], vec![0.0; w + 1]);
                let (mut e2, mut v2) = (vec![0.0; w + 1], vec![0.0; w + 1]);
                assert_eq!(s.write_soa(&mut e1, &mut v1), u.write_soa(&mut e2, &mut v2));
                assert_eq!((e1, v1), (e2, v2));
            }
        }
        // Irregular lengths.
        let buf = [0, 1, 5, 6, 13];
        let s = Segments::listed(&buf).unwrap();
        let got: Vec<_> = s.iter().map(|g| (g.a, g.b, g.inv_len)).collect();
        assert_eq!(
            got,
            [(0, 1, 1.0), (1, 5, 0.25), (5, 6, 1.0), (6, 13, 1.0 / 7.0)]
        );
        assert_eq!(s.locate(12), (3, 6));
        assert_eq!(s.locate(5), (2, 0));
        // Not a placement: not from 0, not increasing, repeated.
        for bad in [&[1u32, 4][..], &[0, 4, 3], &[0, 2, 2, 5], &[0, 1 << 24]] {
            assert_eq!(Segments::listed(bad), None, "{bad:?}");
        }
        assert_eq!(Segments::listed(&[]).map(|s| s.endpoints()), Some(0));
        assert_eq!(
            Segments::listed(&[0]).map(|s| (s.width(), s.count())),
            Some((1, 0))
        );
    }

    #[test]
    fn stepping_is_one_multiply_and_one_add() {
        let s = Span {
            z: 0.1,
            dz: 1.0 / 3.0,
            n: Vec3::new(0.3, -0.2, 0.9),
            dn: Vec3::new(1e-3, 7e-4, -3e-3),
            c: Vec3::splat(0.25),
            dc: Vec3::splat(1.0 / 7.0),
            x1: 100,
            ..Span::default()
        };
        for i in 0..100 {
            let t = i as f32;
            assert_eq!(s.depth_at(i).to_bits(), (s.z + s.dz * t).to_bits());
            let n = s.normal_at(i);
            assert_eq!(n.x.to_bits(), (s.n.x + s.dn.x * t).to_bits());
            assert_eq!(n.z.to_bits(), (s.n.z + s.dn.z * t).to_bits());
            assert_eq!(s.intensity_at(i), s.c + s.dc * t);
        }
    }
}
