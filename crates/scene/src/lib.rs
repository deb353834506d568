//! The scene model of segshade (docs/design.md §2): no more than a scene needs.
//!
//! - [`Mesh`]: positions, triangles and per-vertex unit normals, with the paper's
//!   step 2 (vertex normals as the mean of the unit face normals around a vertex,
//!   after welding coincident positions) in [`Mesh::from_triangles`].
//! - [`Figure`]: the paper's test figures — `sphere`, `teapot`, `robot` — each
//!   built for a target triangle count `n` ([`Figure::mesh`]); the real count is
//!   `mesh.triangles.len()`.
//! - [`obj`]: OBJ loading through `tobj`, with our own validation so that bad
//!   files become errors naming the file and line, never panics.
//! - [`Camera`], [`Lighting`] (light + material) and [`Scene`], which bundles a
//!   normalised mesh with everything needed to render it.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod camera;
mod figures;
mod lighting;
mod mesh;
pub mod obj;

pub use camera::Camera;
pub use figures::{Figure, ParseFigureError};
pub use lighting::{Lighting, MIN_NORMAL_LEN2, Material, normalize_or_zero, normalize_or_zero_f64};
pub use mesh::{Mesh, MeshError};

use glam::{Mat3, Vec3};

/// Everything a frame depends on: a mesh already centred and scaled to the unit
/// ball ([`Mesh::normalized`]), a model rotation, the camera, the lighting and
/// the image size.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The mesh, in model space; [`Scene::new`] normalises it.
    pub mesh: Mesh,
    /// Rotation applied to positions and normals before viewing (identity by default).
    pub model: Mat3,
    /// The camera (the defaults of docs/design.md §2: [`Camera::default`]).
    pub camera: Camera,
    /// Light and material.
    pub lighting: Lighting,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
}

impl Scene {
    /// The scene of docs/design.md §2 for `mesh`: normalised to the unit ball, default
    /// camera, default light and material with shininess `shininess`, image
    /// `size × size`.
    pub fn new(mesh: &Mesh, size: u32, shininess: f32) -> Result<Scene, MeshError> {
        Ok(Scene {
            mesh: mesh.normalized()?,
            model: Mat3::IDENTITY,
            camera: Camera::default(),
            lighting: Lighting::new(Vec3::ONE, Material::with_shininess(shininess)),
            width: size,
            height: size,
        })
    }
}
