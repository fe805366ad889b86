//! `relkin bench-domains`: the PDDL benchmark of [`relkin::lab::domains`]
//! (GLIB's protocol on pddlgym's domains). Parses, runs, prints.

use super::experiment::Bars;
use super::{CliError, CliResult};
use relkin::lab::domains::{self, BenchConfig, BenchProgress, Learner};
use relkin::plan::replan::Search;
use std::path::PathBuf;

/// Arguments of `relkin bench-domains`.
#[derive(clap::Args, Debug)]
pub struct BenchDomainsArgs {
    /// Domains (file stems, comma-separated); default: GLIB's
    /// explodingblocks, tireworld, river (the full table of
    /// docs/benchmarks.md adds blocks, gripper, ferry, hanoi).
    #[arg(long, value_delimiter = ',')]
    pub domains: Vec<String>,
    /// Training sizes (comma-separated; the full table: 25,50,100,200,400).
    #[arg(long, value_delimiter = ',', default_value = "25,100")]
    pub train: Vec<usize>,
    /// Seeds per (domain, learner, size) (the full table: 10).
    #[arg(long, default_value_t = 3)]
    pub seeds: usize,
    /// The first seed.
    #[arg(long, default_value_t = 0)]
    pub first_seed: u64,
    /// Output folder.
    #[arg(long, default_value = "results/bench-domains")]
    pub out: PathBuf,
    /// A folder of domains in pddlgym's layout (`<name>.pddl`, `<name>/`,
    /// `<name>_test/`); default: the pddlgym installation of
    /// $RELKIN_PYTHON, else of python3.
    #[arg(long)]
    pub domain_dir: Option<PathBuf>,
    /// Learners (comma-separated): pasula, ts.
    #[arg(long, value_delimiter = ',', default_value = "pasula,ts")]
    pub learners: Vec<String>,
    /// Held-out pairs per action symbol (GLIB: 100).
    #[arg(long, default_value_t = 100)]
    pub test_per_action: usize,
    /// Planning runs per test problem.
    #[arg(long, default_value_t = 5)]
    pub plan_runs: usize,
    /// Expanded states per search of the replanner.
    #[arg(long, default_value_t = 10_000)]
    pub plan_nodes: usize,
    /// States the replanner holds per planning call (bounds its memory).
    #[arg(long, default_value_t = 50_000)]
    pub plan_states: usize,
    /// The replanner's search: `astar` (weight 1), `astar:W` (weighted
    /// A*, W ≥ 0), `greedy` (greedy best-first, as FF-Replan) or `anytime`
    /// (greedy's first plan, then A* within the same budget for a cheaper
    /// one).
    #[arg(long, default_value = "astar")]
    pub plan_search: String,
    /// Skip planning.
    #[arg(long)]
    pub no_planning: bool,
    /// Action space of training exploration: `mixed` (default: uniform
    /// draws from all ground actions with the no-ops' share capped at
    /// `--max-no-op-share`; GLIB's "up to half no-ops" is 0.5), the `valid`
    /// ground actions (the ndr anchor's random walks: no preconditions
    /// learned, the rules do not plan),
    /// `all` ground actions, or `pddlgym` (the domain's pddlgym action
    /// space, as GLIB's runner explores).
    #[arg(long, default_value = "mixed")]
    pub train_actions: String,
    /// Action space of test exploration (`valid`, `mixed`, `all`, `pddlgym`).
    #[arg(long, default_value = "valid")]
    pub test_actions: String,
    /// The largest share of no-ops (invalid actions) in a `mixed` walk
    /// (GLIB: up to half; the default 0.1 is measured in docs/benchmarks.md).
    #[arg(long, default_value_t = domains::protocol::MAX_NO_OP_SHARE)]
    pub max_no_op_share: f64,
    /// Penalty weight α of both learners (default: 0.5, see
    /// docs/benchmarks.md).
    #[arg(long)]
    pub alpha: Option<f64>,
    /// Noise probability p_min (and p_min of the default rule) of both
    /// learners (default: the ICRA 2014 value).
    #[arg(long)]
    pub p_min: Option<f64>,
    /// Independent search runs per action of both learners; the best is
    /// kept (default: the learner's, 8).
    #[arg(long)]
    pub restarts: Option<usize>,
    /// Also write every learned rule set, in the native syntax, to
    /// `rules/<domain>/<learner>-<size>-seed<seed>.rk` under --out.
    #[arg(long)]
    pub save_rules: bool,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
}

