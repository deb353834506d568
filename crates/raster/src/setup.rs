//! Triangle setup: snapping, the top-left fill rule, attribute planes, spans.
//!
//! Coverage is decided in exact integer arithmetic on vertices snapped to a
//! 1/256-pixel grid, so the fill rule holds without rounding doubt: a pixel
//! centre on an edge shared by two triangles belongs to exactly one of them.
//! Attributes are planes in screen space (docs/design.md §3: affine, no perspective
//! correction), so a span's per-pixel increments are the same for every row of
//! a triangle, as the paper's incremental formulas assume.

use glam::{DVec3, Vec3};

use segshade_scene::{Cull, normal_rescale_exponent};

use crate::{ScreenVertex, Span};

/// Sub-pixel bits: vertices snap to 1/256 of a pixel.
pub const SUBPIXEL_BITS: u32 = 8;
const ONE: i64 = 1 << SUBPIXEL_BITS;
const HALF: i64 = ONE / 2;
/// Vertices farther than this many pixels from the origin are not drawn (the
/// fixed-point edge functions must not overflow); with a normalised mesh in
/// front of the near plane this is never reached.
pub const GUARD_BAND: f32 = (1u32 << 19) as f32;

/// Why a triangle was not set up.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Skip {
    /// Back-facing (clockwise on screen).
    Culled,
    /// A NaN or infinite coordinate.
    Invalid,
    /// Zero area after snapping.
    Degenerate,
    /// No pixel row or column of the image can be covered.
    Offscreen,
    /// A vertex beyond [`GUARD_BAND`].
    Guard,
    /// A vertex on or behind the camera's near plane, as the pipeline marks
    /// its vertices after their transform ([`setup`] of screen-space
    /// vertices never returns it).
    Near,
    /// Front-facing (or turned around) and in the image, but it covers no
    /// pixel centre: its bounding box holds none, or it spans at most
    /// two rows (`SMALL_ROWS`) and none of their pixel centres is inside. There
    /// is nothing to scan-convert, and the pipeline counts it as drawn.
    /// Told apart before the attribute planes are made, the larger part of a
    /// setup — most triangles of a mesh far finer than the pixel grid end
    /// here.
    Empty,
}

/// One edge `a → b` as an integer edge function
/// `E(p) = (p.x − a.x)·dy − (p.y − a.y)·dx`, positive inside, prepared for
/// evaluating one row after another.
#[derive(Clone, Copy, Debug)]
struct Edge {
    dx: i64,
    dy: i64,
    /// The row-independent part of `r` below: `bias + a.x·dy − a.y·dx − 128·dy`,
    /// with `bias` 0 if the edge is top or left (pixels on it are inside), else 1.
    c: i64,
}

impl Edge {
    fn new(a: [i64; 2], b: [i64; 2]) -> Edge {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        // With E > 0 inside and y down, a left edge runs downward (dy > 0) and
        // a top edge is horizontal and runs toward −x. Reversing an edge flips
        // exactly one of these, so two triangles sharing an edge never both
        // claim, nor both drop, a pixel centre lying on it.
        let top_left = dy > 0 || (dy == 0 && dx < 0);
        let bias = if top_left { 0 } else { 1 };
        Edge {
            dx,
            dy,
            c: bias + a[0] * dy - a[1] * dx - HALF * dy,
        }
    }

    /// `|256·dy|`, the divisor of the quotient per row, and its reciprocal
    /// (for [`floor_div`]); only for a non-horizontal edge.
    #[inline]
    fn divisor(&self) -> (i64, f64) {
        let d = (ONE * self.dy).abs();
        (d, 1.0 / d as f64)
    }

    /// The pixels `x` of the row with centre `py` (fixed point) that are
    /// inside this edge, as an inclusive range (possibly empty or unbounded).
    #[inline]
    fn row_range(&self, py: i64) -> (i64, i64) {
        // E(256x + 128, py) ≥ bias  ⟺  256·dy·x ≥ r,  r = c + py·dx.
        let r = self.c + py * self.dx;
        match self.dy {
            0 if r <= 0 => (i64::MIN, i64::MAX),
            0 => (1, 0),
            // x ≥ ⌈r / 256dy⌉ = −⌊−r / 256dy⌋.
            dy if dy > 0 => {
                let (d, inv_d) = self.divisor();
                (-floor_div(-r, d, inv_d), i64::MAX)
            }
            // x ≤ ⌊r / 256dy⌋ = ⌊−r / |256dy|⌋.
            _ => {
                let (d, inv_d) = self.divisor();
                (i64::MIN, floor_div(-r, d, inv_d))
            }
        }
    }
}

/// [`Edge::row_range`] stepped from row to row, exactly: the quotient
/// `q = ⌊−r / d⌋` and its remainder `m ∈ [0, d)` advance by the constant
/// quotient and remainder of one row's change of `−r` (`−256·dx`), with one
/// carry — two additions and a compare a row instead of a division. The
/// same integers as the direct form, so the spans are the same whatever row
/// the stepping starts from (a band's first).
///
/// A horizontal edge (`dy = 0`) steps `r` itself in `q` (by `tq = 256·dx`,
/// with no remainder: `d` is never reached), for its test `r ≤ 0`.
#[derive(Clone, Copy, Debug)]
struct EdgeStep {
    q: i64,
    m: i64,
    tq: i64,
    tm: i64,
    d: i64,
}

