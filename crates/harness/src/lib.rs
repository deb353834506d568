//! The robustness harness of segshade: arbitrary bytes become an OBJ file, a
//! set of triangles or a single span, which then run through every method
//! on every backend while the invariants of docs/design.md §3–§4 are checked — no
//! panic, no NaN or infinite intensity, nothing outside `[0, 1]`, no write
//! outside a span, the same coverage for every method.
//!
//! Each input runs the one `(method, backend)` pair its hash picks (beside
//! the cheapest one, so that shared coverage is still compared), on a small
//! frame; one input in [`FULL_CHECK_EVERY`] (by the same hash) runs the full
//! cross-check instead: every method on every backend, capture against no
//! capture, one thread against three. Fuzzing thus spends its time on new
//! inputs, and every invariant is still checked on a fixed share of them.
//!
//! The fuzz targets in `fuzz/` are one line each around [`obj`],
//! [`triangles`], [`span`] and [`scene`]; the workspace's tests replay the committed
//! corpus through the same functions, so the corpus is checked on stable
//! Rust without a fuzzer. A violated invariant panics (which libFuzzer
//! reports as a crash); anything the code is allowed to refuse — a bad OBJ
//! file, a mesh with no extent — returns quietly.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod check;
pub mod input;

use std::f32::consts::TAU;
use std::path::Path;

use glam::{Mat3, Vec3};
use segshade::seam::{Cull, ScreenVertex, Span, SpanShader};
use segshade::shaders::{Draw, ShaderVisitor, with_shader};
use segshade::{
    Backend, Batch, DEFAULT_POINT_LIGHT, Light, Lighting, Material, Mesh, Method, RenderOptions,
    Rsqrt, Scene, SimdOptions, Strategy, Viewer,
};
use segshade_testkit::Row;

use check::Rendered;
use input::Bytes;

/// Every method, with the segment lengths at the boundaries: 1 (which must
/// equal `phong`), 2, 3 (not a power of two), 4, 8 and 16 (the paper's) and
/// 64 (longer than most spans); `hermite` at 8 and 32; `adaptive` at its
/// default budget and at 4 levels.
pub const METHODS: [Method; 16] = [
    Method::Exact,
    Method::Phong,
    Method::Gouraud,
    Method::Flat,
    Method::Taylor,
    Method::Hybrid(1),
    Method::Hybrid(2),
    Method::Hybrid(3),
    Method::Hybrid(4),
    Method::Hybrid(8),
    Method::Hybrid(16),
    Method::Hybrid(64),
    Method::Hermite(8),
    Method::Hermite(32),
    Method::Adaptive(segshade::DEFAULT_BUDGET),
    Method::Adaptive(400),
];

/// One input in this many (by [`input_hash`]) gets the full cross-check.
pub const FULL_CHECK_EVERY: u64 = 16;

