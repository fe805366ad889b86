//! Merging the cells: `sweep.csv` (one row per cell), `summary.json` (mean,
//! sd and n per group of cells that differ only in the seed, with the failed
//! and missing cells listed) and `REPORT.md` with a plot per swept parameter.
//!
//! Everything but the timings is a function of the cells' records read in
//! grid order, so the merged result is the same whether the cells ran
//! locally or on Slurm, in any order. Timings are kept apart: the `timings`
//! object of `summary.json`, the timing columns of `sweep.csv`, the last
//! section of `REPORT.md`.

use super::plot::{ParamFigure, ParamSeries};
use super::spec::{EXPERIMENT, SEED};
use super::store::{CellRecord, CellState};
use super::{Cell, Sweep, SweepError, Value};
use crate::report::mean_sd;
use relkin_engine::io::write_atomic;
use serde_json::{Map, Value as Json, json};
use std::fmt::Write as _;

/// The format tag of `summary.json`.
pub const SUMMARY_FORMAT: &str = "relkin-sweep-summary/1";

/// The merged outputs of a sweep, ready to write.
pub struct Collected {
    /// `sweep.csv`.
    pub csv: String,
    /// `summary.json`.
    pub summary: Json,
    /// `REPORT.md`.
    pub report: String,
    /// `plots/<parameter>.png`: (parameter, figure).
    pub figures: Vec<(String, ParamFigure)>,
    /// Cells with complete results.
    pub complete: usize,
    /// Failed cells.
    pub failed: usize,
    /// Cells not run.
    pub missing: usize,
}

/// One group: cells equal in every swept parameter but the seed.
struct Group<'a> {
    key: Vec<(String, Value)>,
    cells: Vec<(&'a Cell, &'a CellState)>,
}

impl Group<'_> {
    fn complete(&self) -> impl Iterator<Item = &CellRecord> {
        self.cells.iter().filter_map(|(_, s)| match s {
            CellState::Complete(r) => Some(r.as_ref()),
            _ => None,
        })
    }
}

/// mean, sd, n of the finite values.
fn stats(xs: impl Iterator<Item = f64>) -> Option<(f64, f64, usize)> {
    let v: Vec<f64> = xs.filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    let (m, sd) = mean_sd(&v);
    Some((m, sd, v.len()))
}

fn stats_json(s: (f64, f64, usize)) -> Json {
    json!({"mean": s.0, "sd": s.1, "n": s.2})
}

fn params_json(key: &[(String, Value)]) -> Json {
    Json::Object(key.iter().map(|(k, v)| (k.clone(), v.to_json())).collect())
}

fn cell_json(c: &Cell) -> Map<String, Json> {
    let mut m = Map::new();
    m.insert("index".into(), json!(c.index.0));
    m.insert("id".into(), json!(c.id));
    m.insert(
        "params".into(),
        Json::Object(
            c.params
                .iter()
                .map(|(k, v)| (k.clone(), v.to_json()))
                .collect(),
        ),
    );
    m
}

/// A CSV field, quoted when it needs to be.
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn num(x: f64) -> String {
    if x.is_finite() {
        format!("{x}")
    } else {
        String::new()
    }
}

fn pm(s: Option<(f64, f64, usize)>) -> String {
    s.map_or("–".into(), |(m, sd, n)| format!("{m:.3} ± {sd:.3} ({n})"))
}

/// Merge the cells of `sweep` as they are on disk now.
pub fn collect(sweep: &Sweep) -> Collected {
    let states = sweep.states();
    let cells: Vec<(&Cell, &CellState)> = sweep.cells.iter().zip(&states).collect();
    let swept: Vec<&str> = sweep.spec.swept();
    let grouping: Vec<&str> = swept.iter().copied().filter(|p| *p != SEED).collect();
    let metrics: Vec<&str> = sweep.metrics();
    let metric = sweep.metric();

    // Groups in order of first appearance.
    let mut groups: Vec<Group<'_>> = Vec::new();
    for &(c, s) in &cells {
        let key: Vec<(String, Value)> = grouping
            .iter()
            .map(|p| (p.to_string(), c.params[*p].clone()))
            .collect();
        match groups.iter_mut().find(|g| g.key == key) {
            Some(g) => g.cells.push((c, s)),
            None => groups.push(Group {
                key,
                cells: vec![(c, s)],
            }),
        }
    }
    let count = |w: &str| states.iter().filter(|s| s.word() == w).count();
    let (complete, failed, missing) = (count("complete"), count("failed"), count("missing"));
    // Metrics that some complete cell defines, in the kinds' order.
    let defined: Vec<&str> = metrics
        .iter()
        .copied()
        .filter(|m| {
            states.iter().any(|s| match s {
                CellState::Complete(r) => r.metric(m).is_finite(),
                _ => false,
            })
        })
        .collect();

    let summary = summary_json(
        sweep,
        &cells,
        &groups,
        &defined,
        (complete, failed, missing),
    );
    let csv = csv_text(sweep, &cells, &defined);
    let figures = figures(sweep, &cells, &grouping, &metric);
    let report = report_md(
        sweep,
        &cells,
        &groups,
        &defined,
        &metric,
        &figures,
        (complete, failed, missing),
    );
    Collected {
        csv,
        summary,
        report,
        figures,
        complete,
        failed,
        missing,
    }
}

