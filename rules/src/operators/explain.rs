//! ExplainExperiences (docs/algorithm.md §7.3).

use super::{Candidate, GenCtx};
use crate::canon;
use crate::data::ActionData;
use crate::eval::RuleSpec;
use crate::ids::ExpId;
use hashbrown::HashSet;
use relkin_engine::{Atom, Cmp, Literal, NegationMode, ObjectId, Query, SymbolKind, Term, VarId};

/// The over-fitted rule REF builds for experience `e`: action pattern,
/// deictic references for the changed objects (fewer than 6), every true
/// literal over the mapped objects and every true negated binary literal
/// over them. Falls back to the empty context when the references are not
/// unique or not admissible. Negated literals that hold in every pre-state of
/// the action whatever the binding are left out.
pub fn explain_rule(data: &ActionData, e: ExpId) -> Option<RuleSpec> {
    let vocab = data.vocab;
    let action = data.action_of(e);
    let state = data.pre(e);
    let mut objs: Vec<ObjectId> = Vec::new();
    let mut args = Vec::new();
    for &o in &action.args {
        let v = match objs.iter().position(|&p| p == o) {
            Some(v) => v,
            None => {
                objs.push(o);
                objs.len() - 1
            }
        };
        args.push(Term::var(VarId(v as u32)));
    }
    let pattern = Atom::new(action.symbol, args);
    let n_action = objs.len();
    let changed = &data.set.get(data.exp(e).index).change.objects;
    if changed.len() < 6 {
        for &o in changed {
            if !objs.contains(&o) {
                objs.push(o);
            }
        }
    }
    let var_of = |o: ObjectId| {
        objs.iter()
            .position(|&p| p == o)
            .map(|v| Term::var(VarId(v as u32)))
    };
    let mut ctx: Vec<Literal> = Vec::new();
    for f in state.facts() {
        let s = f.atom.symbol;
        if s.index() >= vocab.num_symbols() {
            continue;
        }
        let sym = vocab.symbol(s);
        if sym.kind == SymbolKind::Action || data.is_aggregate(s) {
            continue;
        }
        let Some(targs) = f
            .atom
            .args
            .iter()
            .map(|&o| var_of(o))
            .collect::<Option<Vec<Term>>>()
        else {
            continue;
        };
        let atom = Atom::new(s, targs);
        if sym.is_function() {
            ctx.push(Literal::Cmp {
                atom,
                cmp: Cmp::Eq,
                value: f.value,
            });
        } else {
            ctx.push(Literal::pos(atom));
        }
    }
    let vars: Vec<Term> = (0..objs.len() as u32)
        .map(|i| Term::var(VarId(i)))
        .collect();
    for &s in &data.predicates {
        if data.is_aggregate(s) {
            continue;
        }
        let arity = vocab.symbol(s).arity as usize;
        for t in super::tuples(&vars, arity) {
            // Negations that hold in every pre-state under every binding
            // (the atom never occurs, or needs a repeated object that never
            // occurs) change no coverage: left out (REF would drop them one by
            // one, each step gaining α).
            let repeated = (0..t.len()).any(|p| t[p + 1..].contains(&t[p]));
            if !data.in_pre[s.index()] || (repeated && !data.reflexive[s.index()]) {
                continue;
            }
            let ground: Vec<ObjectId> = t
                .iter()
                .map(|x| objs[x.as_var().expect("var").index()])
                .collect();
            if !state.contains(s, &ground) {
                ctx.push(Literal::neg(Atom::new(s, t)));
            }
        }
    }
    canon::sort_context(&mut ctx);
    let empty = || RuleSpec::scratch(pattern.clone(), Vec::new());
    if objs.len() > n_action {
        // Uniqueness of the references (universal negation, no dref ≠ action
        // filter), and admissibility.
        let nv = objs.len();
        let bound: Vec<VarId> = (0..n_action as u32).map(VarId).collect();
        let unique = |lits: &[Literal]| -> bool {
            let Ok(q) = Query::with_stats(lits, nv, &bound, NegationMode::Universal, &data.stats)
            else {
                return false;
            };
            let mut b = q.new_binding();
            for (v, &o) in objs[..n_action].iter().enumerate() {
                b[v] = o;
            }
            q.count(state, &mut b, 2) == 1
        };
        if ctx.iter().any(|l| l.is_function()) {
            let bin: Vec<Literal> = ctx.iter().filter(|l| !l.is_function()).cloned().collect();
            if !unique(&bin) {
                return empty();
            }
        }
        if !unique(&ctx) || !canon::admissible(&pattern, &ctx) {
            return empty();
        }
    }
    RuleSpec::scratch(pattern.clone(), ctx).or_else(empty)
}

/// One candidate per unexplained experience (in incremental mode: per new
/// unexplained experience), identical rules once.
pub fn explain(ctx: &mut GenCtx) -> Vec<Candidate> {
    explain_using(ctx, &mut |data, e| explain_rule(data, e))
}

/// [`explain`] with the over-fitted rule of an experience given by `rule_of`
/// (which must agree with [`explain_rule`]; the search memoises it).
pub fn explain_using(
    ctx: &mut GenCtx,
    rule_of: &mut dyn FnMut(&ActionData, ExpId) -> Option<RuleSpec>,
) -> Vec<Candidate> {
    let mut out = Vec::new();
    let mut seen = HashSet::new();
    let uncovered: Vec<ExpId> = ctx.state.uncovered().collect();
    for e in uncovered {
        if let Some(only) = ctx.explain_only
            && !only[e.index()]
        {
            continue;
        }
        let Some(spec) = rule_of(ctx.data, e) else {
            continue;
        };
        if !seen.insert(spec.fp) {
            continue;
        }
        let mut c = Candidate::one(spec);
        c.must_cover = Some(e);
        out.push(c);
        if ctx.explain_limit > 0 && out.len() >= ctx.explain_limit {
            break;
        }
    }
    out
}
