//! The paper's test figures, each built for a target triangle count `n`.
//!
//! Every figure is deterministic in `n`; the real triangle count is the
//! returned mesh's `triangles.len()` (the closest the figure's structure allows).
//! Vertex normals always come from the paper's step 2 ([`Mesh::from_triangles`]),
//! never from the analytic surface, so that every method sees the same
//! polygonal approximation the paper's Gouraud and Phong start from.

use std::f32::consts::{PI, TAU};
use std::str::FromStr;

use glam::{Mat3, Vec3};

use crate::Mesh;

/// One of the paper's three figures.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Figure {
    /// A UV sphere (poles on ±y).
    Sphere,
    /// The Utah teapot (Newell's 32 bicubic Bézier patches), lid up (+y), spout toward +x.
    Teapot,
    /// An articulated figure of boxes, cylinders and spheres standing along +y, facing +z.
    Robot,
}

/// The error of parsing an unknown figure name.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ParseFigureError(pub String);

impl std::fmt::Display for ParseFigureError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "unknown figure '{}' (expected sphere, teapot or robot)",
            self.0
        )
    }
}

impl std::error::Error for ParseFigureError {}

impl FromStr for Figure {
    type Err = ParseFigureError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "sphere" => Ok(Figure::Sphere),
            "teapot" => Ok(Figure::Teapot),
            "robot" => Ok(Figure::Robot),
            _ => Err(ParseFigureError(s.to_string())),
        }
    }
}

impl std::fmt::Display for Figure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl Figure {
    /// All figures, in the paper's order.
    pub const ALL: [Figure; 3] = [Figure::Sphere, Figure::Teapot, Figure::Robot];

    /// The figure's lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Figure::Sphere => "sphere",
            Figure::Teapot => "teapot",
            Figure::Robot => "robot",
        }
    }

    /// The figure with about `n` triangles (not yet normalised to the unit ball).
    pub fn mesh(self, n: usize) -> Mesh {
        match self {
            Figure::Sphere => {
                let (stacks, slices) = sphere_resolution(n);
                let mut b = Builder::default();
                b.uv_sphere(Mat3::IDENTITY, Vec3::ZERO, 1.0, stacks, slices);
                b.finish()
            }
            Figure::Teapot => teapot::mesh(n),
            Figure::Robot => robot::mesh(n),
        }
    }
}

/// Stacks and slices of a UV sphere with about `n` triangles: a UV sphere has
/// `2·slices·(stacks − 1)` triangles, and slices ≈ 2·stacks keeps them square.
fn sphere_resolution(n: usize) -> (u32, u32) {
    let n = n.max(8) as f64;
    let stacks = (((1.0 + (1.0 + n).sqrt()) / 2.0).round() as u32).max(2);
    let slices = ((n / (2.0 * (stacks - 1) as f64)).round() as u32).max(3);
    (stacks, slices)
}

/// Accumulates positions and counter-clockwise triangles of several parts.
#[derive(Default)]
struct Builder {
    positions: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
}

impl Builder {
    fn vertex(&mut self, p: Vec3) -> u32 {
        self.positions.push(p);
        (self.positions.len() - 1) as u32
    }

    /// Two triangles for the quad `a b c d` (counter-clockwise seen from outside).
    fn quad(&mut self, a: u32, b: u32, c: u32, d: u32) {
        self.triangles.push([a, b, c]);
        self.triangles.push([a, c, d]);
    }

    /// A UV sphere: poles on the local ±y axis, `stacks` bands of latitude
    /// (the polar ones are fans) and `slices` of longitude.
    fn uv_sphere(&mut self, rot: Mat3, centre: Vec3, r: f32, stacks: u32, slices: u32) {
        let at = |p: Vec3| centre + rot * (p * r);
        let top = self.vertex(at(Vec3::Y));
        let first = self.positions.len() as u32;
        for i in 1..stacks {
            let theta = PI * i as f32 / stacks as f32;
            for j in 0..slices {
                let phi = TAU * j as f32 / slices as f32;
                let p = Vec3::new(
                    theta.sin() * phi.sin(),
                    theta.cos(),
                    theta.sin() * phi.cos(),
                );
                self.vertex(at(p));
            }
        }
        let bottom = self.vertex(at(-Vec3::Y));
        let ring = |i: u32, j: u32| first + (i - 1) * slices + j % slices;
        for j in 0..slices {
            self.triangles.push([top, ring(1, j), ring(1, j + 1)]);
            self.triangles
                .push([bottom, ring(stacks - 1, j + 1), ring(stacks - 1, j)]);
        }
        for i in 1..stacks - 1 {
            for j in 0..slices {
                self.quad(
                    ring(i, j),
                    ring(i + 1, j),
                    ring(i + 1, j + 1),
                    ring(i, j + 1),
                );
            }
        }
    }

