//! Rendering every method, scoring it against `exact`, and shading single
//! spans for the one-dimensional experiments.

use glam::Vec3;
use segshade::image::Rgba;
use segshade::metrics::{Errors, compare};
use segshade::seam::{
    BACKGROUND, Band, Cull, Placer, ScreenVertex, Segments, Span, SpanShader, SpanTarget,
};
use segshade::shaders::{Draw, ShaderVisitor, with_shader};
use segshade::{Backend, Frame, Lighting, Method, RenderOptions, Scene, SimdOptions};

/// The methods every case shows: the ground truth, the two classics,
/// Bishop & Weimer's Taylor-series fast Phong (the classic competitor),
/// the paper's four segment lengths, the error-bounded segments of
/// `adaptive` at its default budget, cubic Hermite segments of 32 and 2-D
/// coarse shading on the grid of 4, interpolated and replicated.
pub const METHODS: [Method; 12] = [
    Method::Exact,
    Method::Phong,
    Method::Gouraud,
    Method::Taylor,
    Method::Hybrid(2),
    Method::Hybrid(4),
    Method::Hybrid(8),
    Method::Hybrid(16),
    Method::Hermite(32),
    Method::Coarse(4),
    Method::CoarseReplicate(4),
    Method::Adaptive(segshade::DEFAULT_BUDGET),
];

/// The hybrid segment lengths of the paper's Table 1.
pub const SEGMENTS: [u32; 4] = [2, 4, 8, 16];

/// The largest difference, in levels, between the `f32` lighting of a
/// normal and exact's `f64` lighting at shininess `n_s`, for normals far
/// from zero length. The base `x = u·H` carries an absolute error of about
/// `5ε` from the normalisation (squared length, square root, reciprocal,
/// scaling) and the dot product, which `x^n_s` amplifies `n_s` times
/// (`|d(x^n)| ≤ n·x^(n−1)·|dx|`); exponentiation by squaring adds a
/// relative `(n_s + 12)·ε/2` of its own (see `segshade_scene`'s
/// `powi_matches_powf`); the diffuse term, the sums and the capture a few
/// `ε` more (8ε allowed). So `255·(ks·(5n_s + (n_s + 12)/2) + 8)·ε`.
pub fn f32_tolerance(n_s: f32, ks: f32) -> f64 {
    let n = n_s as f64;
    255.0 * (ks as f64 * (5.0 * n + (n + 12.0) / 2.0) + 8.0) * f32::EPSILON as f64
}

/// One method's frame, rendered with intensity capture.
#[derive(Clone, Debug)]
pub struct Run {
    /// The method.
    pub method: Method,
    /// The backend.
    pub backend: Backend,
    /// The frame.
    pub frame: Frame,
}

impl Run {
    /// `method` or `method/backend` when the backend is not the scalar one.
    pub fn label(&self) -> String {
        if self.backend == Backend::Scalar {
            self.method.to_string()
        } else {
            format!("{}/{}", self.method, self.backend)
        }
    }
}

/// Every `(method, backend)` pair of `methods` that the facade implements,
/// scalar first.
pub fn pairs(methods: &[Method]) -> Vec<(Method, Backend)> {
    Backend::ALL
        .into_iter()
        .flat_map(|b| {
            methods
                .iter()
                .filter(move |m| b.supports(**m))
                .map(move |&m| (m, b))
        })
        .collect()
}

const CAPTURE: RenderOptions = RenderOptions {
    threads: 2,
    intensity: true,
};

/// Renders `scene` with every pair of [`pairs`]`(methods)`; the first run
/// is scalar `exact` when `methods` holds it.
pub fn render_all(scene: &Scene, methods: &[Method]) -> Vec<Run> {
    pairs(methods)
        .into_iter()
        .map(|(method, backend)| Run {
            method,
            backend,
            frame: segshade::render(scene, method, backend, &CAPTURE)
                .unwrap_or_else(|e| panic!("{method} on {backend}: {e}")),
        })
        .collect()
}

/// Draws screen-space triangles with every pair of [`pairs`]`(methods)`.
pub fn draw_all(
    size: (u32, u32),
    verts: &[ScreenVertex],
    tris: &[[u32; 3]],
    lighting: &Lighting,
    methods: &[Method],
) -> Vec<Run> {
    pairs(methods)
        .into_iter()
        .map(|(method, backend)| {
            let draw = Draw {
                size,
                verts,
                tris,
                cull: Cull::None,
                options: CAPTURE,
            };
            Run {
                method,
                backend,
                frame: with_shader(method, backend, lighting, draw).unwrap(),
            }
        })
        .collect()
}

/// The scalar `exact` run of `runs`.
pub fn truth(runs: &[Run]) -> &Frame {
    &runs
        .iter()
        .find(|r| r.method == Method::Exact && r.backend == Backend::Scalar)
        .expect("runs include scalar exact")
        .frame
}

