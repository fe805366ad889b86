//! PPDDL export of a rule set, in the subset that real PPDDL readers
//! accept (pddlgym's `PDDLDomainParser`; with [`Effects::OneOf`], FOND
//! readers such as the `pddl` package).
//!
//! Every non-default rule becomes an action `<symbol>__r<N>` (`N` the rule's
//! number, [`RuleSet::number`]) whose parameters are the rule's variables
//! (action arguments, then deictic references; an argument that repeats a
//! variable, as in `stack(X, X)`, gets a fresh parameter `?f` and the
//! precondition `(= ?f ?x)`, so that the first parameters are always the
//! action's arguments position by position), whose precondition is the
//! context plus `(not (= ?d ?a))` for every deictic reference `?d` and
//! action argument `?a` (REF's "drefs ≠ action objects"), and whose effect is
//! `(probabilistic p1 e1 … pk ek)`.
//!
//! * **Noise outcome**: not rendered as an effect. PPDDL's semantics of a
//!   `probabilistic` effect whose probabilities sum to less than 1 is "with
//!   the remaining probability, nothing happens", so the noise mass becomes a
//!   no-change outcome (as libPRADA's successor sampler treats noise). A
//!   comment on each action gives the noise probability.
//!   A rule with only the noise outcome gets the empty effect `(and)`.
//! * **Probabilities** are written exactly, with a decimal point and no
//!   exponent; the largest is lowered by an ulp at a time until their sum
//!   does not exceed 1 in floating point (pddlgym asserts that it does not).
//! * **Default rule**: one action `<symbol>__default` per action symbol,
//!   with the action's parameters, the empty precondition `(and)` and the
//!   empty effect: its no-change outcome and its noise (rendered as above)
//!   both leave the state unchanged. Its probabilities are given in a comment.
//! * **Names** keep letters, digits, `-` and `_` (other characters become
//!   `_`); a name that does not start with a letter gets the prefix `o`
//!   (objects, e.g. `o60`) or `p` (symbols). Objects named in rules are
//!   declared as `:constants`.
//! * **Requirements**: `:strips :negative-preconditions :equality` and
//!   `:probabilistic-effects` (or `:non-deterministic` for
//!   [`Effects::OneOf`]); `:numeric-fluents` and a `:functions` block only
//!   when an exported rule uses a function symbol.
//! * **Not expressible**: the uniqueness of deictic references (PPDDL
//!   parameters are read existentially, any binding applies) and the
//!   "exactly one covering rule, else the default rule" semantics; a planner
//!   reading the domain may apply several rule actions in one state.
//!
//! **Function literals** (`size(X) = 3`, `f(X) += 2`) are written in one of
//! two ways ([`Numbers`]):
//!
//! * [`Numbers::Relations`] (the default; every reader accepts it): a
//!   function `f/k` becomes a predicate `f/k+1` holding its value, numbers
//!   become constants (`n3`, `nm1` for −1, `n1_5` for 1.5). `f(X) = 3` is
//!   `(f ?x0 n3)`, `f(X) != 3` its negation, `f(X) <= 3` the disjunction over
//!   the values of `f`'s range (or, for unbounded ranges, the values the rules
//!   mention) that satisfy it. An outcome `f(X) = 5` binds the old value in a
//!   parameter (`(f ?x0 ?x4)` in the precondition) and replaces it; `f(X) +=
//!   2` also binds the new value through the static predicate
//!   `(relkin-plus ?old n2 ?new)`, which a problem file must provide.
//! * [`Numbers::Fluents`]: numeric fluents (`:numeric-fluents`, a
//!   `:functions` block of the used functions): `(= (f ?x) 3)`, `(<= (f ?x)
//!   3)`, `(assign (f ?x) 3)`, `(increase (f ?x) 2)`. pddlgym cannot read
//!   these.
//!
//! `f(X) =?` contexts are dropped (they only require a defined value).

use crate::rule::RuleSet;
use relkin_engine::{Atom, Cmp, Literal, SymbolId, SymbolKind, Term, Vocabulary};
use std::collections::BTreeSet;
use std::fmt::Write;

