//! `relkin plan`: plan with a rule set from a state to a goal, and
//! optionally execute the planner online in a simulator of (possibly other)
//! true rules.

use super::learn::Inputs;
use super::{CliError, CliResult};
use relkin::engine::io::{self, Goal, Syntax};
use relkin::engine::{Fact, GroundAtom, Vocabulary};
use relkin::plan::online::{OnlineConfig, OnlineReport, simulate_with};
use relkin::plan::replan::Search;
use relkin::plan::{
    Budget, BudgetError, Domain, Method, NoiseModel, Objective, PlanReport, Planner, PlannerKind,
    Request, Semantics, show_step,
};
use relkin::rules::RuleSet;
use serde_json::{Value as Json, json};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// Which planner: relkin-plan's [`PlannerKind`], its names and summaries as
/// the flag's possible values.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PlannerArg(pub PlannerKind);

impl clap::ValueEnum for PlannerArg {
    fn value_variants<'a>() -> &'a [Self] {
        const ALL: [PlannerArg; 5] = [
            PlannerArg(PlannerKind::ALL[0]),
            PlannerArg(PlannerKind::ALL[1]),
            PlannerArg(PlannerKind::ALL[2]),
            PlannerArg(PlannerKind::ALL[3]),
            PlannerArg(PlannerKind::ALL[4]),
        ];
        &ALL
    }

    fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
        Some(clap::builder::PossibleValue::new(self.0.name()).help(self.0.summary()))
    }
}

/// What the noise outcome does.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum NoiseArg {
    /// Nothing changes (value below it times --kappa).
    NoChange,
    /// The episode fails.
    Fail,
    /// Dropped; the other outcomes renormalised.
    Renormalise,
}

/// Absorbing goals or cumulative rewards.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ObjectiveArg {
    /// A goal state ends the episode; its reward counts once.
    Absorbing,
    /// The state reward counts at every step.
    Cumulative,
}

