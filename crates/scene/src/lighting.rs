//! The lighting model (docs/design.md §2): by default one directional light
//! and a viewer at infinity along +z, so `L` and the halfway vector
//! `H = normalize(L + V)` are constant. The lighting-cost axis adds a point
//! light ([`Light::Point`]: `L = normalize(P_light − p)` per pixel) and a
//! local viewer ([`Viewer::Local`]: `V = normalize(eye − p)` per pixel), where
//! `p` is the pixel's world position, unprojected from its screen position
//! and depth ([`Lighting::position`]); with either, `H` is per pixel too.
//!
//! `I = ka·C + kd·C·max(0, N·L) + ks·max(0, N·H)^n_s`, clamped to `[0, 1]` per
//! channel, with base colour `C` for ambient and diffuse and a white specular.
//!
//! Two evaluations live here, because every backend must agree on them:
//! [`Lighting::shade`] in `f32` (the "classic Phong" of the paper, also used at
//! the vertices by Gouraud) and [`Lighting::shade_f64`] (the ground truth of
//! every error figure).

use glam::{DMat4, DVec3, DVec4, Mat4, Vec3};

use crate::Camera;

/// Below this squared length a normal is treated as the zero vector and the
/// pixel receives ambient light only. This is the rule for every backend: an
/// interpolated normal can pass through zero length (opposite vertex normals,
/// the paper's closed-form denominator reaching 0), and the result must stay
/// finite (docs/design.md §4).
pub const MIN_NORMAL_LEN2: f32 = 1e-24;

/// `n / |n|`, or the zero vector when `|n|²` is below [`MIN_NORMAL_LEN2`] or not
/// finite (which also maps NaN to zero). Uses `1 / sqrt`, as classic Phong does.
#[inline]
pub fn normalize_or_zero(n: Vec3) -> Vec3 {
    let len2 = n.dot(n);
    if len2 > MIN_NORMAL_LEN2 && len2.is_finite() {
        n * (1.0 / len2.sqrt())
    } else {
        Vec3::ZERO
    }
}

/// `n` multiplied by a power of two (exact in floating point) so that its
/// largest component is in `[0.5, 1)`, when that component lies outside
/// `[2^-20, 2^20]`; `n` itself otherwise (so unit normals are untouched,
/// bit for bit). Zero and non-finite vectors come back unchanged.
///
/// Squaring a component above ~1.8e19 overflows `f32` and one below ~1e-12
/// falls under [`MIN_NORMAL_LEN2`], which would light such a normal as zero.
/// Rescaling first lets any finite non-zero normal light as its direction.
#[inline]
pub fn rescale_normal(n: Vec3) -> Vec3 {
    let e = normal_rescale_exponent(n.abs().max_element());
    if e == 0 {
        return n;
    }
    // 2^e may not be an f32 (|e| ≤ 150): two exact steps.
    let h = e / 2;
    n * 2f32.powi(h) * 2f32.powi(e - h)
}

/// The exponent `e` of the power of two [`rescale_normal`] multiplies by,
/// for a vector whose largest absolute component is `m`: 0 unless `m` is
/// finite, non-zero and outside `[2^-20, 2^20]`, else the `e` that brings
/// `m·2^e` into `[0.5, 1)`.
#[inline]
pub fn normal_rescale_exponent(m: f32) -> i32 {
    const LO: f32 = 1.0 / (1u32 << 20) as f32;
    const HI: f32 = (1u32 << 20) as f32;
    if !(m.is_finite() && m > 0.0) || (LO..=HI).contains(&m) {
        return 0;
    }
    // In f64, where every 2^e needed here is a normal number.
    let m = m as f64;
    let mut e = -(m.log2().floor() as i32) - 1;
    // log2 may be off by one near a power of two.
    let r = m * 2f64.powi(e);
    if r >= 1.0 {
        e -= 1;
    } else if r < 0.5 {
        e += 1;
    }
    e
}

/// [`normalize_or_zero`] after [`rescale_normal`]: the unit direction of any
/// finite non-zero vector (for a vertex normal, once per vertex; the
/// per-pixel loops keep [`normalize_or_zero`]).
#[inline]
pub fn normalize_any(n: Vec3) -> Vec3 {
    normalize_or_zero(rescale_normal(n))
}

