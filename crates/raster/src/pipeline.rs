//! From a scene to a frame: transform and project the vertices, classify the
//! triangles, and scan-convert them band by band, one band per task.
//!
//! Bands: the image is cut into bands of whole rows, small enough to stay
//! in a core's cache (`BAND_BYTES`); each band is cleared just before it
//! is drawn (the frame is not cleared up front), and each task owns its
//! band's pixels and walks, in mesh order, the triangles that touch it —
//! one thread takes the bands in turn, several share them. Every
//! span is computed from its triangle's planes alone, never from a previous
//! row, so a pixel's value does not depend on how the image was cut: frames
//! are bit-identical for every thread count.

use std::any::Any;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use glam::Vec3;
use rayon::prelude::*;
pub use segshade_scene::Cull;
use segshade_scene::Scene;

use crate::setup::{Skip, Snapped, TriangleSetup, outline, screen, setup_outlined, setup_screened};
use crate::{Band, Frame, RenderStats, ScreenVertex, Span, SpanShader};

/// How to render a frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RenderOptions {
    /// Threads (0 or 1: the calling thread).
    pub threads: usize,
    /// Also keep each pixel's float intensity before quantisation ([`Frame::intensity`]).
    pub intensity: bool,
}

/// Renders `scene` with `shader`.
pub fn render<S: SpanShader>(scene: &Scene, shader: &S, options: &RenderOptions) -> Frame {
    let mut frame = Frame::new(0, 0);
    render_into(scene, shader, options, &mut frame);
    frame
}

/// [`render`] into an existing frame, which is cleared and resized first:
/// repeated renders reuse its memory — the pixel buffers and every buffer
/// of the pipeline (screen vertices, triangle setups, bins, spans and the
/// shader's scratch) — so that a frame's time is its work, not the
/// allocation and page faults of fresh buffers.
pub fn render_into<S: SpanShader>(
    scene: &Scene,
    shader: &S,
    options: &RenderOptions,
    frame: &mut Frame,
) {
    let mut reuse = std::mem::take(&mut frame.reuse);
    let (w, h) = (scene.width, scene.height);
    let vp = scene.camera.view_projection(w as f32 / h.max(1) as f32);
    // Vertices behind or on the near plane are marked, so that their
    // triangles are skipped as `near` below.
    let transform = |(&p, &n): (&glam::Vec3, &glam::Vec3)| {
        let clip = vp * (scene.model * p).extend(1.0);
        let behind = clip.z < -clip.w && clip.is_finite();
        let ndc = clip / clip.w;
        let v = ScreenVertex {
            x: (ndc.x * 0.5 + 0.5) * w as f32,
            y: (0.5 - ndc.y * 0.5) * h as f32,
            z: ndc.z * 0.5 + 0.5,
            n: scene.model * n,
        };
        (v, behind)
    };
    let (positions, normals) = (&scene.mesh.positions, &scene.mesh.normals);
    let mut verts = std::mem::take(&mut reuse.verts);
    let mut behind = std::mem::take(&mut reuse.behind);
    verts.clear();
    behind.clear();
    let threads = options.threads.max(1);
    if threads > 1 && positions.len() >= PARALLEL_VERTICES {
        in_pool(threads, || {
            positions
                .par_iter()
                .zip(normals.par_iter())
                .with_min_len(PARALLEL_VERTICES / 4)
                .map(transform)
                .unzip_into_vecs(&mut verts, &mut behind)
        });
    } else {
        for (v, b) in positions.iter().zip(normals).map(transform) {
            verts.push(v);
            behind.push(b);
        }
    }
    let triangles = Triangles {
        width: w,
        height: h,
        verts: &verts,
        tris: &scene.mesh.triangles,
        cull: scene.cull,
        behind: &behind,
    };
    draw_inner(&triangles, shader, options, frame, &mut reuse.work);
    (reuse.verts, reuse.behind) = (verts, behind);
    frame.reuse = reuse;
}

/// Draws screen-space triangles (indices into `verts`) into a new frame.
pub fn draw<S: SpanShader>(
    width: u32,
    height: u32,
    verts: &[ScreenVertex],
    tris: &[[u32; 3]],
    cull: Cull,
    shader: &S,
    options: &RenderOptions,
) -> Frame {
    let mut frame = Frame::new(0, 0);
    let triangles = Triangles {
        width,
        height,
        verts,
        tris,
        cull,
        behind: &[],
    };
    let mut work = Work::default();
    draw_inner(&triangles, shader, options, &mut frame, &mut work);
    frame
}

