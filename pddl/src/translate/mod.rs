//! The exact NID rules of a domain.
//!
//! Each operator becomes one rule per equality case ([`cases`]) and per
//! combination of the truth values of its `when` conditions:
//!
//! * **action**: the action symbol over the action literal's variables
//!   (equal ones merged: `stack(X, X)` is a case of its own);
//! * **context**: the type literal of every variable (`block(X)`; none for
//!   `object`), the guard `is-c(V)` of every constant (constants become
//!   variables), the precondition's literals, `X != Y` where the case keeps
//!   two variables apart and NID semantics does not already (deictic
//!   references always differ from the action's arguments), and the `when`
//!   conditions of the combination, positive or negated. Formulas that are
//!   not literals become auxiliary derived predicates ([`clauses`]).
//!   Parameters not in the action literal are deictic references: NID
//!   semantics wants them bound uniquely, as pddlgym does;
//! * **outcomes**: the effect tree evaluated under the combination:
//!   `and` multiplies, `probabilistic` mixes (the remaining probability is
//!   the no-change outcome), outcomes with equal changes are merged; each
//!   outcome lists the atoms it adds and the atoms it deletes and does not
//!   add, without those the context already makes true (false);
//! * **noise** 0, and default rules "no change" with probability 1: an
//!   action no operator applies to changes nothing.
//!
//! Refused: `forall` in an effect (an outcome changes a fixed set of atoms),
//! more than 4096 equality cases or 12 distinct `when` conditions in one
//! operator.

pub mod cases;
pub mod clauses;

use crate::domain::Domain;
use crate::error::PddlError;
use crate::ir::{Cond, Eff, Operator, RTerm, TypeId, Types, VarDecl};
use cases::{Case, Role, RuleVar};
use clauses::{AsLiteral, Guard, Scope};
use relkin_engine::{
    Atom, Definition, Deriver, Literal, ObjectId, SymbolId, Term, VarId, Vocabulary,
};
use relkin_rules::{DefaultRule, Outcome, Rule, RuleSet};
use std::collections::{BTreeMap, BTreeSet};

/// Largest number of equality cases of one operator.
pub const MAX_CASES: usize = 4096;
/// Largest number of distinct `when` conditions of one operator.
pub const MAX_WHEN: usize = 12;
/// Largest number of outcomes of one rule.
pub const MAX_RULE_OUTCOMES: usize = 4096;

/// The translator's state: the vocabulary being extended and the auxiliary
/// predicates made so far.
pub struct Tx<'a> {
    /// The vocabulary (the domain's, plus auxiliary predicates and `object`).
    pub vocab: Vocabulary,
    types: &'a Types,
    guards: &'a [(ObjectId, SymbolId)],
    object_pred: Option<SymbolId>,
    /// Auxiliary predicates by (arity, clauses), for reuse.
    aux: BTreeMap<(u32, Vec<Vec<Literal>>), SymbolId>,
}

/// Translate `dom` into rules, setting `dom.rules` (and, on success,
/// extending its vocabulary by the auxiliary predicates and definitions).
pub(crate) fn translate_domain(dom: &mut Domain) {
    let mut tx = Tx {
        vocab: dom.vocab.clone(),
        types: &dom.types,
        guards: &dom.constant_guards,
        object_pred: None,
        aux: BTreeMap::new(),
    };
    let res = tx.domain(dom);
    let (vocab, object_pred) = (tx.vocab, tx.object_pred);
    match res {
        Ok(rs) => {
            dom.vocab = vocab;
            dom.object_predicate = object_pred;
            dom.rules = Ok(rs);
        }
        Err(e) => dom.rules = Err(e),
    }
}

/// An effect tree whose `when` conditions are numbered.
enum TEff {
    Add(Atom),
    Del(Atom),
    And(Vec<TEff>),
    Prob(Vec<(f64, TEff)>),
    When(usize, Box<TEff>),
}

