//! The backends, and a method spelled with its SIMD variant.

use std::fmt;
use std::str::FromStr;

use crate::{Method, ParseMethodError, ParseOptionsError, SimdOptions};

/// Which implementation of a method runs: the scalar reference, or the SIMD
/// twin in one of its variants (reciprocal square root, endpoint batch
/// width and batching strategy: [`SimdOptions`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Backend {
    /// The scalar reference (`segshade-reference`), the executable spec.
    Scalar,
    /// The SIMD twin (`segshade-simd`, on `wide`) in a variant: every method
    /// but `exact`.
    Simd(SimdOptions),
}

impl Backend {
    /// The SIMD backend in its default variant.
    pub const SIMD: Backend = Backend::Simd(SimdOptions::DEFAULT);

    /// All backends, the SIMD one in its default variant.
    pub const ALL: [Backend; 2] = [Backend::Scalar, Backend::SIMD];

    /// The backend's name (`scalar`, `simd`), without its variant.
    pub fn name(self) -> &'static str {
        match self {
            Backend::Scalar => "scalar",
            Backend::Simd(_) => "simd",
        }
    }

    /// Whether this backend implements `method`.
    pub fn supports(self, method: Method) -> bool {
        match self {
            Backend::Scalar => true,
            Backend::Simd(_) => method != Method::Exact,
        }
    }

    /// The SIMD variant, `None` for the scalar backend.
    pub fn simd(self) -> Option<SimdOptions> {
        match self {
            Backend::Scalar => None,
            Backend::Simd(o) => Some(o),
        }
    }

    /// This backend in the SIMD variant `options`: the SIMD backend takes
    /// it, the scalar backend (which has no variants) stays itself.
    pub fn with_simd(self, options: SimdOptions) -> Backend {
        match self {
            Backend::Scalar => Backend::Scalar,
            Backend::Simd(_) => Backend::Simd(options),
        }
    }
}

impl fmt::Display for Backend {
    /// The name alone: the variant is spelled with the method ([`Variant`]).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Backend {
    type Err = ParseMethodError;
    /// `scalar`, or `simd` in its default variant.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "scalar" => Ok(Backend::Scalar),
            "simd" => Ok(Backend::SIMD),
            _ => Err(ParseMethodError(format!(
                "unknown backend '{s}' (expected scalar or simd)"
            ))),
        }
    }
}

/// A method with a SIMD variant, spelled `METHOD[@VARIANT]`: `hybrid:8`
/// (the default variant), `hybrid:8@b4+span+estimate`, `phong@sqrt`. The
/// variant's tokens are [`SimdOptions`]'s (`estimate|newton|sqrt`,
/// `b4|b8|b16`, `span|triangle`, any order, `+`-separated; `exact`, the
/// former spelling of `sqrt`, is still read: [`RENAMED_TOKENS`](crate::RENAMED_TOKENS)).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Variant {
    /// The method.
    pub method: Method,
    /// The SIMD variant (the scalar backend has none).
    pub simd: SimdOptions,
}

impl Variant {
    /// Whether the variant is the SIMD default (that of [`Backend::SIMD`]).
    pub fn is_default(&self) -> bool {
        self.simd == SimdOptions::default()
    }

    /// `backend` in this variant ([`Backend::with_simd`]): what to render
    /// the variant's method on.
    pub fn on(&self, backend: Backend) -> Backend {
        backend.with_simd(self.simd)
    }
}

impl From<Method> for Variant {
    fn from(method: Method) -> Variant {
        Variant {
            method,
            simd: SimdOptions::default(),
        }
    }
}

impl fmt::Display for Variant {
    /// The method alone for the default variant, else `METHOD@VARIANT`
    /// (`coarse:4@replicate+b4+…` for a method spelled with `@` already).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_default() {
            write!(f, "{}", self.method)
        } else if matches!(self.method, Method::CoarseReplicate(_) | Method::FloorSpans) {
            write!(f, "{}+{}", self.method, self.simd)
        } else {
            write!(f, "{}@{}", self.method, self.simd)
        }
    }
}

