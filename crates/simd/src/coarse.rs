//! `coarse(L)` and `coarse(L)@replicate` on lanes: the reference's 2-D
//! coarse shading (`segshade_reference::coarse`) with the grid samples lit
//! 8 columns per vector and the pixels filled 8 per vector.
//!
//! **Sharing.** [`SpanShader::shade_spans`] receives one triangle's spans
//! in a band, top to bottom. They are taken in groups of one cell row
//! (the spans of rows `Y .. Y + L`); the grid row `Y + L` below a group is
//! lit over the columns of that group *and* of the next one (which needs
//! it as its top), so it is reused, not relit, and every grid sample the
//! triangle needs in the band is lit exactly once. Normals are the
//! triangle's plane at each grid point (`Span::plane_normal`'s unfused
//! order, in lanes), so samples are the same whichever band lights them.
//!
//! **Fill.** Per span, the grid columns' values on the span's row
//! (`left + (below − left)·fy`, 8 columns per vector) and their slopes
//! across each cell; then each chunk of 8 pixels takes its lanes' column
//! value and slope (`v + s·(x − X)`, one FMA per channel), or for
//! `@replicate` the column's top sample.

use segshade_raster::{Band, Span, SpanShader, SpanTarget};
use segshade_scene::Lighting;

use crate::Rsqrt;
use crate::lanes::{F8, Lanes, RsqrtMode, f8};
use crate::light::Light;
use crate::pixels::{Chunks, Color, Kernel, Sink, depth, for_chunks, with_sink};

/// Coarse shading on the grid of spacing `L`, on lanes.
#[derive(Clone, Copy, Debug)]
pub struct Coarse {
    lighting: Lighting,
    l: u32,
    replicate: bool,
    rsqrt: Rsqrt,
    light: Light,
}

impl Coarse {
    /// Bilinear coarse shading with grid spacing `l` (at least 1) and the
    /// given reciprocal square root.
    pub fn with_rsqrt(lighting: Lighting, l: u32, replicate: bool, rsqrt: Rsqrt) -> Coarse {
        Coarse {
            lighting,
            l: l.max(1),
            replicate,
            rsqrt,
            light: Light::new(&lighting),
        }
    }

    /// Bilinear coarse shading with the default reciprocal square root.
    pub fn new(lighting: Lighting, l: u32) -> Coarse {
        Coarse::with_rsqrt(lighting, l, false, Rsqrt::default())
    }

    /// Coarse shading copying each cell's top-left sample.
    pub fn replicate(lighting: Lighting, l: u32) -> Coarse {
        Coarse::with_rsqrt(lighting, l, true, Rsqrt::default())
    }

    /// Light and material.
    pub fn lighting(&self) -> &Lighting {
        &self.lighting
    }
}

/// One lit grid row: columns `lo ..` (column `k` at pixel `x = k·L`).
#[derive(Debug, Default)]
struct GridRow {
    gy: i64,
    lo: i64,
    levels: [Vec<f32>; 3],
}

/// Per-band buffers (grown on demand).
#[derive(Debug, Default)]
pub struct CoarseScratch {
    top: GridRow,
    bottom: GridRow,
    /// Column values on the current row and their slopes across a cell.
    column: [Vec<f32>; 6],
    /// Grid samples lit since the scratch was made.
    pub lit: u64,
}

/// Slack for whole-vector stores past the last column.
const PAD: usize = 16;