/// A 64-bit FNV-1a hash of the input: picks the pair an input runs and
/// whether it gets the full cross-check, the same way on every replay.
pub fn input_hash(data: &[u8]) -> u64 {
    data.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// What one input runs: every pair (the full cross-check), or the pair its
/// hash picks and the cheapest pair (`flat` on the scalar backend), whose
/// coverage and statistics must be the same.
fn selection(data: &[u8]) -> (bool, Vec<(Method, Backend)>) {
    let h = input_hash(data);
    if h.is_multiple_of(FULL_CHECK_EVERY) {
        return (true, pairs().collect());
    }
    let all: Vec<_> = pairs().collect();
    let chosen = all[(h / FULL_CHECK_EVERY) as usize % all.len()];
    let floor = (Method::Flat, Backend::Scalar);
    let mut v = vec![chosen];
    if chosen != floor {
        v.push(floor);
    }
    (false, v)
}

/// Every `(method, backend)` pair the facade implements.
pub fn pairs() -> impl Iterator<Item = (Method, Backend)> {
    Backend::ALL.into_iter().flat_map(|b| {
        METHODS
            .into_iter()
            .filter(move |&m| b.supports(m))
            .map(move |m| (m, b))
    })
}

/// Shininess values to pick from: the design's default and sweep ends, a
/// non-integer one (`powf`), the largest integer one, and values no CLI
/// accepts but the library does (0, negative, NaN).
const SHININESS: [f32; 10] = [
    32.0,
    1.0,
    8.0,
    1024.0,
    65536.0,
    7.5,
    0.5,
    0.0,
    -3.0,
    f32::NAN,
];

/// A lighting: a shininess from [`SHININESS`] and, one time in eight, an
/// arbitrary light direction (zero and NaN included). [`Lighting::new`]
/// must refuse what is out of range with a message; the shaders must still
/// survive such a lighting built field by field ([`Lighting::unchecked`]),
/// so the refused inputs are put into the default lighting and used anyway.
fn lighting(r: &mut Bytes) -> Lighting {
    let s = SHININESS[r.below(SHININESS.len())];
    let dir = if r.u8() < 32 { r.vec3() } else { Vec3::ONE };
    match Lighting::new(dir, Material::with_shininess(s)) {
        Ok(l) => l,
        Err(e) => {
            let bad = !(s.is_finite() && s > 0.0 && s <= segshade::MAX_SHININESS)
                || segshade_scene::normalize_any(dir) == Vec3::ZERO
                || !dir.is_finite();
            assert!(bad, "Lighting::new refused {dir}, {s}: {e}");
            assert!(!e.to_string().is_empty(), "an empty message");
            let mut m = *Lighting::default().material();
            m.shininess = s;
            Lighting::unchecked(dir, (dir + Vec3::Z).normalize(), m, None, 0.0)
        }
    }
}

/// A SIMD variant (reciprocal square root, batch width, batching strategy)
/// from one byte: 18 combinations, the default among them.
pub fn variant(b: u8) -> SimdOptions {
    SimdOptions {
        rsqrt: Rsqrt::all()[b as usize % Rsqrt::all().len()],
        batch: [Batch::Four, Batch::Eight, Batch::Sixteen][b as usize / 3 % 3],
        strategy: [Strategy::Span, Strategy::Triangle][b as usize / 9 % 2],
    }
}

/// OBJ bytes → `segshade_scene::obj::load_bytes` → a 16×16 render with the
/// pair the input picks (32×32 with every method and backend for the full
/// cross-check). A refused file must give a message naming the file and, if
/// it has one, a line that exists.
pub fn obj(data: &[u8]) {
    let name = Path::new("fuzz.obj");
    let mesh = match segshade::obj::load_bytes(data, name) {
        Ok(mesh) => mesh,
        Err(e) => {
            let message = e.to_string();
            assert!(message.starts_with("fuzz.obj:"), "{message}");
            assert!(!e.message.is_empty(), "an empty message");
            if let Some(line) = e.line {
                let lines = data.split(|&b| b == b'\n').count();
                assert!(
                    (1..=lines).contains(&line),
                    "line {line} of {lines}: {message}"
                );
            }
            return;
        }
    };
    mesh.validate().expect("a loaded mesh is valid");
    let (full, pairs) = selection(data);
    let Ok(scene) = Scene::new(&mesh, if full { 32 } else { 16 }, 32.0) else {
        return;
    };
    render_scene(&scene, &pairs, full, 1, &SimdOptions::default());
}

/// Renders `scene` with `pairs` (the SIMD backend in `variant`), capturing
/// intensities, checks each frame and what they share, and checks one frame
/// (chosen by `pick`) again without capture and, with `full`, on three
/// threads.
fn render_scene(
    scene: &Scene,
    pairs: &[(Method, Backend)],
    full: bool,
    pick: usize,
    variant: &SimdOptions,
) {
    let captured = RenderOptions {
        threads: 1,
        intensity: true,
    };
    let frames: Vec<Rendered> = pairs
        .iter()
        .map(|&(method, backend)| Rendered {
            method,
            backend,
            frame: segshade::render(scene, method, backend.with_simd(*variant), &captured)
                .unwrap_or_else(|e| panic!("{method} on {backend}: {e}")),
        })
        .collect();
    for r in &frames {
        check::frame(r);
    }
    check::agree(&frames);
    let r = &frames[if full { pick % frames.len() } else { 0 }];
    let plain = segshade::render(
        scene,
        r.method,
        r.backend.with_simd(*variant),
        &RenderOptions::default(),
    )
    .unwrap();
    check::capture_is_transparent(r, &plain);
    if !full {
        return;
    }
    let threaded = segshade::render(
        scene,
        r.method,
        r.backend.with_simd(*variant),
        &RenderOptions {
            threads: 3,
            intensity: true,
        },
    )
    .unwrap();
    assert!(
        threaded == r.frame,
        "{} on {}: three threads gave another frame",
        r.method,
        r.backend
    );
}

/// Arbitrary triangles (positions and normals: NaN, inf, huge, denormal,
/// coincident; Gouraud's shaders light the vertices) → every method and
/// backend, twice: drawn directly in screen space with
/// `segshade::seam::draw` (indices may be out of range), and as a mesh in
/// a scene (normalised, rotated, projected). The pairs are those the input
/// picks ([`FULL_CHECK_EVERY`]).
pub fn triangles(data: &[u8]) {
    let (full, pairs) = selection(data);
    // The SIMD variant comes from the last byte, which leaves the meaning
    // of every other byte as it was before there were variants.
    let simd = variant(data.last().copied().unwrap_or(0));
    let mut r = Bytes::new(data);
    let size = (1 + r.below(48) as u32, 1 + r.below(48) as u32);
    // Frames up to 48 pixels a side for the full cross-check, 24 otherwise.
    let size = if full {
        size
    } else {
        (size.0.min(24), size.1.min(24))
    };
    let flags = r.u8();
    let lit = lighting(&mut r);
    let count = 3 + r.below(10);
    let verts: Vec<ScreenVertex> = (0..count)
        .map(|_| {
            let (x, y, z, n) = (r.f32(), r.f32(), r.f32(), r.vec3());
            // Flag 2 once gave each vertex an arbitrary intensity; Gouraud's
            // shaders now light their vertices themselves, so those bytes
            // are read and dropped, which keeps every input's meaning.
            if flags & 2 != 0 {
                let _ = r.vec3();
            }
            ScreenVertex { x, y, z, n }
        })
        .collect();
    let tris: Vec<[u32; 3]> = (0..1 + r.below(16))
        .map(|_| [(); 3].map(|_| r.below(count + 1) as u32))
        .collect();
    let cull = if flags & 1 != 0 {
        Cull::Back
    } else {
        Cull::None
    };
    let pick = r.u8() as usize;

    // 1. Screen space.
    let options = RenderOptions {
        threads: 1,
        intensity: true,
    };
    let frames: Vec<Rendered> = pairs
        .iter()
        .map(|&(method, backend)| {
            let draw = Draw {
                size,
                verts: &verts,
                tris: &tris,
                cull,
                options,
            };
            Rendered {
                method,
                backend,
                frame: with_shader(method, backend.with_simd(simd), &lit, draw).unwrap(),
            }
        })
        .collect();
    for f in &frames {
        check::frame(f);
    }
    check::agree(&frames);
    let r0 = &frames[if full { pick % frames.len() } else { 0 }];
    let plain = with_shader(
        r0.method,
        r0.backend.with_simd(simd),
        &lit,
        Draw {
            size,
            verts: &verts,
            tris: &tris,
            cull,
            options: RenderOptions::default(),
        },
    )
    .unwrap();
    check::capture_is_transparent(r0, &plain);

    // 2. The same vertices as a mesh in a scene.
    let positions = verts.iter().map(|v| Vec3::new(v.x, v.y, v.z)).collect();
    let tris = tris.iter().map(|t| t.map(|i| i % count as u32)).collect();
    let mesh = if flags & 4 != 0 {
        Mesh::with_normals(positions, verts.iter().map(|v| v.n).collect(), tris)
    } else {
        Mesh::from_triangles(positions, tris)
    }
    .expect("indices are in range");
    let Ok(mut scene) = Scene::new(&mesh, size.0, 32.0) else {
        return;
    };
    scene.height = size.1;
    scene.lighting = lit;
    scene.model = if flags & 8 != 0 {
        // Any matrix at all, NaN included.
        Mat3::from_cols(r.vec3(), r.vec3(), r.vec3())
    } else {
        let turn = |r: &mut Bytes| r.u8() as f32 * (TAU / 256.0);
        Mat3::from_rotation_y(turn(&mut r)) * Mat3::from_rotation_x(turn(&mut r))
    };
    render_scene(&scene, &pairs, full, pick, &simd);
}

/// A random small mesh (3 to 12 vertices, tagged values: NaN, huge,
/// coincident; 1 to 16 triangles; normals computed or given) under a
/// camera-facing transform (its mean face normal turned toward the
/// camera, then a turn about the view axis, a scale and a shift inside the
/// view) → every method on the backend the input picks (both backends for
/// the full cross-check), on an image of 1 to 24 pixels a side, with back
/// faces culled or not, and under a local lighting (a point light — at
/// the eye, inside the mesh or anywhere — a local viewer, or both) when
/// the input's last byte asks for one (a light the scene refuses, such as
/// one at 10³⁰, keeps the default lighting).
pub fn scene(data: &[u8]) {
    let h = input_hash(data);
    let full = h.is_multiple_of(FULL_CHECK_EVERY);
    let backend = Backend::ALL[(h / FULL_CHECK_EVERY) as usize % Backend::ALL.len()];
    let simd = variant(data.last().copied().unwrap_or(0));
    let mut r = Bytes::new(data);
    let size = (1 + r.below(24) as u32, 1 + r.below(24) as u32);
    let flags = r.u8();
    let count = 3 + r.below(10);
    let positions: Vec<Vec3> = (0..count).map(|_| r.vec3()).collect();
    let normals: Vec<Vec3> = (0..count).map(|_| r.vec3()).collect();
    let tris: Vec<[u32; 3]> = (0..1 + r.below(16))
        .map(|_| [(); 3].map(|_| r.below(count) as u32))
        .collect();
    let mesh = if flags & 1 != 0 {
        Mesh::with_normals(positions, normals, tris)
    } else {
        Mesh::from_triangles(positions, tris)
    }
    .expect("indices are in range");
    let s = [32.0, 1.0, 7.5, 1024.0][r.below(4)];
    let Ok(mut scene) = Scene::new(&mesh, size.0, s) else {
        return;
    };
    scene.height = size.1;
    scene.cull = if flags & 2 != 0 {
        Cull::None
    } else {
        Cull::Back
    };
    // Turn the mean face normal toward the camera (+z), then about z.
    let facing: Vec3 = scene
        .mesh
        .triangles
        .iter()
        .filter_map(|t| {
            let [a, b, c] = t.map(|i| scene.mesh.positions[i as usize]);
            segshade_scene::face_normal(a, b, c)
        })
        .sum();
    let towards = if facing.length_squared() > 1e-12 && facing.is_finite() {
        Mat3::from_quat(glam::Quat::from_rotation_arc(facing.normalize(), Vec3::Z))
    } else {
        Mat3::IDENTITY
    };
    let spin = Mat3::from_rotation_z(r.u8() as f32 * (TAU / 256.0));
    let scale = [1.0, 0.5, 0.05, 1.2][r.below(4)];
    scene.model = Mat3::from_diagonal(Vec3::splat(scale)) * spin * towards;
    if flags & 4 != 0 {
        // A shift inside the view, applied as a camera move.
        let d = Vec3::new(r.u8() as f32 - 128.0, r.u8() as f32 - 128.0, 0.0) / 256.0;
        scene.camera.eye += d;
        scene.camera.target += d;
    }
    let pick = r.u8() as usize;
    // A local lighting (a point light, a local viewer or both) from one more
    // byte; an input that ends before it keeps the default.
    let light = r.u8();
    if light & 3 != 0 {
        let at = match (light >> 2) % 6 {
            0 => DEFAULT_POINT_LIGHT,
            1 => Vec3::new(0.0, 0.0, 1.2),
            2 => scene.camera.eye,
            3 => Vec3::new(0.3, -0.2, 0.1),
            4 => Vec3::new(1e30, 0.0, 0.0),
            _ => r.vec3(),
        };
        let source = match light & 1 {
            1 => Light::Point(at),
            _ => Light::DEFAULT,
        };
        let viewer = match light & 2 {
            2 => Viewer::Local,
            _ => Viewer::Infinite,
        };
        // A position that is not finite is refused: keep the default.
        if let Ok(lit) = scene.clone().lit_by(source, viewer) {
            scene = lit;
        }
    }
    let pairs: Vec<(Method, Backend)> = scene_pairs(full, backend)
        .into_iter()
        .filter(|&(m, b)| segshade::runnable(m, b, &scene.lighting).is_ok())
        .collect();
    render_scene(&scene, &pairs, full, pick, &simd);
}

/// Every method on `backend`, or on every backend with `full`.
fn scene_pairs(full: bool, backend: Backend) -> Vec<(Method, Backend)> {
    pairs().filter(|p| full || p.1 == backend).collect()
}

/// Pixels read on each side of a span's row for its start depths (a row
/// with margins once held the span; the inputs keep their meaning).
const ROW_MARGIN: usize = 8;

/// Shades one span as the rasterizer hands it over, from the start depths
/// `depth0`, through `segshade_testkit::shade`.
struct ShadeSpan<'a> {
    span: &'a Span,
    depth0: &'a [f32],
    capture: bool,
}

