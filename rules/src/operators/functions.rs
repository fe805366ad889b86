//! Operators on function literals (docs/algorithm.md §7.11–§7.12):
//! AddAbstractEquality, AbstractEquality, SplitOnEqualities,
//! SplitOnInequalities, GeneralizeEquality, ChangeRange, MakeInterval.

use super::{BatchMode, Candidate, GenCtx, unary_functions};
use crate::eval::{RuleEval, RuleSpec};
use relkin_engine::{Atom, Cmp, Literal, Term, Value, VarId};

fn uses(r: &RuleEval, f: relkin_engine::SymbolId, v: VarId) -> bool {
    r.rule.context.iter().any(|l| {
        l.is_function()
            && l.atom()
                .is_some_and(|a| a.symbol == f && a.args.contains(&Term::var(v)))
    })
}

fn with(r: &RuleEval, extra: Vec<Literal>) -> Option<RuleSpec> {
    let mut ctx = r.rule.context.clone();
    ctx.extend(extra);
    RuleSpec::scratch(r.rule.action.clone(), ctx)
}

fn replaced(r: &RuleEval, i: usize, l: Literal) -> Option<RuleSpec> {
    let mut ctx = r.rule.context.clone();
    ctx[i] = l;
    RuleSpec::scratch(r.rule.action.clone(), ctx)
}

fn batch(add: Vec<RuleSpec>, needs: Option<Atom>) -> Candidate {
    Candidate {
        remove: Vec::new(),
        add,
        reject_ambiguous: false,
        must_cover: None,
        mode: BatchMode::All,
        needs_outcome: needs,
    }
}

fn mentions(r: &RuleEval, a: &Atom) -> bool {
    r.rule
        .outcomes
        .iter()
        .any(|o| o.literals.iter().any(|l| l.atom() == Some(a)))
}

/// Every rule plus `f(v) =?` for each variable v and unary function f not yet
/// used with v; kept if an outcome then mentions f(v) (as an offset).
pub fn add_abstract_equality(ctx: &mut GenCtx) -> Vec<Candidate> {
    // Only primitive functions can appear in outcomes.
    let fs: Vec<_> = unary_functions(ctx.data)
        .into_iter()
        .filter(|&f| ctx.data.vocab.is_primitive(f))
        .collect();
    let mut out = Vec::new();
    for (_, r) in ctx.rules() {
        for v in 0..r.nv as u32 {
            for &f in &fs {
                if uses(r, f, VarId(v)) {
                    continue;
                }
                let atom = Atom::new(f, [Term::var(VarId(v))]);
                if let Some(s) = with(r, vec![Literal::AnyValue { atom: atom.clone() }]) {
                    out.push(batch(vec![s], Some(atom)));
                }
            }
        }
    }
    out
}

/// Every context literal `f(args) = c` on an atom some outcome mentions,
/// replaced by `f(args) =?`; kept if an outcome still mentions it.
pub fn abstract_equality(ctx: &mut GenCtx) -> Vec<Candidate> {
    let mut out = Vec::new();
    for (_, r) in ctx.rules() {
        for (i, l) in r.rule.context.iter().enumerate() {
            if let Literal::Cmp {
                atom,
                cmp: Cmp::Eq,
                value,
            } = l
                && value.as_int().is_some()
                && mentions(r, atom)
                && let Some(s) = replaced(r, i, Literal::AnyValue { atom: atom.clone() })
            {
                out.push(batch(vec![s], Some(atom.clone())));
            }
        }
    }
    out
}

fn values(ctx: &GenCtx, f: relkin_engine::SymbolId) -> Vec<f64> {
    ctx.data.values.get(&f).cloned().unwrap_or_default()
}

/// For each rule, variable v and unary function f unused with v: the batch
/// of `r + f(v)=c` for every observed value c.
pub fn split_on_equalities(ctx: &mut GenCtx) -> Vec<Candidate> {
    split_on(ctx, |values| {
        vec![values.into_iter().map(|c| (Cmp::Eq, c)).collect()]
    })
}

/// For each rule, variable v, unary function f unused with v and observed
/// value c: the batch `r + f(v)<=c`, `r + f(v)>c`.
pub fn split_on_inequalities(ctx: &mut GenCtx) -> Vec<Candidate> {
    split_on(ctx, |values| {
        values
            .into_iter()
            .map(|c| vec![(Cmp::Le, c), (Cmp::Gt, c)])
            .collect()
    })
}