/// Errors of `run` against `truth`, checked to be on the same coverage.
pub fn score(run: &Run, truth: &Frame) -> Errors {
    let e = compare(&run.frame, truth).expect("runs and truth share the scene's size");
    assert_eq!(
        e.coverage_mismatch,
        0,
        "{}: coverage differs from exact",
        run.label()
    );
    e
}

/// The markdown table of every run's error against `truth`: 8-bit and
/// float (before quantisation), in levels.
pub fn error_table(runs: &[Run]) -> String {
    let t = truth(runs);
    let mut s = String::from(
        "| method | max (8-bit) | RMSE (8-bit) | PSNR dB | > 1 level | max (float) | RMSE (float) |\n|---|---:|---:|---:|---:|---:|---:|\n",
    );
    for r in runs.iter().filter(|r| r.method != Method::Exact) {
        let e = score(r, t);
        let f = e.float.unwrap_or_default();
        s += &format!(
            "| {} | {} | {:.3} | {:.1} | {:.2}% | {:.2} | {:.3} |\n",
            r.label(),
            e.max_err,
            e.rmse,
            e.psnr_db,
            e.share_over_1 * 100.0,
            f.max_err,
            f.rmse
        );
    }
    s
}

/// Shades one span (depth test always passing) with `method` on `backend`
/// and returns the captured intensity of each of its pixels.
pub fn shade_span(method: Method, backend: Backend, lighting: &Lighting, span: &Span) -> Vec<Vec3> {
    shade_span_variant(method, backend, &SimdOptions::default(), lighting, span)
}

/// [`shade_span`] with the SIMD variant given (ignored by the scalar backend).
pub fn shade_span_variant(
    method: Method,
    backend: Backend,
    variant: &SimdOptions,
    lighting: &Lighting,
    span: &Span,
) -> Vec<Vec3> {
    struct One<'a>(&'a Span);
    impl ShaderVisitor for One<'_> {
        type Output = Vec<Vec3>;
        fn visit<S: SpanShader>(self, shader: &S) -> Vec<Vec3> {
            let n = self.0.len();
            let (mut color, mut depth, mut intensity) =
                (vec![0u32; n], vec![f32::INFINITY; n], vec![Vec3::ZERO; n]);
            shader.shade_span(
                self.0,
                SpanTarget {
                    color: &mut color,
                    depth: &mut depth,
                    intensity: Some(&mut intensity),
                },
                &mut S::Scratch::default(),
            );
            intensity
        }
    }
    with_shader(method, backend.with_simd(*variant), lighting, One(span)).unwrap()
}

/// A span of `width` pixels from normal `n0` at pixel 0 with increment
/// `dn`, at depth 0. Its Gouraud intensities are those of the span's end
/// normals (as if the span ran between two vertices).
pub fn span_from(lighting: &Lighting, width: u32, n0: Vec3, dn: Vec3) -> Span {
    let shade = |n: Vec3| lighting.shade(segshade_scene::normalize_or_zero(n));
    let last = (width.max(2) - 1) as f32;
    let (c0, c1) = (shade(n0), shade(n0 + dn * last));
    Span {
        y: 0,
        x0: 0,
        x1: width,
        z: 0.0,
        dz: 0.0,
        n: n0,
        dn,
        c: c0,
        dc: (c1 - c0) / last,
        // The normal plane of a span alone: constant down the rows, so
        // coarse shading samples it along the span like the others.
        n_anchor: n0,
        ..Span::default()
    }
}

/// A span shader that paints each pixel with a value computed from its
/// span (same depth test as every method, so the same pixels win): a
/// probe of the rasterizer's spans, for telling segment and triangle
/// borders apart along a scanline or finding where normals turn fast.
pub struct SpanProbe<F>(pub F);

impl<F: Fn(&Span) -> u32 + Sync> SpanShader for SpanProbe<F> {
    type Scratch = ();
    fn shade_span(&self, span: &Span, mut target: SpanTarget<'_>, _: &mut ()) {
        target.fill_tested(span, (self.0)(span));
    }
}

/// `probe(span)` at every pixel of `scene`; `None` where nothing is drawn.
pub fn probe(scene: &Scene, probe: impl Fn(&Span) -> u32 + Sync) -> Vec<Option<u32>> {
    let f = segshade::seam::render_with_shader(scene, &SpanProbe(probe), &RenderOptions::default());
    (0..f.color.len())
        .map(|i| f.covered(i).then_some(f.color[i]))
        .collect()
}

/// The span identity `(x0, length)` of every pixel of `scene`; `None`
/// where nothing is drawn.
pub fn span_ids(scene: &Scene) -> Vec<Option<(u32, u32)>> {
    probe(scene, |s| s.x0 | (s.len() as u32) << 16)
        .into_iter()
        .map(|v| v.map(|v| (v & 0xffff, v >> 16)))
        .collect()
}