impl Edge {
    /// The stepper at the row with centre `py`.
    fn step_from(&self, py: i64) -> EdgeStep {
        let r = self.c + py * self.dx;
        let dr = ONE * self.dx;
        if self.dy == 0 {
            return EdgeStep {
                q: r,
                m: 0,
                tq: dr,
                tm: 0,
                d: 1,
            };
        }
        // Euclidean quotients and remainders by the estimated division
        // (`floor_div`: exact, without an integer division instruction).
        let (a, t) = (-r, -dr);
        let (d, inv_d) = self.divisor();
        let (q, tq) = (floor_div(a, d, inv_d), floor_div(t, d, inv_d));
        EdgeStep {
            q,
            m: a - q * d,
            tq,
            tm: t - tq * d,
            d,
        }
    }
}

impl EdgeStep {
    /// On to the next row.
    #[inline]
    fn advance(&mut self) {
        self.q += self.tq;
        self.m += self.tm;
        if self.m >= self.d {
            self.m -= self.d;
            self.q += 1;
        }
    }
}

/// `⌊a / d⌋` for `d ≥ 256` and `|a| < 2^59` (the edge functions' ranges: `d`
/// is 256 times a non-zero integer), given `inv_d = 1/d`: a floating-point
/// estimate made exact by integer checks. Integer division costs tens of
/// cycles and every row of every triangle needs three; this needs one
/// multiplication in `f64` and two in `i64`. Converting `a` to `f64` is off
/// by at most 2^6 and the product by a relative 2^-52, so the estimate is off
/// by less than 1 and one step each way corrects it.
#[inline]
fn floor_div(a: i64, d: i64, inv_d: f64) -> i64 {
    let mut q = (a as f64 * inv_d).floor() as i64;
    if q * d > a {
        q -= 1;
    }
    if (q + 1) * d <= a {
        q += 1;
    }
    q
}

/// An attribute plane `v(x, y) = v0 + vx·(x − x_ref) + vy·(y − y_ref)`.
#[derive(Clone, Copy, Debug)]
struct Plane {
    v0: f64,
    vx: f64,
    vy: f64,
}

impl Plane {
    /// The plane at `(x, y)` from the reference point: `(v0 + vx·x) +
    /// vy·y`, unfused, rounded to `f32` — the one evaluation every span
    /// value and anchor value comes from.
    #[inline(always)]
    fn at(&self, x: f64, y: f64) -> f32 {
        (self.v0 + self.vx * x + self.vy * y) as f32
    }
}

/// The roles of a triangle's three edges, which bound each row's pixels:
/// an edge running down the screen (`dy > 0`) is a left edge, bounding `x`
/// below; one running up is a right edge, bounding it above; a horizontal
/// edge admits or rejects whole rows. A triangle of non-zero area has two
/// left edges and a right one, or one and two, or one of each and a
/// horizontal edge — [`TriangleSetup`] keeps its edges in that order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Shape {
    /// Left, left, right.
    TwoLeft,
    /// Left, right, right.
    TwoRight,
    /// Left, right, horizontal.
    Flat,
}

impl Shape {
    /// The shape of `edges` and the edges in its order; `None` for edges no
    /// triangle of non-zero area has.
    fn of(edges: [Edge; 3]) -> Option<(Shape, [Edge; 3])> {
        let [a, b, c] = edges;
        let sign = |e: &Edge| e.dy.signum();
        let key = [sign(&a), sign(&b), sign(&c)];
        Some(match key {
            [1, 1, -1] => (Shape::TwoLeft, [a, b, c]),
            [1, -1, 1] => (Shape::TwoLeft, [a, c, b]),
            [-1, 1, 1] => (Shape::TwoLeft, [b, c, a]),
            [1, -1, -1] => (Shape::TwoRight, [a, b, c]),
            [-1, 1, -1] => (Shape::TwoRight, [b, a, c]),
            [-1, -1, 1] => (Shape::TwoRight, [c, a, b]),
            [1, -1, 0] => (Shape::Flat, [a, b, c]),
            [-1, 1, 0] => (Shape::Flat, [b, a, c]),
            [1, 0, -1] => (Shape::Flat, [a, c, b]),
            [-1, 0, 1] => (Shape::Flat, [c, a, b]),
            [0, 1, -1] => (Shape::Flat, [b, c, a]),
            [0, -1, 1] => (Shape::Flat, [c, b, a]),
            _ => return None,
        })
    }
}

/// Four [`Plane`]s side by side — the depth and the normal's three
/// components — so that a row evaluates them in one vector of `f64`s with
/// the same unfused operations, in the same order, as one plane at a time.
#[derive(Clone, Copy, Debug)]
struct Planes4 {
    v0: [f64; 4],
    vx: [f64; 4],
    vy: [f64; 4],
}

impl Planes4 {
    fn of(p: [Plane; 4]) -> Planes4 {
        Planes4 {
            v0: p.map(|p| p.v0),
            vx: p.map(|p| p.vx),
            vy: p.map(|p| p.vy),
        }
    }

    /// The four planes at `(x, y)` from the reference point, each by
    /// [`Plane::at`].
    #[inline(always)]
    fn at(&self, x: f64, y: f64) -> [f32; 4] {
        std::array::from_fn(|i| {
            let (v0, vx, vy) = (self.v0[i], self.vx[i], self.vy[i]);
            Plane { v0, vx, vy }.at(x, y)
        })
    }
}

