//! `relkin learn`, `relkin score`, `relkin cover`, `relkin predict` and
//! `relkin export`: the rule learner and the use of a learned model.

use super::check::FormatArg;
use super::{CliError, CliResult};
use indicatif::{ProgressBar, ProgressStyle};
use relkin::engine::io::{self, Syntax, write_atomic};
use relkin::engine::{ExperienceSet, GroundAtom, State, Vocabulary};
use relkin::rules::io as rules_io;
use relkin::rules::{
    Effects, ExportOptions, LearnConfig, Method, Numbers, Progress, ProgressEvent, RoundLog,
    RuleSet, ScoreParams, ScoreParts, cover, learn, options, score_rules,
};
use serde_json::json;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

/// Which score function.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ScoreArg {
    /// Pasula's score (ICRA Eq. 3).
    Pasula,
    /// The task-sensitive score (ICRA Eq. 4).
    #[default]
    Ts,
}

/// How `relkin learn` finds rules: relkin-rules' [`Method`], its names and
/// summaries as the flag's possible values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct MethodArg(pub Method);

impl clap::ValueEnum for MethodArg {
    fn value_variants<'a>() -> &'a [Self] {
        const ALL: [MethodArg; 3] = [
            MethodArg(Method::ALL[0]),
            MethodArg(Method::ALL[1]),
            MethodArg(Method::ALL[2]),
        ];
        &ALL
    }

    fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
        Some(clap::builder::PossibleValue::new(self.0.name()).help(self.0.summary()))
    }
}

/// Score options shared by `learn` and `score` (help texts:
/// [`relkin::rules::options`], shared with the Python package).
#[derive(clap::Args, Debug, Clone)]
pub struct ScoreOpts {
    /// Score function.
    #[arg(long, value_enum, default_value_t = ScoreArg::Ts, help = options::SCORE.help)]
    pub score: ScoreArg,
    /// Penalty weight α.
    #[arg(long, default_value_t = 1e-5, help = options::ALPHA.help)]
    pub alpha: f64,
    /// Noise state probability p_min.
    #[arg(long, default_value_t = 1e-7, help = options::P_MIN.help)]
    pub pmin: f64,
    /// p_min of the default rule.
    #[arg(long, help = options::P_MIN_NID.help)]
    pub pmin_nid: Option<f64>,
    /// β of the task-sensitive score.
    #[arg(long, value_delimiter = ',', default_value = "30", help = options::BETA.help)]
    pub beta: Vec<f64>,
}

impl ScoreOpts {
    fn params(&self) -> Result<ScoreParams, CliError> {
        let name = match self.score {
            ScoreArg::Pasula => "pasula",
            ScoreArg::Ts => "ts",
        };
        options::score_params(name, self.alpha, self.pmin, self.pmin_nid, &self.beta)
            .map_err(CliError::input)
    }
}

/// Input files shared by the commands.
#[derive(clap::Args, Debug, Clone)]
pub struct Inputs {
    /// Symbols file, libPRADA or native (default: the first input file's
    /// own `symbols:` section, else `symbols.dat` or `symbols.rk` beside it).
    #[arg(long)]
    pub symbols: Option<PathBuf>,
    /// Syntax of the input files (detected by default).
    #[arg(long, value_enum)]
    pub format: Option<FormatArg>,
}

impl Inputs {
    /// The vocabulary of a command that reads `files`, in that order
    /// (see [`super::symbols::vocabulary`]).
    pub fn vocabulary(&self, files: &[&Path]) -> Result<Vocabulary, CliError> {
        super::symbols::vocabulary(
            self.symbols.as_deref(),
            self.format.map(Syntax::from),
            files,
        )
    }
}

fn data(i: &Inputs, path: &Path, v: &mut Vocabulary) -> Result<ExperienceSet, CliError> {
    Ok(
        io::load_experiences(path, i.format.map(Syntax::from), v, None)
            .map_err(CliError::input)?
            .experiences,
    )
}

fn rules(i: &Inputs, path: &Path, v: &mut Vocabulary) -> Result<RuleSet, CliError> {
    rules_io::load_rules(path, i.format.map(Syntax::from), v).map_err(CliError::input)
}

fn syntax_for_output(path: &Path, to: Option<FormatArg>) -> Syntax {
    to.map_or_else(|| Syntax::for_output(path), Syntax::from)
}