/// Run `relkin bench-domains`.
pub fn run(a: &BenchDomainsArgs) -> CliResult {
    let dir = match &a.domain_dir {
        Some(d) => d.clone(),
        None => domains::pddlgym_dir(None).map_err(CliError::input)?,
    };
    let mut cfg = BenchConfig::new(dir);
    if !a.domains.is_empty() {
        cfg.domains = a.domains.clone();
    }
    cfg.train = a.train.clone();
    cfg.seeds = a.seeds;
    cfg.first_seed = a.first_seed;
    cfg.test_per_action = a.test_per_action;
    cfg.plan.runs = a.plan_runs;
    cfg.plan.max_nodes = a.plan_nodes;
    cfg.plan.max_states = a.plan_states;
    cfg.plan.search = a
        .plan_search
        .parse::<Search>()
        .map_err(|e| CliError::input(format!("--plan-search: {e}")))?;
    cfg.skip_planning = a.no_planning;
    let space = |s: &str, flag: &str| match s {
        "pddlgym" => Ok(None),
        x => domains::ActionSpace::parse(x).map(Some).ok_or_else(|| {
            CliError::input(format!(
                "{flag}: unknown action space `{x}` (mixed, valid, all, pddlgym)"
            ))
        }),
    };
    cfg.train_actions = space(&a.train_actions, "--train-actions")?;
    cfg.test_actions = space(&a.test_actions, "--test-actions")?;
    cfg.max_no_op_share = a.max_no_op_share;
    cfg.save_rules = a.save_rules;
    cfg.learners = a
        .learners
        .iter()
        .map(|l| match l.as_str() {
            "pasula" => Ok(Learner::pasula()),
            "ts" => Ok(Learner::ts()),
            x => Err(CliError::input(format!(
                "unknown learner `{x}` (expected pasula or ts)"
            ))),
        })
        .collect::<Result<_, _>>()?;
    for l in &mut cfg.learners {
        if let Some(x) = a.alpha {
            l.config.score = l.config.score.clone().with_alpha(x);
        }
        if let Some(x) = a.p_min {
            l.config.score = l.config.score.clone().with_p_min(x).with_p_min_nid(x);
        }
        if let Some(r) = a.restarts {
            l.config.restarts = r.max(1);
        }
    }
    std::fs::create_dir_all(&a.out)
        .map_err(|e| CliError::other(format!("creating {}: {e}", a.out.display())))?;
    let bar = Bars::new("jobs");
    let progress = |p: BenchProgress<'_>| match p {
        BenchProgress::Domain { name, test_pairs } => {
            if bar.terminal {
                eprintln!("{name}: {test_pairs} test pairs");
            }
        }
        BenchProgress::Learned { done, total } => bar.tick("learning", done, total),
        BenchProgress::Evaluated { done, total } => bar.tick("evaluating", done, total),
    };
    let go = || domains::run(&cfg, &progress);
    let res = super::with_threads(a.threads, go)?;
    bar.finish();
    let res = res.map_err(|e| match e {
        domains::BenchError::Load(_)
        | domains::BenchError::NoDomain { .. }
        | domains::BenchError::Config(_) => CliError::input(e),
        e => CliError::other(e),
    })?;
    res.write(&a.out).map_err(CliError::other)?;
    println!("{}", res.report_md());
    println!("outputs in {}", a.out.display());
    Ok(())
}