/// A triangle ready to be scan-converted: edges, the rows it may cover, and
/// attribute planes.
#[derive(Clone, Debug)]
pub struct TriangleSetup {
    /// The edges: in the order of their roles ([`Shape`]) for a triangle
    /// whose spans are stepped, as snapped for one whose spans are read.
    edges: [Edge; 3],
    x_ref: f64,
    y_ref: f64,
    /// The depth plane and the normal's three, side by side
    /// (`Span::z`, `Span::n`).
    zn: Planes4,
    c: Option<[Plane; 3]>,
    rows: (u32, u32),
    /// For a small triangle ([`Walk::Read`]), each row's covered pixels
    /// `x0..x1` (`x0 == x1`: none); zero for a taller one.
    cover: [[u32; 2]; SMALL_ROWS],
    width: u32,
    /// The depth plane's row gradient and value at the anchor pixel
    /// (`Span::dzdy`, `Span::z_anchor`), and the normal plane's row
    /// gradient, anchor pixel and value there (`Span::dndy`,
    /// `Span::anchor`, `Span::n_anchor`).
    dzdy: f32,
    z_anchor: f32,
    dndy: Vec3,
    anchor: [i32; 2],
    n_anchor: Vec3,
    walk: Walk,
}

/// Triangles of at most this many rows have their rows' coverage found in
/// their setup, before their attribute planes: a triangle that covers no
/// pixel centre is then skipped ([`Skip::Empty`]) without them, and its
/// spans are read, not stepped. Most triangles of a mesh finer than the
/// pixel grid are this small, and many of them cover nothing (on a
/// 10^6-triangle sphere at 1024², one in six of those with a pixel centre
/// in their bounding box; on the teapot two in five).
const SMALL_ROWS: usize = 2;

/// Whether a triangle of rows `r0..r1` is small ([`SMALL_ROWS`]): its
/// setup finds its rows' coverage, and its spans are read from it.
#[inline(always)]
fn is_small(r0: u32, r1: u32) -> bool {
    (r1 - r0) as usize <= SMALL_ROWS
}

/// How a triangle's spans are found row by row.
#[derive(Clone, Copy, Debug)]
enum Walk {
    /// A small triangle ([`SMALL_ROWS`]): each row's covered pixels are
    /// found in its setup ([`TriangleSetup`]'s `cover`) and read back. Its
    /// edges need no roles, and it is never given a [`Shape`].
    Read,
    /// A taller one: its coverage stepped from row to row along edges in
    /// this shape's order.
    Step(Shape),
}

/// `round(256·v)`, halves away from zero, for a finite `v` within the guard
/// band: as `f64::round`, but as `⌊|x| + ½⌋` with the sign put back —
/// exact, since `|x| < 2^28` leaves `|x| + ½` exact in `f64` — which
/// compiles to one rounding instruction where `round` needs several.
#[inline]
fn snap(v: f32) -> i64 {
    let x = v as f64 * ONE as f64;
    (x.abs() + 0.5).floor().copysign(x) as i64
}

/// The rows `y` whose pixel centre `y + ½` lies in `[lo, hi]` (fixed point).
fn centre_rows(lo: i64, hi: i64) -> (i64, i64) {
    (
        -(-(lo - HALF)).div_euclid(ONE),
        (hi - HALF).div_euclid(ONE) + 1,
    )
}

/// Sets up a triangle for an image of `width × height`. With [`Cull::Back`],
/// clockwise (back-facing) triangles are culled; with [`Cull::None`], they
/// are turned around. With `intensity` (the three vertices' Gouraud
/// intensities, in the order of `v`), spans interpolate them too. Spans
/// carry the depth plane ([`Span::z_anchor`], [`Span::dzdy`]) always.
pub fn setup(
    v: &[ScreenVertex; 3],
    width: u32,
    height: u32,
    cull: Cull,
    intensity: Option<[Vec3; 3]>,
) -> Result<TriangleSetup, Skip> {
    let sc = screen(&v.map(|q| Snapped::of(&q)), width, height, cull);
    match sc.skip {
        Some(skip) => Err(skip),
        None => setup_screened::<true>(&sc, width, || (*v, intensity)),
    }
}

/// A vertex snapped to the sub-pixel grid, or why it cannot be drawn: the
/// part of a triangle's setup that depends on one vertex alone, found once
/// per vertex by the pipeline (a vertex of a closed mesh is shared by about
/// six triangles).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Snapped {
    x: i32,
    y: i32,
    class: VertexClass,
}

/// What a vertex allows, worst last (a triangle takes its worst vertex's).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum VertexClass {
    Drawable,
    /// Beyond [`GUARD_BAND`].
    Guard,
    /// A NaN or infinite coordinate.
    Invalid,
    /// On or behind the near plane (marked by the pipeline).
    Near,
}

impl Snapped {
    /// Stands in for a vertex index out of range.
    pub(crate) const INVALID: Snapped = Snapped {
        x: 0,
        y: 0,
        class: VertexClass::Invalid,
    };

