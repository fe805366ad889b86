//! Rules grounded over the objects of a start state, for the planners that
//! reason about atoms rather than concrete states: PRADA's factored frontier
//! and the replanner's relaxed-plan heuristics.
//!
//! Every substitution of a rule's action variables and deictic references
//! (references distinct from the action's arguments, as in the covering
//! test) yields a ground rule, except those where a context literal over a
//! symbol that no outcome changes is false in the start state (it stays
//! false). Literals over such symbols are folded away; what remains are
//! literals over changing atoms: primitive ones, and derived predicates
//! compiled to [`Formula`]s.

pub mod atoms;

pub use atoms::{AtomId, AtomKind, Atoms, Combine, Formula, Ground, Lit};

use crate::domain::Domain;
use crate::reward::Target;
use atoms::Context;
use relkin_engine::{
    GroundAtom, Literal, NegationMode, ObjectId, Query, StateView, SymbolId, Term, VarId,
};
use std::collections::BTreeMap;

/// A change of a function atom.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum FnEffect {
    /// `f = v`.
    Set(f64),
    /// `f += d`.
    Add(f64),
}

/// A ground non-noise outcome.
#[derive(Clone, Debug, PartialEq)]
pub struct GroundOutcome {
    /// Probability.
    pub prob: f64,
    /// Predicate atoms set true (`true`) or false (`false`).
    pub effects: Vec<Lit>,
    /// Function changes.
    pub fn_effects: Vec<(AtomId, FnEffect)>,
    /// Outcome reward (0 with outcome rewards off).
    pub reward: f64,
}

/// A ground rule.
#[derive(Clone, Debug, PartialEq)]
pub struct GroundRule {
    /// Its ground action.
    pub action: GroundAtom,
    /// The lifted rule (index into the rule set).
    pub rule: usize,
    /// The context literals over changing atoms.
    pub context: Vec<Lit>,
    /// The non-noise outcomes.
    pub outcomes: Vec<GroundOutcome>,
    /// The noise probability.
    pub noise: f64,
    /// The noise outcome's reward.
    pub noise_reward: f64,
    /// Were context literals dropped because they cannot be tracked?
    pub approximate: bool,
}

impl GroundRule {
    /// Does some non-noise outcome change something?
    pub fn manipulating(&self) -> bool {
        self.outcomes
            .iter()
            .any(|o| !o.effects.is_empty() || !o.fn_effects.is_empty())
    }
}

/// The ground rules of one ground action.
#[derive(Clone, Debug, PartialEq)]
pub struct ActionRules {
    /// The action.
    pub action: GroundAtom,
    /// Per lifted rule of the action: its ground rules (indices into
    /// [`Grounding::rules`]).
    pub groups: Vec<Vec<u32>>,
}

/// The goal over atoms.
#[derive(Clone, Debug, PartialEq)]
pub enum GoalForm {
    /// No state reward.
    Nothing,
    /// A conjunction of literals over changing atoms (empty: always holds).
    All(Vec<Lit>),
    /// A goal literal is false and never changes.
    Unreachable,
    /// Maximise the sum of these function atoms (plus a constant).
    Maximize(Vec<AtomId>, f64),
}

/// Rules grounded over the objects of a start state.
#[derive(Clone, Debug)]
pub struct Grounding {
    /// The atoms and derived formulas.
    pub atoms: Atoms,
    /// The ground rules.
    pub rules: Vec<GroundRule>,
    /// The ground actions with ground rules, ascending.
    pub actions: Vec<ActionRules>,
    /// The goal.
    pub goal: GoalForm,
    /// The value of every atom in the start state (1/0 for predicates, the
    /// value for functions, 0 if undefined).
    pub initial: Vec<f64>,
}

