//! The benchmark's outputs: one CSV row per (domain, learner, training
//! size, seed), `summary.json` (domain → learner → size → means and sds),
//! `protocol.json` (per domain: the data protocol's numbers and the true
//! model's), a figure per domain and `REPORT.md`.

use super::protocol::{LoadedDomain, TestSet, TrainStream};
use super::{BenchConfig, BenchError, Evaluation, PlanSettings};
use crate::report::{Figure, Series, mean_sd};
use relkin_engine::io::write_atomic;
use serde_json::{Map, Value, json};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// One learned rule set and its evaluation (input of [`assemble`]).
pub(crate) struct Job {
    pub domain: usize,
    pub seed: usize,
    pub learner: usize,
    pub train: usize,
    pub rules: usize,
    pub seconds: f64,
    pub cpu_seconds: f64,
    pub eval: Evaluation,
}

/// One row of `results.csv`.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// The domain.
    pub domain: String,
    /// The learner.
    pub learner: String,
    /// Training transitions.
    pub train: usize,
    /// The seed.
    pub seed: u64,
    /// Of the training transitions, those that change nothing.
    pub no_ops: usize,
    /// Mean exact variational distance on the test pairs.
    pub vd_exact: f64,
    /// … on the pairs whose action surely changes nothing.
    pub vd_exact_no_op: f64,
    /// … on the other pairs.
    pub vd_exact_change: f64,
    /// Exact distance with the noise mass spread over the named successors.
    pub vd_exact_renorm: f64,
    /// GLIB's sampled estimate.
    pub vd_sampled: f64,
    /// Planning success with the learned rules (NaN: not planned).
    pub success_rate: f64,
    /// Planning success with the true model, same seed.
    pub true_success_rate: f64,
    /// Learning time (wall seconds).
    pub learn_seconds: f64,
    /// Learning time (the process's CPU seconds; learning runs alone).
    pub learn_cpu_seconds: f64,
    /// Non-default rules learned.
    pub rules: usize,
    /// Planning runs ended by a planner error.
    pub plan_errors: usize,
}

const CSV_HEADER: &str = "domain,learner,train,seed,no_ops,vd_exact,vd_exact_no_op,vd_exact_change,vd_sampled,success_rate,true_model_success_rate,learn_seconds,learn_cpu_seconds,rules,plan_errors,vd_exact_renorm";

/// What the protocol did on one domain, and the true model's numbers.
#[derive(Clone, Debug, PartialEq)]
pub struct DomainInfo {
    /// The domain.
    pub name: String,
    /// `all`, `valid` or `mixed` ([`super::ActionSpace::label`]).
    pub action_space: String,
    /// GLIB's training episode length.
    pub episode_len: usize,
    /// Planning horizon (steps per run).
    pub horizon: usize,
    /// Training problems.
    pub train_problems: usize,
    /// Test problems.
    pub test_problems: usize,
    /// Test problems without a conjunctive goal (not planned on).
    pub unplanned_problems: usize,
    /// Test pairs.
    pub test_pairs: usize,
    /// Of them, pairs whose action surely changes nothing.
    pub test_no_op_pairs: usize,
    /// Test pairs per action symbol.
    pub test_per_action: BTreeMap<String, usize>,
    /// Whether every action symbol got its test pairs.
    pub test_complete: bool,
    /// Exploration steps spent collecting the test pairs.
    pub test_steps: usize,
    /// Per training size, the mean share of no-op transitions over seeds.
    pub train_no_op_share: Vec<(usize, f64)>,
    /// Mean training episodes per seed (for the largest size).
    pub train_episodes: f64,
    /// The true model's mean exact distance (0 unless the rules and the
    /// simulator disagree).
    pub true_vd_exact: f64,
    /// The true model's mean sampled estimate (not 0 on stochastic domains).
    pub true_vd_sampled: f64,
    /// The true model's planning success, mean over seeds.
    pub true_success_rate: f64,
    /// Rules of the true model.
    pub true_rules: usize,
}