/// A lighting, material or camera input that is not finite or out of range.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InputError(pub String);

impl std::fmt::Display for InputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for InputError {}

/// The largest shininess accepted (the sweep's end, docs/design.md §2).
pub const MAX_SHININESS: f32 = 65536.0;

/// The `f64` twin of [`normalize_or_zero`], with the same threshold.
#[inline]
pub fn normalize_or_zero_f64(n: DVec3) -> DVec3 {
    let len2 = n.dot(n);
    if len2 > MIN_NORMAL_LEN2 as f64 && len2.is_finite() {
        n / len2.sqrt()
    } else {
        DVec3::ZERO
    }
}

/// Surface reflectance (docs/design.md §2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Ambient coefficient `ka`.
    pub ka: f32,
    /// Diffuse coefficient `kd`.
    pub kd: f32,
    /// Specular coefficient `ks`.
    pub ks: f32,
    /// Phong exponent `n_s`.
    pub shininess: f32,
    /// Base colour `C` of the ambient and diffuse terms (specular is white).
    pub color: Vec3,
}

impl Default for Material {
    fn default() -> Self {
        Material::with_shininess(32.0)
    }
}

impl Material {
    /// The material of docs/design.md §2 (`ka = 0.1, kd = 0.7, ks = 0.5`, `C = (0.8, 0.3, 0.2)`)
    /// with the given shininess.
    pub fn with_shininess(shininess: f32) -> Material {
        Material {
            ka: 0.1,
            kd: 0.7,
            ks: 0.5,
            shininess,
            color: Vec3::new(0.8, 0.3, 0.2),
        }
    }

    /// A material from its coefficients, checked ([`Material::validate`]).
    pub fn new(
        ka: f32,
        kd: f32,
        ks: f32,
        shininess: f32,
        color: Vec3,
    ) -> Result<Material, InputError> {
        let m = Material {
            ka,
            kd,
            ks,
            shininess,
            color,
        };
        m.validate()?;
        Ok(m)
    }

    /// Checks that the material can be lit: shininess finite in
    /// `(0, MAX_SHININESS]`, coefficients finite in `[0, 1]`, colour
    /// channels finite in `[0, 1]`.
    pub fn validate(&self) -> Result<(), InputError> {
        let s = self.shininess;
        if !(s.is_finite() && s > 0.0 && s <= MAX_SHININESS) {
            return Err(InputError(format!(
                "shininess {s} is outside (0, {MAX_SHININESS}]"
            )));
        }
        for (name, k) in [("ka", self.ka), ("kd", self.kd), ("ks", self.ks)] {
            if !(0.0..=1.0).contains(&k) {
                return Err(InputError(format!(
                    "material coefficient {name} = {k} is outside [0, 1]"
                )));
            }
        }
        if !(self.color.is_finite()
            && self.color.cmpge(Vec3::ZERO).all()
            && self.color.cmple(Vec3::ONE).all())
        {
            return Err(InputError(format!(
                "material colour {} is outside [0, 1]",
                self.color
            )));
        }
        Ok(())
    }
}

/// Where the light is (docs/design.md §2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Light {
    /// A light at infinity, in the given direction from every surface point
    /// (normalised by [`Lighting::with_sources`]): `L` is constant.
    Directional(Vec3),
    /// A point light at the given world position: `L = normalize(P − p)` at
    /// each pixel's world position `p`.
    Point(Vec3),
}

/// The point light of `--light point` when no position is given: `(2, 2, 2)`,
/// on the default directional light's line, 3.46 units from the centre of the
/// unit-ball mesh, so that `L` turns by up to ~35° across it.
pub const DEFAULT_POINT_LIGHT: Vec3 = Vec3::new(2.0, 2.0, 2.0);

impl Light {
    /// The default light, toward `(1, 1, 1)`.
    pub const DEFAULT: Light = Light::Directional(Vec3::ONE);
}