    /// A cylinder of radius `r` from `a` to `b`, `segments` around, with a flat
    /// fan cap at `b` (and at `a` if `cap_a`). One stack: along its length a
    /// cylinder's normal does not change, so more rows would only add triangles.
    fn cylinder(&mut self, a: Vec3, b: Vec3, r: f32, segments: u32, cap_a: bool) {
        let stacks = 1;
        let axis = (b - a).normalize();
        let u = axis.any_orthonormal_vector();
        let v = axis.cross(u);
        let first = self.positions.len() as u32;
        for i in 0..=stacks {
            let c = a.lerp(b, i as f32 / stacks as f32);
            for j in 0..segments {
                let phi = TAU * j as f32 / segments as f32;
                self.vertex(c + (u * phi.cos() + v * phi.sin()) * r);
            }
        }
        let ring = |i: u32, j: u32| first + i * segments + j % segments;
        for i in 0..stacks {
            for j in 0..segments {
                self.quad(
                    ring(i, j),
                    ring(i, j + 1),
                    ring(i + 1, j + 1),
                    ring(i + 1, j),
                );
            }
        }
        let cb = self.vertex(b);
        for j in 0..segments {
            self.triangles
                .push([cb, ring(stacks, j), ring(stacks, j + 1)]);
        }
        if cap_a {
            let ca = self.vertex(a);
            for j in 0..segments {
                self.triangles.push([ca, ring(0, j + 1), ring(0, j)]);
            }
        }
    }

    /// An axis-aligned box (after `rot`) with half-extents `h`, each face a `k × k` grid.
    fn cuboid(&mut self, rot: Mat3, centre: Vec3, h: Vec3, k: u32) {
        // Each face: its outward axis n and two in-plane axes s, t with s × t = n.
        let faces = [
            (Vec3::X, Vec3::Y, Vec3::Z),
            (Vec3::NEG_X, Vec3::Z, Vec3::Y),
            (Vec3::Y, Vec3::Z, Vec3::X),
            (Vec3::NEG_Y, Vec3::X, Vec3::Z),
            (Vec3::Z, Vec3::X, Vec3::Y),
            (Vec3::NEG_Z, Vec3::Y, Vec3::X),
        ];
        for (n, s, t) in faces {
            let first = self.positions.len() as u32;
            for i in 0..=k {
                for j in 0..=k {
                    let a = 2.0 * i as f32 / k as f32 - 1.0;
                    let b = 2.0 * j as f32 / k as f32 - 1.0;
                    self.vertex(centre + rot * ((n + s * a + t * b) * h));
                }
            }
            let at = |i: u32, j: u32| first + i * (k + 1) + j;
            for i in 0..k {
                for j in 0..k {
                    self.quad(at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
                }
            }
        }
    }

    fn finish(self) -> Mesh {
        Mesh::from_triangles(self.positions, self.triangles).expect("figure indices are in range")
    }
}

mod teapot {
    //! Newell's teapot from `teapot.bpt` (its 32 bicubic Bézier patches in the
    //! classic `.bpt` format: a patch count, then per patch its degrees and 16
    //! control points).
    use super::*;

    const BPT: &str = include_str!("teapot.bpt");

    /// The 32 patches' 16 control points each, turned from z-up to y-up.
    fn patches() -> Vec<[Vec3; 16]> {
        let mut nums = BPT
            .split_ascii_whitespace()
            .map(|w| w.parse::<f32>().expect("teapot.bpt is numeric"));
        let count = nums.next().expect("patch count") as usize;
        (0..count)
            .map(|_| {
                let (du, dv) = (nums.next().unwrap(), nums.next().unwrap());
                assert_eq!((du, dv), (3.0, 3.0), "teapot.bpt patches are bicubic");
                std::array::from_fn(|_| {
                    let (x, y, z) = (
                        nums.next().unwrap(),
                        nums.next().unwrap(),
                        nums.next().unwrap(),
                    );
                    // z-up → y-up, a proper rotation about x: (x, y, z) ↦ (x, z, −y).
                    Vec3::new(x, z, -y)
                })
            })
            .collect()
    }

    fn bernstein(t: f32) -> [f32; 4] {
        let s = 1.0 - t;
        [s * s * s, 3.0 * t * s * s, 3.0 * t * t * s, t * t * t]
    }