/// Everything a benchmark run measured.
#[derive(Clone, Debug)]
pub struct BenchResults {
    /// The learners' names, in order.
    pub learners: Vec<String>,
    /// The learners' settings, in the same order: α, p_min, p_min of the
    /// default rule and search runs per action.
    pub learner_settings: Vec<Value>,
    /// The training sizes, ascending.
    pub train: Vec<usize>,
    /// The seeds.
    pub seeds: Vec<u64>,
    /// Test pairs per action symbol asked for.
    pub test_per_action: usize,
    /// Planning runs per test problem (0: planning skipped).
    pub plan_runs: usize,
    /// The replanner's settings (its `runs` as asked, even when planning
    /// was skipped: [`BenchResults::plan_runs`] says what was done).
    pub plan: PlanSettings,
    /// Per domain, in order.
    pub domains: Vec<DomainInfo>,
    /// One row per (domain, seed, learner, size), in that order.
    pub rows: Vec<Row>,
    /// The machine and its load at the start and the end.
    pub machine: String,
    /// Wall time of the whole run.
    pub wall_seconds: f64,
    /// With [`BenchConfig::save_rules`](super::BenchConfig::save_rules),
    /// every learned rule set in the native syntax, by its path under the
    /// output folder (`rules/<domain>/<learner>-<size>-seed<seed>.rk`),
    /// in the order of [`BenchResults::rows`]; empty otherwise.
    pub learned_rules: Vec<(std::path::PathBuf, String)>,
}

/// One line on the machine: cores, CPU, load averages before and after.
pub(crate) fn describe_machine(
    before: &crate::bench::Machine,
    after: &crate::bench::Machine,
) -> String {
    let load = |m: &crate::bench::Machine| {
        m.loadavg.as_ref().map_or("unknown".into(), |l| {
            l.iter()
                .map(|x| x.to_string())
                .collect::<Vec<_>>()
                .join(" ")
        })
    };
    format!(
        "{} cores, {}; load average {} at the start, {} at the end",
        before.cores,
        before.cpu.as_deref().unwrap_or("unknown CPU"),
        load(before),
        load(after)
    )
}

fn rate(e: &Evaluation) -> f64 {
    e.plan.as_ref().map_or(f64::NAN, |p| p.rate())
}

/// Put the jobs' evaluations into rows and domain summaries.
pub(crate) fn assemble(
    cfg: &BenchConfig,
    train: &[usize],
    seeds: &[u64],
    domains: &[(&LoadedDomain, &TestSet, &[TrainStream])],
    jobs: &[Job],
    truth: &[Evaluation],
) -> BenchResults {
    let truth_of = |d: usize, s: usize| &truth[d * seeds.len() + s];
    let rows: Vec<Row> = jobs
        .iter()
        .map(|j| {
            let (d, _, streams) = domains[j.domain];
            let e = &j.eval;
            Row {
                domain: d.name.clone(),
                learner: cfg.learners[j.learner].name.clone(),
                train: j.train,
                seed: seeds[j.seed],
                no_ops: streams[j.seed].no_ops(j.train),
                vd_exact: e.dist.exact,
                vd_exact_no_op: e.dist.exact_no_op,
                vd_exact_change: e.dist.exact_change,
                vd_exact_renorm: e.dist.exact_renorm,
                vd_sampled: e.dist.sampled,
                success_rate: rate(e),
                true_success_rate: rate(truth_of(j.domain, j.seed)),
                learn_seconds: j.seconds,
                learn_cpu_seconds: j.cpu_seconds,
                rules: j.rules,
                plan_errors: e.plan.as_ref().map_or(0, |p| p.errors),
            }
        })
        .collect();
    let infos = domains
        .iter()
        .enumerate()
        .map(|(di, (d, test, streams))| {
            let tr: Vec<&Evaluation> = (0..seeds.len()).map(|s| truth_of(di, s)).collect();
            let mean = |f: &dyn Fn(&Evaluation) -> f64| {
                mean_sd(&tr.iter().map(|e| f(e)).collect::<Vec<_>>()).0
            };
            DomainInfo {
                name: d.name.clone(),
                action_space: d.settings.action_space.label(d.settings.max_no_op_share),
                episode_len: d.settings.episode_len,
                horizon: d.settings.horizon,
                train_problems: d.train.len(),
                test_problems: d.test.len(),
                unplanned_problems: tr
                    .first()
                    .and_then(|e| e.plan.as_ref())
                    .map_or(0, |p| p.skipped_problems),
                test_pairs: test.pairs.len(),
                test_no_op_pairs: test.pairs.iter().filter(|p| p.is_no_op()).count(),
                test_per_action: test.per_action.clone(),
                test_complete: test.complete,
                test_steps: test.steps,
                train_no_op_share: train
                    .iter()
                    .map(|&n| {
                        let shares: Vec<f64> = streams
                            .iter()
                            .map(|s| s.no_ops(n) as f64 / n as f64)
                            .collect();
                        (n, mean_sd(&shares).0)
                    })
                    .collect(),
                train_episodes: mean_sd(
                    &streams
                        .iter()
                        .map(|s| s.episodes as f64)
                        .collect::<Vec<_>>(),
                )
                .0,
                true_vd_exact: mean(&|e| e.dist.exact),
                true_vd_sampled: mean(&|e| e.dist.sampled),
                true_success_rate: mean(&rate),
                true_rules: d.domain.rules().map_or(0, |r| r.rules.len()),
            }
        })
        .collect();
    BenchResults {
        learners: cfg.learners.iter().map(|l| l.name.clone()).collect(),
        learner_settings: cfg
            .learners
            .iter()
            .map(|l| {
                json!({
                    "name": l.name,
                    "alpha": l.config.score.alpha,
                    "p_min": l.config.score.p_min,
                    "p_min_nid": l.config.score.p_min_nid,
                    "restarts": l.config.restarts,
                })
            })
            .collect(),
        train: train.to_vec(),
        seeds: seeds.to_vec(),
        test_per_action: cfg.test_per_action,
        plan_runs: if cfg.skip_planning { 0 } else { cfg.plan.runs },
        plan: cfg.plan.clone(),
        domains: infos,
        rows,
        machine: String::new(),
        wall_seconds: f64::NAN,
        learned_rules: Vec::new(),
    }
}

