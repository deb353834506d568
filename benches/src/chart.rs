//! The speed-against-error chart (`speed_vs_error.svg` and `.png`): frame
//! time against error, one point per method, segment length, backend and
//! rsqrt variant, one row per figure with RMSE and max error side by side.
//!
//! Made to be read: log axes with 1-2-5 ticks in plain numbers, each time
//! with its 95 % interval as a horizontal bar, errors of exactly 0 on their
//! own row at the bottom ("0 (exact)") instead of a log axis' floor, the
//! Pareto front drawn as a staircase, the paper's method ringed, the
//! front's points and then the paper's labelled wherever a label fits
//! without touching another or a point ([`place_labels`]), and one legend
//! for the whole chart. Every point's numbers are in
//! `speed_vs_error.csv` beside it.
//!
//! Text is set in DejaVu Sans shipped in `assets/fonts/` (registered with
//! plotters from bytes), so that the PNG needs no system font (docs/design.md §8).

use std::ops::Range;
use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::coord::ranged1d::{KeyPointHint, NoDefaultFormatting, Ranged, ValueFormatter};
use plotters::prelude::*;

/// One variant's frame time and error on one figure.
#[derive(Clone, Debug)]
pub struct Point {
    /// The figure, e.g. `sphere (n = 1000, 1024²)`: one row of the chart each.
    pub figure: String,
    /// `hybrid:8`, `phong`, `hybrid:8 b4`, ...
    pub label: String,
    /// `scalar` or `simd`.
    pub backend: String,
    /// The series the point belongs to (its colour): one of [`SERIES`].
    pub series: String,
    /// Median frame time, ms.
    pub ms: f64,
    /// Lower end of the 95 % interval of that median, ms.
    pub ms_lo: f64,
    /// Upper end of the 95 % interval of that median, ms.
    pub ms_hi: f64,
    /// RMSE against exact, 8-bit levels (exact itself has 0).
    pub rmse: f64,
    /// Max error against exact, 8-bit levels.
    pub max_err: f64,
    /// Mean FLIP against exact (Andersson et al. 2020), in `[0, 1]`.
    pub flip: f64,
    /// The paper's method (hybrid on the scalar backend): ringed.
    pub paper: bool,
}

/// The series of the chart, in legend order, with their colours.
pub const SERIES: [(&str, RGBColor); 4] = [
    ("scalar", RGBColor(30, 80, 200)),
    ("simd newton", RGBColor(210, 30, 30)),
    ("simd estimate", RGBColor(230, 130, 0)),
    ("simd sqrt rsqrt", RGBColor(130, 40, 170)),
];

/// The colour of points whose series is not in [`SERIES`].
const OTHER: RGBColor = RGBColor(90, 90, 90);

/// The points not dominated by another (faster and at most as wrong, or as
/// fast and less wrong), by time.
pub fn pareto(points: &[Point], err: impl Fn(&Point) -> f64) -> Vec<Point> {
    let mut v: Vec<Point> = points
        .iter()
        .filter(|p| {
            !points
                .iter()
                .any(|q| (q.ms < p.ms && err(q) <= err(p)) || (q.ms <= p.ms && err(q) < err(p)))
        })
        .cloned()
        .collect();
    v.sort_by(|a, b| a.ms.total_cmp(&b.ms));
    v
}

/// A rectangle in pixels, `x0 ≤ x < x1`, `y0 ≤ y < y1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rect {
    /// Left.
    pub x0: i32,
    /// Top.
    pub y0: i32,
    /// Right (exclusive).
    pub x1: i32,
    /// Bottom (exclusive).
    pub y1: i32,
}

impl Rect {
    /// Whether the two rectangles share a pixel.
    pub fn intersects(&self, o: &Rect) -> bool {
        self.x0 < o.x1 && o.x0 < self.x1 && self.y0 < o.y1 && o.y0 < self.y1
    }

    /// Whether `o` lies inside this rectangle.
    pub fn contains(&self, o: &Rect) -> bool {
        self.x0 <= o.x0 && o.x1 <= self.x1 && self.y0 <= o.y0 && o.y1 <= self.y1
    }

