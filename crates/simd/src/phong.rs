//! `phong`: classic per-pixel Phong, 8 pixels per vector. Each pixel's normal
//! `n + dn·i` (`Span::normal_at`, unfused, in lanes) is normalised with the chosen
//! reciprocal square root ([`Rsqrt`]) and lit — at its world position when
//! the lighting is local (`Light::levels_at`) — in batches of 4, 8 or 16
//! lanes ([`Batch`]): `b8` lights each chunk of 8 pixels as it stores it;
//! `b4` lights a chunk in two halves, `b16` two chunks at once (two ymm
//! halves on an AVX2 build, one zmm register on an AVX-512 one, whose
//! `wide` rsqrt is exact). The chunks after the last whole batch, and the
//! tail, are lit 8 at a time. Each lane computes the same operations
//! whatever the batch, so on a build without AVX-512 every batch width
//! gives the same frame (tested).

use segshade_raster::{Span, SpanShader, SpanTarget};
use segshade_scene::Lighting;

use crate::lanes::{Estimate, F4, F8, F16, Lanes, Newton, RsqrtMode, Sqrt, pixel_index};
use crate::light::Light;
use crate::pixels::{Chunks, Color, Kernel, Sink, for_chunks, for_chunks_from, with_sink};
use crate::pixels::{depth, normals, screens};
use crate::{Batch, Rsqrt, SimdOptions};

/// Per-pixel Phong in `f32` lanes.
#[derive(Clone, Copy, Debug)]
pub struct Phong {
    lighting: Lighting,
    /// The reciprocal square root and the batch width (the strategy does
    /// not apply: every pixel is lit).
    options: SimdOptions,
    /// The lanes' view of `lighting`, derived from it.
    light: Light,
}

impl Phong {
    /// Classic Phong for `lighting`, with the default [`Rsqrt::Newton`].
    pub fn new(lighting: Lighting) -> Phong {
        Phong::with_rsqrt(lighting, Rsqrt::default())
    }

    /// Classic Phong for `lighting` with the given reciprocal square root
    /// and 8 lanes per batch.
    pub fn with_rsqrt(lighting: Lighting, rsqrt: Rsqrt) -> Phong {
        Phong::with_options(
            lighting,
            SimdOptions {
                rsqrt,
                ..SimdOptions::default()
            },
        )
    }

    /// Classic Phong for `lighting` with the variant's reciprocal square
    /// root and batch width (its strategy is not used).
    pub fn with_options(lighting: Lighting, options: SimdOptions) -> Phong {
        Phong {
            lighting,
            options,
            light: Light::new(&lighting),
        }
    }

    /// Light and material.
    pub fn lighting(&self) -> &Lighting {
        &self.lighting
    }

    /// How normals are normalised.
    pub fn rsqrt(&self) -> Rsqrt {
        self.options.rsqrt
    }

    /// Lanes per lighting batch.
    pub fn batch(&self) -> Batch {
        self.options.batch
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

/// One span's pixels lit `V::N` lanes at a time (`b4`, `b16`): whole
/// batches of `max(8, V::N)` pixels, then chunks of 8 and the tail as
/// [`Run`] lights them.
struct Batched<'a, V, R, const LOCAL: bool>(&'a Light, &'a Span, std::marker::PhantomData<(V, R)>);

impl<V: Lanes, R: RsqrtMode, const LOCAL: bool> Kernel for Batched<'_, V, R, LOCAL> {
    #[inline(always)]
    fn run<S: Sink>(&self, px: &mut S) {
        let (light, span) = (self.0, self.1);
        let n = span.len().min(px.len());
        let group = V::N.max(8);
        let mut i0 = 0;
        while i0 + group <= n {
            let mut lv = [[0f32; 16]; 3];
            for k in (0..group).step_by(V::N) {
                let p = V::splat((i0 + k) as u32 as f32) + V::iota();
                let nn = normals(span, p);
                let l = if LOCAL {
                    light.levels_at::<V, R>(nn, screens(span, p))
                } else {
                    light.levels::<V, R>(nn[0], nn[1], nn[2])
                };
                for (dst, v) in lv.iter_mut().zip(l) {
                    v.store(&mut dst[k..k + V::N]);
                }
            }
            for c in (0..group).step_by(8) {
                let levels = std::array::from_fn(|ch| F8::load(&lv[ch][c..c + 8]));
                px.put(i0 + c, depth(span, i0 + c), Color::Levels(levels));
            }
            i0 += group;
        }
        let mut rest = Run::<R, LOCAL>(light, span, std::marker::PhantomData);
        for_chunks_from(px, i0, n, &mut rest);
    }
}

impl Phong {
    /// `b4` and `b16`: out of line, so that the default `b8` loop stays
    /// inlined into the loop over a triangle's spans as it was.
    #[inline(never)]
    fn shade_batched(&self, span: &Span, target: SpanTarget<'_>) {
        crate::hybrid::dispatch!(self.shade(span, target))
    }

    #[inline(always)]
    fn shade<V: Lanes, R: RsqrtMode>(&self, span: &Span, target: SpanTarget<'_>) {
        shade_pixels::<V, R>(&self.light, span, target)
    }
}

/// Per-pixel Phong of one span into `target`, lit `V::N` lanes per batch:
/// [`Phong`]'s kernel, also taken by `adaptive` for the spans whose step is
/// one pixel (there every pixel is an endpoint, and this lights the same
/// normals with the same operations, without the endpoint bookkeeping).
#[inline(always)]
pub(crate) fn shade_pixels<V: Lanes, R: RsqrtMode>(
    light: &Light,
    span: &Span,
    target: SpanTarget<'_>,
) {
    use std::marker::PhantomData as P;
    match (V::N, light.is_local()) {
        (8, true) => with_sink(target, &Run::<R, true>(light, span, P)),
        (8, false) => with_sink(target, &Run::<R, false>(light, span, P)),
        (_, true) => with_sink(target, &Batched::<V, R, true>(light, span, P)),
        (_, false) => with_sink(target, &Batched::<V, R, false>(light, span, P)),
    }
}

impl SpanShader for Phong {
    type Scratch = ();
    // Inlined into the loop over a triangle's spans (as `Flat`'s).
    #[inline(always)]
    fn shade_span(&self, span: &Span, target: SpanTarget<'_>, _: &mut ()) {
        if self.options.batch != Batch::Eight {
            return self.shade_batched(span, target);
        }
        match self.options.rsqrt {
            Rsqrt::Estimate => self.shade::<F8, Estimate>(span, target),
            Rsqrt::Newton => self.shade::<F8, Newton>(span, target),
            Rsqrt::Sqrt => self.shade::<F8, Sqrt>(span, target),
            #[cfg(all(
                target_arch = "x86_64",
                target_feature = "avx512f",
                target_feature = "avx512vl"
            ))]
            Rsqrt::Rsqrt14 => self.shade::<F8, crate::lanes::Rsqrt14>(span, target),
        }
    }
}
