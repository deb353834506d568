//! Watertightness of the top-left fill rule: meshes made of shared edges —
//! fans, grids and random triangulations of convex polygons — cover every
//! pixel centre strictly inside exactly once, and nothing strictly outside.
//!
//! Vertices lie on the 1/256-pixel grid (so snapping is exact) and are often
//! on half-pixel positions, so that many edges pass exactly through pixel
//! centres: the ties the fill rule exists to break.

use glam::Vec3;
use proptest::prelude::*;
use segshade_raster::{Cull, RenderOptions, ScreenVertex, Span, SpanShader, SpanTarget, draw};

const W: u32 = 48;

/// Counts coverage: every covered pixel's colour is incremented.
struct Count;

impl SpanShader for Count {
    type Scratch = ();
    fn shade_span(&self, _: &Span, t: SpanTarget<'_>, _: &mut ()) {
        for c in t.color.iter_mut() {
            *c = c.wrapping_add(1);
        }
    }
}

fn vertex(p: [i64; 2]) -> ScreenVertex {
    ScreenVertex {
        x: p[0] as f32 / 256.0,
        y: p[1] as f32 / 256.0,
        z: 0.5,
        n: Vec3::Z,
    }
}

/// Coverage counts per pixel for triangles over points given in 1/256 px.
fn coverage(points: &[[i64; 2]], tris: &[[u32; 3]]) -> Vec<u32> {
    let verts: Vec<ScreenVertex> = points.iter().map(|&p| vertex(p)).collect();
    let f = draw(
        W,
        W,
        &verts,
        tris,
        Cull::None,
        &Count,
        &RenderOptions::default(),
    );
    f.color
        .iter()
        .map(|&c| c.wrapping_sub(segshade_raster::BACKGROUND))
        .collect()
}

/// The twice-signed area of (a, b, p) in 1/256² px².
fn cross(a: [i64; 2], b: [i64; 2], p: [i64; 2]) -> i64 {
    (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])
}

/// Checks counts against a convex polygon (vertices in order, either winding):
/// 1 strictly inside, 0 strictly outside, 0 or 1 on the boundary.
fn check_convex(poly: &[[i64; 2]], counts: &[u32]) -> Result<(), TestCaseError> {
    let sign = if cross(poly[0], poly[1], poly[2]) > 0 {
        1
    } else {
        -1
    };
    let (mut double, mut missed, mut outside) = (0, 0, 0);
    for y in 0..W as i64 {
        for x in 0..W as i64 {
            let p = [x * 256 + 128, y * 256 + 128];
            let side: Vec<i64> = (0..poly.len())
                .map(|i| sign * cross(poly[i], poly[(i + 1) % poly.len()], p))
                .collect();
            let c = counts[(y * W as i64 + x) as usize];
            double += (c > 1) as u32;
            if side.iter().all(|&s| s > 0) {
                missed += (c == 0) as u32;
            } else if side.iter().any(|&s| s < 0) {
                outside += (c != 0) as u32;
            }
        }
    }
    prop_assert_eq!(
        (double, missed, outside),
        (0, 0, 0),
        "double, missed, outside"
    );
    Ok(())
}

/// A coordinate in 1/256 px inside the image, half of the time on a half pixel.
fn coord() -> impl Strategy<Value = i64> {
    prop_oneof![(0..=W as i64 * 2).prop_map(|h| h * 128), 0..=W as i64 * 256]
}

/// A strictly convex polygon, built so that no case is rejected: points on
/// an ellipse at random angles (three of them a third of a turn apart, so
/// the polygon always has area), snapped to the fixed-point grid (half of
/// the time to half pixels), then their strict convex hull — snapping can
/// make neighbours collinear or equal, and the hull drops those.
fn convex_polygon() -> impl Strategy<Value = Vec<[i64; 2]>> {
    (
        prop::collection::vec(0.0f64..1.0, 0..10),
        0.0f64..1.0,
        4.0f64..22.0,
        4.0f64..22.0,
        any::<bool>(),
    )
        .prop_map(|(mut a, a0, rx, ry, half)| {
            a.extend([a0, a0 + 1.0 / 3.0, a0 + 2.0 / 3.0]);
            let pts: Vec<[i64; 2]> = a
                .iter()
                .map(|t| {
                    let th = t * std::f64::consts::TAU;
                    let q = if half { 128.0 } else { 1.0 };
                    let s = |v: f64| ((v * 256.0 / q).round() * q) as i64;
                    [s(24.0 + rx * th.cos()), s(24.0 + ry * th.sin())]
                })
                .collect();
            strict_hull(pts)
        })
}

/// Andrew's monotone chain, keeping only strict turns: the vertices of the
/// convex hull in counter-clockwise order (x right, y up), no three collinear.
fn strict_hull(mut p: Vec<[i64; 2]>) -> Vec<[i64; 2]> {
    p.sort();
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let mut hull: Vec<[i64; 2]> = Vec::with_capacity(2 * p.len());
    for pass in 0..2 {
        let start = hull.len();
        let it: Box<dyn Iterator<Item = &[i64; 2]>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for &q in it {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 0
            {
                hull.pop();
            }
            hull.push(q);
        }
        hull.pop(); // the last point starts the other chain
    }
    hull
}

