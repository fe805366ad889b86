//! Learning-curve figures (mean ± σ per learner), drawn with plotters into
//! PNG files (feature `render`), in the style of the paper's Figs. 4 and 5.

#[cfg(feature = "render")]
use plotters::prelude::*;
#[cfg(feature = "render")]
use std::path::Path;

/// One learner's curve.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend label.
    pub name: String,
    /// Mean per x position (episode).
    pub mean: Vec<f64>,
    /// Standard deviation per x position.
    pub sd: Vec<f64>,
}

/// A figure: several series over episodes 1..N, and optional horizontal
/// reference lines (e.g. the optimum, the ε-limited ceiling).
#[derive(Clone, Debug)]
pub struct Figure {
    /// Title.
    pub title: String,
    /// Label of the y axis.
    pub y_label: String,
    /// The curves.
    pub series: Vec<Series>,
    /// Reference lines: (label, y).
    pub references: Vec<(String, f64)>,
}

/// Errors drawing a figure.
#[cfg(feature = "render")]
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// plotters failed.
    #[error("drawing {path}: {message}")]
    Draw {
        /// The output file.
        path: String,
        /// What failed.
        message: String,
    },
    /// Writing the file failed.
    #[error("writing {path}: {source}")]
    Io {
        /// The output file.
        path: String,
        /// The error.
        source: std::io::Error,
    },
}

#[cfg(feature = "render")]
const COLORS: [RGBColor; 6] = [
    RGBColor(40, 40, 40),
    RGBColor(20, 150, 60),
    RGBColor(200, 60, 40),
    RGBColor(40, 90, 200),
    RGBColor(170, 110, 20),
    RGBColor(140, 40, 160),
];

#[cfg(feature = "render")]
/// Draw `fig` into a PNG at `path` (written to a temporary file first and
/// renamed, so an existing file is never left half-written).
pub fn draw_png(fig: &Figure, path: &Path) -> Result<(), PlotError> {
    let tmp = path.with_extension("tmp.png");
    let err = |e: &dyn std::fmt::Display| PlotError::Draw {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    {
        let root = BitMapBackend::new(&tmp, (900, 560)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let n = fig
            .series
            .iter()
            .map(|s| s.mean.len())
            .max()
            .unwrap_or(1)
            .max(1);
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for s in &fig.series {
            for (m, d) in s.mean.iter().zip(&s.sd) {
                lo = lo.min(m - d);
                hi = hi.max(m + d);
            }
        }
        for (_, y) in &fig.references {
            lo = lo.min(*y);
            hi = hi.max(*y);
        }
        if !lo.is_finite() || !hi.is_finite() {
            (lo, hi) = (0.0, 1.0);
        }
        let pad = ((hi - lo) * 0.08).max(0.05);
        let mut chart = ChartBuilder::on(&root)
            .caption(&fig.title, ("sans-serif", 24))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(56)
            .build_cartesian_2d(0.5f64..n as f64 + 0.5, (lo - pad)..(hi + pad))
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc("episode")
            .y_desc(&fig.y_label)
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(|e| err(&e))?;
        for (i, (label, y)) in fig.references.iter().enumerate() {
            let style = ShapeStyle::from(&RGBColor(120, 120, 120)).stroke_width(1);
            let y = *y;
            chart
                .draw_series(DashedLineSeries::new(
                    vec![(0.5, y), (n as f64 + 0.5, y)],
                    6 + 2 * i as u32,
                    4,
                    style,
                ))
                .map_err(|e| err(&e))?
                .label(format!("{label} ({y:.2})"))
                .legend(move |(x, yy)| PathElement::new(vec![(x, yy), (x + 18, yy)], style));
        }
        for (i, s) in fig.series.iter().enumerate() {
            let c = COLORS[i % COLORS.len()];
            let band: Vec<(f64, f64)> = (0..s.mean.len())
                .map(|k| ((k + 1) as f64, s.mean[k] + s.sd[k]))
                .chain(
                    (0..s.mean.len())
                        .rev()
                        .map(|k| ((k + 1) as f64, s.mean[k] - s.sd[k])),
                )
                .collect();
            chart
                .draw_series(std::iter::once(Polygon::new(band, c.mix(0.15).filled())))
                .map_err(|e| err(&e))?;
            chart
                .draw_series(LineSeries::new(
                    s.mean.iter().enumerate().map(|(k, &m)| ((k + 1) as f64, m)),
                    c.stroke_width(2),
                ))
                .map_err(|e| err(&e))?
                .label(&s.name)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
    }
    std::fs::rename(&tmp, path).map_err(|source| PlotError::Io {
        path: path.display().to_string(),
        source,
    })
}
