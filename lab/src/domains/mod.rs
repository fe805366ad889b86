//! The benchmark on PDDL/PPDDL domains (`relkin bench-domains`, see
//! `docs/benchmarks.md`): GLIB's protocol on domains in pddlgym's layout —
//! random-exploration training transitions from the training problems
//! ([`protocol::training_stream`]), held-out (state, action) pairs from the
//! test problems ([`protocol::test_pairs`]) — learning with Pasula's and
//! the task-sensitive score for every training size and seed, and per
//! learned rule set the exact variational distance beside GLIB's sampled
//! estimate ([`metrics`]), planning success with the learned rules beside
//! the true model ([`planning`]), learning time and rule count. Outputs:
//! [`BenchResults::write`] (CSV, `summary.json`, `protocol.json`, a figure
//! per domain, `REPORT.md`).
//!
//! Deterministic: every random choice flows from the configured seeds
//! (streams per domain, seed and purpose); evaluation runs in parallel but
//! its results are collected in job order, so everything except the
//! measured times is independent of the number of threads.

pub mod metrics;
pub mod planning;
pub mod protocol;
pub mod report;

pub use metrics::{Distances, distances};
pub use planning::{PlanOutcome, PlanSettings, plan_model, plan_success};
pub use protocol::{
    ActionSpace, DomainSettings, LoadedDomain, TestPair, TestSet, TrainStream, test_pairs,
    training_stream,
};
pub use report::{BenchResults, DomainInfo, Row};

use rayon::prelude::*;
use relkin_pddl::Predictor;
use relkin_pddl::layout::{DomainFiles, domain_files};
use relkin_plan::online::mix_seed;
use relkin_rules::{LearnConfig, RuleSet, ScoreParams, learn};
use std::path::{Path, PathBuf};

/// The domains run by default: GLIB's three probabilistic ones.
pub const DEFAULT_DOMAINS: [&str; 3] = ["explodingblocks", "tireworld", "river"];

/// Deterministic IPC domains pddlgym ships, run beside GLIB's for the full
/// table of `docs/benchmarks.md` (there a perfect learner's distance is 0).
pub const IPC_DOMAINS: [&str; 5] = ["blocks", "gripper", "ferry", "hanoi", "sokoban"];

/// The training sizes of the full table (the default run uses 25 and 100).
pub const FULL_TRAIN: [usize; 5] = [25, 50, 100, 200, 400];

/// The training sizes run by default.
pub const DEFAULT_TRAIN: [usize; 2] = [25, 100];

/// Errors of the benchmark.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// A file could not be read or written.
    #[error("{0}")]
    Io(String),
    /// A domain or problem file is bad (located message).
    #[error("{0}")]
    Load(String),
    /// A domain asked for is not in the folder.
    #[error("no domain `{name}` in {dir} (expected {dir}/{name}.pddl)")]
    NoDomain {
        /// The name.
        name: String,
        /// The folder.
        dir: String,
    },
    /// The simulator failed (an ambiguous action, too many outcomes).
    #[error(transparent)]
    Sim(#[from] relkin_pddl::SimError),
    /// The protocol cannot be followed on a domain.
    #[error("{0}")]
    Protocol(String),
    /// The learner failed.
    #[error("learning: {0}")]
    Learn(String),
    /// Bad configuration.
    #[error("{0}")]
    Config(String),
}

/// The penalty weight α of the benchmark's learners (ndr's default; the
/// ICRA 2014 value is 1e-5). Measured on the default protocol (valid-action
/// random walks, 10 seeds, `docs/benchmarks.md` §4): never worse than 1e-5
/// and better at small training sizes (tireworld 0.073 → 0.035 at 25
/// transitions, explodingblocks 0.067 → 0.057); p_min made no difference.
pub const BENCH_ALPHA: f64 = 0.5;

/// A learner of the benchmark: a name and a score.
#[derive(Clone, Debug)]
pub struct Learner {
    /// Its name in the outputs (`pasula`, `ts`).
    pub name: String,
    /// The learner's configuration (its seed is replaced by the run's).
    pub config: LearnConfig,
}

impl Learner {
    /// Pasula's score with p_min 1e-7 (ICRA 2014) and α [`BENCH_ALPHA`],
    /// the default search.
    pub fn pasula() -> Learner {
        Learner::with_score(
            "pasula",
            ScoreParams::paper_pasula().with_alpha(BENCH_ALPHA),
        )
    }
    /// The task-sensitive score with p_min 1e-7 and β 30 (ICRA 2014), α
    /// [`BENCH_ALPHA`] (rewards: 1 for a transition into a goal state), the
    /// default search.
    pub fn ts() -> Learner {
        Learner::with_score("ts", ScoreParams::paper_ts().with_alpha(BENCH_ALPHA))
    }
    /// A learner named `name` with this score and the default search.
    pub fn with_score(name: &str, score: ScoreParams) -> Learner {
        Learner {
            name: name.into(),
            config: LearnConfig::with_score(score),
        }
    }
}

