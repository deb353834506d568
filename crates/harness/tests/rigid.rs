//! Property: random meshes under random rigid transforms never give a NaN
//! or out-of-range intensity, a write outside the covered pixels, or
//! coverage that differs between methods, in any method on any backend.
//!
//! The case count comes from `PROPTEST_CASES` (256 by default, so that
//! `cargo test --workspace` stays fast); the long run is
//! `PROPTEST_CASES=10000 cargo test -p segshade-harness --test rigid`.

use glam::{Mat3, Quat, Vec3};
use proptest::prelude::*;
use segshade::{Cull, Mesh, RenderOptions, Scene, SimdOptions};
use segshade_harness::check::{self, Rendered};

fn coord() -> impl Strategy<Value = f32> {
    prop_oneof![
        4 => -1.0f32..1.0,
        // Coincident and axis-aligned vertices.
        1 => prop::sample::select(vec![0.0f32, 0.5, -0.5, 1.0]),
    ]
}

fn vec3() -> impl Strategy<Value = Vec3> {
    (coord(), coord(), coord()).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

prop_compose! {
    fn mesh()(count in 3usize..16)(
        positions in prop::collection::vec(vec3(), count),
        normals in prop::collection::vec(vec3(), count),
        given in any::<bool>(),
        tris in prop::collection::vec([0..count as u32, 0..count as u32, 0..count as u32], 1..24),
    ) -> Option<Mesh> {
        if given {
            Mesh::with_normals(positions, normals, tris).ok()
        } else {
            Mesh::from_triangles(positions, tris).ok()
        }
    }
}

prop_compose! {
    /// A rotation (a random unit quaternion) and a shift of the camera.
    fn rigid()(
        q in (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0),
        t in (-0.8f32..0.8, -0.8f32..0.8, -1.5f32..1.5),
    ) -> (Mat3, Vec3) {
        let q = Quat::from_xyzw(q.0, q.1, q.2, q.3);
        let q = if q.length_squared() > 1e-6 { q.normalize() } else { Quat::IDENTITY };
        (Mat3::from_quat(q), Vec3::new(t.0, t.1, t.2))
    }
}

/// Renders `scene` with every method and backend and checks every frame
/// and what they share; returns the covered pixels of the first frame.
fn check_all(scene: &Scene, simd: &SimdOptions) -> usize {
    let options = RenderOptions {
        threads: 1,
        intensity: true,
    };
    let frames: Vec<Rendered> = segshade_harness::pairs()
        .map(|(method, backend)| Rendered {
            method,
            backend,
            frame: segshade::render(scene, method, backend.with_simd(*simd), &options).unwrap(),
        })
        .collect();
    for f in &frames {
        check::frame(f);
    }
    check::agree(&frames);
    let f = &frames[0].frame;
    (0..f.depth.len()).filter(|&i| f.covered(i)).count()
}

/// The property's path draws: a closed figure under the same kind of
/// motions covers pixels every time (so the property is not vacuous).
#[test]
fn a_sphere_under_rigid_motions_is_drawn_and_keeps_every_invariant() {
    let mesh = segshade::Figure::Sphere.mesh(200);
    for k in 0..40 {
        let t = k as f32 * 0.37;
        let mut scene = Scene::new(&mesh, 24, 32.0).unwrap();
        scene.model = Mat3::from_quat(Quat::from_axis_angle(
            Vec3::new(t.sin(), t.cos(), 0.5).normalize(),
            t * 2.0,
        ));
        let shift = Vec3::new(0.3 * t.cos(), -0.2 * t.sin(), 1.2 * (t * 0.5).sin());
        scene.camera.eye += shift;
        scene.camera.target += shift;
        let covered = check_all(&scene, &segshade_harness::variant(k as u8));
        assert!(covered > 50, "motion {k}: {covered} pixels covered");
    }
}

proptest! {
    #[test]
    fn random_meshes_under_rigid_motions_keep_every_invariant(
        mesh in mesh(),
        (rotation, shift) in rigid(),
        size in (1u32..40, 1u32..40),
        cull in any::<bool>(),
        variant in any::<u8>(),
    ) {
        let Some(mesh) = mesh else { return Ok(()) };
        let Ok(mut scene) = Scene::new(&mesh, size.0, 32.0) else { return Ok(()) };
        scene.height = size.1;
        scene.model = rotation;
        scene.camera.eye += shift;
        scene.camera.target += shift;
        scene.cull = if cull { Cull::Back } else { Cull::None };
        check_all(&scene, &segshade_harness::variant(variant));
    }
}