/// How rule outcomes become effects.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Effects {
    /// `(probabilistic p1 e1 …)`: PPDDL.
    #[default]
    Probabilistic,
    /// `(oneof e1 …)` without probabilities: the all-outcomes FOND
    /// determinisation, for non-deterministic planners and PDDL readers
    /// without PPDDL (the `pddl` package).
    OneOf,
}

/// How function literals are written.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Numbers {
    /// Functions as value relations, numbers as constants.
    #[default]
    Relations,
    /// Numeric fluents.
    Fluents,
}

/// Export options ([`ExportOptions::default`]: PPDDL, functions as
/// relations).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub struct ExportOptions {
    /// How outcomes become effects.
    pub effects: Effects,
    /// How function literals are written.
    pub numbers: Numbers,
}

crate::builder::with_setters!(ExportOptions {
    /// Set how outcomes become effects.
    with_effects => effects: Effects,
    /// Set how function literals are written.
    with_numbers => numbers: Numbers,
});

fn clean(s: &str, prefix: char) -> String {
    let mut out: String = s
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if !out.starts_with(|c: char| c.is_ascii_alphabetic()) {
        out.insert(0, prefix);
    }
    out
}

fn symbol(vocab: &Vocabulary, s: SymbolId) -> String {
    clean(&vocab.symbol(s).name, 'p')
}

fn term(vocab: &Vocabulary, t: &Term) -> String {
    match t.as_var() {
        Some(v) => format!("?x{}", v.0),
        None => clean(vocab.object_name(t.as_obj().expect("object")), 'o'),
    }
}

fn atom(vocab: &Vocabulary, a: &Atom) -> String {
    let mut s = format!("({}", symbol(vocab, a.symbol));
    for t in &a.args {
        s.push(' ');
        s.push_str(&term(vocab, t));
    }
    s.push(')');
    s
}

/// A predicate literal: `(p …)` or `(not (p …))`.
fn pred(vocab: &Vocabulary, a: &Atom, positive: bool) -> String {
    if positive {
        atom(vocab, a)
    } else {
        format!("(not {})", atom(vocab, a))
    }
}

fn num(x: f64) -> String {
    if x.fract() == 0.0 && x.abs() < 1e15 {
        format!("{}", x as i64)
    } else {
        format!("{x}")
    }
}

/// The constant standing for a number (`n3`, `nm1`, `n1_5`).
fn num_const(x: f64) -> String {
    let t = num(x.abs()).replace('.', "_");
    if x < 0.0 {
        format!("nm{t}")
    } else {
        format!("n{t}")
    }
}

/// The function atom `(f a…` without its closing parenthesis.
fn open_atom(vocab: &Vocabulary, a: &Atom) -> String {
    let mut s = atom(vocab, a);
    s.pop();
    s
}

fn cmp_holds(cmp: Cmp, x: f64, v: f64) -> bool {
    match cmp {
        Cmp::Eq => x == v,
        Cmp::Ne => x != v,
        Cmp::Lt => x < v,
        Cmp::Le => x <= v,
        Cmp::Gt => x > v,
        Cmp::Ge => x >= v,
    }
}

/// What one domain needs beyond its actions: the numbers and objects used
/// as constants, the functions, whether `relkin-plus` and disjunctions occur.
#[derive(Default)]
struct Needs {
    constants: BTreeSet<String>,
    functions: BTreeSet<SymbolId>,
    plus: bool,
    disjunction: bool,
}

/// Writes conditions and effects for one domain.
struct Writer<'a> {
    vocab: &'a Vocabulary,
    opts: ExportOptions,
    /// Per function symbol, the values the rules mention.
    mentioned: std::collections::BTreeMap<SymbolId, Vec<f64>>,
}

