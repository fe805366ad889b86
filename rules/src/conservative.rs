//! Conservative rules, no search: per action symbol one rule whose context
//! is every primitive literal over the action's arguments that held in all
//! of the action's pre-states — the preconditions of SAM learning (Juba, Le
//! & Stern, KR 2021) — and whose outcomes are learned from the experiences
//! it covers exactly as the search learns the outcomes of any context
//! (algorithm.md §4).
//!
//! On data of successful actions only (planning traces) such a context is
//! sound: every precondition of the true action holds in every pre-state,
//! so it is among the literals kept. It is also as specific as the data
//! allows, where the search's simplicity bias drops every literal that no
//! failed action contradicts. The context has no deictic references, so
//! the rule covers every experience of its action exactly once and the
//! default rule explains none.
//!
//! ```
//! use relkin_engine::io::{Syntax, read_experiences, read_symbols};
//! use relkin_rules::{LearnConfig, learn_conservative};
//!
//! let symbols = "turn 1 action binary\nkey 1 primitive binary\nopen 1 primitive binary\n\
//!                red 1 primitive binary\n";
//! let mut vocab = read_symbols(symbols, Syntax::LibPrada, None)?;
//! let mut text = String::new();
//! for (k, other) in [("a", "b"), ("b", "c"), ("c", "a")] {
//!     text += &format!("key({k}) red({k}) red({other})\nturn({k})\nkey({k}) open({k}) red({k}) red({other})\n1\n");
//! }
//! let data = read_experiences(&text, Syntax::LibPrada, &mut vocab, None, None)?.experiences;
//! let r = learn_conservative(&vocab, &data, &LearnConfig::default())?;
//! assert_eq!(r.rules.rules.len(), 1);
//! // key(X) and red(X) held before every turn(X); red of another object did
//! // not count (it is not an argument).
//! assert_eq!(r.rules.rules[0].context.len(), 2);
//! assert_eq!(r.rules.rules[0].outcomes.len(), 1);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::data::{ActionData, by_action};
use crate::eval::Evaluator;
use crate::learner::{
    ActionReport, LearnConfig, LearnError, LearnReport, check_params, warm_start,
};
use crate::rule::{Rule, RuleSet};
use crate::score::ScoreParts;
use crate::search::StopReason;
use crate::state::SearchState;
use relkin_engine::{
    Atom, ExperienceSet, Literal, ObjectId, SymbolId, SymbolKind, Term, VarId, Vocabulary,
};
use std::collections::BTreeSet;
use std::time::Instant;

/// A lifted atom: a symbol over action variables.
type Lifted = (SymbolId, Vec<u32>);

/// Every way to write the arguments `objects` with the action variables
/// bound to `args` (several when an object fills several action arguments);
/// none if some object is not an argument.
fn liftings(objects: &[ObjectId], args: &[ObjectId]) -> Vec<Vec<u32>> {
    let mut out: Vec<Vec<u32>> = vec![Vec::new()];
    for o in objects {
        let vars: Vec<u32> = (0..args.len() as u32)
            .filter(|&i| args[i as usize] == *o)
            .collect();
        if vars.is_empty() {
            return Vec::new();
        }
        out = out
            .into_iter()
            .flat_map(|prefix| {
                vars.iter().map(move |&v| {
                    let mut p = prefix.clone();
                    p.push(v);
                    p
                })
            })
            .collect();
    }
    out
}

/// The conservative context of action symbol `action` on the experiences
/// `indices` of `data` (those of positive weight count): every positive
/// literal of a primitive predicate over the action variables whose
/// grounding held in every pre-state. Sorted; `None` without experiences.
pub fn conservative_context(
    vocab: &Vocabulary,
    data: &ExperienceSet,
    indices: &[usize],
) -> Option<Vec<Literal>> {
    let mut live = indices
        .iter()
        .copied()
        .filter(|&i| data.get(i).weight > 0.0);
    let first = live.next()?;
    let args = &data.get(first).action.args;
    let is_pred = |s: SymbolId| {
        s.index() < vocab.num_symbols() && {
            let sym = vocab.symbol(s);
            sym.kind == SymbolKind::Primitive && sym.range.is_binary()
        }
    };
    let mut kept: BTreeSet<Lifted> = BTreeSet::new();
    for f in data.pre(first).facts().filter(|f| is_pred(f.atom.symbol)) {
        for vars in liftings(&f.atom.args, args) {
            kept.insert((f.atom.symbol, vars));
        }
    }
    for i in live {
        let state = data.pre(i);
        let args = &data.get(i).action.args;
        kept.retain(|(s, vars)| {
            let ground: Vec<ObjectId> = vars.iter().map(|&v| args[v as usize]).collect();
            state.contains(*s, &ground)
        });
    }
    Some(
        kept.into_iter()
            .map(|(s, vars)| {
                Literal::pos(Atom::new(s, vars.into_iter().map(|v| Term::var(VarId(v)))))
            })
            .collect(),
    )
}