    /// The rectangle grown by `d` pixels on every side.
    pub fn grown(&self, d: i32) -> Rect {
        Rect {
            x0: self.x0 - d,
            y0: self.y0 - d,
            x1: self.x1 + d,
            y1: self.y1 + d,
        }
    }
}

/// Places a label of size `sizes[i]` (w, h) beside each anchor point,
/// greedily in the given order: each label takes the first of a ring of
/// positions around its anchor — right, left, above and below, alternately
/// up and down, then the same farther out — whose box lies inside `area` and
/// meets no box already placed and no `obstacle` (the point markers). A
/// label with no free position is left out (`None`). No two placed boxes
/// intersect.
pub fn place_labels(
    anchors: &[(i32, i32)],
    sizes: &[(i32, i32)],
    obstacles: &[Rect],
    area: Rect,
) -> Vec<Option<Rect>> {
    let mut placed: Vec<Rect> = Vec::new();
    let mut out = Vec::with_capacity(anchors.len());
    for (&(x, y), &(w, h)) in anchors.iter().zip(sizes) {
        let mut chosen = None;
        'rings: for d in [6, 16, 28, 44] {
            let candidates = [
                (x + d, y - h - d / 2),     // right, above
                (x + d, y + d / 2),         // right, below
                (x - d - w, y - h - d / 2), // left, above
                (x - d - w, y + d / 2),     // left, below
                (x - w / 2, y - h - d),     // above
                (x - w / 2, y + d),         // below
                (x + d, y - h / 2),         // right
                (x - d - w, y - h / 2),     // left
            ];
            for (x0, y0) in candidates {
                let r = Rect {
                    x0,
                    y0,
                    x1: x0 + w,
                    y1: y0 + h,
                };
                let free = area.contains(&r)
                    && !placed.iter().any(|p| p.grown(1).intersects(&r))
                    && !obstacles.iter().any(|o| o.intersects(&r));
                if free {
                    chosen = Some(r);
                    break 'rings;
                }
            }
        }
        if let Some(r) = chosen {
            placed.push(r);
        }
        out.push(chosen);
    }
    out
}

/// Tick values of a log axis over `lo..hi`: 1, 2 and 5 times powers of ten
/// (bold), or only powers of ten when those would be more than `max`; the
/// other integer multiples of the powers of ten for light grid lines.
pub fn log_ticks(lo: f64, hi: f64, max: usize, bold: bool) -> Vec<f64> {
    if !(lo > 0.0 && hi > lo && lo.is_finite() && hi.is_finite()) {
        return Vec::new();
    }
    let within = |m: &[f64]| -> Vec<f64> {
        let (e0, e1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
        let mut v = Vec::new();
        for e in e0..=e1 {
            for &k in m {
                let t = k * 10f64.powi(e);
                // Round off the power's representation error (0.1 × 3 ...).
                let t = format!("{t:.12e}").parse::<f64>().unwrap_or(t);
                if t >= lo * (1.0 - 1e-9) && t <= hi * (1.0 + 1e-9) {
                    v.push(t);
                }
            }
        }
        v
    };
    let steps: [&[f64]; 3] = [&[1.0, 2.0, 5.0], &[1.0], &[1.0, 1.5, 2.0, 3.0, 5.0, 7.0]];
    let mut bold_ticks = within(steps[0]);
    if bold_ticks.len() > max.max(2) {
        bold_ticks = within(steps[1]);
    } else if bold_ticks.len() < 2 {
        bold_ticks = within(steps[2]);
    }
    if bold {
        return bold_ticks;
    }
    within(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0])
        .into_iter()
        .filter(|t| !bold_ticks.iter().any(|b| (b / t - 1.0).abs() < 1e-9))
        .collect()
}

