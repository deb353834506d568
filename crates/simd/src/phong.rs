//! `phong`: classic per-pixel Phong, 8 pixels per vector. Each pixel's normal
//! `n + dn·i` (`Span::normal_at`, unfused, in lanes) is normalised with the chosen
//! reciprocal square root ([`Rsqrt`]) and lit.

use segshade_raster::{Span, SpanShader, SpanTarget};
use segshade_scene::Lighting;

use crate::Rsqrt;
use crate::lanes::{Estimate, F8, Newton, RsqrtMode, Sqrt, pixel_index};
use crate::light::Light;
use crate::pixels::{Chunks, Color, Kernel, Sink, for_chunks, with_sink};
use crate::pixels::{depth, normals};

/// Per-pixel Phong in `f32` lanes.
#[derive(Clone, Copy, Debug)]
pub struct Phong {
    lighting: Lighting,
    rsqrt: Rsqrt,
    /// The lanes' view of `lighting`, derived from it.
    light: Light,
}

impl Phong {
    /// Classic Phong for `lighting`, with the default [`Rsqrt::Newton`].
    pub fn new(lighting: Lighting) -> Phong {
        Phong::with_rsqrt(lighting, Rsqrt::default())
    }

    /// Classic Phong for `lighting` with the given reciprocal square root.
    pub fn with_rsqrt(lighting: Lighting, rsqrt: Rsqrt) -> Phong {
        Phong {
            lighting,
            rsqrt,
            light: Light::new(&lighting),
        }
    }

    /// Light and material.
    pub fn lighting(&self) -> &Lighting {
        &self.lighting
    }

    /// How normals are normalised.
    pub fn rsqrt(&self) -> Rsqrt {
        self.rsqrt
    }
}

struct Run<'a, R>(&'a Light, &'a Span, std::marker::PhantomData<R>);

impl<R: RsqrtMode> Chunks for Run<'_, R> {
    #[inline(always)]
    fn chunk(&mut self, i0: usize) -> (F8, Color) {
        let (light, span) = (self.0, self.1);
        let [nx, ny, nz] = normals(span, pixel_index(i0));
        let levels = light.levels::<F8, R>(nx, ny, nz);
        (depth(span, i0), Color::Levels(levels))
    }
}

impl<R: RsqrtMode> Kernel for Run<'_, R> {
    #[inline(always)]
    fn run<S: Sink>(&self, px: &mut S) {
        for_chunks(
            px,
            self.1.len(),
            &mut Run::<R>(self.0, self.1, std::marker::PhantomData),
        );
    }
}

impl SpanShader for Phong {
    type Scratch = ();
    // Inlined into the loop over a triangle's spans (as `Flat`'s).
    #[inline(always)]
    fn shade_span(&self, span: &Span, target: SpanTarget<'_>, _: &mut ()) {
        use std::marker::PhantomData as P;
        match self.rsqrt {
            Rsqrt::Estimate => with_sink(target, &Run::<Estimate>(&self.light, span, P)),
            Rsqrt::Newton => with_sink(target, &Run::<Newton>(&self.light, span, P)),
            Rsqrt::Sqrt => with_sink(target, &Run::<Sqrt>(&self.light, span, P)),
            #[cfg(all(
                target_arch = "x86_64",
                target_feature = "avx512f",
                target_feature = "avx512vl"
            ))]
            Rsqrt::Rsqrt14 => {
                with_sink(target, &Run::<crate::lanes::Rsqrt14>(&self.light, span, P))
            }
        }
    }
}
