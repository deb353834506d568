//! The shading methods and their names.

use std::fmt;
use std::str::FromStr;

/// A shading method (docs/design.md §4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Method {
    /// Per-pixel Phong in `f64`: the ground truth (scalar only).
    Exact,
    /// Classic per-pixel Phong in `f32`.
    Phong,
    /// Lighting at the vertices, linear interpolation.
    Gouraud,
    /// The paper's method: Phong at the ends of segments of `L ≥ 1` pixels, Gouraud between.
    Hybrid(u32),
    /// Phong at the ends of the hybrid's segments of `L ≥ 1` pixels, with
    /// the intensity's analytic slope there; cubic Hermite interpolation between.
    Hermite(u32),
    /// 2-D coarse shading: Phong at the screen grid of spacing `L ≥ 1`
    /// (pixel centres with `x ≡ y ≡ 0 mod L`) on each triangle's plane,
    /// bilinear interpolation between the four samples around each pixel.
    Coarse(u32),
    /// [`Method::Coarse`] without the interpolation: each pixel copies its
    /// grid cell's top-left sample, as hardware variable-rate shading does
    /// (`coarse:L@replicate`).
    CoarseReplicate(u32),
    /// The hybrid method with error-bounded segments: per span, segments as
    /// long as a derived bound keeps the linear interpolation within `T`
    /// 8-bit levels, `T` in hundredths of a level (`adaptive:0.5` is
    /// `Adaptive(50)`; `adaptive` alone is [`DEFAULT_BUDGET`], half a level,
    /// for an 8-bit result within 1 level of exact).
    Adaptive(u32),
    /// Constant colour with the same coverage and depth test: the floor.
    Flat,
    /// Bishop & Weimer's fast Phong (SIGGRAPH '86): `N̂·L` and `N̂·H`
    /// expanded to second order along each span, by forward differences
    /// (scalar only).
    Taylor,
    /// The whole pipeline with a shader that writes nothing: the frame's
    /// fixed cost (clearing, transform, setup, span generation), to set
    /// every other method against. Its frames stay empty, so it has no error.
    Null,
    /// No pipeline at all: the frame's memory traffic alone — clearing what
    /// the pipeline clears plus a depth-tested constant write of the pixels
    /// the scene covers, band by band in the pipeline's order and with its
    /// threads (coverage found once, untimed; [`crate::floor`]).
    /// The floor every frame is set against; it has no error either.
    Floor,
    /// [`Method::Floor`] written as the pipeline's own spans instead of runs
    /// of covered pixels (`floor@spans`): the same pixels, colour and depth,
    /// one depth-tested constant write a span as the rasterizer produces
    /// them, in its triangle order within each strip of
    /// [`STRIP`](segshade_raster::STRIP) rows. Its distance from
    /// [`Method::Floor`] is what the spans' count and order cost the memory
    /// traffic alone, with no transform, setup or shading.
    FloorSpans,
}

impl Method {
    /// Whether the method's derivation assumes a constant `L` and `H` (a
    /// directional light and an infinite viewer): adaptive's error bound,
    /// Hermite's analytic slope and Taylor's expansion. Such a method
    /// refuses a local lighting
    /// ([`RenderError::Lighting`](crate::RenderError::Lighting)) rather than
    /// shade it as if it were directional.
    pub fn needs_constant_light(self) -> bool {
        matches!(
            self,
            Method::Adaptive(_) | Method::Hermite(_) | Method::Taylor
        )
    }

    /// Whether the method's frames are lit (and so have an error against
    /// exact): every method but [`Method::Null`] and the floors.
    pub fn is_lit(self) -> bool {
        !matches!(self, Method::Null | Method::Floor | Method::FloorSpans)
    }

    /// The segment length of a hybrid or Hermite method, the grid spacing
    /// of a coarse one.
    pub fn segment(self) -> Option<u32> {
        match self {
            Method::Hybrid(l)
            | Method::Hermite(l)
            | Method::Coarse(l)
            | Method::CoarseReplicate(l) => Some(l),
            _ => None,
        }
    }

    /// Which of the SIMD variant's choices the method's SIMD twin makes:
    /// `[rsqrt, batch, strategy]` — the reciprocal square root
    /// (`estimate|newton|sqrt|rsqrt14`) where it normalises normals, the
    /// lanes per lighting batch (`b4|b8|b16`) and which endpoints share a
    /// batch (`span|triangle`). A variant that sets a choice the method
    /// does not make is refused when it is parsed ([`Variant`](crate::Variant)),
    /// rather than printed as if it had been honoured.
    pub fn variant_choices(self) -> [bool; 3] {
        match self {
            Method::Hybrid(_) | Method::Adaptive(_) => [true, true, true],
            Method::Phong => [true, true, false],
            Method::Hermite(_) | Method::Coarse(_) | Method::CoarseReplicate(_) => {
                [true, false, false]
            }
            Method::Exact
            | Method::Gouraud
            | Method::Flat
            | Method::Taylor
            | Method::Null
            | Method::Floor
            | Method::FloorSpans => [false, false, false],
        }
    }