    /// The vertex `v` snapped (fixed point, `|x|, |y| ≤ 2^27` within the
    /// guard band, so `i32`), or its class if it cannot be drawn.
    #[inline]
    pub(crate) fn of(v: &ScreenVertex) -> Snapped {
        let class = if !(v.x.is_finite() && v.y.is_finite() && v.z.is_finite()) {
            VertexClass::Invalid
        } else if v.x.abs() > GUARD_BAND || v.y.abs() > GUARD_BAND {
            VertexClass::Guard
        } else {
            return Snapped {
                x: snap(v.x) as i32,
                y: snap(v.y) as i32,
                class: VertexClass::Drawable,
            };
        };
        Snapped { x: 0, y: 0, class }
    }

    /// [`Snapped::of`] a vertex that lies on or behind the near plane if
    /// `behind`: its triangles are skipped as [`Skip::Near`], before any
    /// other test.
    #[inline]
    pub(crate) fn of_marked(v: &ScreenVertex, behind: bool) -> Snapped {
        match behind {
            true => Snapped {
                x: 0,
                y: 0,
                class: VertexClass::Near,
            },
            false => Snapped::of(v),
        }
    }
}

/// What a triangle's snapped positions alone decide, before its edges and
/// planes: whether it is skipped and why, and if not, its vertices in
/// counter-clockwise order and its rows ([`screen`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Screened {
    /// Why the triangle is skipped, or `None` if it is to be set up.
    pub(crate) skip: Option<Skip>,
    /// The snapped vertices, counter-clockwise (a clockwise triangle that
    /// is not culled is turned around), and which of the given vertices
    /// each is.
    p: [[i64; 2]; 3],
    order: [usize; 3],
    /// The rows whose pixel centres the bounding box holds, in the image.
    rows: (u32, u32),
}

impl Screened {
    /// The rows whose pixel centres the bounding box holds (`r0..r1`, in
    /// the image; for a triangle that is not skipped).
    pub(crate) fn rows(&self) -> (u32, u32) {
        self.rows
    }
}

/// The tests on a triangle's snapped vertices (`s[i]` is [`Snapped::of`]
/// or [`Snapped::of_marked`] of vertex `i`), in the order [`setup`] takes
/// them: a vertex behind the near plane, then a non-finite one, then one
/// beyond the guard band; zero area; culling; the bounding box off the
/// image, then holding no pixel centre. Each test returns as soon as it
/// fails, so that a culled triangle (half of a closed mesh) costs the
/// area's two products and little more.
#[inline(always)]
pub(crate) fn screen(s: &[Snapped; 3], width: u32, height: u32, cull: Cull) -> Screened {
    let skipped = |skip| Screened {
        skip: Some(skip),
        p: [[0; 2]; 3],
        order: [0, 1, 2],
        rows: (0, 0),
    };
    match s[0].class.max(s[1].class).max(s[2].class) {
        VertexClass::Near => return skipped(Skip::Near),
        VertexClass::Invalid => return skipped(Skip::Invalid),
        VertexClass::Guard => return skipped(Skip::Guard),
        VertexClass::Drawable => {}
    }
    // The winding from the integer area.
    let mut p = s.map(|q| [q.x as i64, q.y as i64]);
    let mut order = [0usize, 1, 2];
    let e = |a: [i64; 2], b: [i64; 2], c: [i64; 2]| {
        (c[0] - a[0]) * (b[1] - a[1]) - (c[1] - a[1]) * (b[0] - a[0])
    };
    let area = e(p[0], p[1], p[2]);
    if area == 0 {
        return skipped(Skip::Degenerate);
    }
    if area < 0 {
        if cull == Cull::Back {
            return skipped(Skip::Culled);
        }
        p.swap(1, 2);
        order.swap(1, 2);
    }
    // Rows (and columns) with a pixel centre between the lowest and highest
    // vertex, in the image. A triangle between two rows (or columns) of
    // pixel centres is drawn and covers nothing: no pixel centre outside
    // the bounding box is inside.
    let (ylo, yhi) = (
        p[0][1].min(p[1][1]).min(p[2][1]),
        p[0][1].max(p[1][1]).max(p[2][1]),
    );
    let (xlo, xhi) = (
        p[0][0].min(p[1][0]).min(p[2][0]),
        p[0][0].max(p[1][0]).max(p[2][0]),
    );
    let (w, h) = (width as i64, height as i64);
    if xhi < 0 || yhi < 0 || xlo > w * ONE || ylo > h * ONE {
        return skipped(Skip::Offscreen);
    }
    let (r0, r1) = centre_rows(ylo, yhi);
    let (r0, r1) = (r0.clamp(0, h), r1.clamp(0, h).max(r0.clamp(0, h)));
    let (c0, c1) = centre_rows(xlo, xhi);
    if r0 >= r1 || c0.max(0) >= c1.min(w) {
        return skipped(Skip::Empty);
    }
    Screened {
        skip: None,
        p,
        order,
        rows: (r0 as u32, r1 as u32),
    }
}

