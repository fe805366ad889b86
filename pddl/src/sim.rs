//! The exact simulator of a domain: a direct interpretation of the resolved
//! schemas ([`crate::ir`]) on the states of one problem, independent of the
//! NID rules (the tests compare the two).
//!
//! # Semantics
//!
//! * **Ground actions** are the action symbols applied to pairwise distinct
//!   objects of the argument types, as in pddlgym's action space
//!   ([`Simulator::ground_actions`], [`Simulator::random_action`]); an
//!   action with a repeated object can still be simulated.
//! * **Firing**: an operator *fires* for a ground action if its action
//!   literal matches it and some binding of its other parameters that occur
//!   in its precondition or effect (to objects of their types) satisfies the
//!   precondition. The action is *applicable* if exactly one (operator,
//!   binding) fires, *inapplicable* (a no-op: the state stays the same) if
//!   none does, and *ambiguous* if several do (pddlgym stops there with
//!   "Nondeterministic envs not supported"): [`Applicability`].
//! * **Effects** are evaluated on the state before the action: `when`
//!   conditions and `forall` bindings are read there; `and` combines its
//!   parts independently; `probabilistic` chooses one branch, or none with
//!   the remaining probability (if it exceeds 1e-9); the successor deletes
//!   the deleted atoms and then adds the added ones (an atom both added and
//!   deleted stays true). Outcomes that lead to the same state are merged,
//!   so a branch that changes several atoms is one outcome (pddlgym's issue
//!   #73 lists each atom as an outcome of its own).
//! * **Derived predicates** are computed per state to a fixpoint, stratum by
//!   stratum.

use crate::domain::Domain;
use crate::instance::{Instance, State};
use crate::ir::{Cond, Eff, Operator, RAtom, RTerm, VarDecl};
use rand::{Rng, RngExt};
pub use relkin_engine::tuples::product;
use relkin_engine::{GroundAtom, ObjectId};
use std::collections::{BTreeMap, BTreeSet};

/// Largest number of outcomes (or of parts of one) that is enumerated.
pub const MAX_OUTCOMES: usize = 1 << 16;

/// Errors of the simulator.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SimError {
    /// Several (operator, binding) pairs fire.
    #[error(
        "action `{action}` is ambiguous in this state: {count} or more bindings of the operators' free parameters satisfy a precondition (pddlgym: \"Nondeterministic envs not supported\")"
    )]
    Ambiguous {
        /// The action.
        action: String,
        /// How many fire (counted up to 2).
        count: usize,
    },
    /// The outcome enumeration would exceed [`MAX_OUTCOMES`].
    #[error("action `{action}` has more than {MAX_OUTCOMES} outcomes")]
    TooManyOutcomes {
        /// The action.
        action: String,
    },
    /// The action is not an action symbol of the domain or has the wrong arity.
    #[error("`{0}` is not a ground action of the domain")]
    NotAnAction(String),
}

/// Whether a ground action applies in a state.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Applicability {
    /// No operator fires: the action changes nothing.
    Inapplicable,
    /// Exactly one operator fires, with this binding of its variables
    /// (quantified variables unbound).
    Applicable {
        /// The operator (index into [`Domain::operators`]).
        operator: usize,
        /// The binding, indexed by the operator's variables.
        binding: Vec<ObjectId>,
    },
    /// Several fire.
    Ambiguous {
        /// How many (counted up to 2).
        count: usize,
    },
}

type Change = crate::changes::Change<GroundAtom>;
type Dist = crate::changes::Dist<GroundAtom>;

/// One state evaluated: its atoms and its derived atoms.
struct Ctx<'a> {
    state: &'a State,
    derived: BTreeSet<GroundAtom>,
}

/// A search plan: the free parameters in binding order, each with the
/// conjunct that generates its candidates (if any), and the conjuncts to
/// check after each step.
struct Plan<'p> {
    op: &'p Operator,
    steps: &'p [(usize, Option<usize>)],
    parts: &'p [&'p Cond],
    at_level: &'p [Vec<&'p Cond>],
}

/// The simulator of one problem of a domain.
#[derive(Clone, Copy)]
pub struct Simulator<'a> {
    /// The domain.
    pub domain: &'a Domain,
    /// The problem.
    pub instance: &'a Instance,
}

fn ground(a: &RAtom, env: &[ObjectId]) -> GroundAtom {
    GroundAtom::new(
        a.symbol,
        a.args.iter().map(|t| match *t {
            RTerm::Var(v) => env[v as usize],
            RTerm::Obj(o) => o,
        }),
    )
}