impl std::fmt::Display for Light {
    /// `directional` for the default light, `directional:x,y,z` or
    /// `point:x,y,z` otherwise (what [`str::parse`] reads back).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Light::Directional(d) if *d == Vec3::ONE || *d == Vec3::ONE.normalize() => {
                f.write_str("directional")
            }
            Light::Directional(d) => write!(f, "directional:{},{},{}", d.x, d.y, d.z),
            Light::Point(p) => write!(f, "point:{},{},{}", p.x, p.y, p.z),
        }
    }
}

impl std::str::FromStr for Light {
    type Err = InputError;
    /// `directional` (toward `(1, 1, 1)`), `directional:x,y,z`, `point`
    /// (at [`DEFAULT_POINT_LIGHT`]) or `point:x,y,z` (world coordinates;
    /// the figures lie in the unit ball, the camera at `(0, 0, 3)`).
    fn from_str(s: &str) -> Result<Light, InputError> {
        let (kind, at) = match s.split_once(':') {
            Some((k, a)) => (k, Some(a)),
            None => (s, None),
        };
        let vector = |a: &str| -> Result<Vec3, InputError> {
            let c: Vec<&str> = a.split(',').collect();
            let parsed: Option<Vec<f32>> = c.iter().map(|v| v.trim().parse().ok()).collect();
            match parsed.as_deref() {
                Some(&[x, y, z]) if x.is_finite() && y.is_finite() && z.is_finite() => {
                    Ok(Vec3::new(x, y, z))
                }
                _ => Err(InputError(format!(
                    "'{a}' is not three finite numbers x,y,z"
                ))),
            }
        };
        match (kind, at) {
            ("directional", None) => Ok(Light::DEFAULT),
            ("directional", Some(a)) => Ok(Light::Directional(vector(a)?)),
            ("point", None) => Ok(Light::Point(DEFAULT_POINT_LIGHT)),
            ("point", Some(a)) => Ok(Light::Point(vector(a)?)),
            _ => Err(InputError(format!(
                "unknown light '{s}' (expected directional, directional:x,y,z, point or point:x,y,z)"
            ))),
        }
    }
}

/// The largest coordinate of a point light accepted: `1e18`, so that
/// `|P − p|²` stays finite in `f32` for every drawn pixel.
pub const MAX_POINT_LIGHT: f32 = 1e18;

/// Where the viewer is (docs/design.md §2).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Viewer {
    /// At infinity along +z: `V = (0, 0, 1)` everywhere (the default).
    #[default]
    Infinite,
    /// At the camera's eye ([`Lighting::seen_by`]): `V = normalize(eye − p)` per pixel.
    Local,
}

impl std::fmt::Display for Viewer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Viewer::Infinite => "infinite",
            Viewer::Local => "local",
        })
    }
}

impl std::str::FromStr for Viewer {
    type Err = InputError;
    /// `infinite` or `local`.
    fn from_str(s: &str) -> Result<Viewer, InputError> {
        match s {
            "infinite" => Ok(Viewer::Infinite),
            "local" => Ok(Viewer::Local),
            _ => Err(InputError(format!(
                "unknown viewer '{s}' (expected infinite or local)"
            ))),
        }
    }
}

/// A light and a material, with the constants every shader needs precomputed.
///
/// The fields are private because all but the light direction and the
/// material are derived from them by [`Lighting::new`]: changing one alone
/// would leave the others stale. Build a new `Lighting` instead.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lighting {
    l: Vec3,
    h: Vec3,
    material: Material,
    ambient: Vec3,
    diffuse: Vec3,
    int_shininess: Option<u32>,
    spec_cutoff: f32,
    /// The point light's position, when the light is a point.
    point: Option<Vec3>,
    viewer: Viewer,
    /// The eye of the camera last given to [`Lighting::seen_by`].
    eye: Vec3,
    /// Screen `(x, y, depth, 1)` to homogeneous world position.
    unproject: Mat4,
}

impl Default for Lighting {
    fn default() -> Self {
        Lighting::build(Vec3::ONE, Material::default())
    }
}