/// The rest of [`setup`] for a triangle [`screen`] let through (`sc.skip`
/// is `None`) in an image `width` pixels wide, its spans carrying the depth
/// plane only with `DEPTH_PLANE` (zero otherwise; a constant, so that the
/// frames that do not need it pay nothing for it, not even a branch):
/// its edges, a small triangle's coverage, and the attribute planes.
/// `attributes` gives the vertices themselves and their Gouraud
/// intensities; it is called only for a triangle that reaches its
/// attribute planes, so that the triangles skipped on their snapped
/// positions alone (culled, empty, ...: most of a mesh far finer than the
/// pixel grid) never fetch them.
pub(crate) fn setup_screened<const DEPTH_PLANE: bool>(
    sc: &Screened,
    width: u32,
    attributes: impl FnOnce() -> ([ScreenVertex; 3], Option<[Vec3; 3]>),
) -> Result<TriangleSetup, Skip> {
    let o = outline(sc, width)?;
    Ok(setup_outlined::<DEPTH_PLANE>(sc, o, width, attributes))
}

/// A screened triangle's edges and how its spans are found ([`outline`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Outline {
    edges: [Edge; 3],
    walk: Walk,
    cover: [[u32; 2]; SMALL_ROWS],
}

/// The first part of [`setup_screened`]: the edges, and a small
/// triangle's coverage row by row, from which it is skipped as empty
/// ([`Skip::Empty`]), or a taller one's edges sorted by role (skipped as
/// [`Skip::Degenerate`] if they have none). All that decides whether the
/// triangle is drawn, without its attribute planes.
#[inline(always)]
pub(crate) fn outline(sc: &Screened, width: u32) -> Result<Outline, Skip> {
    debug_assert!(sc.skip.is_none());
    let (p, (r0, r1)) = (sc.p, sc.rows);
    let edges = [
        Edge::new(p[0], p[1]),
        Edge::new(p[1], p[2]),
        Edge::new(p[2], p[0]),
    ];
    // A small triangle's coverage, row by row (none: it is empty), from its
    // edges in any order; a taller one's edges in the order of their roles.
    let mut cover = [[0u32; 2]; SMALL_ROWS];
    let (walk, edges) = if is_small(r0, r1) {
        let mut covered = false;
        for (y, c) in (r0..r1).zip(&mut cover) {
            if let Some((x0, x1)) = coverage(&edges, width, y) {
                *c = [x0, x1];
                covered = true;
            }
        }
        if !covered {
            return Err(Skip::Empty);
        }
        (Walk::Read, edges)
    } else {
        let Some((shape, edges)) = Shape::of(edges) else {
            return Err(Skip::Degenerate);
        };
        (Walk::Step(shape), edges)
    };
    Ok(Outline { edges, walk, cover })
}

/// The rest of [`setup_screened`] for a triangle [`outline`] let through:
/// the attribute planes (`attributes` is called here).
#[inline(always)]
pub(crate) fn setup_outlined<const DEPTH_PLANE: bool>(
    sc: &Screened,
    o: Outline,
    width: u32,
    attributes: impl FnOnce() -> ([ScreenVertex; 3], Option<[Vec3; 3]>),
) -> TriangleSetup {
    let (p, order, (r0, r1)) = (sc.p, sc.order, sc.rows);
    let Outline { edges, walk, cover } = o;
    // Attribute planes through the snapped vertices, in f64.
    let (v, intensity) = attributes();
    let q = p.map(|q| [q[0] as f64 / ONE as f64, q[1] as f64 / ONE as f64]);
    let vv = order.map(|i| &v[i]);
    let (x1, y1) = (q[1][0] - q[0][0], q[1][1] - q[0][1]);
    let (x2, y2) = (q[2][0] - q[0][0], q[2][1] - q[0][1]);
    let det = x1 * y2 - x2 * y1;
    let plane = |a: [f64; 3]| {
        let (a1, a2) = (a[1] - a[0], a[2] - a[0]);
        Plane {
            v0: a[0],
            vx: (a1 * y2 - a2 * y1) / det,
            vy: (x1 * a2 - x2 * a1) / det,
        }
    };
    // Normals far from unit length are brought near it by one power of two
    // for the whole triangle (exact, and the same for its three vertices, so
    // the interpolated direction is unchanged): squaring a component above
    // ~1.8e19 would overflow `f32` per pixel, and one below ~1e-12 would fall
    // under the zero-normal threshold. Ordinary normals get the factor 1.
    let big = vv
        .iter()
        .map(|s| s.n.abs().max_element())
        .fold(0.0f32, f32::max);
    let k = 2f64.powi(normal_rescale_exponent(big));
    let normal = |c: usize| plane(vv.map(|s| s.n[c] as f64 * k));
    let n = [normal(0), normal(1), normal(2)];
    // The anchor: the pixel holding the first snapped vertex (|x|, |y| are
    // within the guard band, far inside `i32`).
    let anchor = [q[0][0].floor() as i32, q[0][1].floor() as i32];
    let (ax, ay) = (
        anchor[0] as f64 + 0.5 - q[0][0],
        anchor[1] as f64 + 0.5 - q[0][1],
    );
    let at = |p: &Plane| p.at(ax, ay);
    let z = plane(vv.map(|s| s.z as f64));
    let (dzdy, z_anchor) = match DEPTH_PLANE {
        true => (z.vy as f32, at(&z)),
        false => (0.0, 0.0),
    };
    TriangleSetup {
        edges,
        walk,
        rows: (r0, r1),
        cover,
        width,
        x_ref: q[0][0],
        y_ref: q[0][1],
        dzdy,
        z_anchor,
        zn: Planes4::of([z, n[0], n[1], n[2]]),
        dndy: DVec3::new(n[0].vy, n[1].vy, n[2].vy).as_vec3(),
        anchor,
        n_anchor: Vec3::new(at(&n[0]), at(&n[1]), at(&n[2])),
        c: intensity.map(|c| {
            let c = order.map(|i| c[i].as_dvec3());
            [
                plane(c.map(|c| c.x)),
                plane(c.map(|c| c.y)),
                plane(c.map(|c| c.z)),
            ]
        }),
    }
}

