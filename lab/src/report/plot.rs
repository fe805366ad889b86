//! Learning-curve figures (mean ± σ per learner), drawn with plotters into
//! PNG files (feature `render`), in the style of the paper's Figs. 4 and 5:
//! over episodes 1..N by default, or over given x positions (training
//! sizes, [`Figure::x`]); one figure per file ([`draw_png`]) or several
//! side by side ([`draw_panels_png`]).

#[cfg(feature = "render")]
use plotters::prelude::*;
#[cfg(feature = "render")]
use std::path::Path;

/// One learner's curve.
#[derive(Clone, Debug, Default)]
pub struct Series {
    /// Legend label.
    pub name: String,
    /// Mean per x position (episode).
    pub mean: Vec<f64>,
    /// Standard deviation per x position.
    pub sd: Vec<f64>,
    /// Draw the line dashed (e.g. an estimate beside the exact value).
    pub dashed: bool,
}

/// A figure: several series over episodes 1..N (or over [`Figure::x`]),
/// and optional horizontal reference lines (e.g. the optimum, the
/// ε-limited ceiling).
#[derive(Clone, Debug, Default)]
pub struct Figure {
    /// Title.
    pub title: String,
    /// Label of the y axis.
    pub y_label: String,
    /// The curves.
    pub series: Vec<Series>,
    /// Reference lines: (label, y).
    pub references: Vec<(String, f64)>,
    /// The x position of each point (empty: episodes 1..N).
    pub x: Vec<f64>,
    /// Label of the x axis (empty: `episode`).
    pub x_label: String,
    /// Draw the x axis on a log scale (positions must be positive).
    pub log_x: bool,
    /// Put the legend in the upper right corner (default: lower right).
    pub legend_top: bool,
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
    draw_panels_png(std::slice::from_ref(fig), path)
}

#[cfg(feature = "render")]
/// Draw `figs` side by side into one PNG at `path` (atomically, as
/// [`draw_png`]).
pub fn draw_panels_png(figs: &[Figure], path: &Path) -> Result<(), PlotError> {
    let tmp = path.with_extension("tmp.png");
    let err = |e: &dyn std::fmt::Display| PlotError::Draw {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    {
        let width = 900 * figs.len().max(1) as u32;
        let root = BitMapBackend::new(&tmp, (width, 560)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let panels = root.split_evenly((1, figs.len().max(1)));
        for (fig, area) in figs.iter().zip(&panels) {
            draw_chart(fig, area).map_err(|e| err(&e))?;
        }
        root.present().map_err(|e| err(&e))?;
    }
    std::fs::rename(&tmp, path).map_err(|source| PlotError::Io {
        path: path.display().to_string(),
        source,
    })
}

#[cfg(feature = "render")]
type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

#[cfg(feature = "render")]
fn draw_chart(
    fig: &Figure,
    area: &Area<'_>,
) -> Result<(), DrawingAreaErrorKind<<BitMapBackend<'static> as DrawingBackend>::ErrorType>> {
    let n = fig
        .series
        .iter()
        .map(|s| s.mean.len())
        .max()
        .unwrap_or(1)
        .max(1);
    let xs: Vec<f64> = if fig.x.is_empty() {
        (1..=n).map(|k| k as f64).collect()
    } else {
        fig.x.clone()
    };
    let tx = |x: f64| if fig.log_x { x.max(1e-300).log10() } else { x };
    let (x_lo, x_hi) = xs
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(tx(x)), b.max(tx(x)))
        });
    let x_pad = if fig.x.is_empty() {
        0.5
    } else {
        ((x_hi - x_lo) * 0.04).max(0.05)
    };
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for s in &fig.series {
        for (m, d) in s.mean.iter().zip(&s.sd) {
            if m.is_finite() {
                lo = lo.min(m - d.max(0.0));
                hi = hi.max(m + d.max(0.0));
            }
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
    let (x0, x1) = (x_lo - x_pad, x_hi + x_pad);
    let mut chart = ChartBuilder::on(area)
        .caption(&fig.title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(56)
        .build_cartesian_2d(x0..x1, (lo - pad)..(hi + pad))?;
    let x_desc = if fig.x_label.is_empty() {
        "episode"
    } else {
        fig.x_label.as_str()
    };
    let log_x = fig.log_x;
    let fmt_x = move |v: &f64| {
        let x = if log_x { 10f64.powf(*v) } else { *v };
        if (x - x.round()).abs() < 1e-6 {
            format!("{}", x.round() as i64)
        } else {
            format!("{x:.1}")
        }
    };
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(&fig.y_label)
        .x_label_formatter(&fmt_x)
        .light_line_style(WHITE.mix(0.0))
        .draw()?;
    for (i, (label, y)) in fig.references.iter().enumerate() {
        let style = ShapeStyle::from(&RGBColor(120, 120, 120)).stroke_width(1);
        let y = *y;
        chart
            .draw_series(DashedLineSeries::new(
                vec![(x0, y), (x1, y)],
                6 + 2 * i as u32,
                4,
                style,
            ))?
            .label(format!("{label} ({y:.2})"))
            .legend(move |(x, yy)| PathElement::new(vec![(x, yy), (x + 18, yy)], style));
    }
    for (i, s) in fig.series.iter().enumerate() {
        let c = COLORS[i % COLORS.len()];
        let pts: Vec<(f64, f64, f64)> = s
            .mean
            .iter()
            .zip(&s.sd)
            .zip(&xs)
            .filter(|((m, _), _)| m.is_finite())
            .map(|((&m, &d), &x)| (tx(x), m, if d.is_finite() { d } else { 0.0 }))
            .collect();
        let band: Vec<(f64, f64)> = pts
            .iter()
            .map(|&(x, m, d)| (x, m + d))
            .chain(pts.iter().rev().map(|&(x, m, d)| (x, m - d)))
            .collect();
        chart.draw_series(std::iter::once(Polygon::new(band, c.mix(0.15).filled())))?;
        let line: Vec<(f64, f64)> = pts.iter().map(|&(x, m, _)| (x, m)).collect();
        let style = c.stroke_width(2);
        let drawn = if s.dashed {
            chart.draw_series(DashedLineSeries::new(line, 8, 5, style))?
        } else {
            chart.draw_series(LineSeries::new(line, style))?
        };
        drawn
            .label(&s.name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
        if !fig.x.is_empty() {
            chart.draw_series(
                pts.iter()
                    .map(|&(x, m, _)| Circle::new((x, m), 3, c.filled())),
            )?;
        }
    }
    chart
        .configure_series_labels()
        .position(if fig.legend_top {
            SeriesLabelPosition::UpperRight
        } else {
            SeriesLabelPosition::LowerRight
        })
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}
