//! Canonical rule forms, admissibility and small literal utilities
//! (docs/algorithm.md §3.1–§3.2, §8.6 "caches").

use crate::rule::Rule;
use relkin_engine::{Atom, Literal, Term, VarId};
use smallvec::SmallVec;
use std::cmp::Ordering;

/// The context group of a literal: positive predicates, then function
/// literals, then negated predicates (REF's ordering invariant).
pub fn group(l: &Literal) -> u8 {
    match l {
        Literal::Pred { positive: true, .. } => 0,
        Literal::Pred {
            positive: false, ..
        } => 2,
        Literal::Distinct(..) => 3,
        _ => 1,
    }
}

/// Sort a context by group, then literal order.
pub fn sort_context(ctx: &mut [Literal]) {
    ctx.sort_by(|a, b| (group(a), a).cmp(&(group(b), b)));
}

/// Number of variables of the action and context (one more than the highest id).
pub fn num_vars(action: &Atom, context: &[Literal]) -> usize {
    action
        .vars()
        .chain(context.iter().flat_map(|l| l.var_iter()))
        .map(|v| v.index() + 1)
        .max()
        .unwrap_or(0)
}

/// Do two literals contradict: same atom, different truth value / value?
pub fn contradicts(a: &Literal, b: &Literal) -> bool {
    match (a, b) {
        (
            Literal::Pred {
                atom: x,
                positive: p,
            },
            Literal::Pred {
                atom: y,
                positive: q,
            },
        ) => x == y && p != q,
        (
            Literal::Cmp {
                atom: x, value: u, ..
            },
            Literal::Cmp {
                atom: y, value: v, ..
            },
        ) => x == y && u != v,
        (Literal::Offset { atom: x, delta: u }, Literal::Offset { atom: y, delta: v }) => {
            x == y && u != v
        }
        (Literal::Cmp { atom: x, .. }, Literal::Offset { atom: y, .. })
        | (Literal::Offset { atom: x, .. }, Literal::Cmp { atom: y, .. }) => x == y,
        _ => false,
    }
}

/// Does literal `l` contradict some literal of `list`?
pub fn contradicts_any(l: &Literal, list: &[Literal]) -> bool {
    list.iter().any(|m| contradicts(l, m))
}

/// Is the rule admissible: action arguments are variables, every deictic
/// reference occurs in a positive predicate literal, the context holds no
/// offsets or inequality constraints?
pub fn admissible(action: &Atom, context: &[Literal]) -> bool {
    if !action.args.iter().all(|t| t.is_var()) {
        return false;
    }
    let nv = num_vars(action, context);
    let mut positive: SmallVec<[bool; 16]> = smallvec::smallvec![false; nv];
    for v in action.vars() {
        positive[v.index()] = true;
    }
    for l in context {
        match l {
            Literal::Offset { .. } | Literal::Distinct(..) => return false,
            Literal::Pred {
                positive: true,
                atom,
            } => {
                if !atom.args.iter().all(|t| t.is_var()) {
                    return false;
                }
                for v in atom.vars() {
                    positive[v.index()] = true;
                }
            }
            _ => {
                if let Some(a) = l.atom()
                    && !a.args.iter().all(|t| t.is_var())
                {
                    return false;
                }
            }
        }
    }
    context
        .iter()
        .all(|l| l.var_iter().all(|v| positive[v.index()]))
}

/// A renaming of variables (old index → new variable); rules have few
/// variables, so it stays on the stack.
pub type Renaming = SmallVec<[VarId; 8]>;

