//! `adaptive(T)` on lanes: the reference's placement
//! ([`segshade_reference::adaptive::Placer`], computed scalar per span — one
//! home for the rule, so both backends light the same endpoints), read
//! through [`Segments`] in SoA form (endpoint pixels and reciprocal lengths
//! loaded in lanes), the hybrid's lighting batches, and its fill for a listed
//! placement (per-segment records, each lane's segment found by walking the
//! endpoints). With [`Strategy::Triangle`] the endpoints of a triangle's
//! spans are collected and lit together, as in [`crate::hybrid`].

use segshade_raster::{Band, Segments, Span, SpanShader, SpanTarget};
use segshade_reference::adaptive::{FLOOR_GROUP, Placer};
use segshade_scene::Lighting;

use crate::hybrid::{
    HybridScratch, batched_span_shader, collect_endpoints, in_groups, light_endpoints,
    prepare_listed,
};
use crate::lanes::{Estimate, F4, F8, F16, Lanes, Newton, RsqrtMode, Sqrt};
use crate::light::Light;
use crate::pixels::with_sink;
// The names `dispatch!` (in `batched_span_shader!`) spells.
use crate::{Batch, Rsqrt, SimdOptions, Strategy};

/// The adaptive method with a budget of `T` levels, on lanes.
///
/// Its derivation assumes a constant `L` and `H` (a directional light and
/// an infinite viewer): `segshade`'s facade refuses it a local lighting
/// (`Method::needs_constant_light`). Given one directly, it uses the
/// lighting's constant `l()` and `h()`, and its error claims do not hold.
#[derive(Clone, Copy, Debug)]
pub struct Adaptive {
    lighting: Lighting,
    placer: Placer,
    options: SimdOptions,
    /// The lanes' view of `lighting`, derived from it.
    light: Light,
}

impl Adaptive {
    /// The adaptive method for `lighting` with a budget of `hundredths / 100`
    /// levels and the given variant.
    pub fn with_options(lighting: Lighting, hundredths: u32, options: SimdOptions) -> Adaptive {
        Adaptive {
            lighting,
            placer: Placer::new(&lighting, hundredths),
            options,
            light: Light::directional(&lighting),
        }
    }

    /// Light and material.
    pub fn lighting(&self) -> &Lighting {
        &self.lighting
    }

    /// Batch width, batching strategy and reciprocal square root.
    pub fn options(&self) -> SimdOptions {
        self.options
    }

    /// Places span `s`'s first `w` pixels given a `floor` on its admissible
    /// length ([`Placer::place_into_within`]), appending its endpoints to
    /// `sc.ends` from `e` and their SoA form to `sc.pixels`/`sc.inv` from
    /// `o`; returns the number of endpoints.
    #[inline(always)]
    fn place(
        &self,
        s: &Span,
        w: usize,
        floor: f64,
        sc: &mut HybridScratch,
        e: usize,
        o: usize,
    ) -> usize {
        sc.ends.truncate(e);
        let ne = self.placer.place_into_within(s, w, floor, &mut sc.ends);
        sc.reserve(o + ne);
        if let Some(seg) = Segments::listed(&sc.ends[e..e + ne]) {
            seg.write_soa(&mut sc.pixels[o..], &mut sc.inv[o..]);
        }
        ne
    }

    /// The span strategy: place, light, records, fill, for the first `w > 0`
    /// pixels of one span.
    fn span<V: Lanes, R: RsqrtMode>(
        &self,
        span: &Span,
        target: SpanTarget<'_>,
        w: usize,
        sc: &mut HybridScratch,
    ) {
        let ne = self.place(span, w, 0.0, sc, 0, 0);
        let px = &sc.pixels;
        light_endpoints::<V, R>(
            &self.light,
            span,
            ne,
            |k| V::load(&px[k..k + V::N]),
            &mut sc.levels,
            0,
        );
        if let Some(fill) = prepare_listed(span, sc, 0, ne, 0) {
            with_sink(target, &fill);
        }
    }

    /// The triangle strategy: place and collect the endpoint normals of up
    /// to [`BUDGET`](crate::hybrid::BUDGET) endpoints' worth of spans,
    /// light them all, then fill each span ([`in_groups`]). Each run of
    /// [`FLOOR_GROUP`] spans is bounded once first
    /// ([`Placer::admissible_over`]): a span that fits one segment under
    /// its run's bound is placed without a bound of its own.
    fn triangle<V: Lanes, R: RsqrtMode>(
        &self,
        spans: &[Span],
        band: &mut Band<'_>,
        sc: &mut HybridScratch,
    ) {
        sc.floors.clear();
        sc.floors
            .extend(self.placer.floors(spans).map(|(_, floor)| floor));
        in_groups::<V, R, _>(
            &self.light,
            spans,
            band,
            sc,
            // Placed before the budget is checked, so that a span past it
            // is placed again, from 0, in the next group.
            |i, s, sc, at| {
                let floor = sc.floors[i / FLOOR_GROUP];
                (self.place(s, s.len(), floor, sc, at, at), ())
            },
            |s, sc, at, ne, ()| {
                let px = &sc.pixels[at..];
                collect_endpoints::<V>(
                    s,
                    ne,
                    |k| V::load(&px[k..k + V::N]),
                    &mut sc.normals,
                    None,
                    at,
                );
            },
            |s, sc, at, ne, band| {
                if let Some(fill) = prepare_listed(s, sc, at, ne, at) {
                    with_sink(band.span_target(s), &fill);
                }
            },
        );
    }
}

batched_span_shader!(Adaptive);
