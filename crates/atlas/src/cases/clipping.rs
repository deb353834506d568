//! Case 9: the near plane — triangles are skipped, not clipped.
//!
//! A triangle with a vertex behind or on the near plane is skipped whole
//! and counted (`near`); no method draws any part of it, so every error
//! figure against exact is blind to it, but the image has a hole where the
//! triangle's visible part should be. A camera beside the robot's right
//! shoulder, less than 0.1 (in the unit ball's units) from the arm, shows
//! it: with the near plane at 0.1 the arm and shoulder vanish and the image
//! shows what lies behind them.

use glam::Vec3;
use segshade::{Figure, Method, Scene};

use crate::Atlas;
use crate::measure::{self, METHODS};

/// The robot seen from `eye`, looking at `(0, 0.1, 0)`, at `size`², near plane
/// `near`: (the scene, triangles, skipped at the near plane, pixels covered).
pub fn close_robot(eye: Vec3, near: f32, size: u32) -> (Scene, u64, u64, u64) {
    let mut scene = Scene::new(&Figure::Robot.mesh(1000), size, 32.0).unwrap();
    scene.camera.eye = eye;
    scene.camera.target = Vec3::new(0.0, 0.1, 0.0);
    scene.camera.near = near;
    let f = segshade::render(
        &scene,
        Method::Flat,
        segshade::Backend::Scalar,
        &segshade::RenderOptions::default(),
    )
    .unwrap();
    let covered = (0..f.color.len()).filter(|&i| f.covered(i)).count() as u64;
    (scene, f.stats.triangles, f.stats.near, covered)
}

/// Writes case 9's figures and numbers.
pub fn generate(atlas: &mut Atlas) -> Result<(), String> {
    let eye = Vec3::new(0.42, 0.25, 0.16);
    let mut t = String::from(
        "| near plane | triangles | skipped (near) | pixels covered of 65536 |\n|---:|---:|---:|---:|\n",
    );
    for near in [0.1f32, 0.03, 0.01] {
        let (_, n, skipped, covered) = close_robot(eye, near, 256);
        t += &format!("| {near} | {n} | {skipped} | {covered} |\n");
    }
    atlas.set("case9.table", t);
    let (scene, ..) = close_robot(eye, 0.1, 256);
    let (wide, ..) = close_robot(eye, 0.01, 256);
    let f = segshade::render(
        &wide,
        Method::Exact,
        segshade::Backend::Scalar,
        &segshade::RenderOptions::default(),
    )
    .unwrap();
    let img = atlas.png(
        "case9-near001.png",
        &crate::image::Rgba::from_frame(&f),
        "near plane 0.01",
    )?;
    atlas.set("case9.near001", img);
    let runs = measure::render_all(&scene, &METHODS);
    atlas.set("case9.errors", measure::error_table(&runs));
    let g = atlas.gallery("case9", &runs, 16.0, None, 1)?;
    atlas.set("case9.gallery", g);
    Ok(())
}
