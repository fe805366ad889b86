//! Evaluation of the non-recursive units against a level's indexed state.

use super::budget::{Budget, Exhausted};
use super::plan::{AggOp, Check, Eval, Kind, Rule};
use super::workspace::Scratch;
use crate::ids::{ObjectId, SymbolId};
use crate::literal::{Atom, Fact, Term};
use crate::matcher::Query;
use crate::state::StateView;
use crate::value::Value;
use hashbrown::HashSet;
use smallvec::SmallVec;

/// Call `f` with every tuple of `k` indices into `0..n` in lexicographic
/// order (only pairwise distinct ones if `distinct`), until it returns
/// `false`.
fn for_each_tuple(n: usize, k: usize, distinct: bool, mut f: impl FnMut(&[usize]) -> bool) {
    if k == 0 {
        f(&[]);
        return;
    }
    if n == 0 || (distinct && k > n) {
        return;
    }
    let mut idx: SmallVec<[usize; 8]> = SmallVec::from_elem(0, k);
    loop {
        if (!distinct || idx.iter().enumerate().all(|(i, a)| !idx[..i].contains(a))) && !f(&idx) {
            return;
        }
        let mut i = k;
        loop {
            if i == 0 {
                return;
            }
            i -= 1;
            idx[i] += 1;
            if idx[i] < n {
                break;
            }
            idx[i] = 0;
        }
    }
}

/// Position of an object in the sorted object list of a state.
#[inline]
fn position(objs: &[ObjectId], o: ObjectId) -> Option<usize> {
    objs.binary_search(&o).ok()
}

/// Dense index of the own variables `own` of a solution (`None` if an object
/// is not in C, which cannot happen for solutions of state queries).
#[inline]
fn dense_index(objs: &[ObjectId], own: &[usize], b: &[ObjectId]) -> Option<usize> {
    let mut idx = 0;
    for &v in own {
        idx = idx * objs.len() + position(objs, b[v])?;
    }
    Some(idx)
}

fn ground(p: &[Term], b: &[ObjectId]) -> SmallVec<[ObjectId; 4]> {
    p.iter()
        .map(|t| match t.as_var() {
            Some(v) => b[v.index()],
            None => t.as_obj().unwrap_or(ObjectId::NONE),
        })
        .collect()
}

/// Run one rule's query `q` and push the facts of its solutions to `out`,
/// within `budget`.
pub(super) fn run_rule(
    rule: &Rule,
    q: &Query,
    view: StateView<'_>,
    binding: &mut [ObjectId],
    budget: &mut Budget,
    out: &mut Vec<Fact>,
) -> Result<(), Exhausted> {
    let objs = view.objects();
    let (head, arity) = (rule.head, rule.arity);
    let mut result = Ok(());
    q.for_each(view, binding, |b| {
        // One step for the solution, and the facts it gives.
        if budget
            .spend_facts(objs.len(), rule.unbound_own.len(), arity)
            .is_err()
            || !budget.spend(1)
        {
            result = Err(Exhausted);
            return false;
        }
        if rule.unbound_own.is_empty() {
            out.push(Fact::pred(head, b[..arity].iter().copied()));
        } else {
            let mut args: SmallVec<[ObjectId; 3]> = b[..arity].iter().copied().collect();
            for_each_tuple(objs.len(), rule.unbound_own.len(), false, |t| {
                for (&v, &i) in rule.unbound_own.iter().zip(t) {
                    args[v] = objs[i];
                }
                out.push(Fact::pred(head, args.iter().copied()));
                true
            });
        }
        true
    });
    result
}