/// Arguments of `relkin learn`.
#[derive(clap::Args, Debug)]
pub struct LearnArgs {
    /// Inputs.
    #[command(flatten)]
    pub inputs: Inputs,
    /// Experiences (SAS_SAS, SASAS or native).
    #[arg(long)]
    pub data: PathBuf,
    /// Score options.
    #[command(flatten)]
    pub score: ScoreOpts,
    /// How rules are found.
    #[arg(long, value_enum, default_value_t = MethodArg(Method::Search), help = options::METHOD.help)]
    pub method: MethodArg,
    /// Seed of every random choice.
    #[arg(long, default_value_t = 1, help = options::SEED.help)]
    pub seed: u64,
    /// Search runs per action, the best kept per action.
    #[arg(long, default_value_t = 8, help = options::RESTARTS.help)]
    pub restarts: usize,
    /// Perturbations of a local optimum per search run.
    #[arg(long, default_value_t = 0, help = options::KICKS.help)]
    pub kicks: usize,
    /// Wall-time limit in seconds.
    #[arg(long, help = options::TIME_LIMIT.help)]
    pub time_limit: Option<f64>,
    /// Round limit per action and restart.
    #[arg(long, help = options::MAX_ROUNDS.help)]
    pub max_rounds: Option<usize>,
    /// Worker threads.
    #[arg(long, help = options::THREADS.help)]
    pub threads: Option<usize>,
    /// Per-round log file.
    #[arg(long, help = options::LOG.help)]
    pub log: Option<PathBuf>,
    /// Output rules file.
    #[arg(short = 'o', long)]
    pub output: PathBuf,
    /// Output syntax (default: by extension, `.rk` native, else libPRADA).
    #[arg(long, value_enum)]
    pub to: Option<FormatArg>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Print the score of `rules` rules: as one JSON object (the score parts,
/// `rules` and the `extra` fields) or as one text line (the score parts, the
/// rule count and `tail`).
fn print_score(
    json: bool,
    p: &ScoreParts,
    rules: usize,
    extra: Vec<(&str, serde_json::Value)>,
    tail: &str,
) {
    if json {
        let mut m = serde_json::Map::new();
        m.insert("score".into(), json!(p.score));
        m.insert("log_likelihood".into(), json!(p.log_likelihood));
        m.insert("penalty".into(), json!(p.penalty));
        m.insert("variance".into(), json!(p.variance));
        m.insert("rules".into(), json!(rules));
        for (k, v) in extra {
            m.insert(k.into(), v);
        }
        println!("{}", serde_json::Value::Object(m));
    } else {
        println!(
            "score {:.6} (log-likelihood {:.6}, penalty {:.6}, variance {:.6}); {rules} rules{tail}",
            p.score, p.log_likelihood, p.penalty, p.variance
        );
    }
}

/// A terminal progress bar over the learner's search runs, and the
/// [`Progress`] callback that drives it.
fn progress_bar() -> (ProgressBar, Progress) {
    let pb = ProgressBar::new(0);
    pb.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} runs {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let bar = pb.clone();
    let p = Progress::new(move |e| match *e {
        ProgressEvent::Started { runs } => bar.set_length(runs as u64),
        ProgressEvent::Round {
            action,
            round,
            score,
            ..
        } => bar.set_message(format!("{action}: round {round}, score {score:.5}")),
        ProgressEvent::RunFinished { .. } => bar.inc(1),
        _ => {}
    });
    (pb, p)
}

/// Run `relkin learn`.
pub fn run_learn(a: &LearnArgs) -> CliResult {
    let mut v = a.inputs.vocabulary(&[&a.data])?;
    let d = data(&a.inputs, &a.data, &mut v)?;
    let time_limit = options::time_limit(a.time_limit).map_err(CliError::input)?;
    let mut cfg = LearnConfig::with_score(a.score.params()?)
        .with_seed(a.seed)
        .with_restarts(a.restarts.max(1))
        .with_kicks(a.kicks)
        .with_time_limit(time_limit)
        .with_max_rounds(a.max_rounds)
        .with_threads(a.threads)
        .with_log(a.log.as_ref().map(RoundLog::file));
    let bar = (!a.json && std::io::stderr().is_terminal()).then(progress_bar);
    if let Some((_, p)) = &bar {
        cfg = cfg.with_progress(p.clone());
    }
    cfg.method = a.method.0;
    let report = learn(&v, &d, &cfg);
    if let Some((pb, _)) = &bar {
        pb.finish_and_clear();
    }
    let report = report.map_err(CliError::other)?;
    let syntax = syntax_for_output(&a.output, a.to);
    let text = rules_io::write_rules(&v, &report.rules, syntax).map_err(CliError::other)?;
    write_atomic(&a.output, text)
        .map_err(|e| CliError::other(format!("writing {}: {e}", a.output.display())))?;
    print_score(
        a.json,
        &report.parts,
        report.rules.rules.len(),
        vec![
            ("stop_reason", json!(format!("{:?}", report.stop_reason))),
            ("rounds", json!(report.rounds)),
            ("seconds", json!(report.seconds)),
        ],
        &format!(
            "; stop: {:?}; {} rounds; {:.3} s; wrote {}",
            report.stop_reason,
            report.rounds,
            report.seconds,
            a.output.display()
        ),
    );
    Ok(())
}

/// Arguments of `relkin score`.
#[derive(clap::Args, Debug)]
pub struct ScoreArgs {
    /// Inputs.
    #[command(flatten)]
    pub inputs: Inputs,
    /// Rules file (libPRADA or native).
    #[arg(long)]
    pub rules: PathBuf,
    /// Experiences.
    #[arg(long)]
    pub data: PathBuf,
    /// Score options.
    #[command(flatten)]
    pub score: ScoreOpts,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// Run `relkin score`.
pub fn run_score(a: &ScoreArgs) -> CliResult {
    let mut v = a.inputs.vocabulary(&[&a.rules, &a.data])?;
    let r = rules(&a.inputs, &a.rules, &mut v)?;
    let d = data(&a.inputs, &a.data, &mut v)?;
    let p = score_rules(&v, &d, &r, &a.score.params()?);
    print_score(
        a.json,
        &p,
        r.rules.len(),
        vec![],
        &format!(", {} experiences", d.len()),
    );
    Ok(())
}

/// Arguments of `relkin cover`.
#[derive(clap::Args, Debug)]
pub struct CoverArgs {
    /// Inputs.
    #[command(flatten)]
    pub inputs: Inputs,
    /// Rules file.
    #[arg(long)]
    pub rules: PathBuf,
    /// Experiences.
    #[arg(long)]
    pub data: PathBuf,
    /// One JSON object per experience per line.
    #[arg(long)]
    pub json: bool,
}

/// `rule #N`, and for the default rule `rule #0 (default)`.
fn rule_name(r: &RuleSet, rule: Option<usize>) -> String {
    match rule {
        Some(_) => format!("rule #{}", r.number(rule)),
        None => format!("rule #{} (default)", r.number(None)),
    }
}

fn action_text(v: &Vocabulary, a: &GroundAtom) -> String {
    let args: Vec<&str> = a.args.iter().map(|&o| v.object_name(o)).collect();
    format!("{}({})", v.symbol(a.symbol).name, args.join(" "))
}

/// Run `relkin cover`.
pub fn run_cover(a: &CoverArgs) -> CliResult {
    let mut v = a.inputs.vocabulary(&[&a.rules, &a.data])?;
    let r = rules(&a.inputs, &a.rules, &mut v)?;
    let d = data(&a.inputs, &a.data, &mut v)?;
    let mut out = String::new();
    for (i, e) in d.iter().enumerate() {
        let c = cover(&v, &r, d.pre(i), &e.action);
        let act = action_text(&v, &e.action);
        if a.json {
            let covering: Vec<serde_json::Value> = c
                .covering
                .iter()
                .map(|&(ri, n)| json!([r.number(Some(ri)), n]))
                .collect();
            out.push_str(
                &json!({
                    "experience": i,
                    "action": act,
                    "covering": covering,
                    "explained_by": r.number(c.explained_by),
                    "default": c.explained_by.is_none(),
                })
                .to_string(),
            );
        } else {
            let covering: Vec<String> = c
                .covering
                .iter()
                .map(|&(ri, n)| format!("rule #{} ({n})", r.number(Some(ri))))
                .collect();
            out.push_str(&format!(
                "{i}: {act}: covered by [{}]; explained by {}",
                covering.join(", "),
                rule_name(&r, c.explained_by)
            ));
        }
        out.push('\n');
    }
    print!("{out}");
    Ok(())
}

/// Arguments of `relkin predict`.
#[derive(clap::Args, Debug)]
pub struct PredictArgs {
    /// Inputs.
    #[command(flatten)]
    pub inputs: Inputs,
    /// Rules file.
    #[arg(long)]
    pub rules: PathBuf,
    /// State file.
    #[arg(long)]
    pub state: PathBuf,
    /// Ground action, e.g. `push_right(31)`.
    #[arg(long)]
    pub action: String,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

fn parse_action(v: &Vocabulary, text: &str) -> Result<GroundAtom, CliError> {
    let t = text.trim();
    let (name, rest) = t
        .split_once('(')
        .ok_or_else(|| CliError::input(format!("action `{t}`: expected name(args)")))?;
    let inner = rest
        .strip_suffix(')')
        .ok_or_else(|| CliError::input(format!("action `{t}`: missing `)`")))?;
    let sym = v.lookup(name.trim()).ok_or_else(|| {
        CliError::input(format!("action `{t}`: unknown symbol `{}`", name.trim()))
    })?;
    let args: Vec<_> = inner
        .split(|c: char| c == ',' || c.is_whitespace())
        .filter(|s| !s.is_empty())
        .map(|o| {
            v.lookup_object(o)
                .ok_or_else(|| CliError::input(format!("action `{t}`: unknown object `{o}`")))
        })
        .collect::<Result<_, _>>()?;
    if args.len() != v.symbol(sym).arity as usize {
        return Err(CliError::input(format!(
            "action `{t}`: `{}` takes {} arguments",
            v.symbol(sym).name,
            v.symbol(sym).arity
        )));
    }
    Ok(GroundAtom::new(sym, args))
}

/// Run `relkin predict`.
pub fn run_predict(a: &PredictArgs) -> CliResult {
    let mut v = a.inputs.vocabulary(&[&a.rules, &a.state])?;
    let r = rules(&a.inputs, &a.rules, &mut v)?;
    let facts = io::load_state(&a.state, a.inputs.format.map(Syntax::from), &mut v)
        .map_err(CliError::input)?;
    let deriver = relkin::engine::Deriver::new(&v).map_err(CliError::input)?;
    let all = deriver.derive(&v, facts).map_err(CliError::input)?;
    let state = State::new(all).map_err(CliError::input)?;
    let act = parse_action(&v, &a.action)?;
    let p = relkin::rules::model::predict(&v, &r, state.view(), &act);
    let value = match p.rule {
        Some(i) => relkin::rules::model::rule_value(&r.rules[i]),
        None => {
            let d = r.default_for(act.symbol);
            d.no_change * d.rewards.0.unwrap_or(0.0) + d.noise * d.rewards.1.unwrap_or(0.0)
        }
    };
    // libPRADA's objects are numbers; other names (PDDL's) print natively.
    let write_facts = |f: &[relkin::engine::Fact]| {
        io::write_state(&v, f, Syntax::LibPrada)
            .map(|s| s.trim().to_string())
            .or_else(|_| {
                let mut out = String::new();
                io::native::write_facts(&v, f.iter().cloned(), &mut out);
                Ok::<_, io::WriteError>(out)
            })
    };
    if a.json {
        let outs: Vec<serde_json::Value> = p
            .outcomes
            .iter()
            .map(|(q, f)| {
                Ok::<_, CliError>(
                    json!({"probability": q, "state": write_facts(f).map_err(CliError::other)?}),
                )
            })
            .collect::<Result<_, _>>()?;
        println!(
            "{}",
            json!({
                "action": a.action,
                "rule": r.number(p.rule),
                "default": p.rule.is_none(),
                "value": value,
                "outcomes": outs,
                "noise": p.noise,
            })
        );
    } else {
        println!(
            "{}: explained by {}; value {value:.4}; noise {:.4}",
            a.action,
            rule_name(&r, p.rule),
            p.noise
        );
        for (q, f) in &p.outcomes {
            println!("  {q:.4}  {}", write_facts(f).map_err(CliError::other)?);
        }
    }
    Ok(())
}

/// Arguments of `relkin export`.
#[derive(clap::Args, Debug)]
pub struct ExportArgs {
    /// Inputs.
    #[command(flatten)]
    pub inputs: Inputs,
    /// Rules file to export as a PPDDL domain.
    #[arg(long)]
    pub ppddl: PathBuf,
    /// Output file.
    #[arg(short = 'o', long)]
    pub output: PathBuf,
    /// Write the all-outcomes FOND determinisation (`oneof` effects, no
    /// probabilities) instead of PPDDL.
    #[arg(long)]
    pub fond: bool,
    /// Write function literals as numeric fluents (default: as value
    /// relations with numbers as constants, which every PDDL reader accepts).
    #[arg(long)]
    pub numeric_fluents: bool,
}

/// Run `relkin export`.
pub fn run_export(a: &ExportArgs) -> CliResult {
    let mut v = a.inputs.vocabulary(&[&a.ppddl])?;
    let r = rules(&a.inputs, &a.ppddl, &mut v)?;
    let opts = ExportOptions::default()
        .with_effects(if a.fond {
            Effects::OneOf
        } else {
            Effects::Probabilistic
        })
        .with_numbers(if a.numeric_fluents {
            Numbers::Fluents
        } else {
            Numbers::Relations
        });
    let text = relkin::rules::to_domain(&v, &r, opts);
    write_atomic(&a.output, text)
        .map_err(|e| CliError::other(format!("writing {}: {e}", a.output.display())))?;
    println!("wrote {} ({} rules)", a.output.display(), r.rules.len());
    Ok(())
}
