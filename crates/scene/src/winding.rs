//! Whether a mesh's triangles are wound counter-clockwise seen from outside,
//! as back-face culling assumes.
//!
//! A mesh wound the other way renders inside out with culling on: the near
//! half is culled and the far half is seen from inside. Two signs of it are
//! counted here: faces whose geometric normal (from the winding) points
//! against their vertex normals or toward the mesh's centre, and edges that
//! two faces run in the same direction (inconsistent winding).

use std::collections::HashMap;

use glam::{DVec3, Vec3};

use crate::Mesh;
use crate::mesh::face_normal;

/// What [`Mesh::winding`] found.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Winding {
    /// Faces with an area (the others do not vote).
    pub faces: usize,
    /// Faces whose geometric normal points against the sum of their vertex normals.
    pub against_normals: usize,
    /// Faces whose geometric normal points toward the mesh's centre.
    pub toward_centre: usize,
    /// Directed edges that two or more faces run in the same direction.
    pub inconsistent_edges: usize,
}

impl Winding {
    /// A warning for a mesh that back-face culling would draw wrongly (most
    /// faces facing away from their vertex normals or from outward, or an
    /// inconsistent winding), naming the flag that draws it anyway; `None`
    /// for a mesh that looks wound counter-clockwise.
    pub fn warning(&self) -> Option<String> {
        let most = |k: usize| self.faces > 0 && 2 * k > self.faces;
        let what = if most(self.against_normals) {
            format!(
                "{} of {} faces are wound against their vertex normals (clockwise seen from outside)",
                self.against_normals, self.faces
            )
        } else if most(self.toward_centre) {
            format!(
                "{} of {} faces face toward the mesh's centre (clockwise seen from outside)",
                self.toward_centre, self.faces
            )
        } else if self.inconsistent_edges > 0 {
            format!(
                "the winding is inconsistent: {} edges are run in the same direction by two faces",
                self.inconsistent_edges
            )
        } else {
            return None;
        };
        Some(format!(
            "{what}; back-face culling will hide front faces and show the inside: pass --cull none to draw every face"
        ))
    }
}

impl Mesh {
    /// Counts the signs of a clockwise or inconsistent winding ([`Winding`]).
    pub fn winding(&self) -> Winding {
        let finite: Vec<DVec3> = self
            .positions
            .iter()
            .filter(|p| p.is_finite())
            .map(|p| p.as_dvec3())
            .collect();
        let centre = finite.iter().sum::<DVec3>() / finite.len().max(1) as f64;
        let mut w = Winding::default();
        let mut edges: HashMap<(u32, u32), u32> = HashMap::with_capacity(self.triangles.len() * 3);
        for t in &self.triangles {
            let get = |i: u32| self.positions.get(i as usize).copied();
            let (Some(a), Some(b), Some(c)) = (get(t[0]), get(t[1]), get(t[2])) else {
                continue;
            };
            let Some(n) = face_normal(a, b, c) else {
                continue;
            };
            w.faces += 1;
            let vn: Vec3 = t
                .iter()
                .filter_map(|&i| self.normals.get(i as usize))
                .filter(|v| v.is_finite())
                .sum();
            if n.dot(crate::lighting::rescale_normal(vn)) < 0.0 {
                w.against_normals += 1;
            }
            let mid = (a.as_dvec3() + b.as_dvec3() + c.as_dvec3()) / 3.0;
            if n.as_dvec3().dot(mid - centre) < 0.0 {
                w.toward_centre += 1;
            }
            for k in 0..3 {
                let e = edges.entry((t[k], t[(k + 1) % 3])).or_insert(0);
                *e += 1;
                if *e == 2 {
                    w.inconsistent_edges += 1;
                }
            }
        }
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Figure;

    #[test]
    fn figures_are_wound_counter_clockwise() {
        for f in [Figure::Sphere, Figure::Teapot, Figure::Robot] {
            for n in [100, 1000] {
                let w = f.mesh(n).winding();
                assert_eq!(w.warning(), None, "{f} at {n}: {w:?}");
                assert!(w.faces > 0);
            }
        }
    }

    #[test]
    fn a_reversed_sphere_and_a_half_reversed_one_warn() {
        let m = Figure::Sphere.mesh(600);
        let reversed = |flip: &dyn Fn(usize) -> bool| Mesh {
            triangles: m
                .triangles
                .iter()
                .enumerate()
                .map(|(i, t)| if flip(i) { [t[0], t[2], t[1]] } else { *t })
                .collect(),
            ..m.clone()
        };
        let all = reversed(&|_| true);
        let w = all.winding();
        assert_eq!(w.against_normals, w.faces, "{w:?}");
        assert!(w.warning().unwrap().contains("--cull none"));
        // Normals recomputed from the reversed faces point inward too: the
        // centre test still sees it.
        let recomputed =
            Mesh::from_triangles(all.positions.clone(), all.triangles.clone()).unwrap();
        let w = recomputed.winding();
        assert!(2 * w.toward_centre > w.faces, "{w:?}");
        assert!(w.warning().unwrap().contains("centre"));
        let some = reversed(&|i| i % 7 == 0);
        let w = some.winding();
        assert!(w.inconsistent_edges > 0, "{w:?}");
        assert!(w.warning().unwrap().contains("inconsistent"));
    }
}
