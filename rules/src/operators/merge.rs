//! MergeRules (ours): replace two rules of the action by the rule whose
//! context is the intersection of theirs (literals common to both canonical
//! contexts, then literals whose deictic references lost their positive
//! literals dropped).

use super::{BatchMode, Candidate, GenCtx};
use crate::canon;
use crate::eval::RuleSpec;
use relkin_engine::Literal;

/// One candidate per pair of rules with a mergeable intersection.
pub fn merge_rules(ctx: &mut GenCtx) -> Vec<Candidate> {
    let mut out = Vec::new();
    let rules: Vec<_> = ctx.rules().collect();
    for (a, (ia, ra)) in rules.iter().enumerate() {
        for (ib, rb) in &rules[a + 1..] {
            if ra.rule.action != rb.rule.action {
                continue;
            }
            let mut common: Vec<Literal> = ra
                .rule
                .context
                .iter()
                .filter(|l| rb.rule.context.contains(l))
                .cloned()
                .collect();
            // Make admissible: drop literals over references that no longer
            // occur positively.
            loop {
                if canon::admissible(&ra.rule.action, &common) {
                    break;
                }
                let act: Vec<_> = ra.rule.action.vars().collect();
                let positive: Vec<_> = common
                    .iter()
                    .filter(|l| l.is_positive_pred())
                    .flat_map(|l| l.vars())
                    .chain(act.iter().copied())
                    .collect();
                let before = common.len();
                common.retain(|l| l.vars().iter().all(|v| positive.contains(v)));
                if common.len() == before {
                    break;
                }
            }
            let Some(spec) = RuleSpec::scratch(ra.rule.action.clone(), common) else {
                continue;
            };
            out.push(Candidate {
                remove: vec![*ia, *ib],
                add: vec![spec],
                reject_ambiguous: false,
                must_cover: None,
                mode: BatchMode::All,
                needs_outcome: None,
            });
        }
    }
    out
}