/// A JSON number, `null` for NaN.
fn num(x: f64) -> Value {
    if x.is_finite() { json!(x) } else { Value::Null }
}

/// A number for tables: `—` for NaN.
fn cell(x: f64, digits: usize) -> String {
    if x.is_finite() {
        format!("{x:.digits$}")
    } else {
        "—".into()
    }
}

/// Statistics of one (domain, learner, size) group of rows.
struct Group {
    seeds: usize,
    vd_exact: (f64, f64),
    vd_no_op: (f64, f64),
    vd_change: (f64, f64),
    vd_renorm: (f64, f64),
    vd_sampled: (f64, f64),
    success: (f64, f64),
    true_success: (f64, f64),
    seconds: (f64, f64),
    cpu_seconds: (f64, f64),
    rules: (f64, f64),
    no_op_share: (f64, f64),
}

fn group(rows: &[&Row]) -> Group {
    let ms = |f: &dyn Fn(&Row) -> f64| {
        let xs: Vec<f64> = rows
            .iter()
            .map(|r| f(r))
            .filter(|x| x.is_finite())
            .collect();
        mean_sd(&xs)
    };
    Group {
        seeds: rows.len(),
        vd_exact: ms(&|r| r.vd_exact),
        vd_no_op: ms(&|r| r.vd_exact_no_op),
        vd_change: ms(&|r| r.vd_exact_change),
        vd_renorm: ms(&|r| r.vd_exact_renorm),
        vd_sampled: ms(&|r| r.vd_sampled),
        success: ms(&|r| r.success_rate),
        true_success: ms(&|r| r.true_success_rate),
        seconds: ms(&|r| r.learn_seconds),
        cpu_seconds: ms(&|r| r.learn_cpu_seconds),
        rules: ms(&|r| r.rules as f64),
        no_op_share: ms(&|r| r.no_ops as f64 / r.train as f64),
    }
}

/// ndr's numbers on valid-action random walks (its defaults, 3 seeds, 200
/// test pairs): (domain, training size, exact distance, learning seconds).
pub const NDR_ANCHOR: [(&str, usize, f64, Option<f64>); 5] = [
    ("explodingblocks", 100, 0.034, Some(4.6)),
    ("explodingblocks", 400, 0.017, Some(49.0)),
    ("tireworld", 100, 0.032, Some(123.0)),
    ("river", 100, 0.055, None),
    ("river", 400, 0.034, None),
];

