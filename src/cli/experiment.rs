//! `relkin experiment …` and `relkin reproduce`: the paper's experiments,
//! their records, summary, figures and report.

use super::{CliError, CliResult};
use relkin::engine::io::write_atomic;
use relkin::sim::agent::{Relearn, Ties};
use relkin::sim::experiment::{self, Backend, Learner, Outcome, Protocol};
use relkin::sim::relational::Relational;
use relkin::sim::report::{
    EpisodeRecord, LearnerSummary, RuleSetStats, mean_sd, rule_set_stats, summarize, write_csv,
};
use relkin::sim::world::WorldKind;
use serde_json::{Value as Json, json};
use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Which experiment.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Which {
    /// Fig. 4: 4-box chains, all four learners.
    Chain,
    /// Fig. 5: cupboards, all four learners.
    Furniture,
    /// Models learned on 4-box chains applied to chains of 7–10 boxes.
    Generalize,
    /// Rules (TS) vs stored unique experiences (NN) in both worlds, and in
    /// the chain world again after the generalisation test.
    Compactness,
}

/// Relearn trigger of the rule agents.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Trigger {
    /// Relearn when no non-noise outcome of a unique rule reproduces s'
    /// (explained experiences refresh the rule by counting).
    Loose,
    /// Also relearn when the outcome's mean reward differs from the reward.
    Reward,
    /// Relearn unless an outcome reproduces s' with exactly the observed
    /// changes (re-asserting facts that already held does not count, unless
    /// the rule was learned from such an experience).
    Strict,
    /// As strict, and the explaining outcome must be one of the rule's most
    /// probable ones. The default.
    #[default]
    Likely,
}

/// How the rule agents break ties between equally valued actions.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum TieBreak {
    /// Uniformly at random.
    Random,
    /// Rules with more evidence first among positive values, with less among
    /// negative ones (value shrunk by w/(w+1)), then at random. The default.
    #[default]
    Evidence,
}

/// Options shared by `experiment` and `reproduce`.
#[derive(clap::Args, Debug, Clone)]
pub struct Options {
    /// Independent runs.
    #[arg(long, default_value_t = 5)]
    pub runs: usize,
    /// Episodes per run.
    #[arg(long, default_value_t = 30)]
    pub episodes: usize,
    /// Seed of everything.
    #[arg(long, default_value_t = 2014)]
    pub seed: u64,
    /// Worker threads (results do not depend on it).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Output directory.
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
    /// Use rapier3d physics (default).
    #[arg(long, conflicts_with = "symbolic")]
    pub physics: bool,
    /// Use the symbolic twin instead of physics.
    #[arg(long)]
    pub symbolic: bool,
    /// Relearn trigger of the rule learners.
    #[arg(long, value_enum, default_value_t = Trigger::Likely)]
    pub relearn: Trigger,
    /// Independent search runs per re-learning of the rule learners (the
    /// best is kept; the search is stochastic). Three by default: one
    /// search run leaves rules learned on 4-box chains positional more often.
    #[arg(long, default_value_t = 3)]
    pub restarts: usize,
    /// How the rule learners break ties between equally valued actions.
    #[arg(long, value_enum, default_value_t = TieBreak::Evidence)]
    pub ties: TieBreak,
    /// Largest number of cupboard elements (1–4; the paper's set is 4).
    #[arg(long, default_value_t = 4)]
    pub max_elements: usize,
    /// Action cap per episode.
    #[arg(long, default_value_t = 5000)]
    pub action_cap: usize,
    /// Chains per run in the generalisation test (paper: 100 in all).
    #[arg(long, default_value_t = 20)]
    pub generalize_chains: usize,
    /// Learners to run (default: all four).
    #[arg(long, value_delimiter = ',')]
    pub learners: Option<Vec<String>>,
}

/// Arguments of `relkin experiment`.
#[derive(clap::Args, Debug)]
pub struct ExperimentArgs {
    /// The experiment.
    #[arg(value_enum)]
    pub which: Which,
    /// Options.
    #[command(flatten)]
    pub opts: Options,
}

