//! The lighting model (docs/design.md §2): one directional light, a viewer at infinity
//! along +z, so the halfway vector `H = normalize(L + V)` is constant.
//!
//! `I = ka·C + kd·C·max(0, N·L) + ks·max(0, N·H)^n_s`, clamped to `[0, 1]` per
//! channel, with base colour `C` for ambient and diffuse and a white specular.
//!
//! Two evaluations live here, because every backend must agree on them:
//! [`Lighting::shade`] in `f32` (the "classic Phong" of the paper, also used at
//! the vertices by Gouraud) and [`Lighting::shade_f64`] (the ground truth of
//! every error figure).

use glam::{DVec3, Vec3};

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
        let diff = n.dot(self.l).max(0.0);
        let spec = self.material.ks * self.specular_power(n.dot(self.h));
        (self.ambient + self.diffuse * diff + Vec3::splat(spec)).clamp(Vec3::ZERO, Vec3::ONE)
    }

    /// Gouraud's lighting of a vertex normal of any length: rescaled and
    /// normalised ([`normalize_any`]), then [`Lighting::shade`]. What the
    /// Gouraud shaders of every backend give the pipeline for each vertex.
    pub fn shade_vertex(&self, n: Vec3) -> Vec3 {
        self.shade(normalize_any(n))
    }

    /// Ground-truth `f64` lighting of an arbitrary normal: normalised here in
    /// `f64` ([`normalize_or_zero_f64`]), `powf` for the specular term, clamped
    /// to `[0, 1]`.
    pub fn shade_f64(&self, n: DVec3) -> DVec3 {
        let n = normalize_or_zero_f64(n);
        let m = &self.material;
        let l = self.l.as_dvec3().normalize();
        let h = (l + DVec3::Z).normalize();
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
