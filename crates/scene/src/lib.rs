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
mod winding;

pub use camera::Camera;
pub use figures::{Figure, ParseFigureError};
pub use lighting::{
    DEFAULT_POINT_LIGHT, InputError, Light, Lighting, MAX_POINT_LIGHT, MAX_SHININESS,
    MIN_NORMAL_LEN2, Material, Viewer, normal_rescale_exponent, normalize_any, normalize_or_zero,
    normalize_or_zero_f64, rescale_normal,
};
pub use mesh::{Mesh, MeshError, face_normal};
pub use winding::Winding;

use glam::{Mat3, Vec3};

/// Which triangles the rasterizer drops by facing.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Cull {
    /// Drop back faces (clockwise on screen), the default for closed meshes
    /// wound counter-clockwise seen from outside.
    #[default]
    Back,
    /// Draw both faces (a mesh wound the other way, or an open one).
    None,
}

/// Why a scene could not be built.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SceneError {
    /// The mesh cannot be drawn.
    Mesh(MeshError),
    /// A lighting, material or camera input is not finite or out of range.
    Input(InputError),
}

impl std::fmt::Display for SceneError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SceneError::Mesh(e) => e.fmt(f),
            SceneError::Input(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for SceneError {}

impl From<MeshError> for SceneError {
    fn from(e: MeshError) -> SceneError {
        SceneError::Mesh(e)
    }
}

impl From<InputError> for SceneError {
    fn from(e: InputError) -> SceneError {
        SceneError::Input(e)
    }
}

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
    /// Which faces to drop ([`Cull::Back`] by default).
    pub cull: Cull,
}

impl Scene {
    /// The scene of docs/design.md §2 for `mesh`: normalised to the unit ball, default
    /// camera, default light and material with shininess `shininess`, image
    /// `size × size`. Refuses a mesh that cannot be normalised and a
    /// shininess outside `(0, MAX_SHININESS]` (NaN included).
    pub fn new(mesh: &Mesh, size: u32, shininess: f32) -> Result<Scene, SceneError> {
        let lighting = Lighting::new(Vec3::ONE, Material::with_shininess(shininess))?;
        Ok(Scene {
            mesh: mesh.normalized()?,
            model: Mat3::IDENTITY,
            camera: Camera::default(),
            lighting,
            width: size,
            height: size,
            cull: Cull::Back,
        })
    }

    /// This scene lit by `light` and seen by `viewer` (docs/design.md §2),
    /// with its material unchanged; refuses a light [`Lighting::with_sources`]
    /// refuses.
    pub fn lit_by(mut self, light: Light, viewer: Viewer) -> Result<Scene, SceneError> {
        self.lighting = Lighting::with_sources(light, viewer, *self.lighting.material())?;
        Ok(self)
    }

    /// [`Scene::new`] with a given camera, light direction and material,
    /// all checked ([`Camera::validate`], [`Lighting::new`]).
    pub fn with_view(
        mesh: &Mesh,
        size: u32,
        camera: Camera,
        light_dir: Vec3,
        material: Material,
    ) -> Result<Scene, SceneError> {
        camera.validate()?;
        let lighting = Lighting::new(light_dir, material)?;
        Ok(Scene {
            camera,
            lighting,
            ..Scene::new(mesh, size, material.shininess)?
        })
    }
}
