//! The lighting model on lanes: [`segshade_scene::Lighting::shade`] for `N`
//! normals at once, SoA (lane `j` = normal `j`), in 8-bit levels.
//!
//! Per lane: `len² = N·N`; the normalisation is folded into the two dot
//! products (`N̂·L = (N·L)·rsqrt(len²)`, two multiplications instead of three);
//! lanes failing the `MIN_NORMAL_LEN2` rule are zeroed with a mask, so they
//! light as the zero vector (ambient only) exactly like the scalar
//! `normalize_or_zero`. The specular base is zeroed below `spec_cutoff` before
//! the power, as in the scalar `specular_power`, which keeps the squarings out
//! of denormals. The result is `255·clamp(ka·C + kd·C·max(0, N̂·L) + ks·(N̂·H)^n)`,
//! with the constants pre-multiplied by 255.

use segshade_scene::{Lighting, Viewer};

use crate::lanes::{Lanes, RsqrtMode, clamp0, inv_length, pow_real, powi};

/// [`Lighting`] with every constant a shader needs, in levels (× 255).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Light {
    l: [f32; 3],
    h: [f32; 3],
    ambient: [f32; 3],
    diffuse: [f32; 3],
    specular: f32,
    /// The shininess `s` (for the slope of the specular term).
    shininess: f32,
    cutoff: f32,
    power: Power,
    /// A point light or a local viewer: `L`, `V` and `H` per lane.
    local: Option<Local>,
}

/// What a local lighting needs per lane.
#[derive(Clone, Copy, Debug)]
struct Local {
    /// The point light's position (`None`: `L` is constant).
    point: Option<[f32; 3]>,
    /// The local viewer's eye (`None`: `V = +z`).
    eye: Option<[f32; 3]>,
    /// Screen `(x, y, depth, 1)` to homogeneous world position, by columns.
    unproject: [[f32; 4]; 4],
}

/// How the specular power is taken.
#[derive(Clone, Copy, Debug)]
enum Power {
    /// An integer exponent: repeated squaring.
    Int(u32),
    /// A real exponent `s ≥ 1`: [`pow_real`] (`2^(s·log2 b)`).
    Real(f32),
    /// A real exponent below 1 (or NaN, from unchecked lightings), whose
    /// bases may be subnormal: `wide`'s full-range `powf_simd`.
    Wide(f32),
}

impl Light {
    /// The lanes' view of `lighting`.
    pub(crate) fn new(lighting: &Lighting) -> Light {
        let m = lighting.material();
        Light {
            l: lighting.l().to_array(),
            h: lighting.h().to_array(),
            ambient: (lighting.ambient() * 255.0).to_array(),
            diffuse: (lighting.diffuse() * 255.0).to_array(),
            specular: m.ks * 255.0,
            shininess: m.shininess,
            cutoff: lighting.spec_cutoff(),
            power: match lighting.int_shininess() {
                Some(e) => Power::Int(e),
                None if m.shininess >= 1.0 && m.shininess.is_finite() => Power::Real(m.shininess),
                None => Power::Wide(m.shininess),
            },
            local: lighting.is_local().then(|| Local {
                point: lighting.point().map(|p| p.to_array()),
                eye: (lighting.viewer() == Viewer::Local).then(|| lighting.eye().to_array()),
                unproject: lighting.unproject().to_cols_array_2d(),
            }),
        }
    }

    /// [`Light::new`] with `lighting`'s constant `L` and `H` even where
    /// the lighting is local: for the methods whose derivation assumes
    /// them (adaptive, hermite, taylor; the facade refuses them a
    /// local lighting, docs/method.md §5).
    pub(crate) fn directional(lighting: &Lighting) -> Light {
        Light {
            local: None,
            ..Light::new(lighting)
        }
    }

    /// Whether `L` or `H` is per pixel ([`Lighting::is_local`]): the
    /// shaders then light with [`Light::levels_at`].
    #[inline(always)]
    pub(crate) fn is_local(&self) -> bool {
        self.local.is_some()
    }

