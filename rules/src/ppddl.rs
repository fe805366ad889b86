//! PPDDL export of a rule set.
//!
//! Every non-default rule becomes an action `<symbol>__r<i>` whose
//! parameters are the rule's variables (action arguments, then deictic
//! references), whose precondition is the context plus `(not (= ?d ?a))`
//! for every deictic reference `?d` and action argument `?a` (REF's "drefs ≠
//! action objects"), and whose effect is `(probabilistic p1 e1 … pk ek)`.
//!
//! * **Noise outcome**: not rendered as an effect. PPDDL's semantics of a
//!   `probabilistic` effect whose probabilities sum to less than 1 is "with
//!   the remaining probability, nothing happens", so the noise mass becomes a
//!   no-change outcome (as libPRADA's successor sampler treats noise). A
//!   comment on each action gives the noise probability.
//!   A rule with only the noise outcome gets the empty effect `(and)`.
//! * **Default rule**: one action `<symbol>__default` per action symbol,
//!   with the action's parameters, no precondition and the empty effect: its
//!   no-change outcome and its noise (rendered as above) both leave the state
//!   unchanged. Its probabilities are given in a comment.
//! * **Not expressible**: the uniqueness of deictic references (PPDDL
//!   parameters are read existentially, any binding applies) and the
//!   "exactly one covering rule, else the default rule" semantics; a planner
//!   reading the domain may apply several rule actions in one state.
//!
//! Function literals become fluents: `(= (f ?x) 3)`, `(<= (f ?x) 3)` in
//! preconditions, `(assign (f ?x) 3)` and `(increase (f ?x) d)` in effects;
//! `f(x) =?` contexts are dropped (they only require a defined value).

use crate::rule::RuleSet;
use relkin_engine::{Atom, Cmp, Literal, SymbolKind, Term, Vocabulary};
use std::fmt::Write;