/// For each rule r, variable v and unary function f unused with v: one batch
/// of `r + f(v) ⊙ c` per list of `(⊙, c)` that `batches` makes from f's
/// observed values (empty batches are dropped).
fn split_on(
    ctx: &mut GenCtx,
    batches: impl Fn(Vec<f64>) -> Vec<Vec<(Cmp, f64)>>,
) -> Vec<Candidate> {
    let fs = unary_functions(ctx.data);
    let mut out = Vec::new();
    for (_, r) in ctx.rules() {
        for v in 0..r.nv as u32 {
            for &f in &fs {
                if uses(r, f, VarId(v)) {
                    continue;
                }
                let atom = Atom::new(f, [Term::var(VarId(v))]);
                for group in batches(values(ctx, f)) {
                    let add: Vec<RuleSpec> = group
                        .into_iter()
                        .filter_map(|(cmp, c)| {
                            with(
                                r,
                                vec![Literal::Cmp {
                                    atom: atom.clone(),
                                    cmp,
                                    value: Value(c),
                                }],
                            )
                        })
                        .collect();
                    if !add.is_empty() {
                        out.push(batch(add, None));
                    }
                }
            }
        }
    }
    out
}

/// Each context literal `f(args)=c` replaced by `<=c` and by `>=c`.
pub fn generalize_equality(ctx: &mut GenCtx) -> Vec<Candidate> {
    replace_each(ctx, |l| match l {
        Literal::Cmp {
            atom,
            cmp: Cmp::Eq,
            value,
        } => [Cmp::Le, Cmp::Ge]
            .into_iter()
            .map(|cmp| Literal::Cmp {
                atom: atom.clone(),
                cmp,
                value: *value,
            })
            .collect(),
        _ => Vec::new(),
    })
}

/// Each integer-valued context comparison `f(args) ⊙ c` with every other
/// observed value c'.
pub fn change_range(ctx: &mut GenCtx) -> Vec<Candidate> {
    replace_each(ctx, |l| match l {
        Literal::Cmp { atom, cmp, value } if value.as_int().is_some() => values(ctx, atom.symbol)
            .into_iter()
            .filter(|&c| Value(c) != *value)
            .map(|c| Literal::Cmp {
                atom: atom.clone(),
                cmp: *cmp,
                value: Value(c),
            })
            .collect(),
        _ => Vec::new(),
    })
}

/// One single-rule candidate per rule, context literal and literal that
/// `variants` makes from it, the context literal replaced by the variant.
fn replace_each(ctx: &GenCtx, variants: impl Fn(&Literal) -> Vec<Literal>) -> Vec<Candidate> {
    let mut out = Vec::new();
    for (_, r) in ctx.rules() {
        for (i, l) in r.rule.context.iter().enumerate() {
            for nl in variants(l) {
                if let Some(s) = replaced(r, i, nl) {
                    out.push(batch(vec![s], None));
                }
            }
        }
    }
    out
}

/// For `f(args) < / <= c`, add `f(args) >= c'` for each observed c' < c; for
/// `> / >= c`, add `f(args) <= c'` for each c' > c.
pub fn make_interval(ctx: &mut GenCtx) -> Vec<Candidate> {
    let mut out = Vec::new();
    for (_, r) in ctx.rules() {
        for l in &r.rule.context {
            if let Literal::Cmp { atom, cmp, value } = l {
                let (upper, new_cmp) = match cmp {
                    Cmp::Lt | Cmp::Le => (true, Cmp::Ge),
                    Cmp::Gt | Cmp::Ge => (false, Cmp::Le),
                    _ => continue,
                };
                for c in values(ctx, atom.symbol) {
                    let ok = if upper {
                        c < value.get()
                    } else {
                        c > value.get()
                    };
                    if !ok {
                        continue;
                    }
                    let nl = Literal::Cmp {
                        atom: atom.clone(),
                        cmp: new_cmp,
                        value: Value(c),
                    };
                    if let Some(s) = with(r, vec![nl]) {
                        out.push(batch(vec![s], None));
                    }
                }
            }
        }
    }
    out
}