/// Arguments of `relkin reproduce`.
#[derive(clap::Args, Debug)]
pub struct ReproduceArgs {
    /// Options.
    #[command(flatten)]
    pub opts: Options,
}

fn protocol(world: WorldKind, o: &Options) -> Result<Protocol, CliError> {
    let mut p = Protocol::paper(world, o.seed);
    p.runs = o.runs;
    p.episodes = o.episodes;
    p.backend = if o.symbolic {
        Backend::Symbolic
    } else {
        Backend::Physics
    };
    p.relearn = match o.relearn {
        Trigger::Loose => Relearn::Loose,
        Trigger::Reward => Relearn::RewardAware,
        Trigger::Strict => Relearn::Strict,
        Trigger::Likely => Relearn::Likely,
    };
    p.restarts = o.restarts.max(1);
    p.ties = match o.ties {
        TieBreak::Random => Ties::Random,
        TieBreak::Evidence => Ties::Evidence,
    };
    p.max_elements = o.max_elements;
    p.action_cap = o.action_cap;
    if let Some(ls) = &o.learners {
        p.learners = ls
            .iter()
            .map(|n| {
                Learner::ALL
                    .into_iter()
                    .find(|l| l.name() == n.as_str())
                    .ok_or_else(|| {
                        CliError::input(format!("unknown learner `{n}` (random, nn, default, ts)"))
                    })
            })
            .collect::<Result<_, _>>()?;
    }
    Ok(p)
}

struct Progress {
    bar: Option<indicatif::ProgressBar>,
}

