//! Semi-naive evaluation of recursive components.

use super::budget::{Budget, Exhausted};
use super::eval::run_rule;
use super::plan::Rule;
use super::workspace::Scratch;
use crate::ids::SymbolId;
use crate::literal::{Fact, GroundAtom};
use crate::state::{StateError, StatePool, StateView};
use hashbrown::HashSet;

/// Evaluate a recursive component semi-naively on top of `base` (the sorted
/// facts of the level, indexed in `view`), within `budget` (the outer error
/// is one of building a round's state, the inner one running out of steps).
pub(super) fn eval_fixpoint(
    rules: &[Rule],
    shadow_base: usize,
    base: &[Fact],
    view: StateView<'_>,
    scratch: &mut Scratch,
    budget: &mut Budget,
    out: &mut Vec<Fact>,
) -> Result<Result<(), Exhausted>, StateError> {
    let mut known: HashSet<GroundAtom> = HashSet::new();
    let mut total: Vec<Fact> = Vec::new();
    let mut cands = std::mem::take(&mut scratch.candidates);
    cands.clear();
    // Round 0: the rules that do not read the component.
    for r in rules.iter().filter(|r| r.deltas.is_empty()) {
        let b = scratch.binding(&r.query);
        if let Err(e) = run_rule(r, &r.query, view, b, budget, &mut cands) {
            return Ok(Err(e));
        }
    }
    let mut delta = take_new(&mut cands, &mut known, &mut total);
    while !delta.is_empty() {
        // Building the round's state.
        if !budget.spend((base.len() + total.len() + delta.len()) as u64) {
            return Ok(Err(Exhausted));
        }
        let mut facts: Vec<Fact> = Vec::with_capacity(base.len() + total.len() + delta.len());
        facts.extend_from_slice(base);
        facts.extend_from_slice(&total);
        facts.extend(delta.iter().map(|f| Fact {
            atom: GroundAtom {
                symbol: SymbolId::from(shadow_base + f.atom.symbol.index()),
                args: f.atom.args.clone(),
            },
            value: f.value,
        }));
        facts.sort_unstable();
        let mut pool = StatePool::new();
        let id = pool.push_sorted(&facts)?;
        let round = pool.view(id);
        for r in rules {
            for dq in &r.deltas {
                let b = scratch.binding(dq);
                if let Err(e) = run_rule(r, dq, round, b, budget, &mut cands) {
                    return Ok(Err(e));
                }
            }
        }
        delta = take_new(&mut cands, &mut known, &mut total);
    }
    scratch.candidates = cands;
    out.append(&mut total);
    Ok(Ok(()))
}

/// Move the candidates not derived before into `total`; returns them.
fn take_new(
    cands: &mut Vec<Fact>,
    known: &mut HashSet<GroundAtom>,
    total: &mut Vec<Fact>,
) -> Vec<Fact> {
    let mut new = Vec::new();
    for f in cands.drain(..) {
        if !known.contains(&f.atom) {
            known.insert(f.atom.clone());
            new.push(f);
        }
    }
    total.extend(new.iter().cloned());
    new
}
