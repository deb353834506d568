//! [`Method::Floor`]: a frame's memory traffic alone.
//!
//! Every method's frame clears the colour and depth buffers and writes the
//! pixels its triangles cover, each behind a depth test. The floor does
//! exactly that and nothing else, in the pipeline's own order
//! ([`segshade_raster::clear_and_draw_bands`]): band by band, each band of
//! the pipeline's height cleared while its rows are in the cache, then a
//! constant colour and depth written, depth-tested, to every pixel of the
//! band the scene covers — its coverage found once, untimed, by a flat
//! render, and kept as runs of covered pixels — with the bands shared by
//! the render's threads as the pipeline shares them. No transform, no
//! setup, no spans, no shading: what is left of a frame's time above the
//! floor is what the pipeline and the shader add.
//!
//! [`Method::FloorSpans`] writes the same pixels as the pipeline's own
//! spans instead ([`Coverage::spans_of_scene`]): one run a span, in the
//! rasterizer's triangle order within each strip of [`STRIP`] rows. The
//! pixels and the frame are the floor's; what differs is how many runs
//! carry them and in what order, so the two floors' distance is what a
//! frame of spans costs the memory traffic alone.

use crate::{Backend, Frame, Method, RenderOptions, Scene};
use segshade_raster::{
    Band, RenderStats, STRIP, Span, SpanShader, SpanTarget, clear_and_draw_bands,
};
use std::sync::Mutex;

/// The floor's colour (opaque mid grey).
pub const FLOOR_COLOR: u32 = 0xff80_8080;
/// The floor's depth, in the depth buffer's `[0, 1]` range.
pub const FLOOR_DEPTH: f32 = 0.5;

/// A scene's covered pixels as runs `(y, x0, x1)` (pixels `x0..x1` of row
/// `y`), ordered by strip of [`STRIP`] rows (every band of the pipeline is
/// whole strips), with the frame's size: row-major runs of covered pixels
/// ([`Coverage::of`]) or the pipeline's spans ([`Coverage::spans_of_scene`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Coverage {
    width: u32,
    height: u32,
    runs: Vec<(u32, u32, u32)>,
    stats: RenderStats,
}

impl Coverage {
    /// The pixels `frame` covers (depth below infinity), as runs.
    pub fn of(frame: &Frame) -> Coverage {
        let w = frame.width as usize;
        let mut runs = Vec::new();
        for (y, row) in frame.depth.chunks(w.max(1)).enumerate() {
            let mut x = 0;
            while x < row.len() {
                if row[x] != f32::INFINITY {
                    let start = x;
                    while x < row.len() && row[x] != f32::INFINITY {
                        x += 1;
                    }
                    runs.push((y as u32, start as u32, x as u32));
                } else {
                    x += 1;
                }
            }
        }
        Coverage {
            width: frame.width,
            height: frame.height,
            runs,
            stats: frame.stats,
        }
    }

    /// The coverage of `scene` as every method draws it (a flat render on
    /// the scalar backend: coverage and depth are the rasterizer's, the same
    /// for every method).
    pub fn of_scene(scene: &Scene) -> Result<Coverage, crate::RenderError> {
        let flat = crate::render(
            scene,
            Method::Flat,
            Backend::Scalar,
            &RenderOptions::default(),
        )?;
        Ok(Coverage::of(&flat))
    }

    /// The coverage of `scene` as the pipeline's spans: one run a non-empty
    /// span, as the rasterizer makes them (the same spans for every
    /// method), in its triangle order within each strip of [`STRIP`] rows.
    /// The runs cover exactly the pixels of [`Coverage::of_scene`]; a pixel
    /// that two triangles cover is in two spans and written twice, as the
    /// pipeline writes it (the second write fails the depth test: the
    /// floor's depth is one constant). The order is the pipeline's within
    /// a strip, not across one: where the pipeline draws a triangle's rows
    /// of a band one after the other, [`Coverage::draw`] writes the band
    /// strip by strip. And [`Coverage::draw`] always uses bands of the
    /// pipeline's band height (`segshade_raster::clear_and_draw_bands`),
    /// also where the pipeline, on one thread with many small triangles,
    /// draws the whole frame as one band.
    ///
    /// Errors: an image side outside `1..=MAX_SIZE`, buffers that cannot
    /// be allocated.
    pub fn spans_of_scene(scene: &Scene) -> Result<Coverage, crate::RenderError> {
        let (w, h) = (scene.width, scene.height);
        crate::render::check_size(w, h)?;
        // Allocated fallibly, so that the rasterizer's reset allocates
        // nothing and a size the machine cannot hold is an error.
        let mut frame = Frame::new(0, 0);
        crate::render::reserve(&mut frame, w, h, false)?;
        let recorder = Recorder(Mutex::new(Vec::new()));
        segshade_raster::render_into(scene, &recorder, &RenderOptions::default(), &mut frame);
        let mut runs = recorder.0.into_inner().unwrap_or_else(|e| e.into_inner());
        // Grouped by strip for the draw's bands; stable, so that within a
        // strip the order stays the rasterizer's (one band at a time in
        // row order, its triangles in mesh order).
        runs.sort_by_key(|r| r.0 / STRIP);
        Ok(Coverage {
            width: w,
            height: h,
            runs,
            stats: frame.stats,
        })
    }

