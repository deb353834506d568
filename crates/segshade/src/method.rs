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
    /// the scene covers (coverage found once, untimed; [`crate::floor`]).
    /// The floor every frame is set against; it has no error either.
    Floor,
}

impl Method {
    /// Whether the method's frames are lit (and so have an error against
    /// exact): every method but [`Method::Null`] and [`Method::Floor`].
    pub fn is_lit(self) -> bool {
        !matches!(self, Method::Null | Method::Floor)
    }

    /// The segment length of a hybrid method.
    pub fn segment(self) -> Option<u32> {
        match self {
            Method::Hybrid(l) => Some(l),
            _ => None,
        }
    }

    /// The method's name without its parameter (`hybrid` for `hybrid:8`).
    pub fn family(self) -> &'static str {
        match self {
            Method::Exact => "exact",
            Method::Phong => "phong",
            Method::Gouraud => "gouraud",
            Method::Hybrid(_) => "hybrid",
            Method::Flat => "flat",
            Method::Taylor => "taylor",
            Method::Null => "null",
            Method::Floor => "floor",
        }
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Method::Hybrid(l) => write!(f, "hybrid:{l}"),
            m => f.write_str(m.family()),
        }
    }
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
            _ => match s.strip_prefix("hybrid:") {
                Some(l) => match l.parse::<u32>() {
                    Ok(l) if (1..=MAX_SEGMENT).contains(&l) => Ok(Method::Hybrid(l)),
                    Ok(l) => err(format!(
                        "segment length {l} in '{s}' is outside 1..={MAX_SEGMENT}"
                    )),
                    Err(_) => err(format!(
                        "bad segment length in '{s}' (expected e.g. hybrid:8)"
                    )),
                },
                None => err(format!(
                    "unknown method '{s}' (expected exact, phong, gouraud, taylor, flat, null, floor or hybrid:L)"
                )),
            },
        }
    }
}
