//! OBJ loading through `tobj`, made safe for untrusted files.
//!
//! `tobj` 4.0.5 panics or overflows on some inputs (docs/design.md §8): MTL lines with
//! too few numbers, `reorder_data` on plain files, relative indices before the
//! start. It also fails, with no line number, on statements it cannot use
//! (`v` with `w = 0`, a one-number `vt`, vertex colours on only some vertices,
//! `usemtl` with no name), and it turns polylines of three or more vertices
//! into faces. So every line is first validated here — which lets errors
//! name the line — and `tobj` is given a copy, line for line, holding only
//! what it handles safely: materials (which the scene model does not have),
//! polylines and points become empty lines, vertex colours are cut.
//! `reorder_data` stays off and the call into `tobj` sits behind a panic
//! boundary all the same. Faces are triangulated (fans) with a single index
//! per vertex. Given `vn` normals are used as they are; otherwise normals come
//! from the paper's step 2.

use std::path::{Path, PathBuf};

use glam::Vec3;

use crate::{Mesh, MeshError};

/// What went wrong loading an OBJ file.
#[derive(Debug)]
pub struct ObjError {
    /// The file (or the name given to a buffer).
    pub file: PathBuf,
    /// The 1-based line, where the problem has one.
    pub line: Option<usize>,
    /// What is wrong.
    pub message: String,
}

impl std::fmt::Display for ObjError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.line {
            Some(line) => write!(f, "{}:{}: {}", self.file.display(), line, self.message),
            None => write!(f, "{}: {}", self.file.display(), self.message),
        }
    }
}

impl std::error::Error for ObjError {}

/// The largest OBJ file read (1 GiB): a mesh of 10^7 triangles is well
/// under it, and a device or pipe that never ends cannot exhaust memory.
pub const MAX_OBJ_BYTES: u64 = 1 << 30;

/// A loaded mesh and what the loader left out on purpose.
#[derive(Clone, Debug)]
pub struct Loaded {
    /// The mesh.
    pub mesh: Mesh,
    /// Statements ignored by design, each as `file:line: what` (materials,
    /// which the scene model does not have).
    pub notes: Vec<String>,
}

/// Reads and loads the OBJ file at `path`.
pub fn load(path: &Path) -> Result<Mesh, ObjError> {
    load_with_notes(path).map(|l| l.mesh)
}

/// [`load`], also returning what was ignored.
pub fn load_with_notes(path: &Path) -> Result<Loaded, ObjError> {
    let cannot = |e: String| ObjError {
        file: path.to_path_buf(),
        line: None,
        message: format!("cannot read: {e}"),
    };
    let file = std::fs::File::open(path).map_err(|e| cannot(e.to_string()))?;
    let bytes = read_limited(file, MAX_OBJ_BYTES).map_err(cannot)?;
    load_bytes_with_notes(&bytes, path)
}

/// Reads all of `reader`, failing if it holds more than `limit` bytes.
fn read_limited(reader: impl std::io::Read, limit: u64) -> Result<Vec<u8>, String> {
    use std::io::Read;
    let mut bytes = Vec::new();
    reader
        .take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| e.to_string())?;
    if bytes.len() as u64 > limit {
        return Err(format!("larger than {limit} bytes"));
    }
    Ok(bytes)
}

/// Loads OBJ text from memory; `name` is used in error messages.
pub fn load_bytes(bytes: &[u8], name: &Path) -> Result<Mesh, ObjError> {
    load_bytes_with_notes(bytes, name).map(|l| l.mesh)
}