/// Screen-space triangles to draw into an image of `width × height`.
struct Triangles<'a> {
    width: u32,
    height: u32,
    verts: &'a [ScreenVertex],
    /// Indices into `verts` (out of range: the triangle is invalid).
    tris: &'a [[u32; 3]],
    cull: Cull,
    /// Per vertex, whether it lies on or behind the near plane (its
    /// triangles are skipped as `near`); shorter than `verts` (empty for
    /// screen-space input): the others do not.
    behind: &'a [bool],
}

/// The memory a [`Frame`] keeps for the pipeline between renders (never
/// part of its value: a clone starts empty, and frames compare equal
/// whatever their buffers hold).
#[derive(Default)]
pub(crate) struct Reuse {
    verts: Vec<ScreenVertex>,
    behind: Vec<bool>,
    work: Work,
}

impl Clone for Reuse {
    fn clone(&self) -> Reuse {
        Reuse::default()
    }
}

impl PartialEq for Reuse {
    fn eq(&self, _: &Reuse) -> bool {
        true
    }
}

impl std::fmt::Debug for Reuse {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Reuse").finish_non_exhaustive()
    }
}

/// The per-frame buffers past the vertices: vertex intensities, the
/// chunks of set-up triangles with their bins, and each worker's spans and
/// shader scratch (type-erased, as the shader's type changes between
/// renders; a different one starts afresh).
#[derive(Default)]
struct Work {
    lit: Vec<Vec3>,
    snapped: Vec<Snapped>,
    chunks: Vec<Chunk>,
    workers: Option<Box<dyn Any + Send + Sync>>,
}

/// Consecutive triangles of the mesh, set up and binned by one task.
#[derive(Default)]
struct Chunk {
    /// The drawable triangles' setups, in mesh order.
    setups: Vec<TriangleSetup>,
    /// Per band, the indices into `setups` of the triangles touching it
    /// (empty with one band).
    bins: Vec<Vec<u32>>,
    /// The chunk's counts of triangles (drawn, culled, ...).
    stats: RenderStats,
}

/// One thread's memory for drawing bands: the spans of a triangle and the
/// shader's scratch. Aligned to 128 bytes (two cache lines, as adjacent
/// lines are fetched in pairs), so that two workers side by side in their
/// vector share no line: each writes its spans' length and its counts once
/// a triangle, and a shared line would be handed between the cores as
/// often.
#[repr(align(128))]
struct Worker<T> {
    spans: Vec<Span>,
    scratch: T,
    stats: RenderStats,
}

/// The most triangles a chunk holds: each chunk is set up (and binned) by
/// one task, chunks in parallel with several threads.
const CHUNK: usize = 16 * 1024;

/// The fewest triangles a chunk holds when several threads share the setup.
const MIN_CHUNK: usize = 128;

/// Triangles set up, then drawn, at a time when one thread draws one band:
/// their setups (about 300 bytes each) stay in a core's L2 cache.
const STREAM_CHUNK: usize = 2048;

/// Adds a chunk's triangle counts (all but the span and pixel counts).
fn add_counts(stats: &mut RenderStats, s: &RenderStats) {
    stats.drawn += s.drawn;
    stats.culled += s.culled;
    stats.invalid += s.invalid;
    stats.degenerate += s.degenerate;
    stats.offscreen += s.offscreen;
    stats.near += s.near;
    stats.guard += s.guard;
}

/// Counts a triangle skipped for `skip` (one that covers no pixel centre
/// as drawn).
#[inline(always)]
fn count_skip(stats: &mut RenderStats, skip: Skip) {
    match skip {
        Skip::Empty => stats.drawn += 1,
        Skip::Culled => stats.culled += 1,
        Skip::Invalid => stats.invalid += 1,
        Skip::Degenerate => stats.degenerate += 1,
        Skip::Offscreen => stats.offscreen += 1,
        Skip::Guard => stats.guard += 1,
        Skip::Near => stats.near += 1,
    }
}

/// Fewer vertices than this are transformed on the calling thread.
const PARALLEL_VERTICES: usize = 16 * 1024;

