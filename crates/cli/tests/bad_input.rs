//! Bad input through the `segshade` binary: every case ends with a message
//! naming the problem (file and line for OBJ files) and a non-zero exit, and
//! leaves no PNG — nor the temporary file it is written through — behind.
//! Triangles with NaN or infinite vertices are the exception: they are
//! skipped and counted, and the rest of the mesh renders.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::atomic::{AtomicU32, Ordering};

/// A directory under the system's temporary directory, unique to this test
/// process and call, removed on drop.
struct TempDir(PathBuf);

impl TempDir {
    fn new(tag: &str) -> TempDir {
        static NEXT: AtomicU32 = AtomicU32::new(0);
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.subsec_nanos());
        let dir = std::env::temp_dir().join(format!(
            "segshade-cli-{tag}-{}-{}-{nanos}",
            std::process::id(),
            NEXT.fetch_add(1, Ordering::Relaxed)
        ));
        std::fs::create_dir(&dir).expect("create the test directory");
        TempDir(dir)
    }

    fn path(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }

    /// Writes `bytes` to `name` in the directory and returns its path.
    fn file(&self, name: &str, bytes: &[u8]) -> PathBuf {
        let p = self.path(name);
        std::fs::write(&p, bytes).expect("write a test input");
        p
    }

    /// Every entry of the directory, by name.
    fn entries(&self) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(&self.0)
            .expect("list the test directory")
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn segshade(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_segshade"))
        .args(args)
        .output()
        .expect("run the segshade binary")
}

/// `segshade` with the whitespace-separated `words`, then `paths` (kept
/// apart so that a path is one argument whatever it holds).
fn run(words: &str, paths: &[&str]) -> Output {
    let mut args: Vec<&str> = words.split_whitespace().collect();
    args.extend_from_slice(paths);
    segshade(&args)
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A small render of `obj` to `out`, with the usual fast settings.
fn render_obj(obj: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "render",
        "--obj",
        obj.to_str().unwrap(),
        "--size",
        "32",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    segshade(&args)
}

/// Asserts a failed run: exit code `code`, `want` in stderr, no panic, and
/// no file in `dir` other than `inputs`.
fn assert_failed(o: &Output, code: i32, want: &str, dir: &TempDir, inputs: &[&str]) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(code), "exit code; stderr: {err}");
    assert!(
        err.contains(want),
        "stderr should contain {want:?}, got: {err}"
    );
    assert!(!err.contains("panicked"), "a panic: {err}");
    let mut inputs: Vec<String> = inputs.iter().map(|s| s.to_string()).collect();
    inputs.sort();
    assert_eq!(
        dir.entries(),
        inputs,
        "no output PNG or temporary file may remain"
    );
}

/// An OBJ case: `text` as `name`, rendered to `out.png`; must fail with
/// exit 1 and `want` in stderr.
fn obj_fails(name: &str, text: &[u8], want: &str) {
    let dir = TempDir::new(name.trim_end_matches(".obj"));
    let obj = dir.file(name, text);
    let o = render_obj(&obj, &dir.path("out.png"), &[]);
    let want = want.replace("{obj}", &obj.display().to_string());
    assert_failed(&o, 1, &want, &dir, &[name]);
}

const TRIANGLE: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";

#[test]
fn a_bad_number_names_file_and_line() {
    obj_fails(
        "bad_number.obj",
        b"# a triangle\nv 0 0 0\nv 1 0.5x 0\nv 0 1 0\nf 1 2 3\n",
        "{obj}:3: bad number '0.5x'",
    );
}

#[test]
fn an_index_out_of_range_names_file_and_line() {
    obj_fails(
        "out_of_range.obj",
        format!("{TRIANGLE}f 1 2 3\nf 1 2 4\n").as_bytes(),
        "{obj}:5: index out of range: '4' in '4', with 3 vertices defined so far",
    );
}

#[test]
fn a_relative_index_before_the_start_names_file_and_line() {
    obj_fails(
        "relative.obj",
        format!("{TRIANGLE}f -1 -2 -4\n").as_bytes(),
        "{obj}:4: relative index before the start: '-4' in '-4', with 3 vertices defined so far",
    );
}