/// What to run ([`BenchConfig::new`]: a modest run — GLIB's three domains,
/// sizes 25 and 100, 3 seeds, both learners, GLIB's 100 test pairs per
/// action symbol, 5 planning runs per test problem, training data from
/// `mixed` walks (GLIB's "up to half no-ops": the rules learn
/// preconditions, so they plan) and test pairs from random walks over the
/// valid actions (the protocol of the ndr anchor); the full table of
/// `docs/benchmarks.md` adds [`IPC_DOMAINS`], [`FULL_TRAIN`] and 10 seeds).
#[derive(Clone, Debug)]
pub struct BenchConfig {
    /// The folder of domains in pddlgym's layout.
    pub domain_dir: PathBuf,
    /// The domains (file stems), in order.
    pub domains: Vec<String>,
    /// Training sizes: each learns from the first `n` transitions of its
    /// seed's stream.
    pub train: Vec<usize>,
    /// Seeds `first_seed … first_seed + seeds − 1`.
    pub seeds: usize,
    /// The first seed.
    pub first_seed: u64,
    /// The learners.
    pub learners: Vec<Learner>,
    /// Test pairs per action symbol (GLIB: 100).
    pub test_per_action: usize,
    /// Planning runs.
    pub plan: PlanSettings,
    /// Skip planning (success rates are NaN).
    pub skip_planning: bool,
    /// The action space of training exploration (`None`: pddlgym's of the
    /// domain, as GLIB's runner explores; default: `mixed`, measured in
    /// `docs/benchmarks.md` §4: valid-only walks teach no preconditions and
    /// their rules plan nothing).
    pub train_actions: Option<ActionSpace>,
    /// The action space of test exploration (`None`: pddlgym's of the
    /// domain; default: the valid actions).
    pub test_actions: Option<ActionSpace>,
    /// The cap of `mixed` walks: the largest share of invalid actions
    /// (default [`protocol::MAX_NO_OP_SHARE`], 0.1).
    pub max_no_op_share: f64,
    /// Keep every learned rule set in the results
    /// ([`BenchResults::learned_rules`], written under `rules/`; default:
    /// no).
    pub save_rules: bool,
}

impl BenchConfig {
    /// The default configuration over the domains of `domain_dir`.
    pub fn new(domain_dir: impl Into<PathBuf>) -> BenchConfig {
        BenchConfig {
            domain_dir: domain_dir.into(),
            domains: DEFAULT_DOMAINS.iter().map(|s| s.to_string()).collect(),
            train: DEFAULT_TRAIN.to_vec(),
            seeds: 3,
            first_seed: 0,
            learners: vec![Learner::pasula(), Learner::ts()],
            test_per_action: 100,
            plan: PlanSettings::default(),
            skip_planning: false,
            train_actions: Some(ActionSpace::Mixed),
            test_actions: Some(ActionSpace::Valid),
            max_no_op_share: protocol::MAX_NO_OP_SHARE,
            save_rules: false,
        }
    }
}

/// Progress of a benchmark run (for a progress bar; libraries never draw).
#[derive(Clone, Debug)]
pub enum BenchProgress<'a> {
    /// A domain was loaded and its data collected.
    Domain {
        /// Its name.
        name: &'a str,
        /// Pairs in its test set.
        test_pairs: usize,
    },
    /// A learning job finished (`done` of `total`).
    Learned {
        /// Jobs done.
        done: usize,
        /// Jobs in all.
        total: usize,
    },
    /// An evaluation job finished (`done` of `total`, in completion order).
    Evaluated {
        /// Jobs done.
        done: usize,
        /// Jobs in all.
        total: usize,
    },
}