/// A number as a tick label: plain decimals, at most three significant
/// digits, no trailing zeros (`0.05`, `0.5`, `1`, `20`, `1500`).
pub fn plain(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = (2 - v.abs().log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// A log axis over `lo..hi` ticked by [`log_ticks`]; with `zero`, exactly 0
/// gets its own row at the axis' start, below a gap ([`ZERO_ROW`]).
#[derive(Clone, Debug)]
struct LogAxis {
    lo: f64,
    hi: f64,
    zero: bool,
}

/// The share of a y axis given to the row of exact zeros and its gap.
const ZERO_ROW: f64 = 0.1;

impl LogAxis {
    fn position(&self, v: f64) -> f64 {
        let start = if self.zero { ZERO_ROW } else { 0.0 };
        if v <= 0.0 {
            return if self.zero { 0.0 } else { -0.02 };
        }
        let t = (v.log10() - self.lo.log10()) / (self.hi.log10() - self.lo.log10());
        start + (1.0 - start) * t
    }
}

impl Ranged for LogAxis {
    type FormatOption = NoDefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        let t = self.position(*v);
        limit.0 + (t * (limit.1 - limit.0) as f64).round() as i32
    }

    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        let bold = !hint.weight().allow_light_points();
        let mut v = log_ticks(self.lo, self.hi, hint.max_num_points(), bold);
        if bold && self.zero {
            v.insert(0, 0.0);
        }
        v
    }

    fn range(&self) -> Range<f64> {
        self.lo..self.hi
    }
}

impl ValueFormatter<f64> for LogAxis {
    fn format(v: &f64) -> String {
        if *v == 0.0 {
            "0 (exact)".into()
        } else {
            plain(*v)
        }
    }
}

/// The axis range of some positive values: 1-2-5 ticks need a little room.
fn bounds(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = v
        .filter(|x| x.is_finite() && *x > 0.0)
        .fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x), b.max(x)));
    if lo > hi {
        (0.1, 10.0)
    } else if lo == hi {
        (lo / 2.0, hi * 2.0)
    } else {
        let pad = (hi / lo).powf(0.06).max(1.15);
        (lo / pad, hi * pad)
    }
}

/// The chart's size: one row per figure under a header with the legend.
const WIDTH: u32 = 2280;
const HEADER: u32 = 70;
const ROW: u32 = 560;

/// The chart font, DejaVu Sans cut to ASCII and a few symbols.
static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans-subset.ttf");

/// Registers [`FONT`] with plotters as `sans-serif` (once).
fn register_font() -> Result<(), String> {
    static DONE: OnceLock<Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
            .map_err(|_| "the chart font (assets/fonts/) is not a valid font".to_string())
    })
    .clone()
}

/// Draws the chart into `stem.svg` and `stem.png` (an extension `stem` has
/// is replaced): one row per figure (in order of first appearance), RMSE,
/// max error and mean FLIP side by side.
pub fn draw(points: &[Point], stem: &Path) -> Result<(), String> {
    register_font()?;
    let mut figures: Vec<&str> = Vec::new();
    for p in points {
        if !figures.contains(&p.figure.as_str()) {
            figures.push(&p.figure);
        }
    }
    let size = (WIDTH, HEADER + ROW * figures.len().max(1) as u32);
    let svg = stem.with_extension("svg");
    {
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        draw_on(&root, points, &figures).map_err(|e| format!("{}: {e}", svg.display()))?;
        root.present()
            .map_err(|e| format!("{}: {e}", svg.display()))?;
    }
    let png = stem.with_extension("png");
    let mut rgb = vec![0u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        draw_on(&root, points, &figures).map_err(|e| format!("{}: {e}", png.display()))?;
        root.present()
            .map_err(|e| format!("{}: {e}", png.display()))?;
    }
    let rgba: Vec<u8> = rgb
        .chunks_exact(3)
        .flat_map(|p| [p[0], p[1], p[2], 255])
        .collect();
    segshade::image::write_png(&png, size.0, size.1, &rgba)
}

fn series_colour(series: &str) -> RGBColor {
    SERIES
        .iter()
        .find(|(s, _)| *s == series)
        .map_or(OTHER, |(_, c)| *c)
}

/// A darker shade of a series colour, for text on white.
fn ink(c: RGBColor) -> RGBColor {
    RGBColor(
        (c.0 as f64 * 0.75) as u8,
        (c.1 as f64 * 0.75) as u8,
        (c.2 as f64 * 0.75) as u8,
    )
}