impl Grounding {
    /// Ground the domain's rules over the objects of `start` (a state with
    /// derived facts, as [`Domain::state`] builds it).
    pub fn new(domain: &Domain<'_>, start: StateView<'_>) -> Grounding {
        let vocab = domain.vocab();
        let rules = domain.rules();
        let outcome_symbols: Vec<SymbolId> = rules
            .rules
            .iter()
            .flat_map(|r| r.outcomes.iter().flat_map(|o| o.literals.iter()))
            .filter_map(|l| l.atom().map(|a| a.symbol))
            .collect();
        let cx = Context {
            vocab,
            start,
            changes: Context::changing_symbols(vocab, &outcome_symbols),
        };
        let rewards = domain.semantics().outcome_rewards;
        let rw = |r: Option<f64>| if rewards { r.unwrap_or(0.0) } else { 0.0 };
        let mut atoms = Atoms::default();
        let mut ground: Vec<GroundRule> = Vec::new();
        let mut by_action: BTreeMap<GroundAtom, BTreeMap<usize, Vec<u32>>> = BTreeMap::new();
        for (i, r) in rules.rules.iter().enumerate() {
            let act_vars = r.action_vars();
            let drefs = r.deictic_vars();
            let Some(act_args) = r
                .action
                .args
                .iter()
                .map(|t| t.as_var())
                .collect::<Option<Vec<VarId>>>()
            else {
                continue;
            };
            for b in substitutions(&cx, &r.context, r.num_vars(), &act_vars, &drefs) {
                let action =
                    GroundAtom::new(r.action.symbol, act_args.iter().map(|v| b[v.index()]));
                if !domain.allows(&action) {
                    continue;
                }
                let mut context = Vec::new();
                let mut approximate = false;
                let mut possible = true;
                for l in &r.context {
                    match atoms.literal(&cx, l, &b) {
                        atoms::Ground::True => {}
                        atoms::Ground::False => {
                            possible = false;
                            break;
                        }
                        atoms::Ground::Lit(x) => context.push(x),
                        atoms::Ground::Unsupported => approximate = true,
                    }
                }
                if !possible {
                    continue;
                }
                let outcomes = r
                    .outcomes
                    .iter()
                    .map(|o| {
                        ground_outcome(
                            &mut atoms,
                            &cx,
                            &o.literals,
                            &b,
                            o.probability,
                            rw(o.reward),
                        )
                    })
                    .collect();
                let k = ground.len() as u32;
                ground.push(GroundRule {
                    action: action.clone(),
                    rule: i,
                    context,
                    outcomes,
                    noise: r.noise,
                    noise_reward: rw(r.noise_reward),
                    approximate,
                });
                by_action
                    .entry(action)
                    .or_default()
                    .entry(i)
                    .or_default()
                    .push(k);
            }
        }
        let goal = ground_goal(&mut atoms, &cx, domain);
        let initial = initial_values(&atoms, &cx);
        Grounding {
            atoms,
            rules: ground,
            actions: by_action
                .into_iter()
                .map(|(action, g)| ActionRules {
                    action,
                    groups: g.into_values().collect(),
                })
                .collect(),
            goal,
            initial,
        }
    }

    /// Recompute the derived atoms of `b` from the others, in order.
    pub fn derive(&self, b: &mut [f64]) {
        for f in &self.atoms.formulas {
            b[f.atom.index()] = f.belief(b);
        }
    }

    /// The ground rules of a ground action, if it has any.
    pub fn action(&self, a: &GroundAtom) -> Option<&ActionRules> {
        self.actions
            .binary_search_by(|x| x.action.cmp(a))
            .ok()
            .map(|i| &self.actions[i])
    }
}

/// Every substitution of the action variables and deictic references of a
/// rule (references distinct from action arguments) under which no context
/// literal over an unchanging symbol is false in the start state.
fn substitutions(
    cx: &Context<'_, '_>,
    context: &[Literal],
    num_vars: usize,
    act_vars: &[VarId],
    drefs: &[VarId],
) -> Vec<Vec<ObjectId>> {
    let mut fixed: Vec<Literal> = context
        .iter()
        .filter(|l| match l.atom() {
            Some(a) => !cx.changes[a.symbol.index()],
            None => true,
        })
        .cloned()
        .collect();
    for &d in drefs {
        for &a in act_vars {
            fixed.push(Literal::Distinct(Term::var(d), Term::var(a)));
        }
    }
    let objects = cx.start.objects();
    let vars: Vec<VarId> = act_vars.iter().chain(drefs).copied().collect();
    let mut out = Vec::new();
    let mut complete = |b: &[ObjectId]| {
        let mut b = b.to_vec();
        b.resize(num_vars.max(b.len()), ObjectId::NONE);
        let free: Vec<usize> = vars
            .iter()
            .map(|v| v.index())
            .filter(|&k| b[k] == ObjectId::NONE)
            .collect();
        product(objects, &free, &mut b, &mut |full| {
            let ok = drefs
                .iter()
                .all(|d| act_vars.iter().all(|a| full[d.index()] != full[a.index()]));
            if ok {
                out.push(full.to_vec());
            }
        });
    };
    match Query::new(&fixed, num_vars, &[], NegationMode::Existential) {
        Ok(q) => {
            let mut b = q.new_binding();
            q.for_each(cx.start, &mut b, |s| {
                complete(s);
                true
            });
        }
        // Not compilable as a query: every assignment; the literals are
        // checked when the rule is grounded.
        Err(_) => complete(&vec![ObjectId::NONE; num_vars]),
    }
    out
}