fn summary_json(
    sweep: &Sweep,
    cells: &[(&Cell, &CellState)],
    groups: &[Group<'_>],
    defined: &[&str],
    (complete, failed, missing): (usize, usize, usize),
) -> Json {
    let mut gs = Vec::new();
    let mut tg = Vec::new();
    for g in groups {
        let mut ms = Map::new();
        for m in defined {
            if let Some(s) = stats(g.complete().map(|r| r.metric(m))) {
                ms.insert(m.to_string(), stats_json(s));
            }
        }
        gs.push(json!({
            "params": params_json(&g.key),
            "cells": g.cells.len(),
            "complete": g.complete().count(),
            "metrics": Json::Object(ms),
        }));
        let mut ts = Map::new();
        let mut names: Vec<&String> = g.complete().flat_map(|r| r.timings.keys()).collect();
        names.sort();
        names.dedup();
        for t in names {
            let xs = g.complete().filter_map(|r| r.timings.get(t).copied());
            if let Some(s) = stats(xs) {
                ts.insert(t.clone(), stats_json(s));
            }
        }
        tg.push(json!({"params": params_json(&g.key), "timings": Json::Object(ts)}));
    }
    let mut failed_list = Vec::new();
    let mut missing_list = Vec::new();
    let mut total = 0.0;
    for (c, s) in cells {
        match s {
            CellState::Failed(r) => {
                let mut m = cell_json(c);
                m.insert("error".into(), json!(r.error.clone().unwrap_or_default()));
                failed_list.push(Json::Object(m));
            }
            CellState::Missing => missing_list.push(Json::Object(cell_json(c))),
            CellState::Complete(_) => {}
        }
        if let CellState::Complete(r) | CellState::Failed(r) = s {
            total += r.timings.get("wall_seconds").copied().unwrap_or(0.0);
        }
    }
    json!({
        "format": SUMMARY_FORMAT,
        "sweep": sweep.spec.name,
        "fingerprint": sweep.fingerprint(),
        "fixed": params_json(&sweep.spec.fixed),
        "swept": sweep.spec.swept(),
        "cells": cells.len(),
        "complete": complete,
        "failed_count": failed,
        "missing_count": missing,
        "groups": gs,
        "failed": failed_list,
        "missing": missing_list,
        "timings": {"cell_wall_seconds_total": total, "groups": tg},
    })
}

fn csv_text(sweep: &Sweep, cells: &[(&Cell, &CellState)], defined: &[&str]) -> String {
    let params: Vec<String> = sweep
        .spec
        .grid
        .iter()
        .map(|a| a.name.clone())
        .chain(sweep.spec.fixed.iter().map(|(k, _)| k.clone()))
        .collect();
    let mut timings: Vec<String> = cells
        .iter()
        .filter_map(|(_, s)| match s {
            CellState::Complete(r) | CellState::Failed(r) => Some(r.timings.keys()),
            CellState::Missing => None,
        })
        .flatten()
        .cloned()
        .collect();
    timings.sort();
    timings.dedup();
    let mut out = String::new();
    let header: Vec<String> = ["index", "id", "status"]
        .iter()
        .map(|s| s.to_string())
        .chain(params.iter().cloned())
        .chain(defined.iter().map(|m| m.to_string()))
        .chain(timings.iter().cloned())
        .chain(["error".to_string()])
        .collect();
    out.push_str(&header.join(","));
    out.push('\n');
    for (c, s) in cells {
        let rec = match s {
            CellState::Complete(r) | CellState::Failed(r) => Some(r.as_ref()),
            CellState::Missing => None,
        };
        let mut row = vec![c.index.0.to_string(), c.id.clone(), s.word().to_string()];
        row.extend(params.iter().map(|p| csv_field(&c.params[p].to_string())));
        row.extend(
            defined
                .iter()
                .map(|m| rec.map_or(String::new(), |r| num(r.metric(m)))),
        );
        row.extend(timings.iter().map(|t| {
            rec.and_then(|r| r.timings.get(t))
                .map_or(String::new(), |x| num(*x))
        }));
        row.push(csv_field(
            rec.and_then(|r| r.error.as_deref()).unwrap_or(""),
        ));
        out.push_str(&row.join(","));
        out.push('\n');
    }
    out
}

/// The parameters whose values make the series of the per-parameter plots
/// (when swept), so that the plots do not pool unlike cells.
pub const SERIES_PARAMS: [&str; 2] = [EXPERIMENT, "learner"];

/// One figure per swept parameter but the seed: `metric` against its
/// values, one series per combination of the swept [`SERIES_PARAMS`] other
/// than the parameter itself, pooling every other parameter and the seeds.
fn figures(
    sweep: &Sweep,
    cells: &[(&Cell, &CellState)],
    grouping: &[&str],
    metric: &str,
) -> Vec<(String, ParamFigure)> {
    let mut out = Vec::new();
    for axis in sweep
        .spec
        .grid
        .iter()
        .filter(|a| grouping.contains(&a.name.as_str()))
    {
        // The series: the product of the other series parameters' values.
        let mut keys: Vec<Vec<(&str, &Value)>> = vec![Vec::new()];
        for s in sweep.spec.grid.iter().filter(|s| {
            s.values.len() > 1 && s.name != axis.name && SERIES_PARAMS.contains(&s.name.as_str())
        }) {
            keys = keys
                .into_iter()
                .flat_map(|k| {
                    s.values.iter().map(move |v| {
                        let mut k = k.clone();
                        k.push((s.name.as_str(), v));
                        k
                    })
                })
                .collect();
        }
        let series = keys
            .iter()
            .map(|key| ParamSeries {
                name: if key.is_empty() {
                    metric.to_string()
                } else {
                    key.iter()
                        .map(|(_, v)| v.to_string())
                        .collect::<Vec<_>>()
                        .join(" / ")
                },
                points: axis
                    .values
                    .iter()
                    .map(|x| {
                        stats(cells.iter().filter_map(|(c, s)| match s {
                            CellState::Complete(r)
                                if c.params[&axis.name] == *x
                                    && key.iter().all(|(p, v)| c.params[*p] == **v) =>
                            {
                                Some(r.metric(metric))
                            }
                            _ => None,
                        }))
                    })
                    .collect(),
            })
            .collect();
        out.push((
            axis.name.clone(),
            ParamFigure {
                title: format!("{}: {metric} by {}", sweep.spec.name, axis.name),
                x_label: axis.name.clone(),
                y_label: format!("{metric} (mean ± sd over cells)"),
                x: axis.values.iter().map(|v| v.to_string()).collect(),
                series,
            },
        ));
    }
    out
}

#[allow(clippy::too_many_arguments)]
fn report_md(
    sweep: &Sweep,
    cells: &[(&Cell, &CellState)],
    groups: &[Group<'_>],
    defined: &[&str],
    metric: &str,
    figures: &[(String, ParamFigure)],
    (complete, failed, missing): (usize, usize, usize),
) -> String {
    let spec = &sweep.spec;
    let mut r = format!("# Sweep `{}`\n\n", spec.name);
    if let Some(d) = &spec.description {
        let _ = writeln!(r, "{d}\n");
    }
    let _ = writeln!(
        r,
        "{} cells: {complete} complete, {failed} failed, {missing} missing. Swept: {}. Fixed: {}.\n\nFiles: `sweep.csv` (one row per cell), `summary.json` (mean, sd and n per group of cells that differ only in the seed), `cells/<id>/` (each cell's own records and report), `plots/`.\n",
        cells.len(),
        list_or_none(spec.swept().iter().map(|s| format!("`{s}`"))),
        list_or_none(spec.fixed.iter().map(|(k, v)| format!("{k} = {v}"))),
    );
    // The group table: the grouping parameters, then the metrics.
    let grouping: Vec<&String> = groups
        .first()
        .map_or(Vec::new(), |g| g.key.iter().map(|(k, _)| k).collect());
    let _ = writeln!(r, "## Results (mean ± sd over the seeds, (n))\n");
    let cols: Vec<String> = grouping
        .iter()
        .map(|s| s.to_string())
        .chain(defined.iter().map(|m| m.to_string()))
        .collect();
    let _ = writeln!(r, "| {} |", cols.join(" | "));
    let _ = writeln!(r, "|{}", "---|".repeat(cols.len()));
    for g in groups {
        let mut row: Vec<String> = g.key.iter().map(|(_, v)| v.to_string()).collect();
        row.extend(
            defined
                .iter()
                .map(|m| pm(stats(g.complete().map(|x| x.metric(m))))),
        );
        let _ = writeln!(r, "| {} |", row.join(" | "));
    }
    r.push('\n');
    if !figures.is_empty() {
        let _ = writeln!(r, "## `{metric}` by parameter\n");
    }
    for (p, f) in figures {
        let _ = writeln!(r, "### {p}\n\n![{metric} by {p}](plots/{p}.png)\n");
        let _ = writeln!(
            r,
            "| {p} | {} |\n|{}",
            f.series
                .iter()
                .map(|s| s.name.clone())
                .collect::<Vec<_>>()
                .join(" | "),
            "---|".repeat(f.series.len() + 1)
        );
        for (i, x) in f.x.iter().enumerate() {
            let vals: Vec<String> = f.series.iter().map(|s| pm(s.points[i])).collect();
            let _ = writeln!(r, "| {x} | {} |", vals.join(" | "));
        }
        r.push('\n');
    }
    for (word, title) in [("failed", "Failed cells"), ("missing", "Missing cells")] {
        let these: Vec<_> = cells.iter().filter(|(_, s)| s.word() == word).collect();
        if these.is_empty() {
            continue;
        }
        let _ = writeln!(r, "## {title}\n");
        for (c, s) in these {
            let err = match s {
                CellState::Failed(x) => format!(": {}", x.error.clone().unwrap_or_default()),
                _ => String::new(),
            };
            let _ = writeln!(
                r,
                "- #{} `{}` ({}){err}",
                c.index.0,
                c.id,
                describe(c, spec)
            );
        }
        r.push('\n');
    }
    let walls: Vec<f64> = cells
        .iter()
        .filter_map(|(_, s)| match s {
            CellState::Complete(x) | CellState::Failed(x) => x.timings.get("wall_seconds").copied(),
            CellState::Missing => None,
        })
        .collect();
    if !walls.is_empty() {
        let total: f64 = walls.iter().sum();
        let max = walls.iter().copied().fold(0.0, f64::max);
        let _ = writeln!(
            r,
            "## Timings\n\nCell wall time: {total:.1} s in all, {:.1} s per cell on average, {max:.1} s at most (per cell in `sweep.csv`; not part of the results above).",
            total / walls.len() as f64
        );
    }
    r
}

fn list_or_none(items: impl Iterator<Item = String>) -> String {
    let v: Vec<String> = items.collect();
    if v.is_empty() {
        "none".into()
    } else {
        v.join(", ")
    }
}

/// The swept parameters of a cell, `k = v, …`.
fn describe(c: &Cell, spec: &super::Spec) -> String {
    spec.grid
        .iter()
        .map(|a| format!("{} = {}", a.name, c.params[&a.name]))
        .collect::<Vec<_>>()
        .join(", ")
}

impl Collected {
    /// Write `sweep.csv`, `summary.json`, `REPORT.md` and (with the
    /// `render` feature) `plots/*.png` into the sweep's folder, atomically.
    pub fn write(&self, sweep: &Sweep) -> Result<(), SweepError> {
        let out = sweep.out();
        let io =
            |p: &std::path::Path, e: std::io::Error| SweepError::Io(super::store::io_err(p, e));
        std::fs::create_dir_all(out).map_err(|e| io(out, e))?;
        let summary = serde_json::to_string_pretty(&self.summary)
            .map_err(|e| SweepError::Io(e.to_string()))?
            + "\n";
        for (name, text) in [
            ("sweep.csv", self.csv.as_str()),
            ("summary.json", summary.as_str()),
            ("REPORT.md", self.report.as_str()),
        ] {
            let p = out.join(name);
            write_atomic(&p, text).map_err(|e| io(&p, e))?;
        }
        #[cfg(feature = "render")]
        if !self.figures.is_empty() {
            let dir = out.join("plots");
            std::fs::create_dir_all(&dir).map_err(|e| io(&dir, e))?;
            for (p, f) in &self.figures {
                super::plot::draw_png(f, &dir.join(format!("{p}.png")))
                    .map_err(|e| SweepError::Io(e.to_string()))?;
            }
        }
        Ok(())
    }
}