    /// The RGB levels of the (unnormalised) normals `n` at the screen
    /// points `sp = (x, y, depth)`: [`Lighting::shade_at`] on lanes. With a
    /// directional light and an infinite viewer, exactly [`Light::levels`].
    /// Otherwise each lane's world position is `q.xyz·(1/q.w)`,
    /// `q = unproject·(sp, 1)` (FMAs), and `L = P − p`, `V = eye − p` and
    /// `H = L̂ + V̂` are normalised with the rsqrt of `R` under the
    /// `MIN_NORMAL_LEN2` rule (a lane failing it gets the zero direction, as
    /// the scalar `normalize_or_zero` gives it).
    #[inline(always)]
    pub(crate) fn levels_at<V: Lanes, R: RsqrtMode>(&self, n: [V; 3], sp: [V; 3]) -> [V; 3] {
        let Some(local) = &self.local else {
            return self.levels::<V, R>(n[0], n[1], n[2]);
        };
        let s = V::splat;
        let m = &local.unproject;
        let [sx, sy, sz] = sp;
        let q = |r: usize| {
            sx.fma(
                s(m[0][r]),
                sy.fma(s(m[1][r]), sz.fma(s(m[2][r]), s(m[3][r]))),
            )
        };
        let inv_w = s(1.0) / q(3);
        let p = [q(0) * inv_w, q(1) * inv_w, q(2) * inv_w];
        let unit = |v: [V; 3]| -> [V; 3] {
            let len2 = v[0].fma(v[0], v[1].fma(v[1], v[2] * v[2]));
            let (r, valid) = inv_length::<V, R>(len2);
            v.map(|c| valid & (c * r))
        };
        let l = match local.point {
            Some(lp) => unit(std::array::from_fn(|c| s(lp[c]) - p[c])),
            None => self.l.map(s),
        };
        let v = match local.eye {
            Some(e) => unit(std::array::from_fn(|c| s(e[c]) - p[c])),
            None => [s(0.0), s(0.0), s(1.0)],
        };
        let h = unit(std::array::from_fn(|c| l[c] + v[c]));
        let [nx, ny, nz] = n;
        let len2 = nx.fma(nx, ny.fma(ny, nz * nz));
        let (r, valid) = inv_length::<V, R>(len2);
        let dot = |u: [V; 3]| nx.fma(u[0], ny.fma(u[1], nz * u[2]));
        let nl = valid & (dot(l) * r);
        let nh = valid & (dot(h) * r);
        self.levels_of_dots(nl, nh)
    }

    /// The RGB levels of the (unnormalised) normals `(nx, ny, nz)`, each in
    /// `[0, 255]`, finite for every input.
    #[inline(always)]
    pub(crate) fn levels<V: Lanes, R: RsqrtMode>(&self, nx: V, ny: V, nz: V) -> [V; 3] {
        let s = V::splat;
        let len2 = nx.fma(nx, ny.fma(ny, nz * nz));
        let (r, valid) = inv_length::<V, R>(len2);
        let dot = |v: [f32; 3]| nx.fma(s(v[0]), ny.fma(s(v[1]), nz * s(v[2])));
        // Masking after the product also clears NaN (from NaN normals or
        // inf·0) and the inf of rsqrt(0).
        let nl = valid & (dot(self.l) * r);
        let nh = valid & (dot(self.h) * r);
        self.levels_of_dots(nl, nh)
    }

    /// The RGB levels of the normalised dot products `N̂·L` (`nl`) and
    /// `N̂·H` (`nh`): `max(0, ·)` on the diffuse one (NaN → 0), the cutoff
    /// and the power on the specular one, each channel clamped to
    /// `[0, 255]`. [`Light::levels`] ends in it; `taylor` calls it on its
    /// expanded dot products.
    #[inline(always)]
    pub(crate) fn levels_of_dots<V: Lanes>(&self, nl: V, nh: V) -> [V; 3] {
        let s = V::splat;
        let diff = nl.max_or(s(0.0));
        let spec = self.power(nh) * s(self.specular);
        std::array::from_fn(|c| {
            clamp0(
                diff.fma(s(self.diffuse[c]), s(self.ambient[c])) + spec,
                255.0,
            )
        })
    }

