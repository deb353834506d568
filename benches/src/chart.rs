//! `speed_vs_error.svg`: frame time against error, one point per method,
//! segment length, backend and rsqrt variant, with the Pareto front drawn
//! and the paper's method (hybrid on the scalar backend) marked.

use std::path::Path;

use plotters::prelude::*;

/// One variant's frame time and error on one figure.
#[derive(Clone, Debug)]
pub struct Point {
    /// The figure.
    pub figure: String,
    /// `hybrid:8@estimate`, `phong`, ...
    pub label: String,
    /// `scalar` or `simd`.
    pub backend: String,
    /// Median frame time, ms.
    pub ms: f64,
    /// RMSE against exact, 8-bit levels.
    pub rmse: f64,
    /// Max error against exact, 8-bit levels.
    pub max_err: f64,
    /// The paper's method (hybrid on the scalar backend).
    pub paper: bool,
    /// The series the point belongs to (its colour): `scalar`, `simd newton`, ...
    pub series: String,
}

/// The series of the chart, in legend order, with their colours.
const SERIES: [(&str, RGBColor); 4] = [
    ("scalar", RGBColor(30, 80, 200)),
    ("simd newton", RGBColor(210, 30, 30)),
    ("simd estimate", RGBColor(240, 140, 0)),
    ("simd exact rsqrt", RGBColor(130, 40, 170)),
];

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

fn bounds(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = v
        .filter(|x| x.is_finite() && *x > 0.0)
        .fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x), b.max(x)));
    if lo > hi {
        (0.01, 1.0)
    } else {
        (lo / 1.6, hi * 1.6)
    }
}

/// Draws the chart: one row per figure, RMSE and max error side by side,
/// log scales (errors of 0 are drawn at the axis' floor).
pub fn draw(points: &[Point], path: &Path) -> Result<(), String> {
    let figures: Vec<String> = {
        let mut f: Vec<String> = points.iter().map(|p| p.figure.clone()).collect();
        f.dedup();
        f
    };
    let rows = figures.len().max(1);
    let root = SVGBackend::new(path, (1400, 460 * rows as u32)).into_drawing_area();
    let e = |e: DrawingAreaErrorKind<_>| e.to_string();
    root.fill(&WHITE).map_err(e)?;
    let areas = root.split_evenly((rows, 2));
    for (r, fig) in figures.iter().enumerate() {
        let pts: Vec<&Point> = points.iter().filter(|p| &p.figure == fig).collect();
        for (c, (name, err)) in [
            ("RMSE", (|p: &Point| p.rmse) as fn(&Point) -> f64),
            ("max error", |p: &Point| p.max_err),
        ]
        .iter()
        .enumerate()
        {
            let area = &areas[r * 2 + c];
            let (x0, x1) = bounds(pts.iter().map(|p| p.ms));
            let (y0, y1) = bounds(pts.iter().map(|p| err(p)));
            let floor = y0;
            let mut chart = ChartBuilder::on(area)
                .caption(
                    format!("{fig}: {name} (8-bit levels) against frame time"),
                    ("sans-serif", 18),
                )
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(60)
                .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
                .map_err(|e| e.to_string())?;
            chart
                .configure_mesh()
                .x_label_formatter(&|x| format!("{x:.3}"))
                .y_label_formatter(&|y| format!("{y:.3}"))
                .x_desc("median ms per frame (log)")
                .y_desc(format!("{name} (log)"))
                .draw()
                .map_err(|e| e.to_string())?;
            let owned: Vec<Point> = pts.iter().map(|p| (*p).clone()).collect();
            let front = pareto(&owned, err);
            chart
                .draw_series(LineSeries::new(
                    front.iter().map(|p| (p.ms, err(p).max(floor))),
                    BLACK.stroke_width(1),
                ))
                .map_err(|e| e.to_string())?
                .label("Pareto front")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], BLACK));
            // Labels on the front and on the paper's method only; every point's
            // numbers are in speed_vs_error.csv.
            let labelled = |p: &Point| {
                p.paper
                    || front
                        .iter()
                        .any(|q| q.label == p.label && q.backend == p.backend)
            };
            for (series, colour) in SERIES {
                chart
                    .draw_series(pts.iter().filter(|p| p.series == series).map(|p| {
                        let at = (p.ms, err(p).max(floor));
                        let text = if labelled(p) {
                            p.label.clone()
                        } else {
                            String::new()
                        };
                        EmptyElement::at(at)
                            + Circle::new((0, 0), 3, colour.filled())
                            + Text::new(
                                text,
                                (5, -5),
                                ("sans-serif", 11).into_font().color(&colour),
                            )
                    }))
                    .map_err(|e| e.to_string())?
                    .label(series)
                    .legend(move |(x, y)| Circle::new((x + 8, y), 3, colour.filled()));
            }
            chart
                .draw_series(
                    pts.iter()
                        .filter(|p| p.paper)
                        .map(|p| Circle::new((p.ms, err(p).max(floor)), 7, BLACK.stroke_width(1))),
                )
                .map_err(|e| e.to_string())?
                .label("the paper's method (scalar hybrid)")
                .legend(|(x, y)| Circle::new((x + 8, y), 6, BLACK.stroke_width(1)));
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .draw()
                .map_err(|e| e.to_string())?;
        }
    }
    root.present().map_err(e)?;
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
            ms,
            rmse,
            max_err: rmse,
            paper: false,
            series: "scalar".into(),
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
}
