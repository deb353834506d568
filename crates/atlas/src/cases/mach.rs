//! Case 8: Mach bands — jumps in the slope of intensity along scanlines.
//!
//! The eye sees Mach bands where the intensity's slope jumps. Along a
//! scanline the jump at pixel `x` is the second difference
//! `Δ²I(x) = I(x+1) − 2I(x) + I(x−1)` (float intensity, largest channel, in
//! levels). Pixels are classed by where they sit:
//!
//! - *segment border* of `hybrid(L)`: an interior segment end `x0 + kL`
//!   with both neighbours in the same span;
//! - *triangle border*: `x − 1` and `x + 1` in different spans (triangles);
//! - *interior*: everything else with both neighbours covered.
//!
//! Theory: inside a segment `hybrid(L)` is linear (`Δ² = 0`); at a border
//! its slope changes by the difference of two chord slopes,
//! `(I(x+L) − 2I(x) + I(x−L))/L = L·I''(ξ)`, `L` times exact's `Δ²` there —
//! so its slope jumps are `L` times larger and `L` pixels apart. At triangle
//! borders even exact's slope jumps (interpolated normals are only
//! continuous), and Gouraud's jump is the difference of two triangles'
//! intensity gradients.

use segshade::seam::Segments;
use segshade::{Backend, Method, Scene};

use crate::cases::highlight::sphere;
use crate::measure::{self, METHODS, Run, SEGMENTS};
use crate::plot::{self, Labels, Series};
use crate::{Atlas, num};

/// Mean `|Δ²I|` (levels) over the pixel classes of one method.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Jumps {
    /// At triangle borders.
    pub triangle: f64,
    /// At interior pixels (not a border of either kind).
    pub interior: f64,
    /// At `hybrid(L)`'s segment borders for `L` = 2, 4, 8, 16.
    pub segment: [f64; 4],
}

/// The pixel classes and each run's mean `|Δ²I|` in them.
pub fn jumps(scene: &Scene, runs: &[Run]) -> Vec<Jumps> {
    let ids = measure::span_ids(scene);
    let (w, h) = (scene.width as usize, scene.height as usize);
    runs.iter()
        .map(|r| {
            let v = r.frame.intensity.as_ref().unwrap();
            let (mut tri, mut int, mut seg) = ((0.0, 0u64), (0.0, 0u64), [(0.0, 0u64); 4]);
            for y in 0..h {
                for x in 1..w - 1 {
                    let i = y * w + x;
                    let (Some(a), Some(b), Some(c)) = (ids[i - 1], ids[i], ids[i + 1]) else {
                        continue;
                    };
                    let d2 =
                        ((v[i + 1] - v[i] * 2.0 + v[i - 1]).abs().max_element() as f64) * 255.0;
                    if a != b || b != c {
                        tri.0 += d2;
                        tri.1 += 1;
                        continue;
                    }
                    let (x0, len) = (b.0 as usize, b.1 as usize);
                    let mut border = false;
                    for (k, l) in SEGMENTS.iter().enumerate() {
                        let l = *l as usize;
                        let inner = x > x0 && x < x0 + len - 1;
                        if inner && Segments::new(len, l).is_endpoint(x - x0) {
                            seg[k].0 += d2;
                            seg[k].1 += 1;
                            if r.method == Method::Hybrid(l as u32) {
                                border = true;
                            }
                        }
                    }
                    if !border {
                        int.0 += d2;
                        int.1 += 1;
                    }
                }
            }
            let m = |(s, n): (f64, u64)| s / n.max(1) as f64;
            Jumps {
                triangle: m(tri),
                interior: m(int),
                segment: seg.map(m),
            }
        })
        .collect()
}

