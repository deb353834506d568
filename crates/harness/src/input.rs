//! Arbitrary bytes to values, biased toward the ones that break renderers.
//!
//! A fuzzer mutates bytes; raw `f32` bit patterns almost never land on an
//! exact zero, a shared vertex or a pixel centre. So a value is read as one
//! tag byte: a few tags pick a special value (NaN, ±inf, ±0, extremes,
//! denormals, the guard band's edge), most pick a point of a quarter-pixel
//! grid over a small image (coincident vertices, flat tops, centres on
//! edges), and the rest read four raw bytes. Past the end of the data every
//! read returns zero, so any prefix is a valid input.

use glam::Vec3;

/// Values that exercise every special case of the pipeline.
pub const SPECIALS: [f32; 16] = [
    0.0, // first, so that reading past the end gives 0
    f32::NAN,
    f32::INFINITY,
    f32::NEG_INFINITY,
    -0.0,
    f32::MAX,
    f32::MIN,
    f32::MIN_POSITIVE,
    1e-45, // the smallest denormal
    -1e-45,
    1e30,
    -1e30,
    1e-30,
    0.5,
    -1.0,
    // Just past the rasterizer's guard band (2^19 pixels).
    524_289.0,
];

/// Tags below this pick [`SPECIALS`]; up to [`RAW_TAG`] a grid point.
const GRID_TAG: u8 = SPECIALS.len() as u8;
/// Tags from this one on read a raw `f32`.
const RAW_TAG: u8 = 240;

/// A cursor over fuzz input.
#[derive(Clone, Debug)]
pub struct Bytes<'a> {
    data: &'a [u8],
}

impl<'a> Bytes<'a> {
    /// Reads from `data`.
    pub fn new(data: &'a [u8]) -> Bytes<'a> {
        Bytes { data }
    }

    /// Whether every byte has been read.
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// The next byte (0 past the end).
    pub fn u8(&mut self) -> u8 {
        match self.data.split_first() {
            Some((&b, rest)) => {
                self.data = rest;
                b
            }
            None => 0,
        }
    }

    /// A value from `0..n` (`n ≥ 1`), from one byte.
    pub fn below(&mut self, n: usize) -> usize {
        self.u8() as usize % n.max(1)
    }

    /// A tagged `f32` (see the module docs): special, grid (−8 to 48 in
    /// quarter steps) or raw.
    pub fn f32(&mut self) -> f32 {
        let tag = self.u8();
        if tag < GRID_TAG {
            SPECIALS[tag as usize]
        } else if tag < RAW_TAG {
            (tag - GRID_TAG) as f32 * 0.25 - 8.0
        } else {
            f32::from_le_bytes([self.u8(), self.u8(), self.u8(), self.u8()])
        }
    }

    /// Three tagged `f32`s.
    pub fn vec3(&mut self) -> Vec3 {
        Vec3::new(self.f32(), self.f32(), self.f32())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tags_decode_as_documented_and_the_end_reads_zero() {
        let mut b = Bytes::new(&[1, 0, 16, 48, 239, 240, 0, 0, 128, 63]);
        assert!(b.f32().is_nan());
        assert_eq!(b.f32(), 0.0);
        assert_eq!(b.f32(), -8.0);
        assert_eq!(b.f32(), 0.0);
        assert_eq!(b.f32(), 47.75);
        assert_eq!(b.f32(), 1.0);
        assert!(b.is_empty());
        assert_eq!((b.u8(), b.f32(), b.below(7)), (0, 0.0, 0));
    }
}