impl Writer<'_> {
    /// The values of function `f` to enumerate for an order comparison.
    fn values(&self, f: SymbolId) -> Vec<f64> {
        match &self.vocab.symbol(f).range {
            relkin_engine::Range::IntegerSet(v) => v.iter().map(|&x| x as f64).collect(),
            _ => self.mentioned.get(&f).cloned().unwrap_or_default(),
        }
    }

    fn value_atom(&self, a: &Atom, value: &str) -> String {
        format!("{} {value})", open_atom(self.vocab, a))
    }

    fn condition(&self, l: &Literal, needs: &mut Needs) -> Option<String> {
        let vocab = self.vocab;
        Some(match l {
            Literal::Pred { atom: a, positive } => pred(vocab, a, *positive),
            Literal::Cmp {
                atom: a,
                cmp,
                value,
            } if self.opts.numbers == Numbers::Relations => {
                let v = value.get();
                match cmp {
                    Cmp::Eq | Cmp::Ne => {
                        needs.constants.insert(num_const(v));
                        let x = self.value_atom(a, &num_const(v));
                        if *cmp == Cmp::Eq {
                            x
                        } else {
                            format!("(not {x})")
                        }
                    }
                    _ => {
                        needs.disjunction = true;
                        let alts: Vec<String> = self
                            .values(a.symbol)
                            .into_iter()
                            .filter(|&x| cmp_holds(*cmp, x, v))
                            .map(|x| {
                                needs.constants.insert(num_const(x));
                                self.value_atom(a, &num_const(x))
                            })
                            .collect();
                        format!("(or {})", alts.join(" "))
                    }
                }
            }
            Literal::Cmp {
                atom: a,
                cmp,
                value,
            } => {
                needs.functions.insert(a.symbol);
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
            Literal::Distinct(x, y) => {
                format!("(not (= {} {}))", term(vocab, x), term(vocab, y))
            }
            Literal::AnyValue { .. } | Literal::Offset { .. } => return None,
        })
    }

    /// The effect of outcome literal `l`; in [`Numbers::Relations`], `old`
    /// gives the parameter holding a function atom's old value, and `fresh`
    /// hands out new parameters (for an offset's new value) with their
    /// preconditions pushed to `pre`.
    fn effect(
        &self,
        l: &Literal,
        old: &dyn Fn(&Atom) -> String,
        fresh: &mut dyn FnMut() -> String,
        pre: &mut Vec<String>,
        needs: &mut Needs,
    ) -> Option<String> {
        let vocab = self.vocab;
        let relations = self.opts.numbers == Numbers::Relations;
        Some(match l {
            Literal::Pred { atom: a, positive } => pred(vocab, a, *positive),
            Literal::Cmp { atom: a, value, .. } if relations => {
                let c = num_const(value.get());
                needs.constants.insert(c.clone());
                format!(
                    "(not {}) {}",
                    self.value_atom(a, &old(a)),
                    self.value_atom(a, &c)
                )
            }
            Literal::Offset { atom: a, delta } if relations => {
                let d = num_const(delta.get());
                needs.constants.insert(d.clone());
                needs.plus = true;
                let new = fresh();
                pre.push(format!("(relkin-plus {} {d} {new})", old(a)));
                format!(
                    "(not {}) {}",
                    self.value_atom(a, &old(a)),
                    self.value_atom(a, &new)
                )
            }
            Literal::Cmp { atom: a, value, .. } => {
                needs.functions.insert(a.symbol);
                format!("(assign {} {})", atom(vocab, a), num(value.get()))
            }
            Literal::Offset { atom: a, delta } => {
                needs.functions.insert(a.symbol);
                if delta.get() >= 0.0 {
                    format!("(increase {} {})", atom(vocab, a), num(delta.get()))
                } else {
                    format!("(decrease {} {})", atom(vocab, a), num(-delta.get()))
                }
            }
            Literal::Distinct(..) | Literal::AnyValue { .. } => return None,
        })
    }
}