/// Canonical form of a rule's action and context: action variables keep their
/// numbers (`0..k` in argument order), deictic references are renumbered by
/// first occurrence in a context sorted with references anonymised, and the
/// context is sorted. Returns the context and the renaming `perm` (old
/// variable index → new variable).
pub fn canonicalize(action: &Atom, context: &[Literal]) -> (Vec<Literal>, Renaming) {
    let nv = num_vars(action, context);
    let mut is_act: SmallVec<[bool; 16]> = smallvec::smallvec![false; nv];
    for v in action.vars() {
        is_act[v.index()] = true;
    }
    let anon = |t: Term| match t.as_var() {
        Some(v) if !is_act[v.index()] => Term::var(VarId(u32::MAX >> 1)),
        _ => t,
    };
    // Sort by (group, literal with the references anonymised, literal),
    // comparing the anonymised forms without building them.
    let mut order: SmallVec<[u32; 16]> = (0..context.len() as u32).collect();
    order.sort_by(|&i, &j| {
        let (a, b) = (&context[i as usize], &context[j as usize]);
        group(a)
            .cmp(&group(b))
            .then_with(|| cmp_mapped(a, b, anon))
            .then_with(|| a.cmp(b))
    });
    let mut perm: SmallVec<[Option<VarId>; 16]> = smallvec::smallvec![None; nv];
    let mut next = 0u32;
    for v in action.vars() {
        perm[v.index()] = Some(v);
        next = next.max(v.0 + 1);
    }
    for &i in &order {
        for v in context[i as usize].var_iter() {
            if perm[v.index()].is_none() {
                perm[v.index()] = Some(VarId(next));
                next += 1;
            }
        }
    }
    let perm: Renaming = perm
        .into_iter()
        .enumerate()
        .map(|(i, p)| p.unwrap_or(VarId(i as u32)))
        .collect();
    let mut ctx: Vec<Literal> = context.iter().map(|l| rename(l, &perm)).collect();
    sort_context(&mut ctx);
    ctx.dedup();
    (ctx, perm)
}

/// `l.map_terms(f).cmp(&m.map_terms(f))` (the derived order of [`Literal`]:
/// variant, then fields in declaration order) without building the mapped
/// literals.
fn cmp_mapped(l: &Literal, m: &Literal, f: impl Fn(Term) -> Term) -> Ordering {
    fn variant(l: &Literal) -> u8 {
        match l {
            Literal::Pred { .. } => 0,
            Literal::Cmp { .. } => 1,
            Literal::AnyValue { .. } => 2,
            Literal::Offset { .. } => 3,
            Literal::Distinct(..) => 4,
        }
    }
    let atoms = |x: &Atom, y: &Atom| {
        x.symbol.cmp(&y.symbol).then_with(|| {
            x.args
                .iter()
                .map(|&t| f(t))
                .cmp(y.args.iter().map(|&t| f(t)))
        })
    };
    match (l, m) {
        (
            Literal::Pred {
                atom: x,
                positive: p,
            },
            Literal::Pred {
                atom: y,
                positive: q,
            },
        ) => atoms(x, y).then(p.cmp(q)),
        (
            Literal::Cmp {
                atom: x,
                cmp: c,
                value: u,
            },
            Literal::Cmp {
                atom: y,
                cmp: d,
                value: w,
            },
        ) => atoms(x, y).then(c.cmp(d)).then(u.cmp(w)),
        (Literal::AnyValue { atom: x }, Literal::AnyValue { atom: y }) => atoms(x, y),
        (Literal::Offset { atom: x, delta: u }, Literal::Offset { atom: y, delta: w }) => {
            atoms(x, y).then(u.cmp(w))
        }
        (Literal::Distinct(a, b), Literal::Distinct(c, d)) => {
            f(*a).cmp(&f(*c)).then_with(|| f(*b).cmp(&f(*d)))
        }
        _ => variant(l).cmp(&variant(m)),
    }
}

/// Rename the variables of a literal.
pub fn rename(l: &Literal, perm: &[VarId]) -> Literal {
    l.map_terms(|t| match t.as_var() {
        Some(v) if v.index() < perm.len() => Term::var(perm[v.index()]),
        _ => t,
    })
}

/// The canonical identity of a rule: action pattern plus canonical context.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct RuleKey {
    /// The action pattern.
    pub action: Atom,
    /// The canonical context.
    pub context: Vec<Literal>,
}

impl RuleKey {
    /// A 128-bit fingerprint of the key, used as the cache key.
    pub fn fingerprint(&self) -> u128 {
        crate::hash128::Fingerprinter::of(self)
    }

