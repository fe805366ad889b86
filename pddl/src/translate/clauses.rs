//! Formulas as Datalog clauses: the bodies of derived predicates, and the
//! auxiliary derived predicates that stand for the parts of preconditions
//! and `when` conditions that are not literals (`or`, `exists`, `forall`,
//! `imply`, negated conjunctions).
//!
//! A formula is put in negation normal form and then in disjunctive normal
//! form: one clause per disjunct, `exists` variables become clause
//! variables (with their type literal), `forall x. φ` becomes the negation
//! of an auxiliary predicate for the counterexample `exists x. ¬φ`
//! (stratified negation). Equalities substitute quantified variables; a
//! constant becomes a clause variable with its guard `is-<c>`. Every
//! variable of a clause gets a positive literal (its type, its guard or
//! `object`), as Datalog's range restriction wants.

use super::Tx;
use crate::error::PddlError;
use crate::ir::{Cond, RTerm, TypeId, VarDecl};
use relkin_engine::io::Pos;
use relkin_engine::{
    Atom, Definition, Literal, ObjectId, Range, SymbolId, SymbolKind, Term, VarId,
};
use smallvec::SmallVec;
use std::collections::BTreeMap;

/// Largest number of clauses a conjunction is multiplied out to before
/// its disjunctive parts get auxiliary predicates of their own.
const MAX_CLAUSES: usize = 64;

/// What a head variable of an auxiliary predicate (or a derived predicate)
/// is known to be.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Guard {
    /// An object of this type.
    Type(TypeId),
    /// This constant.
    Const(ObjectId),
}

/// An element of a clause before variables are numbered.
#[derive(Clone, Debug, PartialEq)]
enum Item {
    Lit(SymbolId, SmallVec<[RTerm; 3]>, bool),
    Eq(RTerm, RTerm),
    Neq(RTerm, RTerm),
    /// A quantified variable's type.
    Type(u32),
}

/// How to read the variables of a formula.
pub struct Scope<'a> {
    /// The variable table (types of quantified variables).
    pub vars: &'a [VarDecl],
    /// The head variables' guards: `Some` for the variables that are
    /// arguments of the predicate being defined (the rule's variables).
    pub head: &'a dyn Fn(u32) -> Option<Guard>,
    /// A name for auxiliary predicates (the schema's name).
    pub hint: &'a str,
    /// Where to report problems.
    pub pos: Pos,
    /// `true` inside the body of a derived predicate of the domain, whose
    /// head variables may not be equated.
    pub derived: bool,
}

/// A formula as a literal of the rule's context.
pub enum AsLiteral {
    /// The formula is always true or always false (given the types).
    Static(bool),
    /// The literal (over the formula's head variables).
    Lit(Literal),
}

type Dnf = Vec<Vec<Item>>;