/// [`TriangleSetup::coverage`] of the triangle with `edges` in an image
/// `width` pixels wide: each edge's bound on the row, from its division.
#[inline]
fn coverage(edges: &[Edge; 3], width: u32, y: u32) -> Option<(u32, u32)> {
    let py = y as i64 * ONE + HALF;
    let (mut lo, mut hi) = (0i64, width as i64 - 1);
    for e in edges {
        let (a, b) = e.row_range(py);
        lo = lo.max(a);
        hi = hi.min(b);
    }
    (lo <= hi).then(|| (lo as u32, hi as u32 + 1))
}

impl TriangleSetup {
    /// The rows that may hold pixels of the triangle (some may be empty).
    pub fn rows(&self) -> std::ops::Range<u32> {
        self.rows.0..self.rows.1
    }

    /// The pixels `x0..x1` of row `y` covered under the top-left rule, clipped to the image.
    pub fn coverage(&self, y: u32) -> Option<(u32, u32)> {
        coverage(&self.edges, self.width, y)
    }

    /// The span of row `y`, or `None` if the row covers no pixel.
    pub fn span(&self, y: u32) -> Option<Span> {
        let (x0, x1) = self.coverage(y)?;
        Some(self.span_at(y, x0, x1))
    }

    /// Appends the spans of `rows` (clipped to the triangle's own rows) to
    /// `out`: the same spans as [`TriangleSetup::span`] row by row, with the
    /// coverage stepped exactly from row to row instead of three divisions
    /// a row — or, for a triangle of at most a few rows, read from what its
    /// setup found — and the span's per-triangle fields made once a call
    /// and copied.
    pub fn spans_in(&self, rows: std::ops::Range<u32>, out: &mut Vec<Span>) {
        let (y0, y1) = (rows.start.max(self.rows.0), rows.end.min(self.rows.1));
        if y0 >= y1 {
            return;
        }
        out.reserve((y1 - y0) as usize);
        let t = self.template();
        let step = |y0: u32| {
            let py = y0 as i64 * ONE + HALF;
            self.edges.map(|e| e.step_from(py))
        };
        match self.walk {
            Walk::Read => {
                for y in y0..y1 {
                    let [x0, x1] = self.cover[(y - self.rows.0) as usize];
                    if x0 < x1 {
                        out.push(self.span_from(&t, y, x0, x1));
                    }
                }
            }
            Walk::Step(Shape::TwoLeft) => {
                let [a, b, c] = step(y0);
                self.rows_with::<2, 1, false>(y0..y1, [a, b], [c], c, &t, out)
            }
            Walk::Step(Shape::TwoRight) => {
                let [a, b, c] = step(y0);
                self.rows_with::<1, 2, false>(y0..y1, [a], [b, c], c, &t, out)
            }
            Walk::Step(Shape::Flat) => {
                let [a, b, c] = step(y0);
                self.rows_with::<1, 1, true>(y0..y1, [a], [b], c, &t, out)
            }
        }
    }

    /// [`TriangleSetup::spans_in`]'s loop for `NL` left and `NR` right edges
    /// and, with `H`, the horizontal edge `flat` (ignored without).
    #[inline(always)]
    fn rows_with<const NL: usize, const NR: usize, const H: bool>(
        &self,
        rows: std::ops::Range<u32>,
        mut left: [EdgeStep; NL],
        mut right: [EdgeStep; NR],
        mut flat: EdgeStep,
        template: &Span,
        out: &mut Vec<Span>,
    ) {
        let last = self.width as i64 - 1;
        for y in rows {
            let lo = left.iter().fold(0, |lo, s| lo.max(-s.q));
            let hi = right.iter().fold(last, |hi, s| hi.min(s.q));
            let admitted = !H || flat.q <= 0;
            left.iter_mut().for_each(EdgeStep::advance);
            right.iter_mut().for_each(EdgeStep::advance);
            if H {
                flat.q += flat.tq;
            }
            if admitted && lo <= hi {
                out.push(self.span_from(template, y, lo as u32, hi as u32 + 1));
            }
        }
    }

    /// A span of this triangle with its per-triangle fields (the
    /// increments, the anchor and the planes there) and zero elsewhere.
    #[inline(always)]
    fn template(&self) -> Span {
        let d3 = |p: &[Plane; 3]| DVec3::new(p[0].vx, p[1].vx, p[2].vx).as_vec3();
        let d = self.zn.vx.map(|v| v as f32);
        Span {
            dz: d[0],
            dn: Vec3::new(d[1], d[2], d[3]),
            dc: self.c.as_ref().map_or(Vec3::ZERO, d3),
            dndy: self.dndy,
            anchor: self.anchor,
            n_anchor: self.n_anchor,
            z_anchor: self.z_anchor,
            dzdy: self.dzdy,
            ..Span::default()
        }
    }

