//! DropContextLiterals (exhaustive and approximative), DropReferences,
//! DropRules (docs/algorithm.md §7.4–§7.6).

use super::{BatchMode, Candidate, GenCtx};
use crate::eval::RuleSpec;
use rand::RngExt;
use relkin_engine::{Literal, Value};

fn dropped(
    ctx: &GenCtx,
    r: &crate::eval::RuleEval,
    skip: &dyn Fn(usize, &Literal) -> bool,
) -> Option<Candidate> {
    let _ = ctx;
    let context: Vec<Literal> = r
        .rule
        .context
        .iter()
        .enumerate()
        .filter(|(i, l)| !skip(*i, l))
        .map(|(_, l)| l.clone())
        .collect();
    let spec = RuleSpec::scratch(r.rule.action.clone(), context)?;
    Some(Candidate {
        remove: Vec::new(),
        add: vec![spec],
        reject_ambiguous: true,
        must_cover: None,
        mode: BatchMode::All,
        needs_outcome: None,
    })
}

/// Every rule without each one of its context literals.
pub fn drop_literals(ctx: &mut GenCtx) -> Vec<Candidate> {
    let mut out = Vec::new();
    for (_, r) in ctx.rules() {
        for i in 0..r.rule.context.len() {
            if let Some(c) = dropped(ctx, r, &|j, _| j == i) {
                out.push(c);
            }
        }
    }
    out
}

/// Up to five random single-literal drops (REF's approximative version,
/// with its bias towards dropping negated literals: a positive literal drawn
/// is put back up to three times in a row).
pub fn drop_literals_approx(ctx: &mut GenCtx) -> Vec<Candidate> {
    const PER_ROUND: usize = 5;
    let mut out = Vec::new();
    let mut redraws = 0;
    let mut usable: Vec<(usize, usize)> = Vec::new();
    for (i, r) in ctx.state.rules.iter().enumerate() {
        for j in 0..r.rule.context.len() {
            if !ctx.approx.used.contains(&(r.fp, j as u32)) {
                usable.push((i, j));
            }
        }
    }
    while out.len() < PER_ROUND && !usable.is_empty() {
        let k = ctx.rng.random_range(0..usable.len());
        let (i, j) = usable[k];
        let r = ctx.state.rules[i].clone();
        let positive = match &r.rule.context[j] {
            Literal::Pred { positive, .. } => *positive,
            Literal::Cmp { value, .. } => *value > Value(0.0),
            _ => false,
        };
        if positive && redraws < 3 {
            redraws += 1;
            continue;
        }
        redraws = 0;
        usable.swap_remove(k);
        ctx.approx.used.insert((r.fp, j as u32));
        if let Some(c) = dropped(ctx, &r, &|x, _| x == j) {
            out.push(c);
        }
    }
    out
}

/// Every rule without all literals mentioning each of its deictic references.
pub fn drop_references(ctx: &mut GenCtx) -> Vec<Candidate> {
    let mut out = Vec::new();
    for (_, r) in ctx.rules() {
        for d in r.rule.deictic_vars() {
            if let Some(c) = dropped(ctx, r, &|_, l| l.var_iter().any(|v| v == d)) {
                out.push(c);
            }
        }
    }
    out
}

/// The rule set without each rule.
pub fn drop_rules(ctx: &mut GenCtx) -> Vec<Candidate> {
    ctx.rules()
        .map(|(i, _)| Candidate {
            remove: vec![i],
            add: Vec::new(),
            reject_ambiguous: false,
            must_cover: None,
            mode: BatchMode::All,
            needs_outcome: None,
        })
        .collect()
}
