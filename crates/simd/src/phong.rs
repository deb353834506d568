//! `phong`: classic per-pixel Phong, 8 pixels per vector. Each pixel's normal
//! `n + dn·i` (`Span::normal_at`, unfused, in lanes) is normalised with the chosen
//! reciprocal square root ([`Rsqrt`]) and lit — at its world position when
//! the lighting is local (`Light::levels_at`).

use segshade_raster::{Span, SpanShader, SpanTarget};
use segshade_scene::Lighting;

use crate::Rsqrt;
use crate::lanes::{Estimate, F8, Newton, RsqrtMode, Sqrt, pixel_index};
use crate::light::Light;
use crate::pixels::{Chunks, Color, Kernel, Sink, for_chunks, with_sink};
use crate::pixels::{depth, normals, screens};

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

/// One span's pixels; `LOCAL`: lit at their world positions ([`Light::levels_at`]).
struct Run<'a, R, const LOCAL: bool>(&'a Light, &'a Span, std::marker::PhantomData<R>);

impl<R: RsqrtMode, const LOCAL: bool> Chunks for Run<'_, R, LOCAL> {
    #[inline(always)]
    fn chunk(&mut self, i0: usize) -> (F8, Color) {
        let (light, span) = (self.0, self.1);
        let p = pixel_index(i0);
        let n = normals(span, p);
        let levels = if LOCAL {
            light.levels_at::<F8, R>(n, screens(span, p))
        } else {
            light.levels::<F8, R>(n[0], n[1], n[2])
        };
        (depth(span, i0), Color::Levels(levels))
    }
}

impl<R: RsqrtMode, const LOCAL: bool> Kernel for Run<'_, R, LOCAL> {
    #[inline(always)]
    fn run<S: Sink>(&self, px: &mut S) {
        for_chunks(
            px,
            self.1.len(),
            &mut Run::<R, LOCAL>(self.0, self.1, std::marker::PhantomData),
        );
    }
}

impl Phong {
    #[inline(always)]
    fn shade<R: RsqrtMode>(&self, span: &Span, target: SpanTarget<'_>) {
        use std::marker::PhantomData as P;
        if self.light.is_local() {
            with_sink(target, &Run::<R, true>(&self.light, span, P));
        } else {
            with_sink(target, &Run::<R, false>(&self.light, span, P));
        }
    }
}

impl SpanShader for Phong {
    type Scratch = ();
    // Inlined into the loop over a triangle's spans (as `Flat`'s).
    #[inline(always)]
    fn shade_span(&self, span: &Span, target: SpanTarget<'_>, _: &mut ()) {
        match self.rsqrt {
            Rsqrt::Estimate => self.shade::<Estimate>(span, target),
            Rsqrt::Newton => self.shade::<Newton>(span, target),
            Rsqrt::Sqrt => self.shade::<Sqrt>(span, target),
            #[cfg(all(
                target_arch = "x86_64",
                target_feature = "avx512f",
                target_feature = "avx512vl"
            ))]
            Rsqrt::Rsqrt14 => self.shade::<crate::lanes::Rsqrt14>(span, target),
        }
    }
}
