//! The sweep description file (TOML; docs/sweeps.md has the reference).
//!
//! ```toml
//! name = "small"                 # required: letters, digits, `_`, `-`, `.`
//! description = "…"              # optional
//! out = "sweeps/small"           # optional output folder (default sweeps/<name>)
//! metric = "final_reward"        # optional headline metric of the plots
//!
//! [fixed]                        # one value per parameter, for every cell
//! backend = "symbolic"
//! episodes = 8
//!
//! [grid]                         # the swept parameters: a list, or an
//! experiment = ["chain", "furniture"]   # inclusive integer range
//! learner = ["default", "ts"]
//! seed = { from = 1, to = 4 }
//! ```
//!
//! Every parameter is checked against the [`ParamDef`]s of the kinds of the
//! experiments named; errors carry the file, line and column.

use super::kind::Kinds;
use super::value::{ParamDef, Value};
use std::path::{Path, PathBuf};
use thiserror::Error;
use toml::Spanned;
use toml::de::{DeTable, DeValue};

/// The largest number of cells a spec may describe.
pub const MAX_CELLS: usize = 1_000_000;

/// The parameter that selects the experiment (and its kind).
pub const EXPERIMENT: &str = "experiment";

/// The parameter over which the summaries pool replicates.
pub const SEED: &str = "seed";

/// One swept parameter and its values, in the order of the file.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// The parameter.
    pub name: String,
    /// Its values (at least one, no two equal).
    pub values: Vec<Value>,
}

/// A parsed and checked sweep description.
#[derive(Clone, Debug, PartialEq)]
pub struct Spec {
    /// The sweep's name (used in job names and reports).
    pub name: String,
    /// What the sweep is for (REPORT.md).
    pub description: Option<String>,
    /// The output folder the file asks for (relative: to the working folder).
    pub out: Option<PathBuf>,
    /// The headline metric of the plots and the report's table.
    pub metric: Option<String>,
    /// Parameters with one value for every cell, in the order of the file.
    pub fixed: Vec<(String, Value)>,
    /// The swept parameters, in the order of the file; the first varies
    /// slowest in the cell order.
    pub grid: Vec<Axis>,
}

/// A bad spec: where and what.
#[derive(Debug, Error, PartialEq)]
#[error("{file}:{line}:{col}: {message}")]
pub struct SpecError {
    /// The file.
    pub file: String,
    /// 1-based line.
    pub line: usize,
    /// 1-based column (characters).
    pub col: usize,
    /// What is wrong.
    pub message: String,
}

/// 1-based line and column of byte `at` in `text`.
fn line_col(text: &str, at: usize) -> (usize, usize) {
    let mut at = at.min(text.len());
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

struct Ctx<'a> {
    file: &'a str,
    text: &'a str,
}

impl Ctx<'_> {
    fn err(&self, at: usize, message: impl Into<String>) -> SpecError {
        let (line, col) = line_col(self.text, at);
        SpecError {
            file: self.file.to_string(),
            line,
            col,
            message: message.into(),
        }
    }
}

/// A value of the file with where it was.
struct Located {
    value: Value,
    at: usize,
}

fn scalar(cx: &Ctx<'_>, v: &Spanned<DeValue<'_>>) -> Result<Located, SpecError> {
    let at = v.span().start;
    let value = match v.get_ref() {
        DeValue::String(s) => Value::Str(s.to_string()),
        DeValue::Integer(i) => Value::Int(
            i64::from_str_radix(i.as_str(), i.radix())
                .map_err(|_| cx.err(at, format!("integer {i} is out of range")))?,
        ),
        DeValue::Float(f) => {
            let x: f64 = f
                .as_str()
                .parse()
                .map_err(|_| cx.err(at, format!("bad number {f}")))?;
            if !x.is_finite() {
                return Err(cx.err(at, format!("numbers must be finite, got {f}")));
            }
            Value::Float(x)
        }
        other => {
            return Err(cx.err(
                at,
                format!(
                    "a parameter value is a string or a number, got {}",
                    other.type_str()
                ),
            ));
        }
    };
    Ok(Located { value, at })
}

fn string(cx: &Ctx<'_>, v: &Spanned<DeValue<'_>>, key: &str) -> Result<String, SpecError> {
    match v.get_ref() {
        DeValue::String(s) => Ok(s.to_string()),
        other => Err(cx.err(
            v.span().start,
            format!("`{key}` must be a string, got {}", other.type_str()),
        )),
    }
}