impl FromStr for Variant {
    type Err = ParseMethodError;
    /// `METHOD[@VARIANT]`; `coarse:L@replicate` and `floor@spans` are
    /// methods of their own, so their `replicate` and `spans` tokens stay
    /// with the method (`coarse:4@replicate+b4` is the method
    /// `coarse:4@replicate` in the variant `b4`).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let (m, v) = s.split_once('@').unwrap_or((s, ""));
        let tokens: Vec<&str> = v.split('+').collect();
        let own = match m {
            "floor" => "spans",
            _ if m.starts_with("coarse:") => "replicate",
            _ => "",
        };
        let (m, v) = match tokens.iter().position(|&t| !own.is_empty() && t == own) {
            Some(i) => {
                let rest: Vec<&str> = tokens
                    .iter()
                    .enumerate()
                    .filter(|&(j, _)| j != i)
                    .map(|(_, t)| *t)
                    .collect();
                (format!("{m}@{own}"), rest.join("+"))
            }
            _ => (m.to_string(), v.to_string()),
        };
        let method: Method = m.parse()?;
        if method == Method::Floor && !v.is_empty() {
            return Err(ParseMethodError(format!(
                "`{s}`: floor takes no SIMD variant (floor@spans is the floor written as the pipeline's spans)"
            )));
        }
        let simd: SimdOptions = v.parse().map_err(|e: ParseOptionsError| {
            let own = if tokens.contains(&"spans") {
                " (spans belongs to floor@spans alone)"
            } else {
                ""
            };
            ParseMethodError(format!("`{s}`: {}{own}", e.0))
        })?;
        let d = SimdOptions::default();
        let [rsqrt, batch, strategy] = method.variant_choices();
        let unused = [
            (!rsqrt && simd.rsqrt != d.rsqrt, "reciprocal square root"),
            (!batch && simd.batch != d.batch, "batch width"),
            (
                !strategy && simd.strategy != d.strategy,
                "batching strategy",
            ),
        ];
        if let Some((_, what)) = unused.iter().find(|u| u.0) {
            return Err(ParseMethodError(format!(
                "`{s}`: {method} has no {what} to choose; its SIMD variant takes {}",
                match [rsqrt, batch, strategy] {
                    [true, true, true] => "estimate|newton|sqrt, b4|b8|b16 and span|triangle",
                    [true, true, false] => "estimate|newton|sqrt and b4|b8|b16",
                    [true, false, false] => "estimate|newton|sqrt only",
                    _ => "no tokens",
                }
            )));
        }
        Ok(Variant { method, simd })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_variant_is_an_option_of_the_simd_backend_only() {
        let v: Variant = "hybrid:8@b4+estimate".parse().unwrap();
        assert!(!v.is_default());
        assert_eq!(v.on(Backend::Scalar), Backend::Scalar);
        assert_eq!(v.on(Backend::SIMD), Backend::Simd(v.simd));
        assert_eq!(v.on(Backend::SIMD).simd(), Some(v.simd));
        assert_eq!(Backend::Scalar.simd(), None);
        assert_eq!(Backend::SIMD.simd(), Some(SimdOptions::default()));
        assert_eq!("simd".parse::<Backend>().unwrap(), Backend::SIMD);
        // The name is the backend's; the variant is spelled with the method.
        assert_eq!(Backend::Simd(v.simd).to_string(), "simd");
        assert_eq!(v.to_string(), "hybrid:8@b4+triangle+estimate");
    }

    #[test]
    fn a_choice_the_method_does_not_make_is_refused() {
        for ok in [
            "phong@b16",
            "phong@b4+estimate",
            "hybrid:8@b16+span",
            "adaptive@span",
            "hermite:32@sqrt",
            "coarse:4@replicate+estimate",
            "gouraud@b8",
            "taylor@newton+triangle",
        ] {
            assert!(ok.parse::<Variant>().is_ok(), "{ok}");
        }
        for (bad, what) in [
            ("phong@span", "batching strategy"),
            ("hermite:32@b16", "batch width"),
            ("coarse:4@replicate+b4", "batch width"),
            ("gouraud@estimate", "reciprocal square root"),
            ("flat@b16", "batch width"),
            ("taylor@sqrt", "reciprocal square root"),
            ("null@span", "batching strategy"),
        ] {
            let e = bad.parse::<Variant>().unwrap_err().0;
            assert!(e.contains(what) && e.contains(bad), "{bad}: {e}");
        }
    }

    #[test]
    fn replicate_belongs_to_the_method() {
        let v: Variant = "coarse:4@replicate".parse().unwrap();
        assert_eq!(v.method, Method::CoarseReplicate(4));
        assert!(v.is_default());
        assert_eq!(v.to_string(), "coarse:4@replicate");
        let v: Variant = "coarse:4@estimate+replicate".parse().unwrap();
        assert_eq!(v.method, Method::CoarseReplicate(4));
        assert_eq!(v.simd.rsqrt, crate::Rsqrt::Estimate);
        assert_eq!(v.to_string().parse::<Variant>(), Ok(v));
        assert!("hybrid:4@replicate".parse::<Variant>().is_err());
        let v: Variant = "floor@spans".parse().unwrap();
        assert_eq!(v.method, Method::FloorSpans);
        assert_eq!(v.to_string(), "floor@spans");
        let v: Variant = "hybrid:8".parse().unwrap();
        assert_eq!((v.method, v.is_default()), (Method::Hybrid(8), true));
        let e = "floor@spans+estimate".parse::<Variant>().unwrap_err().0;
        assert!(e.contains("no reciprocal square root"), "{e}");
        let e = "null@spans".parse::<Variant>().unwrap_err().0;
        assert!(
            e.contains("`null@spans`") && e.contains("floor@spans alone"),
            "{e}"
        );
        for bad in ["floor@replicate", "floor@span", "floor@x", "floor@estimate"] {
            let e = bad.parse::<Variant>().unwrap_err().0;
            assert!(e.contains("floor takes no SIMD variant"), "{bad}: {e}");
        }
    }
}
