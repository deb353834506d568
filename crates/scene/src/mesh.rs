//! Triangle meshes and the paper's step 2: vertex normals as the mean of the
//! unit normals of the faces around each vertex, after welding.

use std::collections::HashMap;

use glam::{DVec3, Vec3};

/// A triangle mesh with one unit normal per vertex.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Per-vertex normals, one per position (unit, or zero where no face defines one).
    pub normals: Vec<Vec3>,
    /// Triangles as indices into `positions`, counter-clockwise when front-facing.
    pub triangles: Vec<[u32; 3]>,
}

/// Why a mesh cannot be used.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum MeshError {
    /// The mesh has no triangles.
    Empty,
    /// A triangle refers to a vertex that does not exist.
    IndexOutOfRange {
        /// The triangle's position in the list.
        triangle: usize,
        /// The bad index.
        index: u32,
        /// How many vertices there are.
        vertices: usize,
    },
    /// `normals` and `positions` differ in length.
    NormalCount {
        /// Number of positions.
        positions: usize,
        /// Number of normals.
        normals: usize,
    },
    /// No two finite vertices are apart, so the mesh cannot be scaled to the unit ball.
    NoExtent,
    /// More vertices than 32-bit indices can address.
    TooManyVertices(usize),
}

impl std::fmt::Display for MeshError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            MeshError::Empty => write!(f, "the mesh has no triangles"),
            MeshError::IndexOutOfRange {
                triangle,
                index,
                vertices,
            } => write!(
                f,
                "triangle {triangle} uses vertex index {index}, but there are only {vertices} vertices"
            ),
            MeshError::NormalCount { positions, normals } => {
                write!(f, "{normals} normals for {positions} positions")
            }
            MeshError::NoExtent => {
                write!(
                    f,
                    "the mesh has no extent (fewer than two distinct finite vertices)"
                )
            }
            MeshError::TooManyVertices(n) => write!(f, "{n} vertices do not fit 32-bit indices"),
        }
    }
}

impl std::error::Error for MeshError {}

impl Mesh {
    /// A mesh whose vertex normals are computed by the paper's step 2
    /// (`vertex_normals`).
    pub fn from_triangles(
        positions: Vec<Vec3>,
        triangles: Vec<[u32; 3]>,
    ) -> Result<Mesh, MeshError> {
        check_indices(positions.len(), &triangles)?;
        let normals = vertex_normals(&positions, &triangles);
        Ok(Mesh {
            positions,
            normals,
            triangles,
        })
    }

    /// A mesh with the given vertex normals, used as they are.
    pub fn with_normals(
        positions: Vec<Vec3>,
        normals: Vec<Vec3>,
        triangles: Vec<[u32; 3]>,
    ) -> Result<Mesh, MeshError> {
        check_indices(positions.len(), &triangles)?;
        if normals.len() != positions.len() {
            return Err(MeshError::NormalCount {
                positions: positions.len(),
                normals: normals.len(),
            });
        }
        Ok(Mesh {
            positions,
            normals,
            triangles,
        })
    }

    /// Checks the invariants the renderer relies on: triangles present, indices
    /// in range, one normal per position.
    pub fn validate(&self) -> Result<(), MeshError> {
        if self.triangles.is_empty() {
            return Err(MeshError::Empty);
        }
        check_indices(self.positions.len(), &self.triangles)?;
        if self.normals.len() != self.positions.len() {
            return Err(MeshError::NormalCount {
                positions: self.positions.len(),
                normals: self.normals.len(),
            });
        }
        Ok(())
    }

    /// The mesh centred at its bounding box's centre and scaled so that its
    /// farthest vertex lies at distance 1 (docs/design.md §2). Non-finite vertices are
    /// left out of the bounds (their triangles are skipped when drawn).
    pub fn normalized(&self) -> Result<Mesh, MeshError> {
        self.validate()?;
        let finite = || {
            self.positions
                .iter()
                .filter(|p| p.is_finite())
                .map(|p| p.as_dvec3())
        };
        let (lo, hi) = finite().fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(lo, hi), p| (lo.min(p), hi.max(p)),
        );
        let centre = (lo + hi) * 0.5;
        let radius = finite()
            .map(|p| (p - centre).length())
            .fold(0.0f64, f64::max);
        if !(radius > 0.0 && radius.is_finite() && centre.is_finite()) {
            return Err(MeshError::NoExtent);
        }
        let positions = self
            .positions
            .iter()
            .map(|p| ((p.as_dvec3() - centre) / radius).as_vec3())
            .collect();
        Ok(Mesh {
            positions,
            normals: self.normals.clone(),
            triangles: self.triangles.clone(),
        })
    }
}

fn check_indices(vertices: usize, triangles: &[[u32; 3]]) -> Result<(), MeshError> {
    if u32::try_from(vertices).is_err() {
        return Err(MeshError::TooManyVertices(vertices));
    }
    for (triangle, t) in triangles.iter().enumerate() {
        if let Some(&index) = t.iter().find(|&&i| i as usize >= vertices) {
            return Err(MeshError::IndexOutOfRange {
                triangle,
                index,
                vertices,
            });
        }
    }
    Ok(())
}