impl Tx<'_> {
    fn type_literal(&mut self, t: TypeId, term: Term) -> Option<Literal> {
        self.types.predicate[t.index()].map(|s| Literal::pos(Atom::new(s, [term])))
    }

    /// The `object` predicate, declared on first use.
    pub fn object_pred(&mut self) -> SymbolId {
        if let Some(s) = self.object_pred {
            return s;
        }
        let name = crate::domain::fresh_name(&self.vocab, "object");
        let s = self
            .vocab
            .declare(&name, 1, SymbolKind::Primitive, Range::Binary)
            .expect("fresh name");
        self.object_pred = Some(s);
        s
    }

    /// The positive literal that says what a variable is: its guard, its
    /// type, or `object`.
    pub fn guard_literal(&mut self, g: Guard, term: Term) -> Literal {
        match g {
            Guard::Const(o) => Literal::pos(Atom::new(self.constant_guard(o), [term])),
            Guard::Type(t) => match self.type_literal(t, term) {
                Some(l) => l,
                None => Literal::pos(Atom::new(self.object_pred(), [term])),
            },
        }
    }

    fn constant_guard(&self, o: ObjectId) -> SymbolId {
        self.guards
            .iter()
            .find(|g| g.0 == o)
            .map(|g| g.1)
            .expect("every constant used has a guard")
    }

    /// The formula (negated if `neg`) as a literal: itself if it is an atom
    /// or a negated atom, else an auxiliary derived predicate over its head
    /// variables.
    pub fn as_literal(&mut self, c: &Cond, neg: bool, s: &Scope) -> Result<AsLiteral, PddlError> {
        match c {
            Cond::Atom(a) if a.args.iter().all(|t| matches!(t, RTerm::Var(_))) => {
                return Ok(AsLiteral::Lit(Literal::Pred {
                    atom: Atom::new(a.symbol, a.args.iter().map(|t| rule_term(*t))),
                    positive: !neg,
                }));
            }
            Cond::Not(x) => return self.as_literal(x, !neg, s),
            // A quantifier is the auxiliary predicate of an `exists`, or its
            // negation: ¬∃v.φ, ∀v.φ = ¬∃v.¬φ, ¬∀v.φ = ∃v.¬φ.
            Cond::Exists(vs, x) if neg => {
                return self.negated(&Cond::Exists(vs.clone(), x.clone()), s);
            }
            Cond::Forall(vs, x) => {
                let counter = Cond::Exists(vs.clone(), Box::new(Cond::Not(x.clone())));
                return if neg {
                    self.as_literal(&counter, false, s)
                } else {
                    self.negated(&counter, s)
                };
            }
            _ => {}
        }
        if let Some(b) = c.constant() {
            return Ok(AsLiteral::Static(b != neg));
        }
        // The head: the formula's free variables (rule variables, or
        // variables quantified further out).
        let mut free = std::collections::BTreeSet::new();
        free_vars(c, &mut Vec::new(), &mut free);
        let head: Vec<u32> = free.into_iter().collect();
        let dnf = self.dnf(c, neg, s)?;
        let mut clauses: Vec<Vec<Literal>> = Vec::new();
        for items in dnf {
            match self.finalize(items, &head, s)? {
                None => {}
                Some((_, true)) => return Ok(AsLiteral::Static(true)),
                Some((lits, false)) => clauses.push(lits),
            }
        }
        if clauses.is_empty() {
            return Ok(AsLiteral::Static(false));
        }
        clauses.sort();
        clauses.dedup();
        let arity = head.len() as u32;
        let sym = match self.aux.get(&(arity, clauses.clone())) {
            Some(&s) => s,
            None => {
                let name = crate::domain::fresh_name(
                    &self.vocab,
                    &format!("{}-c{}", s.hint, self.aux.len()),
                );
                let sym = self
                    .vocab
                    .declare(&name, arity, SymbolKind::Derived, Range::Binary)
                    .expect("fresh name");
                self.vocab
                    .set_definition(sym, Definition::Clauses(clauses.clone()));
                self.aux.insert((arity, clauses), sym);
                sym
            }
        };
        Ok(AsLiteral::Lit(Literal::pos(Atom::new(
            sym,
            head.iter().map(|&v| Term::var(VarId(v))),
        ))))
    }

    /// The negation of `c`'s positive literal.
    fn negated(&mut self, c: &Cond, s: &Scope) -> Result<AsLiteral, PddlError> {
        Ok(match self.as_literal(c, false, s)? {
            AsLiteral::Static(b) => AsLiteral::Static(!b),
            AsLiteral::Lit(l) => AsLiteral::Lit(l.negation().expect("predicate literal")),
        })
    }

    /// The clauses of a derived predicate's body; the head variables are
    /// `0..arity` of `s.vars`.
    pub fn definition(
        &mut self,
        body: &Cond,
        arity: usize,
        s: &Scope,
    ) -> Result<Vec<Vec<Literal>>, PddlError> {
        let head: Vec<u32> = (0..arity as u32).collect();
        let mut out = Vec::new();
        for items in self.dnf(body, false, s)? {
            if let Some((lits, _)) = self.finalize(items, &head, s)? {
                out.push(lits);
            }
        }
        out.sort();
        out.dedup();
        Ok(out)
    }

    fn dnf(&mut self, c: &Cond, neg: bool, s: &Scope) -> Result<Dnf, PddlError> {
        Ok(match c {
            Cond::Atom(a) => vec![vec![Item::Lit(a.symbol, a.args.clone(), !neg)]],
            Cond::Eq(a, b) => vec![vec![if neg {
                Item::Neq(*a, *b)
            } else {
                Item::Eq(*a, *b)
            }]],
            Cond::Not(x) => self.dnf(x, !neg, s)?,
            Cond::And(xs) | Cond::Or(xs) => {
                let conj = matches!(c, Cond::And(_)) != neg;
                if !conj {
                    let mut out = Vec::new();
                    for x in xs {
                        out.extend(self.dnf(x, neg, s)?);
                    }
                    return Ok(out);
                }
                let parts: Vec<Dnf> = xs
                    .iter()
                    .map(|x| self.dnf(x, neg, s))
                    .collect::<Result<_, _>>()?;
                let size = parts.iter().try_fold(1usize, |a, p| a.checked_mul(p.len()));
                let parts = if size.is_some_and(|n| n <= MAX_CLAUSES) {
                    parts
                } else {
                    // Too many clauses: the disjunctive parts become
                    // auxiliary predicates.
                    let mut out = Vec::new();
                    for (x, p) in xs.iter().zip(parts) {
                        if p.len() <= 1 {
                            out.push(p);
                            continue;
                        }
                        out.push(match self.as_literal(x, neg, s)? {
                            AsLiteral::Static(true) => vec![Vec::new()],
                            AsLiteral::Static(false) => Vec::new(),
                            AsLiteral::Lit(l) => vec![vec![item_of(&l)]],
                        });
                    }
                    out
                };
                let mut acc: Dnf = vec![Vec::new()];
                for p in parts {
                    let mut next = Vec::with_capacity(acc.len() * p.len());
                    for a in &acc {
                        for b in &p {
                            let mut x = a.clone();
                            x.extend(b.iter().cloned());
                            next.push(x);
                        }
                    }
                    acc = next;
                }
                acc
            }
            Cond::Exists(vs, x) | Cond::Forall(vs, x) => {
                let existential = matches!(c, Cond::Exists(..)) != neg;
                if existential {
                    let mut out = self.dnf(x, neg, s)?;
                    for clause in &mut out {
                        clause.extend(vs.iter().map(|&v| Item::Type(v)));
                    }
                    out
                } else {
                    // ∀v. φ  =  ¬∃v. ¬φ   (and ¬∃v. φ for a negated exists).
                    let inner = if matches!(c, Cond::Forall(..)) {
                        Cond::Exists(vs.clone(), Box::new(Cond::Not(x.clone())))
                    } else {
                        Cond::Exists(vs.clone(), x.clone())
                    };
                    match self.as_literal(&inner, false, s)? {
                        AsLiteral::Static(b) => {
                            if b {
                                Vec::new()
                            } else {
                                vec![Vec::new()]
                            }
                        }
                        AsLiteral::Lit(l) => {
                            let neg_l = l.negation().expect("predicate literal");
                            vec![vec![item_of(&neg_l)]]
                        }
                    }
                }
            }
        })
    }

    /// Number the variables of a clause (head variables `0..head.len()`,
    /// then the clause's own) and make it range-restricted. `None`: the
    /// clause is false; the flag: the clause says nothing but the head's
    /// guards (it is true).
    fn finalize(
        &mut self,
        items: Vec<Item>,
        head: &[u32],
        s: &Scope,
    ) -> Result<Option<(Vec<Literal>, bool)>, PddlError> {
        let is_head = |t: RTerm| matches!(t, RTerm::Var(v) if head.contains(&v));
        // Head variables that are variables of the rule: two of them in one
        // equality case are different objects.
        let is_rule = |t: RTerm| {
            !s.derived && matches!(t, RTerm::Var(v) if head.contains(&v) && (s.head)(v).is_some())
        };
        // Substitution by equalities: quantified variables take the value of
        // what they are equated with.
        let mut subst: BTreeMap<u32, RTerm> = BTreeMap::new();
        let resolve = |subst: &BTreeMap<u32, RTerm>, mut t: RTerm| {
            while let RTerm::Var(v) = t {
                match subst.get(&v) {
                    Some(&u) => t = u,
                    None => break,
                }
            }
            t
        };
        for it in &items {
            if let Item::Eq(a, b) = it {
                let (a, b) = (resolve(&subst, *a), resolve(&subst, *b));
                if a == b {
                    continue;
                }
                match (a, b) {
                    (RTerm::Var(v), other) if !is_head(a) => {
                        subst.insert(v, other);
                    }
                    (other, RTerm::Var(v)) if !is_head(b) => {
                        subst.insert(v, other);
                    }
                    (RTerm::Obj(_), RTerm::Obj(_)) => return Ok(None),
                    // Distinct rule variables of one equality case.
                    _ if is_rule(a) && is_rule(b) => return Ok(None),
                    _ => {
                        return Err(PddlError::unsupported(
                            s.pos,
                            "=",
                            "an equality between two variables bound outside a `forall`, or between arguments of a derived predicate",
                            "",
                        ));
                    }
                }
            }
        }
        let mut lits: Vec<(SymbolId, Vec<RTerm>, bool)> = Vec::new();
        let mut distinct: Vec<(RTerm, RTerm)> = Vec::new();
        let mut typed: Vec<(TypeId, RTerm)> = Vec::new();
        for it in items {
            match it {
                Item::Lit(sym, args, pos) => {
                    lits.push((sym, args.iter().map(|&t| resolve(&subst, t)).collect(), pos))
                }
                Item::Eq(..) => {}
                Item::Neq(a, b) => {
                    let (a, b) = (resolve(&subst, a), resolve(&subst, b));
                    match (a, b) {
                        _ if a == b => return Ok(None),
                        (RTerm::Obj(_), RTerm::Obj(_)) => {}
                        _ if is_rule(a) && is_rule(b) => {}
                        _ => distinct.push((a.min(b), a.max(b))),
                    }
                }
                Item::Type(v) => {
                    typed.push((s.vars[v as usize].ty, resolve(&subst, RTerm::Var(v))))
                }
            }
        }
        // Number the variables: head first, then the clause's own variables
        // and constants in order of appearance.
        let mut ids: Vec<RTerm> = head.iter().map(|&v| RTerm::Var(v)).collect();
        let mut id_of = |t: RTerm| -> Term {
            let i = match ids.iter().position(|&x| x == t) {
                Some(i) => i,
                None => {
                    ids.push(t);
                    ids.len() - 1
                }
            };
            Term::var(VarId(i as u32))
        };
        let mut out: Vec<Literal> = Vec::new();
        for (sym, args, pos) in &lits {
            let atom = Atom::new(*sym, args.iter().map(|&t| id_of(t)));
            out.push(Literal::Pred {
                atom,
                positive: *pos,
            });
        }
        for (a, b) in &distinct {
            out.push(Literal::Distinct(id_of(*a), id_of(*b)));
        }
        let mut typed_lits = Vec::new();
        for (t, term) in &typed {
            typed_lits.push((*t, id_of(*term)));
        }
        let only_head_guards = out.is_empty() && typed.is_empty();
        for (t, term) in typed_lits {
            if let Some(l) = self.type_literal(t, term) {
                out.push(l);
            }
        }
        // Range restriction: every variable in a positive literal.
        for (i, &id) in ids.iter().enumerate() {
            let term = Term::var(VarId(i as u32));
            let bound = out.iter().any(|l| {
                matches!(l, Literal::Pred { positive: true, atom } if atom.args.contains(&term))
            });
            let guard = match id {
                RTerm::Obj(o) => Some(Guard::Const(o)),
                RTerm::Var(v) if i < head.len() => {
                    Some((s.head)(v).unwrap_or(Guard::Type(s.vars[v as usize].ty)))
                }
                RTerm::Var(v) => Some(Guard::Type(s.vars[v as usize].ty)),
            };
            if let Some(Guard::Const(o)) = guard {
                out.push(self.guard_literal(Guard::Const(o), term));
            } else if !bound && let Some(g) = guard {
                out.push(self.guard_literal(g, term));
            }
        }
        out.sort();
        out.dedup();
        if out
            .iter()
            .any(|l| relkin_rules::canon::contradicts_any(l, &out))
        {
            return Ok(None);
        }
        Ok(Some((out, only_head_guards)))
    }
}