/// Runs `f` on a pool of `threads` threads (or, if none can be made, on
/// rayon's global pool).
fn in_pool<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> R {
    match pool(threads) {
        Some(pool) => pool.install(f),
        None => f(),
    }
}

/// Sets up and classifies the triangles of `tris` (the chunk starting at
/// mesh index `first`) into `chunk`, and bins them into bands of `rows`
/// rows (`None`: one band, no bins); spans carry the depth plane if
/// `depth_plane`.
fn setup_chunk(
    chunk: &mut Chunk,
    t: &Triangles<'_>,
    snaps: &[Snapped],
    tris: &[[u32; 3]],
    lit: Option<&[Vec3]>,
    depth_plane: bool,
    bands: Option<(u32, usize)>,
) {
    match depth_plane {
        true => setup_chunk_with::<true>(chunk, t, snaps, tris, lit, bands),
        false => setup_chunk_with::<false>(chunk, t, snaps, tris, lit, bands),
    }
}

/// [`setup_chunk`] with the depth plane's choice a constant.
fn setup_chunk_with<const DEPTH_PLANE: bool>(
    chunk: &mut Chunk,
    t: &Triangles<'_>,
    snaps: &[Snapped],
    tris: &[[u32; 3]],
    lit: Option<&[Vec3]>,
    bands: Option<(u32, usize)>,
) {
    let verts = t.verts;
    let fetch = |t: &[u32; 3]| t.map(|i| verts.get(i as usize).copied().unwrap_or(NAN_VERTEX));
    let lit_of =
        |t: &[u32; 3]| lit.map(|c| t.map(|i| c.get(i as usize).copied().unwrap_or(Vec3::ZERO)));
    chunk.setups.clear();
    let mut stats = RenderStats::default();
    for tri in tris {
        // Most triangles of a mesh finer than the pixel grid end at their
        // snapped positions' tests; only the others are set up, and only
        // they fetch their vertices and intensities.
        let sc = screen(&snapped_of(snaps, tri), t.width, t.height, t.cull);
        if let Some(skip) = sc.skip {
            count_skip(&mut stats, skip);
            continue;
        }
        let attributes = || (fetch(tri), lit_of(tri));
        match setup_screened::<DEPTH_PLANE>(&sc, t.width, attributes) {
            Ok(s) => {
                stats.drawn += 1;
                chunk.setups.push(s);
            }
            Err(skip) => count_skip(&mut stats, skip),
        }
    }
    chunk.stats = stats;
    let Some((rows, nbands)) = bands else {
        chunk.bins.clear();
        return;
    };
    chunk.bins.resize_with(nbands, Vec::new);
    chunk.bins.truncate(nbands);
    for b in &mut chunk.bins {
        b.clear();
    }
    for (i, s) in chunk.setups.iter().enumerate() {
        let r = s.rows();
        for b in (r.start / rows)..=((r.end - 1) / rows) {
            chunk.bins[b as usize].push(i as u32);
        }
    }
}

/// Classifies the triangles of `tris` into `chunk` as [`setup_chunk`] does
/// (the same counts), but keeps no setup: each drawable triangle's index
/// in `tris` is binned into the bands of `rows` rows it touches, and is
/// set up again by each band that draws it ([`draw_band_outlined`]).
fn outline_chunk(
    chunk: &mut Chunk,
    t: &Triangles<'_>,
    snaps: &[Snapped],
    tris: &[[u32; 3]],
    rows: u32,
    nbands: usize,
) {
    chunk.setups.clear();
    chunk.bins.resize_with(nbands, Vec::new);
    chunk.bins.truncate(nbands);
    for b in &mut chunk.bins {
        b.clear();
    }
    let mut stats = RenderStats::default();
    for (i, tri) in tris.iter().enumerate() {
        let sc = screen(&snapped_of(snaps, tri), t.width, t.height, t.cull);
        if let Some(skip) = sc.skip {
            count_skip(&mut stats, skip);
            continue;
        }
        match outline(&sc, t.width) {
            Ok(_) => {
                stats.drawn += 1;
                let (r0, r1) = sc.rows();
                for b in (r0 / rows)..=((r1 - 1) / rows) {
                    chunk.bins[b as usize].push(i as u32);
                }
            }
            Err(skip) => count_skip(&mut stats, skip),
        }
    }
    chunk.stats = stats;
}

