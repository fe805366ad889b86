//! The learner's and the score's options as a user sees them: one
//! description per option, shared by the command line (`relkin learn
//! --help`, `relkin score --help`) and the Python package
//! (`help(relkin.learn)`, `help(relkin.score)`), so that the two never say
//! different things.
//!
//! ```
//! use relkin_rules::options;
//!
//! let seed = options::LEARN.iter().find(|o| o.name == "seed").unwrap();
//! assert_eq!(seed.flag, "--seed");
//! assert_eq!(seed.default, Some("1"));
//! ```

use crate::score::{ScoreKind, ScoreParams};
use std::time::Duration;

/// One option: its Python keyword, its command-line flag, its default as
/// both show it, and its description.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OptionDoc {
    /// The Python keyword argument (`p_min`).
    pub name: &'static str,
    /// The command-line flag (`--pmin`).
    pub flag: &'static str,
    /// The default (`None`: unset).
    pub default: Option<&'static str>,
    /// What it does (one paragraph).
    pub help: &'static str,
}

/// What `relkin learn` does.
pub const LEARN_SUMMARY: &str = "Learn NID rules from experiences: one rule set per action symbol, \
found by hill climbing over rule sets with the operators of Pasula et al. (2007), scored by \
Pasula's score or the task-sensitive score of Höfer, Lang & Brock (2014).";

/// What `relkin score` does.
pub const SCORE_SUMMARY: &str = "Score a rule set on experiences (Pasula's or the \
task-sensitive score), with its parts: log-likelihood, penalty and variance.";

/// `--score`.
pub const SCORE: OptionDoc = OptionDoc {
    name: "score",
    flag: "--score",
    default: Some("ts"),
    help: "Score function: `pasula` (Pasula's score, ICRA Eq. 3) or `ts` (the task-sensitive \
score, ICRA Eq. 4).",
};

/// `--alpha`.
pub const ALPHA: OptionDoc = OptionDoc {
    name: "alpha",
    flag: "--alpha",
    default: Some("1e-5"),
    help: "Penalty weight α.",
};

/// `--pmin`.
pub const P_MIN: OptionDoc = OptionDoc {
    name: "p_min",
    flag: "--pmin",
    default: Some("1e-7"),
    help: "Noise state probability p_min (also used for the default rule unless --pmin-nid / \
p_min_nid is given).",
};

/// `--pmin-nid`.
pub const P_MIN_NID: OptionDoc = OptionDoc {
    name: "p_min_nid",
    flag: "--pmin-nid",
    default: None,
    help: "p_min of the default rule.",
};

/// `--beta`.
pub const BETA: OptionDoc = OptionDoc {
    name: "beta",
    flag: "--beta",
    default: Some("30"),
    help: "β of the task-sensitive score (one per reward function; comma separated on the \
command line, a list in Python).",
};

/// `--method`.
pub const METHOD: OptionDoc = OptionDoc {
    name: "method",
    flag: "--method",
    default: Some("search"),
    help: "How rules are found: `search`, hill climbing over rule sets (contexts with deictic \
references, several rules per action); `conservative`, one rule per action whose context is \
every primitive literal over the action's arguments that held in all of its pre-states \
(SAM's preconditions: sound on successful actions, no simplicity bias), its outcomes learned \
as in the search; `safe`, the conservative rules with also the negation of every atom over \
the action's arguments that held in none of its pre-states (SAM's negative preconditions: the \
action applies only where every fact about its arguments is as in some experience, at the \
price of preconditions the true action does not need).",
};

/// `--seed`.
pub const SEED: OptionDoc = OptionDoc {
    name: "seed",
    flag: "--seed",
    default: Some("1"),
    help: "Seed of every random choice: search run r of an action uses the random stream of the \
single run with seed SEED + r.",
};

/// `--restarts`.
pub const RESTARTS: OptionDoc = OptionDoc {
    name: "restarts",
    flag: "--restarts",
    default: Some("8"),
    help: "Search runs per action, the best kept per action. The default 8 runs the searches of \
the single runs with seeds SEED … SEED+7, so the result never scores below the best of them; \
it costs about 5× (TS) to 8× (Pasula) CPU of one run, shared by the threads (measured on chain \
data, 800 experiences: TS ≈ 0.3 s, Pasula ≈ 1.1 s of CPU). The single run of earlier versions \
is `--restarts 1 --seed 0`.",
};

/// `--kicks`.
pub const KICKS: OptionDoc = OptionDoc {
    name: "kicks",
    flag: "--kicks",
    default: Some("0"),
    help: "Perturbations of a local optimum per search run (a random rule dropped, the search \
resumed, the better kept) before the run ends; 0 (the default) ends at the first local \
optimum.",
};

/// `--time-limit`.
pub const TIME_LIMIT: OptionDoc = OptionDoc {
    name: "time_limit",
    flag: "--time-limit",
    default: None,
    help: "Wall-time limit in seconds.",
};

/// `--max-rounds`.
pub const MAX_ROUNDS: OptionDoc = OptionDoc {
    name: "max_rounds",
    flag: "--max-rounds",
    default: None,
    help: "Round limit per action and restart.",
};

