//! `segshade`: render a figure or an OBJ file with any method, or compare
//! methods' frame time and error against `exact`.
//!
//! A thin shell over the `segshade` library: parsing, validation with clear
//! messages and a non-zero exit, PNG output, timing and scoring.
#![forbid(unsafe_code)]

mod compare;
mod image;
mod limits;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};
use segshade::{Backend, Cull, Figure, Light, MAX_SIZE, Scene, Variant, Viewer};

#[derive(Parser)]
#[command(
    name = "segshade",
    version,
    about = "Hybrid Phong/Gouraud shading by digital segments, measured against exact Phong"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render one frame to a PNG file.
    Render(RenderArgs),
    /// Time methods and score them against `exact`.
    ///
    /// Errors are against scalar `exact`: per colour channel in 8-bit levels
    /// over the covered pixels (max, mean, RMSE, PSNR, share over 1 level;
    /// `float` on the intensity before quantisation), and `flip`
    /// (`flip_mean` in JSON), the mean LDR-FLIP of the colours over the
    /// whole image at 67.02 pixels per degree (a perceptual difference in
    /// [0, 1], 0 for identical frames; Andersson et al., HPG 2020).
    Compare(compare::CompareArgs),
}

/// What to draw: a figure at a triangle count, or an OBJ file.
#[derive(Args, Clone, Debug)]
pub struct SceneArgs {
    /// The figure to draw.
    #[arg(long, default_value = "teapot", value_parser = parse_figure, conflicts_with = "obj")]
    figure: Figure,
    /// Target triangle count of the figure (the real count is reported).
    #[arg(long, default_value_t = 1000, value_parser = clap::value_parser!(u64).range(1..=10_000_000))]
    n: u64,
    /// Draw this OBJ file instead of a figure.
    #[arg(long)]
    obj: Option<PathBuf>,
    /// Image width and height in pixels.
    #[arg(long, default_value_t = 1024, value_parser = clap::value_parser!(u32).range(1..=MAX_SIZE as i64))]
    size: u32,
    /// Phong exponent n_s (finite, 0 < S ≤ 65536).
    #[arg(long, default_value_t = 32.0, value_parser = parse_shininess)]
    shininess: f32,
    /// The light: directional (toward (1, 1, 1), the default),
    /// directional:x,y,z, point (a point light at (2, 2, 2)) or point:x,y,z
    /// (world coordinates: the figure fills the unit ball, the camera is at
    /// (0, 0, 3)). A point light computes L per pixel.
    #[arg(long, default_value = "directional", value_parser = parse_light)]
    light: Light,
    /// The viewer: infinite (along +z, the default) or local (at the
    /// camera's eye, V and H per pixel).
    #[arg(long, default_value = "infinite", value_parser = parse_viewer)]
    viewer: Viewer,
    /// Which faces to drop: back (faces wound clockwise on screen) or none.
    #[arg(long, default_value = "back", value_parser = parse_cull)]
    cull: Cull,
    /// Memory the image buffers may take, in bytes or with a suffix
    /// (K, M, G, T; KiB, MiB, GiB, TiB; KB, MB, GB, TB). Default: half of
    /// the machine's physical memory (MemTotal in /proc/meminfo; 4 GiB
    /// where that cannot be read).
    #[arg(long, value_parser = limits::parse_bytes)]
    max_memory: Option<u64>,
}

impl SceneArgs {
    /// The scene, and the figure's name and target count for reports,
    /// after checking that its image buffers (`bytes_per_pixel` for the
    /// command) fit the memory budget: refused before any work.
    fn build(&self, bytes_per_pixel: u64) -> Result<(Scene, String, Option<u64>), String> {
        limits::check_memory(self.size, self.size, bytes_per_pixel, self.max_memory)?;
        let (mesh, name, n) = match &self.obj {
            Some(path) => {
                let loaded = segshade::obj::load_with_notes(path).map_err(|e| e.to_string())?;
                for note in &loaded.notes {
                    eprintln!("segshade: note: {note}");
                }
                (loaded.mesh, path.display().to_string(), None)
            }
            None => (
                self.figure.mesh(self.n as usize),
                self.figure.to_string(),
                Some(self.n),
            ),
        };
        let mut scene = Scene::new(&mesh, self.size, self.shininess)
            .and_then(|s| s.lit_by(self.light, self.viewer))
            .map_err(|e| format!("{name}: {e}"))?;
        scene.cull = self.cull;
        // The figures are wound counter-clockwise (pinned by the scene
        // crate's tests); a file may be wound either way.
        if self.cull == Cull::Back
            && self.obj.is_some()
            && let Some(w) = scene.mesh.winding().warning()
        {
            eprintln!("segshade: warning: {name}: {w}");
        }
        Ok((scene, name, n))
    }
}