/// Arguments of `relkin plan`.
#[derive(clap::Args, Debug)]
pub struct PlanArgs {
    /// Inputs.
    #[command(flatten)]
    pub inputs: Inputs,
    /// Rules file (the planner's model; with --domain, default: the
    /// domain's exact rules).
    #[arg(long, required_unless_present = "domain")]
    pub rules: Option<PathBuf>,
    /// Start state file.
    #[arg(long, required_unless_present = "problem")]
    pub state: Option<PathBuf>,
    /// Goal (reward) file; without one, only the rules' outcome rewards count.
    #[arg(long)]
    pub goal: Option<PathBuf>,
    /// A PDDL/PPDDL domain (with --problem): its vocabulary, which --rules
    /// are moved into by name; its exact rules as the model without --rules
    /// and as the simulated world of --simulate without --true-rules.
    #[arg(long, requires = "problem")]
    pub domain: Option<PathBuf>,
    /// A PDDL problem of --domain: the start state and goal (instead of
    /// --state and --goal); the planner chooses among the problem's ground
    /// actions (each action on distinct objects of its parameters' types).
    #[arg(long, requires = "domain", conflicts_with_all = ["state", "goal"])]
    pub problem: Option<PathBuf>,
    /// The planner.
    #[arg(long, value_enum, default_value_t = PlannerArg(PlannerKind::Prada))]
    pub planner: PlannerArg,
    /// Steps planned for.
    #[arg(long, default_value_t = 4)]
    pub horizon: usize,
    /// Samples: PRADA's sequences (2000), UCT's episodes (10000), the
    /// replanner's estimate runs (200); not used by expectimax.
    #[arg(long)]
    pub samples: Option<usize>,
    /// Time limit per planning call, in seconds.
    #[arg(long)]
    pub time_limit: Option<f64>,
    /// The replanner's search (with --planner replan): `astar` (weight 1,
    /// the default), `astar:W` (weighted A*, W ≥ 0), `greedy` (greedy
    /// best-first, as FF-Replan) or `anytime` (greedy's first plan, then A*
    /// within the same budget for a cheaper one).
    #[arg(long)]
    pub search: Option<String>,
    /// The replanner's expanded states per search (with --planner replan;
    /// default 10000).
    #[arg(long)]
    pub max_nodes: Option<usize>,
    /// Seed of every random choice.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Discount γ in (0, 1].
    #[arg(long, default_value_t = 0.95)]
    pub discount: f64,
    /// What the noise outcome does.
    #[arg(long, value_enum, default_value_t = NoiseArg::NoChange)]
    pub noise: NoiseArg,
    /// Value factor below noise outcomes (with --noise no-change).
    #[arg(long, default_value_t = 1.0)]
    pub kappa: f64,
    /// Objective.
    #[arg(long, value_enum, default_value_t = ObjectiveArg::Absorbing)]
    pub objective: ObjectiveArg,
    /// Ignore the rules' outcome rewards.
    #[arg(long)]
    pub no_outcome_rewards: bool,
    /// Execute the planner online this many times in a simulator.
    #[arg(long)]
    pub simulate: Option<usize>,
    /// Steps per simulated run (default: the horizon).
    #[arg(long)]
    pub max_steps: Option<usize>,
    /// Rules of the simulated world (default: the planner's rules; with
    /// --domain, the domain's exact rules), moved into the planner's
    /// vocabulary by name; its noise outcome changes nothing.
    #[arg(long)]
    pub true_rules: Option<PathBuf>,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

struct Loaded {
    vocab: Vocabulary,
    rules: RuleSet,
    world: Option<RuleSet>,
    start: Vec<Fact>,
    goal: Option<Goal>,
    /// The actions the planner chooses among (`None`: every grounding).
    actions: Option<Vec<GroundAtom>>,
}

fn load(a: &PlanArgs) -> Result<Loaded, CliError> {
    if let (Some(d), Some(p)) = (&a.domain, &a.problem) {
        return load_pddl(a, d, p);
    }
    let (Some(rules_path), Some(state_path)) = (&a.rules, &a.state) else {
        return Err(CliError::input(
            "pass --rules and --state, or --domain and --problem",
        ));
    };
    let syntax = a.inputs.format.map(Syntax::from);
    let mut vocab = a.inputs.vocabulary(&[rules_path, state_path])?;
    let rules =
        relkin::rules::io::load_rules(rules_path, syntax, &mut vocab).map_err(CliError::input)?;
    let start = io::load_state(state_path, syntax, &mut vocab).map_err(CliError::input)?;
    let goal = match &a.goal {
        Some(p) => Some(io::load_goal(p, syntax, &mut vocab).map_err(CliError::input)?),
        None => None,
    };
    let world = match &a.true_rules {
        Some(p) => {
            Some(relkin::rules::io::load_rules(p, syntax, &mut vocab).map_err(CliError::input)?)
        }
        None => None,
    };
    Ok(Loaded {
        vocab,
        rules,
        world,
        start,
        goal,
        actions: None,
    })
}

/// `--domain D --problem P`: the problem's initial state, goal and action
/// space in the domain's vocabulary, into which rules files are read by
/// name.
fn load_pddl(a: &PlanArgs, dpath: &Path, ppath: &Path) -> Result<Loaded, CliError> {
    let mut domain = relkin::pddl::Domain::load(dpath).map_err(super::pddl::load_error)?;
    let inst = relkin::pddl::Instance::load(&mut domain, ppath).map_err(super::pddl::load_error)?;
    let goal = inst.goal.to_engine().ok_or_else(|| {
        CliError::input(format!(
            "{}: unsupported: a goal that is not a conjunction of literals (the planners need one)",
            ppath.display()
        ))
    })?;
    let actions = relkin::pddl::sim::Simulator::new(&domain, &inst).ground_actions();
    let mut vocab = domain.vocab.clone();
    let exact = || -> Result<RuleSet, CliError> {
        domain
            .rules()
            .cloned()
            .map_err(|e| CliError::input(format!("{}: no exact rules: {e}", dpath.display())))
    };
    // Rules files are read into the domain's vocabulary by name
    // (`load_rules` moves a file's own numbering of the symbols).
    let syntax = a.inputs.format.map(Syntax::from);
    let mut read =
        |p: &Path| relkin::rules::io::load_rules(p, syntax, &mut vocab).map_err(CliError::input);
    let rules = match &a.rules {
        Some(p) => read(p)?,
        None => exact()?,
    };
    let world = match (&a.true_rules, a.simulate) {
        (Some(p), _) => Some(read(p)?),
        (None, Some(_)) => Some(exact()?),
        (None, None) => None,
    };
    Ok(Loaded {
        vocab,
        rules,
        world,
        start: inst.init.facts(),
        goal: Some(goal),
        actions: Some(actions),
    })
}

fn semantics(a: &PlanArgs) -> Semantics {
    Semantics {
        noise: match a.noise {
            NoiseArg::NoChange => NoiseModel::NoChange { kappa: a.kappa },
            NoiseArg::Fail => NoiseModel::Fail,
            NoiseArg::Renormalise => NoiseModel::Renormalise,
        },
        discount: a.discount,
        objective: match a.objective {
            ObjectiveArg::Absorbing => Objective::Absorbing,
            ObjectiveArg::Cumulative => Objective::Cumulative,
        },
        outcome_rewards: !a.no_outcome_rewards,
    }
}

fn planner(a: &PlanArgs) -> Result<Box<dyn Planner>, CliError> {
    let limit = match a.time_limit {
        None => None,
        Some(s) if s.is_finite() && s >= 0.0 => Some(Duration::from_secs_f64(s)),
        Some(_) => {
            return Err(CliError::input(
                "--time-limit must be a non-negative number of seconds",
            ));
        }
    };
    let search = match &a.search {
        None => None,
        Some(s) => Some(
            s.parse::<Search>()
                .map_err(|e| CliError::input(format!("--search: {e}")))?,
        ),
    };
    let budget = Budget {
        samples: a.samples,
        max_nodes: a.max_nodes,
        time_limit: limit,
        search,
    };
    budget.check(a.planner.0).map_err(|e| {
        CliError::input(match e {
            BudgetError::NotReplanner => {
                "--search and --max-nodes are the replanner's: use them with --planner replan"
            }
            BudgetError::NoNodes => "--max-nodes must be at least 1",
        })
    })?;
    Ok(a.planner.0.build(budget))
}

fn steps_json(v: &Vocabulary, r: &PlanReport) -> Vec<String> {
    r.plan.iter().map(|s| show_step(v, s)).collect()
}

fn report_json(v: &Vocabulary, r: &PlanReport, horizon: usize, seed: u64) -> Json {
    let (method, nodes, runs) = match r.exact.map(|e| e.method) {
        Some(Method::Enumeration { nodes }) => (json!("enumeration"), json!(nodes), Json::Null),
        Some(Method::Simulation { runs, .. }) => (json!("simulation"), Json::Null, json!(runs)),
        None => (Json::Null, Json::Null, Json::Null),
    };
    json!({
        "planner": r.planner,
        "horizon": horizon,
        "seed": seed,
        "plan": steps_json(v, r),
        "first_action": r.first_action.as_ref().map(|a| show_step(v, &relkin::plan::Step::Act(a.clone()))),
        "value": r.estimate.value,
        "goal_probability": r.estimate.goal_probability,
        "std_error": r.estimate.std_error,
        "exact_value": r.exact.map(|e| e.value),
        "exact_goal_probability": r.exact.and_then(|e| e.goal_probability),
        "exact_method": method,
        "exact_nodes": nodes,
        "exact_runs": runs,
        "stop_reason": r.stop.name(),
        "work": r.work,
        "states": r.states,
        "seconds": r.seconds,
        "eval_seconds": r.eval_seconds,
    })
}

fn opt(x: Option<f64>) -> String {
    x.map_or("n/a".to_string(), |v| format!("{v:.4}"))
}

fn print_report(v: &Vocabulary, r: &PlanReport, horizon: usize) {
    let plan = steps_json(v, r);
    println!(
        "{} (horizon {horizon}): {}",
        r.planner,
        if plan.is_empty() {
            "no action".to_string()
        } else {
            plan.join(" ")
        }
    );
    println!(
        "  estimate: value {:.4}, goal probability {}{}",
        r.estimate.value,
        opt(r.estimate.goal_probability),
        r.estimate
            .std_error
            .map_or(String::new(), |s| format!(" (standard error {s:.4})"))
    );
    if let Some(e) = r.exact {
        let how = match e.method {
            Method::Enumeration { nodes } => format!("enumerated, {nodes} nodes"),
            Method::Simulation { runs, value_se, .. } => {
                format!("{runs} simulated runs, standard error {value_se:.4}")
            }
        };
        println!(
            "  exact:    value {:.4}, goal probability {} ({how})",
            e.value,
            opt(e.goal_probability)
        );
    }
    let unit = match r.planner {
        "prada" | "aprada" => "sequences scored",
        "uct" => "episodes",
        "replan" => "states expanded",
        _ => "nodes solved",
    };
    println!(
        "  stopped: {} after {} {unit} ({} states generated) in {:.4} s",
        r.stop.name(),
        r.work,
        r.states,
        r.seconds
    );
}

struct Bar(Option<indicatif::ProgressBar>);

impl Bar {
    fn new(total: usize) -> Bar {
        Bar(std::io::stderr().is_terminal().then(|| {
            let b = indicatif::ProgressBar::new(total as u64);
            b.set_style(
                indicatif::ProgressStyle::with_template(
                    "{msg} [{bar:40}] {pos}/{len} runs, {elapsed}",
                )
                .expect("template")
                .progress_chars("=> "),
            );
            b.set_message("simulate");
            b
        }))
    }
}

fn simulate_json(o: &OnlineReport, max_steps: usize) -> Json {
    json!({
        "runs": o.runs,
        "max_steps": max_steps,
        "successes": o.successes,
        "success_rate": o.success_rate(),
        "mean_steps": o.steps.mean(),
        "mean_reward": o.reward.mean(),
        "reward_std_error": o.reward.std_error(),
        "calls": o.call_seconds.count(),
        "seconds": o.call_seconds.mean(),
        "max_call_seconds": o.max_call_seconds,
    })
}

/// Run `relkin plan`.
pub fn run(a: &PlanArgs) -> CliResult {
    if a.horizon == 0 {
        return Err(CliError::input("--horizon must be at least 1"));
    }
    let l = load(a)?;
    let sem = semantics(a);
    let mut domain =
        Domain::new(&l.vocab, &l.rules, l.goal.as_ref(), sem).map_err(CliError::input)?;
    if let Some(actions) = &l.actions {
        domain = domain.with_actions(actions.clone());
    }
    let mut p = planner(a)?;
    let request = Request::new(&l.start, a.horizon, a.seed);
    let report = p.plan(&domain, &request).map_err(CliError::input)?;
    let mut out = report_json(&l.vocab, &report, a.horizon, a.seed);
    if !a.json {
        print_report(&l.vocab, &report, a.horizon);
    }
    if let Some(runs) = a.simulate {
        let max_steps = a.max_steps.unwrap_or(a.horizon);
        if max_steps == 0 {
            return Err(CliError::input("--max-steps must be at least 1"));
        }
        let world_rules = l.world.as_ref().unwrap_or(&l.rules);
        let world_sem = Semantics {
            noise: NoiseModel::NoChange { kappa: 1.0 },
            ..sem
        };
        let world = Domain::new(&l.vocab, world_rules, l.goal.as_ref(), world_sem)
            .map_err(CliError::input)?;
        let cfg = OnlineConfig {
            runs,
            max_steps,
            horizon: a.horizon,
            seed: a.seed,
        };
        let bar = Bar::new(runs);
        let o = simulate_with(p.as_mut(), &domain, &world, &l.start, &cfg, |d, _| {
            if let Some(b) = &bar.0 {
                b.set_position(d as u64);
            }
        })
        .map_err(CliError::input)?;
        if let Some(b) = &bar.0 {
            b.finish_and_clear();
        }
        let s = simulate_json(&o, max_steps);
        if a.json {
            let m = out.as_object_mut().expect("object");
            m.insert("first_call_seconds".into(), m["seconds"].clone());
            for (k, v) in s.as_object().expect("object") {
                m.insert(k.clone(), v.clone());
            }
        } else {
            let rate = o.success_rate().map_or("n/a".to_string(), |r| {
                let se = (r * (1.0 - r) / o.runs.max(1) as f64).sqrt();
                format!("{r:.4} ± {se:.4}")
            });
            println!(
                "simulate: {} runs of at most {max_steps} steps{}: success rate {rate}, mean steps {:.3}, mean discounted reward {:.4}; {:.4} s per planning call (max {:.4} s, {} calls)",
                o.runs,
                if l.world.is_some() {
                    " in the true rules"
                } else {
                    ""
                },
                o.steps.mean(),
                o.reward.mean(),
                o.call_seconds.mean(),
                o.max_call_seconds,
                o.call_seconds.count()
            );
        }
    }
    if a.json {
        println!("{out}");
    }
    Ok(())
}
