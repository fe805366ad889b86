//! A rule set read as a planning model: the ground actions of a state, the
//! rule that explains each (relkin-rules' unique covering rule), its outcome
//! distribution under the [`Semantics`], and successor states with their
//! derived predicates recomputed.

use crate::error::PlanError;
use crate::reward::Reward;
use crate::semantics::{NoiseModel, Semantics};
use relkin_engine::io::Goal;
use relkin_engine::{
    Deriver, Fact, GroundAtom, NegationMode, ObjectId, Query, State, StateView, Symbol, SymbolId,
    SymbolKind, VarId, Vocabulary,
};
use relkin_rules::coverage::{NoStats, RuleQuery, explaining_rule_with};
use relkin_rules::model::successor;
use relkin_rules::{Rule, RuleSet};
use std::borrow::Cow;
use std::collections::BTreeSet;
use std::fmt;

/// One step of a plan: a ground action, or waiting (no change, no outcome
/// reward; the reference demo's `doNothing()`).
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Step {
    /// Do nothing for one step.
    Noop,
    /// Execute a ground action.
    Act(GroundAtom),
}

impl Step {
    /// The action, if this is one.
    pub fn action(&self) -> Option<&GroundAtom> {
        match self {
            Step::Act(a) => Some(a),
            Step::Noop => None,
        }
    }
}

/// What happens in one outcome of a (state, action).
#[derive(Clone, Debug, PartialEq)]
pub enum Effect {
    /// Nothing changes.
    None,
    /// Outcome `outcome` of rule `rule` applies, grounded by `binding`.
    Rule {
        /// The rule (index into [`RuleSet::rules`]).
        rule: usize,
        /// The outcome (index into [`Rule::outcomes`]).
        outcome: usize,
    },
}

/// One outcome of a (state, action) under the semantics.
#[derive(Clone, Debug, PartialEq)]
pub struct OutcomeBranch {
    /// Its probability.
    pub prob: f64,
    /// What changes.
    pub effect: Effect,
    /// The outcome reward (0 without one, or with outcome rewards off).
    pub reward: f64,
    /// The factor on the value of what follows (κ below noise, else 1).
    pub weight: f64,
    /// Is this the noise outcome?
    pub noise: bool,
    /// Does the episode fail here ([`NoiseModel::Fail`])?
    pub fail: bool,
}

/// The explanation of a (state, action) and its outcomes.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcomes {
    /// The explaining rule (`None`: the default rule).
    pub rule: Option<usize>,
    /// The rule's unique substitution (empty for the default rule).
    pub binding: Vec<ObjectId>,
    /// The outcomes (probabilities sum to 1).
    pub branches: Vec<OutcomeBranch>,
}

/// Enumerates candidate argument tuples of a rule's action: the
/// projections of the context's substitutions (with no variable bound), and
/// every object for action variables the context does not mention.
#[derive(Clone, Debug)]
struct Generator {
    query: Option<Query>,
    action_vars: Vec<VarId>,
    num_vars: usize,
}

/// A rule set, a vocabulary and a reward, compiled for planning.
///
/// Build one per rule set (e.g. per step of an agent whose model changes);
/// every planner takes it by reference. See `docs/planning.md`.
#[derive(Clone, Debug)]
pub struct Domain<'a> {
    vocab: &'a Vocabulary,
    rules: &'a RuleSet,
    /// The vocabulary the deriver was built from: `vocab` with the derived
    /// symbols that neither a rule context nor the goal reads demoted to
    /// (never listed) primitives, so that they are not computed.
    derive_vocab: Vocabulary,
    deriver: Deriver,
    queries: Vec<Option<RuleQuery>>,
    generators: Vec<Option<Generator>>,
    /// Action symbols with at least one rule, ascending.
    action_symbols: Vec<SymbolId>,
    reward: Reward,
    semantics: Semantics,
    /// The ground actions a planner may choose (`None`: every action a rule
    /// explains).
    allowed: Option<BTreeSet<GroundAtom>>,
}