impl Eval {
    /// Evaluate into `out`, within `budget`.
    pub(super) fn eval(
        &self,
        view: StateView<'_>,
        previous: Option<StateView<'_>>,
        scratch: &mut Scratch,
        budget: &mut Budget,
        out: &mut Vec<Fact>,
    ) -> Result<(), Exhausted> {
        let objs = view.objects();
        let n = objs.len();
        let head = self.head;
        // Set when the budget runs out inside a matcher callback.
        let mut over = false;
        match &self.kind {
            Kind::Rules(rules) => {
                for r in rules {
                    run_rule(r, &r.query, view, scratch.binding(&r.query), budget, out)?;
                }
            }
            Kind::Universal { checks, has_free } => {
                if n == 0 && *has_free {
                    // ∀ over no objects: only the 0-ary symbol exists, and it holds.
                    if self.arity == 0 {
                        out.push(Fact::pred(head, []));
                    }
                    return Ok(());
                }
                budget.spend_tuples(n, self.arity)?;
                let nv = checks.first().map_or(self.arity, |(q, _)| q.num_vars());
                scratch.binding.clear();
                scratch.binding.resize(nv, ObjectId::NONE);
                let b = &mut scratch.binding;
                for_each_tuple(n, self.arity, true, |t| {
                    for (j, &i) in t.iter().enumerate() {
                        b[j] = objs[i];
                    }
                    // One step per check (a query).
                    over |= !budget.spend(checks.len() as u64);
                    let ok = !over
                        && checks.iter().all(|(q, c)| match *c {
                            Check::NoneHolds => !q.exists(view, b),
                            Check::AllHold { free } => {
                                let need = n.checked_pow(free).unwrap_or(usize::MAX);
                                // Counting up to `need` solutions.
                                over |= !budget.spend(need as u64);
                                !over && q.count(view, b, need.saturating_add(1)) == need
                            }
                        });
                    if ok {
                        out.push(Fact::pred(head, b[..t.len()].iter().copied()));
                    }
                    !over
                });
                if over {
                    return Err(Exhausted);
                }
            }
            Kind::Closure { base } => {
                let t = view.tuples(*base, 2);
                if t.is_empty() {
                    return Ok(());
                }
                let seen = &mut scratch.seen;
                seen.clear();
                seen.resize(n, usize::MAX);
                let stack = &mut scratch.stack;
                for (xi, &x) in objs.iter().enumerate() {
                    let first = t.with_first(x);
                    if first.is_empty() {
                        continue;
                    }
                    stack.clear();
                    stack.extend(first.map(|i| t.get(i)[1]));
                    while let Some(y) = stack.pop() {
                        // A step, and perhaps a fact of 2 arguments.
                        if !budget.spend(3) {
                            return Err(Exhausted);
                        }
                        let Some(yi) = position(objs, y) else {
                            continue;
                        };
                        if seen[yi] == xi {
                            continue;
                        }
                        seen[yi] = xi;
                        out.push(Fact::pred(head, [x, y]));
                        stack.extend(t.with_first(y).map(|i| t.get(i)[1]));
                    }
                }
            }
            Kind::Count(p) => {
                // Every tuple of C^arity gets a value; the own variables the
                // body mentions are among them.
                budget.spend_tuples(n, self.arity)?;
                let size = n.pow(p.own.len() as u32);
                let mut counts = std::mem::take(&mut scratch.counts);
                counts.clear();
                counts.resize(size, 0);
                p.query.for_each(view, scratch.binding(&p.query), |b| {
                    if let Some(i) = dense_index(objs, &p.own, b) {
                        counts[i] += 1;
                    }
                    over |= !budget.spend(1);
                    !over
                });
                if over {
                    return Err(Exhausted);
                }
                emit_all(objs, self.arity, &p.own, head, out, |i| {
                    Value(counts[i] as f64)
                });
                scratch.counts = counts;
            }
            Kind::Reward { value, body } => {
                budget.spend_tuples(n, self.arity)?;
                let size = n.pow(body.own.len() as u32);
                let mut holds = std::mem::take(&mut scratch.holds);
                holds.clear();
                holds.resize(size, false);
                body.query
                    .for_each(view, scratch.binding(&body.query), |b| {
                        if let Some(i) = dense_index(objs, &body.own, b) {
                            holds[i] = true;
                        }
                        over |= !budget.spend(1);
                        !over
                    });
                if over {
                    return Err(Exhausted);
                }
                let value = *value;
                emit_all(objs, self.arity, &body.own, head, out, |i| {
                    if holds[i] { value } else { Value(0.0) }
                });
                scratch.holds = holds;
            }
            Kind::Aggregate {
                base,
                base_arity,
                op,
            } => {
                let t = view.tuples(*base, *base_arity);
                if !budget.spend(t.len() as u64) {
                    return Err(Exhausted);
                }
                let vals = (0..t.len()).map(|i| t.value(i).0);
                let v = match op {
                    AggOp::Sum => Some(vals.sum::<f64>()),
                    AggOp::Avg => (!t.is_empty()).then(|| vals.sum::<f64>() / t.len() as f64),
                    AggOp::Max => vals.reduce(f64::max),
                };
                if let Some(v) = v {
                    out.push(Fact::func(head, [], Value(v)));
                }
            }
            Kind::Difference {
                query,
                first,
                second,
            } => {
                let mut seen: HashSet<SmallVec<[ObjectId; 3]>> = HashSet::new();
                let arity = self.arity;
                query.for_each(view, scratch.binding(query), |b| {
                    // The solution, and perhaps a fact.
                    over |= !budget.spend(1) || budget.spend_facts(1, 1, arity).is_err();
                    if over {
                        return false;
                    }
                    let args: SmallVec<[ObjectId; 3]> = b[..arity].iter().copied().collect();
                    // The first substitution for an argument tuple wins.
                    if !seen.contains(&args) {
                        // Undefined values count as 0.
                        let f = |a: &Atom| {
                            view.value(a.symbol, &ground(&a.args, b))
                                .map_or(0.0, |v| v.0)
                        };
                        let d = f(second) - f(first);
                        out.push(Fact::func(head, args.iter().copied(), Value(d)));
                        seen.insert(args);
                    }
                    true
                });
                if over {
                    return Err(Exhausted);
                }
            }
            Kind::Change { base } => {
                let t = view.tuples(*base, self.arity);
                budget.spend_facts(t.len(), 1, self.arity)?;
                for i in 0..t.len() {
                    let args = t.get(i);
                    let v = match previous.and_then(|p| p.value(*base, args)) {
                        Some(p) => t.value(i).0 - p.0,
                        None => 0.0,
                    };
                    out.push(Fact::func(head, args.iter().copied(), Value(v)));
                }
            }
        }
        Ok(())
    }
}

/// Emit `head(t) = value(dense index of t's own components)` for every
/// `t ∈ C^arity`, in sorted order.
fn emit_all(
    objs: &[ObjectId],
    arity: usize,
    own: &[usize],
    head: SymbolId,
    out: &mut Vec<Fact>,
    value: impl Fn(usize) -> Value,
) {
    let n = objs.len();
    for_each_tuple(n, arity, false, |t| {
        let idx = own.iter().fold(0, |acc, &v| acc * n + t[v]);
        out.push(Fact::func(head, t.iter().map(|&i| objs[i]), value(idx)));
        true
    });
}
