//! MergeRules (ours): replace two rules of the action by the rule whose
//! context is the intersection of theirs (literals common to both canonical
//! contexts, then literals whose deictic references lost their positive
//! literals dropped).

use super::{BatchMode, Candidate, GenCtx};
use crate::canon;
use crate::eval::RuleEval;
use crate::eval::RuleSpec;
use crate::ids::RuleIdx;
use relkin_engine::Literal;

/// The merged rule of two rules of the action (`None` if the actions differ
/// or the intersection is not admissible).
pub fn merged(ra: &RuleEval, rb: &RuleEval) -> Option<RuleSpec> {
    if ra.rule.action != rb.rule.action {
        return None;
    }
    let mut common: Vec<Literal> = ra
        .rule
        .context
        .iter()
        .filter(|l| rb.rule.context.contains(l))
        .cloned()
        .collect();
    // Make admissible: drop literals over references that no longer occur
    // positively.
    loop {
        if canon::admissible(&ra.rule.action, &common) {
            break;
        }
        let act: Vec<_> = ra.rule.action.vars().collect();
        let positive: Vec<_> = common
            .iter()
            .filter(|l| l.is_positive_pred())
            .flat_map(|l| l.var_iter())
            .chain(act.iter().copied())
            .collect();
        let before = common.len();
        common.retain(|l| l.var_iter().all(|v| positive.contains(&v)));
        if common.len() == before {
            break;
        }
    }
    RuleSpec::scratch(ra.rule.action.clone(), common)
}

/// The candidate replacing rules `ia` and `ib` by `spec`.
pub fn merge_candidate(ia: RuleIdx, ib: RuleIdx, spec: RuleSpec) -> Candidate {
    Candidate {
        remove: vec![ia, ib],
        add: vec![spec],
        reject_ambiguous: false,
        must_cover: None,
        mode: BatchMode::All,
        needs_outcome: None,
    }
}

/// One candidate per pair of rules with a mergeable intersection.
pub fn merge_rules(ctx: &mut GenCtx) -> Vec<Candidate> {
    let mut out = Vec::new();
    let rules: Vec<_> = ctx.rules().collect();
    for (a, (ia, ra)) in rules.iter().enumerate() {
        for (ib, rb) in &rules[a + 1..] {
            if let Some(spec) = merged(ra, rb) {
                out.push(merge_candidate(*ia, *ib, spec));
            }
        }
    }
    out
}
