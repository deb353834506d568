//! `coarse(L)` and `coarse(L)@replicate`: 2-D coarse shading.
//!
//! Phong is evaluated only at the points of the screen grid of spacing `L`
//! — the pixel centres `(x, y)` with `x ≡ 0` and `y ≡ 0 (mod L)` — on each
//! triangle's plane: the normal there is the triangle's normal plane
//! ([`Span::plane_normal`]), extrapolated when the grid point lies outside
//! the triangle. Pixel `(x, y)` lies in the grid cell with top-left corner
//! `(X, Y) = (L·⌊x/L⌋, L·⌊y/L⌋)`; with `fx = (x − X)/L`, `fy = (y − Y)/L`
//! and `S(·)` the lit samples (in 8-bit levels),
//!
//! ```text
//! left  = S(X, Y)     + (S(X, Y + L)     − S(X, Y))·fy
//! right = S(X + L, Y) + (S(X + L, Y + L) − S(X + L, Y))·fy
//! I     = left + (right − left)·fx
//! ```
//!
//! (bilinear interpolation, in `[0, 255]` because its weights are convex).
//! `@replicate` gives the pixel `S(X, Y)`, the sample at its cell's
//! top-left pixel centre, as hardware variable-rate shading gives a coarse
//! pixel one shading result (there the sample is at the coarse pixel's
//! centre; here at its top-left pixel so that samples are shared with the
//! interpolating variant's grid) — to show what the interpolation buys.
//!
//! **Sharing.** The rasterizer hands a shader one triangle's spans in a
//! band, row after row ([`SpanShader::shade_spans`]). The lit samples of a
//! grid row are kept in the scratch ([`CoarseScratch`]), for the two grid
//! rows around the current pixel row, and grown column by column as wider
//! spans need more: each grid sample is lit once per triangle and band, so
//! a triangle of `A` pixels lights about `A/L²` samples plus its rim (one
//! more row and column of cells); the scratch counts them
//! ([`CoarseScratch::lit`]).
//!
//! **Exactness.** A sample is a function of the triangle's plane
//! ([`Span::anchor`], [`Span::n_anchor`], [`Span::dn`], [`Span::dndy`], and
//! for a local lighting the depth plane [`Span::z_anchor`], [`Span::dz`],
//! [`Span::dzdy`] — the same in every span of the triangle) and of the grid point alone, so its
//! value does not depend on the band or thread that lit it: frames are
//! identical for every band size and thread count. The cache is keyed by
//! that plane, so a stale entry is never used for another triangle.

use std::cell::RefCell;

use glam::Vec3;
use segshade_raster::{Span, SpanShader, SpanTarget};
use segshade_scene::{Lighting, normalize_or_zero};

use crate::pixels::{Pixels, Shade, shade_target};

/// Coarse shading on the grid of spacing `L`, interpolated or replicated.
#[derive(Clone, Copy, Debug)]
pub struct Coarse {
    lighting: Lighting,
    l: u32,
    replicate: bool,
}

impl Coarse {
    /// Bilinear coarse shading with grid spacing `l` (raised to at least 1).
    pub fn new(lighting: Lighting, l: u32) -> Coarse {
        Coarse {
            lighting,
            l: l.max(1),
            replicate: false,
        }
    }

    /// Coarse shading that copies each cell's top-left sample.
    pub fn replicate(lighting: Lighting, l: u32) -> Coarse {
        Coarse {
            replicate: true,
            ..Coarse::new(lighting, l)
        }
    }

    /// Light and material.
    pub fn lighting(&self) -> &Lighting {
        &self.lighting
    }

    /// Grid spacing `L ≥ 1`.
    pub fn spacing(&self) -> u32 {
        self.l
    }

    /// Whether samples are replicated rather than interpolated.
    pub fn is_replicate(&self) -> bool {
        self.replicate
    }

    /// The lit sample at grid point `(gx, gy)` (pixel coordinates) of the
    /// plane of `span`'s triangle, in levels: at the plane's screen point
    /// ([`Span::plane_screen`]) when the lighting is local.
    pub fn sample(&self, span: &Span, gx: i64, gy: i64) -> Vec3 {
        let n = normalize_or_zero(span.plane_normal(gx, gy));
        let lit = match self.lighting.is_local() {
            true => self.lighting.shade_at(n, span.plane_screen(gx, gy)),
            false => self.lighting.shade(n),
        };
        lit * 255.0
    }
}

/// The identity of a triangle's normal and depth planes, bit for bit.
type PlaneKey = [u32; 14];

fn plane_key(span: &Span) -> PlaneKey {
    let v = |v: Vec3| v.to_array().map(f32::to_bits);
    let (a, b, c) = (v(span.n_anchor), v(span.dn), v(span.dndy));
    [
        a[0],
        a[1],
        a[2],
        b[0],
        b[1],
        b[2],
        c[0],
        c[1],
        c[2],
        span.anchor[0] as u32,
        span.anchor[1] as u32,
        span.z_anchor.to_bits(),
        span.dz.to_bits(),
        span.dzdy.to_bits(),
    ]
}

/// One cached grid row: samples of grid columns `lo, lo + 1, …` (column
/// `k` is the pixel `x = k·L`) of grid row `gy`.
#[derive(Clone, Debug, Default)]
struct Row {
    gy: i64,
    lo: i64,
    samples: Vec<Vec3>,
}