/// `tobj` 4.0.5 overflows on this in debug builds (docs/design.md §8).
#[test]
fn a_relative_texture_index_before_the_start_is_an_error_not_an_overflow() {
    obj_fails(
        "relative_vt.obj",
        format!("{TRIANGLE}vt 0 0\nf 1/-3 2/1 3/1\n").as_bytes(),
        "{obj}:5: relative index before the start: '-3' in '1/-3', with 1 texture coordinates defined so far",
    );
}

/// `tobj` would fail on these lines with no line number (or divide by zero,
/// or read `l 1 x` as a face).
#[test]
fn lines_tobj_rejects_are_caught_first_with_their_line() {
    let cases: [(&str, String, &str); 4] = [
        (
            "w_zero.obj",
            format!("{TRIANGLE}v 1 1 1 0\nf 1 2 3\n"),
            ":4: 'v' with w = 0",
        ),
        (
            "vt_short.obj",
            format!("{TRIANGLE}vt 0.5\nf 1 2 3\n"),
            ":4: 'vt' needs 2 to 3 numbers",
        ),
        (
            "line.obj",
            format!("{TRIANGLE}l 1 x\nf 1 2 3\n"),
            ":4: bad index 'x' in 'x'",
        ),
        (
            "face_word.obj",
            format!("{TRIANGLE}f 1 2 3/4/5/6\n"),
            ":4: bad face vertex '3/4/5/6'",
        ),
    ];
    for (name, text, want) in cases {
        obj_fails(name, text.as_bytes(), &format!("{{obj}}{want}"));
    }
}

/// Materials are never loaded (the scene model has none), so an MTL that
/// `tobj` would panic on (`Kd` with one number, docs/design.md §8) is not read at
/// all: the mesh renders, and stderr says the library was ignored.
#[test]
fn an_mtl_that_tobj_would_panic_on_is_never_read() {
    let dir = TempDir::new("mtl");
    dir.file("bad.mtl", b"newmtl red\nKd 1\nNs\n");
    let obj = dir.file(
        "with_mtl.obj",
        format!("mtllib bad.mtl\nusemtl red\n{TRIANGLE}f 1 2 3\n").as_bytes(),
    );
    let out = dir.path("out.png");
    let o = render_obj(&obj, &out, &[]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(0), "stderr: {err}");
    let note = format!(
        "note: {}:1: 'mtllib bad.mtl' ignored: materials are not loaded",
        obj.display()
    );
    assert!(err.contains(&note), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(out.is_file());
    assert_eq!(dir.entries(), ["bad.mtl", "out.png", "with_mtl.obj"]);
}

/// Deterministic "random" bytes (xorshift), with invalid UTF-8 in them.
fn noise(len: usize, mut x: u64) -> Vec<u8> {
    (0..len)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 32) as u8
        })
        .collect()
}

#[test]
fn random_bytes_are_not_utf8_and_the_line_is_named() {
    let mut bytes = b"v 0 0 0\nv 1 0 0\n".to_vec();
    bytes.extend(noise(4096, 0x9e37_79b9_7f4a_7c15));
    assert!(std::str::from_utf8(&bytes).is_err());
    let valid = std::str::from_utf8(&bytes).unwrap_err().valid_up_to();
    let line = bytes[..valid].iter().filter(|&&b| b == b'\n').count() + 1;
    obj_fails(
        "noise.obj",
        &bytes,
        &format!("{{obj}}:{line}: not valid UTF-8"),
    );
}

/// Printable noise is valid UTF-8 but holds no statement `tobj` knows.
#[test]
fn printable_noise_is_an_empty_mesh() {
    let bytes: Vec<u8> = noise(4096, 7)
        .into_iter()
        .map(|b| b" abcdefghijklmnopqrstuvwxyz0123456789./-\n"[b as usize % 41])
        .filter(|b| !b"fvlo".contains(b))
        .collect();
    obj_fails(
        "printable.obj",
        &bytes,
        "{obj}: no faces: the mesh is empty",
    );
}