fn ground_outcome(
    atoms: &mut Atoms,
    cx: &Context<'_, '_>,
    lits: &[Literal],
    b: &[ObjectId],
    prob: f64,
    reward: f64,
) -> GroundOutcome {
    let mut effects = Vec::new();
    let mut fn_effects = Vec::new();
    for l in lits {
        let Some(g) = l.atom().and_then(|a| relkin_rules::outcomes::ground(a, b)) else {
            continue;
        };
        match l {
            Literal::Pred { positive, .. } => effects.push((atoms.primitive(cx, g), *positive)),
            Literal::Cmp { value, .. } => {
                fn_effects.push((atoms.primitive(cx, g), FnEffect::Set(value.get())))
            }
            Literal::Offset { delta, .. } => {
                fn_effects.push((atoms.primitive(cx, g), FnEffect::Add(delta.get())))
            }
            _ => {}
        }
    }
    GroundOutcome {
        prob,
        effects,
        fn_effects,
        reward,
    }
}

fn ground_goal(atoms: &mut Atoms, cx: &Context<'_, '_>, domain: &Domain<'_>) -> GoalForm {
    match domain.reward().target() {
        Target::Nothing => GoalForm::Nothing,
        Target::All(ls) => {
            let mut out = Vec::new();
            for l in ls {
                match atoms.literal(cx, l, &[]) {
                    atoms::Ground::True => {}
                    atoms::Ground::False => return GoalForm::Unreachable,
                    atoms::Ground::Lit(x) => out.push(x),
                    atoms::Ground::Unsupported => {
                        if atoms.unsupported.is_none() {
                            atoms.unsupported = Some("a goal literal".to_string());
                        }
                    }
                }
            }
            GoalForm::All(out)
        }
        Target::Maximize(f) => {
            if !cx.changes[f.index()] {
                let t = cx.start.tuples(*f, cx.vocab.symbol(*f).arity as usize);
                let c = (0..t.len()).map(|i| t.value(i).get()).sum();
                return GoalForm::Maximize(Vec::new(), c);
            }
            if !cx.vocab.is_primitive(*f) && atoms.unsupported.is_none() {
                atoms.unsupported = Some(format!(
                    "maximising `{}`, a derived function",
                    cx.vocab.symbol(*f).name
                ));
            }
            let arity = cx.vocab.symbol(*f).arity as usize;
            let t = cx.start.tuples(*f, arity);
            for i in 0..t.len() {
                atoms.primitive(cx, GroundAtom::new(*f, t.get(i).iter().copied()));
            }
            let ids = atoms
                .ids()
                .filter(|&id| atoms.atom(id).symbol == *f)
                .collect();
            GoalForm::Maximize(ids, 0.0)
        }
    }
}

fn initial_values(atoms: &Atoms, cx: &Context<'_, '_>) -> Vec<f64> {
    let mut b: Vec<f64> = atoms
        .ids()
        .map(|id| {
            let a = atoms.atom(id);
            match atoms.kind(id) {
                AtomKind::Predicate => f64::from(u8::from(cx.start.contains(a.symbol, &a.args))),
                AtomKind::Function => cx.start.value(a.symbol, &a.args).map_or(0.0, |v| v.get()),
                AtomKind::Derived => 0.0,
            }
        })
        .collect();
    for f in &atoms.formulas {
        b[f.atom.index()] = f.belief(&b);
    }
    b
}

/// Call `f` with every assignment of `objects` to the positions `free` of
/// `args` (once with `args` as is when `free` is empty).
pub(crate) fn product(
    objects: &[ObjectId],
    free: &[usize],
    args: &mut [ObjectId],
    f: &mut dyn FnMut(&[ObjectId]),
) {
    match free.split_first() {
        None => f(args),
        Some((&k, rest)) => {
            for &o in objects {
                args[k] = o;
                product(objects, rest, args, f);
            }
            args[k] = ObjectId::NONE;
        }
    }
}
