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
//! failed action contradicts. The context has no deictic references other
//! than the guarded constants ([`LearnConfig::constants`], each bound to
//! its one object), so the rule covers every experience of its action
//! exactly once and the default rule explains none.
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
use crate::rule::{Outcome, Rule, RuleSet};
use crate::score::{ScoreParts, score_rules_by_action};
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
    let vars: Vec<Vec<u32>> = objects
        .iter()
        .map(|o| {
            (0..args.len() as u32)
                .filter(|&i| args[i as usize] == *o)
                .collect()
        })
        .collect();
    if vars.iter().any(Vec::is_empty) {
        return Vec::new();
    }
    let vars: Vec<&[u32]> = vars.iter().map(Vec::as_slice).collect();
    relkin_engine::tuples::product(&vars)
}

/// The conservative context of action symbol `action` on the experiences
/// `indices` of `data` (those of positive weight count): every positive
/// literal of a primitive predicate over the action variables whose
/// grounding held in every pre-state, and with `negative` also the negation
/// of every atom of such a predicate over the action variables (a variable
/// may fill several arguments) whose grounding held in no pre-state — SAM's
/// negative preconditions, which make the rule *safe*: it covers only
/// (state, action) pairs whose every literal over the arguments is as in
/// some experience, so the outcome is never applied where an unseen fact
/// could change it. The positive literals come first, each part sorted;
/// `None` without experiences.
///
/// `constants` are objects the context may name, each with its guard: a
/// unary predicate true of that object alone (relkin-pddl's `is-<c>` of a
/// domain's constants, [`LearnConfig::constants`]). Constant `k` of the
/// list is the deictic variable numbered `arity + k`, so the literals over
/// the action variables and the constants are kept, the guard `g(Y)` among
/// them (it holds in every state), and the outcomes may mention the
/// constants too.
pub fn conservative_context(
    vocab: &Vocabulary,
    data: &ExperienceSet,
    indices: &[usize],
    constants: &[(ObjectId, SymbolId)],
    negative: bool,
) -> Option<Vec<Literal>> {
    let mut live = indices
        .iter()
        .copied()
        .filter(|&i| data.get(i).weight > 0.0);
    let first = live.next()?;
    // The action's arguments, then the constants.
    let terms = |i: usize| -> Vec<ObjectId> {
        let mut t: Vec<ObjectId> = data.get(i).action.args.to_vec();
        t.extend(constants.iter().map(|&(o, _)| o));
        t
    };
    let args = &terms(first);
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
    let ground = |vars: &[u32], args: &[ObjectId]| -> Vec<ObjectId> {
        vars.iter().map(|&v| args[v as usize]).collect()
    };
    // Every atom over the terms that is false in the first pre-state.
    let mut absent: BTreeSet<Lifted> = BTreeSet::new();
    if negative {
        let state = data.pre(first);
        let n = args.len() as u32;
        for (s, sym) in vocab.symbols().filter(|&(s, _)| is_pred(s)) {
            let slots: Vec<Vec<u32>> = vec![(0..n).collect(); sym.arity as usize];
            let slots: Vec<&[u32]> = slots.iter().map(Vec::as_slice).collect();
            for vars in relkin_engine::tuples::product(&slots) {
                if !state.contains(s, &ground(&vars, args)) {
                    absent.insert((s, vars));
                }
            }
        }
    }
    for i in live {
        let state = data.pre(i);
        let args = &terms(i);
        kept.retain(|(s, vars)| state.contains(*s, &ground(vars, args)));
        absent.retain(|(s, vars)| !state.contains(*s, &ground(vars, args)));
    }
    let lift = |(s, vars): Lifted| Atom::new(s, vars.into_iter().map(|v| Term::var(VarId(v))));
    Some(
        kept.into_iter()
            .map(|a| Literal::pos(lift(a)))
            .chain(absent.into_iter().map(|a| Literal::neg(lift(a))))
            .collect(),
    )
}