/// The grid rows of the current triangle lit so far (two), per band.
#[derive(Clone, Debug, Default)]
pub struct CoarseScratch {
    key: Option<(PlaneKey, u32)>,
    rows: [Row; 2],
    /// Grid samples lit since the scratch was made.
    pub lit: u64,
}

impl CoarseScratch {
    /// The samples of grid columns `lo..=hi` of grid row `gy` (pixel row
    /// `gy`), lit once each while the rows stay cached.
    fn row(&mut self, m: &Coarse, span: &Span, gy: i64, lo: i64, hi: i64) -> (&[Vec3], i64) {
        let key = (plane_key(span), m.l);
        if self.key != Some(key) {
            self.key = Some(key);
            self.rows = Default::default();
        }
        // The slot holding `gy`, else the one with the lower row (the rows
        // arrive top to bottom, so it is no longer needed).
        let slot = match self
            .rows
            .iter()
            .position(|r| r.gy == gy && !r.samples.is_empty())
        {
            Some(s) => s,
            None => {
                let s = if self.rows[0].samples.is_empty() || self.rows[0].gy < self.rows[1].gy {
                    0
                } else {
                    1
                };
                self.rows[s] = Row {
                    gy,
                    lo,
                    samples: Vec::new(),
                };
                s
            }
        };
        let l = m.l as i64;
        let row = &mut self.rows[slot];
        let lit = &mut self.lit;
        let mut light = |k: i64| {
            *lit += 1;
            m.sample(span, k * l, gy)
        };
        if row.samples.is_empty() {
            row.lo = lo;
            row.samples = (lo..=hi).map(&mut light).collect();
        }
        if lo < row.lo {
            let mut front: Vec<Vec3> = (lo..row.lo).map(&mut light).collect();
            front.append(&mut row.samples);
            row.samples = front;
            row.lo = lo;
        }
        let have = row.lo + row.samples.len() as i64 - 1;
        if hi > have {
            row.samples.extend((have + 1..=hi).map(&mut light));
        }
        (&row.samples[(lo - row.lo) as usize..], lo)
    }
}

impl Coarse {
    /// Shades one span into `px`, lighting grid samples through `sc`.
    fn shade<P: Pixels>(&self, span: &Span, px: &mut P, sc: &mut CoarseScratch) {
        let w = span.len();
        if w == 0 {
            return;
        }
        let l = self.l as i64;
        let inv_l = 1.0 / self.l as f32;
        let (x0, y) = (span.x0 as i64, span.y as i64);
        let gy0 = y.div_euclid(l) * l;
        let fy = (y - gy0) as f32 * inv_l;
        let (lo, hi) = (x0.div_euclid(l), (x0 + w as i64 - 1).div_euclid(l) + 1);
        let top: Vec<Vec3> = sc.row(self, span, gy0, lo, hi).0[..(hi - lo + 1) as usize].to_vec();
        let bottom: Vec<Vec3> = if self.replicate {
            Vec::new()
        } else {
            sc.row(self, span, gy0 + l, lo, hi).0[..(hi - lo + 1) as usize].to_vec()
        };
        // Down each grid column first (the column's value on this row),
        // then across: the same bilinear value as across-then-down.
        let column: Vec<Vec3> = if self.replicate {
            top
        } else {
            top.iter()
                .zip(&bottom)
                .map(|(&t, &b)| t + (b - t) * fy)
                .collect()
        };
        for i in 0..w {
            if !px.test(i, span.depth_at(i)) {
                continue;
            }
            let x = x0 + i as i64;
            let k = (x.div_euclid(l) - lo) as usize;
            let levels = if self.replicate {
                column[k]
            } else {
                let fx = (x - (k as i64 + lo) * l) as f32 * inv_l;
                column[k] + (column[k + 1] - column[k]) * fx
            };
            px.put_levels(i, levels);
        }
    }
}

/// A [`Coarse`] method with its scratch, as a [`Shade`] method: the
/// reference's sinks ([`crate::pixels`]) written once for it too.
pub struct WithScratch<'a> {
    /// The method.
    pub method: &'a Coarse,
    /// Its grid rows.
    pub scratch: RefCell<&'a mut CoarseScratch>,
}

impl Shade for WithScratch<'_> {
    fn shade<P: Pixels>(&self, span: &Span, px: &mut P) {
        self.method.shade(span, px, &mut self.scratch.borrow_mut());
    }
}

impl SpanShader for Coarse {
    type Scratch = CoarseScratch;

    fn needs_depth_plane(&self) -> bool {
        self.lighting.is_local()
    }

    fn shade_span(&self, span: &Span, target: SpanTarget<'_>, sc: &mut CoarseScratch) {
        let m = WithScratch {
            method: self,
            scratch: RefCell::new(sc),
        };
        shade_target(&m, span, target);
    }
}

/// The float intensities of every pixel of `span` (no depth test), with
/// the scratch `sc` (shared across the spans of a triangle).
pub fn intensities(m: &Coarse, span: &Span, sc: &mut CoarseScratch) -> Vec<glam::DVec3> {
    let m = WithScratch {
        method: m,
        scratch: RefCell::new(sc),
    };
    crate::pixels::intensities(&m, span)
}
