//! What every benchmark checks before it is timed, so that a fast wrong
//! answer cannot pass as a result (STYLE.md, after memchr's benches).

use std::collections::HashMap;

use segshade::metrics::compare;
use segshade::{Backend, Frame, Method, Scene, SimdOptions};

/// Renders the ground truth of a scene once and checks frames against it.
pub struct Verifier<'a> {
    scene: &'a Scene,
    exact: Frame,
    scalar: HashMap<Method, Frame>,
}

impl<'a> Verifier<'a> {
    /// The verifier of `scene` (renders `exact`).
    pub fn new(scene: &'a Scene) -> Verifier<'a> {
        let capture = segshade::RenderOptions {
            threads: 1,
            intensity: true,
        };
        let exact =
            segshade::render(scene, Method::Exact, Backend::Scalar, &capture).expect("valid scene");
        Verifier {
            scene,
            exact,
            scalar: HashMap::new(),
        }
    }

    /// The ground truth (with its float intensities).
    pub fn exact(&self) -> &Frame {
        &self.exact
    }

    /// Renders `method` on `backend` and checks it (`null` must leave the
    /// frame empty): the coverage is exact's,
    /// classic Phong is within 1 level of exact, scalar Phong and hybrid
    /// frames are within their derived bounds of exact pixel by pixel
    /// ([`segshade::metrics::check_bounds`]), and a SIMD frame is within
    /// 2 levels of its scalar twin's error against exact (docs/design.md §8: one
    /// Newton step leaves the rsqrt's error far below a level at the default
    /// shininess; the slack covers the rounding of a different evaluation
    /// order). Returns the frame's checksum.
    pub fn check(
        &mut self,
        method: Method,
        backend: Backend,
        simd: &SimdOptions,
    ) -> Result<u64, String> {
        let opts = segshade::RenderOptions {
            threads: 1,
            intensity: backend == Backend::Scalar,
        };
        let f = segshade::render(self.scene, method, backend.with_simd(*simd), &opts)
            .map_err(|e| e.to_string())?;
        let name = format!("{method} on {backend}");
        if method == Method::Null {
            return if f.depth.iter().all(|d| *d == f32::INFINITY) {
                Ok(f.checksum())
            } else {
                Err(format!("{name}: the null shader drew pixels"))
            };
        }
        let e = compare(&f, &self.exact).map_err(|e| e.to_string())?;
        if e.coverage_mismatch != 0 {
            return Err(format!(
                "{name}: coverage differs from exact in {} pixels",
                e.coverage_mismatch
            ));
        }
        if method == Method::Phong && backend == Backend::Scalar && e.max_err > 1 {
            return Err(format!("{name}: {} levels from exact", e.max_err));
        }
        if backend == Backend::Scalar && matches!(method, Method::Phong | Method::Hybrid(_)) {
            let b = segshade::metrics::check_bounds(self.scene, method, &f, &self.exact)?;
            let covered = self
                .exact
                .depth
                .iter()
                .filter(|d| **d != f32::INFINITY)
                .count() as u64;
            if b.pixels < covered {
                return Err(format!(
                    "{name}: the bound check reached {} of {covered} covered pixels",
                    b.pixels
                ));
            }
            if b.violations > 0 {
                return Err(format!(
                    "{name}: {} of {} pixels beyond their derived bound (worst by {:.4} levels)",
                    b.violations, b.pixels, b.worst_excess
                ));
            }
        }
        if backend != Backend::Scalar && *simd == SimdOptions::default() {
            let scene = self.scene;
            let twin = self.scalar.entry(method).or_insert_with(|| {
                segshade::render(
                    scene,
                    method,
                    Backend::Scalar,
                    &segshade::RenderOptions::default(),
                )
                .expect("valid")
            });
            let t = compare(twin, &self.exact).map_err(|e| e.to_string())?;
            if e.max_err > t.max_err + 2 {
                return Err(format!(
                    "{name}: {} levels from exact, its scalar twin {}",
                    e.max_err, t.max_err
                ));
            }
        }
        Ok(f.checksum())
    }
}