impl<'a> Domain<'a> {
    /// Compile `rules` over `vocab` with the state reward of `goal` (`None`:
    /// outcome rewards only).
    pub fn new(
        vocab: &'a Vocabulary,
        rules: &'a RuleSet,
        goal: Option<&Goal>,
        semantics: Semantics,
    ) -> Result<Domain<'a>, PlanError> {
        semantics.validate()?;
        let reward = Reward::new(vocab, goal)?;
        for (i, r) in rules.rules.iter().enumerate() {
            let a = r.action.symbol;
            if a.index() >= vocab.num_symbols() || vocab.symbol(a).kind != SymbolKind::Action {
                return Err(PlanError::parameter(format!(
                    "rule {i}: its action is not an action symbol of the vocabulary"
                )));
            }
        }
        let derive_vocab = reduced_vocabulary(vocab, rules, &reward)?;
        let deriver = Deriver::new(&derive_vocab)?;
        let queries = rules
            .rules
            .iter()
            .map(|r| RuleQuery::new(r, false, &NoStats))
            .collect();
        let generators = rules.rules.iter().map(generator).collect();
        let action_symbols: BTreeSet<SymbolId> =
            rules.rules.iter().map(|r| r.action.symbol).collect();
        Ok(Domain {
            vocab,
            rules,
            derive_vocab,
            deriver,
            queries,
            generators,
            action_symbols: action_symbols.into_iter().collect(),
            reward,
            semantics,
            allowed: None,
        })
    }

    /// Only `actions` may be chosen (e.g. the actions a world offers, when
    /// learned rules generalise an action to argument tuples it does not):
    /// [`Domain::applicable`] and every planner's grounding leave the others
    /// out.
    pub fn with_actions(mut self, actions: impl IntoIterator<Item = GroundAtom>) -> Domain<'a> {
        self.allowed = Some(actions.into_iter().collect());
        self
    }

    /// Whether a planner may choose `action` ([`Domain::with_actions`]).
    pub fn allows(&self, action: &GroundAtom) -> bool {
        self.allowed.as_ref().is_none_or(|a| a.contains(action))
    }

    /// The vocabulary.
    pub fn vocab(&self) -> &'a Vocabulary {
        self.vocab
    }

    /// The rules.
    pub fn rules(&self) -> &'a RuleSet {
        self.rules
    }

    /// The state reward.
    pub fn reward(&self) -> &Reward {
        &self.reward
    }

    /// The semantics.
    pub fn semantics(&self) -> &Semantics {
        &self.semantics
    }

    /// Do goal states end an episode (absorbing objective and a goal)?
    pub fn absorbing(&self) -> bool {
        self.semantics.objective == crate::semantics::Objective::Absorbing && self.reward.has_goal()
    }

    /// The indexed state (primitive and derived facts) of primitive facts.
    /// Derived facts in the input are recomputed.
    pub fn state(&self, primitives: Vec<Fact>) -> Result<State, PlanError> {
        let all = self.deriver.derive(&self.derive_vocab, primitives)?;
        Ok(State::new(all)?)
    }

    /// The primitive facts of a state, sorted.
    pub fn primitives(&self, state: StateView<'_>) -> Vec<Fact> {
        let mut v: Vec<Fact> = state
            .facts()
            .filter(|f| {
                f.atom.symbol.index() < self.vocab.num_symbols()
                    && self.vocab.is_primitive(f.atom.symbol)
            })
            .collect();
        v.sort();
        v
    }

    /// The explaining rule of `(state, action)` and its unique substitution
    /// (`None`: the default rule), as [`relkin_rules::coverage::explaining_rule`].
    pub fn explaining(
        &self,
        state: StateView<'_>,
        action: &GroundAtom,
    ) -> Option<(usize, relkin_rules::coverage::Binding)> {
        explaining_rule_with(self.rules, state, action, |i, _| {
            self.queries[i].as_ref().map(Cow::Borrowed)
        })
    }

    /// The ground actions of `state` that a non-default rule explains (the
    /// actions a planner may choose), in ascending order.
    ///
    /// With an action set ([`Domain::with_actions`]) the candidates are
    /// that set's actions over the state's objects, not every argument tuple
    /// a rule generates: a learned rule without context generates every
    /// tuple of objects (on gripper with 46 objects, 97,336 per action), and
    /// a world's own action space is typed. The result is the same either
    /// way ([`Domain::applicable_generated`]).
    pub fn applicable(&self, state: StateView<'_>) -> Vec<GroundAtom> {
        let Some(allowed) = &self.allowed else {
            return self.applicable_generated(state);
        };
        let objects = state.objects();
        allowed
            .iter()
            .filter(|a| {
                self.action_symbols.binary_search(&a.symbol).is_ok()
                    && a.args.iter().all(|o| objects.binary_search(o).is_ok())
                    && self.explaining(state, a).is_some()
            })
            .cloned()
            .collect()
    }

    /// [`Domain::applicable`] found from the argument tuples the rules
    /// generate in `state` (the projections of their contexts'
    /// substitutions, every object for an action variable no context
    /// literal binds), then filtered by the action set.
    pub fn applicable_generated(&self, state: StateView<'_>) -> Vec<GroundAtom> {
        let mut candidates: BTreeSet<GroundAtom> = BTreeSet::new();
        for (i, r) in self.rules.rules.iter().enumerate() {
            if self.queries[i].is_none() {
                continue;
            }
            match &self.generators[i] {
                Some(g) => g.candidates(r.action.symbol, state, &mut candidates),
                None => all_tuples(
                    r.action.symbol,
                    r.action.args.len(),
                    state.objects(),
                    &mut candidates,
                ),
            }
        }
        debug_assert!(
            candidates
                .iter()
                .all(|c| self.action_symbols.contains(&c.symbol))
        );
        candidates
            .into_iter()
            .filter(|a| self.allows(a) && self.explaining(state, a).is_some())
            .collect()
    }

    /// The outcomes of `action` in `state` under the semantics: the
    /// explaining rule's non-noise outcomes and its noise outcome, or the
    /// default rule's no-change and noise outcomes.
    pub fn outcomes(&self, state: StateView<'_>, action: &GroundAtom) -> Outcomes {
        let rewards = self.semantics.outcome_rewards;
        let rw = |r: Option<f64>| if rewards { r.unwrap_or(0.0) } else { 0.0 };
        let (rule, binding, mut raw, noise, noise_reward) = match self.explaining(state, action) {
            Some((i, b)) => {
                let r: &Rule = &self.rules.rules[i];
                let raw: Vec<(f64, Effect, f64)> = r
                    .outcomes
                    .iter()
                    .enumerate()
                    .map(|(k, o)| {
                        (
                            o.probability,
                            Effect::Rule {
                                rule: i,
                                outcome: k,
                            },
                            rw(o.reward),
                        )
                    })
                    .collect();
                (Some(i), b, raw, r.noise, rw(r.noise_reward))
            }
            None => {
                let d = self.rules.default_for(action.symbol);
                (
                    None,
                    Default::default(),
                    vec![(d.no_change, Effect::None, rw(d.rewards.0))],
                    d.noise,
                    rw(d.rewards.1),
                )
            }
        };
        let plain = |(prob, effect, reward): (f64, Effect, f64)| OutcomeBranch {
            prob,
            effect,
            reward,
            weight: 1.0,
            noise: false,
            fail: false,
        };
        let noise_branch = |weight: f64, fail: bool| OutcomeBranch {
            prob: noise,
            effect: Effect::None,
            reward: noise_reward,
            weight,
            noise: true,
            fail,
        };
        let mut branches: Vec<OutcomeBranch> = match self.semantics.noise {
            NoiseModel::NoChange { kappa } => {
                let mut b: Vec<_> = raw.drain(..).map(plain).collect();
                b.push(noise_branch(kappa, false));
                b
            }
            NoiseModel::Fail => {
                let mut b: Vec<_> = raw.drain(..).map(plain).collect();
                b.push(noise_branch(0.0, true));
                b
            }
            NoiseModel::Renormalise => {
                let mass: f64 = raw.iter().map(|x| x.0).sum();
                if mass > 0.0 {
                    raw.drain(..)
                        .map(|(p, e, r)| plain((p / mass, e, r)))
                        .collect()
                } else {
                    vec![plain((1.0, Effect::None, 0.0))]
                }
            }
        };
        branches.retain(|b| b.prob > 0.0);
        Outcomes {
            rule,
            binding: binding.into_vec(),
            branches,
        }
    }

    /// The primitive facts after `effect` (of an outcome of `out`) in `state`.
    pub fn successor(&self, state: StateView<'_>, out: &Outcomes, effect: &Effect) -> Vec<Fact> {
        match effect {
            Effect::None => self.primitives(state),
            Effect::Rule { rule, outcome } => successor(
                self.vocab,
                state,
                &self.rules.rules[*rule].outcomes[*outcome].literals,
                &out.binding,
            ),
        }
    }
}