/// A triangle's snapped vertices (an index out of range: invalid).
#[inline(always)]
fn snapped_of(snaps: &[Snapped], t: &[u32; 3]) -> [Snapped; 3] {
    t.map(|i| snaps.get(i as usize).copied().unwrap_or(Snapped::INVALID))
}

/// Draws into `band` (band `b`), in mesh order, the triangles that
/// [`outline_chunk`] binned to it, the chunks being `chunk_len`
/// consecutive triangles of `t` each: every one is set up here, from its
/// snapped vertices, exactly as [`setup_chunk`] would.
#[allow(clippy::too_many_arguments)]
fn draw_band_outlined<S: SpanShader, const DEPTH_PLANE: bool>(
    shader: &S,
    t: &Triangles<'_>,
    snaps: &[Snapped],
    lit: Option<&[Vec3]>,
    chunks: &[Chunk],
    chunk_len: usize,
    band: &mut Band<'_>,
    b: usize,
    w: &mut Worker<S::Scratch>,
) {
    let (y0, y1) = (band.y0(), band.y1());
    let verts = t.verts;
    let fetch = |t: &[u32; 3]| t.map(|i| verts.get(i as usize).copied().unwrap_or(NAN_VERTEX));
    let lit_of =
        |t: &[u32; 3]| lit.map(|c| t.map(|i| c.get(i as usize).copied().unwrap_or(Vec3::ZERO)));
    for (c, tris) in chunks.iter().zip(t.tris.chunks(chunk_len)) {
        for &i in &c.bins[b] {
            let tri = &tris[i as usize];
            let sc = screen(&snapped_of(snaps, tri), t.width, t.height, t.cull);
            // Binned, so neither test fails (the same inputs as binning's).
            debug_assert!(sc.skip.is_none(), "a binned triangle screened out");
            if sc.skip.is_some() {
                continue;
            }
            let Ok(o) = outline(&sc, t.width) else {
                debug_assert!(false, "a binned triangle outlined as empty");
                continue;
            };
            let s = setup_outlined::<DEPTH_PLANE>(&sc, o, t.width, || (fetch(tri), lit_of(tri)));
            w.spans.clear();
            s.spans_in(y0..y1, &mut w.spans);
            w.stats.spans += w.spans.len() as u64;
            w.stats.pixels += w.spans.iter().map(|s| s.len() as u64).sum::<u64>();
            shader.shade_spans(&w.spans, band, &mut w.scratch);
        }
    }
}

/// Draws into `band`, in mesh order, the triangles of the chunks binned to
/// band `b` (`None`: every triangle, one band).
fn draw_band<S: SpanShader>(
    shader: &S,
    chunks: &[Chunk],
    band: &mut Band<'_>,
    b: Option<usize>,
    w: &mut Worker<S::Scratch>,
) {
    let (y0, y1) = (band.y0(), band.y1());
    let mut one = |s: &TriangleSetup, w: &mut Worker<S::Scratch>| {
        w.spans.clear();
        s.spans_in(y0..y1, &mut w.spans);
        w.stats.spans += w.spans.len() as u64;
        w.stats.pixels += w.spans.iter().map(|s| s.len() as u64).sum::<u64>();
        shader.shade_spans(&w.spans, band, &mut w.scratch);
    };
    for c in chunks {
        match b {
            None => c.setups.iter().for_each(|s| one(s, w)),
            Some(b) => c.bins[b]
                .iter()
                .for_each(|&i| one(&c.setups[i as usize], w)),
        }
    }
}