/// The conservative (SAM) effect of action symbol `action` on the
/// experiences `indices` of `data` (those of positive weight count), over
/// the action variables and `constants` as in [`conservative_context`]:
/// every lifted atom that some experience added and that holds after every
/// experience, and the negation of every lifted atom that some experience
/// deleted and that is false after every experience. Where an object fills
/// two arguments in some experiences (tpp's `load ?g ?t ?m ?l1 ?l2 ?l3 ?l4`
/// with `l1 = l3`), only the writings that fit every experience survive —
/// what one outcome learned per experience cannot see. Of those, the ones
/// the data needs are kept: a writing that alone explains some change, and
/// all writings of a change that none of those explains (the data cannot
/// tell them apart). A writing whose every change a kept one explains is
/// dropped: in elevators' `board ?p ?lift ?f ?n1 ?n2` a floor and a count
/// can be one object, and where `f = n1` the deleted `passenger_at p f`
/// can be written `passenger_at ?p ?n1` too — a delete that fits every
/// post-state, since the passenger is never at the count. `None` unless the
/// effect explains every change of every experience (a deterministic
/// action) and every change is of a binary primitive predicate. Sorted.
pub fn conservative_effect(
    data: &ExperienceSet,
    indices: &[usize],
    constants: &[(ObjectId, SymbolId)],
) -> Option<Vec<Literal>> {
    let live: Vec<usize> = indices
        .iter()
        .copied()
        .filter(|&i| data.get(i).weight > 0.0)
        .collect();
    let terms = |i: usize| -> Vec<ObjectId> {
        let mut t: Vec<ObjectId> = data.get(i).action.args.to_vec();
        t.extend(constants.iter().map(|&(o, _)| o));
        t
    };
    let ground = |(s, vars): &Lifted, args: &[ObjectId]| -> (SymbolId, Vec<ObjectId>) {
        (*s, vars.iter().map(|&v| args[v as usize]).collect())
    };
    // Candidates: every writing of every change; `true`: added.
    let mut cands: BTreeSet<(Lifted, bool)> = BTreeSet::new();
    for &i in &live {
        let e = data.get(i);
        if !e.change.changed.is_empty() {
            return None;
        }
        let args = terms(i);
        for (atoms, added) in [(&e.change.added, true), (&e.change.removed, false)] {
            for g in atoms {
                let liftings = liftings(&g.args, &args);
                if liftings.is_empty() {
                    return None;
                }
                cands.extend(liftings.into_iter().map(|v| ((g.symbol, v), added)));
            }
        }
    }
    if live.is_empty() {
        return None;
    }
    // Keep those that fit every post-state.
    cands.retain(|(l, added)| {
        live.iter().all(|&i| {
            let (s, g) = ground(l, &terms(i));
            data.post(i).contains(s, &g) == *added
        })
    });
    let cands: Vec<(Lifted, bool)> = cands.into_iter().collect();
    // Per change of every experience, the writings that explain it; every
    // change must have one.
    let mut writings: Vec<Vec<usize>> = Vec::new();
    for &i in &live {
        let e = data.get(i);
        let args = terms(i);
        for (atoms, added) in [(&e.change.added, true), (&e.change.removed, false)] {
            for g in atoms {
                let w: Vec<usize> = (0..cands.len())
                    .filter(|&c| {
                        let (l, a) = &cands[c];
                        *a == added && {
                            let (s, x) = ground(l, &args);
                            s == g.symbol && x[..] == g.args[..]
                        }
                    })
                    .collect();
                if w.is_empty() {
                    return None;
                }
                writings.push(w);
            }
        }
    }
    // The writings some change needs alone, then every writing of a change
    // that none of those explains.
    let mut keep = vec![false; cands.len()];
    for w in writings.iter().filter(|w| w.len() == 1) {
        keep[w[0]] = true;
    }
    let forced = keep.clone();
    for w in &writings {
        if !w.iter().any(|&c| forced[c]) {
            for &c in w {
                keep[c] = true;
            }
        }
    }
    Some(
        cands
            .into_iter()
            .zip(keep)
            .filter(|(_, k)| *k)
            .map(|(((s, vars), added), _)| {
                let atom = Atom::new(s, vars.into_iter().map(|v| Term::var(VarId(v))));
                if added {
                    Literal::pos(atom)
                } else {
                    Literal::neg(atom)
                }
            })
            .collect(),
    )
}