    fn eval(p: &[Vec3; 16], u: f32, v: f32) -> Vec3 {
        let (bu, bv) = (bernstein(u), bernstein(v));
        let mut sum = Vec3::ZERO;
        for i in 0..4 {
            for j in 0..4 {
                sum += p[i * 4 + j] * (bu[i] * bv[j]);
            }
        }
        sum
    }

    /// Each patch tessellated as a `k × k` grid: `64·k²` triangles.
    pub fn mesh(n: usize) -> Mesh {
        let k = ((n as f64 / 64.0).sqrt().round() as u32).max(1);
        let mut b = Builder::default();
        for p in patches() {
            let first = b.positions.len() as u32;
            for i in 0..=k {
                for j in 0..=k {
                    b.vertex(eval(&p, i as f32 / k as f32, j as f32 / k as f32));
                }
            }
            let at = |i: u32, j: u32| first + i * (k + 1) + j;
            for i in 0..k {
                for j in 0..k {
                    // The data's (u, v) order winds its patches clockwise seen
                    // from outside; this order makes them counter-clockwise.
                    b.quad(at(i, j), at(i, j + 1), at(i + 1, j + 1), at(i + 1, j));
                }
            }
        }
        b.finish()
    }
}

mod robot {
    //! An articulated robot: box torso, pelvis and feet, cylinder limbs and
    //! neck, sphere head, shoulders and hands. Flat faces and curved parts, as
    //! in the paper's third figure.
    use super::*;

    enum Part {
        Cuboid {
            centre: Vec3,
            half: Vec3,
            rot: Mat3,
        },
        /// A limb: its cap at `a` is buried in the body, so it has none.
        Cylinder {
            a: Vec3,
            b: Vec3,
            r: f32,
        },
        Sphere {
            centre: Vec3,
            r: f32,
        },
    }

    impl Part {
        fn area(&self) -> f32 {
            match *self {
                Part::Cuboid { half: h, .. } => 8.0 * (h.x * h.y + h.y * h.z + h.z * h.x),
                Part::Cylinder { a, b, r } => TAU * r * (a.distance(b) + r),
                Part::Sphere { r, .. } => 2.0 * TAU * r * r,
            }
        }

        /// Resolution for about `t` triangles, and the resulting count.
        fn resolution(&self, t: f32) -> ([u32; 2], usize) {
            match *self {
                Part::Cuboid { .. } => {
                    let k = ((t / 12.0).sqrt().round() as u32).max(1);
                    ([k, 0], 12 * (k * k) as usize)
                }
                Part::Cylinder { .. } => {
                    // 2·s side triangles and s in the one cap.
                    let s = ((t / 3.0).round() as u32).max(3);
                    ([s, 0], 3 * s as usize)
                }
                Part::Sphere { .. } => {
                    let (st, sl) = sphere_resolution(t.max(8.0) as usize);
                    ([st, sl], (2 * sl * (st - 1)) as usize)
                }
            }
        }

        fn build(&self, b: &mut Builder, res: [u32; 2]) {
            match *self {
                Part::Cuboid { centre, half, rot } => b.cuboid(rot, centre, half, res[0]),
                Part::Cylinder { a, b: end, r } => b.cylinder(a, end, r, res[0], false),
                Part::Sphere { centre, r } => {
                    b.uv_sphere(Mat3::IDENTITY, centre, r, res[0], res[1])
                }
            }
        }
    }