/// [`load_bytes`], also returning what was ignored.
pub fn load_bytes_with_notes(bytes: &[u8], name: &Path) -> Result<Loaded, ObjError> {
    let err = |line: Option<usize>, message: String| ObjError {
        file: name.to_path_buf(),
        line,
        message,
    };
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let line = bytes[..e.valid_up_to()]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
            + 1;
        err(Some(line), "not valid UTF-8".into())
    })?;
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let checked = validate(text).map_err(|(line, message)| err(Some(line), message))?;
    let notes = checked
        .ignored_materials
        .iter()
        .map(|(line, what)| {
            format!(
                "{}:{line}: '{what}' ignored: materials are not loaded",
                name.display()
            )
        })
        .collect();

    let options = tobj::LoadOptions {
        single_index: true,
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let loaded = std::panic::catch_unwind(|| {
        let mut reader = std::io::BufReader::new(checked.text.as_bytes());
        tobj::load_obj_buf(&mut reader, &options, |_| {
            Err(tobj::LoadError::OpenFileFailed)
        })
    });
    let models = match loaded {
        Ok(Ok((models, _materials))) => models,
        Ok(Err(e)) => return Err(err(None, format!("tobj: {e}"))),
        Err(_) => return Err(err(None, "tobj panicked on this file".into())),
    };

    // Concatenate the models into one mesh.
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    let mut triangles = Vec::new();
    let mut all_have_normals = true;
    for m in &models {
        let mesh = &m.mesh;
        let base = positions.len();
        let count = mesh.positions.len() / 3;
        positions.extend(
            mesh.positions
                .chunks_exact(3)
                .map(|p| Vec3::new(p[0], p[1], p[2])),
        );
        if mesh.normals.len() == mesh.positions.len() {
            normals.extend(
                mesh.normals
                    .chunks_exact(3)
                    .map(|n| Vec3::new(n[0], n[1], n[2])),
            );
        } else {
            all_have_normals = false;
        }
        for t in mesh.indices.chunks_exact(3) {
            if let Some(&bad) = t.iter().find(|&&i| i as usize >= count) {
                return Err(err(
                    None,
                    format!(
                        "model '{}': index {bad} out of range ({count} vertices)",
                        m.name
                    ),
                ));
            }
            let tri = [t[0], t[1], t[2]].map(|i| (base + i as usize) as u32);
            triangles.push(tri);
        }
    }
    if triangles.is_empty() {
        return Err(err(None, "no faces: the mesh is empty".into()));
    }
    let mesh = if all_have_normals {
        Mesh::with_normals(positions, normals, triangles)
    } else {
        Mesh::from_triangles(positions, triangles)
    };
    let mesh = mesh.map_err(|e: MeshError| err(None, e.to_string()))?;
    Ok(Loaded { mesh, notes })
}

/// What [`validate`] hands on: the text `tobj` is given, line for line the
/// input's, and the material statements it left out.
struct Checked {
    /// The input with the statements `tobj` should not see blanked (lines,
    /// points, materials) and vertex colours cut from `v` lines.
    text: String,
    /// `(line, statement)` of each `mtllib`.
    ignored_materials: Vec<(usize, String)>,
}