impl Progress {
    fn new(label: &str) -> Progress {
        let bar = std::io::stderr().is_terminal().then(|| {
            let b = indicatif::ProgressBar::new(0);
            b.set_style(
                indicatif::ProgressStyle::with_template(
                    "{msg:>12} [{bar:40}] {pos}/{len} episodes, {elapsed}",
                )
                .expect("template")
                .progress_chars("=> "),
            );
            b.set_message(label.to_string());
            b
        });
        Progress { bar }
    }
    fn tick(&self, done: usize, total: usize) {
        if let Some(b) = &self.bar {
            b.set_length(total as u64);
            b.set_position(done as u64);
        }
    }
    fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

fn run(world: WorldKind, o: &Options) -> Result<(Protocol, Outcome, f64), CliError> {
    let p = protocol(world, o)?;
    let prog = Progress::new(&p.name);
    let t = Instant::now();
    let out = experiment::run_protocol(&p, &|d, n| prog.tick(d, n)).map_err(CliError::other)?;
    prog.finish();
    Ok((p, out, t.elapsed().as_secs_f64()))
}

fn summary_json(s: &BTreeMap<String, LearnerSummary>) -> Json {
    serde_json::to_value(s).unwrap_or(Json::Null)
}

/// Everything one invocation produced.
#[derive(Default)]
struct Results {
    records: Vec<EpisodeRecord>,
    summary: serde_json::Map<String, Json>,
    report: String,
}

fn pooled(records: &[EpisodeRecord], learner: &str) -> (f64, f64) {
    let xs: Vec<f64> = records
        .iter()
        .filter(|r| r.learner == learner)
        .map(|r| r.actions as f64)
        .collect();
    mean_sd(&xs)
}

fn learning_figure(
    name: &str,
    records: &[EpisodeRecord],
    ceiling: Option<f64>,
    optimum: f64,
    out: &Path,
) -> CliResult {
    use relkin::sim::report::{Figure, Series, draw_png};
    let mut by: BTreeMap<&str, BTreeMap<usize, Vec<f64>>> = BTreeMap::new();
    for r in records {
        by.entry(r.learner.as_str())
            .or_default()
            .entry(r.episode)
            .or_default()
            .push(r.reward);
    }
    let order = ["random", "nn", "default", "ts"];
    let series = order
        .iter()
        .filter_map(|l| by.get(l).map(|eps| (l, eps)))
        .map(|(l, eps)| {
            let (mean, sd): (Vec<f64>, Vec<f64>) = eps.values().map(|xs| mean_sd(xs)).unzip();
            Series {
                name: match *l {
                    "ts" => "task-sensitive".into(),
                    "default" => "default (Pasula)".into(),
                    "nn" => "nearest neighbour".into(),
                    x => x.to_string(),
                },
                mean,
                sd,
            }
        })
        .collect();
    let mut references = vec![("optimum".to_string(), optimum)];
    if let Some(c) = ceiling {
        references.push(("ε-limited ceiling".to_string(), c));
    }
    let fig = Figure {
        title: format!("{name}: episode reward (mean ± σ over runs)"),
        y_label: "episode reward".into(),
        series,
        references,
    };
    draw_png(&fig, &out.join(format!("{name}.png"))).map_err(CliError::other)
}

fn table_rows(s: &BTreeMap<String, LearnerSummary>) -> String {
    let mut t = String::from(
        "| learner | final reward (mean ± sd) | actions (final) | model size | learning s |\n|---|---|---|---|---|\n",
    );
    for l in ["random", "nn", "default", "ts"] {
        if let Some(x) = s.get(l) {
            t.push_str(&format!(
                "| {l} | {:.2} ± {:.2} | {:.2} ± {:.2} | {:.1} ± {:.1} | {:.1} |\n",
                x.final_reward_mean,
                x.final_reward_sd,
                x.actions_mean,
                x.actions_sd,
                x.model_size_mean,
                x.model_size_sd,
                x.learn_seconds
            ));
        }
    }
    t
}

fn do_world(
    world: WorldKind,
    o: &Options,
    res: &mut Results,
    keep: bool,
) -> Result<Option<(Protocol, Outcome)>, CliError> {
    let (p, out, secs) = run(world, o)?;
    let s = summarize(&out.records, 5);
    res.summary.insert(p.name.clone(), summary_json(&s));
    let (paper, ceiling, optimum) = match world {
        WorldKind::Chain => (
            "Fig. 4: TS and NN approach 3.5; default 'performs poorly'",
            3.36,
            3.5,
        ),
        WorldKind::Furniture => (
            "Fig. 5: TS close to 1.0, the only strategy that succeeds",
            0.95,
            1.0,
        ),
    };
    res.report.push_str(&format!(
        "## {} ({} runs × {} episodes, {:?}, {:.0} s)\n\nPaper: {paper}. ε-limited ceiling ≈ {ceiling}.\n\n{}\n![{}]({}.png)\n\n",
        p.name, p.runs, p.episodes, p.backend, secs, table_rows(&s), p.name, p.name
    ));
    let ceiling = (p.episodes == 30).then_some(ceiling);
    learning_figure(&p.name, &out.records, ceiling, optimum, &o.out)?;
    rules_section(&p, &out, o, res)?;
    res.records.extend(out.records.iter().cloned());
    Ok(keep.then_some((p, out)))
}

/// Write every rule agent's final rules to `rules/<world>-<learner>-run<r>.rk`
/// and add what they learned to the report (see
/// `relkin::sim::report::rulestats`): the outcomes that lump a joint's
/// discovery with repeats on the already open joint, which is where the
/// default and the task-sensitive learner differ.
fn rules_section(p: &Protocol, out: &Outcome, o: &Options, res: &mut Results) -> CliResult {
    let rel = Relational::new(p.world).map_err(CliError::other)?;
    let dir = o.out.join("rules");
    let mut per: BTreeMap<&str, Vec<RuleSetStats>> = BTreeMap::new();
    for t in &out.trained {
        let Some(agent) = t.agent.rule_agent() else {
            continue;
        };
        std::fs::create_dir_all(&dir)
            .map_err(|e| CliError::other(format!("creating {}: {e}", dir.display())))?;
        let text = relkin::rules::io::native::write_rules(rel.vocab(), agent.model().rules(), true);
        let file = dir.join(format!("{}-{}-run{}.rk", p.name, t.learner.name(), t.run));
        write_atomic(&file, text)
            .map_err(|e| CliError::other(format!("writing {}: {e}", file.display())))?;
        per.entry(t.learner.name())
            .or_default()
            .push(rule_set_stats(rel.vocab(), agent, p.options.step_cost));
    }
    if per.is_empty() {
        return Ok(());
    }
    let mut rows = String::from(
        "| learner | rules | mixed outcomes | failures they explain | attracting rules |\n|---|---|---|---|---|\n",
    );
    let mut js = serde_json::Map::new();
    let mut examples = String::new();
    for (l, xs) in &per {
        let m = |f: &dyn Fn(&RuleSetStats) -> usize| {
            mean_sd(&xs.iter().map(|x| f(x) as f64).collect::<Vec<_>>())
        };
        let (r, mo, mf, at) = (
            m(&|x| x.rules),
            m(&|x| x.mixed_outcomes),
            m(&|x| x.mixed_failures),
            m(&|x| x.attracting),
        );
        rows.push_str(&format!(
            "| {l} | {:.1} ± {:.1} | {:.1} ± {:.1} | {:.1} ± {:.1} | {:.1} ± {:.1} |\n",
            r.0, r.1, mo.0, mo.1, mf.0, mf.1, at.0, at.1
        ));
        js.insert(
            (*l).into(),
            json!({"rules_mean": r.0, "mixed_outcomes_mean": mo.0,
                   "mixed_failures_mean": mf.0, "attracting_mean": at.0}),
        );
        if let Some(e) = xs.iter().find_map(|x| x.example.as_ref()) {
            examples.push_str(&format!("- {l}: `{e}`\n"));
        }
    }
    let key = format!("{}_rules", p.name);
    res.summary.insert(key, Json::Object(js));
    res.report.push_str(&format!(
        "### What the rule learners learned ({})\n\nPer run, over each agent's own experiences: *mixed outcomes* are (rule, outcome) pairs that explain both a joint's discovery (ρ = +1) and a repeat on the already open joint (ρ = −0.1, the outcome's literals already hold, so it still \"reproduces\" s′); *attracting rules* are those among them valued above the step reward, which the greedy agent keeps choosing. Pasula's likelihood is the same for both readings; the task-sensitive variance term is not. Rules: `rules/{}-<learner>-run<r>.rk`.\n\n{rows}\n{}{}",
        p.name,
        p.name,
        if examples.is_empty() { "" } else { "The mixed outcome that explains the most failures, first run that has one:\n\n" },
        if examples.is_empty() { String::new() } else { examples + "\n" },
    ));
    Ok(())
}

fn do_generalize(p: &Protocol, out: &mut Outcome, o: &Options, res: &mut Results) -> CliResult {
    let prog = Progress::new("generalize");
    let recs = experiment::generalize(p, &mut out.trained, o.generalize_chains, 7..=10, &|d, n| {
        prog.tick(d, n)
    })
    .map_err(CliError::other)?;
    prog.finish();
    let s = summarize(&recs, o.generalize_chains);
    let mut g = serde_json::Map::new();
    let mut rows = String::from(
        "| learner | actions on 7–10 chains (mean ± σ over chains) | final reward |\n|---|---|---|\n",
    );
    for (l, x) in &s {
        let (m, sd) = pooled(&recs, l);
        let mut v = serde_json::to_value(x).unwrap_or(Json::Null);
        if let Json::Object(map) = &mut v {
            map.insert("actions_pooled_mean".into(), json!(m));
            map.insert("actions_pooled_sd".into(), json!(sd));
            map.insert(
                "chains".into(),
                json!(recs.iter().filter(|r| &r.learner == l).count()),
            );
        }
        g.insert(l.clone(), v);
        rows.push_str(&format!(
            "| {l} | {m:.2} ± {sd:.2} | {:.2} |\n",
            x.final_reward_mean
        ));
    }
    res.summary.insert("generalize".into(), Json::Object(g));
    res.report.push_str(&format!(
        "## generalize ({} chains of 7–10 boxes per run, learning on, ε = e⁻³)\n\nPaper: TS 2.1 (σ 0.3), NN 5.8 (σ 3.8) actions.\n\n{rows}\n",
        o.generalize_chains
    ));
    res.records.extend(recs);
    Ok(())
}

/// One row of the compactness table: the models as they are now.
struct CompactRow {
    label: &'static str,
    json: Json,
    row: String,
}

/// Measure the models of `out` now (TS rules, default rules, NN stored
/// experiences) against what NN saw: the actions of its records in `recs`
/// (every action is an experience, so NN cannot store more).
fn compactness_row<'a>(
    label: &'static str,
    out: &Outcome,
    recs: impl IntoIterator<Item = &'a EpisodeRecord>,
    paper: &str,
) -> CompactRow {
    let size = |l: Learner| -> Vec<f64> {
        out.trained
            .iter()
            .filter(|t| t.learner == l)
            .map(|t| t.agent.model_size() as f64)
            .collect()
    };
    let (tm, ts) = mean_sd(&size(Learner::Ts));
    let (nm, ns) = mean_sd(&size(Learner::Nn));
    let (dm, ds) = mean_sd(&size(Learner::Default));
    let mut seen: BTreeMap<usize, f64> = out.trained.iter().map(|t| (t.run, 0.0)).collect();
    for r in recs {
        if r.learner == Learner::Nn.name()
            && let Some(n) = seen.get_mut(&r.run)
        {
            *n += r.actions as f64;
        }
    }
    let (am, _) = mean_sd(&seen.into_values().collect::<Vec<_>>());
    CompactRow {
        label,
        json: json!({"ts_rules_mean": tm, "ts_rules_sd": ts, "default_rules_mean": dm,
                     "default_rules_sd": ds, "nn_experiences_mean": nm, "nn_experiences_sd": ns,
                     "nn_actions_mean": am, "ratio_nn_over_ts": nm / tm}),
        row: format!(
            "| {label} | {tm:.1} ± {ts:.1} | {nm:.1} ± {ns:.1} | {am:.1} | {:.1} | {paper} |\n",
            nm / tm
        ),
    }
}