    /// `(N̂·H)^s` for the lanes above the cutoff, 0 for the others (NaN
    /// included). A real exponent's power, some thirty operations, is
    /// skipped where no lane is above the cutoff (most of a frame outside
    /// its highlights), giving the same 0s; squaring is cheaper than the
    /// branch.
    #[inline(always)]
    fn power<V: Lanes>(&self, nh: V) -> V {
        let s = V::splat;
        let above = nh.gt(s(self.cutoff));
        let base = above & nh;
        match self.power {
            Power::Int(e) => powi(base, e),
            _ if !above.any() => s(0.0),
            // Masked again: lanes at or below the cutoff hold garbage (or
            // `powf_simd(0, 0) = 1`) and must give 0 for every exponent.
            Power::Real(e) => above & pow_real(base, e),
            Power::Wide(e) => above & base.powf(s(e)),
        }
    }

    /// The RGB levels of the (unnormalised) normals `n`, as
    /// [`Light::levels`] gives them, and their slopes along a span whose
    /// normals change by `dn` per pixel, in levels per pixel: the scalar
    /// `segshade_reference::hermite::light_with_slope` on lanes. With
    /// `r = 1/|N|`, `d(N̂·V)/dx = (dn·V − (N̂·V)(N̂·dn))·r` (one FNMA), the
    /// diffuse slope where `N̂·L > 0`, the specular one `ks·s·p/(N̂·H)·d(N̂·H)/dx`
    /// where the power `p` is not 0, and 0 for a channel the clamp holds at
    /// 255 or a slope that is not finite.
    #[inline(always)]
    pub(crate) fn levels_and_slopes<V: Lanes, R: RsqrtMode>(
        &self,
        n: [V; 3],
        dn: [V; 3],
    ) -> ([V; 3], [V; 3]) {
        let s = V::splat;
        let [nx, ny, nz] = n;
        let len2 = nx.fma(nx, ny.fma(ny, nz * nz));
        let (r, valid) = inv_length::<V, R>(len2);
        let dot = |v: [f32; 3]| nx.fma(s(v[0]), ny.fma(s(v[1]), nz * s(v[2])));
        let ddot = |v: [f32; 3]| dn[0].fma(s(v[0]), dn[1].fma(s(v[1]), dn[2] * s(v[2])));
        let nl = valid & (dot(self.l) * r);
        let nh = valid & (dot(self.h) * r);
        let udn = valid & (nx.fma(dn[0], ny.fma(dn[1], nz * dn[2])) * r);
        let dnl = valid & (nl.fnma(udn, ddot(self.l)) * r);
        let dnh = valid & (nh.fnma(udn, ddot(self.h)) * r);
        let diff = nl.max_or(s(0.0));
        let p = self.power(nh);
        let spec = p * s(self.specular);
        let d_diff = nl.gt(s(0.0)) & dnl;
        let d_spec = p.gt(s(0.0)) & ((p / nh) * dnh * s(self.specular * self.shininess));
        let mut levels = [s(0.0); 3];
        let mut slopes = [s(0.0); 3];
        for c in 0..3 {
            let raw = diff.fma(s(self.diffuse[c]), s(self.ambient[c])) + spec;
            levels[c] = clamp0(raw, 255.0);
            let m = d_diff.fma(s(self.diffuse[c]), d_spec);
            let free = raw.lt(s(255.0)) & m.lt(s(f32::INFINITY)) & m.gt(s(f32::NEG_INFINITY));
            slopes[c] = free & m;
        }
        (levels, slopes)
    }
}