    /// The coverage [`Method::Floor`] or [`Method::FloorSpans`] draws
    /// (`None` for any other method).
    pub fn for_method(
        scene: &Scene,
        method: Method,
    ) -> Result<Option<Coverage>, crate::RenderError> {
        match method {
            Method::Floor => Coverage::of_scene(scene).map(Some),
            Method::FloorSpans => Coverage::spans_of_scene(scene).map(Some),
            _ => Ok(None),
        }
    }

    /// The frame's width and height.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// Pixels written: the runs' pixels summed (for
    /// [`Coverage::spans_of_scene`], a pixel counted once per span that
    /// holds it).
    pub fn pixels(&self) -> usize {
        self.runs.iter().map(|r| (r.2 - r.1) as usize).sum()
    }

    /// The number of runs (of spans, for [`Coverage::spans_of_scene`]).
    pub fn runs(&self) -> usize {
        self.runs.len()
    }

    /// The floor's frame: `frame` sized to this coverage's size and, band
    /// by band as the pipeline does, cleared and then [`FLOOR_COLOR`] and
    /// [`FLOOR_DEPTH`] written, depth-tested, to every covered pixel, with
    /// `options.threads` threads (and the intensities cleared if
    /// `options.intensity`). The frame's statistics are those of the render
    /// the coverage came from. `frame` must have room for the size
    /// ([`Frame::try_reserve_for`]) if the caller wants no allocation here.
    pub fn draw(&self, frame: &mut Frame, options: &RenderOptions) {
        let runs = &self.runs[..];
        clear_and_draw_bands(frame, self.width, self.height, options, |band| {
            let (y0, y1) = (band.y0(), band.y1());
            let first = runs.partition_point(|r| r.0 < y0);
            let mine = runs[first..].iter().take_while(|r| r.0 < y1);
            for &(y, x0, x1) in mine {
                let t = band.target(y, x0, x1);
                // The test and the store as selects, not a branch, so
                // that the loop runs in vectors.
                for (c, d) in t.color.iter_mut().zip(t.depth.iter_mut()) {
                    let keep = FLOOR_DEPTH < *d;
                    *d = if keep { FLOOR_DEPTH } else { *d };
                    *c = if keep { FLOOR_COLOR } else { *c };
                }
            }
        });
        frame.stats = self.stats;
    }
}

/// Records every non-empty span's row and pixels, writing nothing.
struct Recorder(Mutex<Vec<(u32, u32, u32)>>);

impl Recorder {
    fn run(s: &Span) -> Option<(u32, u32, u32)> {
        (s.x1 > s.x0).then_some((s.y, s.x0, s.x1))
    }
}

impl SpanShader for Recorder {
    type Scratch = Vec<(u32, u32, u32)>;

    /// One span, straight into the list.
    fn shade_span(&self, s: &Span, _: SpanTarget<'_>, _: &mut Self::Scratch) {
        if let Some(r) = Recorder::run(s) {
            self.0.lock().unwrap_or_else(|e| e.into_inner()).push(r);
        }
    }