#[derive(Args)]
struct RenderArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Shading method: exact, phong, gouraud, flat, taylor, hybrid:L,
    /// adaptive or adaptive:T (T in 8-bit levels, e.g. adaptive:0.5), optionally
    /// with a SIMD variant after `@` (e.g. hybrid:8@b4+estimate; tokens as
    /// in compare), which needs --backend simd.
    #[arg(long, default_value = "hybrid:8", value_parser = compare::parse_variant)]
    method: Variant,
    /// Backend.
    #[arg(long, default_value = "scalar", value_parser = parse_backend)]
    backend: Backend,
    /// Threads (1 = the calling thread).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=256))]
    threads: u32,
    /// Output PNG file.
    #[arg(long)]
    out: PathBuf,
}

fn parse_figure(s: &str) -> Result<Figure, String> {
    s.parse()
        .map_err(|e: segshade::ParseFigureError| e.to_string())
}

fn parse_backend(s: &str) -> Result<Backend, String> {
    s.parse()
        .map_err(|e: segshade::ParseMethodError| e.to_string())
}

fn parse_light(s: &str) -> Result<Light, String> {
    s.parse().map_err(|e: segshade::InputError| e.to_string())
}

fn parse_viewer(s: &str) -> Result<Viewer, String> {
    s.parse().map_err(|e: segshade::InputError| e.to_string())
}

fn parse_cull(s: &str) -> Result<Cull, String> {
    match s {
        "back" => Ok(Cull::Back),
        "none" => Ok(Cull::None),
        _ => Err(format!("unknown culling '{s}' (expected back or none)")),
    }
}

fn parse_shininess(s: &str) -> Result<f32, String> {
    match s.parse::<f32>() {
        Ok(v) if v.is_finite() && v > 0.0 && v <= 65536.0 => Ok(v),
        Ok(v) => Err(format!("shininess {v} is outside (0, 65536]")),
        Err(_) => Err(format!("'{s}' is not a number")),
    }
}

fn run_render(a: &RenderArgs) -> Result<(), String> {
    if a.backend == Backend::Scalar && !a.method.is_default() {
        return Err(format!(
            "the SIMD variant in '{}' needs --backend simd",
            a.method
        ));
    }
    let (scene, name, _) = a.scene.build(limits::RENDER_BYTES_PER_PIXEL)?;
    let frame = segshade::render(
        &scene,
        a.method.method,
        a.method.on(a.backend),
        &segshade::RenderOptions {
            threads: a.threads as usize,
            intensity: false,
        },
    )
    .map_err(|e| e.to_string())?;
    image::write_png(&a.out, &frame)?;
    let s = frame.stats;
    eprintln!(
        "{name}: {} triangles: {} drawn, {} culled, {}; {} pixels shaded; wrote {}",
        s.triangles,
        s.drawn,
        s.culled,
        skipped(&s),
        s.pixels,
        a.out.display()
    );
    warn_skipped(&s);
    Ok(())
}

/// The skipped triangles, by cause: `3 skipped (2 degenerate, 1 offscreen)`,
/// or `0 skipped`. Shared by `render` and `compare`.
pub(crate) fn skipped(s: &segshade::RenderStats) -> String {
    let causes = [
        (s.invalid, "invalid (NaN or infinite vertex)"),
        (s.degenerate, "degenerate (zero area)"),
        (s.offscreen, "offscreen"),
        (s.near, "at the near plane"),
        (s.guard, "beyond the guard band"),
    ];
    let total: u64 = causes.iter().map(|c| c.0).sum();
    let parts: Vec<String> = causes
        .iter()
        .filter(|c| c.0 > 0)
        .map(|(k, what)| format!("{k} {what}"))
        .collect();
    if parts.is_empty() {
        format!("{total} skipped")
    } else {
        format!("{total} skipped ({})", parts.join(", "))
    }
}

/// Says on stderr what was skipped for a reason the user can fix in the mesh.
pub(crate) fn warn_skipped(s: &segshade::RenderStats) {
    if s.invalid > 0 {
        eprintln!(
            "segshade: warning: {} triangles with NaN or infinite vertices were skipped",
            s.invalid
        );
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Render(a) => run_render(a),
        Command::Compare(a) => compare::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("segshade: error: {e}");
            ExitCode::FAILURE
        }
    }
}