impl ShaderVisitor for ShadeSpan<'_> {
    type Output = Row;
    fn visit<S: SpanShader>(self, shader: &S) -> Row {
        segshade_testkit::shade(shader, self.span, |i| self.depth0[i], self.capture)
    }
}

/// Arbitrary span parameters (start values and increments of depth, normal
/// and intensity, NaN and inf included; lengths 0 to 256; a depth buffer
/// that passes, fails or mixes) → `SpanShader::shade_span` of every method
/// on every backend. Checks the depth rule (`segshade_testkit::check_row`:
/// exactly the pixels passing the depth test, `z + dz·i < depth` with one
/// multiply and one add, are written, with that depth, an opaque colour and
/// a finite intensity in `[0, 1]` matching it); that
/// capture does not change the colours; that scalar `hybrid:1` equals
/// `phong`; and that every other backend matches the scalar one
/// ([`span_tolerance`]) where the span is tame. Each input shades the
/// method its hash picks on every backend that has it (and `phong` beside
/// `hybrid:1`); one in [`FULL_CHECK_EVERY`] shades every method.
pub fn span(data: &[u8]) {
    let (full, picked) = selection(data);
    let span_pairs: Vec<(Method, Backend)> = if full {
        picked
    } else {
        let m = picked[0].0;
        let mut methods = vec![m];
        if m == Method::Hybrid(1) {
            methods.push(Method::Phong);
        }
        pairs().filter(|p| methods.contains(&p.0)).collect()
    };
    let simd = variant(data.last().copied().unwrap_or(0));
    let mut r = Bytes::new(data);
    let width = 1 + r.below(256);
    let x0 = r.below(width + 1);
    let x1 = x0 + r.below(width + 1 - x0);
    let span = Span {
        y: 0,
        x0: x0 as u32,
        x1: x1 as u32,
        z: r.f32(),
        dz: r.f32(),
        n: r.vec3(),
        dn: r.vec3(),
        c: r.vec3(),
        dc: r.vec3(),
        ..Span::default()
    };
    let lit = lighting(&mut r);
    let depth_mode = r.u8() % 4;
    // The start depths of a row of `width` pixels with 8 more on each side
    // (read in that order, so that every input keeps its meaning); the span
    // sees those of its own pixels.
    let row_depth: Vec<f32> = (0..width + 2 * ROW_MARGIN)
        .map(|i| match depth_mode {
            0 => f32::INFINITY,
            1 => 0.5,
            2 if i % 2 == 0 => f32::NEG_INFINITY,
            2 => f32::INFINITY,
            _ => r.f32(),
        })
        .collect();
    let depth0 = &row_depth[ROW_MARGIN + x0..ROW_MARGIN + x1];

    let mut rows: Vec<(Method, Backend, Row)> = Vec::new();
    for (method, backend) in span_pairs {
        let what = format!("{method} on {backend} ({simd}), {span:?}");
        let shade = |capture| ShadeSpan {
            span: &span,
            depth0,
            capture,
        };
        let row = with_shader(method, backend.with_simd(simd), &lit, shade(true)).unwrap();
        if let Err(e) = segshade_testkit::check_row(&span, |i| depth0[i], &row) {
            panic!("{what}: {e}");
        }
        let plain = with_shader(method, backend.with_simd(simd), &lit, shade(false)).unwrap();
        assert!(
            plain.color == row.color,
            "{what}: capture changed the colours"
        );
        assert!(
            plain
                .depth
                .iter()
                .map(|d| d.to_bits())
                .eq(row.depth.iter().map(|d| d.to_bits())),
            "{what}: capture changed the depths"
        );
        rows.push((method, backend, row));
    }

    let find = |m: Method, b: Backend| rows.iter().find(|r| r.0 == m && r.1 == b).map(|r| &r.2);
    if let (Some(h), Some(p)) = (
        find(Method::Hybrid(1), Backend::Scalar),
        find(Method::Phong, Backend::Scalar),
    ) {
        assert!(
            h.color == p.color,
            "scalar hybrid:1 and phong colours differ: {span:?}"
        );
        let (hi, pi) = (captured(h), captured(p));
        if let Some(i) = check::first_apart(hi, pi) {
            panic!(
                "scalar hybrid:1 and phong intensities differ at pixel {i}: {} vs {}, {span:?}",
                hi[i], pi[i]
            );
        }
    }
    if tame(&span) {
        for (method, backend, row) in &rows {
            let (Some(tol), Some(scalar)) = (
                span_tolerance(*method, *backend, &simd, &lit, &span),
                find(*method, Backend::Scalar),
            ) else {
                continue;
            };
            // As the SIMD twin tests compare: colours within ⌊tol⌋ + 1 levels
            // (equal when tol = 0), intensities within max(tol, 1e-3) levels.
            let levels = if tol == 0.0 {
                0
            } else {
                tol.floor().min(254.0) as u8 + 1
            };
            for (i, (a, b)) in captured(row).iter().zip(captured(scalar)).enumerate() {
                let (ca, cb) = (row.color[i].to_le_bytes(), scalar.color[i].to_le_bytes());
                assert!(
                    ca.iter().zip(&cb).all(|(x, y)| x.abs_diff(*y) <= levels),
                    "{method} on {backend} ({simd}): colour {ca:?} vs scalar {cb:?} at pixel {i} (tolerance {levels}), {span:?}"
                );
                let d = ((*a - *b).abs().max_element() * 255.0) as f64;
                assert!(
                    d <= tol.max(1e-3),
                    "{method} on {backend} ({simd}) differs from scalar at pixel {i}: {a} vs {b} ({d} levels, tolerance {tol}), {span:?}"
                );
            }
        }
    }
}

