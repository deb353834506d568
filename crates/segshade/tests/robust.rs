//! Inputs the library refuses, and inputs it must handle whatever their
//! scale: NaN shininess, bad light directions, normals of any finite length.

use glam::Vec3;
use segshade::{
    Backend, Figure, Lighting, Material, Mesh, Method, RenderOptions, Scene, SceneError, render,
};

/// Every method on every backend.
fn pairs() -> Vec<(Method, Backend)> {
    let methods = [
        Method::Exact,
        Method::Phong,
        Method::Gouraud,
        Method::Flat,
        Method::Hybrid(1),
        Method::Hybrid(4),
        Method::Hybrid(8),
    ];
    Backend::ALL
        .into_iter()
        .flat_map(|b| {
            methods
                .into_iter()
                .filter(move |&m| b.supports(m))
                .map(move |m| (m, b))
        })
        .collect()
}

#[test]
fn the_library_refuses_a_nan_shininess_with_an_error() {
    let mesh = Figure::Sphere.mesh(50);
    for s in [f32::NAN, 0.0, -1.0, f32::INFINITY, 1e6] {
        match Scene::new(&mesh, 16, s) {
            Err(SceneError::Input(e)) => assert!(e.to_string().contains("shininess"), "{e}"),
            other => panic!("shininess {s}: {other:?}"),
        }
        assert!(Lighting::new(Vec3::ONE, Material::with_shininess(s)).is_err());
    }
    let camera = segshade::Camera {
        fov_y_degrees: f32::NAN,
        ..Default::default()
    };
    let e = Scene::with_view(&mesh, 16, camera, Vec3::ONE, Material::default()).unwrap_err();
    assert!(e.to_string().contains("field of view"), "{e}");
    let e = Scene::with_view(
        &mesh,
        16,
        Default::default(),
        Vec3::ZERO,
        Material::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("light direction"), "{e}");
    assert!(Scene::with_view(&mesh, 16, Default::default(), Vec3::X, Material::default()).is_ok());
}

/// A sphere whose vertex normals are all multiplied by `k`.
fn scaled(k: f32) -> Scene {
    let m = Figure::Sphere.mesh(300);
    let normals = m.normals.iter().map(|n| *n * k).collect();
    let mesh = Mesh::with_normals(m.positions, normals, m.triangles).unwrap();
    Scene::new(&mesh, 48, 32.0).unwrap()
}

fn frame(scene: &Scene, m: Method, b: Backend) -> segshade::Frame {
    let options = RenderOptions {
        threads: 1,
        intensity: true,
    };
    render(scene, m, b, &options).unwrap()
}

/// Normals of length 1e30 overflowed `f32` when squared per pixel (and
/// 1e-30 fell under the zero-normal threshold), so they lit as ambient only;
/// rescaled once per triangle, they light as their unit versions, to within
/// the rounding of the (inexact) scale by 1e±30.
#[test]
fn a_normal_of_length_1e30_or_1e_30_lights_as_its_unit_version() {
    let unit = scaled(1.0);
    for k in [1e30f32, 1e-30, 3e38, 1e-38] {
        let other = scaled(k);
        for (m, b) in pairs() {
            let (a, z) = (frame(&unit, m, b), frame(&other, m, b));
            assert_eq!(a.depth, z.depth, "{m} on {b} at {k}: coverage");
            for (i, (p, q)) in a.color.iter().zip(&z.color).enumerate() {
                let (p, q) = (p.to_le_bytes(), q.to_le_bytes());
                assert!(
                    p.iter().zip(&q).all(|(x, y)| x.abs_diff(*y) <= 1),
                    "{m} on {b}, normals ×{k}: pixel {i}: {q:?} vs unit {p:?}"
                );
            }
            // And not merely ambient (red 0.08, level 20): the sphere is lit.
            assert!(
                z.color.iter().any(|c| c.to_le_bytes()[0] > 100),
                "{m} on {b} at {k}"
            );
        }
    }
}

/// The rescale is a power of two: exact, so normals ×2^±60 give the very
/// frame of the unit ones; and the figures' normals are never rescaled, so
/// their frames are those of the code before rescaling existed.
#[test]
fn power_of_two_normals_give_bit_identical_frames_and_figures_are_not_rescaled() {
    let unit = scaled(1.0);
    for k in [2f32.powi(60), 2f32.powi(-60), 2f32.powi(100)] {
        let other = scaled(k);
        for (m, b) in pairs() {
            let (a, z) = (frame(&unit, m, b), frame(&other, m, b));
            assert!(a.color == z.color, "{m} on {b}, normals ×{k}");
        }
    }
    for f in Figure::ALL {
        for n in [50, 1000] {
            for v in f.mesh(n).normals {
                assert_eq!(segshade_scene_exponent(v), 0, "{f} at {n}: {v}");
            }
        }
    }
}

fn segshade_scene_exponent(v: Vec3) -> i32 {
    segshade_scene::normal_rescale_exponent(v.abs().max_element())
}
