//! The stability atlas of segshade (docs/design.md §5, "where methods fail"): each
//! case is a scene built to make one method err — a highlight narrower than
//! a segment, opposite normals, a light grazing the surface, slivers,
//! creases, tiny and huge images, motion, Mach bands — rendered with every
//! method, scored against `exact`, and set beside what theory predicts.
//!
//! One command writes the page and its figures:
//!
//! ```text
//! cargo run --release -p segshade-atlas -- --out docs/stability --page docs/stability.md
//! ```
//!
//! The page's prose is `template/stability.md`; every number in it is a
//! `{{key}}` filled in by the case that measures it, so prose and figures
//! cannot drift apart. Each case module also exposes the measurement at a
//! small scale, which `tests/pins.rs` checks against its theory.
//!
//! This crate is tooling: it sits beside the facade and is never in a
//! render's path.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod cases;
pub mod measure;
pub mod plot;

/// Images, error maps and their colour bars: the facade's, shared with the report.
pub use segshade::image;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use image::Rgba;
use measure::Run;
use segshade::{Backend, Method};

/// Where the figures go and the numbers collected for the page.
pub struct Atlas {
    /// The directory of the figures.
    pub out: PathBuf,
    /// How the page refers to `out` (its directory name: the page lies beside it).
    pub link: String,
    values: BTreeMap<String, String>,
    /// Bytes of figures written so far.
    pub bytes: u64,
}

impl Atlas {
    /// An atlas writing its figures into `out` (created if missing).
    pub fn new(out: &Path) -> Result<Atlas, String> {
        std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
        let link = out
            .file_name()
            .map_or_else(|| ".".into(), |n| n.to_string_lossy().into_owned());
        Ok(Atlas {
            out: out.to_path_buf(),
            link,
            values: BTreeMap::new(),
            bytes: 0,
        })
    }

    /// Sets the page's `{{key}}` to `value`; a key is set once.
    pub fn set(&mut self, key: &str, value: impl Into<String>) {
        let old = self.values.insert(key.to_string(), value.into());
        assert!(old.is_none(), "page key {key} set twice");
    }

    /// Writes `img` as `name` (a PNG file) and returns its markdown image.
    pub fn png(&mut self, name: &str, img: &Rgba, alt: &str) -> Result<String, String> {
        let path = self.out.join(name);
        img.write_png(&path)?;
        self.bytes += std::fs::metadata(&path).map_or(0, |m| m.len());
        Ok(format!("![{alt}]({}/{name})", self.link))
    }

    /// The path of a figure `name`, and how the page links to it; counts
    /// its size once written ([`Atlas::written`]).
    pub fn path(&self, name: &str) -> (PathBuf, String) {
        (self.out.join(name), format!("{}/{name}", self.link))
    }

    /// Counts the size of a figure written through [`Atlas::path`].
    pub fn written(&mut self, path: &Path) {
        self.bytes += std::fs::metadata(path).map_or(0, |m| m.len());
    }

    /// A gallery: for each scalar run, its render and its error map against
    /// `exact` (scale `scale` levels, see [`image::error_map`]), each cut to
    /// `crop` (`x, y, w, h`) and enlarged `zoom` times, as a markdown table.
    /// Each error map carries its colour bar ([`image::with_colour_bar`]).
    pub fn gallery(
        &mut self,
        case: &str,
        runs: &[Run],
        scale: f64,
        crop: Option<(u32, u32, u32, u32)>,
        zoom: u32,
    ) -> Result<String, String> {
        let truth = measure::truth(runs).clone();
        let shown: Vec<&Run> = runs
            .iter()
            .filter(|r| r.backend == Backend::Scalar)
            .collect();
        let cut = |img: Rgba| {
            let img = match crop {
                Some((x, y, w, h)) => img.crop(x, y, w, h),
                None => img,
            };
            if zoom > 1 { img.enlarge(zoom) } else { img }
        };
        let (mut head, mut rule, mut renders, mut maps) = (
            String::from("|"),
            String::from("|"),
            String::from("|"),
            String::from("|"),
        );
        for r in shown {
            let name = file_name(r.method);
            head += &format!(" {} |", r.method);
            rule += "---|";
            let img = cut(Rgba::from_frame(&r.frame));
            renders += &format!(
                " {} |",
                self.png(
                    &format!("{case}-{name}.png"),
                    &img,
                    &format!("{case} {}", r.method)
                )?
            );
            if r.method == Method::Exact {
                maps += " (reference) |";
            } else {
                let img =
                    image::with_colour_bar(&cut(image::error_map(&r.frame, &truth, scale)), scale);
                maps += &format!(
                    " {} |",
                    self.png(
                        &format!("{case}-{name}-error.png"),
                        &img,
                        &format!("{case} {} error", r.method)
                    )?
                );
            }
        }
        Ok(format!("{head}\n{rule}\n{renders}\n{maps}\n"))
    }

    /// Every key and value set so far, for a look at one case's numbers.
    pub fn dump(&self) -> String {
        self.values
            .iter()
            .map(|(k, v)| format!("== {k}\n{v}\n"))
            .collect()
    }

    /// Fills every `{{key}}` of `template`; fails on a key never set or a
    /// value never used.
    pub fn fill(&self, template: &str) -> Result<String, String> {
        let mut out = String::with_capacity(template.len() * 2);
        let mut used = std::collections::BTreeSet::new();
        let mut rest = template;
        while let Some(start) = rest.find("{{") {
            out.push_str(&rest[..start]);
            let end = rest[start..]
                .find("}}")
                .ok_or_else(|| "an unclosed {{ in the template".to_string())?;
            let key = &rest[start + 2..start + end];
            let value = self
                .values
                .get(key)
                .ok_or_else(|| format!("the template's {{{{{key}}}}} is never set"))?;
            out.push_str(value);
            used.insert(key.to_string());
            rest = &rest[start + end + 2..];
        }
        out.push_str(rest);
        if let Some(k) = self.values.keys().find(|k| !used.contains(*k)) {
            return Err(format!("{{{{{k}}}}} is set but the template never uses it"));
        }
        Ok(out)
    }
}

/// A method's name as a file name (`hybrid:8` → `hybrid8`).
pub fn file_name(m: Method) -> String {
    m.to_string().replace(':', "")
}

/// A method's label in a table: `hybrid:8` on the scalar backend,
/// `hybrid:8/simd` on another.
pub fn label(m: Method, b: Backend) -> String {
    match b {
        Backend::Scalar => m.to_string(),
        b => format!("{m}/{b}"),
    }
}

/// Formats `v` with `digits` decimals, or as `NaN`/`inf`.
pub fn num(v: f64, digits: usize) -> String {
    if v.is_finite() {
        format!("{v:.digits$}")
    } else {
        format!("{v}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fill_replaces_keys_and_rejects_strays() {
        let dir = std::env::temp_dir().join(format!("segshade-atlas-fill-{}", std::process::id()));
        let mut a = Atlas::new(&dir).unwrap();
        a.set("x", "1");
        assert_eq!(a.fill("a {{x}} b").unwrap(), "a 1 b");
        assert!(a.fill("{{y}}").is_err());
        assert!(a.fill("no keys").is_err(), "x is never used");
        let _ = std::fs::remove_dir_all(dir);
    }
}