#[test]
fn a_missing_file_is_named() {
    let dir = TempDir::new("missing");
    let obj = dir.path("nowhere.obj");
    let o = render_obj(&obj, &dir.path("out.png"), &[]);
    let want = format!("{}: cannot read: ", obj.display());
    assert_failed(&o, 1, &want, &dir, &[]);
    assert!(stderr(&o).contains("No such file"), "{}", stderr(&o));
}

#[test]
fn a_directory_is_not_an_obj_file() {
    let dir = TempDir::new("dir");
    std::fs::create_dir(dir.path("sub.obj")).unwrap();
    let o = render_obj(&dir.path("sub.obj"), &dir.path("out.png"), &[]);
    assert_failed(&o, 1, "sub.obj: cannot read", &dir, &["sub.obj"]);
}

#[test]
fn an_empty_mesh_is_an_error() {
    obj_fails("empty.obj", b"", "{obj}: no faces: the mesh is empty");
    obj_fails(
        "points.obj",
        format!("{TRIANGLE}p 1 2 3\nl 1 2\n").as_bytes(),
        "{obj}: no faces: the mesh is empty",
    );
}

/// Faces whose every vertex is NaN leave nothing to scale to the unit ball.
#[test]
fn a_mesh_without_a_finite_extent_is_an_error() {
    obj_fails(
        "all_nan.obj",
        b"v nan 0 0\nv 0 nan 0\nv 0 0 nan\nf 1 2 3\n",
        "{obj}: the mesh has no extent",
    );
}

#[test]
fn an_unknown_method_is_named() {
    let dir = TempDir::new("method");
    let out = dir.path("out.png");
    let o = run("render --method blinn", &["--out", out.to_str().unwrap()]);
    assert_failed(&o, 2, "unknown method 'blinn'", &dir, &[]);
}

#[test]
fn hybrid_zero_is_rejected() {
    let dir = TempDir::new("hybrid0");
    let out = dir.path("out.png");
    for (m, want) in [
        (
            "hybrid:0",
            "segment length 0 in 'hybrid:0' is outside 1..=65536",
        ),
        ("hybrid:", "bad segment length in 'hybrid:'"),
        ("hybrid:-2", "bad segment length in 'hybrid:-2'"),
        ("hybrid:70000", "segment length 70000 in 'hybrid:70000'"),
    ] {
        let o = segshade(&["render", "--method", m, "--out", out.to_str().unwrap()]);
        assert_failed(&o, 2, want, &dir, &[]);
    }
    // `compare` parses its list the same way.
    let o = segshade(&["compare", "--methods", "phong,hybrid:0"]);
    assert_failed(&o, 2, "segment length 0", &dir, &[]);
}

/// `render` takes a method with a SIMD variant, as `compare` does: on the
/// SIMD backend it renders, on the scalar one (which has no variants) it is
/// refused before any work.
#[test]
fn a_simd_variant_renders_on_simd_and_is_refused_on_scalar() {
    let dir = TempDir::new("variant");
    let out = dir.path("out.png");
    let render = |backend: &str| {
        run(
            &format!(
                "render --figure sphere --n 100 --size 32 --method hybrid:8@b4+estimate --backend {backend}"
            ),
            &["--out", out.to_str().unwrap()],
        )
    };
    assert_failed(&render("scalar"), 1, "needs --backend simd", &dir, &[]);
    let o = render("simd");
    assert_eq!(o.status.code(), Some(0), "stderr: {}", stderr(&o));
    assert!(out.is_file(), "no PNG written");
}

/// Renders with each `(flag, value)` and checks that it fails with `code`
/// and a message containing `want`, leaving no output behind.
fn render_rejects(name: &str, cases: &[(&str, &str, i32, &str)]) {
    let dir = TempDir::new(name);
    let out = dir.path("out.png");
    for &(flag, value, code, want) in cases {
        let o = segshade(&["render", flag, value, "--out", out.to_str().unwrap()]);
        assert_failed(&o, code, want, &dir, &[]);
    }
}

