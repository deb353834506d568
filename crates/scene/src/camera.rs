//! A perspective look-at camera with OpenGL conventions (docs/design.md §2).

use glam::{Mat4, Vec3, Vec4};

/// Perspective look-at camera: right-handed, looking down −z in view space,
/// clip-space depth in `[-w, w]` (OpenGL).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Eye position.
    pub eye: Vec3,
    /// Point looked at.
    pub target: Vec3,
    /// Up direction.
    pub up: Vec3,
    /// Vertical field of view in degrees.
    pub fov_y_degrees: f32,
    /// Near plane distance.
    pub near: f32,
    /// Far plane distance.
    pub far: f32,
}

impl Default for Camera {
    /// From (0, 0, 3) to the origin, up +y, vertical fov 40°, near 0.1, far 100.
    fn default() -> Self {
        Camera {
            eye: Vec3::new(0.0, 0.0, 3.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fov_y_degrees: 40.0,
            near: 0.1,
            far: 100.0,
        }
    }
}

impl Camera {
    /// The world → clip matrix for an image of the given aspect ratio (width / height).
    pub fn view_projection(&self, aspect: f32) -> Mat4 {
        // View: an orthonormal basis with the camera looking down −z (gluLookAt).
        let f = (self.target - self.eye).normalize();
        let s = f.cross(self.up).normalize();
        let u = s.cross(f);
        let view = Mat4::from_cols(
            Vec4::new(s.x, u.x, -f.x, 0.0),
            Vec4::new(s.y, u.y, -f.y, 0.0),
            Vec4::new(s.z, u.z, -f.z, 0.0),
            Vec4::new(-s.dot(self.eye), -u.dot(self.eye), f.dot(self.eye), 1.0),
        );
        // Projection: gluPerspective, depth mapped to [-w, w].
        let t = 1.0 / (self.fov_y_degrees.to_radians() * 0.5).tan();
        let (n, fa) = (self.near, self.far);
        let proj = Mat4::from_cols(
            Vec4::new(t / aspect, 0.0, 0.0, 0.0),
            Vec4::new(0.0, t, 0.0, 0.0),
            Vec4::new(0.0, 0.0, (fa + n) / (n - fa), -1.0),
            Vec4::new(0.0, 0.0, 2.0 * fa * n / (n - fa), 0.0),
        );
        proj * view
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_origin_projects_to_the_centre_and_up_is_up() {
        let m = Camera::default().view_projection(1.0);
        let o = m * Vec4::new(0.0, 0.0, 0.0, 1.0);
        assert!((o.x / o.w).abs() < 1e-6 && (o.y / o.w).abs() < 1e-6);
        assert!(
            (o.w - 3.0).abs() < 1e-6,
            "w is the distance along the view axis"
        );
        let up = m * Vec4::new(0.0, 0.5, 0.0, 1.0);
        assert!(up.y / up.w > 0.0);
        // A point on the near plane maps to depth −1, on the far plane to +1.
        let near = m * Vec4::new(0.0, 0.0, 2.9, 1.0);
        assert!((near.z / near.w + 1.0).abs() < 1e-4);
        // The top of the field of view: tan(20°)·3 above the axis at distance 3.
        let top = m * Vec4::new(0.0, 3.0 * 20f32.to_radians().tan(), 0.0, 1.0);
        assert!((top.y / top.w - 1.0).abs() < 1e-5);
    }
}
