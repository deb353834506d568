//! OBJ loading through `tobj`, made safe for untrusted files.
//!
//! `tobj` 4.0.5 panics or overflows on some inputs (DESIGN §8): MTL lines with
//! too few numbers, `reorder_data` on plain files, relative indices before the
//! start. So: materials are never loaded (the scene model has none),
//! `reorder_data` stays off, every line is first validated here — which also
//! lets errors name the line — and the call into `tobj` sits behind a panic
//! boundary. Faces are triangulated (fans) with a single index per vertex.
//! Given `vn` normals are used as they are; otherwise normals come from the
//! paper's step 2.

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

/// Reads and loads the OBJ file at `path`.
pub fn load(path: &Path) -> Result<Mesh, ObjError> {
    let bytes = std::fs::read(path).map_err(|e| ObjError {
        file: path.to_path_buf(),
        line: None,
        message: format!("cannot read: {e}"),
    })?;
    load_bytes(&bytes, path)
}

/// Loads OBJ text from memory; `name` is used in error messages.
pub fn load_bytes(bytes: &[u8], name: &Path) -> Result<Mesh, ObjError> {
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
    validate(text).map_err(|(line, message)| err(Some(line), message))?;

    let options = tobj::LoadOptions {
        single_index: true,
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let loaded = std::panic::catch_unwind(|| {
        let mut reader = std::io::BufReader::new(text.as_bytes());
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
    mesh.map_err(|e: MeshError| err(None, e.to_string()))
}

/// Checks every line that `tobj` will interpret, so that errors carry a line
/// number and `tobj` never meets input it mishandles. Returns the line and a
/// message for the first problem.
fn validate(text: &str) -> Result<(), (usize, String)> {
    let (mut v, mut vt, mut vn) = (0usize, 0usize, 0usize);
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let mut words = raw.split_whitespace();
        let Some(tag) = words.next() else { continue };
        let args: Vec<&str> = words.collect();
        let numbers = |min: usize, max: usize, what: &str| -> Result<(), (usize, String)> {
            if args.len() < min || args.len() > max {
                return Err((
                    line,
                    format!(
                        "'{tag}' needs {min} to {max} numbers for {what}, found {}",
                        args.len()
                    ),
                ));
            }
            for a in &args {
                match a.parse::<f32>() {
                    Ok(_) => {}
                    Err(_) => return Err((line, format!("bad number '{a}'"))),
                }
            }
            Ok(())
        };
        match tag {
            "v" => {
                // x y z, optional w or r g b (tobj reads vertex colours).
                if args.len() == 5 {
                    return Err((line, "'v' needs 3, 4 or 6 numbers, found 5".into()));
                }
                numbers(3, 6, "a position")?;
                v += 1;
            }
            "vt" => {
                numbers(1, 3, "a texture coordinate")?;
                vt += 1;
            }
            "vn" => {
                numbers(3, 3, "a normal")?;
                vn += 1;
            }
            "f" => {
                if args.len() < 3 {
                    return Err((
                        line,
                        format!("a face needs at least 3 vertices, found {}", args.len()),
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
                                format!(
                                    "{kind}: '{p}' in '{a}', with {have} {what} defined so far"
                                ),
                            ));
                        }
                    }
                }
            }
            // Lines and points are ignored by the loader; materials are never
            // loaded, so `mtllib` and `usemtl` only name things.
            "l" | "p" | "o" | "g" | "s" | "mtllib" | "usemtl" => {}
            t if t.starts_with('#') => {}
            // tobj skips other statements (curves, surfaces, ...); so do we.
            _ => {}
        }
    }
    Ok(())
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
}