/// The intensities of a row shaded with capture.
fn captured(row: &Row) -> &[Vec3] {
    row.intensity.as_deref().expect("shaded with capture")
}

/// Whether a span is in the range where backends are expected to agree to a
/// tolerance: finite, moderate values and interpolated normals of length
/// well above zero at every pixel (near zero length, a fast reciprocal
/// square root and `1/sqrt` may fall on either side of the zero-normal rule).
fn tame(span: &Span) -> bool {
    let moderate = |v: Vec3| v.is_finite() && v.abs().max_element() < 1e3;
    let ok = [span.n, span.dn, span.c, span.dc].into_iter().all(moderate)
        && span.z.is_finite()
        && span.dz.is_finite();
    ok && (0..span.len()).all(|i| span.normal_at(i).length_squared() > 1e-4)
}

/// [`backend_tolerance`] on `span`, which for `adaptive:T` adds what the
/// backends' placements may differ by: the SIMD backend lights a narrow
/// group at every pixel (and a step below 8 by Phong's kernel) where the
/// scalar one places segments (`Costs::LANES` against `Costs::SCALAR`,
/// `docs/method.md` §3.10), so at such a pixel one side is Phong and the
/// other an interpolation. The scalar pixel is within `T` plus its fill's
/// rounding of exact, exact within the scalar Phong's rounding of scalar
/// Phong, and that within the twin tolerance of the SIMD Phong; both
/// roundings are bounded here over the whole span, which contains every
/// segment of it. Where both place alike, the twin tolerance alone holds,
/// as the SIMD twin tests check with matched costs.
pub fn span_tolerance(
    method: Method,
    backend: Backend,
    variant: &SimdOptions,
    lighting: &Lighting,
    span: &Span,
) -> Option<f64> {
    let tol = backend_tolerance(method, backend, variant, lighting)?;
    let Method::Adaptive(t) = method else {
        return Some(tol);
    };
    let Some(last) = span.len().checked_sub(1) else {
        return Some(tol);
    };
    let phong = (0..span.len())
        .map(|i| segshade_reference::bounds::phong(lighting, span, i))
        .fold(0.0, f64::max);
    let fill = segshade_reference::bounds::fill_rounding(lighting, span, 0, last);
    Some(tol + t as f64 / 100.0 + 255.0 * (phong + fill))
}