/// Splits a convex polygon (indices) into triangles along random diagonals.
fn triangulate(poly: &[u32], seed: &mut u64, out: &mut Vec<[u32; 3]>) {
    if poly.len() < 3 {
        return;
    }
    if poly.len() == 3 {
        out.push([poly[0], poly[1], poly[2]]);
        return;
    }
    *seed = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    let i = (*seed >> 33) as usize % poly.len();
    let j = (i + 2 + (*seed >> 13) as usize % (poly.len() - 2)) % poly.len();
    let (a, b) = (i.min(j), i.max(j));
    if b - a < 2 || (a == 0 && b == poly.len() - 1) {
        out.push([poly[0], poly[1], poly[2]]);
        let rest: Vec<u32> = std::iter::once(poly[0])
            .chain(poly[2..].iter().copied())
            .collect();
        return triangulate(&rest, seed, out);
    }
    triangulate(&poly[a..=b], seed, out);
    let rest: Vec<u32> = poly[..=a].iter().chain(&poly[b..]).copied().collect();
    triangulate(&rest, seed, out);
}

fn strictly_convex(p: &[[i64; 2]]) -> bool {
    let n = p.len();
    n >= 3 && {
        let s: Vec<i64> = (0..n)
            .map(|i| cross(p[i], p[(i + 1) % n], p[(i + 2) % n]))
            .collect();
        s.iter().all(|&v| v > 0) || s.iter().all(|&v| v < 0)
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn fans_are_watertight(poly in convex_polygon(), cx in 0.3f64..0.7, cy in 0.3f64..0.7) {
        prop_assert!(strictly_convex(&poly), "the generator makes strictly convex polygons: {:?}", poly);
        // A centre inside the polygon: a convex combination of three corners.
        let (a, b, c) = (poly[0], poly[poly.len() / 2], poly[poly.len() - 1]);
        let w = [cx * cy, (1.0 - cx) * cy, 1.0 - cy];
        let centre = [0, 1].map(|k| (w[0] * a[k] as f64 + w[1] * b[k] as f64 + w[2] * c[k] as f64) as i64);
        let mut pts = poly.clone();
        pts.push(centre);
        let m = poly.len() as u32;
        let tris: Vec<[u32; 3]> = (0..m).map(|i| [m, i, (i + 1) % m]).collect();
        check_convex(&poly, &coverage(&pts, &tris))?;
    }

    #[test]
    fn random_triangulations_are_watertight(poly in convex_polygon(), seed in any::<u64>()) {
        prop_assert!(strictly_convex(&poly), "the generator makes strictly convex polygons: {:?}", poly);
        let idx: Vec<u32> = (0..poly.len() as u32).collect();
        let mut tris = Vec::new();
        triangulate(&idx, &mut seed.clone(), &mut tris);
        prop_assert_eq!(tris.len(), poly.len() - 2);
        check_convex(&poly, &coverage(&poly, &tris))?;
    }

    #[test]
    fn jittered_grids_are_watertight(
        nx in 1usize..7, ny in 1usize..7,
        jitter in prop::collection::vec((-100i64..100, -100i64..100), 64),
        diagonals in prop::collection::vec(any::<bool>(), 49),
        x0 in coord(), y0 in coord(),
    ) {
        // A rectangle of nx × ny cells, 5 px each; interior vertices jitter
        // by less than half a cell, so every cell stays convex.
        let (cw, x0, y0) = (5 * 256i64, x0 % (8 * 256), y0 % (8 * 256));
        let mut pts = Vec::new();
        for j in 0..=ny {
            for i in 0..=nx {
                let interior = i > 0 && i < nx && j > 0 && j < ny;
                let (dx, dy) = if interior { jitter[(j * 8 + i) % 64] } else { (0, 0) };
                pts.push([x0 + i as i64 * cw + dx * 3, y0 + j as i64 * cw + dy * 3]);
            }
        }
        let at = |i: usize, j: usize| (j * (nx + 1) + i) as u32;
        let mut tris = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
                if diagonals[(j * 7 + i) % 49] {
                    tris.extend([[a, b, c], [a, c, d]]);
                } else {
                    tris.extend([[a, b, d], [b, c, d]]);
                }
            }
        }
        let rect = [[x0, y0], [x0 + nx as i64 * cw, y0], [x0 + nx as i64 * cw, y0 + ny as i64 * cw], [x0, y0 + ny as i64 * cw]];
        check_convex(&rect, &coverage(&pts, &tris))?;
    }
}

#[test]
fn a_square_of_two_triangles_on_pixel_centres_covers_each_centre_once() {
    // Corners on pixel centres: the top and left edges' centres are in,
    // the bottom and right edges' are out.
    let p = [
        [128, 128],
        [128 + 4 * 256, 128],
        [128 + 4 * 256, 128 + 4 * 256],
        [128, 128 + 4 * 256],
    ];
    let counts = coverage(&p, &[[0, 1, 2], [0, 2, 3]]);
    let covered: Vec<(u32, u32)> = (0..W * W)
        .filter(|&i| counts[i as usize] == 1)
        .map(|i| (i % W, i / W))
        .collect();
    let want: Vec<(u32, u32)> = (0..4).flat_map(|y| (0..4).map(move |x| (x, y))).collect();
    assert_eq!(covered, want);
    assert!(counts.iter().all(|&c| c <= 1));
}