fn table<'a, 'i>(
    cx: &Ctx<'_>,
    v: &'a Spanned<DeValue<'i>>,
    key: &str,
) -> Result<&'a DeTable<'i>, SpecError> {
    v.get_ref()
        .as_table()
        .ok_or_else(|| cx.err(v.span().start, format!("`{key}` must be a table ([{key}])")))
}

/// The values of one grid entry: a list, or `{ from = a, to = b }` (an
/// inclusive integer range, optionally with `step`).
fn axis_values(
    cx: &Ctx<'_>,
    key: &str,
    v: &Spanned<DeValue<'_>>,
) -> Result<Vec<Located>, SpecError> {
    let at = v.span().start;
    let values = match v.get_ref() {
        DeValue::Array(a) => a
            .iter()
            .map(|x| scalar(cx, x))
            .collect::<Result<Vec<_>, _>>()?,
        DeValue::Table(t) => {
            let mut from = None;
            let mut to = None;
            let mut step = 1i64;
            for (k, x) in t.iter() {
                let n = scalar(cx, x)?;
                let Value::Int(i) = n.value else {
                    return Err(cx.err(n.at, format!("`{k}` of a range must be an integer")));
                };
                match k.get_ref().as_ref() {
                    "from" => from = Some(i),
                    "to" => to = Some(i),
                    "step" if i >= 1 => step = i,
                    "step" => return Err(cx.err(n.at, "`step` must be ≥ 1")),
                    other => {
                        return Err(cx.err(
                            k.span().start,
                            format!("unknown key `{other}` in a range (from, to, step)"),
                        ));
                    }
                }
            }
            let (Some(from), Some(to)) = (from, to) else {
                return Err(cx.err(at, format!("the range of `{key}` needs `from` and `to`")));
            };
            if to < from {
                return Err(cx.err(at, format!("empty range {from}..={to} for `{key}`")));
            }
            if (to - from) / step >= MAX_CELLS as i64 {
                return Err(cx.err(at, format!("the range of `{key}` is too long")));
            }
            (0..=(to - from) / step)
                .map(|k| Located {
                    value: Value::Int(from + k * step),
                    at,
                })
                .collect()
        }
        other => {
            return Err(cx.err(
                at,
                format!(
                    "`{key}` in [grid] must be a list or {{ from = …, to = … }}, got {}",
                    other.type_str()
                ),
            ));
        }
    };
    if values.is_empty() {
        return Err(cx.err(at, format!("`{key}` has no values")));
    }
    Ok(values)
}

/// A name of the spec: letters, digits, `_`, `-`, `.` (it names jobs and
/// folders).
fn check_name(name: &str) -> bool {
    !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'))
}

