//! PNG output that never leaves a partial file behind.

use std::io::BufWriter;
use std::path::Path;

use segshade::Frame;

/// Writes `frame` as an 8-bit RGBA PNG: first to a temporary file beside
/// `path`, then renamed into place, so a failure leaves no partial PNG.
pub fn write_png(path: &Path, frame: &Frame) -> Result<(), String> {
    let fail = |what: &str, e: &dyn std::fmt::Display| format!("{}: {what}: {e}", path.display());
    let name = path
        .file_name()
        .ok_or_else(|| format!("{}: not a file name", path.display()))?;
    let tmp = path.with_file_name(format!(".{}.tmp", name.to_string_lossy()));
    let result = (|| {
        let file = std::fs::File::create(&tmp).map_err(|e| fail("cannot create", &e))?;
        let mut enc = png::Encoder::new(BufWriter::new(file), frame.width, frame.height);
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header().map_err(|e| fail("cannot write", &e))?;
        let bytes = frame
            .try_rgba8()
            .map_err(|e| fail("cannot allocate the image's bytes", &e))?;
        w.write_image_data(&bytes)
            .map_err(|e| fail("cannot write", &e))?;
        w.finish().map_err(|e| fail("cannot write", &e))?;
        std::fs::rename(&tmp, path).map_err(|e| fail("cannot rename into place", &e))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}