/// FNV-1a of a name, for seed streams.
fn name_hash(s: &str) -> u64 {
    s.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// The seed of `purpose` (1 training, 2 test pairs, 3 planning, 4 sampled
/// estimate) for `domain` and `seed`.
pub fn stream_seed(seed: u64, domain: &str, purpose: u64) -> u64 {
    mix_seed(seed, name_hash(domain), purpose)
}

/// The domain files of `cfg`, checked.
fn files(cfg: &BenchConfig) -> Result<Vec<DomainFiles>, BenchError> {
    let dir = &cfg.domain_dir;
    if !dir.is_dir() {
        return Err(BenchError::Config(format!(
            "the domain folder {} does not exist",
            dir.display()
        )));
    }
    cfg.domains
        .iter()
        .map(|name| {
            let path = dir.join(format!("{name}.pddl"));
            if !path.is_file() {
                return Err(BenchError::NoDomain {
                    name: name.clone(),
                    dir: dir.display().to_string(),
                });
            }
            domain_files(&path).map_err(|e| BenchError::Io(format!("{}: {e}", path.display())))
        })
        .collect()
}

fn check(cfg: &BenchConfig) -> Result<(), BenchError> {
    let bad = |m: &str| Err(BenchError::Config(m.to_string()));
    if cfg.domains.is_empty() {
        return bad("no domains to run");
    }
    if cfg.train.is_empty() || cfg.train.contains(&0) {
        return bad("training sizes must be positive and at least one is needed");
    }
    if cfg.seeds == 0 {
        return bad("at least one seed is needed");
    }
    if cfg.learners.is_empty() {
        return bad("at least one learner is needed");
    }
    if !(0.0..=1.0).contains(&cfg.max_no_op_share) {
        return bad("the largest no-op share must be in [0, 1]");
    }
    if cfg.test_per_action == 0 {
        return bad("test pairs per action must be positive");
    }
    if cfg.plan.runs == 0 && !cfg.skip_planning {
        return bad("planning runs must be positive");
    }
    Ok(())
}

/// A domain's data: its test set and one training stream per seed.
struct Prepared {
    d: LoadedDomain,
    test: TestSet,
    streams: Vec<TrainStream>,
}

/// One learned rule set, waiting for evaluation.
struct Learned {
    domain: usize,
    seed: usize,
    learner: usize,
    train: usize,
    rules: RuleSet,
    seconds: f64,
    cpu_seconds: f64,
}

/// Run the benchmark. Learning jobs run one after the other (each learner
/// call uses the thread pool for its own searches, so its time is that of
/// one call on the machine); evaluations run in parallel.
pub fn run(
    cfg: &BenchConfig,
    progress: &(dyn Fn(BenchProgress<'_>) + Sync),
) -> Result<BenchResults, BenchError> {
    check(cfg)?;
    let started = std::time::Instant::now();
    let machine_before = crate::bench::machine();
    let mut train = cfg.train.clone();
    train.sort_unstable();
    train.dedup();
    let max_n = *train.last().expect("checked");
    let seeds: Vec<u64> = (0..cfg.seeds as u64).map(|s| cfg.first_seed + s).collect();
    let mut prepared = Vec::new();
    for f in files(cfg)? {
        let mut d = LoadedDomain::load(&f)?;
        if let Some(a) = cfg.train_actions {
            d.settings.action_space = a;
        }
        if let Some(a) = cfg.test_actions {
            d.settings.test_action_space = a;
        }
        d.settings.max_no_op_share = cfg.max_no_op_share;
        let test = test_pairs(
            &d,
            cfg.test_per_action,
            stream_seed(cfg.first_seed, &d.name, 2),
        )?;
        let streams = seeds
            .iter()
            .map(|&s| training_stream(&d, max_n, stream_seed(s, &d.name, 1)))
            .collect::<Result<Vec<_>, _>>()?;
        progress(BenchProgress::Domain {
            name: &d.name,
            test_pairs: test.pairs.len(),
        });
        prepared.push(Prepared { d, test, streams });
    }
    // Learning, one job at a time.
    let total = prepared.len() * seeds.len() * cfg.learners.len() * train.len();
    let mut learned = Vec::with_capacity(total);
    for (di, p) in prepared.iter().enumerate() {
        for (si, &seed) in seeds.iter().enumerate() {
            for (li, l) in cfg.learners.iter().enumerate() {
                for &n in &train {
                    let data = relkin_pddl::explore::to_experiences(
                        &p.d.domain,
                        &p.streams[si].transitions[..n],
                    )
                    .map_err(|e| BenchError::Protocol(format!("{}: {e}", p.d.name)))?;
                    let lc = l.config.clone().with_seed(seed);
                    let cpu0 = crate::bench::cpu_seconds();
                    let report = learn(&p.d.domain.vocab, &data, &lc).map_err(|e| {
                        BenchError::Learn(format!("{} ({}): {e}", p.d.name, l.name))
                    })?;
                    learned.push(Learned {
                        domain: di,
                        seed: si,
                        learner: li,
                        train: n,
                        rules: report.rules,
                        seconds: report.seconds,
                        cpu_seconds: match (cpu0, crate::bench::cpu_seconds()) {
                            (Some(a), Some(b)) => b - a,
                            _ => f64::NAN,
                        },
                    });
                    progress(BenchProgress::Learned {
                        done: learned.len(),
                        total,
                    });
                }
            }
        }
    }
    // Evaluation in parallel: the learned rule sets, then the true model of
    // every (domain, seed).
    let done = std::sync::atomic::AtomicUsize::new(0);
    let n_eval = learned.len() + prepared.len() * seeds.len();
    let tick = || {
        let k = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        progress(BenchProgress::Evaluated {
            done: k,
            total: n_eval,
        });
    };
    let evaluate = |p: &Prepared, rules: &RuleSet, seed: u64| -> Result<Evaluation, BenchError> {
        let predictor = Predictor::of(&p.d.domain).map_err(BenchError::Protocol)?;
        let dist = distances(
            &predictor,
            rules,
            &p.test.pairs,
            stream_seed(seed, &p.d.name, 4),
        );
        let plan = if cfg.skip_planning {
            None
        } else {
            Some(plan_success(
                &p.d,
                rules,
                &cfg.plan,
                stream_seed(seed, &p.d.name, 3),
            ))
        };
        Ok(Evaluation { dist, plan })
    };
    let learned_eval: Vec<Evaluation> = learned
        .par_iter()
        .map(|j| {
            let r = evaluate(&prepared[j.domain], &j.rules, seeds[j.seed]);
            tick();
            r
        })
        .collect::<Result<_, _>>()?;
    let true_jobs: Vec<(usize, usize)> = (0..prepared.len())
        .flat_map(|d| (0..seeds.len()).map(move |s| (d, s)))
        .collect();
    let true_eval: Vec<Evaluation> = true_jobs
        .par_iter()
        .map(|&(d, s)| {
            let p = &prepared[d];
            let rules = p.d.domain.rules().expect("checked at load");
            let r = evaluate(p, rules, seeds[s]);
            tick();
            r
        })
        .collect::<Result<_, _>>()?;
    let mut results = report::assemble(
        cfg,
        &train,
        &seeds,
        &prepared
            .iter()
            .map(|p| (&p.d, &p.test, &p.streams[..]))
            .collect::<Vec<_>>(),
        &learned
            .iter()
            .zip(learned_eval)
            .map(|(j, e)| report::Job {
                domain: j.domain,
                seed: j.seed,
                learner: j.learner,
                train: j.train,
                rules: j.rules.rules.len(),
                seconds: j.seconds,
                cpu_seconds: j.cpu_seconds,
                eval: e,
            })
            .collect::<Vec<_>>(),
        &true_eval,
    );
    if cfg.save_rules {
        for j in &learned {
            let p = &prepared[j.domain];
            let text = relkin_rules::io::write_rules(
                &p.d.domain.vocab,
                &j.rules,
                relkin_engine::io::Syntax::Native,
            )
            .map_err(|e| BenchError::Protocol(format!("{}: {e}", p.d.name)))?;
            let name = format!(
                "rules/{}/{}-{}-seed{}.rk",
                p.d.name, cfg.learners[j.learner].name, j.train, seeds[j.seed]
            );
            results.learned_rules.push((PathBuf::from(name), text));
        }
    }
    results.machine = report::describe_machine(&machine_before, &crate::bench::machine());
    results.wall_seconds = started.elapsed().as_secs_f64();
    Ok(results)
}

/// The evaluation of one rule set.
#[derive(Clone, Debug)]
pub struct Evaluation {
    /// Its distances on the test set.
    pub dist: Distances,
    /// Its planning runs (`None`: skipped).
    pub plan: Option<PlanOutcome>,
}

/// The `pddl/` folder of the pddlgym installation of `python` (the
/// interpreter to ask: `$RELKIN_PYTHON` if set, else `python3`).
pub fn pddlgym_dir(python: Option<&str>) -> Result<PathBuf, String> {
    let py = python
        .map(str::to_string)
        .or_else(|| std::env::var("RELKIN_PYTHON").ok())
        .unwrap_or_else(|| "python3".into());
    let hint = "install it (`pip install pddlgym==0.0.7`), set RELKIN_PYTHON to a Python that has it, or pass --domain-dir";
    let out = std::process::Command::new(&py)
        .args([
            "-c",
            "import os, pddlgym; print(os.path.join(os.path.dirname(pddlgym.__file__), 'pddl'))",
        ])
        .output()
        .map_err(|e| format!("cannot run `{py}` to find pddlgym ({e}): {hint}"))?;
    if !out.status.success() {
        return Err(format!("`{py}` has no pddlgym: {hint}"));
    }
    let dir = PathBuf::from(String::from_utf8_lossy(&out.stdout).trim());
    if !Path::new(&dir).is_dir() {
        return Err(format!(
            "pddlgym's domain folder {} does not exist: {hint}",
            dir.display()
        ));
    }
    Ok(dir)
}