    /// `template`'s span of pixels `x0..x1` of row `y`: the row's values
    /// from the planes.
    #[inline(always)]
    fn span_from(&self, template: &Span, y: u32, x0: u32, x1: u32) -> Span {
        let (x, yc) = (x0 as f64 + 0.5 - self.x_ref, y as f64 + 0.5 - self.y_ref);
        let v3 = |p: &[Plane; 3]| Vec3::new(p[0].at(x, yc), p[1].at(x, yc), p[2].at(x, yc));
        let zn = self.zn.at(x, yc);
        Span {
            y,
            x0,
            x1,
            z: zn[0],
            n: Vec3::new(zn[1], zn[2], zn[3]),
            c: self.c.as_ref().map_or(Vec3::ZERO, v3),
            ..*template
        }
    }

    /// The span of pixels `x0..x1` of row `y`: its attributes from the planes.
    fn span_at(&self, y: u32, x0: u32, x1: u32) -> Span {
        self.span_from(&self.template(), y, x0, x1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vert(x: f32, y: f32) -> ScreenVertex {
        ScreenVertex {
            x,
            y,
            z: 0.5,
            n: Vec3::Z,
        }
    }

    fn covered(t: &[ScreenVertex; 3], w: u32, h: u32) -> Vec<(u32, u32)> {
        let s = match setup(t, w, h, Cull::None, None) {
            Ok(s) => s,
            Err(_) => return vec![],
        };
        s.rows()
            .filter_map(|y| s.coverage(y).map(|(a, b)| (a..b).map(move |x| (x, y))))
            .flatten()
            .collect()
    }

    #[test]
    fn pixel_centres_on_top_and_left_edges_are_in_on_bottom_and_right_out() {
        // The square [1, 3] × [1, 3] as two triangles: centres at 1.5 and 2.5
        // are strictly inside; a square [0.5, 2.5]² puts centres on every edge.
        let tri = [vert(0.5, 0.5), vert(0.5, 2.5), vert(2.5, 2.5)];
        let tri2 = [vert(0.5, 0.5), vert(2.5, 2.5), vert(2.5, 0.5)];
        let mut all = covered(&tri, 8, 8);
        all.extend(covered(&tri2, 8, 8));
        all.sort();
        // Left column x = 0 (centre 0.5) and top row y = 0 are in; x = 2 and y = 2 are out.
        assert_eq!(all, vec![(0, 0), (0, 1), (1, 0), (1, 1)]);
    }

    #[test]
    fn winding_decides_culling() {
        let ccw_on_screen = [vert(0.0, 0.0), vert(4.0, 0.0), vert(0.0, 4.0)];
        let cw_on_screen = [vert(0.0, 0.0), vert(0.0, 4.0), vert(4.0, 0.0)];
        // y points down, so a counter-clockwise triangle in NDC is clockwise
        // on screen in this arithmetic; the front face is `cw_on_screen`.
        assert!(setup(&cw_on_screen, 8, 8, Cull::Back, None).is_ok());
        assert_eq!(
            setup(&ccw_on_screen, 8, 8, Cull::Back, None).err(),
            Some(Skip::Culled)
        );
        assert!(setup(&ccw_on_screen, 8, 8, Cull::None, None).is_ok());
    }

    #[test]
    fn skips_are_classified() {
        let nan = [vert(f32::NAN, 0.0), vert(1.0, 0.0), vert(0.0, 1.0)];
        assert_eq!(
            setup(&nan, 8, 8, Cull::None, None).err(),
            Some(Skip::Invalid)
        );
        let line = [vert(0.0, 0.0), vert(1.0, 1.0), vert(2.0, 2.0)];
        assert_eq!(
            setup(&line, 8, 8, Cull::None, None).err(),
            Some(Skip::Degenerate)
        );
        let off = [vert(-9.0, 0.0), vert(-5.0, 0.0), vert(-7.0, 3.0)];
        assert_eq!(
            setup(&off, 8, 8, Cull::None, None).err(),
            Some(Skip::Offscreen)
        );
        // Inside the image but between pixel centres (rows, or columns):
        // covering nothing, told apart before the planes are made.
        let thin = [vert(1.6, 1.6), vert(1.6, 1.9), vert(1.9, 1.6)];
        assert_eq!(
            setup(&thin, 8, 8, Cull::None, None).err(),
            Some(Skip::Empty)
        );
        let narrow = [vert(1.6, 0.2), vert(1.6, 3.9), vert(1.9, 1.6)];
        assert_eq!(
            setup(&narrow, 8, 8, Cull::None, None).err(),
            Some(Skip::Empty)
        );
        let flat = [vert(0.2, 1.6), vert(3.9, 1.6), vert(1.6, 1.9)];
        assert_eq!(
            setup(&flat, 8, 8, Cull::None, None).err(),
            Some(Skip::Empty)
        );
        // A bounding box holding a centre that the triangle misses: told
        // apart before the planes if it spans at most `SMALL_ROWS` rows, set
        // up (with no spans) if taller.
        let miss = [vert(1.0, 1.0), vert(1.9, 1.0), vert(1.0, 1.9)];
        assert_eq!(
            setup(&miss, 8, 8, Cull::None, None).err(),
            Some(Skip::Empty)
        );
        let sliver = [vert(0.0, 0.2), vert(4.0, 4.3), vert(4.0, 4.2)];
        let s = setup(&sliver, 8, 8, Cull::None, None).unwrap();
        assert!(s.rows().len() > SMALL_ROWS);
        assert!(s.rows().all(|y| s.coverage(y).is_none()));
        let mut spans = Vec::new();
        s.spans_in(0..8, &mut spans);
        assert!(spans.is_empty());
        let far = [vert(-1e7, 0.0), vert(5.0, 0.0), vert(0.0, 3.0)];
        assert_eq!(setup(&far, 8, 8, Cull::None, None).err(), Some(Skip::Guard));
    }

    /// Stepped coverage is the direct one: random triangles (sub-pixel,
    /// huge, thin, with horizontal and vertical edges), every window of rows
    /// a band could start at.
    #[test]
    fn stepped_spans_are_the_direct_spans() {
        let mut x = 0x2545_f491_4f6c_dd1du64;
        let mut next = |scale: f32| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            ((x >> 40) as f32 / (1u64 << 24) as f32 - 0.25) * scale
        };
        for k in 0..3000 {
            let scale = [8.0f32, 64.0, 300.0, 5000.0][k % 4];
            let mut t = [0; 3].map(|_| vert(next(scale), next(scale)));
            if k % 3 == 0 {
                // On a coarse grid, edges pass exactly through pixel
                // centres: the remainders hit their bounds.
                for v in &mut t {
                    (v.x, v.y) = ((v.x * 2.0).round() / 2.0, (v.y * 2.0).round() / 2.0);
                }
            }
            if k % 7 == 0 {
                t[1].y = t[0].y; // a horizontal edge
            }
            if k % 11 == 0 {
                t[2].x = t[1].x; // a vertical edge
            }
            // Every rotation of the corners, so that each edge role (the
            // horizontal edge too) turns up at each of the three places
            // the setup sorts edges from (`Shape::of`).
            for turn in 0..3 {
                t.rotate_left(usize::from(turn > 0));
                let Ok(s) = setup(&t, 200, 160, Cull::None, None) else {
                    continue;
                };
                let r = s.rows();
                for start in [0, r.start, r.start + 1, (r.start + r.end) / 2, r.end] {
                    let mut got = Vec::new();
                    s.spans_in(start..start + 37, &mut got);
                    let want: Vec<Span> = (start..start + 37)
                        .filter(|y| r.contains(y))
                        .filter_map(|y| s.span(y))
                        .collect();
                    assert_eq!(got, want, "triangle {k}, turn {turn}, from row {start}");
                }
            }
        }
    }

    /// Every combination of edge directions: the ones a triangle of
    /// non-zero area can have come back in their roles' order, each edge
    /// once; the others are refused.
    #[test]
    fn shapes_order_edges_by_role() {
        let signs = [-1i64, 0, 1];
        for a in signs {
            for b in signs {
                for c in signs {
                    let dys = [a, b, c];
                    let edges = [0, 1, 2].map(|i| Edge {
                        dx: 1,
                        dy: dys[i],
                        c: i as i64,
                    });
                    let count = |s: i64| dys.iter().filter(|&&d| d == s).count();
                    let possible = match count(0) {
                        0 => count(1) > 0 && count(-1) > 0,
                        1 => count(1) == 1,
                        _ => false,
                    };
                    match Shape::of(edges) {
                        None => assert!(!possible, "{dys:?} refused"),
                        Some((shape, sorted)) => {
                            assert!(possible, "{dys:?} accepted");
                            let want = match shape {
                                Shape::TwoLeft => [1, 1, -1],
                                Shape::TwoRight => [1, -1, -1],
                                Shape::Flat => [1, -1, 0],
                            };
                            assert_eq!(sorted.map(|e| e.dy), want, "{dys:?}");
                            let mut ids = sorted.map(|e| e.c);
                            ids.sort();
                            assert_eq!(ids, [0, 1, 2], "{dys:?}");
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn floor_div_is_exact() {
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..200_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let a = (x as i64) >> 5; // |a| < 2^58
            let d = (((x >> 40) as i64 & ((1 << 36) - 1)) >> ((x >> 20) % 28)).max(1) * 256;
            assert_eq!(
                floor_div(a, d, 1.0 / d as f64),
                a.div_euclid(d),
                "{a} / {d}"
            );
        }
        for (a, d) in [
            (0, 1),
            (-1, 256),
            (255, 256),
            (256, 256),
            (-256, 256),
            (-257, 256),
        ] {
            assert_eq!(floor_div(a, d, 1.0 / d as f64), a.div_euclid(d));
        }
    }

    #[test]
    fn attributes_are_planes_evaluated_at_pixel_centres() {
        let mut t = [vert(0.0, 0.0), vert(0.0, 10.0), vert(10.0, 0.0)];
        (t[0].z, t[1].z, t[2].z) = (0.0, 1.0, 0.0); // z = y / 10
        t[2].n = Vec3::new(1.0, 0.0, 1.0); // n.x = x / 10
        let s = setup(&t, 16, 16, Cull::Back, None).unwrap();
        let span = s.span(3).unwrap();
        assert_eq!((span.x0, span.x1), (0, 6));
        assert!((span.z - 0.35).abs() < 1e-6);
        assert!((span.n.x - 0.05).abs() < 1e-6 && (span.dn.x - 0.1).abs() < 1e-6);
        assert!(span.dz.abs() < 1e-7);
    }
}
