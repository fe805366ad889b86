//! Name resolution: formulas and effects of the syntax tree to the
//! resolved form of [`crate::ir`], against a vocabulary, the types and the
//! objects in scope.

use crate::ast::{self, AtomF, Formula, Term, TypedName};
use crate::domain::PredKind;
use crate::error::PddlError;
use crate::ir::{Cond, Eff, RAtom, RTerm, TypeId, Types, VarDecl};
use relkin_engine::{ObjectId, Vocabulary};
use std::collections::BTreeMap;

fn invalid(at: ast::At, token: &str, message: impl Into<String>) -> PddlError {
    PddlError::invalid(at.0, token, message)
}

/// The types of typed names.
pub(crate) fn type_ids(types: &Types, names: &[TypedName]) -> Result<Vec<TypeId>, PddlError> {
    names
        .iter()
        .map(|t| {
            types
                .lookup(&t.ty)
                .ok_or_else(|| invalid(t.at, &t.ty, format!("unknown type `{}`", t.ty)))
        })
        .collect()
}

/// Resolves names of formulas and effects against the vocabulary.
pub(crate) struct Resolver<'a> {
    pub vocab: &'a mut Vocabulary,
    pub types: &'a Types,
    pub preds: &'a BTreeMap<String, PredKind>,
    /// Names of objects (constants, and a problem's objects) that terms may use.
    pub objects: &'a BTreeMap<String, ObjectId>,
    /// The variable table being filled.
    pub vars: Vec<VarDecl>,
    /// Variables in scope: (name, index).
    pub scope: Vec<(String, u32)>,
}

impl<'a> Resolver<'a> {
    /// A resolver with an empty variable table.
    pub fn new(
        vocab: &'a mut Vocabulary,
        types: &'a Types,
        preds: &'a BTreeMap<String, PredKind>,
        objects: &'a BTreeMap<String, ObjectId>,
    ) -> Resolver<'a> {
        Resolver {
            vocab,
            types,
            preds,
            objects,
            vars: Vec::new(),
            scope: Vec::new(),
        }
    }

    pub fn ty(&self, t: &TypedName) -> Result<TypeId, PddlError> {
        self.types
            .lookup(&t.ty)
            .ok_or_else(|| invalid(t.at, &t.ty, format!("unknown type `{}`", t.ty)))
    }

    /// Declare variables and bring them into scope; returns their indices.
    pub fn bind(&mut self, vs: &[TypedName]) -> Result<Vec<u32>, PddlError> {
        let mut out = Vec::new();
        for v in vs {
            let ty = self.ty(v)?;
            let i = self.vars.len() as u32;
            self.vars.push(VarDecl {
                name: v.name.clone(),
                ty,
            });
            self.scope.push((v.name.clone(), i));
            out.push(i);
        }
        Ok(out)
    }

    fn unbind(&mut self, n: usize) {
        let k = self.scope.len() - n;
        self.scope.truncate(k);
    }

    fn term(&self, t: &Term, at: ast::At) -> Result<RTerm, PddlError> {
        match t {
            Term::Var(v) => self
                .scope
                .iter()
                .rev()
                .find(|(n, _)| n == v)
                .map(|&(_, i)| RTerm::Var(i))
                .ok_or_else(|| invalid(at, v, format!("unknown variable `{v}`"))),
            Term::Name(n) => self
                .objects
                .get(n)
                .map(|&o| RTerm::Obj(o))
                .ok_or_else(|| invalid(at, n, format!("unknown object or constant `{n}`"))),
        }
    }

    pub fn atom(&self, a: &AtomF) -> Result<(RAtom, PredKind), PddlError> {
        let kind = *self
            .preds
            .get(&a.pred)
            .ok_or_else(|| invalid(a.at, &a.pred, format!("undeclared predicate `{}`", a.pred)))?;
        let symbol = self.vocab.lookup(&a.pred).expect("declared predicate");
        let arity = self.vocab.symbol(symbol).arity as usize;
        if arity != a.args.len() {
            return Err(invalid(
                a.at,
                &a.pred,
                format!(
                    "`{}` takes {arity} argument{}, got {}",
                    a.pred,
                    if arity == 1 { "" } else { "s" },
                    a.args.len()
                ),
            ));
        }
        let args = a
            .args
            .iter()
            .map(|t| self.term(t, a.at))
            .collect::<Result<_, _>>()?;
        Ok((RAtom { symbol, args }, kind))
    }

    pub fn cond(&mut self, f: &Formula) -> Result<Cond, PddlError> {
        Ok(match f {
            Formula::Atom(a) => {
                let (r, kind) = self.atom(a)?;
                if kind == PredKind::Action {
                    return Err(PddlError::unsupported(
                        a.at.0,
                        &a.pred,
                        "an action predicate inside a nested formula",
                        "pddlgym's action literal must be a conjunct of the precondition",
                    ));
                }
                Cond::Atom(r)
            }
            Formula::Eq(a, b, at) => Cond::Eq(self.term(a, *at)?, self.term(b, *at)?),
            Formula::Not(x, _) => Cond::Not(Box::new(self.cond(x)?)),
            Formula::And(xs, _) => {
                Cond::And(xs.iter().map(|x| self.cond(x)).collect::<Result<_, _>>()?)
            }
            Formula::Or(xs, _) => {
                Cond::Or(xs.iter().map(|x| self.cond(x)).collect::<Result<_, _>>()?)
            }
            Formula::Imply(a, b, _) => {
                Cond::Or(vec![Cond::Not(Box::new(self.cond(a)?)), self.cond(b)?])
            }
            Formula::Exists(vs, body, _) | Formula::Forall(vs, body, _) => {
                let idx = self.bind(vs)?;
                let b = self.cond(body);
                self.unbind(vs.len());
                let b = Box::new(b?);
                if matches!(f, Formula::Exists(..)) {
                    Cond::Exists(idx, b)
                } else {
                    Cond::Forall(idx, b)
                }
            }
        })
    }

    pub fn eff(&mut self, e: &ast::Effect) -> Result<Eff, PddlError> {
        let lit = |r: &Self, a: &AtomF| -> Result<RAtom, PddlError> {
            let (x, kind) = r.atom(a)?;
            match kind {
                PredKind::Primitive => Ok(x),
                PredKind::Derived => Err(invalid(
                    a.at,
                    &a.pred,
                    format!("derived predicate `{}` in an effect", a.pred),
                )),
                PredKind::Action => Err(invalid(
                    a.at,
                    &a.pred,
                    format!("action predicate `{}` in an effect", a.pred),
                )),
            }
        };
        Ok(match e {
            ast::Effect::Add(a) => Eff::Add(lit(self, a)?),
            ast::Effect::Del(a, _) => Eff::Del(lit(self, a)?),
            ast::Effect::And(xs, _) => {
                Eff::And(xs.iter().map(|x| self.eff(x)).collect::<Result<_, _>>()?)
            }
            ast::Effect::Prob(bs, _) => Eff::Prob(
                bs.iter()
                    .map(|(p, x)| Ok((p.value, self.eff(x)?)))
                    .collect::<Result<_, PddlError>>()?,
            ),
            ast::Effect::When(c, x, _) => Eff::When(self.cond(c)?, Box::new(self.eff(x)?)),
            ast::Effect::Forall(vs, x, _) => {
                let idx = self.bind(vs)?;
                let b = self.eff(x);
                self.unbind(vs.len());
                Eff::Forall(idx, Box::new(b?))
            }
        })
    }
}