/// Parse and check a spec; `file` names it in errors.
pub fn parse(text: &str, file: &Path, kinds: &Kinds) -> Result<Spec, SpecError> {
    let file = file.display().to_string();
    let cx = Ctx { file: &file, text };
    let doc = DeTable::parse(text).map_err(|e| {
        cx.err(
            e.span().map_or(0, |s| s.start),
            e.message().trim().to_string(),
        )
    })?;
    let mut name = None;
    let mut spec = Spec {
        name: String::new(),
        description: None,
        out: None,
        metric: None,
        fixed: Vec::new(),
        grid: Vec::new(),
    };
    let mut metric_at = 0;
    // (name, key position, values)
    let mut entries: Vec<(String, usize, Vec<Located>, bool)> = Vec::new();
    for (k, v) in doc.get_ref().iter() {
        let key = k.get_ref().as_ref();
        match key {
            "name" => {
                let n = string(&cx, v, key)?;
                if !check_name(&n) {
                    return Err(cx.err(
                        v.span().start,
                        format!("`name` may hold letters, digits, `_`, `-` and `.`, got `{n}`"),
                    ));
                }
                name = Some(n);
            }
            "description" => spec.description = Some(string(&cx, v, key)?),
            "out" => spec.out = Some(PathBuf::from(string(&cx, v, key)?)),
            "metric" => {
                metric_at = v.span().start;
                spec.metric = Some(string(&cx, v, key)?);
            }
            "fixed" | "grid" => {
                for (pk, pv) in table(&cx, v, key)?.iter() {
                    let pname = pk.get_ref().to_string();
                    let pat = pk.span().start;
                    if let Some((_, _, _, was_grid)) = entries.iter().find(|e| e.0 == pname) {
                        let (a, b) = if *was_grid {
                            ("grid", key)
                        } else {
                            ("fixed", key)
                        };
                        return Err(
                            cx.err(pat, format!("`{pname}` is set in [{a}] and again in [{b}]"))
                        );
                    }
                    let grid = key == "grid";
                    let values = if grid {
                        axis_values(&cx, &pname, pv)?
                    } else {
                        vec![scalar(&cx, pv)?]
                    };
                    entries.push((pname, pat, values, grid));
                }
            }
            other => {
                return Err(cx.err(
                    k.span().start,
                    format!(
                        "unknown key `{other}` (name, description, out, metric, [fixed], [grid])"
                    ),
                ));
            }
        }
    }
    spec.name = name.ok_or_else(|| cx.err(0, "the spec needs a `name`"))?;

    // The experiments decide which kinds, hence which parameters, apply.
    let Some(exp) = entries.iter().find(|e| e.0 == EXPERIMENT) else {
        return Err(cx.err(
            0,
            format!(
                "the spec sets no `{EXPERIMENT}` in [fixed] or [grid] (one of {})",
                kinds.experiments().join(", ")
            ),
        ));
    };
    let mut used_kinds = Vec::new();
    for v in &exp.2 {
        let found = v.value.as_str().and_then(|s| kinds.find(s));
        let Some((i, _)) = found else {
            return Err(cx.err(
                v.at,
                format!(
                    "unknown experiment `{}` (one of {})",
                    v.value,
                    kinds.experiments().join(", ")
                ),
            ));
        };
        if !used_kinds.contains(&i) {
            used_kinds.push(i);
        }
    }
    let defs: Vec<ParamDef> = used_kinds
        .iter()
        .filter_map(|&i| kinds.get(i))
        .flat_map(|k| k.parameters())
        .collect();
    let metrics: Vec<&str> = used_kinds
        .iter()
        .filter_map(|&i| kinds.get(i))
        .flat_map(|k| k.metrics())
        .map(|(m, _)| m)
        .collect();

    for (pname, pat, values, grid) in entries {
        let mut checked: Vec<Value> = Vec::with_capacity(values.len());
        for v in values {
            let value = if pname == EXPERIMENT {
                v.value
            } else {
                let mine: Vec<&ParamDef> = defs.iter().filter(|d| d.name == pname).collect();
                if mine.is_empty() {
                    let mut known: Vec<&str> = defs.iter().map(|d| d.name).collect();
                    known.sort_unstable();
                    known.dedup();
                    return Err(cx.err(
                        pat,
                        format!("unknown parameter `{pname}` (known: {})", known.join(", ")),
                    ));
                }
                let mut value = v.value;
                for d in mine {
                    value = d.check(value).map_err(|m| cx.err(v.at, m))?;
                }
                value
            };
            if checked.iter().any(|c| c.canonical() == value.canonical()) {
                return Err(cx.err(v.at, format!("`{pname}` lists {value} twice")));
            }
            checked.push(value);
        }
        if grid {
            spec.grid.push(Axis {
                name: pname,
                values: checked,
            });
        } else {
            spec.fixed.push((pname, checked.remove(0)));
        }
    }
    if let Some(m) = &spec.metric
        && !metrics.contains(&m.as_str())
    {
        return Err(cx.err(
            metric_at,
            format!("unknown metric `{m}` (one of {})", metrics.join(", ")),
        ));
    }
    let n = spec
        .grid
        .iter()
        .try_fold(1usize, |n, a| n.checked_mul(a.values.len()));
    if n.is_none_or(|n| n > MAX_CELLS) {
        return Err(cx.err(0, format!("the grid has more than {MAX_CELLS} cells")));
    }
    Ok(spec)
}

impl Spec {
    /// Read and check a spec file.
    pub fn load(path: &Path, kinds: &Kinds) -> Result<Spec, SpecError> {
        let text = std::fs::read_to_string(path).map_err(|e| SpecError {
            file: path.display().to_string(),
            line: 1,
            col: 1,
            message: format!("cannot read: {e}"),
        })?;
        parse(&text, path, kinds)
    }

    /// The number of cells (the product of the axes' lengths).
    pub fn cell_count(&self) -> usize {
        self.grid.iter().map(|a| a.values.len()).product()
    }