fn teff(e: &Eff, conds: &mut Vec<Cond>) -> TEff {
    let atom =
        |a: &crate::ir::RAtom| Atom::new(a.symbol, a.args.iter().map(|t| clauses::rule_term(*t)));
    match e {
        Eff::Add(a) => TEff::Add(atom(a)),
        Eff::Del(a) => TEff::Del(atom(a)),
        Eff::And(es) => TEff::And(es.iter().map(|x| teff(x, conds)).collect()),
        Eff::Prob(bs) => TEff::Prob(bs.iter().map(|(p, x)| (*p, teff(x, conds))).collect()),
        Eff::When(c, x) => {
            conds.push(c.clone());
            let i = conds.len() - 1;
            TEff::When(i, Box::new(teff(x, conds)))
        }
        Eff::Forall(..) => unreachable!("refused before"),
    }
}

type LChange = crate::changes::Change<Atom>;

/// The distribution of the changes of `t` when the `when` conditions have
/// the values `when` (`None`: too many outcomes).
fn dist(t: &TEff, when: &[bool]) -> Option<Vec<(f64, LChange)>> {
    use crate::changes::{combine, mix};
    Some(match t {
        TEff::Add(a) => vec![(1.0, LChange::add(a.clone()))],
        TEff::Del(a) => vec![(1.0, LChange::del(a.clone()))],
        TEff::And(es) => {
            let mut acc = vec![(1.0, LChange::default())];
            for x in es {
                acc = combine(&acc, &dist(x, when)?, MAX_RULE_OUTCOMES)?;
            }
            acc
        }
        TEff::Prob(bs) => {
            let mut parts = Vec::new();
            for (p, x) in bs {
                parts.push((*p, dist(x, when)?));
            }
            mix(parts, MAX_RULE_OUTCOMES)?
        }
        TEff::When(i, x) => {
            if when[*i] {
                dist(x, when)?
            } else {
                vec![(1.0, LChange::default())]
            }
        }
    })
}

/// Resolve equalities between rule variables (equal if they are the same
/// variable in this case, else different) and fold constants.
fn simplify(c: &Cond, rule: &dyn Fn(u32) -> bool) -> Cond {
    match c {
        Cond::Atom(_) => c.clone(),
        Cond::Eq(a, b) => {
            if a == b {
                return Cond::TRUE;
            }
            match (a, b) {
                (RTerm::Var(x), RTerm::Var(y)) if rule(*x) && rule(*y) => Cond::FALSE,
                _ => c.clone(),
            }
        }
        Cond::Not(x) => {
            let x = simplify(x, rule);
            match x.constant() {
                Some(b) => {
                    if b {
                        Cond::FALSE
                    } else {
                        Cond::TRUE
                    }
                }
                None => Cond::Not(Box::new(x)),
            }
        }
        Cond::And(xs) | Cond::Or(xs) => {
            let and = matches!(c, Cond::And(_));
            let mut out = Vec::new();
            for x in xs {
                let x = simplify(x, rule);
                match x.constant() {
                    Some(b) if b == and => {}
                    Some(_) => return if and { Cond::FALSE } else { Cond::TRUE },
                    None => out.push(x),
                }
            }
            if out.len() == 1 {
                return out.pop().expect("one");
            }
            if and { Cond::And(out) } else { Cond::Or(out) }
        }
        Cond::Exists(vs, x) => Cond::Exists(vs.clone(), Box::new(simplify(x, rule))),
        Cond::Forall(vs, x) => Cond::Forall(vs.clone(), Box::new(simplify(x, rule))),
    }
}

fn simplify_eff(e: &Eff, rule: &dyn Fn(u32) -> bool) -> Eff {
    match e {
        Eff::Add(_) | Eff::Del(_) => e.clone(),
        Eff::And(es) => Eff::And(es.iter().map(|x| simplify_eff(x, rule)).collect()),
        Eff::Prob(bs) => Eff::Prob(
            bs.iter()
                .map(|(p, x)| (*p, simplify_eff(x, rule)))
                .collect(),
        ),
        Eff::When(c, x) => Eff::When(simplify(c, rule), Box::new(simplify_eff(x, rule))),
        Eff::Forall(vs, x) => Eff::Forall(vs.clone(), Box::new(simplify_eff(x, rule))),
    }
}