fn draw_on<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    points: &[Point],
    figures: &[&str],
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(e)?;
    let (header, body) = root.split_vertically(HEADER);
    legend(&header).map_err(e)?;
    let rows = body.split_evenly((figures.len().max(1), 3));
    type Err = fn(&Point) -> f64;
    let columns: [(&str, Err); 3] = [
        ("RMSE", |p| p.rmse),
        ("max error", |p| p.max_err),
        ("mean FLIP", |p| p.flip),
    ];
    for (r, fig) in figures.iter().enumerate() {
        let pts: Vec<Point> = points
            .iter()
            .filter(|p| p.figure == *fig)
            .cloned()
            .collect();
        for (c, (name, err)) in columns.iter().enumerate() {
            panel(&rows[r * 3 + c], root, fig, name, &pts, *err)?;
        }
    }
    Ok(())
}

/// The legend, once for the whole chart, in the header.
fn legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    area.draw(&Text::new(
        "Median frame time and error against exact Phong, one point per method and variant \
         (every number in speed_vs_error.csv)",
        (20, 8),
        ("sans-serif", 20).into_font(),
    ))?;
    let font: TextStyle = ("sans-serif", 15).into_font().into();
    let y = 48;
    let mut x = 20;
    for (name, c) in SERIES {
        area.draw(&Circle::new((x + 5, y), 5, c.filled()))?;
        area.draw(&Text::new(name, (x + 16, y - 9), font.clone()))?;
        x += 32 + area.estimate_text_size(name, &font)?.0 as i32;
    }
    x += 10;
    area.draw(&PathElement::new(
        vec![
            (x, y - 6),
            (x + 12, y - 6),
            (x + 12, y + 6),
            (x + 24, y + 6),
        ],
        BLACK.stroke_width(2),
    ))?;
    let t = "Pareto front";
    area.draw(&Text::new(t, (x + 32, y - 9), font.clone()))?;
    x += 52 + area.estimate_text_size(t, &font)?.0 as i32;
    area.draw(&Circle::new((x + 8, y), 9, BLACK.stroke_width(2)))?;
    area.draw(&Circle::new((x + 8, y), 4, SERIES[0].1.filled()))?;
    let t = "the paper's method (hybrid, scalar)";
    area.draw(&Text::new(t, (x + 24, y - 9), font.clone()))?;
    x += 44 + area.estimate_text_size(t, &font)?.0 as i32;
    area.draw(&PathElement::new(
        vec![(x, y), (x + 24, y)],
        BLACK.stroke_width(1),
    ))?;
    area.draw(&PathElement::new(
        vec![(x, y - 4), (x, y + 4)],
        BLACK.stroke_width(1),
    ))?;
    area.draw(&PathElement::new(
        vec![(x + 24, y - 4), (x + 24, y + 4)],
        BLACK.stroke_width(1),
    ))?;
    area.draw(&Text::new(
        "95 % interval of the median time",
        (x + 32, y - 9),
        font,
    ))?;
    Ok(())
}