const PAPER_CHAIN: &str = "TS 25.0 ± 9.6 vs NN 210.8 ± 34.9";
const PAPER_FURNITURE: &str = "TS 34.0 ± 3.8 vs NN 567.8 ± 94.4";

fn do_compactness(rows: Vec<CompactRow>, res: &mut Results) {
    let mut c = serde_json::Map::new();
    let mut table = String::from(
        "| models | TS rules (mean ± sd) | NN stored experiences (mean ± sd) | NN experiences seen | ratio | paper |\n|---|---|---|---|---|---|\n",
    );
    for r in rows {
        c.insert(r.label.into(), r.json);
        table.push_str(&r.row);
    }
    res.summary.insert("compactness".into(), Json::Object(c));
    res.report.push_str(&format!(
        "## compactness (non-default rules vs unique experiences)\n\n{table}\n\
         `chain` and `furniture` count the models at the end of the 30 training episodes \
         (experiments A and B); `chain_after_generalize` counts the chain models again after \
         the generalisation test, which keeps learning on the long chains. The paper reports \
         the chain numbers in its generalisation section (§VI-B.1) without saying which. \
         *NN experiences seen* is the number of actions NN took in a run (mean over runs), \
         an upper bound on what it can store: the paper's 210.8 stored chain experiences \
         imply at least that many actions.\n\n"
    ));
}

