//! AddLiterals and AddReferences (docs/algorithm.md §7.7–§7.8).

use super::{Candidate, GenCtx, absent_positive, restriction_literals, worth_adding};
use crate::eval::RuleSpec;

/// Every rule plus each absent binary literal over its variables, in both
/// polarities.
pub fn add_literals(ctx: &mut GenCtx) -> Vec<Candidate> {
    let mut out = Vec::new();
    for (_, r) in ctx.rules() {
        for l in absent_positive(ctx.data, r) {
            let neg = l.negation().expect("predicate");
            if !worth_adding(ctx.data, r, &l) {
                continue;
            }
            for lit in [l, neg] {
                if let Some(spec) = RuleSpec::refine(r, vec![lit]) {
                    out.push(Candidate::one(spec));
                }
            }
        }
    }
    out
}

/// Every rule plus each restriction literal on a fresh deictic reference.
pub fn add_references(ctx: &mut GenCtx) -> Vec<Candidate> {
    let mut out = Vec::new();
    for (_, r) in ctx.rules() {
        for l in restriction_literals(ctx.data, r) {
            if let Some(spec) = RuleSpec::refine(r, vec![l]) {
                out.push(Candidate::one(spec));
            }
        }
    }
    out
}