impl BenchResults {
    fn groups(&self) -> Vec<(&str, &str, usize, Group)> {
        let mut out = Vec::new();
        for d in &self.domains {
            for l in &self.learners {
                for &n in &self.train {
                    let rows: Vec<&Row> = self
                        .rows
                        .iter()
                        .filter(|r| r.domain == d.name && &r.learner == l && r.train == n)
                        .collect();
                    if !rows.is_empty() {
                        out.push((d.name.as_str(), l.as_str(), n, group(&rows)));
                    }
                }
            }
        }
        out
    }

    /// `results.csv`: one row per (domain, seed, learner, training size).
    pub fn csv(&self) -> String {
        let mut s = String::from(CSV_HEADER);
        s.push('\n');
        for r in &self.rows {
            let _ = writeln!(
                s,
                "{},{},{},{},{},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.3},{},{},{:.6}",
                r.domain,
                r.learner,
                r.train,
                r.seed,
                r.no_ops,
                r.vd_exact,
                r.vd_exact_no_op,
                r.vd_exact_change,
                r.vd_sampled,
                r.success_rate,
                r.true_success_rate,
                r.learn_seconds,
                r.learn_cpu_seconds,
                r.rules,
                r.plan_errors,
                r.vd_exact_renorm
            );
        }
        s
    }

    /// `summary.json`: domain → learner → training size (a string) →
    /// means and sds over seeds.
    pub fn summary(&self) -> Value {
        let mut top = Map::new();
        for (d, l, n, g) in self.groups() {
            let dm = top
                .entry(d.to_string())
                .or_insert_with(|| Value::Object(Map::new()));
            let lm = dm
                .as_object_mut()
                .expect("object")
                .entry(l.to_string())
                .or_insert_with(|| Value::Object(Map::new()));
            lm.as_object_mut().expect("object").insert(
                n.to_string(),
                json!({
                    "vd_exact_mean": num(g.vd_exact.0),
                    "vd_exact_sd": num(g.vd_exact.1),
                    "vd_exact_no_op_mean": num(g.vd_no_op.0),
                    "vd_exact_change_mean": num(g.vd_change.0),
                    "vd_exact_renorm_mean": num(g.vd_renorm.0),
                    "vd_sampled_mean": num(g.vd_sampled.0),
                    "vd_sampled_sd": num(g.vd_sampled.1),
                    "success_rate_mean": num(g.success.0),
                    "success_rate_sd": num(g.success.1),
                    "true_model_success_rate_mean": num(g.true_success.0),
                    "learn_seconds_mean": num(g.seconds.0),
                    "learn_seconds_sd": num(g.seconds.1),
                    "learn_cpu_seconds_mean": num(g.cpu_seconds.0),
                    "rules_mean": num(g.rules.0),
                    "rules_sd": num(g.rules.1),
                    "no_op_share_mean": num(g.no_op_share.0),
                    "seeds": g.seeds,
                }),
            );
        }
        Value::Object(top)
    }

    /// `protocol.json`: per domain, what the protocol did and the true
    /// model's numbers.
    pub fn protocol(&self) -> Value {
        let mut top = Map::new();
        for d in &self.domains {
            let shares: Map<String, Value> = d
                .train_no_op_share
                .iter()
                .map(|(n, s)| (n.to_string(), num(*s)))
                .collect();
            top.insert(
                d.name.clone(),
                json!({
                    "action_space": d.action_space,
                    "episode_len": d.episode_len,
                    "horizon": d.horizon,
                    "train_problems": d.train_problems,
                    "test_problems": d.test_problems,
                    "unplanned_test_problems": d.unplanned_problems,
                    "test_pairs": d.test_pairs,
                    "test_no_op_pairs": d.test_no_op_pairs,
                    "test_pairs_per_action": d.test_per_action,
                    "test_complete": d.test_complete,
                    "test_steps": d.test_steps,
                    "train_no_op_share": shares,
                    "train_episodes_mean": num(d.train_episodes),
                    "true_model": {
                        "rules": d.true_rules,
                        "vd_exact_mean": num(d.true_vd_exact),
                        "vd_sampled_mean": num(d.true_vd_sampled),
                        "success_rate_mean": num(d.true_success_rate),
                    },
                }),
            );
        }
        json!({
            "machine": self.machine,
            "wall_seconds": num(self.wall_seconds),
            "seeds": self.seeds,
            "train": self.train,
            "learners": self.learners,
            "learner_settings": self.learner_settings,
            "test_pairs_per_action": self.test_per_action,
            "plan_runs_per_problem": self.plan_runs,
            "planner_settings": {
                "runs": self.plan_runs,
                "max_nodes": self.plan.max_nodes,
                "max_states": self.plan.max_states,
                "search": self.plan.search.to_string(),
            },
            "domains": Value::Object(top),
        })
    }

