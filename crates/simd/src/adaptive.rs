//! `adaptive(T)` on lanes: the reference's placement
//! ([`segshade_reference::adaptive::Placer`], computed scalar per group of
//! spans — one home for the rule, so both backends light the same
//! endpoints under the same [`Costs`]), with the lanes' costs
//! ([`Costs::LANES`]). A group that the costs light at every pixel (narrow
//! ones, unbounded, and those whose step would be below 8 pixels) is
//! shaded span by span by Phong's kernel (`shade_pixels` in `phong.rs`),
//! which lights the same normals with the same operations as the endpoint
//! path at a step of one pixel, without the endpoint bookkeeping. A group
//! with a longer uniform step ([`Placer::step`]) is lit and filled as
//! `hybrid:L`'s spans are ([`crate::hybrid`]); a span placed on its own is
//! read through [`Segments`] in SoA form (endpoint pixels and reciprocal
//! lengths loaded in lanes) and filled from per-segment records, each
//! lane's segment found by walking the endpoints. With
//! [`Strategy::Triangle`] the endpoints of a run of placed groups' spans
//! are collected and lit together, as in [`crate::hybrid`].

use segshade_raster::{Band, Segments, Span, SpanShader, SpanTarget};
use segshade_reference::adaptive::{Costs, Placer};
use segshade_scene::Lighting;

use crate::hybrid::{
    HybridScratch, collect_endpoints, dispatch, endpoint_pixels, in_groups, light_endpoints,
    prepare_listed, prepare_uniform,
};
use crate::lanes::{Estimate, F4, F8, F16, Lanes, Newton, RsqrtMode, Sqrt};
use crate::light::Light;
use crate::phong::shade_pixels;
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
    ///
    /// It lights every pixel of a group where [`Costs::LANES`] does.
    pub fn with_options(lighting: Lighting, hundredths: u32, options: SimdOptions) -> Adaptive {
        Adaptive::with_costs(lighting, hundredths, options, Costs::LANES)
    }

    /// [`Adaptive::with_options`] with other `costs` (for experiments, and
    /// for tests of the placed paths: [`Costs::SCALAR`] places every group).
    pub fn with_costs(
        lighting: Lighting,
        hundredths: u32,
        options: SimdOptions,
        costs: Costs,
    ) -> Adaptive {
        Adaptive {
            lighting,
            placer: Placer::with_costs(&lighting, hundredths, costs),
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
            if l == 1 {
                return shade_pixels::<V, R>(&self.light, span, target);
            }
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
            if self.placer.every_pixel(floor) {
                for s in group {
                    shade_pixels::<V, R>(&self.light, s, band.span_target(s));
                }
                continue;
            }
            for s in group {
                let target = band.span_target(s);
                let w = target.width(s);
                if w > 0 {
                    self.span::<V, R>(s, target, w, floor, sc);
                }
            }
        }
    }

    /// The triangle strategy. Each group of one strip of rows is bounded
    /// once ([`Placer::floors`]); the runs of groups lit at every pixel
    /// ([`Placer::every_pixel`]) are shaded by Phong's kernel, the runs of
    /// placed ones by [`Adaptive::placed`].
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
        // Runs of whole groups lit at every pixel, by Phong's kernel
        // span by span, and runs of placed ones.
        let mut i = 0;
        while i < spans.len() {
            let every = self.placer.every_pixel(sc.floors[i]);
            let n = sc.floors[i..]
                .iter()
                .position(|&f| self.placer.every_pixel(f) != every)
                .unwrap_or(spans.len() - i);
            let run = &spans[i..i + n];
            if every {
                for s in run {
                    shade_pixels::<V, R>(&self.light, s, band.span_target(s));
                }
            } else {
                self.placed::<V, R>(run, i, band, sc);
            }
            i += n;
        }
    }

    /// The triangle strategy for a run of `spans` from groups that are
    /// placed, the first being span `first` of the triangle (its floor in
    /// `sc.floors[first]`): place and collect the endpoint normals of up
    /// to [`BUDGET`](crate::hybrid::BUDGET) endpoints' worth of spans,
    /// light them all, then fill each span ([`in_groups`]). Under a
    /// uniform step ([`Placer::step`]) a span is placed, collected and
    /// filled as `hybrid:L`'s, else by its own listed placement.
    fn placed<V: Lanes, R: RsqrtMode>(
        &self,
        spans: &[Span],
        first: usize,
        band: &mut Band<'_>,
        sc: &mut HybridScratch,
    ) {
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
                let (w, floor) = (s.len(), sc.floors[first + i]);
                match self.placer.step(w, floor) {
                    // Every pixel an endpoint: lit at the fill, by Phong's
                    // kernel, so nothing to collect.
                    Some(1) => {
                        sc.steps[i] = 1;
                        sc.ends.truncate(at);
                        (0, Placed::Pixels)
                    }
                    Some(l) => {
                        sc.steps[i] = l as u32;
                        let seg = Segments::new(w, l);
                        // The listed spans after it find their endpoints
                        // at their offsets.
                        sc.ends.resize(at + seg.endpoints(), 0);
                        (seg.endpoints(), Placed::Uniform(seg))
                    }
                    None => {
                        sc.steps[i] = 0;
                        (self.place(s, w, floor, sc, at, at), Placed::Listed)
                    }
                }
            },
            |s, sc, at, ne, placed| match placed {
                // Lighting reads whole vectors from `at`, even of none.
                Placed::Pixels => sc.reserve(at),
                Placed::Uniform(seg) => {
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
                Placed::Listed => {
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
                    1 => shade_pixels::<V, R>(&self.light, s, band.span_target(s)),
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

/// How the triangle strategy placed a span.
enum Placed<'a> {
    /// Uniform segments of a step above one pixel.
    Uniform(Segments<'a>),
    /// Its own listed placement, endpoints in the scratch.
    Listed,
    /// A step of one pixel: shaded as Phong, nothing collected.
    Pixels,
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