#[test]
fn size_zero_is_rejected() {
    render_rejects("size0", &[("--size", "0", 2, "0 is not in 1..=16384")]);
}

#[test]
fn absurd_sizes_are_rejected() {
    render_rejects(
        "size",
        &[
            ("--size", "16385", 2, "16385 is not in 1..=16384"),
            ("--size", "4294967296", 2, "4294967296 is not in 1..=16384"),
            ("--size", "-3", 2, "unexpected argument '-3'"),
            ("--size", "1e9", 2, "invalid digit"),
            ("--size", "huge", 2, "invalid digit"),
        ],
    );
}

#[test]
fn bad_shininess_is_rejected() {
    render_rejects(
        "shininess",
        &[
            ("--shininess", "0", 2, "shininess 0 is outside (0, 65536]"),
            ("--shininess", "nan", 2, "shininess NaN is outside"),
            ("--shininess", "inf", 2, "shininess inf is outside"),
            ("--shininess", "1e6", 2, "shininess 1000000 is outside"),
            ("--shininess", "shiny", 2, "'shiny' is not a number"),
        ],
    );
}

#[test]
fn bad_lights_and_viewers_are_rejected() {
    // Exit 2: the argument does not parse; exit 1: the scene refuses it.
    render_rejects(
        "light",
        &[
            ("--light", "spot", 2, "unknown light 'spot'"),
            (
                "--light",
                "point:1,2",
                2,
                "'1,2' is not three finite numbers x,y,z",
            ),
            ("--light", "point:1,nan,2", 2, "is not three finite numbers"),
            ("--light", "point:", 2, "'' is not three finite numbers"),
            ("--light", "directional:0,0,0", 1, "light direction"),
            ("--light", "point:1e30,0,0", 1, "is farther than 1e18"),
            ("--viewer", "near", 2, "unknown viewer 'near'"),
        ],
    );
}

/// The methods whose derivation assumes a constant `L` and `H` refuse a
/// point light or a local viewer with a message saying so, rather than
/// shade it as if it were directional; the others render it.
#[test]
fn methods_that_assume_a_constant_light_refuse_a_local_one() {
    let dir = TempDir::new("local");
    let out = dir.path("out.png");
    for method in ["adaptive", "hermite:8", "taylor"] {
        for backend in ["scalar", "simd"] {
            let o = run(
                &format!(
                    "render --size 32 --n 50 --light point --method {method} --backend {backend}"
                ),
                &["--out", out.to_str().unwrap()],
            );
            assert_failed(
                &o,
                1,
                "assumes a directional light and an infinite viewer",
                &dir,
                &[],
            );
        }
    }
    for method in [
        "exact",
        "phong",
        "gouraud",
        "hybrid:8",
        "coarse:4",
        "coarse:4@replicate",
        "flat",
    ] {
        let o = run(
            &format!(
                "render --size 32 --n 50 --light point:1,1,2 --viewer local --method {method}"
            ),
            &["--out", out.to_str().unwrap()],
        );
        assert_eq!(o.status.code(), Some(0), "{method}: {}", stderr(&o));
        std::fs::remove_file(&out).unwrap();
    }
}

/// Rendering succeeds but the PNG cannot be written: the error names the
/// file, and neither the PNG nor its temporary file remains.
#[test]
fn an_unwritable_output_is_an_error_and_leaves_nothing() {
    let dir = TempDir::new("unwritable");
    let out = dir.path("no/such/dir/out.png");
    let o = run("render --size 16 --n 50", &["--out", out.to_str().unwrap()]);
    assert_failed(&o, 1, "out.png: cannot create", &dir, &[]);
    // An existing directory in the way is not replaced.
    std::fs::create_dir(dir.path("taken.png")).unwrap();
    let o = run(
        "render --size 16 --n 50",
        &["--out", dir.path("taken.png").to_str().unwrap()],
    );
    assert_failed(
        &o,
        1,
        "taken.png: cannot rename into place",
        &dir,
        &["taken.png"],
    );
    assert!(dir.path("taken.png").is_dir());
}