    /// The interpolation budget of an adaptive method, in hundredths of an
    /// 8-bit level.
    pub fn budget(self) -> Option<u32> {
        match self {
            Method::Adaptive(t) => Some(t),
            _ => None,
        }
    }

    /// The method's name without its parameter (`hybrid` for `hybrid:8`,
    /// `coarse@replicate` for `coarse:4@replicate`).
    pub fn family(self) -> &'static str {
        match self {
            Method::Exact => "exact",
            Method::Phong => "phong",
            Method::Gouraud => "gouraud",
            Method::Hybrid(_) => "hybrid",
            Method::Hermite(_) => "hermite",
            Method::Coarse(_) => "coarse",
            Method::CoarseReplicate(_) => "coarse@replicate",
            Method::Adaptive(_) => "adaptive",
            Method::Flat => "flat",
            Method::Taylor => "taylor",
            Method::Null => "null",
            Method::Floor => "floor",
            Method::FloorSpans => "floor@spans",
        }
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Method::Hybrid(l) => write!(f, "hybrid:{l}"),
            Method::Hermite(l) => write!(f, "hermite:{l}"),
            Method::Coarse(l) => write!(f, "coarse:{l}"),
            Method::CoarseReplicate(l) => write!(f, "coarse:{l}@replicate"),
            Method::Adaptive(DEFAULT_BUDGET) => f.write_str("adaptive"),
            Method::Adaptive(t) => write!(f, "adaptive:{}", Levels(*t)),
            m => f.write_str(m.family()),
        }
    }
}

/// Hundredths of a level written as a decimal: `50` → `0.5`, `400` → `4`,
/// `125` → `1.25`.
struct Levels(u32);

impl fmt::Display for Levels {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (i, c) = (self.0 / 100, self.0 % 100);
        match c {
            0 => write!(f, "{i}"),
            c if c % 10 == 0 => write!(f, "{i}.{}", c / 10),
            c => write!(f, "{i}.{c:02}"),
        }
    }
}

/// The default budget of [`Method::Adaptive`]: half a level
/// (docs/method.md §3.10).
pub const DEFAULT_BUDGET: u32 = segshade_reference::adaptive::DEFAULT_BUDGET;

/// The largest budget accepted, in hundredths: 255 levels, the whole range.
pub const MAX_BUDGET: u32 = 25500;

/// Parses a budget in levels (`0.5`, `4`, `1.25`: digits with at most two
/// decimals) into hundredths of a level, in `1..=MAX_BUDGET`.
fn parse_budget(t: &str) -> Option<u32> {
    let (int, frac) = t.split_once('.').unwrap_or((t, ""));
    let digits = |s: &str| s.bytes().all(|b| b.is_ascii_digit());
    if int.is_empty() || int.len() > 5 || frac.len() > 2 || !digits(int) || !digits(frac) {
        return None;
    }
    if t.ends_with('.') {
        return None;
    }
    let cents = format!("{frac:0<2}").parse::<u32>().ok()?;
    let v = int.parse::<u32>().ok()? * 100 + cents;
    (1..=MAX_BUDGET).contains(&v).then_some(v)
}

/// Why a method name was not understood.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ParseMethodError(pub String);

impl fmt::Display for ParseMethodError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ParseMethodError {}

/// The longest segment accepted: longer ones are allowed by the method but
/// make no sense on images of at most 2^16 pixels a row.
pub const MAX_SEGMENT: u32 = 1 << 16;