fn draw_inner<S: SpanShader>(
    t: &Triangles<'_>,
    shader: &S,
    options: &RenderOptions,
    frame: &mut Frame,
    work: &mut Work,
) {
    let (width, height) = (t.width, t.height);
    // Sized, not cleared: each band clears its own rows just before it
    // draws them (below).
    frame.resize_for_bands(width, height, options.intensity);
    let mut stats = RenderStats {
        triangles: t.tris.len() as u64,
        ..Default::default()
    };
    if width == 0 || height == 0 {
        frame.stats = stats;
        return;
    }
    let threads = options.threads.max(1);

    // Gouraud's vertex intensities, lit by the shader, once per vertex;
    // only for a shader that interpolates them.
    let lit = shader.needs_vertex_intensity().then(|| {
        let l = &mut work.lit;
        l.clear();
        if threads > 1 && t.verts.len() >= PARALLEL_VERTICES {
            in_pool(threads, || {
                t.verts
                    .par_iter()
                    .with_min_len(PARALLEL_VERTICES / 4)
                    .map(|v| shader.light_vertex(v))
                    .collect_into_vec(l)
            });
        } else {
            l.extend(t.verts.iter().map(|v| shader.light_vertex(v)));
        }
        &work.lit[..]
    });

    // Every vertex snapped to the sub-pixel grid once, not once per
    // triangle it belongs to, and marked if it lies behind the near plane.
    {
        let sn = &mut work.snapped;
        sn.clear();
        let behind = |i: usize| t.behind.get(i).copied().unwrap_or(false);
        let of = |(i, v): (usize, &ScreenVertex)| Snapped::of_marked(v, behind(i));
        if threads > 1 && t.verts.len() >= PARALLEL_VERTICES {
            in_pool(threads, || {
                t.verts
                    .par_iter()
                    .enumerate()
                    .with_min_len(PARALLEL_VERTICES / 4)
                    .map(of)
                    .collect_into_vec(sn)
            });
        } else {
            sn.extend(t.verts.iter().enumerate().map(of));
        }
    }
    let snaps = &work.snapped[..];
    let depth_plane = shader.needs_depth_plane();

    // Bands of rows, each cleared and then drawn by one task: small enough
    // that a band's colour and depth (with the intensities, if captured)
    // stay in a core's L2 cache between its clear and its drawing
    // (BAND_BYTES), and with more threads at least 8 bands per thread, so
    // that the workers even out the load.
    // Many small triangles (under 128 pixels per submitted triangle, about
    // 64 per drawn one with half of them facing away): the frame's time
    // is per triangle, not per pixel, and binning them costs more than
    // the cache saves (SIMD flat on a 10^6-triangle sphere at 1024²: 124 ms
    // in bands against 112 ms in one), so one thread draws one band.
    let small = t.tris.len() as u64 * 128 > width as u64 * height as u64;
    let rows = if threads == 1 && small {
        height
    } else {
        band_rows(width, height, options.intensity, threads)
    };
    let mut bands = frame.bands(rows);
    let nb = bands.len();
    let binning = (nb > 1).then_some((rows, nb));

    // The workers: one per thread, each with its spans and the shader's
    // scratch, kept in the frame between renders.
    let workers: &mut Vec<Worker<S::Scratch>> = {
        let keep = work
            .workers
            .take()
            .and_then(|b| b.downcast::<Vec<Worker<S::Scratch>>>().ok());
        let mut v = keep.map(|b| *b).unwrap_or_default();
        v.resize_with(threads, || Worker {
            spans: Vec::new(),
            scratch: S::Scratch::default(),
            stats: RenderStats::default(),
        });
        for w in &mut v {
            w.stats = RenderStats::default();
        }
        work.workers = Some(Box::new(v));
        work.workers
            .as_mut()
            .and_then(|b| b.downcast_mut())
            .expect("just stored")
    };

    // Many small triangles on several threads: the drawable ones are
    // found and binned (chunks of the mesh in parallel, the same counts as
    // below), but their setups are not kept; each band sets up again the
    // few hundred bytes of each of its triangles while it draws them, as
    // the one-thread path sets up and draws a few thousand at a time.
    // Keeping every setup instead writes and reads back over 50 MB a frame
    // at 10^6 triangles (the sphere at two threads: 133 against 82 MB
    // resident); the time this saves was within the measuring machine's
    // noise (docs/method.md §4.5).
    if threads > 1 && small && nb > 1 {
        let chunk_len = t.tris.len().div_ceil(4 * threads).clamp(MIN_CHUNK, CHUNK);
        let nchunks = t.tris.len().div_ceil(chunk_len).max(1);
        work.chunks.resize_with(nchunks, Chunk::default);
        work.chunks.truncate(nchunks);
        let chunks = &mut work.chunks;
        if t.tris.is_empty() {
            outline_chunk(&mut chunks[0], t, snaps, &[], rows, nb);
        } else {
            in_pool(threads, || {
                chunks
                    .par_iter_mut()
                    .zip(t.tris.par_chunks(chunk_len))
                    .for_each(|(c, tris)| outline_chunk(c, t, snaps, tris, rows, nb))
            });
        }
        for c in chunks.iter() {
            add_counts(&mut stats, &c.stats);
        }
        let chunks = &work.chunks[..];
        let draw = |band: &mut Band<'_>, b: usize, w: &mut Worker<S::Scratch>| match depth_plane {
            true => {
                draw_band_outlined::<S, true>(shader, t, snaps, lit, chunks, chunk_len, band, b, w)
            }
            false => {
                draw_band_outlined::<S, false>(shader, t, snaps, lit, chunks, chunk_len, band, b, w)
            }
        };
        share_bands(threads, bands, workers, draw);
        for w in workers.iter() {
            stats.add_spans(&w.stats);
        }
        frame.stats = stats;
        return;
    }

    // One band on one thread: the triangles are set up and drawn a few
    // thousand at a time, so that their setups are read back from the
    // cache they were written to, not from memory (10^6 triangles' setups
    // are over 100 MB).
    if nb == 1 && threads == 1 {
        let chunk = match work.chunks.first_mut() {
            Some(c) => c,
            None => {
                work.chunks.push(Chunk::default());
                &mut work.chunks[0]
            }
        };
        let w = &mut workers[0];
        bands[0].clear();
        for tris in t.tris.chunks(STREAM_CHUNK) {
            setup_chunk(chunk, t, snaps, tris, lit, depth_plane, None);
            add_counts(&mut stats, &chunk.stats);
            draw_band(shader, std::slice::from_ref(chunk), &mut bands[0], None, w);
        }
        stats.add_spans(&w.stats);
        drop(bands);
        frame.stats = stats;
        return;
    }

    // Set up and classify every triangle once, so the counts do not depend
    // on the bands, keeping the drawable ones' setups for the bands; chunks
    // of the mesh in parallel with several threads, each binned by its
    // own task, so that mesh order holds chunk by chunk.
    // With several threads, at least 4 chunks a thread (of at least
    // `MIN_CHUNK` triangles), so that even a small mesh's setup is shared.
    let chunk_len = if threads > 1 {
        t.tris.len().div_ceil(4 * threads).clamp(MIN_CHUNK, CHUNK)
    } else {
        CHUNK
    };
    let nchunks = t.tris.len().div_ceil(chunk_len).max(1);
    work.chunks.resize_with(nchunks, Chunk::default);
    work.chunks.truncate(nchunks);
    let chunks = &mut work.chunks;
    if threads > 1 && nchunks > 1 {
        in_pool(threads, || {
            chunks
                .par_iter_mut()
                .zip(t.tris.par_chunks(chunk_len))
                .for_each(|(c, tris)| setup_chunk(c, t, snaps, tris, lit, depth_plane, binning))
        });
    } else {
        for (c, tris) in chunks.iter_mut().zip(t.tris.chunks(chunk_len)) {
            setup_chunk(c, t, snaps, tris, lit, depth_plane, binning);
        }
        if t.tris.is_empty() {
            setup_chunk(&mut chunks[0], t, snaps, &[], lit, depth_plane, binning);
        }
    }
    for c in chunks.iter() {
        add_counts(&mut stats, &c.stats);
    }
    let chunks = &work.chunks[..];

    if nb == 1 {
        bands[0].clear();
        draw_band(shader, chunks, &mut bands[0], None, &mut workers[0]);
    } else if threads == 1 {
        // The calling thread, band after band.
        for (b, band) in bands.iter_mut().enumerate() {
            band.clear();
            draw_band(shader, chunks, band, Some(b), &mut workers[0]);
        }
    } else {
        let draw = |band: &mut Band<'_>, b: usize, w: &mut Worker<S::Scratch>| {
            draw_band(shader, chunks, band, Some(b), w)
        };
        share_bands(threads, bands, workers, draw);
    }
    for w in workers.iter() {
        stats.add_spans(&w.stats);
    }
    frame.stats = stats;
}

