//! Case 6: tiny and huge images, and triangles far larger than the screen.
//!
//! The teapot (about 1000 triangles) at 16² to 8192². A surface feature of
//! fixed angular size spans more pixels as the image grows: the intensity's
//! second derivative per pixel² falls like `size⁻²`, so the interpolation
//! error `h²/8·max|I''|` of `hybrid(L)` at a fixed `L` should fall like
//! `size⁻²` (a slope of −2 on the log–log plot) until the 8-bit and `f32`
//! floors, while Gouraud's, set by the mesh, does not fall at all. At tiny
//! sizes spans are shorter than `L`, so hybrid lerps between the two ends
//! of each span.
//!
//! Triangles far larger than the screen: the rasterizer clips spans to the
//! image and evaluates attribute planes in `f64` at each row, so a triangle
//! whose vertices are 10⁵ pixels away is drawn like any other; a vertex
//! beyond the guard band (2^19 pixels) skips the whole triangle (counted
//! as `guard`), which is the documented limit.

use glam::Vec3;
use segshade::metrics::compare;
use segshade::seam::ScreenVertex;
use segshade::{Backend, Figure, Frame, Method, RenderOptions, Scene};

use crate::cases::highlight::{lighting, sphere};
use crate::measure::{self, METHODS, Run};
use crate::plot::{self, Labels, Series};
use crate::{Atlas, num};

/// The image sizes of the sweep.
pub const SIZES: [u32; 10] = [16, 32, 64, 128, 256, 512, 1024, 2048, 4096, 8192];

/// The teapot at `size`².
pub fn teapot(size: u32) -> Scene {
    Scene::new(&Figure::Teapot.mesh(1000), size, 32.0).expect("the teapot is a valid mesh")
}

/// The `w × h` region of `frame` at `(x, y)`, as a frame of its own.
pub fn crop_frame(frame: &Frame, x: u32, y: u32, w: u32, h: u32) -> Frame {
    let mut out = if frame.intensity.is_some() {
        Frame::with_intensity(w, h)
    } else {
        Frame::new(w, h)
    };
    for j in 0..h {
        for i in 0..w {
            let (src, dst) = (
                ((y + j) * frame.width + x + i) as usize,
                (j * w + i) as usize,
            );
            out.color[dst] = frame.color[src];
            out.depth[dst] = frame.depth[src];
            if let (Some(a), Some(b)) = (out.intensity.as_mut(), frame.intensity.as_ref()) {
                a[dst] = b[src];
            }
        }
    }
    out.stats = frame.stats;
    out
}

/// One size of the sweep.
pub struct Sweep {
    /// Per method: float RMSE and 8-bit max error (levels) against exact.
    pub rows: Vec<(Method, Backend, f64, u32)>,
    /// The crops of every frame, when asked for.
    pub kept: Vec<Run>,
    /// Pixels covered.
    pub covered: u64,
}

/// Float RMSE (levels) of every method against exact at `size`, rendered
/// one frame at a time; with `crop`, each frame's crop is kept as well.
pub fn sweep(size: u32, crop: Option<(u32, u32, u32, u32)>) -> Sweep {
    let scene = teapot(size);
    let options = RenderOptions {
        threads: 2,
        intensity: true,
    };
    let exact = segshade::render(&scene, Method::Exact, Backend::Scalar, &options).unwrap();
    let covered = exact.stats.pixels;
    let mut rows = Vec::new();
    let mut kept = Vec::new();
    for (m, b) in measure::pairs(&METHODS) {
        let f = if m == Method::Exact {
            exact.clone()
        } else {
            segshade::render(&scene, m, b, &options).unwrap()
        };
        let e = compare(&f, &exact).expect("same size");
        assert_eq!(e.coverage_mismatch, 0);
        rows.push((m, b, e.float.unwrap_or_default().rmse, e.max_err));
        if let Some((x, y, w, h)) = crop {
            kept.push(Run {
                method: m,
                backend: b,
                frame: crop_frame(&f, x, y, w, h),
            });
        }
    }
    Sweep {
        rows,
        kept,
        covered,
    }
}

/// One screen-filling triangle with vertices `reach` pixels out, drawn into
/// a 64² image with phong: how many pixels it covers and whether it was
/// skipped at the guard band.
pub fn huge_triangle(reach: f32) -> (u64, u64) {
    let v = |x: f32, y: f32, n: Vec3| ScreenVertex { x, y, z: 0.5, n };
    let verts = [
        v(32.0 - reach, 32.0 - reach, Vec3::new(-0.3, 0.3, 1.0)),
        v(32.0 + reach, 32.0 - reach, Vec3::new(0.3, 0.3, 1.0)),
        v(32.0, 32.0 + reach, Vec3::new(0.0, -0.3, 1.0)),
    ];
    let runs = measure::draw_all(
        (64, 64),
        &verts,
        &[[0, 1, 2]],
        &lighting(32.0),
        &[Method::Phong],
    );
    let s = runs[0].frame.stats;
    (s.pixels, s.guard)
}