/// `vocab` with the derived symbols nothing reads demoted to primitives (so
/// the deriver skips them); symbol ids are unchanged.
fn reduced_vocabulary(
    vocab: &Vocabulary,
    rules: &RuleSet,
    reward: &Reward,
) -> Result<Vocabulary, PlanError> {
    let n = vocab.num_symbols();
    let mut needed = vec![false; n];
    let mut stack: Vec<SymbolId> = Vec::new();
    let mut mark = |s: SymbolId, stack: &mut Vec<SymbolId>| {
        if s.index() < n && !needed[s.index()] {
            needed[s.index()] = true;
            stack.push(s);
        }
    };
    for r in &rules.rules {
        for l in &r.context {
            if let Some(a) = l.atom() {
                mark(a.symbol, &mut stack);
            }
        }
    }
    for l in reward.goal_literals() {
        if let Some(a) = l.atom() {
            mark(a.symbol, &mut stack);
        }
    }
    if let crate::reward::Target::Maximize(f) = reward.target() {
        mark(*f, &mut stack);
    }
    while let Some(s) = stack.pop() {
        if let Some(d) = &vocab.symbol(s).definition {
            for (q, _) in d.dependencies() {
                mark(q, &mut stack);
            }
        }
    }
    let mut out = Vocabulary::new();
    for (id, s) in vocab.symbols() {
        let keep = s.kind != SymbolKind::Derived || needed[id.index()];
        let sym = if keep {
            s.clone()
        } else {
            Symbol {
                kind: SymbolKind::Primitive,
                definition: None,
                ..s.clone()
            }
        };
        out.add(sym)?;
    }
    Ok(out)
}