fn name(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

fn term(vocab: &Vocabulary, t: &Term) -> String {
    match t.as_var() {
        Some(v) => format!("?x{}", v.0),
        None => name(vocab.object_name(t.as_obj().expect("object"))),
    }
}

fn atom(vocab: &Vocabulary, a: &Atom) -> String {
    let mut s = format!("({}", name(&vocab.symbol(a.symbol).name));
    for t in &a.args {
        s.push(' ');
        s.push_str(&term(vocab, t));
    }
    s.push(')');
    s
}

fn num(x: f64) -> String {
    if x.fract() == 0.0 && x.abs() < 1e15 {
        format!("{}", x as i64)
    } else {
        format!("{x}")
    }
}

fn condition(vocab: &Vocabulary, l: &Literal) -> Option<String> {
    Some(match l {
        Literal::Pred {
            atom: a,
            positive: true,
        } => atom(vocab, a),
        Literal::Pred {
            atom: a,
            positive: false,
        } => format!("(not {})", atom(vocab, a)),
        Literal::Cmp {
            atom: a,
            cmp,
            value,
        } => {
            let op = match cmp {
                Cmp::Eq => "=",
                Cmp::Lt => "<",
                Cmp::Le => "<=",
                Cmp::Gt => ">",
                Cmp::Ge => ">=",
                Cmp::Ne => {
                    return Some(format!("(not (= {} {}))", atom(vocab, a), num(value.get())));
                }
            };
            format!("({op} {} {})", atom(vocab, a), num(value.get()))
        }
        Literal::Distinct(x, y) => format!("(not (= {} {}))", term(vocab, x), term(vocab, y)),
        Literal::AnyValue { .. } | Literal::Offset { .. } => return None,
    })
}

fn effect(vocab: &Vocabulary, l: &Literal) -> Option<String> {
    Some(match l {
        Literal::Pred {
            atom: a,
            positive: true,
        } => atom(vocab, a),
        Literal::Pred {
            atom: a,
            positive: false,
        } => format!("(not {})", atom(vocab, a)),
        Literal::Cmp { atom: a, value, .. } => {
            format!("(assign {} {})", atom(vocab, a), num(value.get()))
        }
        Literal::Offset { atom: a, delta } if delta.get() >= 0.0 => {
            format!("(increase {} {})", atom(vocab, a), num(delta.get()))
        }
        Literal::Offset { atom: a, delta } => {
            format!("(decrease {} {})", atom(vocab, a), num(-delta.get()))
        }
        _ => return None,
    })
}

/// The rule set as a PPDDL domain named `relkin` (see the module docs for
/// how noise and the default rule are rendered).
pub fn to_ppddl(vocab: &Vocabulary, rules: &RuleSet) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "; NID rules exported by relkin; noise = residual probability (no change)"
    );
    let _ = writeln!(s, "(define (domain relkin)");
    let _ = writeln!(
        s,
        "  (:requirements :strips :negative-preconditions :equality :probabilistic-effects :numeric-fluents)"
    );
    let _ = writeln!(s, "  (:predicates");
    for (_, sym) in vocab.symbols() {
        if sym.kind != SymbolKind::Action && sym.range.is_binary() {
            let args: String = (0..sym.arity).map(|i| format!(" ?x{i}")).collect();
            let _ = writeln!(s, "    ({}{})", name(&sym.name), args);
        }
    }
    let _ = writeln!(s, "  )");
    if vocab
        .symbols()
        .any(|(_, x)| x.kind != SymbolKind::Action && x.is_function())
    {
        let _ = writeln!(s, "  (:functions");
        for (_, sym) in vocab.symbols() {
            if sym.kind != SymbolKind::Action && sym.is_function() {
                let args: String = (0..sym.arity).map(|i| format!(" ?x{i}")).collect();
                let _ = writeln!(s, "    ({}{})", name(&sym.name), args);
            }
        }
        let _ = writeln!(s, "  )");
    }
    for (i, r) in rules.rules.iter().enumerate() {
        let aname = name(&vocab.symbol(r.action.symbol).name);
        let nv = crate::canon::num_vars(&r.action, &r.context);
        let params: String = (0..nv).map(|v| format!(" ?x{v}")).collect();
        let mut pre: Vec<String> = r
            .context
            .iter()
            .filter_map(|l| condition(vocab, l))
            .collect();
        let act = r.action_vars();
        for d in r.deictic_vars() {
            for a in &act {
                pre.push(format!("(not (= ?x{} ?x{}))", d.0, a.0));
            }
        }
        let _ = writeln!(s, "  ; rule {i}: noise {}", r.noise);
        let _ = writeln!(s, "  (:action {aname}__r{i}");
        let _ = writeln!(s, "    :parameters ({})", params.trim_start());
        let _ = writeln!(s, "    :precondition (and {})", pre.join(" "));
        let mut eff = String::from(if r.outcomes.is_empty() {
            "(and"
        } else {
            "(probabilistic"
        });
        for o in &r.outcomes {
            let lits: Vec<String> = o.literals.iter().filter_map(|l| effect(vocab, l)).collect();
            let _ = write!(eff, " {} (and {})", num(o.probability), lits.join(" "));
        }
        eff.push(')');
        let _ = writeln!(s, "    :effect {eff})");
    }
    let mut seen = std::collections::BTreeSet::new();
    for (id, sym) in vocab.symbols() {
        if sym.kind != SymbolKind::Action {
            continue;
        }
        let used = rules.action_defaults.contains_key(&id)
            || rules.rules.iter().any(|r| r.action.symbol == id);
        if !used || !seen.insert(id) {
            continue;
        }
        let d = rules.default_for(id);
        let params: String = (0..sym.arity).map(|v| format!("?x{v} ")).collect();
        let _ = writeln!(
            s,
            "  ; default rule: no-change {}, noise {}",
            d.no_change, d.noise
        );
        let _ = writeln!(s, "  (:action {}__default", name(&sym.name));
        let _ = writeln!(s, "    :parameters ({})", params.trim_end());
        let _ = writeln!(s, "    :effect (and))");
    }
    let _ = writeln!(s, ")");
    s
}