impl Coarse {
    /// Lights grid row `gy` over columns `lo..=hi` of `span`'s plane into `row`.
    #[inline(always)]
    fn light_row<R: RsqrtMode>(&self, span: &Span, gy: i64, lo: i64, hi: i64, row: &mut GridRow) {
        let n = (hi - lo + 1) as usize;
        row.gy = gy;
        row.lo = lo;
        for v in &mut row.levels {
            if v.len() < n + PAD {
                v.resize(n + PAD, 0.0);
            }
        }
        let l = self.l as i64;
        let (na, dn, dy) = (
            span.n_anchor.to_array(),
            span.dn.to_array(),
            span.dndy.to_array(),
        );
        let fy = F8::splat((gy - span.anchor[1] as i64) as f32);
        let mut k = 0;
        while k < n {
            let fx = f8(std::array::from_fn(|j| {
                ((lo + (k + j) as i64) * l - span.anchor[0] as i64) as f32
            }));
            // `(n_a + dn·Δx) + dndy·Δy`, unfused: `Span::plane_normal`.
            let nv: [F8; 3] = std::array::from_fn(|c| {
                (F8::splat(na[c]) + F8::splat(dn[c]) * fx) + F8::splat(dy[c]) * fy
            });
            let lv = if self.light.is_local() {
                // `Span::plane_screen`: the pixel centre and the depth plane
                // `(z_a + dz·Δx) + dzdy·Δy`, unfused.
                let z = (F8::splat(span.z_anchor) + F8::splat(span.dz) * fx)
                    + F8::splat(span.dzdy) * fy;
                let sx = fx + F8::splat(span.anchor[0] as f32 + 0.5);
                let sy = F8::splat(gy as f32 + 0.5);
                self.light.levels_at::<F8, R>(nv, [sx, sy, z])
            } else {
                self.light.levels::<F8, R>(nv[0], nv[1], nv[2])
            };
            for (dst, v) in row.levels.iter_mut().zip(lv) {
                v.store(&mut dst[k..k + 8]);
            }
            k += 8;
        }
    }

    /// The grid columns `lo..=hi` of a cell row of spans.
    fn columns(&self, spans: &[Span]) -> (i64, i64) {
        let l = self.l as i64;
        let lo = spans.iter().map(|s| s.x0 as i64 / l).min().unwrap_or(0);
        let hi = spans
            .iter()
            .map(|s| (s.x1 as i64 - 1) / l + 1)
            .max()
            .unwrap_or(0);
        (lo, hi)
    }

    /// The cell row (`⌊y/L⌋`) of a span.
    fn cell(&self, s: &Span) -> i64 {
        s.y as i64 / self.l as i64
    }

    /// Shades span `s`, whose grid rows are lit in `sc`.
    fn fill(&self, s: &Span, target: SpanTarget<'_>, sc: &mut CoarseScratch) {
        if s.is_empty() {
            return;
        }
        self.columns_on_row(s, sc);
        let fill = Fill {
            span: s,
            l: self.l as usize,
            lo: (s.x0 / self.l) as usize,
            column: std::array::from_fn(|c| &sc.column[c][..]),
            replicate: self.replicate,
        };
        with_sink(target, &fill);
    }

    /// The grid columns' values on `s`'s row and their slopes, from the
    /// span's first column on.
    fn columns_on_row(&self, s: &Span, sc: &mut CoarseScratch) {
        let l = self.l as i64;
        let (lo, hi) = (s.x0 as i64 / l, (s.x1 as i64 - 1) / l + 1);
        let n = (hi - lo + 1) as usize;
        for v in &mut sc.column {
            if v.len() < n + PAD {
                v.resize(n + PAD, 0.0);
            }
        }
        let fy = F8::splat((s.y as i64 - sc.top.gy) as f32 / self.l as f32);
        let inv_l = F8::splat(1.0 / self.l as f32);
        let (ot, ob) = ((lo - sc.top.lo) as usize, (lo - sc.bottom.lo) as usize);
        let mut k = 0;
        while k < n {
            for c in 0..3 {
                let t = F8::load(&sc.top.levels[c][ot + k..]);
                let v = if self.replicate {
                    t
                } else {
                    let b = F8::load(&sc.bottom.levels[c][ob + k..]);
                    (b - t).fma(fy, t)
                };
                v.store(&mut sc.column[c][k..k + 8]);
            }
            k += 8;
        }
        if !self.replicate {
            let mut k = 0;
            while k + 1 < n {
                for c in 0..3 {
                    let a = F8::load(&sc.column[c][k..]);
                    let b = F8::load(&sc.column[c][k + 1..]);
                    ((b - a) * inv_l).store(&mut sc.column[3 + c][k..k + 8]);
                }
                k += 8;
            }
        }
    }