impl Lighting {
    /// The lighting for a light *toward* `light_dir` (normalised here) and a
    /// viewer along +z. Refuses a light direction that is not finite or is
    /// zero, and a material that fails [`Material::validate`] (a NaN
    /// shininess among others).
    pub fn new(light_dir: Vec3, material: Material) -> Result<Lighting, InputError> {
        if !light_dir.is_finite() || normalize_any(light_dir) == Vec3::ZERO {
            return Err(InputError(format!(
                "light direction {light_dir} is not a finite non-zero vector"
            )));
        }
        material.validate()?;
        Ok(Lighting::build(light_dir, material))
    }

    /// A lighting with its fields as given, unchecked: `l` and `h` are used
    /// as they are (not normalised), `int_shininess` and `spec_cutoff` are not
    /// derived from the material; only `ka·C` and `kd·C` are. For robustness
    /// tests that feed the shaders lightings [`Lighting::new`] refuses (a
    /// NaN or zero light, a NaN shininess): every shader must stay finite
    /// and in range with them too.
    pub fn unchecked(
        l: Vec3,
        h: Vec3,
        material: Material,
        int_shininess: Option<u32>,
        spec_cutoff: f32,
    ) -> Lighting {
        Lighting {
            l,
            h,
            material,
            ambient: material.color * material.ka,
            diffuse: material.color * material.kd,
            int_shininess,
            spec_cutoff,
            point: None,
            viewer: Viewer::Infinite,
            eye: Vec3::Z,
            unproject: Mat4::IDENTITY,
        }
    }

    /// The lighting of `light` seen by `viewer`, for `material`. A point
    /// light's `l()` and `h()` are those of a directional light toward its
    /// position from the origin (what methods that assume a constant `L`
    /// would use; the facade refuses them such a lighting). Refuses a
    /// direction that is not finite or zero, a position that is not finite
    /// or farther than [`MAX_POINT_LIGHT`] on an axis, and a material that
    /// fails [`Material::validate`].
    ///
    /// A local viewer and the per-pixel positions need the camera and the
    /// image: [`Lighting::seen_by`] sets them (rendering a scene does it
    /// with the scene's). Until then the viewer is at `(0, 0, 1)` and a
    /// pixel's position is its screen position `(x, y, depth)`.
    pub fn with_sources(
        light: Light,
        viewer: Viewer,
        material: Material,
    ) -> Result<Lighting, InputError> {
        let mut lit = match light {
            Light::Directional(d) => Lighting::new(d, material)?,
            Light::Point(p) => {
                if !p.is_finite() {
                    return Err(InputError(format!(
                        "point light position {p} is not finite"
                    )));
                }
                // |P − p|² must not overflow `f32` in the per-pixel
                // normalisation (which would light it as no light at all).
                if p.abs().max_element() > MAX_POINT_LIGHT {
                    return Err(InputError(format!(
                        "point light position {p} is farther than {MAX_POINT_LIGHT:e} \
                         on an axis (a light that far is a directional one)"
                    )));
                }
                let toward = if normalize_any(p) == Vec3::ZERO {
                    Vec3::Z
                } else {
                    p
                };
                let mut lit = Lighting::new(toward, material)?;
                lit.point = Some(p);
                lit
            }
        };
        lit.viewer = viewer;
        Ok(lit)
    }

    /// This lighting for frames of `width × height` pixels through `camera`:
    /// the local viewer's eye is the camera's, and a pixel's world position
    /// is its screen position unprojected through the camera (see
    /// [`Lighting::position`]). The matrix is inverted in `f64`.
    pub fn seen_by(mut self, camera: &Camera, width: u32, height: u32) -> Lighting {
        let (w, h) = (width.max(1) as f64, height.max(1) as f64);
        let vp = camera.view_projection(w as f32 / h as f32).as_dmat4();
        // Screen (x right, y down, depth in [0, 1]) to NDC, the inverse of
        // the pipeline's viewport mapping.
        let to_ndc = DMat4::from_cols(
            DVec4::new(2.0 / w, 0.0, 0.0, 0.0),
            DVec4::new(0.0, -2.0 / h, 0.0, 0.0),
            DVec4::new(0.0, 0.0, 2.0, 0.0),
            DVec4::new(-1.0, 1.0, -1.0, 1.0),
        );
        let m = vp.inverse() * to_ndc;
        if m.is_finite() {
            self.unproject = m.as_mat4();
        }
        self.eye = camera.eye;
        self
    }