/// Writes case 6's figures and numbers.
pub fn generate(atlas: &mut Atlas) -> Result<(), String> {
    let mut t = String::from("| size | covered pixels |");
    let shown: Vec<(Method, Backend)> = measure::pairs(&METHODS)
        .into_iter()
        .filter(|(m, _)| *m != Method::Exact)
        .collect();
    for (m, b) in &shown {
        t += &format!(" {} |", crate::label(*m, *b));
    }
    t += "\n|---:|---:|";
    t += &"---:|".repeat(shown.len());
    t += "\n";
    // The chart shows the scalar backend (the table has every backend).
    let mut series: Vec<Series> = shown
        .iter()
        .enumerate()
        .map(|(i, (m, b))| Series {
            name: if *b == Backend::Scalar {
                m.to_string()
            } else {
                format!("{m}/{b}")
            },
            points: Vec::new(),
            color: i + 1,
            markers: true,
        })
        .collect();
    let mut h8_at_1024 = None;
    let mut h8 = Vec::new();
    for size in SIZES {
        // Part of the handle in the 8192² frame, natively; the 16² frame, whole.
        let crop = match size {
            8192 => Some((560, 3600, 256, 256)),
            16 => Some((0, 0, 16, 16)),
            _ => None,
        };
        let Sweep {
            rows,
            kept,
            covered,
        } = sweep(size, crop);
        t += &format!("| {size} | {covered} |");
        for (k, (m, b, rmse, max)) in rows.iter().filter(|r| r.0 != Method::Exact).enumerate() {
            t += &format!(" {} ({max}) |", num(*rmse, 3));
            if *b == Backend::Scalar {
                series[k]
                    .points
                    .push(((size as f64).log2(), rmse.max(1e-6).log10()));
            }
            if *m == Method::Hybrid(8) && *b == Backend::Scalar {
                if size == 1024 {
                    h8_at_1024 = Some(*rmse);
                }
                if size >= 1024 {
                    h8.push(*rmse);
                }
            }
        }
        t += "\n";
        match size {
            16 => {
                let g = atlas.gallery("case6-16", &kept, 32.0, None, 8)?;
                atlas.set("case6.tiny", g);
            }
            8192 => {
                let g = atlas.gallery("case6-8192", &kept, 4.0, None, 1)?;
                atlas.set("case6.huge", g);
            }
            _ => {}
        }
        eprintln!("  size {size} done");
    }
    atlas.set("case6.sweep", t);
    let falls: Vec<String> = h8.windows(2).map(|w| num(w[0] / w[1], 1)).collect();
    atlas.set("case6.fall8", falls.join(", "));
    series.retain(|s| !s.points.is_empty());
    if let Some(r) = h8_at_1024 {
        series.push(Series {
            name: "slope −2 (through hybrid:8 at 1024)".into(),
            points: [10.0, 13.0]
                .iter()
                .map(|&x: &f64| (x, (r * 4f64.powf(10.0 - x)).log10()))
                .collect(),
            color: 0,
            markers: false,
        });
    }
    let (path, link) = atlas.path("case6-sweep.svg");
    plot::line_chart(
        &path,
        Labels {
            title: "Teapot: float RMSE against exact by image size (scalar backend)",
            x: "log2(image side in pixels)",
            y: "log10(RMSE, 8-bit levels)",
        },
        &series,
    )?;
    atlas.written(&path);
    atlas.set("case6.plot", format!("![RMSE by image size]({link})"));

    // Triangles far larger than the screen.
    let mut close = sphere(50, 256, 32.0);
    close.camera.eye = Vec3::new(0.0, 0.0, 1.25);
    let runs = measure::render_all(&close, &METHODS);
    let s = measure::truth(&runs).stats;
    atlas.set(
        "case6.close",
        format!(
            "{}\n{} of the sphere's {} triangles drawn; the camera is 0.25 from the surface, so each covers far more than the 256² screen.\n",
            measure::error_table(&runs),
            s.drawn,
            s.triangles
        ),
    );
    let g = atlas.gallery("case6-close", &runs, 8.0, None, 1)?;
    atlas.set("case6.close_gallery", g);
    let mut t = String::from(
        "| vertex reach (px) | pixels covered of 4096 | skipped at the guard band |\n|---:|---:|---:|\n",
    );
    for reach in [1e3f32, 1e5, 5.2e5, 5.3e5, 1e7] {
        let (px, guard) = huge_triangle(reach);
        t += &format!("| {reach:.1e} | {px} | {guard} |\n");
    }
    atlas.set("case6.guard", t);
    Ok(())
}