    /// The swept parameters (axes with more than one value).
    pub fn swept(&self) -> Vec<&str> {
        self.grid
            .iter()
            .filter(|a| a.values.len() > 1)
            .map(|a| a.name.as_str())
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(text: &str) -> Result<Spec, SpecError> {
        parse(text, Path::new("s.toml"), &Kinds::builtin())
    }

    const OK: &str = r#"
name = "t"
[fixed]
backend = "symbolic"
beta = 10
[grid]
experiment = ["chain", "furniture"]
learner = ["ts", "default"]
seed = { from = 1, to = 5, step = 2 }
"#;

    #[test]
    fn a_spec_keeps_the_file_order_and_expands_ranges() {
        let s = p(OK).unwrap();
        assert_eq!(s.name, "t");
        let names: Vec<&str> = s.grid.iter().map(|a| a.name.as_str()).collect();
        assert_eq!(names, ["experiment", "learner", "seed"]);
        assert_eq!(
            s.grid[2].values,
            vec![Value::Int(1), Value::Int(3), Value::Int(5)]
        );
        // An integer for a float parameter becomes a float.
        assert_eq!(s.fixed[1], ("beta".to_string(), Value::Float(10.0)));
        assert_eq!(s.cell_count(), 12);
        assert_eq!(s.swept(), ["experiment", "learner", "seed"]);
    }

    fn err_at(text: &str) -> (usize, usize, String) {
        let e = p(text).unwrap_err();
        assert_eq!(e.file, "s.toml");
        (e.line, e.col, e.message)
    }

    #[test]
    fn errors_name_the_line_and_column() {
        let (l, c, m) = err_at("name = \"t\"\n[grid]\nexperiment = [\"chain\", \"chian\"]\n");
        assert_eq!((l, c), (3, 24), "{m}");
        assert!(m.contains("unknown experiment `chian`"), "{m}");

        let (l, c, m) = err_at("name = \"t\"\n[fixed]\nexperiment = \"chain\"\nalpah = 0.1\n");
        assert_eq!((l, c), (4, 1));
        assert!(
            m.contains("unknown parameter `alpah`") && m.contains("alpha"),
            "{m}"
        );

        let (l, c, m) = err_at("name = \"t\"\n[fixed]\nexperiment = \"chain\"\nruns = 0\n");
        assert_eq!((l, c), (4, 8));
        assert!(m.contains("`runs` must be an integer ≥ 1"), "{m}");

        let (l, _, m) =
            err_at("name = \"t\"\n[fixed]\nexperiment = \"chain\"\n[grid]\nseed = []\n");
        assert_eq!(l, 5);
        assert!(m.contains("no values"), "{m}");

        let (l, _, m) = err_at(
            "name = \"t\"\n[fixed]\nexperiment = \"chain\"\n[grid]\nexperiment = [\"chain\"]\n",
        );
        assert_eq!(l, 5);
        assert!(m.contains("again"), "{m}");

        let (l, _, m) =
            err_at("name = \"t\"\n[grid]\nexperiment = [\"chain\"]\nseed = [1, 2, 1]\n");
        assert_eq!(l, 4);
        assert!(m.contains("twice"), "{m}");

        let (l, _, m) = err_at("name = \"t\"\nnmae = 3\n");
        assert_eq!(l, 2);
        assert!(m.contains("unknown key `nmae`"), "{m}");

        let (_, _, m) = err_at("[grid]\nexperiment = [\"chain\"]\n");
        assert!(m.contains("needs a `name`"), "{m}");

        let (_, _, m) = err_at("name = \"t\"\n[grid]\nseed = [1]\n");
        assert!(m.contains("no `experiment`"), "{m}");

        let (l, _, m) = err_at("name = \"t\"\n[grid]\nexperiment = [\"chain\"\n");
        assert!(l >= 3, "{m}");

        let (l, _, m) =
            err_at("name = \"t\"\nmetric = \"speed\"\n[grid]\nexperiment = [\"chain\"]\n");
        assert_eq!(l, 2);
        assert!(m.contains("unknown metric `speed`"), "{m}");

        let (_, _, m) = err_at("name = \"a b\"\n[grid]\nexperiment = [\"chain\"]\n");
        assert!(m.contains("`name` may hold"), "{m}");
    }

    #[test]
    fn line_col_counts_characters() {
        assert_eq!(line_col("ab\nαβc", 7), (2, 3));
        assert_eq!(line_col("x", 0), (1, 1));
    }
}
