//! Rule coverage: which rules cover a (state, action) pair and which rule
//! explains it (docs/algorithm.md §3.3–§3.5).
//!
//! A rule covers `(s, a)` if `a` has the rule's action symbol, binding the
//! action variables to `a`'s arguments, and its context has a substitution
//! in `s` whose deictic references avoid `a`'s arguments (no other
//! injectivity). It covers *uniquely* when there is exactly one such
//! substitution. The rule that explains `(s, a)` is the unique non-default
//! rule that covers it uniquely; with zero or several, the default rule does.

use crate::canon;
use crate::rule::{Rule, RuleSet};
use relkin_engine::{
    GroundAtom, Literal, NegationMode, ObjectId, Query, StateView, SymbolStats, Term, VarId,
    Vocabulary,
};
use smallvec::SmallVec;
use std::borrow::Cow;

/// The rules covering a (state, action) pair.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct Cover {
    /// `(rule index, number of substitutions counted up to `[`COVER_CAP`]`)`
    /// for every rule of the action whose context matches at all.
    pub covering: Vec<(usize, usize)>,
    /// The rule that explains the pair under unique covering; `None` means the
    /// default rule.
    pub explained_by: Option<usize>,
}

/// Cap on the substitution counts reported by [`cover`].
pub const COVER_CAP: usize = 1000;

/// A rule compiled for matching: the context plus "dref ≠ action variable"
/// constraints, with the action variables bound before matching.
#[derive(Clone, Debug)]
pub struct RuleQuery {
    query: Query,
    /// Per action argument, its variable.
    action_vars: SmallVec<[VarId; 4]>,
    num_vars: usize,
    /// The context without function literals, when the function-literal gate (docs/algorithm.md §3.4) is on and
    /// the context has function literals.
    gate: Option<Query>,
}

impl RuleQuery {
    /// Compile `rule`'s context. With `gate`, function literals may filter
    /// but not make a deictic reference unique (the REF gate, docs/algorithm.md §3.4).
    /// Returns `None` for rules the matcher cannot compile (constants in the
    /// action, offsets in the context).
    pub fn new(rule: &Rule, gate: bool, stats: &dyn SymbolStats) -> Option<RuleQuery> {
        Self::from_parts(&rule.action.args, &rule.context, gate, stats)
    }

    /// Like [`RuleQuery::new`] from an action pattern's arguments and a context.
    pub fn from_parts(
        action: &[Term],
        context: &[Literal],
        gate: bool,
        stats: &dyn SymbolStats,
    ) -> Option<RuleQuery> {
        let mut action_vars: SmallVec<[VarId; 4]> = SmallVec::with_capacity(action.len());
        for t in action {
            action_vars.push(t.as_var()?);
        }
        let act_atom = relkin_engine::Atom::new(relkin_engine::SymbolId(0), action.iter().copied());
        let num_vars = canon::num_vars(&act_atom, context);
        let mut bound: SmallVec<[VarId; 4]> = action_vars.clone();
        bound.sort();
        bound.dedup();
        let with_distinct = |lits: &[Literal]| -> SmallVec<[Literal; 12]> {
            let mut out: SmallVec<[Literal; 12]> = lits.iter().cloned().collect();
            let mut drefs: SmallVec<[VarId; 8]> = SmallVec::new();
            for l in lits {
                for v in l.var_iter() {
                    if !bound.contains(&v) && !drefs.contains(&v) {
                        drefs.push(v);
                    }
                }
            }
            for &d in &drefs {
                for &a in &bound {
                    out.push(Literal::Distinct(Term::var(d), Term::var(a)));
                }
            }
            out
        };
        let query = Query::with_stats(
            &with_distinct(context),
            num_vars,
            &bound,
            NegationMode::Existential,
            stats,
        )
        .ok()?;
        let gate = if gate && context.iter().any(|l| l.is_function()) {
            let bin: Vec<Literal> = context
                .iter()
                .filter(|l| !l.is_function())
                .cloned()
                .collect();
            Some(
                Query::with_stats(
                    &with_distinct(&bin),
                    num_vars,
                    &bound,
                    NegationMode::Existential,
                    stats,
                )
                .ok()?,
            )
        } else {
            None
        };
        Some(RuleQuery {
            query,
            action_vars,
            num_vars,
            gate,
        })
    }