    /// Whether `L` or `V` (hence `H`) changes from pixel to pixel: a point
    /// light or a local viewer.
    #[inline]
    pub fn is_local(&self) -> bool {
        self.point.is_some() || self.viewer == Viewer::Local
    }

    /// The light as given to [`Lighting::with_sources`] (a directional one normalised).
    pub fn light(&self) -> Light {
        match self.point {
            Some(p) => Light::Point(p),
            None => Light::Directional(self.l),
        }
    }

    /// The viewer.
    #[inline]
    pub fn viewer(&self) -> Viewer {
        self.viewer
    }

    /// The point light's position, if the light is a point.
    #[inline]
    pub fn point(&self) -> Option<Vec3> {
        self.point
    }

    /// The local viewer's eye (the camera's, once [`Lighting::seen_by`]).
    #[inline]
    pub fn eye(&self) -> Vec3 {
        self.eye
    }

    /// The matrix from screen `(x, y, depth, 1)` to the homogeneous world
    /// position (identity until [`Lighting::seen_by`]).
    #[inline]
    pub fn unproject(&self) -> Mat4 {
        self.unproject
    }

    /// The world position at screen point `s = (x, y, depth)`:
    /// `q = unproject·(s, 1)`, `p = q.xyz·(1 / q.w)` (a perspective camera's
    /// homogeneous position is affine in screen `x`, `y` and depth, so this is
    /// the exact point of the triangle's plane up to rounding). A pixel's
    /// screen point is `segshade_raster::Span::screen_at` (its centre and
    /// depth). Not finite where `q.w = 0` (no pixel of a drawn triangle);
    /// the shading rules map such positions to the zero direction.
    #[inline]
    pub fn position(&self, s: Vec3) -> Vec3 {
        let q = self.unproject * s.extend(1.0);
        q.truncate() * (1.0 / q.w)
    }

    /// [`Lighting::position`] in `f64` (the ground truth's), with the same matrix.
    #[inline]
    pub fn position_f64(&self, s: DVec3) -> DVec3 {
        let q = self.unproject.as_dmat4() * s.extend(1.0);
        q.truncate() / q.w
    }

    /// The unit `L` and `H` at world position `p`: the constant ones unless
    /// the light is a point (`L = normalize(P − p)`) or the viewer local
    /// (`V = normalize(eye − p)`); `H = normalize(L + V)` then. Each
    /// normalisation is [`normalize_or_zero`] (`1 / sqrt`), so a light at
    /// the point itself, or a position that is not finite, gives a zero
    /// direction and no NaN.
    #[inline]
    pub fn directions(&self, p: Vec3) -> (Vec3, Vec3) {
        if !self.is_local() {
            return (self.l, self.h);
        }
        let l = match self.point {
            Some(lp) => normalize_or_zero(lp - p),
            None => self.l,
        };
        let v = match self.viewer {
            Viewer::Local => normalize_or_zero(self.eye - p),
            Viewer::Infinite => Vec3::Z,
        };
        (l, normalize_or_zero(l + v))
    }

    /// [`Lighting::directions`] in `f64`, for the ground truth.
    pub fn directions_f64(&self, p: DVec3) -> (DVec3, DVec3) {
        let l = match self.point {
            Some(lp) => normalize_or_zero_f64(lp.as_dvec3() - p),
            None => self.l.as_dvec3().normalize(),
        };
        (l, normalize_or_zero_f64(l + self.view_f64(p)))
    }

    /// The unit `V` at world position `p` in `f64`: toward the eye for a
    /// local viewer, `+z` for one at infinity (what
    /// [`Lighting::directions_f64`] builds `H` from).
    pub fn view_f64(&self, p: DVec3) -> DVec3 {
        match self.viewer {
            Viewer::Local => normalize_or_zero_f64(self.eye.as_dvec3() - p),
            Viewer::Infinite => DVec3::Z,
        }
    }