/// One rule per action symbol of `data` with its [`conservative_context`]
/// (naming `constants`, with negated literals if `negative`) and no
/// outcomes yet (noise 1), in the order of the action symbols.
pub fn conservative_rules(
    vocab: &Vocabulary,
    data: &ExperienceSet,
    constants: &[(ObjectId, SymbolId)],
    negative: bool,
) -> Vec<Rule> {
    by_action(data)
        .into_iter()
        .filter_map(|(a, idx)| {
            let context = conservative_context(vocab, data, &idx, constants, negative)?;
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
/// `cfg.score`, `cfg.compress`, `cfg.function_gate`, `cfg.constants` and
/// `cfg.method` matter: [`Method::Safe`](crate::Method::Safe) adds the negative preconditions,
/// any other method gives the conservative context; there is no search, so the stop reason is `LocalOptimum` and no
/// rounds are run).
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
    let mut rescore = false;
    for (a, idx) in by_action(data) {
        let p = ActionData::new(vocab, data, a, &idx, cfg.compress, usize::MAX)?;
        let ev = Evaluator::new(&p, &cfg.score, cfg.function_gate);
        let init: Vec<Rule> = conservative_context(
            vocab,
            data,
            &idx,
            &cfg.constants,
            cfg.method == crate::Method::Safe,
        )
        .map(|context| {
            let mut r = Rule::empty(Rule::action_pattern(a, vocab.symbol(a).arity as usize));
            r.context = context;
            vec![r]
        })
        .unwrap_or_default();
        let (evaluated, _) = warm_start(&ev, &init);
        let state = SearchState::new(&p, &ev.params, ev.scorer.as_ref(), evaluated);
        let mut learned: Vec<Rule> = state.rules.iter().map(|r| r.rule.clone()).collect();
        // The outcome learned per experience picks one writing of an object
        // that fills two arguments; the effect that fits all of them
        // replaces it (the parts are rescored below).
        if let ([rule], Some(effect)) = (
            &mut learned[..],
            conservative_effect(data, &idx, &cfg.constants),
        ) && (rule.outcomes.len() != 1 || rule.outcomes[0].literals != effect)
        {
            let reward = rule.outcomes.first().and_then(|o| o.reward);
            rule.outcomes = vec![Outcome {
                literals: effect,
                probability: 1.0,
                reward,
            }];
            rule.noise = 0.0;
            rescore = true;
        }
        rules.rules.extend(learned);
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
    if rescore {
        let by_action = score_rules_by_action(vocab, data, &rules, &cfg.score);
        for r in &mut per_action {
            r.parts = by_action.get(&Some(r.action)).copied().unwrap_or_default();
        }
        parts = by_action
            .values()
            .copied()
            .fold(ScoreParts::default(), |a, b| a + b);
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

    #[test]
    fn the_effect_takes_the_writing_that_fits_every_experience() {
        use relkin_engine::io::{Syntax, read_experiences, read_symbols};
        // shift(g, l1, l2, l3, l4): -at(g, l3), at(g, l4), rd(g, l1),
        // -rd(g, l2), where levels coincide in different ways (tpp's load).
        let symbols = "shift 5 action binary\nat 2 primitive binary\nrd 2 primitive binary\n";
        let mut vocab = read_symbols(symbols, Syntax::LibPrada, None).unwrap();
        let text = "at(g,a) rd(g,b)\nshift(g,a,b,a,b)\nat(g,b) rd(g,a)\n1\n\
                    at(g,b) rd(g,b)\nshift(g,a,b,b,c)\nat(g,c) rd(g,a)\n1\n\
                    at(g,b) rd(g,b)\nshift(g,a,b,b,a)\nat(g,a) rd(g,a)\n1\n";
        let data = read_experiences(text, Syntax::LibPrada, &mut vocab, None, None)
            .unwrap()
            .experiences;
        let (at, rd) = (vocab.lookup("at").unwrap(), vocab.lookup("rd").unwrap());
        let x = |i: u32| Term::var(VarId(i));
        let want = vec![
            Literal::neg(Atom::new(at, [x(0), x(3)])),
            Literal::pos(Atom::new(at, [x(0), x(4)])),
            Literal::pos(Atom::new(rd, [x(0), x(1)])),
            Literal::neg(Atom::new(rd, [x(0), x(2)])),
        ];
        let all: Vec<usize> = (0..data.len()).collect();
        assert_eq!(conservative_effect(&data, &all, &[]), Some(want.clone()));
        let cfg = LearnConfig::default();
        let r = learn_conservative(&vocab, &data, &cfg).unwrap();
        let rule = &r.rules.rules[0];
        assert_eq!(rule.outcomes.len(), 1);
        assert_eq!(rule.outcomes[0].literals, want);
        assert_eq!((rule.outcomes[0].probability, rule.noise), (1.0, 0.0));
        // The parts are the rules' (rescored), per action and in all.
        let parts = crate::score_rules(&vocab, &data, &r.rules, &cfg.score);
        assert!(
            (r.parts.score - parts.score).abs() < 1e-9,
            "{:?} {parts:?}",
            r.parts
        );
        assert!((r.per_action[0].parts.score - parts.score).abs() < 1e-9);
        // A change no writing explains: no effect.
        let text = "at(g,a)\nshift(g,a,a,a,a)\nat(h,a)\n1\n";
        let odd = read_experiences(text, Syntax::LibPrada, &mut vocab, None, None)
            .unwrap()
            .experiences;
        assert_eq!(conservative_effect(&odd, &[0], &[]), None);
    }

    #[test]
    fn a_writing_that_only_repeats_another_is_dropped() {
        use relkin_engine::io::{Syntax, read_experiences, read_symbols};
        // board(p, f, n): -at(p, f); where f = n the delete can also be
        // written -at(p, n), which fits every post-state.
        let symbols = "board 3 action binary\nat 2 primitive binary\nin 1 primitive binary\n";
        let mut vocab = read_symbols(symbols, Syntax::LibPrada, None).unwrap();
        let text = "at(p,a)\nboard(p,a,b)\nin(p)\n1\n\
                    at(p,a)\nboard(p,a,a)\nin(p)\n1\n";
        let data = read_experiences(text, Syntax::LibPrada, &mut vocab, None, None)
            .unwrap()
            .experiences;
        let (at, inside) = (vocab.lookup("at").unwrap(), vocab.lookup("in").unwrap());
        let x = |i: u32| Term::var(VarId(i));
        let del = |v: u32| Literal::neg(Atom::new(at, [x(0), x(v)]));
        let add = Literal::pos(Atom::new(inside, [x(0)]));
        assert_eq!(
            conservative_effect(&data, &[0, 1], &[]),
            Some(vec![del(1), add.clone()])
        );
        // The second experience alone cannot tell the writings apart: both.
        assert_eq!(
            conservative_effect(&data, &[1], &[]),
            Some(vec![del(1), del(2), add])
        );
    }

    #[test]
    fn a_guarded_constant_is_named_through_a_deictic_variable() {
        use relkin_engine::io::{Syntax, read_experiences, read_symbols};
        let symbols = "put 1 action binary\nat 2 primitive binary\n\
                       is-k 1 primitive binary\nfull 1 primitive binary\n";
        let mut vocab = read_symbols(symbols, Syntax::LibPrada, None).unwrap();
        let mut text = String::new();
        for (t, other) in [("a", "b"), ("b", "a")] {
            text += &format!(
                "at({t},k) at({other},x) is-k(k)\nput({t})\n\
                 at({other},x) full({t}) is-k(k)\n1\n"
            );
        }
        let data = read_experiences(&text, Syntax::LibPrada, &mut vocab, None, None)
            .unwrap()
            .experiences;
        let sym = |n: &str| vocab.lookup(n).unwrap();
        let k = vocab.lookup_object("k").unwrap();
        // Without constants, `at(X, k)` names no argument: an empty context.
        let plain = learn_conservative(&vocab, &data, &LearnConfig::default()).unwrap();
        assert!(plain.rules.rules[0].context.is_empty());
        // With `k` guarded by `is-k`: `at(X0, Y1), is-k(Y1)`, and the
        // outcome deletes `at(X0, Y1)`.
        let cfg = LearnConfig {
            constants: vec![(k, sym("is-k"))],
            ..LearnConfig::default()
        };
        let r = learn_conservative(&vocab, &data, &cfg).unwrap();
        let rule = &r.rules.rules[0];
        let (x, y) = (Term::var(VarId(0)), Term::var(VarId(1)));
        assert_eq!(
            rule.context,
            vec![
                Literal::pos(Atom::new(sym("at"), [x, y])),
                Literal::pos(Atom::new(sym("is-k"), [y])),
            ]
        );
        let best = &rule.outcomes[0];
        assert!(
            best.literals
                .contains(&Literal::neg(Atom::new(sym("at"), [x, y]))),
            "{:?}",
            best.literals
        );
        assert!(
            best.literals
                .contains(&Literal::pos(Atom::new(sym("full"), [x]))),
            "{:?}",
            best.literals
        );
    }

    #[test]
    fn the_safe_context_negates_what_held_in_no_pre_state() {
        use relkin_engine::io::{Syntax, read_experiences, read_symbols};
        let symbols = "move 2 action binary\nat 1 primitive binary\nclear 1 primitive binary\n\
                       gold 1 primitive binary\nlink 2 primitive binary\n";
        let mut vocab = read_symbols(symbols, Syntax::LibPrada, None).unwrap();
        // gold(c) names no argument; clear(X) held before one move only.
        let text = "at(a) link(a,b) gold(c) clear(a)\nmove(a,b)\nat(b) link(a,b) gold(c) clear(a)\n1\n\
                    at(b) link(b,c)\nmove(b,c)\nat(c) link(b,c)\n1\n";
        let data = read_experiences(text, Syntax::LibPrada, &mut vocab, None, None)
            .unwrap()
            .experiences;
        let sym = |n: &str| vocab.lookup(n).unwrap();
        let (x, y) = (Term::var(VarId(0)), Term::var(VarId(1)));
        let pos = |s: &str, a: &[Term]| Literal::pos(Atom::new(sym(s), a.iter().copied()));
        let neg = |s: &str, a: &[Term]| Literal::neg(Atom::new(sym(s), a.iter().copied()));
        let plain = vec![pos("at", &[x]), pos("link", &[x, y])];
        let all: Vec<usize> = (0..data.len()).collect();
        assert_eq!(
            conservative_context(&vocab, &data, &all, &[], false),
            Some(plain.clone())
        );
        let mut safe = plain.clone();
        safe.extend([
            neg("at", &[y]),
            neg("clear", &[y]),
            neg("gold", &[x]),
            neg("gold", &[y]),
            neg("link", &[x, x]),
            neg("link", &[y, x]),
            neg("link", &[y, y]),
        ]);
        assert_eq!(
            conservative_context(&vocab, &data, &all, &[], true),
            Some(safe.clone())
        );
        // The learned rule keeps that context and the same outcome.
        let cfg = LearnConfig {
            method: crate::Method::Safe,
            ..LearnConfig::default()
        };
        let r = learn_conservative(&vocab, &data, &cfg).unwrap();
        let plain_rules = learn_conservative(&vocab, &data, &LearnConfig::default()).unwrap();
        assert_eq!(r.rules.rules[0].context, safe);
        assert_eq!(
            r.rules.rules[0].outcomes,
            plain_rules.rules.rules[0].outcomes
        );
        // `learn` follows the method: the safe rules, the conservative ones,
        // and the search's (which keeps no precondition these experiences
        // do not force: not the conservative context).
        assert_eq!(crate::learn(&vocab, &data, &cfg).unwrap().rules, r.rules);
        let conservative = LearnConfig {
            method: crate::Method::Conservative,
            ..LearnConfig::default()
        };
        assert_eq!(
            crate::learn(&vocab, &data, &conservative).unwrap().rules,
            plain_rules.rules
        );
        let searched = crate::learn(&vocab, &data, &LearnConfig::default()).unwrap();
        assert_ne!(searched.rules, plain_rules.rules);
        assert_eq!(
            conservative_rules(&vocab, &data, &[], true)[0].context,
            safe
        );
    }
}