/// Checks every line that `tobj` will interpret, so that errors carry a line
/// number and `tobj` never meets input it mishandles; returns the first
/// problem's line and a message.
///
/// `tobj` is then given only what it handles safely: polylines (`l`, which
/// it would triangulate into faces when they have 3 or more vertices),
/// points and material statements become empty lines, and vertex colours
/// (which make it fail when only some vertices carry them) are cut.
fn validate(text: &str) -> Result<Checked, (usize, String)> {
    let (mut v, mut vt, mut vn) = (0usize, 0usize, 0usize);
    let mut out = String::with_capacity(text.len());
    let mut ignored_materials = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let mut words = raw.split_whitespace();
        let Some(tag) = words.next() else {
            out.push('\n');
            continue;
        };
        let args: Vec<&str> = words.collect();
        let numbers = |min: usize, max: usize, what: &str| -> Result<Vec<f32>, (usize, String)> {
            if args.len() < min || args.len() > max {
                return Err((
                    line,
                    format!(
                        "'{tag}' needs {min} to {max} numbers for {what}, found {}",
                        args.len()
                    ),
                ));
            }
            args.iter()
                .map(|a| {
                    a.parse::<f32>()
                        .map_err(|_| (line, format!("bad number '{a}'")))
                })
                .collect()
        };
        // Face and polyline vertices: `v`, `v/vt`, `v//vn` or `v/vt/vn`, each
        // index in range (1-based, or negative: relative to the end so far).
        let indices = |min: usize, what: &str| -> Result<(), (usize, String)> {
            if args.len() < min {
                return Err((
                    line,
                    format!("{what} needs at least {min} vertices, found {}", args.len()),
                ));
            }
            for a in &args {
                let parts: Vec<&str> = a.split('/').collect();
                if parts.len() > 3 || parts[0].is_empty() {
                    return Err((line, format!("bad face vertex '{a}'")));
                }
                let counts = [
                    (v, "vertices"),
                    (vt, "texture coordinates"),
                    (vn, "normals"),
                ];
                for (k, p) in parts.iter().enumerate() {
                    if k > 0 && p.is_empty() {
                        continue;
                    }
                    let idx: i64 = p
                        .parse()
                        .map_err(|_| (line, format!("bad index '{p}' in '{a}'")))?;
                    let (have, what) = counts[k];
                    let ok = match idx {
                        0 => {
                            return Err((
                                line,
                                format!("index 0 in '{a}' (OBJ indices start at 1)"),
                            ));
                        }
                        i if i > 0 => i as u64 <= have as u64,
                        i => i.unsigned_abs() <= have as u64,
                    };
                    if !ok {
                        let kind = if idx < 0 {
                            "relative index before the start"
                        } else {
                            "index out of range"
                        };
                        return Err((
                            line,
                            format!("{kind}: '{p}' in '{a}', with {have} {what} defined so far"),
                        ));
                    }
                }
            }
            Ok(())
        };
        match tag {
            "v" => {
                // x y z, optionally w (tobj divides by it) or r g b.
                if args.len() == 5 {
                    return Err((line, "'v' needs 3, 4 or 6 numbers, found 5".into()));
                }
                let p = numbers(3, 6, "a position")?;
                if p.len() == 4 && p[3] == 0.0 {
                    return Err((line, "'v' with w = 0 (a point at infinity)".into()));
                }
                v += 1;
                if p.len() == 6 {
                    // Vertex colours are not part of the scene model.
                    out.push_str("v ");
                    out.push_str(&args[..3].join(" "));
                    out.push('\n');
                    continue;
                }
            }
            "vt" => {
                numbers(2, 3, "a texture coordinate")?;
                vt += 1;
            }
            "vn" => {
                numbers(3, 3, "a normal")?;
                vn += 1;
            }
            "f" => indices(3, "a face")?,
            "l" | "p" | "mtllib" | "usemtl" => {
                match tag {
                    "l" => indices(2, "a line")?,
                    "mtllib" => ignored_materials.push((line, raw.trim().to_string())),
                    _ => {}
                }
                out.push('\n');
                continue;
            }
            // Names and smoothing groups, and statements tobj skips (curves,
            // surfaces, comments, ...): passed on as they are.
            _ => {}
        }
        out.push_str(raw);
        out.push('\n');
    }
    Ok(Checked {
        text: out,
        ignored_materials,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn load_str(s: &str) -> Result<Mesh, ObjError> {
        load_bytes(s.as_bytes(), Path::new("test.obj"))
    }

    #[test]
    fn loads_a_quad_as_two_triangles_with_computed_normals() {
        let m = load_str("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n").unwrap();
        assert_eq!(m.triangles.len(), 2);
        assert!(m.normals.iter().all(|n| (*n - Vec3::Z).length() < 1e-6));
    }

    #[test]
    fn given_normals_are_used_as_they_are() {
        let m = load_str("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 2\nf 1//1 2//1 3//1\n").unwrap();
        assert_eq!(m.normals, vec![Vec3::new(0.0, 0.0, 2.0); 3]);
    }

    #[test]
    fn errors_name_the_line() {
        let cases = [
            ("v 0 0 x\n", 1, "bad number"),
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", 4, "out of range"),
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/x 2 3\n", 4, "bad index"),
            (
                "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -4 -2 -1\n",
                4,
                "before the start",
            ),
            ("v 0 0 0\nf 0 1 1\n", 2, "index 0"),
            ("v 0 0\n", 1, "needs"),
            ("v 0 0 0\nv 1 0 0\nf 1 2\n", 3, "at least 3"),
        ];
        for (text, line, what) in cases {
            let e = load_str(text).unwrap_err();
            assert_eq!(e.line, Some(line), "{text:?}: {e}");
            assert!(e.to_string().contains(what), "{text:?}: {e}");
            assert!(e.to_string().starts_with("test.obj:"), "{e}");
        }
    }

    #[test]
    fn relative_texture_index_before_the_start_is_an_error_not_a_panic() {
        let e = load_str("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/-3 2/1 3/1\n").unwrap_err();
        assert_eq!(e.line, Some(5));
    }

    #[test]
    fn materials_are_not_loaded_so_a_bad_mtl_cannot_panic() {
        let m = load_str("mtllib bad.mtl\nusemtl x\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
        assert_eq!(m.triangles.len(), 1);
    }

    #[test]
    fn empty_and_binary_files_are_errors() {
        assert!(
            load_str("# nothing\n")
                .unwrap_err()
                .to_string()
                .contains("empty")
        );
        assert!(load_bytes(&[0xff, 0xfe, 0x00], Path::new("b.obj")).is_err());
        let e = load(Path::new("/nonexistent/file.obj")).unwrap_err();
        assert!(e.to_string().contains("cannot read"));
    }
    #[test]
    fn vertex_colours_on_some_vertices_are_dropped_not_an_error() {
        let m = load_str("v 0 0 0 1 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
        assert_eq!(m.positions[1], Vec3::X);
    }

    #[test]
    fn polylines_never_become_faces() {
        let e = load_str("v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2 3\n").unwrap_err();
        assert!(e.to_string().contains("empty"), "{e}");
        let e = load_str("v 0 0 0\nv 1 0 0\nl 1\n").unwrap_err();
        assert_eq!(e.line, Some(3), "{e}");
    }

    #[test]
    fn statements_tobj_fails_on_are_errors_with_a_line_or_ignored() {
        let tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
        let e = load_str(&format!("{tri}v 1 1 1 0\nf 1 2 3\n")).unwrap_err();
        assert_eq!(
            (e.line, e.message.contains("w = 0")),
            (Some(4), true),
            "{e}"
        );
        let e = load_str(&format!("{tri}vt 1\nf 1 2 3\n")).unwrap_err();
        assert_eq!(e.line, Some(4), "{e}");
        // A nameless `usemtl` is a material statement, and those are not read.
        let l = load_bytes_with_notes(
            format!("mtllib\tx y.mtl\nusemtl\n{tri}f 1 2 3\n").as_bytes(),
            Path::new("m.obj"),
        )
        .unwrap();
        assert_eq!(l.mesh.triangles.len(), 1);
        assert_eq!(
            l.notes,
            ["m.obj:1: 'mtllib\tx y.mtl' ignored: materials are not loaded"]
        );
    }

    #[test]
    fn w_divides_and_a_byte_order_mark_is_skipped() {
        let m = load_str("\u{feff}v 0 0 0\nv 2 0 0 2\nv 0 1 0\nf 1 2 3\n").unwrap();
        assert_eq!(m.positions[1], Vec3::X);
    }

    #[test]
    fn reading_stops_at_the_limit() {
        let data = [b'#'; 10];
        assert_eq!(read_limited(&data[..], 10).unwrap().len(), 10);
        let e = read_limited(&data[..], 9).unwrap_err();
        assert!(e.contains("larger than 9 bytes"), "{e}");
    }
}