    /// The figure of a domain: exact distance (solid) and GLIB's estimate
    /// (dashed) against the training size, and planning success beside the
    /// true model's.
    pub fn figures(&self, domain: &str) -> Vec<Figure> {
        let Some(info) = self.domains.iter().find(|d| d.name == domain) else {
            return Vec::new();
        };
        let groups: Vec<_> = self
            .groups()
            .into_iter()
            .filter(|(d, ..)| *d == domain)
            .collect();
        let series = |l: &str, f: &dyn Fn(&Group) -> (f64, f64), name: String, dashed| {
            let (mean, sd): (Vec<f64>, Vec<f64>) = groups
                .iter()
                .filter(|(_, gl, ..)| *gl == l)
                .map(|(.., g)| f(g))
                .unzip();
            Series {
                name,
                mean,
                sd,
                dashed,
            }
        };
        let x: Vec<f64> = self.train.iter().map(|&n| n as f64).collect();
        let mut vd = Figure {
            title: format!("{domain}: variational distance"),
            y_label: "distance on test pairs".into(),
            x: x.clone(),
            x_label: "training transitions".into(),
            log_x: true,
            legend_top: true,
            ..Figure::default()
        };
        let mut plan = Figure {
            title: format!("{domain}: planning success (replanner)"),
            y_label: "goal reached within the horizon".into(),
            x,
            x_label: "training transitions".into(),
            log_x: true,
            references: if info.true_success_rate.is_finite() {
                vec![("true model".into(), info.true_success_rate)]
            } else {
                Vec::new()
            },
            ..Figure::default()
        };
        for l in &self.learners {
            vd.series
                .push(series(l, &|g| g.vd_exact, format!("{l} exact"), false));
        }
        for l in &self.learners {
            vd.series.push(series(
                l,
                &|g| g.vd_sampled,
                format!("{l} sampled (GLIB)"),
                true,
            ));
            plan.series
                .push(series(l, &|g| g.success, l.to_string(), false));
        }
        if info.true_vd_sampled.is_finite() {
            vd.references
                .push(("true model, sampled".into(), info.true_vd_sampled));
        }
        if self.plan_runs == 0 {
            vec![vd]
        } else {
            vec![vd, plan]
        }
    }