fn has_forall(e: &Eff) -> bool {
    match e {
        Eff::Forall(..) => true,
        Eff::Add(_) | Eff::Del(_) => false,
        Eff::And(es) => es.iter().any(has_forall),
        Eff::Prob(bs) => bs.iter().any(|(_, x)| has_forall(x)),
        Eff::When(_, x) => has_forall(x),
    }
}

/// Where the first `forall` of an effect is.
fn first_forall(e: &crate::ast::Effect) -> Option<relkin_engine::io::Pos> {
    use crate::ast::Effect as E;
    match e {
        E::Forall(_, _, at) => Some(at.0),
        E::Add(_) | E::Del(..) => None,
        E::And(es, _) => es.iter().find_map(first_forall),
        E::Prob(bs, _) => bs.iter().find_map(|(_, x)| first_forall(x)),
        E::When(_, x, _) => first_forall(x),
    }
}

/// Equalities `(= ?u ?v)` anywhere in a formula.
fn equalities(c: &Cond, out: &mut Vec<(u32, u32)>) {
    match c {
        Cond::Eq(RTerm::Var(a), RTerm::Var(b)) if a != b => out.push((*a, *b)),
        Cond::Atom(_) | Cond::Eq(..) => {}
        Cond::Not(x) | Cond::Exists(_, x) | Cond::Forall(_, x) => equalities(x, out),
        Cond::And(xs) | Cond::Or(xs) => xs.iter().for_each(|x| equalities(x, out)),
    }
}

fn eff_parts<'e>(
    e: &'e Eff,
    conds: &mut Vec<&'e Cond>,
    adds: &mut Vec<&'e crate::ir::RAtom>,
    dels: &mut Vec<&'e crate::ir::RAtom>,
) {
    match e {
        Eff::Add(a) => adds.push(a),
        Eff::Del(a) => dels.push(a),
        Eff::And(es) => es.iter().for_each(|x| eff_parts(x, conds, adds, dels)),
        Eff::Prob(bs) => bs.iter().for_each(|(_, x)| eff_parts(x, conds, adds, dels)),
        Eff::When(c, x) => {
            conds.push(c);
            eff_parts(x, conds, adds, dels);
        }
        Eff::Forall(_, x) => eff_parts(x, conds, adds, dels),
    }
}

fn contradictory(ctx: &[Literal]) -> bool {
    ctx.iter()
        .any(|l| relkin_rules::canon::contradicts_any(l, ctx))
}