fn generator(r: &Rule) -> Option<Generator> {
    let num_vars = r.num_vars();
    let action_vars: Vec<VarId> = r
        .action
        .args
        .iter()
        .map(|t| t.as_var())
        .collect::<Option<_>>()?;
    let query = if r.context.is_empty() {
        None
    } else {
        Some(Query::new(&r.context, num_vars, &[], NegationMode::Existential).ok()?)
    };
    Some(Generator {
        query,
        action_vars,
        num_vars,
    })
}

impl Generator {
    fn candidates(&self, symbol: SymbolId, state: StateView<'_>, out: &mut BTreeSet<GroundAtom>) {
        let objects = state.objects();
        let mut emit = |b: &[ObjectId]| {
            let free: Vec<usize> = (0..self.action_vars.len())
                .filter(|&k| b[self.action_vars[k].index()] == ObjectId::NONE)
                .collect();
            let mut args: Vec<ObjectId> = self.action_vars.iter().map(|v| b[v.index()]).collect();
            crate::ground::product(objects, &free, &mut args, &mut |a| {
                out.insert(GroundAtom::new(symbol, a.iter().copied()));
            });
        };
        match &self.query {
            Some(q) => {
                let mut b = vec![ObjectId::NONE; self.num_vars];
                q.for_each(state, &mut b, |s| {
                    emit(s);
                    true
                });
            }
            None => emit(&vec![ObjectId::NONE; self.num_vars]),
        }
    }
}