/// `--threads`.
pub const THREADS: OptionDoc = OptionDoc {
    name: "threads",
    flag: "--threads",
    default: None,
    help: "Worker threads (results do not depend on it).",
};

/// `--log`.
pub const LOG: OptionDoc = OptionDoc {
    name: "log",
    flag: "--log",
    default: None,
    help: "Write one row per search round to this file (CSV; `.jsonl` for JSON lines).",
};

/// The options of the score (`relkin score`, `relkin.score`).
pub const SCORE_OPTIONS: &[OptionDoc] = &[SCORE, ALPHA, P_MIN, P_MIN_NID, BETA];

/// The options of the learner (`relkin learn`, `relkin.learn`), in the
/// order both show them.
pub const LEARN: &[OptionDoc] = &[
    SCORE, ALPHA, P_MIN, P_MIN_NID, BETA, METHOD, SEED, RESTARTS, KICKS, TIME_LIMIT, MAX_ROUNDS,
    THREADS, LOG,
];

/// The score of the options [`SCORE`] (`"pasula"` or `"ts"`), [`ALPHA`],
/// [`P_MIN`], [`P_MIN_NID`] and [`BETA`] (one β per reward function), or
/// what is wrong with them.
///
/// ```
/// use relkin_rules::options::score_params;
/// let p = score_params("ts", 1e-5, 1e-7, None, &[30.0]).unwrap();
/// assert_eq!(p.p_min_nid, 1e-7);
/// assert_eq!(
///     score_params("ts", -1.0, 1e-7, None, &[30.0]).unwrap_err(),
///     "alpha (--alpha) must be a non-negative number, got -1"
/// );
/// ```
pub fn score_params(
    score: &str,
    alpha: f64,
    p_min: f64,
    p_min_nid: Option<f64>,
    betas: &[f64],
) -> Result<ScoreParams, String> {
    let mut p = match score {
        "pasula" => ScoreParams::pasula(alpha, p_min),
        "ts" => {
            let first = *betas
                .first()
                .ok_or_else(|| format!("{} ({}) needs a value", BETA.name, BETA.flag))?;
            let mut p = ScoreParams::task_sensitive(alpha, p_min, first);
            if let ScoreKind::TaskSensitive(ts) = &mut p.kind {
                ts.betas = betas.to_vec();
            }
            p
        }
        other => {
            return Err(format!(
                "{} ({}) must be `pasula` or `ts`, got `{other}`",
                SCORE.name, SCORE.flag
            ));
        }
    };
    if let Some(n) = p_min_nid {
        p.p_min_nid = n;
    }
    for (o, v) in [(ALPHA, alpha), (P_MIN, p_min), (P_MIN_NID, p.p_min_nid)] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(format!(
                "{} ({}) must be a non-negative number, got {v}",
                o.name, o.flag
            ));
        }
    }
    Ok(p)
}

/// The [`TIME_LIMIT`] option in seconds as a duration, or what is wrong
/// with it.
pub fn time_limit(seconds: Option<f64>) -> Result<Option<Duration>, String> {
    match seconds {
        None => Ok(None),
        Some(s) if s.is_finite() && s >= 0.0 => Ok(Some(Duration::from_secs_f64(s))),
        Some(s) => Err(format!(
            "{} ({}) must be a non-negative number of seconds, got {s}",
            TIME_LIMIT.name, TIME_LIMIT.flag
        )),
    }
}

/// A docstring in numpydoc style: `summary`, then a `Parameters` section
/// with `positional` (name, description) entries followed by every option
/// of `options` (name, default and help, indented), then `returns`.
pub fn docstring(
    summary: &str,
    positional: &[(&str, &str)],
    options: &[OptionDoc],
    returns: &str,
) -> String {
    let mut s = format!("{summary}\n\nParameters\n----------\n");
    for (name, help) in positional {
        s.push_str(&format!("{name}\n    {help}\n"));
    }
    for o in options {
        let default = o.default.unwrap_or("None");
        s.push_str(&format!(
            "{} (default {default}; command line {})\n    {}\n",
            o.name, o.flag, o.help
        ));
    }
    s.push_str(&format!("\nReturns\n-------\n{returns}\n"));
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_flags_are_unique_and_the_flags_are_the_names() {
        for (i, a) in LEARN.iter().enumerate() {
            for b in &LEARN[i + 1..] {
                assert_ne!(a.name, b.name);
                assert_ne!(a.flag, b.flag);
            }
            // The flag is the name with `-` for `_`, except p_min's `--pmin`.
            let flag = format!("--{}", a.name.replace('_', "-")).replace("p-min", "pmin");
            assert_eq!(a.flag, flag);
        }
        assert!(SCORE_OPTIONS.iter().all(|o| LEARN.contains(o)));
    }

    #[test]
    fn the_docstring_lists_every_option_with_its_help() {
        let d = docstring("S.", &[("vocab", "The vocabulary.")], LEARN, "A report.");
        for o in LEARN {
            assert!(d.contains(o.help), "{}", o.name);
            assert!(d.contains(&format!("{} (default", o.name)), "{}", o.name);
        }
        assert!(d.starts_with("S.\n\nParameters"));
        assert!(d.ends_with("A report.\n"));
    }
}