impl Tx<'_> {
    fn domain(&mut self, dom: &Domain) -> Result<RuleSet, PddlError> {
        for d in &dom.derived {
            let arity = self.vocab.symbol(d.symbol).arity as usize;
            let vars = &d.vars;
            let head = |v: u32| ((v as usize) < arity).then(|| Guard::Type(vars[v as usize].ty));
            let name = self.vocab.symbol(d.symbol).name.clone();
            let s = Scope {
                vars,
                head: &head,
                hint: &name,
                pos: d.pos,
                derived: true,
            };
            let clauses = self.definition(&d.body, arity, &s)?;
            self.vocab
                .set_definition(d.symbol, Definition::Clauses(clauses));
        }
        let mut rules = Vec::new();
        for op in &dom.operators {
            rules.extend(self.operator(dom, op)?);
        }
        if let Err(e) = Deriver::new(&self.vocab) {
            return Err(PddlError::invalid(
                dom.ast.at.0,
                &dom.ast.name,
                format!("the derived predicates cannot be evaluated: {e}"),
            ));
        }
        let exact = DefaultRule {
            no_change: 1.0,
            noise: 0.0,
            rewards: (None, None),
        };
        Ok(RuleSet {
            default: exact.clone(),
            action_defaults: dom
                .actions
                .iter()
                .map(|a| (a.symbol, exact.clone()))
                .collect(),
            rules,
            numbers: None,
        })
    }

    fn operator(&mut self, dom: &Domain, op: &Operator) -> Result<Vec<Rule>, PddlError> {
        if has_forall(&op.eff) {
            let at = dom
                .ast
                .actions
                .iter()
                .find(|a| a.name == op.name)
                .and_then(|a| a.effect.as_ref())
                .and_then(first_forall)
                .unwrap_or(op.pos);
            return Err(PddlError::unsupported(
                at,
                &op.name,
                "forall in an effect",
                &format!(
                    "operator `{}`: an NID outcome changes a fixed set of atoms",
                    op.name
                ),
            ));
        }
        let nv = op.vars.len();
        // Constants become variables (with guards).
        let mut consts: BTreeSet<ObjectId> = BTreeSet::new();
        let mut note = |a: &crate::ir::RAtom| {
            for t in &a.args {
                if let RTerm::Obj(o) = t {
                    consts.insert(*o);
                }
            }
        };
        op.pre.for_each_atom(&mut note);
        op.eff.for_each_atom(&mut note);
        for t in &op.action_args {
            if let RTerm::Obj(o) = t {
                consts.insert(*o);
            }
        }
        let consts: Vec<ObjectId> = consts.into_iter().collect();
        let mut vars: Vec<VarDecl> = op.vars.clone();
        for &o in &consts {
            vars.push(VarDecl {
                name: dom.vocab.object_name(o).to_string(),
                ty: dom.constant_type(o).unwrap_or(TypeId::OBJECT),
            });
        }
        let to_var = |t: RTerm| match t {
            RTerm::Obj(o) => RTerm::Var((nv + consts.binary_search(&o).expect("collected")) as u32),
            v => v,
        };
        let pattern: Vec<u32> = op
            .action_args
            .iter()
            .map(|&t| match to_var(t) {
                RTerm::Var(v) => v,
                RTerm::Obj(_) => unreachable!(),
            })
            .collect();
        let pre = op.pre.map_terms(&to_var);
        let eff = op.eff.map_terms(&to_var);
        // The rule-level variables: used parameters and constants.
        let mut used = BTreeSet::new();
        pre.collect_vars(&mut used);
        eff.collect_vars(&mut used);
        used.extend(pattern.iter().copied());
        let ids: Vec<u32> = used
            .into_iter()
            .filter(|&v| (v as usize) < op.params || (v as usize) >= nv)
            .collect();
        let idx = |v: u32| ids.binary_search(&v).ok();
        let rv: Vec<RuleVar> = ids
            .iter()
            .map(|&v| RuleVar {
                ty: vars[v as usize].ty,
                role: match pattern.iter().position(|&p| p == v) {
                    Some(p) => Role::Action(p),
                    None if (v as usize) >= nv => Role::Const(consts[v as usize - nv]),
                    None => Role::Free,
                },
            })
            .collect();
        // The pairs that matter.
        let mut pairs: Vec<(usize, usize)> = Vec::new();
        let mut eqs = Vec::new();
        let (mut conds, mut adds, mut dels) = (Vec::new(), Vec::new(), Vec::new());
        eff_parts(&eff, &mut conds, &mut adds, &mut dels);
        equalities(&pre, &mut eqs);
        for c in &conds {
            equalities(c, &mut eqs);
        }
        for (a, b) in eqs {
            if let (Some(x), Some(y)) = (idx(a), idx(b)) {
                pairs.push((x, y));
            }
        }
        for (i, a) in rv.iter().enumerate() {
            for (j, b) in rv.iter().enumerate() {
                if matches!(a.role, Role::Action(_))
                    && !matches!(b.role, Role::Action(_))
                    && cases::compatible(self.types, a, b)
                {
                    pairs.push((i, j));
                }
            }
        }
        for x in &adds {
            'del: for y in dels.iter().filter(|y| y.symbol == x.symbol) {
                let mut need = Vec::new();
                for (s, t) in x.args.iter().zip(&y.args) {
                    if let (RTerm::Var(a), RTerm::Var(b)) = (s, t)
                        && a != b
                    {
                        match (idx(*a), idx(*b)) {
                            (Some(i), Some(j)) if cases::compatible(self.types, &rv[i], &rv[j]) => {
                                need.push((i, j))
                            }
                            _ => continue 'del,
                        }
                    }
                }
                pairs.extend(need);
            }
        }
        let Some(cases) = cases::cases(self.types, &rv, &pairs, MAX_CASES) else {
            return Err(PddlError::unsupported(
                op.pos,
                &op.name,
                "too many equality cases",
                &format!(
                    "operator `{}` splits into more than {MAX_CASES} rules",
                    op.name
                ),
            ));
        };
        let mut out = Vec::new();
        for case in &cases {
            out.extend(self.case(op, &vars, &ids, case, &pattern, &pre, &eff)?);
        }
        Ok(out)
    }

    #[allow(clippy::too_many_arguments)]
    fn case(
        &mut self,
        op: &Operator,
        vars: &[VarDecl],
        ids: &[u32],
        case: &Case,
        pattern: &[u32],
        pre: &Cond,
        eff: &Eff,
    ) -> Result<Vec<Rule>, PddlError> {
        let idx = |v: u32| ids.binary_search(&v).ok();
        let sigma = |t: RTerm| match t {
            RTerm::Var(v) => match idx(v) {
                Some(i) => RTerm::Var(ids[case.rep[i]]),
                None => t,
            },
            o => o,
        };
        let is_rule = |v: u32| idx(v).is_some();
        let pre = simplify(&pre.map_terms(&sigma), &is_rule);
        let eff = simplify_eff(&eff.map_terms(&sigma), &is_rule);
        let pattern: Vec<u32> = pattern
            .iter()
            .map(|&v| ids[case.rep[idx(v).expect("rule variable")]])
            .collect();
        let guard_of = |v: u32| -> Option<Guard> {
            let i = idx(v)?;
            Some(match case.constant[i] {
                Some(o) => Guard::Const(o),
                None => Guard::Type(case.ty[i]),
            })
        };
        let scope = Scope {
            vars,
            head: &guard_of,
            hint: &op.name,
            pos: op.pos,
            derived: false,
        };
        let reps: BTreeSet<u32> = (0..ids.len()).map(|i| ids[case.rep[i]]).collect();
        let mut ctx: Vec<Literal> = Vec::new();
        for &r in &reps {
            let term = Term::var(VarId(r));
            match guard_of(r).expect("rule variable") {
                Guard::Const(o) => ctx.push(self.guard_literal(Guard::Const(o), term)),
                Guard::Type(t) if t != TypeId::OBJECT => {
                    ctx.push(self.guard_literal(Guard::Type(t), term))
                }
                Guard::Type(_) => {}
            }
        }
        let parts: Vec<Cond> = match pre {
            Cond::And(xs) => xs,
            x => vec![x],
        };
        for c in &parts {
            match self.as_literal(c, false, &scope)? {
                AsLiteral::Static(true) => {}
                AsLiteral::Static(false) => return Ok(Vec::new()),
                AsLiteral::Lit(l) => ctx.push(l),
            }
        }
        for &(a, b) in &case.distinct {
            ctx.push(Literal::Distinct(
                Term::var(VarId(ids[a])),
                Term::var(VarId(ids[b])),
            ));
        }
        ctx.sort();
        ctx.dedup();
        if contradictory(&ctx) {
            return Ok(Vec::new());
        }
        // The `when` conditions, decided where the context decides them.
        let mut conds = Vec::new();
        let tree = teff(&eff, &mut conds);
        let mut decided: Vec<Option<bool>> = Vec::new();
        let mut open: Vec<Literal> = Vec::new();
        let mut which: Vec<(usize, bool)> = Vec::new();
        for c in &conds {
            match self.as_literal(c, false, &scope)? {
                AsLiteral::Static(b) => {
                    decided.push(Some(b));
                    which.push((0, false));
                }
                AsLiteral::Lit(l) => {
                    let neg = l.negation().expect("predicate literal");
                    if ctx.contains(&l) || ctx.contains(&neg) {
                        decided.push(Some(ctx.contains(&l)));
                        which.push((0, false));
                    } else if let Some(k) = open.iter().position(|x| *x == l) {
                        decided.push(None);
                        which.push((k, true));
                    } else if let Some(k) = open.iter().position(|x| *x == neg) {
                        decided.push(None);
                        which.push((k, false));
                    } else {
                        open.push(l);
                        decided.push(None);
                        which.push((open.len() - 1, true));
                    }
                }
            }
        }
        if open.len() > MAX_WHEN {
            return Err(PddlError::unsupported(
                op.pos,
                &op.name,
                "too many `when` conditions",
                &format!("operator `{}` has more than {MAX_WHEN}", op.name),
            ));
        }
        let mut rules = Vec::new();
        for mask in 0u32..(1u32 << open.len()) {
            let mut ctx2 = ctx.clone();
            for (k, l) in open.iter().enumerate() {
                if mask >> k & 1 == 1 {
                    ctx2.push(l.clone());
                } else {
                    ctx2.push(l.negation().expect("predicate literal"));
                }
            }
            let when: Vec<bool> = decided
                .iter()
                .zip(&which)
                .map(|(d, &(k, pos))| d.unwrap_or((mask >> k & 1 == 1) == pos))
                .collect();
            let Some(d) = dist(&tree, &when) else {
                return Err(PddlError::unsupported(
                    op.pos,
                    &op.name,
                    "too many outcomes",
                    &format!("operator `{}` has more than {MAX_RULE_OUTCOMES}", op.name),
                ));
            };
            // Deictic references of type `object` need a positive literal.
            for &r in &reps {
                let term = Term::var(VarId(r));
                let action = pattern.contains(&r);
                let bound = ctx2.iter().any(|l| {
                    matches!(l, Literal::Pred { positive: true, atom } if atom.args.contains(&term))
                });
                if !action && !bound {
                    let g = guard_of(r).expect("rule variable");
                    ctx2.push(self.guard_literal(g, term));
                }
            }
            rules.push(self.rule(op.action, &pattern, &reps, ctx2, d));
        }
        Ok(rules)
    }

    /// Assemble a rule: number its variables (action arguments first) and
    /// turn changes into outcome literals.
    fn rule(
        &self,
        action: SymbolId,
        pattern: &[u32],
        reps: &BTreeSet<u32>,
        mut ctx: Vec<Literal>,
        d: Vec<(f64, LChange)>,
    ) -> Rule {
        let mut order: Vec<u32> = Vec::new();
        for &v in pattern {
            if !order.contains(&v) {
                order.push(v);
            }
        }
        for &r in reps {
            if !order.contains(&r) {
                order.push(r);
            }
        }
        let map = |t: Term| match t.as_var() {
            Some(v) => Term::var(VarId(
                order.iter().position(|&x| x == v.0).expect("rule variable") as u32,
            )),
            None => t,
        };
        ctx.sort();
        ctx.dedup();
        let mut outcomes: BTreeMap<Vec<Literal>, f64> = BTreeMap::new();
        for (p, crate::changes::Change { adds, dels }) in d {
            if p <= 0.0 {
                continue;
            }
            let mut lits: Vec<Literal> = Vec::new();
            for a in &adds {
                let l = Literal::pos(a.clone());
                if !ctx.contains(&l) {
                    lits.push(l);
                }
            }
            for a in dels.iter().filter(|a| !adds.contains(a)) {
                let l = Literal::neg(a.clone());
                if !ctx.contains(&l) {
                    lits.push(l);
                }
            }
            let mut lits: Vec<Literal> = lits.iter().map(|l| l.map_terms(map)).collect();
            lits.sort();
            *outcomes.entry(lits).or_insert(0.0) += p;
        }
        let mut context: Vec<Literal> = ctx.iter().map(|l| l.map_terms(map)).collect();
        relkin_rules::canon::sort_context(&mut context);
        Rule {
            action: Atom::new(action, pattern.iter().map(|&v| map(Term::var(VarId(v))))),
            context,
            outcomes: outcomes
                .into_iter()
                .map(|(literals, probability)| Outcome {
                    literals,
                    probability,
                    reward: None,
                })
                .collect(),
            noise: 0.0,
            noise_reward: None,
        }
    }
}