    /// The key of a rule (canonicalising its context).
    pub fn of(rule: &Rule) -> RuleKey {
        RuleKey {
            action: rule.action.clone(),
            context: canonicalize(&rule.action, &rule.context).0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use relkin_engine::SymbolId;

    fn v(i: u32) -> Term {
        Term::var(VarId(i))
    }

    /// The straightforward canonicalisation (anonymised literals built and
    /// sorted as tuples), the oracle of the differential test.
    fn canonicalize_reference(action: &Atom, context: &[Literal]) -> (Vec<Literal>, Renaming) {
        let nv = num_vars(action, context);
        let mut is_act = vec![false; nv];
        for v in action.vars() {
            is_act[v.index()] = true;
        }
        let anon = |l: &Literal| {
            l.map_terms(|t| match t.as_var() {
                Some(v) if !is_act[v.index()] => Term::var(VarId(u32::MAX >> 1)),
                _ => t,
            })
        };
        let mut keyed: Vec<(u8, Literal, &Literal)> =
            context.iter().map(|l| (group(l), anon(l), l)).collect();
        keyed.sort();
        let mut perm: Vec<Option<VarId>> = vec![None; nv];
        let mut next = 0u32;
        for v in action.vars() {
            perm[v.index()] = Some(v);
            next = next.max(v.0 + 1);
        }
        for (_, _, l) in &keyed {
            for v in l.var_iter() {
                if perm[v.index()].is_none() {
                    perm[v.index()] = Some(VarId(next));
                    next += 1;
                }
            }
        }
        let perm: Renaming = perm
            .into_iter()
            .enumerate()
            .map(|(i, p)| p.unwrap_or(VarId(i as u32)))
            .collect();
        let mut ctx: Vec<Literal> = context
            .iter()
            .map(|l| {
                l.map_terms(|t| match t.as_var() {
                    Some(v) => Term::var(perm[v.index()]),
                    None => t,
                })
            })
            .collect();
        sort_context(&mut ctx);
        ctx.dedup();
        (ctx, perm)
    }

    fn arb_term(nv: u32) -> impl Strategy<Value = Term> {
        prop_oneof![
            3 => (0..nv).prop_map(|v| Term::var(VarId(v))),
            1 => (0..3u32).prop_map(|o| Term::obj(relkin_engine::ObjectId(o))),
        ]
    }

    fn arb_literal(nv: u32) -> impl Strategy<Value = Literal> {
        let atom = || {
            (0..4u32, proptest::collection::vec(arb_term(nv), 0..4))
                .prop_map(|(s, args)| Atom::new(SymbolId(s), args))
        };
        prop_oneof![
            4 => (atom(), any::<bool>())
                .prop_map(|(atom, positive)| Literal::Pred { atom, positive }),
            1 => (atom(), 0..3i32).prop_map(|(atom, v)| Literal::Cmp {
                atom,
                cmp: relkin_engine::Cmp::Eq,
                value: relkin_engine::Value(v as f64),
            }),
            1 => atom().prop_map(|atom| Literal::AnyValue { atom }),
            1 => (atom(), -2..3i32).prop_map(|(atom, d)| Literal::Offset {
                atom,
                delta: relkin_engine::Value(d as f64),
            }),
            1 => (arb_term(nv), arb_term(nv)).prop_map(|(a, b)| Literal::Distinct(a, b)),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]
        /// The fast canonicalisation equals the straightforward one (context
        /// and renaming) on random contexts: every literal kind, repeated
        /// literals, objects among the arguments, 1–2 action variables.
        #[test]
        fn canonicalize_equals_reference(
            act in 1..3u32,
            ctx in proptest::collection::vec(arb_literal(6), 0..8),
        ) {
            let a = Atom::new(SymbolId(9), (0..act).map(|v| Term::var(VarId(v))));
            prop_assert_eq!(canonicalize(&a, &ctx), canonicalize_reference(&a, &ctx));
        }
    }

    #[test]
    fn canonical_form_ignores_dref_numbering_and_order() {
        let a = Atom::new(SymbolId(0), [v(0)]);
        let on = SymbolId(1);
        let red = SymbolId(2);
        let c1 = vec![
            Literal::pos(Atom::new(red, [v(2)])),
            Literal::pos(Atom::new(on, [v(0), v(2)])),
        ];
        let c2 = vec![
            Literal::pos(Atom::new(on, [v(0), v(1)])),
            Literal::pos(Atom::new(red, [v(1)])),
        ];
        assert_eq!(canonicalize(&a, &c1).0, canonicalize(&a, &c2).0);
        assert!(admissible(&a, &c1));
        let neg_only = vec![Literal::neg(Atom::new(on, [v(0), v(1)]))];
        assert!(!admissible(&a, &neg_only));
    }
}
