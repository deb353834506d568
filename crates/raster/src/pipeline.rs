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

use std::sync::{Arc, Mutex};

use glam::Vec3;
use rayon::prelude::*;
pub use segshade_scene::Cull;
use segshade_scene::Scene;

use crate::setup::{Skip, TriangleSetup, setup};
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
/// repeated renders reuse its memory, so that a frame's time is the
/// clearing of its buffers, not the page faults of fresh ones.
pub fn render_into<S: SpanShader>(
    scene: &Scene,
    shader: &S,
    options: &RenderOptions,
    frame: &mut Frame,
) {
    let (w, h) = (scene.width, scene.height);
    let vp = scene.camera.view_projection(w as f32 / h.max(1) as f32);
    // Vertices behind or on the near plane get a NaN x, so that their
    // triangles are skipped as `near` below.
    let mut behind = vec![false; scene.mesh.positions.len()];
    let verts: Vec<ScreenVertex> = scene
        .mesh
        .positions
        .iter()
        .zip(&scene.mesh.normals)
        .zip(behind.iter_mut())
        .map(|((&p, &n), behind)| {
            let clip = vp * (scene.model * p).extend(1.0);
            *behind = clip.z < -clip.w && clip.is_finite();
            let ndc = clip / clip.w;
            let n = scene.model * n;
            ScreenVertex {
                x: (ndc.x * 0.5 + 0.5) * w as f32,
                y: (0.5 - ndc.y * 0.5) * h as f32,
                z: ndc.z * 0.5 + 0.5,
                n,
            }
        })
        .collect();
    let triangles = Triangles {
        width: w,
        height: h,
        verts: &verts,
        tris: &scene.mesh.triangles,
        cull: scene.cull,
        behind: &behind,
    };
    draw_inner(&triangles, shader, options, frame);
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
    draw_inner(&triangles, shader, options, &mut frame);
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

fn draw_inner<S: SpanShader>(
    t: &Triangles<'_>,
    shader: &S,
    options: &RenderOptions,
    frame: &mut Frame,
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
    let verts = t.verts;
    let fetch = |t: &[u32; 3]| t.map(|i| verts.get(i as usize).copied().unwrap_or(NAN_VERTEX));
    // Gouraud's vertex intensities, lit by the shader, once per vertex;
    // only for a shader that interpolates them.
    let lit: Option<Vec<Vec3>> = shader
        .needs_vertex_intensity()
        .then(|| verts.iter().map(|v| shader.light_vertex(v.n)).collect());
    let lit_of = |t: &[u32; 3]| {
        lit.as_ref()
            .map(|c| t.map(|i| c.get(i as usize).copied().unwrap_or(Vec3::ZERO)))
    };
    let is_near = |tri: &[u32; 3]| {
        tri.iter()
            .any(|&i| t.behind.get(i as usize).copied().unwrap_or(false))
    };

    // Set up and classify every triangle once, so the counts do not depend
    // on the bands, and keep the drawable ones' setups for the bands: each
    // triangle is set up once per frame, whatever the number of bands.
    let mut drawable: Vec<TriangleSetup> = Vec::with_capacity(t.tris.len());
    for tri in t.tris {
        if is_near(tri) {
            stats.near += 1;
            continue;
        }
        match setup(&fetch(tri), width, height, t.cull, lit_of(tri)) {
            Ok(s) => {
                stats.drawn += 1;
                drawable.push(s);
            }
            Err(Skip::Culled) => stats.culled += 1,
            Err(Skip::Invalid) => stats.invalid += 1,
            Err(Skip::Degenerate) => stats.degenerate += 1,
            Err(Skip::Offscreen) => stats.offscreen += 1,
            Err(Skip::Guard) => stats.guard += 1,
        }
    }

    // Bands of rows, each cleared and then drawn by one task: small enough
    // that a band's colour and depth (with the intensities, if captured)
    // stay in a core's L2 cache between its clear and its drawing
    // (BAND_BYTES), and with more threads at least 8 bands per thread, so
    // that work stealing evens out the load.
    let threads = options.threads.max(1);
    let bytes_per_row = width as usize * if options.intensity { 20 } else { 8 };
    let cache_rows = (BAND_BYTES / bytes_per_row.max(1)).max(1) as u32;
    let thread_rows = if threads == 1 {
        height
    } else {
        height.div_ceil(threads as u32 * 8)
    };
    // Many small triangles (under 64 pixels each on average): the frame's
    // time is per triangle, not per pixel, and binning them costs more
    // than the cache saves (SIMD flat on a 10^6-triangle sphere at 1024²:
    // 124 ms in bands against 112 ms in one), so one thread draws one band.
    let small = drawable.len() as u64 * 64 > width as u64 * height as u64;
    let rows = if threads == 1 && small {
        height
    } else {
        cache_rows.min(thread_rows).max(1)
    };
    let draw_band = |band: &mut Band<'_>, list: &mut dyn Iterator<Item = &TriangleSetup>| {
        band.clear();
        let mut st = RenderStats::default();
        let mut spans: Vec<Span> = Vec::new();
        let mut scratch = S::Scratch::default();
        for s in list {
            spans.clear();
            s.spans_in(band.y0()..band.y1(), &mut spans);

            st.spans += spans.len() as u64;
            st.pixels += spans.iter().map(|s| s.len() as u64).sum::<u64>();
            shader.shade_spans(&spans, band, &mut scratch);
        }
        st
    };

    let mut bands = frame.bands(rows);
    if bands.len() == 1 {
        let s = draw_band(&mut bands[0], &mut drawable.iter());
        stats.add_spans(&s);
    } else {
        // Bin the drawable triangles by band, keeping mesh order within each.
        let mut bins: Vec<Vec<u32>> = vec![Vec::new(); bands.len()];
        // A drawn triangle may cover no row of pixel centres (`r0 == r1`,
        // possibly 0): it belongs to no band.
        for (i, s) in drawable.iter().enumerate() {
            let r = s.rows();
            if r.is_empty() {
                continue;
            }
            for b in (r.start / rows)..=((r.end - 1) / rows) {
                bins[b as usize].push(i as u32);
            }
        }
        let drawable = &drawable;
        if threads == 1 {
            // The calling thread, band after band.
            for (band, bin) in bands.iter_mut().zip(&bins) {
                let s = draw_band(band, &mut bin.iter().map(|&i| &drawable[i as usize]));
                stats.add_spans(&s);
            }
            drop(bands);
            frame.stats = stats;
            return;
        }
        let mut work = || {
            bands
                .par_iter_mut()
                .zip(bins.par_iter())
                .map(|(band, bin)| draw_band(band, &mut bin.iter().map(|&i| &drawable[i as usize])))
                .collect::<Vec<_>>()
        };
        let per_band = match pool(threads) {
            Some(pool) => pool.install(work),
            None => work(),
        };
        for s in &per_band {
            stats.add_spans(s);
        }
    }
    drop(bands);
    frame.stats = stats;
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
/// drawn while its rows stay in a core's L2 cache (2 MiB a core on the
/// machine of `results/env.txt`), as tile renderers clear a tile on its
/// first touch (Mesa's llvmpipe records a clear as a per-tile command on
/// its 64×64 tiles) rather than the whole frame up front. 512 KiB (64 rows
/// of 1024 pixels) drew SIMD flat on the sphere (n = 1000, 1024²) in
/// 1.38 ms, against 1.35–1.41 ms at 128–256 KiB and 1.72 ms as one band
/// (one `compare` run each, the same hour).
const BAND_BYTES: usize = 512 * 1024;

/// Stands in for a vertex index out of range: such triangles are invalid.
const NAN_VERTEX: ScreenVertex = ScreenVertex {
    x: f32::NAN,
    y: f32::NAN,
    z: f32::NAN,
    n: Vec3::ZERO,
};