/// Branch probabilities as written: each exactly (the shortest decimal
/// that reads back to the same `f64`), and the largest lowered one ulp at a
/// time while their sum, added up left to right in floating point as a
/// reader does, is above 1 (pddlgym asserts that it is not). A reader gets
/// the learned probabilities back to within a few ulps. Probabilities that
/// sum to clearly more than 1 (a rules file may say so: the readers check
/// each probability, not their sum) are first divided by their sum, so that
/// a few ulps are left to remove.
fn branch_probabilities(ps: &[f64]) -> Vec<f64> {
    let mut out: Vec<f64> = ps.iter().map(|&p| p.clamp(0.0, 1.0)).collect();
    let sum = out.iter().sum::<f64>();
    if sum > 1.0 + 1e-12 {
        out.iter_mut().for_each(|p| *p /= sum);
    }
    while out.iter().sum::<f64>() > 1.0 {
        let Some(m) = out.iter_mut().max_by(|a, b| a.total_cmp(b)) else {
            break;
        };
        *m = m.next_down();
    }
    out
}

/// A probability as a decimal with a decimal point and no exponent (`0.5`,
/// `1.0`, `0.00001`), exact: it reads back to the same `f64`.
fn decimal(p: f64) -> String {
    let s = format!("{p}");
    if s.contains('.') { s } else { format!("{s}.0") }
}

/// The rule set as a PPDDL domain named `relkin` (default
/// [`ExportOptions`]; see the module docs).
pub fn to_ppddl(vocab: &Vocabulary, rules: &RuleSet) -> String {
    to_domain(vocab, rules, ExportOptions::default())
}

/// The rule set as a PDDL domain named `relkin`, written as `opts` says
/// (see the module docs).
pub fn to_domain(vocab: &Vocabulary, rules: &RuleSet, opts: ExportOptions) -> String {
    let mut mentioned: std::collections::BTreeMap<SymbolId, Vec<f64>> = Default::default();
    for r in &rules.rules {
        let lits = r
            .context
            .iter()
            .chain(r.outcomes.iter().flat_map(|o| o.literals.iter()));
        for l in lits {
            if let Literal::Cmp { atom: a, value, .. } = l {
                let v = mentioned.entry(a.symbol).or_default();
                if !v.contains(&value.get()) {
                    v.push(value.get());
                }
            }
        }
    }
    mentioned
        .values_mut()
        .for_each(|v| v.sort_by(|a, b| a.total_cmp(b)));
    let w = Writer {
        vocab,
        opts,
        mentioned,
    };
    let mut needs = Needs::default();
    let mut actions = String::new();
    for i in 0..rules.rules.len() {
        write_rule(&w, rules, i, &mut needs, &mut actions);
    }
    for (id, sym) in vocab.symbols() {
        let used = rules.action_defaults.contains_key(&id)
            || rules.rules.iter().any(|r| r.action.symbol == id);
        if sym.kind != SymbolKind::Action || !used {
            continue;
        }
        let d = rules.default_for(id);
        let params: String = (0..sym.arity).map(|v| format!("?x{v} ")).collect();
        let _ = writeln!(
            actions,
            "  ; default rule #{}: no-change {}, noise {}",
            rules.number(None),
            d.no_change,
            d.noise
        );
        let _ = writeln!(actions, "  (:action {}__default", symbol(vocab, id));
        let _ = writeln!(actions, "    :parameters ({})", params.trim_end());
        let _ = writeln!(actions, "    :precondition (and)");
        let _ = writeln!(actions, "    :effect (and))");
    }
    let mut s = String::new();
    let _ = writeln!(
        s,
        "; NID rules exported by relkin; noise = residual probability (no change)"
    );
    let _ = writeln!(s, "(define (domain relkin)");
    let mut req = String::from(":strips :negative-preconditions :equality");
    if needs.disjunction {
        req.push_str(" :disjunctive-preconditions");
    }
    req.push_str(match opts.effects {
        Effects::Probabilistic => " :probabilistic-effects",
        Effects::OneOf => " :non-deterministic",
    });
    if !needs.functions.is_empty() {
        req.push_str(" :numeric-fluents");
    }
    let _ = writeln!(s, "  (:requirements {req})");
    if !needs.constants.is_empty() {
        let list: Vec<&str> = needs.constants.iter().map(String::as_str).collect();
        let _ = writeln!(s, "  (:constants {})", list.join(" "));
    }
    let _ = writeln!(s, "  (:predicates");
    for (id, sym) in vocab.symbols() {
        let relation = opts.numbers == Numbers::Relations && sym.is_function();
        if sym.kind != SymbolKind::Action && (sym.range.is_binary() || relation) {
            let arity = sym.arity as usize + usize::from(relation);
            let args: String = (0..arity).map(|i| format!(" ?x{i}")).collect();
            let _ = writeln!(s, "    ({}{})", symbol(vocab, id), args);
        }
    }
    if needs.plus {
        let _ = writeln!(s, "    (relkin-plus ?x0 ?x1 ?x2)");
    }
    let _ = writeln!(s, "  )");
    if !needs.functions.is_empty() {
        let _ = writeln!(s, "  (:functions");
        for &id in &needs.functions {
            let args: String = (0..vocab.symbol(id).arity)
                .map(|i| format!(" ?x{i}"))
                .collect();
            let _ = writeln!(s, "    ({}{})", symbol(vocab, id), args);
        }
        let _ = writeln!(s, "  )");
    }
    s.push_str(&actions);
    let _ = writeln!(s, ")");
    s
}