impl FromStr for Method {
    type Err = ParseMethodError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let err = |m: String| Err(ParseMethodError(m));
        match s {
            "exact" => Ok(Method::Exact),
            "phong" => Ok(Method::Phong),
            "gouraud" => Ok(Method::Gouraud),
            "flat" => Ok(Method::Flat),
            "taylor" => Ok(Method::Taylor),
            "null" => Ok(Method::Null),
            "floor" => Ok(Method::Floor),
            "floor@spans" => Ok(Method::FloorSpans),
            "adaptive" => Ok(Method::Adaptive(DEFAULT_BUDGET)),
            _ if s.starts_with("adaptive:") => match parse_budget(&s["adaptive:".len()..]) {
                Some(t) => Ok(Method::Adaptive(t)),
                None => err(format!(
                    "bad budget in '{s}' (expected levels from 0.01 to 255 with at most two decimals, e.g. adaptive:0.5 or adaptive:4)"
                )),
            },
            _ => {
                let (name, param) = s.split_once(':').unwrap_or((s, ""));
                let (param, replicate) = match param.strip_suffix("@replicate") {
                    Some(p) if name == "coarse" => (p, true),
                    _ => (param, false),
                };
                let make: fn(u32) -> Method = match (name, replicate) {
                    ("hybrid", _) => Method::Hybrid,
                    ("hermite", _) => Method::Hermite,
                    ("coarse", false) => Method::Coarse,
                    ("coarse", true) => Method::CoarseReplicate,
                    _ => {
                        return err(format!(
                            "unknown method '{s}' (expected exact, phong, gouraud, taylor, flat, null, floor, floor@spans, hybrid:L, adaptive, adaptive:T, hermite:L, coarse:L or coarse:L@replicate)"
                        ));
                    }
                };
                match param.parse::<u32>() {
                    Ok(l) if (1..=MAX_SEGMENT).contains(&l) => Ok(make(l)),
                    Ok(l) => err(format!(
                        "segment length {l} in '{s}' is outside 1..={MAX_SEGMENT}"
                    )),
                    Err(_) => err(format!(
                        "bad segment length in '{s}' (expected e.g. {name}:8)"
                    )),
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_new_methods_round_trip_and_bad_names_say_why() {
        for m in [
            Method::Hermite(32),
            Method::Coarse(4),
            Method::CoarseReplicate(4),
            Method::Hybrid(8),
            Method::Floor,
            Method::FloorSpans,
        ] {
            assert_eq!(m.to_string().parse::<Method>(), Ok(m), "{m}");
        }
        assert!(!Method::FloorSpans.is_lit());
        let e = "floor@runs".parse::<Method>().unwrap_err().0;
        assert!(e.contains("floor@spans"), "{e}");
        assert_eq!("coarse:4@replicate".parse(), Ok(Method::CoarseReplicate(4)));
        let e = "hermite:0".parse::<Method>().unwrap_err().0;
        assert!(e.contains("outside"), "{e}");
        let e = "coarse:x".parse::<Method>().unwrap_err().0;
        assert!(e.contains("coarse:8"), "{e}");
        let e = "hybrid:4@replicate".parse::<Method>().unwrap_err().0;
        assert!(e.contains("bad segment length"), "{e}");
        let e = "cubic:4".parse::<Method>().unwrap_err().0;
        assert!(e.contains("hermite:L"), "{e}");
    }

    #[test]
    fn adaptive_budgets_round_trip_and_bad_ones_are_refused() {
        for (s, t) in [
            ("adaptive", 50),
            ("adaptive:0.5", 50),
            ("adaptive:0.50", 50),
            ("adaptive:4", 400),
            ("adaptive:4.0", 400),
            ("adaptive:1.25", 125),
            ("adaptive:0.01", 1),
            ("adaptive:255", 25500),
            ("adaptive:007", 700),
        ] {
            let m: Method = s.parse().unwrap();
            assert_eq!(m, Method::Adaptive(t), "{s}");
            assert_eq!(m.to_string().parse::<Method>().unwrap(), m, "{s}");
        }
        assert_eq!(Method::Adaptive(50).to_string(), "adaptive");
        assert_eq!(Method::Adaptive(400).to_string(), "adaptive:4");
        assert_eq!(Method::Adaptive(125).to_string(), "adaptive:1.25");
        assert_eq!(Method::Adaptive(10).to_string(), "adaptive:0.1");
        assert_eq!(Method::Adaptive(7).to_string(), "adaptive:0.07");
        for t in 1..=MAX_BUDGET {
            let m = Method::Adaptive(t);
            assert_eq!(m.to_string().parse::<Method>(), Ok(m));
        }
        for bad in [
            "adaptive:",
            "adaptive:0",
            "adaptive:0.00",
            "adaptive:-1",
            "adaptive:0.125",
            "adaptive:1e2",
            "adaptive:nan",
            "adaptive:inf",
            "adaptive:.5",
            "adaptive:5.",
            "adaptive:255.01",
            "adaptive:1 ",
            "adaptive:+1",
            "adaptive:999999",
        ] {
            let e = bad.parse::<Method>().unwrap_err();
            assert!(e.0.contains("bad budget"), "{bad}: {e}");
        }
    }
}
