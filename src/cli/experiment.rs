//! `relkin experiment …` and `relkin reproduce`: the paper's experiments,
//! their records, summary, figures and report.

use super::{CliError, CliResult};
use relkin::agents::{Relearn, Ties};
use relkin::lab::experiment::{Backend, Learner};
use relkin::lab::reproduce::{self, Suite, SuiteOptions};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Mutex;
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
    /// The task "reveal the prismatic joint" within 10 actions: the greedy
    /// task-sensitive learner against the same learner planning with the
    /// rules it has learned so far, and random.
    Prismatic,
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

impl Options {
    /// The suite's options.
    fn suite(&self) -> Result<SuiteOptions, CliError> {
        let mut s = SuiteOptions::default()
            .runs(self.runs)
            .episodes(self.episodes)
            .seed(self.seed)
            .backend(if self.symbolic {
                Backend::Symbolic
            } else {
                Backend::Physics
            })
            .relearn(match self.relearn {
                Trigger::Loose => Relearn::Loose,
                Trigger::Reward => Relearn::RewardAware,
                Trigger::Strict => Relearn::Strict,
                Trigger::Likely => Relearn::Likely,
            })
            .restarts(self.restarts)
            .ties(match self.ties {
                TieBreak::Random => Ties::Random,
                TieBreak::Evidence => Ties::Evidence,
            })
            .max_elements(self.max_elements)
            .action_cap(self.action_cap)
            .generalize_chains(self.generalize_chains);
        if let Some(ls) = &self.learners {
            let ls = ls
                .iter()
                .map(|n| {
                    Learner::ALL
                        .into_iter()
                        .find(|l| l.name() == n.as_str())
                        .ok_or_else(|| {
                            CliError::input(format!(
                                "unknown learner `{n}` (random, nn, default, ts)"
                            ))
                        })
                })
                .collect::<Result<_, _>>()?;
            s = s.learners(ls);
        }
        Ok(s)
    }
}

/// One progress bar per stage (an experiment, a phase of a benchmark),
/// counting `unit`s, drawn only on a terminal.
pub(crate) struct Bars {
    current: Mutex<Option<(String, indicatif::ProgressBar)>>,
    pub(crate) terminal: bool,
    unit: &'static str,
}

impl Bars {
    pub(crate) fn new(unit: &'static str) -> Bars {
        Bars {
            current: Mutex::new(None),
            terminal: std::io::stderr().is_terminal(),
            unit,
        }
    }

    pub(crate) fn tick(&self, stage: &str, done: usize, total: usize) {
        if !self.terminal {
            return;
        }
        let Ok(mut cur) = self.current.lock() else {
            return;
        };
        if cur.as_ref().is_none_or(|(s, _)| s != stage) {
            if let Some((_, b)) = cur.take() {
                b.finish_and_clear();
            }
            let b = indicatif::ProgressBar::new(total as u64);
            b.set_style(
                indicatif::ProgressStyle::with_template(&format!(
                    "{{msg:>12}} [{{bar:40}}] {{pos}}/{{len}} {}, {{elapsed}}",
                    self.unit
                ))
                .expect("template")
                .progress_chars("=> "),
            );
            b.set_message(stage.to_string());
            *cur = Some((stage.to_string(), b));
        }
        if let Some((_, b)) = cur.as_ref() {
            b.set_length(total as u64);
            b.set_position(done as u64);
        }
    }

    pub(crate) fn finish(&self) {
        if let Ok(mut cur) = self.current.lock()
            && let Some((_, b)) = cur.take()
        {
            b.finish_and_clear();
        }
    }
}

/// Run `which` on the thread pool the options ask for, write the outputs and
/// print the report.
fn run_suite(which: Suite, o: &Options, title: &str, total_time: bool) -> CliResult {
    let opts = o.suite()?;
    // Fail before hours of work if the output folder cannot be made.
    std::fs::create_dir_all(&o.out)
        .map_err(|e| CliError::other(format!("creating {}: {e}", o.out.display())))?;
    let bars = Bars::new("episodes");
    let t = Instant::now();
    let run = || reproduce::run(which, &opts, &|s, d, n| bars.tick(s, d, n));
    let mut res = super::with_threads(o.threads, run)?.map_err(CliError::other)?;
    bars.finish();
    if total_time {
        res.report.push_str(&format!(
            "Total wall time: {:.0} s.\n",
            t.elapsed().as_secs_f64()
        ));
    }
    res.write(&o.out, &opts, title).map_err(CliError::other)?;
    println!("{}", res.report);
    Ok(())
}

/// Run `relkin experiment`.
pub fn run_experiment(a: &ExperimentArgs) -> CliResult {
    let which = match a.which {
        Which::Chain => Suite::Chain,
        Which::Furniture => Suite::Furniture,
        Which::Generalize => Suite::Generalize,
        Which::Compactness => Suite::Compactness,
        Which::Prismatic => Suite::Prismatic,
    };
    run_suite(which, &a.opts, &format!("experiment {:?}", a.which), false)
}

/// Run `relkin reproduce`: every experiment, one report.
pub fn run_reproduce(a: &ReproduceArgs) -> CliResult {
    run_suite(
        Suite::All,
        &a.opts,
        "reproduction of Höfer, Lang & Brock (ICRA 2014)",
        true,
    )?;
    println!("outputs in {}", a.opts.out.display());
    Ok(())
}