/// A term of the rule level (variables keep their schema index).
pub fn rule_term(t: RTerm) -> Term {
    match t {
        RTerm::Var(v) => Term::var(VarId(v)),
        RTerm::Obj(_) => unreachable!("constants are variables at the rule level"),
    }
}

fn item_of(l: &Literal) -> Item {
    match l {
        Literal::Pred { atom, positive } => Item::Lit(
            atom.symbol,
            atom.args
                .iter()
                .map(|t| RTerm::Var(t.as_var().expect("variable").0))
                .collect(),
            *positive,
        ),
        _ => unreachable!("auxiliary literals are predicates"),
    }
}

/// The free variables of a formula (`bound`: the quantified ones in scope).
fn free_vars(c: &Cond, bound: &mut Vec<u32>, out: &mut std::collections::BTreeSet<u32>) {
    fn note(t: &RTerm, bound: &[u32], out: &mut std::collections::BTreeSet<u32>) {
        if let RTerm::Var(v) = t
            && !bound.contains(v)
        {
            out.insert(*v);
        }
    }
    match c {
        Cond::Atom(a) => a.args.iter().for_each(|t| note(t, bound, out)),
        Cond::Eq(a, b) => {
            note(a, bound, out);
            note(b, bound, out);
        }
        Cond::Not(x) => free_vars(x, bound, out),
        Cond::And(xs) | Cond::Or(xs) => xs.iter().for_each(|x| free_vars(x, bound, out)),
        Cond::Exists(vs, x) | Cond::Forall(vs, x) => {
            let n = bound.len();
            bound.extend(vs);
            free_vars(x, bound, out);
            bound.truncate(n);
        }
    }
}
