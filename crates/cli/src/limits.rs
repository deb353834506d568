//! Limits checked before any work: the memory the image buffers need
//! against a budget, and `compare`'s methods against the backends that can
//! run them.

#[cfg(test)]
use segshade::Frame;
use segshade::{Backend, Variant};

/// The frame's bytes per pixel without and with intensities, as the library allocates them.
#[cfg(test)]
fn frame_bytes(intensity: bool) -> u64 {
    Frame::bytes_for(1, intensity)
}

/// Bytes per pixel `render` holds at once: the frame's colour and depth
/// and the PNG encoder's RGBA bytes.
pub const RENDER_BYTES_PER_PIXEL: u64 = 12;

/// Bytes per pixel `compare` holds at once: the ground truth with
/// intensities, the timed frame, and a captured frame with intensities.
pub const COMPARE_BYTES_PER_PIXEL: u64 = 48;

/// The share of physical memory the image buffers may take by default: one half.
pub const DEFAULT_SHARE: (u64, u64) = (1, 2);

/// The budget when physical memory cannot be read: 4 GiB.
pub const FALLBACK_BUDGET: u64 = 4 << 30;

/// Physical memory in bytes, from `MemTotal` in `/proc/meminfo`.
fn physical_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kib.checked_mul(1024)
}

/// The default budget ([`DEFAULT_SHARE`] of physical memory, else
/// [`FALLBACK_BUDGET`]) and how it was found.
fn default_budget() -> (u64, String) {
    match physical_memory() {
        Some(m) => (
            m / DEFAULT_SHARE.1 * DEFAULT_SHARE.0,
            format!("half of the machine's {} of memory", human(m)),
        ),
        None => (
            FALLBACK_BUDGET,
            "the fallback: physical memory could not be read".to_string(),
        ),
    }
}

/// `bytes` in binary units, for messages.
pub fn human(bytes: u64) -> String {
    let units = ["B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"];
    let mut v = bytes as f64;
    let mut u = 0;
    while v >= 1024.0 && u + 1 < units.len() {
        v /= 1024.0;
        u += 1;
    }
    if u == 0 {
        format!("{bytes} B")
    } else {
        format!("{v:.1} {}", units[u])
    }
}

/// Parses a byte count: digits with an optional suffix (K, M, G, T, with
/// `iB` or nothing for powers of 1024, `B` for powers of 1000); more than
/// zero, at most `u64::MAX`.
pub fn parse_bytes(s: &str) -> Result<u64, String> {
    let t = s.trim();
    let digits = t.find(|c: char| !c.is_ascii_digit()).unwrap_or(t.len());
    let (num, unit) = t.split_at(digits);
    let n: u64 = num
        .parse()
        .map_err(|_| format!("'{s}' is not a byte count (e.g. 512MiB, 2G, 1000000)"))?;
    let scale: u64 = match unit.trim() {
        "" | "B" => 1,
        "K" | "KiB" | "k" => 1 << 10,
        "M" | "MiB" => 1 << 20,
        "G" | "GiB" => 1 << 30,
        "T" | "TiB" => 1 << 40,
        "KB" | "kB" => 1_000,
        "MB" => 1_000_000,
        "GB" => 1_000_000_000,
        "TB" => 1_000_000_000_000,
        u => {
            return Err(format!(
                "unknown unit '{u}' in '{s}' (expected K, M, G, T, KiB…, KB…)"
            ));
        }
    };
    match n.checked_mul(scale) {
        Some(0) => Err(format!("memory budget '{s}' is zero")),
        Some(b) => Ok(b),
        None => Err(format!("'{s}' is more than {} bytes", u64::MAX)),
    }
}

/// Refuses an image whose buffers (`bytes_per_pixel` each) would not fit
/// `budget` (or the default budget), naming both in bytes.
pub fn check_memory(
    width: u32,
    height: u32,
    bytes_per_pixel: u64,
    budget: Option<u64>,
) -> Result<(), String> {
    let pixels = width as u64 * height as u64;
    let need = pixels.saturating_mul(bytes_per_pixel);
    let (budget, from) = match budget {
        Some(b) => (b, "--max-memory".to_string()),
        None => default_budget(),
    };
    if need > budget {
        return Err(format!(
            "a {width}×{height} image needs {need} bytes ({}) of buffers, more than the memory budget of {budget} bytes ({}; {from}); raise --max-memory or lower --size",
            human(need),
            human(budget)
        ));
    }
    Ok(())
}

/// Refuses, before any rendering, a method of `methods` that would give no
/// row on `backends`: `exact` on the SIMD backend alone, or a SIMD variant
/// (`hybrid:8@estimate`) without the SIMD backend.
pub fn check_rows(methods: &[Variant], backends: &[Backend]) -> Result<(), String> {
    for v in methods {
        let runs =
            |b: &Backend| b.supports(v.method) && (matches!(b, Backend::Simd(_)) || v.is_default());
        if backends.iter().any(runs) {
            continue;
        }
        let asked = backends
            .iter()
            .map(|b| b.name())
            .collect::<Vec<_>>()
            .join(",");
        let why = if !v.is_default() {
            "a SIMD variant runs on the simd backend only (add --backend simd)".to_string()
        } else {
            let on: Vec<&str> = Backend::ALL
                .iter()
                .filter(|b| b.supports(v.method))
                .map(|b| b.name())
                .collect();
            format!("{} runs on {} only", v.method, on.join(", "))
        };
        return Err(format!(
            "method {v} gives no row with --backend {asked}: {why}"
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_per_pixel_figures_cover_what_is_allocated() {
        assert!(RENDER_BYTES_PER_PIXEL >= frame_bytes(false) + 4);
        assert!(COMPARE_BYTES_PER_PIXEL >= 2 * frame_bytes(true) + frame_bytes(false));
    }

    #[test]
    fn byte_counts_parse_with_units() {
        assert_eq!(parse_bytes("1GiB"), Ok(1 << 30));
        assert_eq!(parse_bytes("1G"), Ok(1 << 30));
        assert_eq!(parse_bytes("512MiB"), Ok(512 << 20));
        assert_eq!(parse_bytes("2GB"), Ok(2_000_000_000));
        assert_eq!(parse_bytes("4096"), Ok(4096));
        for bad in ["", "0", "1.5G", "-1G", "1X", "99999999999999T"] {
            assert!(parse_bytes(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn the_budget_names_bytes_needed_and_allowed() {
        let e = check_memory(16384, 16384, RENDER_BYTES_PER_PIXEL, Some(1 << 30)).unwrap_err();
        assert!(
            e.contains("3221225472 bytes") && e.contains("1073741824 bytes"),
            "{e}"
        );
        assert!(check_memory(1024, 1024, COMPARE_BYTES_PER_PIXEL, Some(48 << 20)).is_ok());
        assert!(check_memory(1024, 1024, COMPARE_BYTES_PER_PIXEL, Some((48 << 20) - 1)).is_err());
        assert!(default_budget().0 > 0);
    }
}