    /// The band path: cell row by cell row, each grid row lit once.
    fn triangle<R: RsqrtMode>(&self, spans: &[Span], band: &mut Band<'_>, sc: &mut CoarseScratch) {
        let l = self.l as i64;
        let groups: Vec<&[Span]> = spans
            .chunk_by(|a, b| self.cell(a) == self.cell(b))
            .collect();
        let mut have_top = false;
        for (g, group) in groups.iter().enumerate() {
            let c = self.cell(&group[0]);
            let (lo, hi) = self.columns(group);
            if !have_top {
                self.light_row::<R>(&group[0], c * l, lo, hi, &mut sc.top);
                sc.lit += (hi - lo + 1) as u64;
            }
            if !self.replicate {
                // The grid row below, over this group's columns and the
                // next group's, if it is the next cell row.
                let next = groups.get(g + 1).filter(|n| self.cell(&n[0]) == c + 1);
                let (nlo, nhi) = next.map_or((lo, hi), |n| {
                    let (a, b) = self.columns(n);
                    (a.min(lo), b.max(hi))
                });
                self.light_row::<R>(&group[0], (c + 1) * l, nlo, nhi, &mut sc.bottom);
                sc.lit += (nhi - nlo + 1) as u64;
                have_top = next.is_some();
            }
            for s in group.iter() {
                self.fill(s, band.span_target(s), sc);
            }
            if have_top {
                std::mem::swap(&mut sc.top, &mut sc.bottom);
            }
        }
    }

    fn span<R: RsqrtMode>(&self, span: &Span, target: SpanTarget<'_>, sc: &mut CoarseScratch) {
        if target.width(span) < span.len() || span.is_empty() {
            return;
        }
        let l = self.l as i64;
        let c = self.cell(span);
        let (lo, hi) = self.columns(std::slice::from_ref(span));
        self.light_row::<R>(span, c * l, lo, hi, &mut sc.top);
        sc.lit += (hi - lo + 1) as u64;
        if !self.replicate {
            self.light_row::<R>(span, (c + 1) * l, lo, hi, &mut sc.bottom);
            sc.lit += (hi - lo + 1) as u64;
        }
        self.fill(span, target, sc);
    }
}

/// The fill of one span from its columns' values and slopes.
struct Fill<'a> {
    span: &'a Span,
    l: usize,
    /// The span's first grid column.
    lo: usize,
    column: [&'a [f32]; 6],
    replicate: bool,
}

impl Chunks for Fill<'_> {
    #[inline(always)]
    fn chunk(&mut self, i0: usize) -> (F8, Color) {
        let x0 = self.span.x0 as usize + i0;
        let mut kk = [0usize; 8];
        let mut tt = [0f32; 8];
        for j in 0..8 {
            // Lanes past the span's end repeat its last pixel.
            let x = (x0 + j).min(self.span.x1 as usize - 1);
            kk[j] = x / self.l - self.lo;
            tt[j] = (x % self.l) as u32 as f32;
        }
        let t = f8(tt);
        let lv = std::array::from_fn(|c| {
            let v = f8(kk.map(|k| self.column[c][k]));
            if self.replicate {
                v
            } else {
                f8(kk.map(|k| self.column[3 + c][k])).fma(t, v)
            }
        });
        (depth(self.span, i0), Color::Levels(lv))
    }
}

impl Kernel for Fill<'_> {
    #[inline(always)]
    fn run<S: Sink>(&self, px: &mut S) {
        let mut me = Fill { ..*self };
        for_chunks(px, self.span.len(), &mut me);
    }
}

impl SpanShader for Coarse {
    type Scratch = CoarseScratch;

    fn needs_depth_plane(&self) -> bool {
        self.light.is_local()
    }

    fn shade_span(&self, span: &Span, target: SpanTarget<'_>, scratch: &mut CoarseScratch) {
        by_rsqrt!(self.span(span, target, scratch))
    }

    fn shade_spans(&self, spans: &[Span], band: &mut Band<'_>, scratch: &mut CoarseScratch) {
        by_rsqrt!(self.triangle(spans, band, scratch))
    }
}