/// Two of four triangles have a NaN or an infinite vertex (`1e39` overflows
/// `f32`): they are skipped and counted, the others render, exit 0.
#[test]
fn triangles_with_nan_or_inf_vertices_are_skipped_and_counted() {
    let dir = TempDir::new("nan");
    let obj = dir.file(
        "nan.obj",
        b"v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nv nan 0 0\nv 1e39 0 0\nv 0 -inf 0\n\
          f 1 2 3\nf 1 3 4\nf 1 2 5\nf 6 7 3\n",
    );
    let out = dir.path("out.png");
    let o = render_obj(&obj, &out, &["--method", "hybrid:4"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(0), "stderr: {err}");
    assert!(err.contains("4 triangles: 2 drawn"), "{err}");
    assert!(
        err.contains("2 skipped (2 invalid (NaN or infinite vertex))"),
        "{err}"
    );
    assert!(
        err.contains("warning: 2 triangles with NaN or infinite vertices were skipped"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(dir.entries(), ["nan.obj", "out.png"]);
    // The finite square fills the middle of the image: the centre pixel is lit.
    let png = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&out).unwrap()));
    let mut reader = png.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (32, 32));
    let centre = (16 * 32 + 16) * 4;
    assert_ne!(&buf[centre..centre + 3], &[0, 0, 0], "the square was drawn");
}

/// `compare` loads through the same path and fails the same way.
#[test]
fn compare_reports_a_bad_obj_too() {
    let dir = TempDir::new("compare");
    let obj = dir.file("bad.obj", format!("{TRIANGLE}f 1 2 9\n").as_bytes());
    let o = run(
        "compare --size 16 --repeat 1",
        &["--obj", obj.to_str().unwrap()],
    );
    assert_failed(
        &o,
        1,
        &format!("{}:4: index out of range", obj.display()),
        &dir,
        &["bad.obj"],
    );
}

/// Regression: a tiny image on several threads panicked in the pipeline's
/// banding (a triangle covering no row of pixel centres at the top gave
/// `r1 = 0` and `r1 − 1` overflowed).
#[test]
fn tiny_images_on_several_threads_render() {
    let dir = TempDir::new("tiny");
    for figure in ["sphere", "robot", "teapot"] {
        for size in ["1", "2", "3", "4", "7"] {
            let out = dir.path("out.png");
            let o = run(
                &format!("render --figure {figure} --n 50 --size {size} --threads 3"),
                &["--out", out.to_str().unwrap()],
            );
            assert_eq!(
                o.status.code(),
                Some(0),
                "{figure} at {size}: {}",
                stderr(&o)
            );
            assert!(out.is_file());
            std::fs::remove_file(&out).unwrap();
        }
    }
}

/// An image whose buffers exceed `--max-memory` is refused before any work,
/// naming the bytes it needs and the budget.
#[test]
fn an_image_over_the_memory_budget_is_refused_at_once() {
    let dir = TempDir::new("memory");
    let out = dir.path("x.png");
    let start = std::time::Instant::now();
    let o = run(
        "render --figure sphere --size 16384 --max-memory 1GiB",
        &["--out", out.to_str().unwrap()],
    );
    assert_failed(&o, 1, "needs 3221225472 bytes", &dir, &[]);
    assert!(stderr(&o).contains("memory budget of 1073741824 bytes"));
    // Refused before the mesh is even built: far under a render's time.
    assert!(start.elapsed().as_secs() < 20, "{:?}", start.elapsed());
    let o = run(
        "compare --figure sphere --size 4096 --max-memory 512MiB",
        &[],
    );
    assert_failed(&o, 1, "needs 805306368 bytes", &dir, &[]);
    for bad in ["0", "lots", "1.5G", "12XB"] {
        let o = run(
            &format!("render --max-memory {bad}"),
            &["--out", out.to_str().unwrap()],
        );
        assert_failed(&o, 2, "--max-memory", &dir, &[]);
    }
}

