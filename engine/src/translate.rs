//! Moving literals from one vocabulary to another by name: a rules file
//! read with its own `symbols:` section, planned with in a PDDL domain's
//! vocabulary, refers to the same symbols and objects under other ids.

use crate::ids::SymbolId;
use crate::literal::{Atom, Literal, Term};
use crate::vocab::Vocabulary;
use std::fmt;

/// Why a literal cannot be moved: its symbol is missing from the target
/// vocabulary or declared there with another arity or kind.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TranslateError {
    /// The symbol's name.
    pub name: String,
    /// What is wrong with it.
    pub problem: String,
}

impl fmt::Display for TranslateError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "symbol `{}` {}", self.name, self.problem)
    }
}

impl std::error::Error for TranslateError {}

/// Maps the symbols of `from` onto the symbols of the same name in `to`
/// (same arity and kind required) and interns `from`'s objects into `to`
/// by name; variables are kept.
pub struct Translation<'a> {
    from: &'a Vocabulary,
    to: &'a mut Vocabulary,
    symbols: Vec<Option<SymbolId>>,
}

impl<'a> Translation<'a> {
    /// A translation from `from` to `to`.
    pub fn new(from: &'a Vocabulary, to: &'a mut Vocabulary) -> Translation<'a> {
        let n = from.symbols().count();
        Translation {
            from,
            to,
            symbols: vec![None; n],
        }
    }

    /// The symbol of `to` with the name of `s` in `from`.
    pub fn symbol(&mut self, s: SymbolId) -> Result<SymbolId, TranslateError> {
        if let Some(Some(t)) = self.symbols.get(s.index()) {
            return Ok(*t);
        }
        let sym = self.from.symbol(s);
        let err = |problem: String| TranslateError {
            name: sym.name.clone(),
            problem,
        };
        let t = self
            .to
            .lookup(&sym.name)
            .ok_or_else(|| err("is not in the target vocabulary".into()))?;
        let ts = self.to.symbol(t);
        if ts.arity != sym.arity {
            return Err(err(format!(
                "has arity {} here but {} in the target vocabulary",
                sym.arity, ts.arity
            )));
        }
        if ts.kind != sym.kind {
            return Err(err(format!(
                "is {:?} here but {:?} in the target vocabulary",
                sym.kind, ts.kind
            )));
        }
        if ts.range != sym.range {
            return Err(err(format!(
                "has range {:?} here but {:?} in the target vocabulary",
                sym.range, ts.range
            )));
        }
        if let Some(slot) = self.symbols.get_mut(s.index()) {
            *slot = Some(t);
        }
        Ok(t)
    }

    /// The term: an object of `from` becomes the object of `to` with its
    /// name (interned if new); a variable stays.
    pub fn term(&mut self, t: Term) -> Term {
        match t.as_obj() {
            Some(o) => Term::obj(self.to.intern_object(self.from.object_name(o))),
            None => t,
        }
    }

    /// The atom with its symbol and objects moved.
    pub fn atom(&mut self, a: &Atom) -> Result<Atom, TranslateError> {
        let symbol = self.symbol(a.symbol)?;
        let args: Vec<Term> = a.args.iter().map(|&t| self.term(t)).collect();
        Ok(Atom::new(symbol, args))
    }

    /// The literal with its symbols and objects moved.
    pub fn literal(&mut self, l: &Literal) -> Result<Literal, TranslateError> {
        Ok(match l {
            Literal::Pred { atom, positive } => Literal::Pred {
                atom: self.atom(atom)?,
                positive: *positive,
            },
            Literal::Cmp { atom, cmp, value } => Literal::Cmp {
                atom: self.atom(atom)?,
                cmp: *cmp,
                value: *value,
            },
            Literal::AnyValue { atom } => Literal::AnyValue {
                atom: self.atom(atom)?,
            },
            Literal::Offset { atom, delta } => Literal::Offset {
                atom: self.atom(atom)?,
                delta: *delta,
            },
            Literal::Distinct(a, b) => Literal::Distinct(self.term(*a), self.term(*b)),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vocab::{Range, SymbolKind};

    fn vocab(symbols: &[(&str, u32, SymbolKind)], objects: &[&str]) -> Vocabulary {
        let mut v = Vocabulary::new();
        for &(n, a, k) in symbols {
            v.declare(n, a, k, Range::Binary).unwrap();
        }
        for o in objects {
            v.intern_object(o);
        }
        v
    }

    #[test]
    fn symbols_and_objects_move_by_name_and_variables_stay() {
        use SymbolKind::*;
        let from = vocab(
            &[("on", 2, Primitive), ("clear", 1, Primitive)],
            &["a", "b"],
        );
        let mut to = vocab(
            &[
                ("clear", 1, Primitive),
                ("table", 0, Primitive),
                ("on", 2, Primitive),
            ],
            &["b", "c"],
        );
        let (on, a) = (from.lookup("on").unwrap(), from.lookup_object("a").unwrap());
        let l = Literal::neg(Atom::new(
            on,
            [Term::obj(a), Term::var(crate::VarId::from(0))],
        ));
        let m = Translation::new(&from, &mut to).literal(&l).unwrap();
        let Literal::Pred { atom, positive } = &m else {
            panic!("{m:?}")
        };
        assert!(!positive);
        assert_eq!(atom.symbol, to.lookup("on").unwrap());
        assert_ne!(atom.symbol, on, "the ids differ, so the test can fail");
        assert_eq!(atom.args[0].as_obj(), to.lookup_object("a"));
        assert_eq!(to.num_objects(), 3, "a interned after b, c");
        assert_eq!(atom.args[1], Term::var(crate::VarId::from(0)));
    }

    #[test]
    fn missing_or_different_symbols_are_named() {
        use SymbolKind::*;
        let from = vocab(&[("on", 2, Primitive), ("move", 1, Action)], &[]);
        let mut to = vocab(&[("on", 3, Primitive)], &[]);
        let mut t = Translation::new(&from, &mut to);
        let e = t.symbol(from.lookup("on").unwrap()).unwrap_err();
        assert_eq!(
            e.to_string(),
            "symbol `on` has arity 2 here but 3 in the target vocabulary"
        );
        let e = t.symbol(from.lookup("move").unwrap()).unwrap_err();
        assert_eq!(
            e.to_string(),
            "symbol `move` is not in the target vocabulary"
        );
    }
}
