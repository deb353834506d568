//! A perspective look-at camera with OpenGL conventions (docs/design.md §2).

use glam::{Mat4, Vec3, Vec4};

use crate::InputError;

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
    /// A camera from `eye` toward `target`, checked ([`Camera::validate`]).
    pub fn new(
        eye: Vec3,
        target: Vec3,
        up: Vec3,
        fov_y_degrees: f32,
        near: f32,
        far: f32,
    ) -> Result<Camera, InputError> {
        let c = Camera {
            eye,
            target,
            up,
            fov_y_degrees,
            near,
            far,
        };
        c.validate()?;
        Ok(c)
    }

    /// Checks that the view is defined: finite eye, target and up, the eye
    /// apart from the target, up not along the view direction, a field of
    /// view in `(0°, 180°)` and `0 < near < far`, all finite.
    pub fn validate(&self) -> Result<(), InputError> {
        let err = |m: String| Err(InputError(m));
        if !(self.eye.is_finite() && self.target.is_finite() && self.up.is_finite()) {
            return err(format!(
                "camera eye {}, target {} and up {} must be finite",
                self.eye, self.target, self.up
            ));
        }
        let f = (self.target - self.eye).normalize_or_zero();
        if f == Vec3::ZERO {
            return err(format!(
                "camera eye {} and target {} coincide",
                self.eye, self.target
            ));
        }
        if f.cross(self.up.normalize_or_zero()).length_squared() < 1e-12 {
            return err(format!(
                "camera up {} is zero or along the view direction {f}",
                self.up
            ));
        }
        if !(self.fov_y_degrees > 0.0 && self.fov_y_degrees < 180.0) {
            return err(format!(
                "field of view {}° is outside (0°, 180°)",
                self.fov_y_degrees
            ));
        }
        if !(self.near > 0.0 && self.near < self.far && self.far.is_finite()) {
            return err(format!(
                "near {} and far {} planes must satisfy 0 < near < far < ∞",
                self.near, self.far
            ));
        }
        Ok(())
    }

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
    fn bad_cameras_are_refused() {
        assert!(Camera::default().validate().is_ok());
        let d = Camera::default();
        let bad = [
            Camera {
                eye: Vec3::NAN,
                ..d
            },
            Camera { target: d.eye, ..d },
            Camera { up: Vec3::Z, ..d },
            Camera {
                up: Vec3::ZERO,
                ..d
            },
            Camera {
                fov_y_degrees: 180.0,
                ..d
            },
            Camera {
                fov_y_degrees: f32::NAN,
                ..d
            },
            Camera { near: 0.0, ..d },
            Camera { near: 200.0, ..d },
            Camera {
                far: f32::INFINITY,
                ..d
            },
        ];
        for c in bad {
            assert!(c.validate().is_err(), "{c:?}");
            assert!(Camera::new(c.eye, c.target, c.up, c.fov_y_degrees, c.near, c.far).is_err());
        }
    }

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