    /// [`Lighting::new`] on inputs already checked.
    fn build(light_dir: Vec3, material: Material) -> Lighting {
        let l = rescale_normal(light_dir).normalize();
        let h = (l + Vec3::Z).normalize();
        let s = material.shininess;
        let int_shininess = (s.fract() == 0.0 && (1.0..=65536.0).contains(&s)).then_some(s as u32);
        let spec_cutoff = if s > 0.0 {
            (1e-7f64).powf(1.0 / s as f64) as f32
        } else {
            0.0
        };
        Lighting::unchecked(l, h, material, int_shininess, spec_cutoff)
    }

    /// Unit direction toward the light, `L`.
    #[inline]
    pub fn l(&self) -> Vec3 {
        self.l
    }

    /// Unit halfway vector `H = normalize(L + V)`, `V = +z`.
    #[inline]
    pub fn h(&self) -> Vec3 {
        self.h
    }

    /// The material.
    #[inline]
    pub fn material(&self) -> &Material {
        &self.material
    }

    /// `ka·C`: the colour of a pixel whose normal faces away from everything.
    #[inline]
    pub fn ambient(&self) -> Vec3 {
        self.ambient
    }

    /// `kd·C`.
    #[inline]
    pub fn diffuse(&self) -> Vec3 {
        self.diffuse
    }

    /// The integer exponent when the shininess is a whole number in
    /// `1..=65536`, so that shaders can use exponentiation by squaring;
    /// `None` means `powf`.
    #[inline]
    pub fn int_shininess(&self) -> Option<u32> {
        self.int_shininess
    }

    /// Bases of `(N·H)` below this give `(N·H)^n_s < 1e-7`, far below half an
    /// 8-bit level: the `f32` shaders set such terms to 0, which keeps the
    /// squarings out of the (slow) denormal range. [`Lighting::shade_f64`] does not.
    #[inline]
    pub fn spec_cutoff(&self) -> f32 {
        self.spec_cutoff
    }

    /// The constant colour of the `flat` floor in every backend: ambient plus
    /// full diffuse, no specular, clamped to `[0, 1]`.
    pub fn flat_color(&self) -> Vec3 {
        (self.ambient + self.diffuse).min(Vec3::ONE)
    }

    /// `max(0, b)^n_s` in `f32`: exponentiation by squaring for integer shininess,
    /// `powf` otherwise; bases below [`Lighting::spec_cutoff`] give 0.
    #[inline]
    pub fn specular_power(&self, b: f32) -> f32 {
        // `b <= cutoff` written so that NaN also gives 0.
        if b.partial_cmp(&self.spec_cutoff) != Some(std::cmp::Ordering::Greater) {
            return 0.0;
        }
        match self.int_shininess {
            Some(e) => powi_by_squaring(b, e),
            None => b.powf(self.material.shininess),
        }
    }

    /// Classic `f32` lighting of a *unit* normal `n` (or the zero vector):
    /// the RGB intensity clamped to `[0, 1]`.
    #[inline]
    pub fn shade(&self, n: Vec3) -> Vec3 {
        self.shade_with(n, self.l, self.h)
    }

    /// [`Lighting::shade`] of a unit (or zero) normal `n` at screen point
    /// `s = (x, y, depth)`: with [`Lighting::directions`] at its world
    /// position [`Lighting::position`] when the lighting
    /// [is local](Lighting::is_local), exactly [`Lighting::shade`] otherwise.
    #[inline]
    pub fn shade_at(&self, n: Vec3, s: Vec3) -> Vec3 {
        if !self.is_local() {
            return self.shade(n);
        }
        let (l, h) = self.directions(self.position(s));
        self.shade_with(n, l, h)
    }

    /// The lighting formula for unit (or zero) `n`, `l` and `h`.
    #[inline]
    fn shade_with(&self, n: Vec3, l: Vec3, h: Vec3) -> Vec3 {
        let diff = n.dot(l).max(0.0);
        let spec = self.material.ks * self.specular_power(n.dot(h));
        (self.ambient + self.diffuse * diff + Vec3::splat(spec)).clamp(Vec3::ZERO, Vec3::ONE)
    }