fn write_outputs(o: &Options, res: &Results, title: &str) -> CliResult {
    let io = |e: std::io::Error| CliError::other(format!("writing {}: {e}", o.out.display()));
    write_atomic(o.out.join("episodes.csv"), write_csv(&res.records)).map_err(io)?;
    let summary = serde_json::to_string_pretty(&Json::Object(res.summary.clone()))
        .map_err(CliError::other)?;
    write_atomic(o.out.join("summary.json"), summary + "\n").map_err(io)?;
    let report = format!(
        "# relkin: {title}\n\nSeed {}, {} runs × {} episodes, {} simulator, relearn trigger `{}`, ties `{}`, {} search run(s) per re-learning. Files: `episodes.csv`, `summary.json`.\n\n{}",
        o.seed,
        o.runs,
        o.episodes,
        if o.symbolic { "symbolic" } else { "physics" },
        format!("{:?}", o.relearn).to_lowercase(),
        format!("{:?}", o.ties).to_lowercase(),
        o.restarts.max(1),
        res.report
    );
    write_atomic(o.out.join("REPORT.md"), report).map_err(io)?;
    Ok(())
}

fn pool<T: Send>(o: &Options, f: impl FnOnce() -> T + Send) -> Result<T, CliError> {
    match o.threads {
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n.max(1))
            .build()
            .map_err(CliError::other)
            .map(|p| p.install(f)),
        None => Ok(f()),
    }
}