fn value(t: RTerm, env: &[ObjectId]) -> ObjectId {
    match t {
        RTerm::Var(v) => env[v as usize],
        RTerm::Obj(o) => o,
    }
}

impl<'a> Simulator<'a> {
    /// The simulator of `instance`, a problem of `domain`.
    pub fn new(domain: &'a Domain, instance: &'a Instance) -> Simulator<'a> {
        Simulator { domain, instance }
    }

    /// Every ground action: each action symbol applied to pairwise
    /// distinct objects of its argument types (pddlgym's action space),
    /// sorted. Can be huge: see [`Simulator::random_action`].
    pub fn ground_actions(&self) -> Vec<GroundAtom> {
        let mut out = Vec::new();
        for sig in &self.domain.actions {
            let doms: Vec<&[ObjectId]> = sig
                .types
                .iter()
                .map(|&t| self.instance.of_type(t))
                .collect();
            for args in product(&doms) {
                if distinct(&args) {
                    out.push(GroundAtom::new(sig.symbol, args));
                }
            }
        }
        out.sort();
        out
    }

    fn ctx<'s>(&self, state: &'s State) -> Ctx<'s> {
        let mut c = Ctx {
            state,
            derived: BTreeSet::new(),
        };
        for stratum in &self.domain.strata {
            loop {
                let mut changed = false;
                for &i in stratum {
                    let d = &self.domain.derived[i];
                    let arity = self.domain.vocab.symbol(d.symbol).arity as usize;
                    let doms: Vec<&[ObjectId]> = d.vars[..arity]
                        .iter()
                        .map(|v| self.instance.of_type(v.ty))
                        .collect();
                    for args in product(&doms) {
                        let g = GroundAtom::new(d.symbol, args.iter().copied());
                        if c.derived.contains(&g) {
                            continue;
                        }
                        let mut env = vec![ObjectId::NONE; d.vars.len()];
                        env[..arity].copy_from_slice(&args);
                        if self.holds(&c, &d.body, &d.vars, &mut env) {
                            c.derived.insert(g);
                            changed = true;
                        }
                    }
                }
                if !changed {
                    break;
                }
            }
        }
        c
    }

    fn holds(&self, c: &Ctx, f: &Cond, vars: &[VarDecl], env: &mut Vec<ObjectId>) -> bool {
        match f {
            Cond::Atom(a) => {
                let g = ground(a, env);
                c.state.contains(&g) || c.derived.contains(&g)
            }
            Cond::Eq(a, b) => value(*a, env) == value(*b, env),
            Cond::Not(x) => !self.holds(c, x, vars, env),
            Cond::And(xs) => xs.iter().all(|x| self.holds(c, x, vars, env)),
            Cond::Or(xs) => xs.iter().any(|x| self.holds(c, x, vars, env)),
            Cond::Exists(vs, x) | Cond::Forall(vs, x) => {
                let exists = matches!(f, Cond::Exists(..));
                let r = self.quantify(c, vs, 0, x, vars, env, exists);
                for &v in vs {
                    env[v as usize] = ObjectId::NONE;
                }
                r
            }
        }
    }

    /// `exists`: some binding of `vs[k..]` satisfies `x`; `forall`: all do.
    #[allow(clippy::too_many_arguments)]
    fn quantify(
        &self,
        c: &Ctx,
        vs: &[u32],
        k: usize,
        x: &Cond,
        vars: &[VarDecl],
        env: &mut Vec<ObjectId>,
        exists: bool,
    ) -> bool {
        let Some(&v) = vs.get(k) else {
            return self.holds(c, x, vars, env);
        };
        for &o in self.instance.of_type(vars[v as usize].ty) {
            env[v as usize] = o;
            if self.quantify(c, vs, k + 1, x, vars, env, exists) == exists {
                return exists;
            }
        }
        !exists
    }

    /// Whether `action` applies in `state`.
    pub fn applicability(
        &self,
        state: &State,
        action: &GroundAtom,
    ) -> Result<Applicability, SimError> {
        self.check_action(action)?;
        let c = self.ctx(state);
        Ok(self.applicability_in(&c, action))
    }

    fn check_action(&self, action: &GroundAtom) -> Result<(), SimError> {
        match self.domain.action_sig(action.symbol) {
            Some(sig) if sig.types.len() == action.args.len() => Ok(()),
            _ => Err(SimError::NotAnAction(self.action_name(action))),
        }
    }

    fn applicability_in(&self, c: &Ctx, action: &GroundAtom) -> Applicability {
        let mut found: Vec<(usize, Vec<ObjectId>)> = Vec::new();
        for (i, op) in self.domain.operators.iter().enumerate() {
            if op.action != action.symbol {
                continue;
            }
            self.firings(c, op, action, 2 - found.len(), &mut |b| {
                found.push((i, b.to_vec()))
            });
            if found.len() >= 2 {
                break;
            }
        }
        match found.len() {
            0 => Applicability::Inapplicable,
            1 => {
                let (operator, binding) = found.pop().expect("one");
                Applicability::Applicable { operator, binding }
            }
            n => Applicability::Ambiguous { count: n },
        }
    }

    /// Call `f` with up to `cap` bindings under which `op` fires for
    /// `action`.
    fn firings(
        &self,
        c: &Ctx,
        op: &Operator,
        action: &GroundAtom,
        cap: usize,
        f: &mut dyn FnMut(&[ObjectId]),
    ) {
        let mut env = vec![ObjectId::NONE; op.vars.len()];
        for (t, &o) in op.action_args.iter().zip(&action.args) {
            match *t {
                RTerm::Obj(x) if x != o => return,
                RTerm::Obj(_) => {}
                RTerm::Var(v) => {
                    let slot = &mut env[v as usize];
                    if *slot != ObjectId::NONE && *slot != o {
                        return;
                    }
                    *slot = o;
                }
            }
        }
        for (&o, var) in env.iter().zip(&op.vars).take(op.params) {
            if o != ObjectId::NONE && !self.has_type(o, var.ty) {
                return;
            }
        }
        self.search(c, op, &mut env, cap, f);
    }

    fn has_type(&self, o: ObjectId, t: crate::ir::TypeId) -> bool {
        self.instance
            .type_of(o)
            .is_some_and(|x| self.domain.types.is_subtype(x, t))
    }

    /// Bind the unbound parameters of `op` that its precondition or effect
    /// mention, in every way that satisfies the precondition; call `f` with
    /// up to `cap` complete bindings.
    fn search(
        &self,
        c: &Ctx,
        op: &Operator,
        env: &mut Vec<ObjectId>,
        cap: usize,
        f: &mut dyn FnMut(&[ObjectId]),
    ) {
        let mut used = BTreeSet::new();
        op.pre.collect_vars(&mut used);
        op.eff.collect_vars(&mut used);
        for t in &op.action_args {
            if let RTerm::Var(v) = t {
                used.insert(*v);
            }
        }
        let mut free: Vec<usize> = (0..op.params)
            .filter(|&v| env[v] == ObjectId::NONE && used.contains(&(v as u32)))
            .collect();
        let parts: Vec<&Cond> = match &op.pre {
            Cond::And(xs) => xs.iter().collect(),
            x => vec![x],
        };
        let part_vars: Vec<BTreeSet<u32>> = parts
            .iter()
            .map(|p| {
                let mut vs = BTreeSet::new();
                p.collect_vars(&mut vs);
                vs.retain(|&v| (v as usize) < op.params);
                vs
            })
            .collect();
        // Order the free parameters greedily: next the one that a positive
        // atom can generate from the parameters bound so far, else the one
        // with the fewest objects.
        let mut bound: BTreeSet<u32> = (0..op.params as u32)
            .filter(|&v| env[v as usize] != ObjectId::NONE)
            .collect();
        let mut plan: Vec<(usize, Option<usize>)> = Vec::new();
        while !free.is_empty() {
            let generator = free.iter().enumerate().find_map(|(k, &v)| {
                parts.iter().enumerate().find_map(|(i, p)| match p {
                    Cond::Atom(a)
                        if self.domain.vocab.is_primitive(a.symbol)
                            && a.args.contains(&RTerm::Var(v as u32))
                            && part_vars[i]
                                .iter()
                                .all(|&u| u == v as u32 || bound.contains(&u)) =>
                    {
                        Some((k, i))
                    }
                    _ => None,
                })
            });
            let (k, source) = match generator {
                Some((k, i)) => (k, Some(i)),
                None => {
                    let k = (0..free.len())
                        .min_by_key(|&k| self.instance.of_type(op.vars[free[k]].ty).len())
                        .expect("non-empty");
                    (k, None)
                }
            };
            let v = free.remove(k);
            bound.insert(v as u32);
            plan.push((v, source));
        }
        // Each conjunct is checked once its last parameter is bound.
        let mut at_level: Vec<Vec<&Cond>> = vec![Vec::new(); plan.len() + 1];
        for (p, vs) in parts.iter().zip(&part_vars) {
            let level = plan
                .iter()
                .rposition(|(v, _)| vs.contains(&(*v as u32)))
                .map_or(0, |k| k + 1);
            at_level[level].push(p);
        }
        if !at_level[0].iter().all(|p| self.holds(c, p, &op.vars, env)) {
            return;
        }
        let mut count = 0;
        let plan = Plan {
            op,
            steps: &plan,
            parts: &parts,
            at_level: &at_level,
        };
        self.bind_free(c, &plan, 0, env, cap, &mut count, f);
    }

    #[allow(clippy::too_many_arguments)]
    fn bind_free(
        &self,
        c: &Ctx,
        plan: &Plan,
        k: usize,
        env: &mut Vec<ObjectId>,
        cap: usize,
        count: &mut usize,
        f: &mut dyn FnMut(&[ObjectId]),
    ) {
        if *count >= cap {
            return;
        }
        let Some(&(v, source)) = plan.steps.get(k) else {
            *count += 1;
            f(env);
            return;
        };
        let ty = plan.op.vars[v].ty;
        let candidates: Vec<ObjectId> = match source {
            Some(i) => {
                let Cond::Atom(a) = plan.parts[i] else {
                    unreachable!("generators are atoms")
                };
                let mut out = self.scan(c.state, a, v as u32, env);
                out.retain(|&o| self.has_type(o, ty));
                out
            }
            None => self.instance.of_type(ty).to_vec(),
        };
        for o in candidates {
            env[v] = o;
            if plan.at_level[k + 1]
                .iter()
                .all(|p| self.holds(c, p, &plan.op.vars, env))
            {
                self.bind_free(c, plan, k + 1, env, cap, count, f);
                if *count >= cap {
                    break;
                }
            }
        }
        env[v] = ObjectId::NONE;
    }

    /// The objects `o` such that `a` with `v = o` (and the other variables
    /// as bound) is an atom of `state`, sorted.
    fn scan(&self, state: &State, a: &RAtom, v: u32, env: &[ObjectId]) -> Vec<ObjectId> {
        let atoms = state.atoms();
        let lo = atoms.partition_point(|x| x.symbol < a.symbol);
        let hi = atoms.partition_point(|x| x.symbol <= a.symbol);
        let mut out = Vec::new();
        'atoms: for x in &atoms[lo..hi] {
            let mut val = ObjectId::NONE;
            for (t, &o) in a.args.iter().zip(&x.args) {
                match *t {
                    RTerm::Var(u) if u == v => {
                        if val != ObjectId::NONE && val != o {
                            continue 'atoms;
                        }
                        val = o;
                    }
                    RTerm::Var(u) => {
                        if env[u as usize] != o {
                            continue 'atoms;
                        }
                    }
                    RTerm::Obj(b) => {
                        if b != o {
                            continue 'atoms;
                        }
                    }
                }
            }
            out.push(val);
        }
        out.sort();
        out.dedup();
        out
    }

    /// The ground actions that apply in `state` (sorted). Ambiguous ones are
    /// left out. Found from the operators' bindings, without enumerating
    /// every ground action.
    pub fn applicable(&self, state: &State) -> Vec<GroundAtom> {
        let c = self.ctx(state);
        let mut count: BTreeMap<GroundAtom, usize> = BTreeMap::new();
        for op in &self.domain.operators {
            let Some(sig) = self.domain.action_sig(op.action) else {
                continue;
            };
            let mut env = vec![ObjectId::NONE; op.vars.len()];
            self.search(&c, op, &mut env, usize::MAX, &mut |b| {
                let args: Vec<ObjectId> = op.action_args.iter().map(|&t| value(t, b)).collect();
                let typed = args
                    .iter()
                    .zip(&sig.types)
                    .all(|(&o, &t)| self.has_type(o, t));
                if typed && distinct(&args) {
                    *count.entry(GroundAtom::new(op.action, args)).or_insert(0) += 1;
                }
            });
        }
        count
            .into_iter()
            .filter(|&(_, n)| n == 1)
            .map(|(a, _)| a)
            .collect()
    }

    /// Number of argument tuples of each action symbol, repetitions
    /// included (as `f64`: it can be astronomically large).
    fn action_counts(&self) -> Vec<f64> {
        self.domain
            .actions
            .iter()
            .map(|sig| {
                sig.types
                    .iter()
                    .map(|&t| self.instance.of_type(t).len() as f64)
                    .product::<f64>()
            })
            .collect()
    }

    /// Number of argument tuples of the action symbols, repetitions
    /// included: an upper bound of the number of ground actions (as `f64`:
    /// it can be astronomically large).
    pub fn num_ground_actions(&self) -> f64 {
        self.action_counts().iter().sum()
    }

    /// A ground action drawn uniformly from all of them (argument tuples
    /// drawn uniformly, those with a repeated object rejected), without
    /// listing them; `None` if there are none.
    pub fn random_action<R: Rng + ?Sized>(&self, rng: &mut R) -> Option<GroundAtom> {
        for _ in 0..1000 {
            let a = self.random_tuple(rng)?;
            if distinct(&a.args) {
                return Some(a);
            }
        }
        // Almost every tuple repeats an object: draw from the list.
        let all = self.ground_actions();
        (!all.is_empty()).then(|| all[rng.random_range(0..all.len())].clone())
    }

    /// An action symbol and argument tuple drawn uniformly, repetitions
    /// allowed.
    fn random_tuple<R: Rng + ?Sized>(&self, rng: &mut R) -> Option<GroundAtom> {
        let sizes = self.action_counts();
        let total: f64 = sizes.iter().sum();
        if total < 1.0 {
            return None;
        }
        let mut u = rng.random::<f64>() * total;
        let mut pick = sizes.len() - 1;
        for (i, &w) in sizes.iter().enumerate() {
            if u < w {
                pick = i;
                break;
            }
            u -= w;
        }
        while sizes[pick] < 1.0 {
            pick -= 1;
        }
        let sig = &self.domain.actions[pick];
        let args = sig.types.iter().map(|&t| {
            let objs = self.instance.of_type(t);
            objs[rng.random_range(0..objs.len())]
        });
        Some(GroundAtom::new(sig.symbol, args.collect::<Vec<_>>()))
    }

    fn action_name(&self, a: &GroundAtom) -> String {
        let v = &self.domain.vocab;
        let name = if a.symbol.index() < v.num_symbols() {
            v.symbol(a.symbol).name.clone()
        } else {
            format!("#{}", a.symbol.0)
        };
        let args: Vec<&str> = a.args.iter().map(|&o| v.object_name(o)).collect();
        format!("{name}({})", args.join(" "))
    }

    fn firing(
        &self,
        c: &Ctx,
        action: &GroundAtom,
    ) -> Result<Option<(usize, Vec<ObjectId>)>, SimError> {
        self.check_action(action)?;
        match self.applicability_in(c, action) {
            Applicability::Inapplicable => Ok(None),
            Applicability::Applicable { operator, binding } => Ok(Some((operator, binding))),
            Applicability::Ambiguous { count } => Err(SimError::Ambiguous {
                action: self.action_name(action),
                count,
            }),
        }
    }

    /// Every successor of `state` under `action` with its probability,
    /// sorted by state; equal successors are merged. An inapplicable action
    /// has the one outcome `state`.
    pub fn outcomes(
        &self,
        state: &State,
        action: &GroundAtom,
    ) -> Result<Vec<(f64, State)>, SimError> {
        let c = self.ctx(state);
        let Some((op, mut env)) = self.firing(&c, action)? else {
            return Ok(vec![(1.0, state.clone())]);
        };
        let op = &self.domain.operators[op];
        let too_many = || SimError::TooManyOutcomes {
            action: self.action_name(action),
        };
        let dist = self
            .dist(&c, &op.eff, &op.vars, &mut env)
            .ok_or_else(too_many)?;
        Ok(crate::changes::merge(
            dist.into_iter()
                .filter(|(p, _)| *p > 0.0)
                .map(|(p, ch)| (p, state.apply(&ch.adds, &ch.dels))),
        ))
    }

    /// The distribution of the changes of `e` (`None`: too many outcomes).
    fn dist(&self, c: &Ctx, e: &Eff, vars: &[VarDecl], env: &mut Vec<ObjectId>) -> Option<Dist> {
        use crate::changes::{combine, mix};
        Some(match e {
            Eff::Add(a) => vec![(1.0, Change::add(ground(a, env)))],
            Eff::Del(a) => vec![(1.0, Change::del(ground(a, env)))],
            Eff::And(es) => {
                let mut acc: Dist = vec![(1.0, Change::default())];
                for x in es {
                    let d = self.dist(c, x, vars, env)?;
                    acc = combine(&acc, &d, MAX_OUTCOMES)?;
                }
                acc
            }
            Eff::Prob(bs) => {
                let mut parts = Vec::new();
                for (p, x) in bs {
                    parts.push((*p, self.dist(c, x, vars, env)?));
                }
                mix(parts, MAX_OUTCOMES)?
            }
            Eff::When(cond, x) => {
                if self.holds(c, cond, vars, env) {
                    self.dist(c, x, vars, env)?
                } else {
                    vec![(1.0, Change::default())]
                }
            }
            Eff::Forall(vs, x) => {
                let doms: Vec<&[ObjectId]> = vs
                    .iter()
                    .map(|&v| self.instance.of_type(vars[v as usize].ty))
                    .collect();
                let mut acc: Dist = vec![(1.0, Change::default())];
                for b in product(&doms) {
                    for (&v, &o) in vs.iter().zip(&b) {
                        env[v as usize] = o;
                    }
                    let d = self.dist(c, x, vars, env)?;
                    acc = combine(&acc, &d, MAX_OUTCOMES)?;
                }
                for &v in vs {
                    env[v as usize] = ObjectId::NONE;
                }
                acc
            }
        })
    }

    /// One successor of `state` under `action`, drawn with `rng` (one
    /// uniform number per `probabilistic` effect met, in the order of the
    /// effect tree).
    pub fn sample<R: Rng + ?Sized>(
        &self,
        state: &State,
        action: &GroundAtom,
        rng: &mut R,
    ) -> Result<State, SimError> {
        let c = self.ctx(state);
        let Some((op, mut env)) = self.firing(&c, action)? else {
            return Ok(state.clone());
        };
        let op = &self.domain.operators[op];
        let mut ch = Change::default();
        self.draw(&c, &op.eff, &op.vars, &mut env, rng, &mut ch);
        ch.normalize();
        Ok(state.apply(&ch.adds, &ch.dels))
    }

    fn draw<R: Rng + ?Sized>(
        &self,
        c: &Ctx,
        e: &Eff,
        vars: &[VarDecl],
        env: &mut Vec<ObjectId>,
        rng: &mut R,
        out: &mut Change,
    ) {
        match e {
            Eff::Add(a) => out.adds.push(ground(a, env)),
            Eff::Del(a) => out.dels.push(ground(a, env)),
            Eff::And(es) => es.iter().for_each(|x| self.draw(c, x, vars, env, rng, out)),
            Eff::Prob(bs) => {
                let u: f64 = rng.random();
                let mut acc = 0.0;
                for (p, x) in bs {
                    acc += p;
                    if u < acc {
                        self.draw(c, x, vars, env, rng, out);
                        break;
                    }
                }
            }
            Eff::When(cond, x) => {
                if self.holds(c, cond, vars, env) {
                    self.draw(c, x, vars, env, rng, out);
                }
            }
            Eff::Forall(vs, x) => {
                let doms: Vec<&[ObjectId]> = vs
                    .iter()
                    .map(|&v| self.instance.of_type(vars[v as usize].ty))
                    .collect();
                for b in product(&doms) {
                    for (&v, &o) in vs.iter().zip(&b) {
                        env[v as usize] = o;
                    }
                    self.draw(c, x, vars, env, rng, out);
                }
                for &v in vs {
                    env[v as usize] = ObjectId::NONE;
                }
            }
        }
    }

    /// Does `state` satisfy the problem's goal? (`false` without a goal.)
    pub fn goal_reached(&self, state: &State) -> bool {
        let g = &self.instance.goal;
        let Some(f) = &g.formula else {
            return false;
        };
        let c = self.ctx(state);
        let mut env = vec![ObjectId::NONE; g.vars.len()];
        self.holds(&c, f, &g.vars, &mut env)
    }

    /// Does the ground formula `f` (over the variables `vars`, all
    /// quantified) hold in `state`?
    pub fn holds_in(&self, state: &State, f: &Cond, vars: &[VarDecl]) -> bool {
        let c = self.ctx(state);
        let mut env = vec![ObjectId::NONE; vars.len()];
        self.holds(&c, f, vars, &mut env)
    }
}

/// Are the objects pairwise distinct?
fn distinct(args: &[ObjectId]) -> bool {
    args.iter().enumerate().all(|(i, a)| !args[..i].contains(a))
}
