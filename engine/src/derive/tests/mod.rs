//! Tests of the deriver: hand-checked worlds, semantics of every kind of
//! definition, and a differential test against a naive fixpoint.

use super::*;
use crate::ids::{ObjectId, VarId};
use crate::literal::{Atom, GroundAtom, Literal, Term};
use crate::state::State;
use crate::value::{Cmp, Value};
use crate::vocab::{Definition, Quantifier, Range};
use hashbrown::HashMap;
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::{BTreeMap, BTreeSet};

// -----------------------------------------------------------------------
// Helpers.

fn v(i: u32) -> Term {
    Term::var(VarId(i))
}
fn atom(s: SymbolId, vars: &[u32]) -> Atom {
    Atom::new(s, vars.iter().map(|&i| v(i)))
}
fn pos(s: SymbolId, vars: &[u32]) -> Literal {
    Literal::pos(atom(s, vars))
}
fn neg(s: SymbolId, vars: &[u32]) -> Literal {
    Literal::neg(atom(s, vars))
}
fn cmp(s: SymbolId, vars: &[u32], c: Cmp, x: f64) -> Literal {
    Literal::Cmp {
        atom: atom(s, vars),
        cmp: c,
        value: Value(x),
    }
}
const X: u32 = 0;
const Y: u32 = 1;
const Z: u32 = 2;

fn prim(voc: &mut Vocabulary, name: &str, arity: u32) -> SymbolId {
    voc.declare(name, arity, SymbolKind::Primitive, Range::Binary)
        .unwrap()
}
fn func(voc: &mut Vocabulary, name: &str, arity: u32) -> SymbolId {
    voc.declare(name, arity, SymbolKind::Primitive, Range::Integers)
        .unwrap()
}
fn derived(
    voc: &mut Vocabulary,
    name: &str,
    arity: u32,
    range: Range,
    def: Definition,
) -> SymbolId {
    let id = voc
        .declare(name, arity, SymbolKind::Derived, range)
        .unwrap();
    voc.set_definition(id, def);
    id
}
fn exists(body: Vec<Literal>) -> Definition {
    Definition::Conjunction {
        quantifier: Quantifier::Exists,
        body,
    }
}
fn all(body: Vec<Literal>) -> Definition {
    Definition::Conjunction {
        quantifier: Quantifier::All,
        body,
    }
}

/// Parse a libPRADA literal list (`on(65 60) size(60)=4 inhandNil()`),
/// interning objects by name.
fn parse(voc: &mut Vocabulary, line: &str) -> Vec<Fact> {
    let mut facts = Vec::new();
    let mut rest = line.trim();
    while !rest.is_empty() {
        let open = rest.find('(').expect("(");
        let close = rest.find(')').expect(")");
        let name = rest[..open].trim_matches(|c: char| c.is_whitespace() || c == ',');
        let sym = voc
            .lookup(name)
            .unwrap_or_else(|| panic!("unknown symbol {name}"));
        let args: Vec<ObjectId> = rest[open + 1..close]
            .split([' ', ','])
            .filter(|a| !a.is_empty())
            .map(|a| voc.intern_object(a))
            .collect();
        rest = &rest[close + 1..];
        let value = if let Some(r) = rest.strip_prefix('=') {
            let end = r.find(char::is_whitespace).unwrap_or(r.len());
            let x: f64 = r[..end].parse().unwrap();
            rest = &r[end..];
            Value(x)
        } else {
            Value(1.0)
        };
        facts.push(Fact {
            atom: GroundAtom::new(sym, args),
            value,
        });
        rest = rest.trim_start();
    }
    facts
}

fn show_fact(voc: &Vocabulary, f: &Fact) -> String {
    let s = voc.symbol(f.atom.symbol);
    let args: Vec<&str> = f.atom.args.iter().map(|&o| voc.object_name(o)).collect();
    if s.is_function() {
        format!("{}({})={}", s.name, args.join(" "), f.value)
    } else {
        format!("{}({})", s.name, args.join(" "))
    }
}

/// The facts of derived symbols, as text.
fn derived_text(voc: &Vocabulary, facts: &[Fact]) -> BTreeSet<String> {
    facts
        .iter()
        .filter(|f| voc.symbol(f.atom.symbol).kind == SymbolKind::Derived)
        .map(|f| show_fact(voc, f))
        .collect()
}

fn set(items: &[&str]) -> BTreeSet<String> {
    items.iter().map(|s| s.to_string()).collect()
}

fn derive_text(voc: &mut Vocabulary, line: &str) -> BTreeSet<String> {
    let facts = parse(voc, line);
    let d = Deriver::new(voc).unwrap();
    let out = d.derive(voc, facts).unwrap();
    assert!(
        out.windows(2).all(|w| w[0].atom < w[1].atom),
        "sorted, deduplicated"
    );
    derived_text(voc, &out)
}

mod oracle;
mod random;
mod semantics;
mod worlds;