    /// Number of variables of a binding.
    pub fn num_vars(&self) -> usize {
        self.num_vars
    }

    /// A binding with the action variables bound to `action`'s arguments, or
    /// `None` if the action does not fit the pattern (wrong arity, a repeated
    /// variable meeting two objects).
    pub fn bind_action(&self, action: &GroundAtom) -> Option<Binding> {
        if action.args.len() != self.action_vars.len() {
            return None;
        }
        let mut b: Binding = smallvec::smallvec![ObjectId::NONE; self.num_vars];
        for (v, &o) in self.action_vars.iter().zip(&action.args) {
            let slot = &mut b[v.index()];
            if *slot == ObjectId::NONE {
                *slot = o;
            } else if *slot != o {
                return None;
            }
        }
        Some(b)
    }

    /// Call `f` with each admissible substitution until it returns `false`.
    /// Returns `false` if the action does not fit the pattern.
    pub fn for_each(
        &self,
        state: StateView<'_>,
        action: &GroundAtom,
        f: impl FnMut(&[ObjectId]) -> bool,
    ) -> bool {
        let Some(mut b) = self.bind_action(action) else {
            return false;
        };
        if let Some(g) = &self.gate {
            let mut b2 = b.clone();
            if g.count(state, &mut b2, 2) != 1 {
                return true;
            }
        }
        self.query.for_each(state, &mut b, f);
        true
    }

    /// Number of substitutions, counted up to `cap`.
    pub fn count(&self, state: StateView<'_>, action: &GroundAtom, cap: usize) -> usize {
        let mut n = 0;
        if cap == 0 {
            return 0;
        }
        self.for_each(state, action, |_| {
            n += 1;
            n < cap
        });
        n
    }

    /// The unique substitution, if there is exactly one.
    pub fn unique(&self, state: StateView<'_>, action: &GroundAtom) -> Option<Binding> {
        let mut n = 0;
        let mut out = Binding::new();
        self.for_each(state, action, |b| {
            n += 1;
            if n == 1 {
                out = Binding::from_slice(b);
            }
            n < 2
        });
        (n == 1).then_some(out)
    }
}

/// A substitution being built: up to eight variables stay on the stack (the
/// matcher fills it for every experience a rule is tried on).
pub type Binding = smallvec::SmallVec<[ObjectId; 8]>;

/// Symbol statistics that know nothing (every symbol expected once): the
/// matcher then orders literals by their shape only.
pub struct NoStats;
impl SymbolStats for NoStats {
    fn expected_count(&self, _: relkin_engine::SymbolId) -> f64 {
        1.0
    }
}

/// Which rules of `rules` cover `(state, action)`, and which explains it.
pub fn cover(_vocab: &Vocabulary, rules: &RuleSet, state: StateView, action: &GroundAtom) -> Cover {
    let mut out = Cover::default();
    let mut unique = Vec::new();
    for (i, r) in rules.rules_for(action.symbol) {
        let Some(q) = RuleQuery::new(r, false, &NoStats) else {
            continue;
        };
        let n = q.count(state, action, COVER_CAP);
        if n > 0 {
            out.covering.push((i, n));
        }
        if n == 1 {
            unique.push(i);
        }
    }
    if unique.len() == 1 {
        out.explained_by = Some(unique[0]);
    }
    out
}

/// The rule explaining `(state, action)` and its unique substitution.
pub fn explaining_rule(
    rules: &RuleSet,
    state: StateView,
    action: &GroundAtom,
) -> Option<(usize, Binding)> {
    explaining_rule_with(rules, state, action, |_, r| {
        RuleQuery::new(r, false, &NoStats).map(Cow::Owned)
    })
}

/// [`explaining_rule`] with the compiled query of rule `i` supplied by
/// `query` (e.g. from a cache; `None`: the rule never covers).
pub fn explaining_rule_with<'q>(
    rules: &RuleSet,
    state: StateView,
    action: &GroundAtom,
    mut query: impl FnMut(usize, &Rule) -> Option<Cow<'q, RuleQuery>>,
) -> Option<(usize, Binding)> {
    let mut found: Option<(usize, Binding)> = None;
    for (i, r) in rules.rules_for(action.symbol) {
        let Some(q) = query(i, r) else {
            continue;
        };
        if let Some(b) = q.unique(state, action) {
            if found.is_some() {
                return None;
            }
            found = Some((i, b));
        }
    }
    found
}