/// The unit normal of a triangle (counter-clockwise), or `None` if it has no area
/// or a non-finite vertex.
pub fn face_normal(a: Vec3, b: Vec3, c: Vec3) -> Option<Vec3> {
    let n = (b.as_dvec3() - a.as_dvec3()).cross(c.as_dvec3() - a.as_dvec3());
    let len = n.length();
    (len > 0.0 && len.is_finite()).then(|| (n / len).as_vec3())
}

/// Step 2 of the method: each vertex normal is the mean of the unit normals of
/// the faces that share the vertex, normalised. Vertices at the same position
/// are welded first, so that patches or parts which meet without sharing
/// indices still share normals. Zero-area faces do not vote. Where the mean is
/// (nearly) zero the vertex takes its first face's normal; a vertex with no
/// face gets the zero vector.
pub fn vertex_normals(positions: &[Vec3], triangles: &[[u32; 3]]) -> Vec<Vec3> {
    // Weld: positions that agree to ~1e-6 of the unit ball share one id. The key
    // is a grid cell; exact duplicates (as in patch borders) always land together.
    let mut ids: HashMap<[i64; 3], u32> = HashMap::with_capacity(positions.len());
    let weld: Vec<u32> = positions
        .iter()
        .map(|p| {
            let k = |v: f32| (v as f64 * 1e6).round() as i64;
            let next = ids.len() as u32;
            *ids.entry([k(p.x), k(p.y), k(p.z)]).or_insert(next)
        })
        .collect();
    let mut sum = vec![DVec3::ZERO; ids.len()];
    let mut first: Vec<Option<Vec3>> = vec![None; ids.len()];
    for t in triangles {
        let [a, b, c] = t.map(|i| positions[i as usize]);
        let Some(n) = face_normal(a, b, c) else {
            continue;
        };
        for &i in t {
            let w = weld[i as usize] as usize;
            sum[w] += n.as_dvec3();
            first[w].get_or_insert(n);
        }
    }
    weld.iter()
        .map(|&w| {
            let s = sum[w as usize];
            let len = s.length();
            if len > 1e-6 {
                (s / len).as_vec3()
            } else {
                first[w as usize].unwrap_or(Vec3::ZERO)
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normals_of_a_tetrahedron_corner_are_the_mean_of_its_faces() {
        // Three faces of a corner at the origin with outward normals −x, −y, −z.
        let p = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z];
        let t = vec![[0, 2, 1], [0, 1, 3], [0, 3, 2]];
        let m = Mesh::from_triangles(p, t).unwrap();
        let want = Vec3::splat(-1.0).normalize();
        assert!((m.normals[0] - want).length() < 1e-6, "{}", m.normals[0]);
    }

    #[test]
    fn welding_joins_coincident_vertices() {
        // Two triangles folded at a shared edge, but with duplicated vertices.
        let p = vec![
            Vec3::ZERO,
            Vec3::X,
            Vec3::Y, // face in z = 0, normal +z
            Vec3::ZERO,
            Vec3::Z,
            Vec3::X, // face in y = 0, normal +y
        ];
        let m = Mesh::from_triangles(p, vec![[0, 1, 2], [3, 4, 5]]).unwrap();
        let want = Vec3::new(0.0, 1.0, 1.0).normalize();
        assert!((m.normals[0] - want).length() < 1e-6);
        assert!((m.normals[3] - want).length() < 1e-6);
        assert_eq!(m.normals[2], Vec3::Z);
    }

    #[test]
    fn opposite_faces_fall_back_to_the_first_face() {
        let p = vec![Vec3::ZERO, Vec3::X, Vec3::Y];
        let m = Mesh::from_triangles(p, vec![[0, 1, 2], [0, 2, 1]]).unwrap();
        assert_eq!(m.normals[0], Vec3::Z);
    }

    #[test]
    fn bad_indices_and_empty_meshes_are_errors() {
        assert!(matches!(
            Mesh::from_triangles(vec![Vec3::ZERO], vec![[0, 0, 1]]),
            Err(MeshError::IndexOutOfRange { index: 1, .. })
        ));
        assert_eq!(Mesh::default().normalized(), Err(MeshError::Empty));
        let flat = Mesh::from_triangles(vec![Vec3::ONE; 3], vec![[0, 1, 2]]).unwrap();
        assert_eq!(flat.normalized(), Err(MeshError::NoExtent));
    }

    #[test]
    fn normalized_fits_the_unit_ball_and_ignores_non_finite_vertices() {
        let p = vec![
            Vec3::new(10.0, 0.0, 0.0),
            Vec3::new(14.0, 0.0, 0.0),
            Vec3::new(12.0, 2.0, 0.0),
            Vec3::NAN,
        ];
        let m = Mesh::from_triangles(p, vec![[0, 1, 2], [0, 1, 3]])
            .unwrap()
            .normalized()
            .unwrap();
        let r = m.positions[..3]
            .iter()
            .map(|p| p.length())
            .fold(0.0f32, f32::max);
        assert!((r - 1.0).abs() < 1e-6);
        assert!(m.positions[3].is_nan());
    }
}