    /// `REPORT.md`.
    pub fn report_md(&self) -> String {
        let mut s = String::from("# relkin: the PDDL benchmark (GLIB's domains)\n\n");
        let _ = writeln!(
            s,
            "Learners {}; training sizes {}; seeds {}; {} test pairs per action symbol; {} planning runs per test problem (determinised replanner, search `{}`, no fallback). Files: `results.csv`, `summary.json`, `protocol.json`, one `<domain>.png` per domain. Protocol and metrics: `docs/benchmarks.md`.\n",
            self.learners.join(", "),
            self.train
                .iter()
                .map(|n| n.to_string())
                .collect::<Vec<_>>()
                .join(", "),
            self.seeds
                .iter()
                .map(|n| n.to_string())
                .collect::<Vec<_>>()
                .join(", "),
            self.test_per_action,
            self.plan_runs,
            self.plan.search
        );
        if !self.machine.is_empty() {
            let _ = writeln!(
                s,
                "Machine: {}. Total wall time {:.0} s. Learning runs one call at a time; `learn s` is its wall time, `cpu s` the process's CPU time during it.\n",
                self.machine, self.wall_seconds
            );
        }
        s.push_str("## Protocol\n\n| domain | action space | episode | train / test problems | no-op share of training (per size) | test pairs (no-op) | true model: rules, exact VD, sampled VD, success |\n|---|---|---|---|---|---|---|\n");
        for d in &self.domains {
            let shares: Vec<String> = d
                .train_no_op_share
                .iter()
                .map(|(n, x)| format!("{n}: {x:.2}"))
                .collect();
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} / {} | {} | {} ({}){} | {}, {}, {}, {} |",
                d.name,
                d.action_space,
                d.episode_len + 1,
                d.train_problems,
                d.test_problems,
                shares.join(", "),
                d.test_pairs,
                d.test_no_op_pairs,
                if d.test_complete { "" } else { " incomplete" },
                d.true_rules,
                cell(d.true_vd_exact, 3),
                cell(d.true_vd_sampled, 3),
                cell(d.true_success_rate, 2),
            );
        }
        s.push_str("\n## Results (mean ± sd over seeds)\n\n| domain | learner | n | exact VD | on no-ops / others | noise spread | sampled VD | success (true model) | learn s | cpu s | rules |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
        for (d, l, n, g) in self.groups() {
            let _ = writeln!(
                s,
                "| {d} | {l} | {n} | {} ± {} | {} / {} | {} | {} ± {} | {} ({}) | {} | {} | {} |",
                cell(g.vd_exact.0, 4),
                cell(g.vd_exact.1, 4),
                cell(g.vd_no_op.0, 4),
                cell(g.vd_change.0, 4),
                cell(g.vd_renorm.0, 4),
                cell(g.vd_sampled.0, 3),
                cell(g.vd_sampled.1, 3),
                cell(g.success.0, 2),
                cell(g.true_success.0, 2),
                cell(g.seconds.0, 3),
                cell(g.cpu_seconds.0, 3),
                cell(g.rules.0, 1),
            );
        }
        let groups = self.groups();
        let mut anchor = String::new();
        for (dom, n, vd, secs) in NDR_ANCHOR {
            for l in &self.learners {
                if let Some((.., g)) = groups
                    .iter()
                    .find(|(d, gl, gn, _)| *d == dom && gl == l && *gn == n)
                {
                    let speed = secs.map_or("—".to_string(), |t| {
                        format!("{:.0}×", t / g.seconds.0.max(1e-9))
                    });
                    let _ = writeln!(
                        anchor,
                        "| {dom} | {n} | {vd} | {} | {l} | {} | {} | {speed} |",
                        secs.map_or("—".into(), |t| format!("{t}")),
                        cell(g.vd_exact.0, 4),
                        cell(g.seconds.0, 3),
                    );
                }
            }
        }
        if !anchor.is_empty() {
            s.push_str("\n## Against the anchor (ndr, GLIB's learner, its defaults, 3 seeds)\n\n| domain | n | ndr exact VD | ndr learn s | learner | relkin exact VD | relkin learn s | speed-up |\n|---|---|---|---|---|---|---|---|\n");
            s.push_str(&anchor);
        }
        s
    }

    /// Write `results.csv`, `summary.json`, `protocol.json`, `REPORT.md`
    /// and (with the `render` feature) `<domain>.png` into `out`, each
    /// atomically.
    pub fn write(&self, out: &Path) -> Result<(), BenchError> {
        let io = |p: &Path, e: &dyn std::fmt::Display| {
            BenchError::Io(format!("writing {}: {e}", p.display()))
        };
        std::fs::create_dir_all(out).map_err(|e| io(out, &e))?;
        let pretty = |v: &Value| serde_json::to_string_pretty(v).expect("JSON") + "\n";
        let files = [
            ("results.csv", self.csv()),
            ("summary.json", pretty(&self.summary())),
            ("protocol.json", pretty(&self.protocol())),
            ("REPORT.md", self.report_md()),
        ];
        for (name, text) in files {
            let p = out.join(name);
            write_atomic(&p, text).map_err(|e| io(&p, &e))?;
        }
        for (name, text) in &self.learned_rules {
            let p = out.join(name);
            if let Some(dir) = p.parent() {
                std::fs::create_dir_all(dir).map_err(|e| io(dir, &e))?;
            }
            write_atomic(&p, text).map_err(|e| io(&p, &e))?;
        }
        #[cfg(feature = "render")]
        for d in &self.domains {
            let p = out.join(format!("{}.png", d.name));
            crate::report::draw_panels_png(&self.figures(&d.name), &p).map_err(|e| io(&p, &e))?;
        }
        Ok(())
    }
}