/// One panel: `err` of the figure's points against their frame time.
fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    root: &DrawingArea<DB, Shift>,
    fig: &str,
    name: &str,
    pts: &[Point],
    err: fn(&Point) -> f64,
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let (x0, x1) = bounds(
        pts.iter()
            .flat_map(|p| [p.ms, p.ms_lo, p.ms_hi])
            .filter(|v| v.is_finite()),
    );
    let (y0, y1) = bounds(pts.iter().map(err));
    let zero = pts.iter().any(|p| err(p) == 0.0);
    let x_axis = LogAxis {
        lo: x0,
        hi: x1,
        zero: false,
    };
    let y_axis = LogAxis {
        lo: y0,
        hi: y1,
        zero,
    };
    let mut chart = ChartBuilder::on(area)
        .caption(format!("{fig}: {name}"), ("sans-serif", 20))
        .margin(14)
        .margin_right(24)
        .x_label_area_size(48)
        .y_label_area_size(84)
        .build_cartesian_2d(x_axis, y_axis)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_labels(10)
        .y_labels(10)
        .x_desc("median frame time, ms (log scale)")
        .y_desc(format!("{name}, 8-bit levels (log scale)"))
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 16))
        .bold_line_style(RGBColor(215, 215, 215))
        .light_line_style(RGBColor(242, 242, 242))
        .draw()
        .map_err(e)?;
    let (xr, yr) = chart.plotting_area().get_pixel_range();
    let (px0, px1, py0, py1) = (xr.start, xr.end, yr.start, yr.end);
    // The row of exact zeros, set apart by a dashed line.
    if zero {
        let (_, yz) = chart.backend_coord(&(x0, 0.0));
        let (_, yl) = chart.backend_coord(&(x0, y0));
        let ym = (yz + yl) / 2;
        let mut x = px0;
        while x < px1 {
            root.draw(&PathElement::new(
                vec![(x, ym), ((x + 6).min(px1), ym)],
                RGBColor(120, 120, 120).stroke_width(1),
            ))
            .map_err(e)?;
            x += 10;
        }
    }
    // The Pareto front, as a staircase: each point dominates what lies to
    // its right and above.
    let front = pareto(pts, err);
    let mut stairs = Vec::new();
    for (i, p) in front.iter().enumerate() {
        stairs.push((p.ms, err(p)));
        if let Some(q) = front.get(i + 1) {
            stairs.push((q.ms, err(p)));
        }
    }
    chart
        .draw_series(LineSeries::new(stairs, BLACK.stroke_width(2)))
        .map_err(e)?;
    // Error bars, then the points, then the rings.
    for p in pts {
        if !(p.ms_lo.is_finite() && p.ms_hi.is_finite() && p.ms_hi > p.ms_lo) {
            continue;
        }
        let c = series_colour(&p.series);
        let y = err(p);
        let style = c.mix(0.8).stroke_width(1);
        chart
            .draw_series([PathElement::new(vec![(p.ms_lo, y), (p.ms_hi, y)], style)])
            .map_err(e)?;
        for end in [p.ms_lo, p.ms_hi] {
            let (bx, by) = chart.backend_coord(&(end, y));
            root.draw(&PathElement::new(vec![(bx, by - 4), (bx, by + 4)], style))
                .map_err(e)?;
        }
    }
    chart
        .draw_series(
            pts.iter()
                .map(|p| Circle::new((p.ms, err(p)), 4, series_colour(&p.series).filled())),
        )
        .map_err(e)?;
    chart
        .draw_series(
            pts.iter()
                .filter(|p| p.paper)
                .map(|p| Circle::new((p.ms, err(p)), 9, BLACK.stroke_width(2))),
        )
        .map_err(e)?;
    // Labels on the front, then on the paper's method, each placed clear of
    // the others and of the points (or left out).
    let font: TextStyle = ("sans-serif", 14).into_font().into();
    let same = |a: &Point, b: &Point| a.label == b.label && a.series == b.series;
    let labelled: Vec<&Point> = front
        .iter()
        .chain(
            pts.iter()
                .filter(|p| p.paper && !front.iter().any(|q| same(p, q))),
        )
        .collect();
    let anchors: Vec<(i32, i32)> = labelled
        .iter()
        .map(|p| chart.backend_coord(&(p.ms, err(p))))
        .collect();
    let mut sizes = Vec::new();
    for p in &labelled {
        let (w, h) = root.estimate_text_size(&p.label, &font).map_err(e)?;
        sizes.push((w as i32 + 4, h as i32 + 4));
    }
    let obstacles: Vec<Rect> = pts
        .iter()
        .map(|p| {
            let (x, y) = chart.backend_coord(&(p.ms, err(p)));
            let r = if p.paper { 10 } else { 5 };
            Rect {
                x0: x - r,
                y0: y - r,
                x1: x + r + 1,
                y1: y + r + 1,
            }
        })
        .collect();
    let plot = Rect {
        x0: px0,
        y0: py0,
        x1: px1,
        y1: py1,
    };
    let boxes = place_labels(&anchors, &sizes, &obstacles, plot);
    for ((p, b), &(ax, ay)) in labelled.iter().zip(&boxes).zip(&anchors) {
        let Some(b) = b else { continue };
        let c = ink(series_colour(&p.series));
        // A leader line when the label had to move away from its point.
        let (cx, cy) = (ax.clamp(b.x0, b.x1 - 1), ay.clamp(b.y0, b.y1 - 1));
        if (cx - ax).abs() + (cy - ay).abs() > 14 {
            root.draw(&PathElement::new(
                vec![(ax, ay), (cx, cy)],
                c.mix(0.6).stroke_width(1),
            ))
            .map_err(e)?;
        }
        root.draw(&Text::new(
            p.label.clone(),
            (b.x0 + 2, b.y0 + 2),
            font.clone().color(&c),
        ))
        .map_err(e)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(ms: f64, rmse: f64) -> Point {
        Point {
            figure: "f".into(),
            label: format!("{ms}"),
            backend: "scalar".into(),
            series: "scalar".into(),
            ms,
            ms_lo: ms * 0.97,
            ms_hi: ms * 1.04,
            rmse,
            max_err: rmse,
            flip: rmse / 100.0,
            paper: false,
        }
    }

    #[test]
    fn the_front_keeps_only_undominated_points() {
        let pts = [
            p(1.0, 10.0),
            p(2.0, 5.0),
            p(3.0, 6.0),
            p(4.0, 1.0),
            p(2.0, 7.0),
        ];
        let f: Vec<f64> = pareto(&pts, |p| p.rmse).iter().map(|p| p.ms).collect();
        assert_eq!(f, vec![1.0, 2.0, 4.0]);
    }

    #[test]
    fn ticks_are_one_two_five_in_plain_numbers() {
        assert_eq!(
            log_ticks(0.3, 12.0, 10, true),
            vec![0.5, 1.0, 2.0, 5.0, 10.0]
        );
        assert_eq!(
            log_ticks(0.3, 12.0, 10, false),
            vec![0.3, 0.4, 0.6, 0.7, 0.8, 0.9, 3.0, 4.0, 6.0, 7.0, 8.0, 9.0]
        );
        assert_eq!(
            log_ticks(0.01, 1000.0, 8, true).len(),
            6,
            "powers of ten only"
        );
        assert_eq!(log_ticks(1.1, 1.9, 10, true), vec![1.5]);
        assert!(log_ticks(0.0, 1.0, 10, true).is_empty());
        let labels: Vec<String> = [0.05, 0.5, 1.0, 2.0, 20.0, 1500.0, 0.15, 0.002]
            .map(plain)
            .into();
        assert_eq!(
            labels,
            ["0.05", "0.5", "1", "2", "20", "1500", "0.15", "0.002"]
        );
        assert_eq!(LogAxis::format(&0.0), "0 (exact)");
    }

    #[test]
    fn placed_labels_never_intersect() {
        // A tight cluster of anchors, as on a front of near-equal points.
        let mut anchors = Vec::new();
        let mut state = 12345u64;
        let mut next = |m: i32| {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 33) % m as u64) as i32
        };
        for _ in 0..40 {
            anchors.push((300 + next(120), 200 + next(80)));
        }
        let sizes: Vec<(i32, i32)> = (0..40).map(|i| (40 + 3 * (i % 7), 18)).collect();
        let obstacles: Vec<Rect> = anchors
            .iter()
            .map(|&(x, y)| Rect {
                x0: x - 4,
                y0: y - 4,
                x1: x + 5,
                y1: y + 5,
            })
            .collect();
        let area = Rect {
            x0: 0,
            y0: 0,
            x1: 700,
            y1: 500,
        };
        let placed = place_labels(&anchors, &sizes, &obstacles, area);
        let boxes: Vec<Rect> = placed.iter().flatten().copied().collect();
        assert!(boxes.len() >= 20, "most labels find room: {}", boxes.len());
        for (i, a) in boxes.iter().enumerate() {
            assert!(area.contains(a));
            assert!(!obstacles.iter().any(|o| o.intersects(a)));
            for b in &boxes[i + 1..] {
                assert!(!a.intersects(b), "{a:?} and {b:?}");
            }
        }
        for ((b, s), _) in placed.iter().zip(&sizes).zip(&anchors) {
            if let Some(b) = b {
                assert_eq!((b.x1 - b.x0, b.y1 - b.y0), *s);
            }
        }
        // A lone label goes right beside its point.
        let one = place_labels(&[(100, 100)], &[(30, 10)], &[], area);
        assert_eq!(
            one[0],
            Some(Rect {
                x0: 106,
                y0: 87,
                x1: 136,
                y1: 97
            })
        );
    }

    /// Synthetic points in the shape of the report's: two figures, exact at 0.
    fn synthetic() -> Vec<Point> {
        let mut v = Vec::new();
        for fig in ["sphere (n = 1000, 1024²)", "teapot (n = 1000, 1024²)"] {
            let mut add = |label: &str, series: &str, ms: f64, rmse: f64, max_err: f64| {
                v.push(Point {
                    figure: fig.into(),
                    label: label.into(),
                    backend: if series == "scalar" { "scalar" } else { "simd" }.into(),
                    series: series.into(),
                    ms,
                    ms_lo: ms * 0.96,
                    ms_hi: ms * 1.05,
                    rmse,
                    max_err,
                    flip: rmse / 200.0,
                    paper: series == "scalar" && label.starts_with("hybrid"),
                })
            };
            add("exact", "scalar", 30.0, 0.0, 0.0);
            add("phong", "scalar", 18.0, 0.02, 1.0);
            add("gouraud", "scalar", 3.0, 2.5, 40.0);
            add("flat", "scalar", 1.1, 30.0, 120.0);
            // Per series: time at L = 2 and its fall with L, error at L = 2
            // and its offset in levels.
            let hybrid = [
                ("scalar", 12.0, 1.0, 0.05, 2.0),
                ("simd newton", 1.6, 0.3, 0.05, 2.0),
                ("simd estimate", 1.5, 0.3, 0.06, 3.0),
                ("simd sqrt rsqrt", 2.2, 0.3, 0.05, 2.0),
            ];
            for (i, l) in [2, 4, 8, 16, 32, 64].iter().enumerate() {
                let (k, label) = (i as f64, format!("hybrid:{l}"));
                for (series, t, fall, e, levels) in hybrid {
                    add(
                        &label,
                        series,
                        t / (1.0 + fall * k),
                        e * 2f64.powf(k),
                        levels + 4.0 * k,
                    );
                }
            }
            add("phong", "simd newton", 1.9, 0.02, 1.0);
            add("phong", "simd estimate", 1.7, 0.4, 3.0);
            add("phong", "simd sqrt rsqrt", 2.6, 0.0, 0.0);
            add("gouraud", "simd newton", 0.8, 2.5, 40.0);
            add("flat", "simd newton", 0.5, 30.0, 120.0);
            add("hybrid:8 b4", "simd newton", 1.45, 0.2, 10.0);
            add("hybrid:8 per-span", "simd newton", 1.3, 0.2, 10.0);
        }
        v
    }

    #[test]
    fn draw_writes_an_svg_and_a_png_of_the_expected_size() {
        let dir = std::env::temp_dir().join(format!("segshade-chart-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let stem = dir.join("speed_vs_error");
        draw(&synthetic(), &stem).unwrap();
        let svg = std::fs::read_to_string(dir.join("speed_vs_error.svg")).unwrap();
        assert!(
            svg.contains("0 (exact)") && svg.contains("hybrid:8"),
            "labelled"
        );
        let png = segshade::image::read_png(&dir.join("speed_vs_error.png")).unwrap();
        assert_eq!((png.width, png.height), (WIDTH, HEADER + 2 * ROW));
        // Text was drawn: dark pixels beyond the axes' lines.
        let dark = png
            .data
            .chunks_exact(4)
            .filter(|p| p[0] < 60 && p[1] < 60 && p[2] < 60)
            .count();
        assert!(dark > 5000, "{dark}");
        // A stem with an extension writes the same two files.
        draw(&synthetic(), &dir.join("again.svg")).unwrap();
        assert!(dir.join("again.png").exists());
        let _ = std::fs::remove_dir_all(dir);
    }
}