fn all_tuples(
    symbol: SymbolId,
    arity: usize,
    objects: &[ObjectId],
    out: &mut BTreeSet<GroundAtom>,
) {
    let free: Vec<usize> = (0..arity).collect();
    let mut args = vec![ObjectId::NONE; arity];
    crate::ground::product(objects, &free, &mut args, &mut |a| {
        out.insert(GroundAtom::new(symbol, a.iter().copied()));
    });
}

/// Writes a ground action as `name(arg arg)` (libPRADA's style).
pub struct ShowAction<'v>(pub &'v Vocabulary, pub &'v GroundAtom);

impl fmt::Display for ShowAction<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (v, a) = (self.0, self.1);
        write!(f, "{}(", v.symbol(a.symbol).name)?;
        for (i, o) in a.args.iter().enumerate() {
            if i > 0 {
                f.write_str(" ")?;
            }
            f.write_str(v.object_name(*o))?;
        }
        f.write_str(")")
    }
}

/// A step as text: `grab(69)`, or `noop()` for waiting.
pub fn show_step(vocab: &Vocabulary, step: &Step) -> String {
    match step {
        Step::Noop => "noop()".to_string(),
        Step::Act(a) => ShowAction(vocab, a).to_string(),
    }
}

/// Parse a ground action `name(a b)` / `name(a, b)` / `name()` over the
/// vocabulary's action symbols and objects (`noop()` is [`Step::Noop`]).
pub fn parse_step(vocab: &Vocabulary, text: &str) -> Result<Step, PlanError> {
    let t = text.trim();
    let bad = |why: &str| PlanError::parameter(format!("bad action `{t}`: {why}"));
    let (name, rest) = t
        .split_once('(')
        .ok_or_else(|| bad("expected `name(args)`"))?;
    let inner = rest.strip_suffix(')').ok_or_else(|| bad("missing `)`"))?;
    let name = name.trim();
    let args: Vec<&str> = inner
        .split(|c: char| c == ',' || c.is_whitespace())
        .filter(|s| !s.is_empty())
        .collect();
    if name == "noop" && args.is_empty() && vocab.lookup("noop").is_none() {
        return Ok(Step::Noop);
    }
    let s = vocab.lookup(name).ok_or_else(|| bad("unknown symbol"))?;
    let sym = vocab.symbol(s);
    if sym.kind != SymbolKind::Action {
        return Err(bad("not an action symbol"));
    }
    if args.len() != sym.arity as usize {
        return Err(bad(&format!("`{name}` takes {} arguments", sym.arity)));
    }
    let objs = args
        .iter()
        .map(|a| {
            vocab
                .lookup_object(a)
                .ok_or_else(|| bad(&format!("unknown object `{a}`")))
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Step::Act(GroundAtom::new(s, objs)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use relkin_engine::Range;

    fn vocab() -> Vocabulary {
        let mut v = Vocabulary::new();
        v.declare("grab", 1, SymbolKind::Action, Range::Binary)
            .unwrap();
        v.declare("on", 2, SymbolKind::Primitive, Range::Binary)
            .unwrap();
        v.intern_object("69");
        v.intern_object("a");
        v
    }

    #[test]
    fn steps_print_and_parse_back() {
        let v = vocab();
        for text in ["grab(69)", "grab(a)", "noop()"] {
            let s = parse_step(&v, text).unwrap();
            assert_eq!(show_step(&v, &s), text);
        }
        assert_eq!(
            parse_step(&v, " grab( 69 ) ").unwrap(),
            parse_step(&v, "grab(69)").unwrap()
        );
    }

    #[test]
    fn bad_steps_are_errors() {
        let v = vocab();
        for bad in [
            "grab",
            "grab(69",
            "push(69)",
            "on(69 a)",
            "grab(69 a)",
            "grab(x)",
        ] {
            let e = parse_step(&v, bad).unwrap_err();
            assert!(e.to_string().contains(bad.trim()), "{e}");
        }
    }
}