    /// A triangle's spans at a time, into the list under one lock.
    fn shade_spans(&self, spans: &[Span], _: &mut Band<'_>, local: &mut Self::Scratch) {
        local.clear();
        local.extend(spans.iter().filter_map(Recorder::run));
        let mut all = self.0.lock().unwrap_or_else(|e| e.into_inner());
        all.extend_from_slice(local);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Figure;

    #[test]
    fn the_floor_covers_what_every_method_covers() {
        let scene = Scene::new(&Figure::Teapot.mesh(300), 96, 32.0).unwrap();
        let cov = Coverage::of_scene(&scene).unwrap();
        let mut floor = Frame::new(0, 0);
        cov.draw(&mut floor, &RenderOptions::default());
        let phong = crate::render(
            &scene,
            Method::Phong,
            Backend::SIMD,
            &RenderOptions::default(),
        )
        .unwrap();
        assert_eq!((floor.width, floor.height), (96, 96));
        let mut covered = 0;
        for i in 0..floor.depth.len() {
            assert_eq!(floor.covered(i), phong.covered(i), "pixel {i}");
            if floor.covered(i) {
                covered += 1;
                assert_eq!((floor.color[i], floor.depth[i]), (FLOOR_COLOR, FLOOR_DEPTH));
            } else {
                assert_eq!(floor.color[i], segshade_raster::BACKGROUND);
            }
        }
        assert!(covered > 1000 && covered == cov.pixels(), "{covered}");
        assert!(cov.runs() >= 50, "{}", cov.runs());
        // A second draw into the same frame gives the same frame, and so
        // does a draw by two threads into a frame that held another.
        let first = floor.checksum();
        cov.draw(&mut floor, &RenderOptions::default());
        assert_eq!(floor.checksum(), first);
        let mut two = phong;
        let both = RenderOptions {
            threads: 2,
            intensity: true,
        };
        cov.draw(&mut two, &both);
        assert_eq!((two.color, two.depth), (floor.color, floor.depth));
        assert_eq!(two.stats, floor.stats);
        let it = two.intensity.expect("captured");
        assert!(it.len() == 96 * 96 && it.iter().all(|&v| v == glam::Vec3::ZERO));
    }

    #[test]
    fn the_floor_of_spans_writes_the_floors_frame_span_by_span() {
        // The teapot: its spout and handle overlap the body, so some
        // pixels are in two front-facing triangles' spans.
        let scene = Scene::new(&Figure::Teapot.mesh(300), 96, 32.0).unwrap();
        let runs = Coverage::of_scene(&scene).unwrap();
        let spans = Coverage::spans_of_scene(&scene).unwrap();
        assert_eq!(spans.size(), (96, 96));
        assert_eq!(spans.stats, runs.stats);
        assert!(
            spans.runs() > 3 * runs.runs(),
            "{} {}",
            spans.runs(),
            runs.runs()
        );
        assert!(
            spans.pixels() > runs.pixels(),
            "overdraw: {} {}",
            spans.pixels(),
            runs.pixels()
        );
        assert_eq!(spans.pixels() as u64, spans.stats.pixels);
        assert!(spans.runs() as u64 <= spans.stats.spans);
        // Ordered by strip (a band of whole strips finds its runs together).
        assert!(
            spans
                .runs
                .windows(2)
                .all(|w| w[0].0 / STRIP <= w[1].0 / STRIP)
        );
        let mut a = Frame::new(0, 0);
        runs.draw(&mut a, &RenderOptions::default());
        // Recorded in one band of 96 rows, drawn in bands of 8 by two
        // threads, with the intensities: the same frame.
        for options in [
            RenderOptions::default(),
            RenderOptions {
                threads: 2,
                intensity: true,
            },
        ] {
            let mut b = Frame::new(0, 0);
            spans.draw(&mut b, &options);
            assert_eq!((&b.color, &b.depth), (&a.color, &a.depth));
        }
        let via = crate::render(
            &scene,
            Method::FloorSpans,
            Backend::SIMD,
            &RenderOptions::default(),
        )
        .unwrap();
        assert_eq!(via.checksum(), a.checksum());
        let tiny = Scene::new(&Figure::Teapot.mesh(300), 0, 32.0).unwrap();
        let e = Coverage::spans_of_scene(&tiny).unwrap_err();
        assert!(matches!(e, crate::RenderError::Size(0, 0)), "{e}");
    }

    /// Every shape of frame and scene: the floor of spans draws the floor's
    /// frame, recorded in whatever bands the pipeline chose and drawn in
    /// whatever bands the draw's options give.
    #[test]
    fn the_floor_of_spans_matches_the_floor_on_odd_and_empty_scenes() {
        use glam::Vec3;
        let one = |winding: [u32; 3]| {
            let p = vec![Vec3::ZERO, Vec3::X, Vec3::Y];
            crate::Mesh::from_triangles(p, vec![winding]).unwrap()
        };
        let mut scenes = Vec::new();
        for (mesh, size) in [
            (Figure::Sphere.mesh(200), 1),
            (Figure::Robot.mesh(300), 97),
            // Many bands when recorded and drawn: few triangles on 1024².
            (Figure::Sphere.mesh(100), 1024),
            (one([0, 1, 2]), 64),
            // Back-facing, culled: nothing drawn.
            (one([0, 2, 1]), 64),
        ] {
            scenes.push(Scene::new(&mesh, size, 32.0).unwrap());
        }
        let mut odd = Scene::new(&Figure::Teapot.mesh(300), 97, 32.0).unwrap();
        odd.height = 37;
        scenes.push(odd);
        for scene in &scenes {
            let (runs, spans) = (
                Coverage::of_scene(scene).unwrap(),
                Coverage::spans_of_scene(scene).unwrap(),
            );
            let label = (scene.width, scene.height, runs.pixels());
            assert!(spans.pixels() >= runs.pixels(), "{label:?}");
            for options in [
                RenderOptions::default(),
                RenderOptions {
                    threads: 3,
                    intensity: true,
                },
            ] {
                let (mut a, mut b) = (Frame::new(0, 0), Frame::new(0, 0));
                runs.draw(&mut a, &options);
                spans.draw(&mut b, &options);
                assert_eq!((&a.color, &a.depth), (&b.color, &b.depth), "{label:?}");
            }
        }
        assert_eq!(Coverage::spans_of_scene(&scenes[4]).unwrap().runs(), 0);
        assert!(Coverage::spans_of_scene(&scenes[3]).unwrap().runs() > 10);
    }
}