    fn parts(n: usize) -> Vec<Part> {
        let y = Mat3::IDENTITY;
        // Arms hang out at ±25° from the body, a pose that shows the joints.
        let arm = |side: f32| {
            // The shoulder joint sits inside the torso's top corner.
            let shoulder = Vec3::new(side * 0.45, 1.05, 0.0);
            let dir = Vec3::new(
                side * 25f32.to_radians().sin(),
                -25f32.to_radians().cos(),
                0.12,
            )
            .normalize();
            (shoulder, shoulder + dir * 0.55, shoulder + dir * 1.05)
        };
        let mut v = vec![
            Part::Cuboid {
                centre: Vec3::new(0.0, 0.75, 0.0),
                half: Vec3::new(0.5, 0.45, 0.28),
                rot: y,
            },
            Part::Sphere {
                centre: Vec3::new(0.0, 1.62, 0.0),
                r: 0.3,
            },
        ];
        for side in [-1.0f32, 1.0] {
            let (s, elbow, hand) = arm(side);
            v.push(Part::Cylinder {
                a: s,
                b: elbow,
                r: 0.11,
            });
            v.push(Part::Cylinder {
                a: Vec3::new(side * 0.25, 0.45, 0.0),
                b: Vec3::new(side * 0.27, -0.75, 0.05),
                r: 0.14,
            });
            if n >= 150 {
                // Below ~150 triangles the figure keeps only head, torso, arms
                // and legs, so that n = 50 stays close to 50.
                v.push(Part::Cylinder {
                    a: elbow,
                    b: hand,
                    r: 0.09,
                });
                v.push(Part::Sphere {
                    centre: hand + (hand - elbow).normalize() * 0.08,
                    r: 0.12,
                });
                v.push(Part::Sphere {
                    centre: s + Vec3::new(side * 0.1, 0.0, 0.0),
                    r: 0.16,
                });
                v.push(Part::Cuboid {
                    centre: Vec3::new(side * 0.27, -0.84, 0.12),
                    half: Vec3::new(0.15, 0.08, 0.25),
                    rot: y,
                });
            }
        }
        if n >= 150 {
            v.push(Part::Cuboid {
                centre: Vec3::new(0.0, 0.2, 0.0),
                half: Vec3::new(0.4, 0.14, 0.25),
                rot: y,
            });
            v.push(Part::Cylinder {
                a: Vec3::new(0.0, 1.1, 0.0),
                b: Vec3::new(0.0, 1.4, 0.0),
                r: 0.1,
            });
        }
        v
    }

    /// The robot with about `n` triangles: one density (triangles per unit
    /// area) shared by all parts, chosen from a fine geometric scan as the one
    /// whose total lands closest to `n`.
    pub fn mesh(n: usize) -> Mesh {
        let parts = parts(n);
        let area: f32 = parts.iter().map(Part::area).sum();
        let total = |rho: f32| {
            parts
                .iter()
                .map(|p| p.resolution(rho * p.area()).1)
                .sum::<usize>()
        };
        let mut best = (usize::MAX, 0.0f32);
        let mut rho = 1.0 / area;
        while rho * area < 4.0 * n as f32 + 64.0 {
            let miss = total(rho).abs_diff(n);
            if miss < best.0 {
                best = (miss, rho);
            }
            rho *= 1.01;
        }
        let mut b = Builder::default();
        for p in &parts {
            p.build(&mut b, p.resolution(best.1 * p.area()).0);
        }
        b.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn triangle_counts_land_near_the_target() {
        for fig in Figure::ALL {
            for n in [50usize, 500, 1000, 10_000] {
                let m = fig.mesh(n);
                let got = m.triangles.len() as f64;
                // The teapot's smallest tessellation is 64 triangles.
                let tol = if fig == Figure::Teapot { 0.3 } else { 0.15 };
                assert!((got / n as f64 - 1.0).abs() < tol, "{fig} n={n}: {got}");
                m.validate().unwrap();
            }
        }
    }

    #[test]
    fn figures_are_deterministic() {
        for fig in Figure::ALL {
            assert_eq!(fig.mesh(500), fig.mesh(500));
        }
    }

    /// Outward orientation: for a closed sphere every face normal points away
    /// from the centre; for all figures most of the (signed) volume is positive.
    #[test]
    fn faces_are_counter_clockwise_from_outside() {
        for fig in Figure::ALL {
            let m = fig.mesh(1000);
            let vol: f64 = m
                .triangles
                .iter()
                .map(|t| {
                    let [a, b, c] = t.map(|i| m.positions[i as usize].as_dvec3());
                    a.dot(b.cross(c)) / 6.0
                })
                .sum();
            assert!(vol > 0.0, "{fig}: signed volume {vol}");
        }
        let m = Figure::Sphere.mesh(1000);
        for t in &m.triangles {
            let [a, b, c] = t.map(|i| m.positions[i as usize]);
            let n = (b - a).cross(c - a);
            assert!(n.dot(a + b + c) > 0.0);
        }
    }

    #[test]
    fn teapot_lid_is_up_and_spout_is_toward_plus_x() {
        let m = Figure::Teapot.mesh(1000);
        let top = m
            .positions
            .iter()
            .max_by(|a, b| a.y.total_cmp(&b.y))
            .unwrap();
        assert!(
            top.x.abs() < 1e-3 && top.z.abs() < 1e-3,
            "lid knob on the axis: {top}"
        );
        let right = m
            .positions
            .iter()
            .max_by(|a, b| a.x.total_cmp(&b.x))
            .unwrap();
        assert!(
            right.x > 2.9 && right.y > 2.0,
            "spout tip at +x, up high: {right}"
        );
    }
}
