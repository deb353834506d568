//! `adaptive(T)` on lanes: the reference's placement
//! ([`segshade_reference::adaptive::Placer`], computed scalar per group of
//! spans — one home for the rule, so both backends light the same
//! endpoints). A group with a uniform step ([`Placer::step`], nearly all of
//! them) is lit and filled as `hybrid:L`'s spans are ([`crate::hybrid`]);
//! a span placed on its own is read through [`Segments`] in SoA form
//! (endpoint pixels and reciprocal lengths loaded in lanes) and filled from
//! per-segment records, each lane's segment found by walking the
//! endpoints. With [`Strategy::Triangle`] the endpoints of a triangle's
//! spans are collected and lit together, as in [`crate::hybrid`].

use segshade_raster::{Band, Segments, Span, SpanShader, SpanTarget};
use segshade_reference::adaptive::Placer;
use segshade_scene::Lighting;

use crate::hybrid::{
    HybridScratch, collect_endpoints, dispatch, endpoint_pixels, in_groups, light_endpoints,
    prepare_listed, prepare_uniform,
};
use crate::lanes::{Estimate, F4, F8, F16, Lanes, Newton, RsqrtMode, Sqrt};
use crate::light::Light;
use crate::pixels::with_sink;
// The names `dispatch!` spells.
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
    /// `o`; returns the number of endpoints. For a group without a uniform
    /// step ([`Placer::step`]).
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

    /// The span strategy: place (in a group with this `floor`), light,
    /// records, fill, for the first `w > 0` pixels of one span.
    fn span<V: Lanes, R: RsqrtMode>(
        &self,
        span: &Span,
        target: SpanTarget<'_>,
        w: usize,
        floor: f64,
        sc: &mut HybridScratch,
    ) {
        if let Some(l) = self.placer.step(w, floor) {
            let seg = Segments::new(w, l);
            sc.reserve(seg.endpoints());
            light_endpoints::<V, R>(
                &self.light,
                span,
                seg.endpoints(),
                |k| endpoint_pixels(&seg, k),
                &mut sc.levels,
                0,
            );
            let fill = prepare_uniform(span, seg, sc, 0);
            return with_sink(target, &fill);
        }
        let ne = self.place(span, w, floor, sc, 0, 0);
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

    /// The span strategy over a triangle's spans: each group's floor
    /// ([`Placer::floors`]), then span by span.
    fn spans<V: Lanes, R: RsqrtMode>(
        &self,
        spans: &[Span],
        band: &mut Band<'_>,
        sc: &mut HybridScratch,
    ) {
        for (group, floor) in self.placer.floors(spans) {
            for s in group {
                let target = band.span_target(s);
                let w = target.width(s);
                if w > 0 {
                    self.span::<V, R>(s, target, w, floor, sc);
                }
            }
        }
    }

    /// The triangle strategy: place and collect the endpoint normals of up
    /// to [`BUDGET`](crate::hybrid::BUDGET) endpoints' worth of spans,
    /// light them all, then fill each span ([`in_groups`]). Each group of
    /// one strip of rows is bounded once ([`Placer::floors`]); under a
    /// uniform step ([`Placer::step`]) its spans are placed, collected and
    /// filled as `hybrid:L`'s, else each by its own listed placement.
    fn triangle<V: Lanes, R: RsqrtMode>(
        &self,
        spans: &[Span],
        band: &mut Band<'_>,
        sc: &mut HybridScratch,
    ) {
        sc.floors.clear();
        for (group, floor) in self.placer.floors(spans) {
            sc.floors.extend(std::iter::repeat_n(floor, group.len()));
        }
        sc.steps.clear();
        sc.steps.resize(spans.len(), 0);
        let mut filled = 0;
        in_groups::<V, R, _>(
            &self.light,
            spans,
            band,
            sc,
            // Placed before the budget is checked, so that a span past it
            // is placed again, from 0, in the next group.
            |i, s, sc, at| {
                let (w, floor) = (s.len(), sc.floors[i]);
                match self.placer.step(w, floor) {
                    Some(l) => {
                        sc.steps[i] = l as u32;
                        let seg = Segments::new(w, l);
                        // The listed spans after it find their endpoints
                        // at their offsets.
                        sc.ends.resize(at + seg.endpoints(), 0);
                        (seg.endpoints(), Some(seg))
                    }
                    None => {
                        sc.steps[i] = 0;
                        (self.place(s, w, floor, sc, at, at), None)
                    }
                }
            },
            |s, sc, at, ne, seg| match seg {
                Some(seg) => {
                    sc.reserve(at + ne);
                    collect_endpoints::<V>(
                        s,
                        ne,
                        |k| endpoint_pixels(&seg, k),
                        &mut sc.normals,
                        None,
                        at,
                    );
                }
                None => {
                    let px = &sc.pixels[at..];
                    collect_endpoints::<V>(
                        s,
                        ne,
                        |k| V::load(&px[k..k + V::N]),
                        &mut sc.normals,
                        None,
                        at,
                    );
                }
            },
            // Called for every span in order (`in_groups`): `filled` is
            // the span's index.
            |s, sc, at, ne, band| {
                let i = filled;
                filled += 1;
                match sc.steps[i] {
                    0 => {
                        if let Some(fill) = prepare_listed(s, sc, at, ne, at) {
                            with_sink(band.span_target(s), &fill);
                        }
                    }
                    l => {
                        let w = s.len();
                        if w > 0 {
                            let fill = prepare_uniform(s, Segments::new(w, l as usize), sc, at);
                            with_sink(band.span_target(s), &fill);
                        }
                    }
                }
            },
        );
    }
}

impl SpanShader for Adaptive {
    type Scratch = HybridScratch;

    /// A span alone: a group of one ([`Placer::place_alone`]).
    fn shade_span(&self, span: &Span, target: SpanTarget<'_>, scratch: &mut HybridScratch) {
        let w = target.width(span);
        if w > 0 {
            let floor = self.placer.floor_alone(span);
            dispatch!(self.span(span, target, w, floor, scratch))
        }
    }

    fn shade_spans(&self, spans: &[Span], band: &mut Band<'_>, scratch: &mut HybridScratch) {
        match self.options.strategy {
            Strategy::Span => dispatch!(self.spans(spans, band, scratch)),
            Strategy::Triangle => dispatch!(self.triangle(spans, band, scratch)),
        }
    }
}