    /// Gouraud's lighting of a vertex normal of any length: rescaled and
    /// normalised ([`normalize_any`]), then [`Lighting::shade`]. What the
    /// Gouraud shaders of every backend give the pipeline for each vertex.
    pub fn shade_vertex(&self, n: Vec3) -> Vec3 {
        self.shade(normalize_any(n))
    }

    /// [`Lighting::shade_vertex`] at screen point `s` (the vertex's `x`,
    /// `y` and depth), through [`Lighting::shade_at`].
    pub fn shade_vertex_at(&self, n: Vec3, s: Vec3) -> Vec3 {
        self.shade_at(normalize_any(n), s)
    }

    /// Ground-truth `f64` lighting of an arbitrary normal: normalised here in
    /// `f64` ([`normalize_or_zero_f64`]), `powf` for the specular term, clamped
    /// to `[0, 1]`.
    pub fn shade_f64(&self, n: DVec3) -> DVec3 {
        let l = self.l.as_dvec3().normalize();
        let h = (l + DVec3::Z).normalize();
        self.shade_f64_with(n, l, h)
    }

    /// [`Lighting::shade_f64`] at screen point `s = (x, y, depth)`: with
    /// [`Lighting::directions_f64`] at [`Lighting::position_f64`] when the
    /// lighting is local, exactly [`Lighting::shade_f64`] otherwise.
    pub fn shade_f64_at(&self, n: DVec3, s: DVec3) -> DVec3 {
        if !self.is_local() {
            return self.shade_f64(n);
        }
        let (l, h) = self.directions_f64(self.position_f64(s));
        self.shade_f64_with(n, l, h)
    }

    fn shade_f64_with(&self, n: DVec3, l: DVec3, h: DVec3) -> DVec3 {
        let n = normalize_or_zero_f64(n);
        let m = &self.material;
        let c = m.color.as_dvec3();
        let diff = n.dot(l).max(0.0);
        let nh = n.dot(h).max(0.0);
        let spec = m.ks as f64 * nh.powf(m.shininess as f64);
        (c * m.ka as f64 + c * (m.kd as f64 * diff) + DVec3::splat(spec))
            .clamp(DVec3::ZERO, DVec3::ONE)
    }
}