/// One rule per action symbol of `data` with its [`conservative_context`]
/// and no outcomes yet (noise 1), in the order of the action symbols.
pub fn conservative_rules(vocab: &Vocabulary, data: &ExperienceSet) -> Vec<Rule> {
    by_action(data)
        .into_iter()
        .filter_map(|(a, idx)| {
            let context = conservative_context(vocab, data, &idx)?;
            let arity = vocab.symbol(a).arity as usize;
            let mut r = Rule::empty(Rule::action_pattern(a, arity));
            r.context = context;
            Some(r)
        })
        .collect()
}

/// Learn the conservative rules of `data`: for every action symbol its
/// [`conservative_context`], with outcomes, their probabilities and the
/// default rule fitted under `cfg`'s score as the search fits them (only
/// `cfg.score`, `cfg.compress` and `cfg.function_gate` matter; there is no
/// search, so the stop reason is `LocalOptimum` and no rounds are run).
pub fn learn_conservative(
    vocab: &Vocabulary,
    data: &ExperienceSet,
    cfg: &LearnConfig,
) -> Result<LearnReport, LearnError> {
    check_params(cfg)?;
    let t0 = Instant::now();
    let mut rules = RuleSet::default();
    let mut parts = ScoreParts::default();
    let mut per_action = Vec::new();
    for (a, idx) in by_action(data) {
        let p = ActionData::new(vocab, data, a, &idx, cfg.compress, usize::MAX)?;
        let ev = Evaluator::new(&p, &cfg.score, cfg.function_gate);
        let init: Vec<Rule> = conservative_context(vocab, data, &idx)
            .map(|context| {
                let mut r = Rule::empty(Rule::action_pattern(a, vocab.symbol(a).arity as usize));
                r.context = context;
                vec![r]
            })
            .unwrap_or_default();
        let (evaluated, _) = warm_start(&ev, &init);
        let state = SearchState::new(&p, &ev.params, ev.scorer.as_ref(), evaluated);
        rules
            .rules
            .extend(state.rules.iter().map(|r| r.rule.clone()));
        rules.action_defaults.insert(a, state.default.clone());
        parts += state.total;
        per_action.push(ActionReport {
            action: a,
            name: vocab.symbol(a).name.clone(),
            experiences: p.exps.iter().map(|x| x.members.len()).sum(),
            distinct: p.len(),
            rules: state.rules.len(),
            parts: state.total,
            stop_reason: StopReason::LocalOptimum,
            rounds: 0,
            restart: 0,
            total_rounds: 0,
        });
    }
    Ok(LearnReport {
        rules,
        parts,
        stop_reason: StopReason::LocalOptimum,
        rounds: 0,
        seconds: t0.elapsed().as_secs_f64(),
        per_action,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn liftings_enumerate_repeated_arguments() {
        let (a, b, c) = (ObjectId(0), ObjectId(1), ObjectId(2));
        assert_eq!(liftings(&[a, b], &[a, b]), vec![vec![0, 1]]);
        // `a` fills both arguments: p(a, a) can be written four ways.
        assert_eq!(
            liftings(&[a, a], &[a, a]),
            vec![vec![0, 0], vec![0, 1], vec![1, 0], vec![1, 1]]
        );
        assert!(liftings(&[c], &[a, b]).is_empty());
        assert_eq!(liftings(&[], &[a]), vec![Vec::<u32>::new()]);
    }
}