/// Writes case 8's figures and numbers.
pub fn generate(atlas: &mut Atlas) -> Result<(), String> {
    let scene = sphere(1000, 256, 32.0);
    let runs = measure::render_all(&scene, &METHODS);
    let j = jumps(&scene, &runs);
    let mut t = String::from("| method | triangle borders | interior |");
    for l in SEGMENTS {
        t += &format!(" borders of L = {l} |");
    }
    t += "\n|---|---:|---:|";
    t += &"---:|".repeat(SEGMENTS.len());
    t += "\n";
    for (r, j) in runs.iter().zip(&j) {
        t += &format!(
            "| {} | {} | {} |",
            r.label(),
            num(j.triangle, 3),
            num(j.interior, 3)
        );
        for k in 0..SEGMENTS.len() {
            t += &format!(" {} |", num(j.segment[k], 3));
        }
        t += "\n";
    }
    atlas.set("case8.table", t);
    let exact = j[0];
    let mut rs = Vec::new();
    let mut ratios = String::from(
        "| L | hybrid(L) at its borders | exact at the same pixels | ratio | predicted |\n|---:|---:|---:|---:|---:|\n",
    );
    for (k, l) in SEGMENTS.iter().enumerate() {
        let hj = runs
            .iter()
            .zip(&j)
            .find(|(r, _)| r.method == Method::Hybrid(*l) && r.backend == Backend::Scalar)
            .map(|(_, j)| j.segment[k])
            .unwrap_or(f64::NAN);
        rs.push(hj / exact.segment[k]);
        ratios += &format!(
            "| {l} | {} | {} | {} | {l} |\n",
            num(hj, 3),
            num(exact.segment[k], 3),
            num(hj / exact.segment[k], 2)
        );
    }
    atlas.set("case8.ratios", ratios);
    atlas.set(
        "case8.range",
        format!(
            "{} to {}",
            num(rs.iter().copied().fold(f64::INFINITY, f64::min), 2),
            num(rs.iter().copied().fold(0.0, f64::max), 2)
        ),
    );
    if let Some(g) = runs
        .iter()
        .position(|r| r.method == Method::Gouraud && r.backend == Backend::Scalar)
    {
        atlas.set("case8.gouraud_tri", num(j[g].triangle / exact.triangle, 1));
    }

    // One scanline through the highlight: intensity and slope.
    let y = 76usize;
    let w = scene.width as usize;
    let ids = measure::span_ids(&scene);
    let xs: Vec<usize> = (0..w).filter(|&x| ids[y * w + x].is_some()).collect();
    let (lo, hi) = (
        xs.first().copied().unwrap_or(0).max(150),
        xs.last().copied().unwrap_or(0).min(215),
    );
    let mut level = Vec::new();
    let mut slope = Vec::new();
    for (i, m) in [Method::Exact, Method::Gouraud, Method::Hybrid(8)]
        .iter()
        .enumerate()
    {
        let r = runs
            .iter()
            .find(|r| r.method == *m && r.backend == Backend::Scalar)
            .unwrap();
        let v = r.frame.intensity.as_ref().unwrap();
        let g = |x: usize| v[y * w + x].y as f64 * 255.0;
        level.push(Series {
            name: m.to_string(),
            points: (lo..=hi).map(|x| (x as f64, g(x))).collect(),
            color: i,
            markers: true,
        });
        slope.push(Series {
            name: m.to_string(),
            points: (lo..hi)
                .map(|x| (x as f64 + 0.5, g(x + 1) - g(x)))
                .collect(),
            color: i,
            markers: true,
        });
    }
    // Where the triangle borders are on that row.
    let borders: Vec<String> = (lo..hi)
        .filter(|&x| ids[y * w + x] != ids[y * w + x + 1])
        .map(|x| format!("{}|{}", x, x + 1))
        .collect();
    atlas.set(
        "case8.row",
        format!(
            "{y}, pixels {lo} to {hi}; triangle borders between {}",
            borders.join(", ").replace('|', " and ")
        ),
    );
    for (key, title, series) in [
        (
            "case8.level",
            "Green intensity along one scanline (levels)",
            &level,
        ),
        (
            "case8.slope",
            "Its slope I(x+1) − I(x) (levels per pixel)",
            &slope,
        ),
    ] {
        let (path, link) = atlas.path(&format!("{}.svg", key.replace('.', "-")));
        plot::line_chart(
            &path,
            Labels {
                title,
                x: "x (pixels)",
                y: "levels",
            },
            series,
        )?;
        atlas.written(&path);
        atlas.set(key, format!("![{title}]({link})"));
    }
    Ok(())
}