/// `b^e` by repeated squaring (`e ≥ 1`).
#[inline]
pub fn powi_by_squaring(b: f32, mut e: u32) -> f32 {
    let mut base = b;
    let mut acc = 1.0f32;
    while e > 0 {
        if e & 1 == 1 {
            acc *= base;
        }
        e >>= 1;
        if e > 0 {
            base *= base;
        }
    }
    acc
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn powi_matches_powf() {
        for e in 1..=1024u32 {
            for &b in &[0.3f32, 0.9, 0.99, 0.999, 1.0] {
                let want = (b as f64).powi(e as i32);
                let got = powi_by_squaring(b, e) as f64;
                // Squaring doubles a relative error, so the k-th square of b
                // carries (2^k − 1)·u (u = 2^-24) and the product about
                // (e + log2 e)·u: powers amplify rounding by their exponent.
                let tol = want * (e as f64 + 12.0) * (f32::EPSILON as f64 / 2.0) * 1.01 + 1e-30;
                assert!((got - want).abs() <= tol, "{b}^{e}: {got} vs {want}");
            }
        }
    }

    #[test]
    fn f32_and_f64_lighting_agree_on_unit_normals() {
        let lit = Lighting::default();
        for i in 0..1000 {
            let t = i as f32 * 0.01;
            let n = Vec3::new(t.sin() * 0.8, t.cos() * 0.5, 0.6).normalize();
            let a = lit.shade(n).as_dvec3();
            let b = lit.shade_f64(n.as_dvec3());
            assert!((a - b).abs().max_element() < 2e-5, "{n}: {a} vs {b}");
        }
    }

    #[test]
    fn zero_and_nan_normals_give_ambient() {
        let lit = Lighting::default();
        assert_eq!(lit.shade(normalize_or_zero(Vec3::ZERO)), lit.ambient);
        assert_eq!(lit.shade(normalize_or_zero(Vec3::NAN)), lit.ambient);
        let e = lit.shade_f64(DVec3::NAN);
        assert!((e - lit.ambient.as_dvec3()).abs().max_element() < 1e-7);
    }

    #[test]
    fn bad_lighting_inputs_are_refused() {
        for s in [f32::NAN, 0.0, -3.0, f32::INFINITY, 65537.0] {
            let e = Lighting::new(Vec3::ONE, Material::with_shininess(s)).unwrap_err();
            assert!(e.to_string().contains("shininess"), "{e}");
        }
        for d in [Vec3::ZERO, Vec3::NAN, Vec3::new(f32::INFINITY, 0.0, 1.0)] {
            let e = Lighting::new(d, Material::default()).unwrap_err();
            assert!(e.to_string().contains("light direction"), "{e}");
        }
        let m = Material {
            ks: f32::NAN,
            ..Material::default()
        };
        assert!(Lighting::new(Vec3::ONE, m).is_err());
        assert!(Material::new(0.1, 0.7, f32::NAN, 32.0, Vec3::ONE).is_err());
        assert!(Material::new(0.1, 0.7, 0.5, f32::NAN, Vec3::ONE).is_err());
        assert_eq!(
            Material::new(0.1, 0.7, 0.5, 32.0, Vec3::new(0.8, 0.3, 0.2)),
            Ok(Material::default())
        );
        let m = Material {
            color: Vec3::new(0.5, 2.0, 0.0),
            ..Material::default()
        };
        assert!(Lighting::new(Vec3::ONE, m).is_err());
        assert!(
            Lighting::new(
                Vec3::new(1e-30, 0.0, 0.0),
                Material::with_shininess(65536.0)
            )
            .is_ok()
        );
    }

    #[test]
    fn rescaling_is_exact_and_leaves_ordinary_normals_alone() {
        let n = Vec3::new(0.3, -0.5, 0.8);
        assert_eq!(
            rescale_normal(n).to_array().map(f32::to_bits),
            n.to_array().map(f32::to_bits)
        );
        assert_eq!(
            rescale_normal(Vec3::new(3e5, 0.0, 0.0)),
            Vec3::new(3e5, 0.0, 0.0)
        );
        for k in [-140, -126, -60, -21, 21, 60, 127] {
            let m = 0.75 * 2f32.powi(k / 2) * 2f32.powi(k - k / 2);
            let e = normal_rescale_exponent(m);
            assert_eq!(e, -k, "0.75·2^{k}");
            assert_eq!(
                rescale_normal(Vec3::new(0.0, -m, 0.0)),
                Vec3::new(0.0, -0.75, 0.0)
            );
        }
        for m in [
            f32::MAX,
            f32::MIN_POSITIVE,
            1e-45,
            1.0 / (1 << 21) as f32,
            2.0e6,
        ] {
            let r = rescale_normal(Vec3::new(m, 0.0, 0.0)).x;
            assert!((0.5..1.0).contains(&r), "{m} rescaled to {r}");
        }
        assert_eq!(normal_rescale_exponent(0.0), 0);
        assert_eq!(normal_rescale_exponent(f32::NAN), 0);
        assert_eq!(normal_rescale_exponent(f32::INFINITY), 0);
        let u = n.normalize();
        // n·1e-40 is subnormal: its components keep only ~17 bits.
        for (s, tol) in [(1e30f32, 1e-6), (1e-30, 1e-6), (3e38, 1e-6), (1e-40, 2e-5)] {
            let a = normalize_any(n * s);
            assert!((a - u).abs().max_element() < tol, "{s}: {a} vs {u}");
        }
    }

    #[test]
    fn non_integer_shininess_uses_powf() {
        let lit = Lighting::new(Vec3::ONE, Material::with_shininess(7.5)).unwrap();
        assert_eq!(lit.int_shininess, None);
        assert!((lit.specular_power(0.9) - 0.9f32.powf(7.5)).abs() < 1e-6);
    }
}