fn prepare(o: &Options) -> CliResult {
    std::fs::create_dir_all(&o.out)
        .map_err(|e| CliError::other(format!("creating {}: {e}", o.out.display())))
}

/// Run `relkin experiment`.
pub fn run_experiment(a: &ExperimentArgs) -> CliResult {
    let o = &a.opts;
    prepare(o)?;
    pool(o, || -> CliResult {
        let mut res = Results::default();
        match a.which {
            Which::Chain => {
                do_world(WorldKind::Chain, o, &mut res, false)?;
            }
            Which::Furniture => {
                do_world(WorldKind::Furniture, o, &mut res, false)?;
            }
            Which::Generalize => {
                if let Some((p, mut out)) = do_world(WorldKind::Chain, o, &mut res, true)? {
                    do_generalize(&p, &mut out, o, &mut res)?;
                }
            }
            // Compactness needs every experiment (the chain models are
            // counted again after the generalisation test).
            Which::Compactness => every_experiment(o, &mut res)?,
        }
        write_outputs(o, &res, &format!("experiment {:?}", a.which))?;
        println!("{}", res.report);
        Ok(())
    })?
}

/// Chain, furniture, generalize and compactness: compactness counts the
/// models at the end of the chain and furniture runs, and the chain models
/// again after generalize has gone on learning.
fn every_experiment(o: &Options, res: &mut Results) -> CliResult {
    let c = do_world(WorldKind::Chain, o, res, true)?;
    let f = do_world(WorldKind::Furniture, o, res, true)?;
    if let (Some((p, mut c)), Some((_, f))) = (c, f) {
        let mut rows = vec![
            compactness_row("chain", &c, &c.records, PAPER_CHAIN),
            compactness_row("furniture", &f, &f.records, PAPER_FURNITURE),
        ];
        do_generalize(&p, &mut c, o, res)?;
        let long = res.records.iter().filter(|r| r.experiment == "generalize");
        let seen = c.records.iter().chain(long);
        rows.push(compactness_row(
            "chain_after_generalize",
            &c,
            seen,
            PAPER_CHAIN,
        ));
        do_compactness(rows, res);
    }
    Ok(())
}

/// Run `relkin reproduce`: every experiment, one report.
pub fn run_reproduce(a: &ReproduceArgs) -> CliResult {
    let o = &a.opts;
    prepare(o)?;
    pool(o, || -> CliResult {
        let t = Instant::now();
        let mut res = Results::default();
        every_experiment(o, &mut res)?;
        res.report.push_str(&format!(
            "Total wall time: {:.0} s.\n",
            t.elapsed().as_secs_f64()
        ));
        write_outputs(o, &res, "reproduction of Höfer, Lang & Brock (ICRA 2014)")?;
        println!("{}", res.report);
        println!("outputs in {}", o.out.display());
        Ok(())
    })?
}