/// An octahedron with outward vertex normals, its faces wound clockwise seen
/// from outside (as some exporters write them).
const CLOCKWISE_OCTAHEDRON: &str = "\
v 1 0 0\nv -1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nv 0 0 -1
vn 1 0 0\nvn -1 0 0\nvn 0 1 0\nvn 0 -1 0\nvn 0 0 1\nvn 0 0 -1
f 1//1 5//5 3//3\nf 3//3 5//5 2//2\nf 2//2 5//5 4//4\nf 4//4 5//5 1//1
f 3//3 6//6 1//1\nf 2//2 6//6 3//3\nf 4//4 6//6 2//2\nf 1//1 6//6 4//4
";

/// A clockwise mesh warns and names `--cull none`; with it, every face
/// facing the camera is drawn and nothing is culled.
#[test]
fn a_clockwise_obj_warns_and_cull_none_draws_it() {
    let dir = TempDir::new("winding");
    let text = CLOCKWISE_OCTAHEDRON;
    let obj = dir.file("cw.obj", text.as_bytes());
    let out = dir.path("out.png");
    let o = render_obj(&obj, &out, &[]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(0), "stderr: {err}");
    assert!(
        err.contains("warning")
            && err.contains("8 of 8 faces are wound against their vertex normals"),
        "{err}"
    );
    assert!(err.contains("--cull none"), "{err}");
    assert!(
        err.contains("4 drawn, 4 culled"),
        "the far half seen from inside: {err}"
    );
    let o = render_obj(&obj, &out, &["--cull", "none"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(0), "stderr: {err}");
    assert!(!err.contains("warning"), "{err}");
    assert!(err.contains("8 drawn, 0 culled"), "{err}");
    // The same file wound counter-clockwise: no warning.
    let ccw: String = text
        .lines()
        .map(|l| match l.strip_prefix("f ") {
            Some(f) => {
                let v: Vec<&str> = f.split(' ').collect();
                format!("f {} {} {}\n", v[0], v[2], v[1])
            }
            None => format!("{l}\n"),
        })
        .collect();
    let obj = dir.file("ccw.obj", ccw.as_bytes());
    let o = render_obj(&obj, &out, &[]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(0), "stderr: {err}");
    assert!(!err.contains("warning"), "{err}");
    assert!(err.contains("4 drawn, 4 culled"), "{err}");
    let o = render_obj(&obj, &out, &["--cull", "front"]);
    assert_failed(
        &o,
        2,
        "unknown culling 'front'",
        &dir,
        &["ccw.obj", "cw.obj", "out.png"],
    );
}

/// `compare` refuses, before rendering, a method that no backend asked for
/// can run.
#[test]
fn compare_refuses_a_method_that_gives_no_row() {
    let dir = TempDir::new("norow");
    for (methods, backend, want) in [
        (
            "hybrid:8@estimate",
            "scalar",
            "gives no row with --backend scalar: a SIMD variant runs on the simd backend only",
        ),
        (
            "exact",
            "simd",
            "method exact gives no row with --backend simd: exact runs on scalar only",
        ),
        ("phong,exact", "simd", "method exact gives no row"),
    ] {
        let o = run(
            &format!("compare --size 16 --repeat 1 --methods {methods} --backend {backend}"),
            &[],
        );
        assert_failed(&o, 1, want, &dir, &[]);
        assert!(o.stdout.is_empty(), "no header before the error");
    }
}

/// Both commands say why triangles were skipped, by cause.
#[test]
fn skipped_triangles_are_counted_by_cause_in_both_commands() {
    let dir = TempDir::new("skipped");
    let obj = dir.file(
        "skip.obj",
        b"v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv 2 2 0\nv nan 0 0\nf 1 2 3\nf 1 3 4\nf 1 2 5\n",
    );
    let out = dir.path("out.png");
    let o = render_obj(&obj, &out, &["--cull", "none"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(0), "stderr: {err}");
    let want = "2 skipped (1 invalid (NaN or infinite vertex), 1 degenerate (zero area))";
    assert!(err.contains(want), "{err}");
    let o = run(
        "compare --size 16 --repeat 1 --methods phong --cull none",
        &["--obj", obj.to_str().unwrap()],
    );
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "stderr: {}", stderr(&o));
    assert!(text.contains(want), "{text}");
}
