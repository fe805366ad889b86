//! One figure per swept parameter: the headline metric (mean ± sd over the
//! cells with each value) against the parameter's values, one series per
//! experiment; drawn into PNG with plotters (feature `render`).

/// One series: a point (mean, sd, cells) per value of the parameter, `None`
/// where no complete cell has that value.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamSeries {
    /// Legend label.
    pub name: String,
    /// One entry per x value.
    pub points: Vec<Option<(f64, f64, usize)>>,
}

/// A metric against the values of one parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamFigure {
    /// Title.
    pub title: String,
    /// The parameter.
    pub x_label: String,
    /// The metric.
    pub y_label: String,
    /// The parameter's values, in the order of the spec.
    pub x: Vec<String>,
    /// The series.
    pub series: Vec<ParamSeries>,
}

#[cfg(feature = "render")]
pub use draw::draw_png;

#[cfg(feature = "render")]
mod draw {
    use super::ParamFigure;
    use crate::report::PlotError;
    use plotters::prelude::*;
    use std::path::Path;

    const COLORS: [RGBColor; 6] = [
        RGBColor(40, 90, 200),
        RGBColor(200, 60, 40),
        RGBColor(20, 150, 60),
        RGBColor(170, 110, 20),
        RGBColor(140, 40, 160),
        RGBColor(40, 40, 40),
    ];

    /// Draw `fig` into a PNG at `path` (through a temporary file, renamed).
    pub fn draw_png(fig: &ParamFigure, path: &Path) -> Result<(), PlotError> {
        let tmp = path.with_extension("tmp.png");
        let err = |e: &dyn std::fmt::Display| PlotError::Draw {
            path: path.display().to_string(),
            message: e.to_string(),
        };
        {
            let root = BitMapBackend::new(&tmp, (800, 500)).into_drawing_area();
            root.fill(&WHITE).map_err(|e| err(&e))?;
            let pts = || fig.series.iter().flat_map(|s| s.points.iter().flatten());
            let lo = pts().map(|p| p.0 - p.1).fold(f64::INFINITY, f64::min);
            let hi = pts().map(|p| p.0 + p.1).fold(f64::NEG_INFINITY, f64::max);
            let (lo, hi) = if lo.is_finite() && hi.is_finite() {
                (lo, hi)
            } else {
                (0.0, 1.0)
            };
            let pad = ((hi - lo) * 0.1).max(0.05);
            let n = fig.x.len().max(1);
            let labels = fig.x.clone();
            let mut chart = ChartBuilder::on(&root)
                .caption(&fig.title, ("sans-serif", 22))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(60)
                .build_cartesian_2d(-0.5f64..n as f64 - 0.5, (lo - pad)..(hi + pad))
                .map_err(|e| err(&e))?;
            chart
                .configure_mesh()
                .x_desc(&fig.x_label)
                .y_desc(&fig.y_label)
                .x_labels(n)
                .x_label_formatter(&|x| {
                    let i = x.round();
                    if (x - i).abs() < 1e-6 && i >= 0.0 {
                        labels.get(i as usize).cloned().unwrap_or_default()
                    } else {
                        String::new()
                    }
                })
                .light_line_style(WHITE.mix(0.0))
                .draw()
                .map_err(|e| err(&e))?;
            let k = fig.series.len().max(1) as f64;
            for (si, s) in fig.series.iter().enumerate() {
                let c = COLORS[si % COLORS.len()];
                // Side by side, so that error bars of equal x do not hide.
                let dx = (si as f64 - (k - 1.0) / 2.0) * 0.08;
                let xy: Vec<(f64, f64, f64)> = s
                    .points
                    .iter()
                    .enumerate()
                    .filter_map(|(i, p)| p.map(|(m, sd, _)| (i as f64 + dx, m, sd)))
                    .collect();
                chart
                    .draw_series(xy.iter().map(|&(x, m, sd)| {
                        ErrorBar::new_vertical(x, m - sd, m, m + sd, c.filled(), 8)
                    }))
                    .map_err(|e| err(&e))?;
                chart
                    .draw_series(LineSeries::new(
                        xy.iter().map(|&(x, m, _)| (x, m)),
                        c.stroke_width(2),
                    ))
                    .map_err(|e| err(&e))?
                    .label(&s.name)
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
                    });
                chart
                    .draw_series(
                        xy.iter()
                            .map(|&(x, m, _)| Circle::new((x, m), 4, c.filled())),
                    )
                    .map_err(|e| err(&e))?;
            }
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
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
}