/// How far `backend`'s float intensity may be from the scalar one for
/// `method` on a tame span, in 8-bit levels, or `None` when not compared
/// (the scalar backend itself; lightings outside the derivation's range).
///
/// The SIMD tolerance is the one its own twin tests use,
/// [`segshade::twin_tolerance`] (derived in `docs/method.md` §3.5); Flat
/// and Gouraud are exact. Like the twin tests, it is for shininess `s ≥ 1`.
pub fn backend_tolerance(
    method: Method,
    backend: Backend,
    variant: &SimdOptions,
    lighting: &Lighting,
) -> Option<f64> {
    match backend {
        Backend::Scalar => None,
        Backend::Simd(_) => {
            let m = lighting.material();
            let s = m.shininess as f64;
            // The derivation needs `s ≥ 1`: below, `x^s` has an infinite
            // slope at `x = 0`, so where `N·H` crosses 0 an ulp of rounding
            // in the base (the backends' dot products round differently)
            // becomes `ks·ulp^s` of intensity — 0.014 level at `s = 0.5`
            // (fuzz/regressions/span/simd-phong-nonunit-light).
            if !(s.is_finite() && s >= 1.0 && lighting.l().is_finite()) {
                return None;
            }
            match method {
                Method::Flat
                | Method::Gouraud
                | Method::Null
                | Method::Floor
                | Method::FloorSpans => Some(0.0),
                // No twin tolerance is derived for these yet: each backend
                // is checked against its own bounds and the range rules.
                Method::Exact
                | Method::Taylor
                | Method::Hermite(_)
                | Method::Coarse(_)
                | Method::CoarseReplicate(_) => None,
                // Adaptive: where both backends place alike (one placement
                // code) they light and fill as the hybrid does; where they
                // do not, `span_tolerance` adds the budget.
                Method::Phong | Method::Hybrid(_) | Method::Adaptive(_) => {
                    Some(segshade::twin_tolerance(variant.rsqrt, lighting))
                }
            }
        }
    }
}