/// Clears and draws `bands` on `threads` threads, one worker each: each
/// worker takes the next band not yet taken until none is left (one
/// atomic increment and one uncontended lock per band, none in the pixel
/// path), clears it and hands it to `draw` with its index.
fn share_bands<T: Send>(
    threads: usize,
    bands: Vec<Band<'_>>,
    workers: &mut [Worker<T>],
    draw: impl Fn(&mut Band<'_>, usize, &mut Worker<T>) + Sync,
) {
    let bands: Vec<Mutex<Band<'_>>> = bands.into_iter().map(Mutex::new).collect();
    let next = AtomicUsize::new(0);
    in_pool(threads, || {
        workers.par_iter_mut().for_each(|w| {
            loop {
                let b = next.fetch_add(1, Ordering::Relaxed);
                let Some(band) = bands.get(b) else { break };
                let mut band = band.lock().unwrap_or_else(|e| e.into_inner());
                band.clear();
                draw(&mut band, b, w);
            }
        })
    });
}

/// The height of the pipeline's bands of a `width × height` frame drawn
/// by `threads` threads (the frame's buffers, with the intensities if
/// captured): a band's buffers within [`BAND_BYTES`], at least 8 bands a
/// thread with several, in whole strips ([`STRIP`]: shaders that group a
/// triangle's spans by strip, the adaptive placement's bound, see the same
/// groups whatever the band height).
fn band_rows(width: u32, height: u32, intensity: bool, threads: usize) -> u32 {
    let bytes_per_row = width as usize * if intensity { 20 } else { 8 };
    let cache_rows = (BAND_BYTES / bytes_per_row.max(1)).max(1) as u32;
    let thread_rows = if threads <= 1 {
        height
    } else {
        height.div_ceil(threads as u32 * 8)
    };
    cache_rows.min(thread_rows).max(1).next_multiple_of(STRIP)
}

/// A frame's memory traffic as the pipeline makes it, without triangles:
/// `frame` sized for `width × height` (not cleared as a whole), then each
/// band of the pipeline's height (`band_rows`) cleared and handed to
/// `draw` while its rows are in the cache, the bands shared by
/// `options.threads` threads. The floor under every frame
/// ([`render_into`] clears its bands the same way, and draws triangles
/// where `draw` writes whatever the caller writes). The frame's statistics
/// are left at zero.
pub fn clear_and_draw_bands(
    frame: &mut Frame,
    width: u32,
    height: u32,
    options: &RenderOptions,
    draw: impl Fn(&mut Band<'_>) + Sync,
) {
    frame.resize_for_bands(width, height, options.intensity);
    frame.stats = RenderStats::default();
    if width == 0 || height == 0 {
        return;
    }
    let threads = options.threads.max(1);
    let rows = band_rows(width, height, options.intensity, threads);
    let mut bands = frame.bands(rows);
    let one = |band: &mut Band<'_>| {
        band.clear();
        draw(band);
    };
    if threads > 1 && bands.len() > 1 {
        in_pool(threads, || bands.par_iter_mut().for_each(one));
    } else {
        bands.iter_mut().for_each(one);
    }
}

/// A thread pool of `threads` threads, made once per count and kept, so that
/// timing a frame does not time the spawning of threads.
fn pool(threads: usize) -> Option<Arc<rayon::ThreadPool>> {
    static POOLS: Mutex<Vec<(usize, Arc<rayon::ThreadPool>)>> = Mutex::new(Vec::new());
    let mut pools = POOLS.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((_, p)) = pools.iter().find(|(n, _)| *n == threads) {
        return Some(p.clone());
    }
    let p = Arc::new(
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .ok()?,
    );
    pools.push((threads, p.clone()));
    Some(p)
}

/// The largest band, in bytes of frame buffers: a band is cleared and then
/// drawn while its rows stay in a core's L2 cache (512 KiB a core on the
/// Zen 2 machine of `results/env.txt`), as tile renderers clear a tile on its
/// first touch (Mesa's llvmpipe records a clear as a per-tile command on
/// its 64×64 tiles) rather than the whole frame up front. 512 KiB (64 rows
/// of 1024 pixels) drew SIMD flat on the sphere (n = 1000, 1024²) in
/// 1.38 ms, against 1.35–1.41 ms at 128–256 KiB and 1.72 ms as one band
/// (one `compare` run each, the same hour).
const BAND_BYTES: usize = 512 * 1024;

/// Band heights are multiples of this many rows, so that no strip of
/// `STRIP` rows (`y / STRIP` equal) is split between two bands: a shader
/// that groups a triangle's spans by strip sees the same groups for every
/// band height and thread count.
pub const STRIP: u32 = 8;

/// Stands in for a vertex index out of range: such triangles are invalid.
const NAN_VERTEX: ScreenVertex = ScreenVertex {
    x: f32::NAN,
    y: f32::NAN,
    z: f32::NAN,
    n: Vec3::ZERO,
};