/// For hybrid(`l`) on `scene`: every fully visible segment `[a, b]` of every
/// span (all its pixels, and one more each side where the span has them,
/// shown by that span), with its largest float error against exact and the
/// interpolation estimate `(b − a)²/8 · max|Δ²I|` from exact's second
/// differences over the segment, both in levels, and its length `b − a`.
pub fn segment_bounds(
    scene: &Scene,
    l: u32,
    hybrid: &Frame,
    exact: &Frame,
) -> Vec<(f64, f64, usize)> {
    let ids = span_ids(scene);
    let (w, h) = (scene.width as usize, scene.height as usize);
    let (hi, ei) = (
        hybrid.intensity.as_ref().unwrap(),
        exact.intensity.as_ref().unwrap(),
    );
    let mut out = Vec::new();
    for y in 0..h {
        let row = y * w;
        let mut spans: Vec<(u32, u32)> = ids[row..row + w].iter().flatten().copied().collect();
        spans.sort_unstable();
        spans.dedup();
        for (x0, len) in spans {
            let (x0, x1) = (x0 as usize, (x0 + len) as usize);
            let visible = |p: usize| ids[row + p] == Some((x0 as u32, len));
            for seg in Segments::new(len as usize, l as usize).iter() {
                let (a, b) = (x0 + seg.a, x0 + seg.b);
                let (lo, hi_) = (a.saturating_sub(1).max(x0), (b + 1).min(x1 - 1));
                if b - a >= 2 && (lo..=hi_).all(visible) {
                    let at = |p: usize| ei[row + p].as_dvec3() * 255.0;
                    let mut d2 = 0.0f64;
                    for p in lo + 1..hi_ {
                        d2 = d2.max((at(p + 1) - at(p) * 2.0 + at(p - 1)).abs().max_element());
                    }
                    let err = (a..=b)
                        .map(|p| ((hi[row + p] - ei[row + p]).abs().max_element() as f64) * 255.0)
                        .fold(0.0, f64::max);
                    out.push((err, ((b - a) as f64).powi(2) / 8.0 * d2, b - a));
                }
            }
        }
    }
    out
}

/// Records, at each visible pixel, the length of the segment of the
/// adaptive placement that holds it (in place of a colour).
struct Lengths(Placer);

impl SpanShader for Lengths {
    type Scratch = Vec<u32>;
    fn shade_span(&self, s: &Span, t: SpanTarget<'_>, buf: &mut Vec<u32>) {
        let floor = self.0.floor_alone(s);
        self.draw(s, t, floor, buf);
    }
    /// Groups by strip of rows, as the shaders do ([`Placer::floors`]).
    fn shade_spans(&self, spans: &[Span], band: &mut Band<'_>, buf: &mut Vec<u32>) {
        for (group, floor) in self.0.floors(spans) {
            for s in group {
                self.draw(s, band.span_target(s), floor, buf);
            }
        }
    }
}

impl Lengths {
    /// Span `s`'s segment lengths, in a group with this `floor`.
    fn draw(&self, s: &Span, t: SpanTarget<'_>, floor: f64, buf: &mut Vec<u32>) {
        let w = s.len().min(t.color.len());
        let segs = self.0.place_in_group(s, w, floor, buf);
        for i in 0..w {
            let z = s.depth_at(i);
            if z < t.depth[i] {
                t.depth[i] = z;
                // The span's last pixel belongs to the last segment.
                let (k, _) = segs.locate(i.min(w.saturating_sub(2)));
                let len = if w == 1 {
                    1
                } else {
                    segs.segment(k).b - segs.segment(k).a
                };
                t.color[i] = len as u32;
            }
        }
    }
}

/// The scale of [`segment_lengths`]' colour bar: 64 pixels.
pub const LENGTH_SCALE: f64 = 64.0;

/// A colour map of the adaptive placement's segment length at every
/// visible pixel of `scene` (budget `hundredths / 100` levels), on the
/// error maps' log ramp: deep violet at 1 pixel, pale yellow at
/// [`LENGTH_SCALE`] and above; grey is background.
pub fn segment_lengths(scene: &Scene, hundredths: u32) -> Rgba {
    let shader = Lengths(Placer::new(&scene.lighting, hundredths));
    let f = segshade::seam::render_with_shader(scene, &shader, &RenderOptions::default());
    let mut img = Rgba::filled(f.width, f.height, [128, 128, 128, 255]);
    for y in 0..f.height {
        for x in 0..f.width {
            let c = f.color[(y * f.width + x) as usize];
            if c != BACKGROUND {
                img.set(x, y, segshade::image::error_colour(c as f64, LENGTH_SCALE));
            }
        }
    }
    segshade::image::with_colour_bar(&img, LENGTH_SCALE)
}