/// One rule's action.
fn write_rule(w: &Writer, rules: &RuleSet, i: usize, needs: &mut Needs, out: &mut String) {
    let vocab = w.vocab;
    let r = &rules.rules[i];
    let mut nv = crate::canon::num_vars(&r.action, &r.context);
    let mut pre: Vec<String> = r
        .context
        .iter()
        .filter_map(|l| w.condition(l, needs))
        .collect();
    for l in &r.context {
        if let Some(a) = l.atom() {
            for t in a.args.iter().filter(|t| t.as_obj().is_some()) {
                needs.constants.insert(term(vocab, t));
            }
        }
    }
    // The first parameters are the action's arguments, position by position
    // (the reader takes as many as `<a>__default` has): an argument that
    // repeats a variable (`stack(X, X)`) or names an object gets a fresh
    // parameter equal to it.
    let mut params: Vec<String> = Vec::new();
    let mut named: Vec<u32> = Vec::new();
    for t in &r.action.args {
        match t.as_var() {
            Some(v) if !named.contains(&v.0) => {
                named.push(v.0);
                params.push(format!("?x{}", v.0));
            }
            _ => {
                let f = format!("?x{nv}");
                named.push(nv as u32);
                nv += 1;
                if t.as_obj().is_some() {
                    needs.constants.insert(term(vocab, t));
                }
                pre.push(format!("(= {f} {})", term(vocab, t)));
                params.push(f);
            }
        }
    }
    let act = r.action_vars();
    for d in r.deictic_vars() {
        for a in &act {
            pre.push(format!("(not (= ?x{} ?x{}))", d.0, a.0));
        }
    }
    // Relations: one parameter per changed function atom for its old value.
    let mut olds: Vec<(Atom, String)> = Vec::new();
    if w.opts.numbers == Numbers::Relations {
        for l in r.outcomes.iter().flat_map(|o| o.literals.iter()) {
            if let Literal::Cmp { atom: a, .. } | Literal::Offset { atom: a, .. } = l
                && !olds.iter().any(|(b, _)| b == a)
            {
                let v = format!("?x{nv}");
                nv += 1;
                pre.push(w.value_atom(a, &v));
                olds.push((a.clone(), v));
            }
        }
    }
    let old = |a: &Atom| -> String {
        olds.iter()
            .find(|(b, _)| b == a)
            .map(|(_, v)| v.clone())
            .unwrap_or_default()
    };
    let mut branches: Vec<String> = Vec::new();
    for o in &r.outcomes {
        let mut lits: Vec<String> = Vec::new();
        for l in &o.literals {
            for t in l.atom().map_or(&[][..], |a| &a.args[..]) {
                if t.as_obj().is_some() {
                    needs.constants.insert(term(vocab, t));
                }
            }
            let mut fresh = || {
                let v = format!("?x{nv}");
                nv += 1;
                v
            };
            if let Some(e) = w.effect(l, &old, &mut fresh, &mut pre, needs) {
                lits.push(e);
            }
        }
        branches.push(format!("(and {})", lits.join(" ")));
    }
    params.extend(
        (0..nv as u32)
            .filter(|v| !named.contains(v))
            .map(|v| format!("?x{v}")),
    );
    let number = rules.number(Some(i));
    let _ = writeln!(out, "  ; rule #{number}: noise {}", r.noise);
    let _ = writeln!(
        out,
        "  (:action {}__r{number}",
        symbol(vocab, r.action.symbol)
    );
    let _ = writeln!(out, "    :parameters ({})", params.join(" "));
    let _ = writeln!(out, "    :precondition (and {})", pre.join(" "));
    let eff = match w.opts.effects {
        _ if branches.is_empty() => "(and)".to_string(),
        Effects::Probabilistic => {
            let ps: Vec<f64> = r.outcomes.iter().map(|o| o.probability).collect();
            let mut e = String::from("(probabilistic");
            for (p, b) in branch_probabilities(&ps).into_iter().zip(&branches) {
                let _ = write!(e, " {} {b}", decimal(p));
            }
            e.push(')');
            e
        }
        Effects::OneOf if branches.len() == 1 => branches[0].clone(),
        Effects::OneOf => format!("(oneof {})", branches.join(" ")),
    };
    let _ = writeln!(out, "    :effect {eff})");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn probabilities_have_a_point_read_back_exactly_and_never_sum_above_one() {
        assert_eq!(decimal(1.0), "1.0");
        assert_eq!(decimal(0.5), "0.5");
        assert_eq!(decimal(1e-5), "0.00001");
        assert_eq!(decimal(0.0), "0.0");
        for p in [0.07143857142857142, 1.0999999999983245e-5, 1.0 / 3.0] {
            assert_eq!(decimal(p).parse::<f64>().unwrap(), p, "{}", decimal(p));
        }
        let read =
            |m: &[f64]| -> f64 { m.iter().map(|&p| decimal(p).parse::<f64>().unwrap()).sum() };
        // 0.05 + 0.55 + 0.3 + 0.1 is above 1 in floating point.
        let ps = [0.05, 0.55, 0.3, 0.1];
        assert!(ps.iter().sum::<f64>() > 1.0);
        let m = branch_probabilities(&ps);
        assert!(read(&m) <= 1.0, "{m:?}");
        for (a, b) in m.iter().zip(ps) {
            assert!((a - b).abs() < 1e-15, "{m:?}");
        }
        assert_eq!(branch_probabilities(&[1.0]), vec![1.0]);
        assert_eq!(branch_probabilities(&[0.99999]), vec![0.99999]);
        let m = branch_probabilities(&[0.7, 0.1, 0.2]);
        assert!(read(&m) <= 1.0, "{m:?}");
        // Found by the libprada_rules fuzz target: a sum of 1.024 took
        // ~10^14 one-ulp steps. Sums well above 1 are scaled down first.
        for ps in [
            &[
                0.320974, 0.143603, 0.143603, 0.0716948, 0.0507563, 0.156548, 0.0685819, 0.0685819,
            ][..],
            &[0.9; 8][..],
            &[1.0, 1.0][..],
        ] {
            let m = branch_probabilities(ps);
            assert!(read(&m) <= 1.0 && read(&m) > 1.0 - 1e-9, "{m:?}");
            let s: f64 = ps.iter().sum();
            for (a, b) in m.iter().zip(ps) {
                assert!((a - b / s).abs() < 1e-12, "{m:?}");
            }
        }
    }

    #[test]
    fn names_start_with_a_letter() {
        assert_eq!(clean("60", 'o'), "o60");
        assert_eq!(clean("push_right", 'p'), "push_right");
        assert_eq!(clean("a.b", 'p'), "a_b");
    }
}
