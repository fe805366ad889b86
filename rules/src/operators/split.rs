//! SplitOnLiterals and SplitOnLiteralConjunctions (docs/algorithm.md §7.9–§7.10, §7.14),
//! and our SplitOnLiteralPartitions.

use super::{
    BatchMode, Candidate, GenCtx, absent_positive, restriction_literals, truth, worth_adding,
};
use crate::eval::RuleSpec;
use relkin_engine::{Literal, VarId};

/// Every rule split on each absent positive literal L (and each restriction
/// literal): the batch `r + L`, `r + ¬L` (the negation only when L has no
/// fresh variable).
pub fn split_on_literals(ctx: &mut GenCtx) -> Vec<Candidate> {
    let mut out = Vec::new();
    for (_, r) in ctx.rules() {
        let fresh = VarId(r.nv as u32);
        let mut lits = absent_positive(ctx.data, r);
        lits.extend(restriction_literals(ctx.data, r));
        for l in lits {
            if !worth_adding(ctx.data, r, &l) {
                continue;
            }
            let mut add = Vec::new();
            if let Some(s) = RuleSpec::refine(r, vec![l.clone()]) {
                add.push(s);
            }
            if !l.var_iter().any(|v| v == fresh)
                && let Some(s) = RuleSpec::refine(r, vec![l.negation().expect("predicate")])
            {
                add.push(s);
            }
            if !add.is_empty() {
                out.push(Candidate::batch(add, BatchMode::All));
            }
        }
    }
    out
}

/// Every rule split three ways on each pair of unary literals (L1, L2) with
/// different symbols and the same argument: `r + {L1, L2}`, `r + {L1, ¬L2}`,
/// `r + {¬L1, L2}`; a rule is kept if it covers experiences none of the
/// earlier kept ones covers, and a pair yields a candidate if two are kept.
pub fn split_on_conjunctions(ctx: &mut GenCtx) -> Vec<Candidate> {
    let mut out = Vec::new();
    for (_, r) in ctx.rules() {
        let mut lits = absent_positive(ctx.data, r);
        lits.extend(restriction_literals(ctx.data, r));
        let unary: Vec<&Literal> = lits
            .iter()
            .filter(|l| l.atom().is_some_and(|a| a.args.len() == 1))
            .collect();
        let truths: Vec<_> = unary.iter().map(|l| truth(ctx.data, r, l)).collect();
        for (i1, l1) in unary.iter().enumerate() {
            for (i2, l2) in unary[..i1].iter().enumerate() {
                let (a1, a2) = (l1.atom().expect("atom"), l2.atom().expect("atom"));
                if a1.symbol == a2.symbol || a1.args != a2.args {
                    continue;
                }
                if let (Some(t1), Some(t2)) = (&truths[i1], &truths[i2]) {
                    // Coverage of the three conjunctions, by counting.
                    let n = t1.len();
                    let both = t1.and_count(t2);
                    let (c1, c2) = (t1.count(), t2.count());
                    let nonzero = [both, c1 - both, c2 - both]
                        .iter()
                        .filter(|&&k| k > 0)
                        .count();
                    if nonzero < 2 || (both == n) {
                        continue;
                    }
                }
                let n1 = l1.negation().expect("predicate");
                let n2 = l2.negation().expect("predicate");
                let mut combos = vec![vec![(*l1).clone(), (*l2).clone()]];
                // A negated literal's fresh variable must be bound by its partner
                // (both share the argument, so the partner binds it).
                combos.push(vec![(*l1).clone(), n2]);
                combos.push(vec![n1, (*l2).clone()]);
                let add: Vec<RuleSpec> = combos
                    .into_iter()
                    .filter_map(|c| RuleSpec::refine(r, c))
                    .collect();
                if add.len() >= 2 {
                    out.push(Candidate::batch(add, BatchMode::DisjointAtLeastTwo));
                }
            }
        }
    }
    out
}

/// SplitOnLiteralPartitions (ours): every rule split three ways on a pair of
/// unary literals without fresh variables, as a partition of its coverage:
/// `r + ¬L1`, `r + {L1, L2}`, `r + {L1, ¬L2}` (L1 and L2 of either polarity).
///
/// This is two SplitOnLiterals steps taken at once. It exists for the local
/// optimum where the first step alone loses: a rule lumping a discovery
/// (ρ = +1, `key(X), ¬isRevolute(X)`) with repeats on the open joint
/// (`key(X), isRevolute(X)`) and no-ops (`¬key(X)`) scores better under the
/// task-sensitive variance term than either two-way split, because each
/// split leaves one rule with a larger share of mixed rewards; only the
/// three-way split separates them (measured on the furniture data of
/// seed 3: −7.149 lumped, −0.0009 split). SplitOnLiteralConjunctions leaves
/// the `¬L1, ¬L2` quarter to the default rule, which punishes it.
/// Only rules with a *mixed* outcome are split (one whose experiences have
/// different first rewards: what the partition is for); candidates whose
/// three parts are not all non-empty are skipped by counting (they are
/// single splits).
pub fn split_on_partitions(ctx: &mut GenCtx) -> Vec<Candidate> {
    let mut out = Vec::new();
    for (_, r) in ctx.rules() {
        if !mixed_outcome(ctx.data, r) {
            continue;
        }
        let lits: Vec<Literal> = absent_positive(ctx.data, r)
            .into_iter()
            .filter(|l| l.atom().is_some_and(|a| a.args.len() == 1))
            .collect();
        let truths: Vec<_> = lits.iter().map(|l| truth(ctx.data, r, l)).collect();
        // Per literal, where it holds and where it does not.
        let sides: Vec<Option<[crate::bits::Bits; 2]>> = truths
            .iter()
            .map(|t| t.as_ref().map(|t| [t.clone(), t.not()]))
            .collect();
        for (i1, l1) in lits.iter().enumerate() {
            for (i2, l2) in lits.iter().enumerate() {
                if i1 == i2 {
                    continue;
                }
                for (k, outer) in [l1.clone(), l1.negation().expect("predicate")]
                    .into_iter()
                    .enumerate()
                {
                    if let (Some(s1), Some(t2)) = (&sides[i1], &truths[i2]) {
                        let side = &s1[k];
                        let (n_side, with) = (side.count(), side.and_count(t2));
                        if n_side == 0 || n_side == side.len() || with == 0 || with == n_side {
                            continue;
                        }
                    }
                    let inner_neg = l2.negation().expect("predicate");
                    let other = outer.negation().expect("predicate");
                    let add: Vec<RuleSpec> = [
                        vec![other],
                        vec![outer.clone(), l2.clone()],
                        vec![outer, inner_neg],
                    ]
                    .into_iter()
                    .filter_map(|c| RuleSpec::refine(r, c))
                    .collect();
                    if add.len() == 3 {
                        out.push(Candidate::batch(add, BatchMode::All));
                    }
                }
            }
        }
    }
    out
}

/// Does some non-noise outcome of `r` explain experiences with different
/// first rewards?
fn mixed_outcome(data: &crate::data::ActionData, r: &crate::eval::RuleEval) -> bool {
    r.learned.rows.iter().any(|row| {
        let mut rewards = row.ones().map(|i| {
            data.exp(r.covered[i])
                .rewards
                .first()
                .copied()
                .unwrap_or(0.0)
        });
        let Some(first) = rewards.next() else {
            return false;
        };
        rewards.any(|x| (x - first).abs() > 1e-9)
    })
}
