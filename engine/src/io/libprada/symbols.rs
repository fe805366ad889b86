//! libPRADA symbols files: `name arity kind range [values] [<-- definition]`
//! per line.

use super::literal::{RawLiteral, parse_raw_list, resolve_abstract, resolve_symbol, write_literal};
use super::{is_blank, is_comment};
use crate::ids::{SymbolId, VarId};
use crate::io::common::{RawCmp, check_definitions, libprada_var_name};
use crate::io::error::{ParseError, Pos, WriteError};
use crate::io::lexer::{LineCursor, fmt_value, lines, parse_number};
use crate::literal::{Atom, Literal, Term};
use crate::value::Value;
use crate::vocab::{Definition, Quantifier, Range, Symbol, SymbolKind, Vocabulary};
use hashbrown::HashMap;
use std::fmt::Write as _;

struct Decl<'a> {
    id: SymbolId,
    line: u32,
    text: &'a str,
    kind_word: &'a str,
    kind_at: usize,
    def_at: Option<usize>,
}

/// Read a libPRADA symbols file (`name arity kind range [values] [<-- definition]`
/// per line). Symbols keep their declaration order (the reference re-sorts
/// them; the order is not observable in any output we compare). Definitions
/// may refer to symbols declared later. Cyclic definitions are an error.
pub fn read_symbols(text: &str) -> Result<Vocabulary, ParseError> {
    let mut vocab = Vocabulary::new();
    let mut decls: Vec<Decl<'_>> = Vec::new();
    for (n, line) in lines(text) {
        if is_blank(line) || is_comment(line) {
            continue;
        }
        let mut c = LineCursor::new(line, n);
        c.skip_ws();
        if c.peek() == Some('[') {
            return Err(c.error(
                "argument types blocks (`[…]`) are not supported (the reference cannot read them either)",
            ));
        }
        let name_at = c.offset();
        let name = c.take_while(|ch| !ch.is_whitespace());
        if name.starts_with(|ch: char| ch.is_uppercase()) {
            return Err(c.error_at(
                name_at,
                name,
                format!("symbol name `{name}` starts with an upper-case letter"),
            ));
        }
        c.skip_ws();
        let arity_at = c.offset();
        let arity_tok = c.take_while(|ch| !ch.is_whitespace());
        let arity: u32 = match arity_tok.parse() {
            Ok(a) if arity_tok.bytes().all(|b| b.is_ascii_digit()) => a,
            _ => {
                return Err(c.error_at(
                    arity_at,
                    crate::io::lexer::token_at(line, arity_at),
                    format!(
                        "expected the arity of `{name}` (a non-negative integer), found `{}`",
                        crate::io::error::show_token(crate::io::lexer::token_at(line, arity_at))
                    ),
                ));
            }
        };
        c.skip_ws();
        let kind_at = c.offset();
        let kind_word = c.take_while(|ch| !ch.is_whitespace());
        let kind = match kind_word {
            "action" => SymbolKind::Action,
            "primitive" => SymbolKind::Primitive,
            "conjunction"
            | "transclosure"
            | "count"
            | "sum"
            | "avg"
            | "max"
            | "function_change"
            | "function_reward"
            | "function_difference" => SymbolKind::Derived,
            _ => {
                return Err(c.error_at(
                    kind_at,
                    crate::io::lexer::token_at(line, kind_at),
                    format!(
                        "unknown symbol type `{}` (expected action, primitive, conjunction, transclosure, count, sum, avg, max, function_change, function_reward or function_difference)",
                        crate::io::error::show_token(crate::io::lexer::token_at(line, kind_at))
                    ),
                ));
            }
        };
        c.skip_ws();
        let range_at = c.offset();
        let range_word = c.take_while(|ch| !ch.is_whitespace() && ch != '[');
        let mut range = match range_word {
            "binary" => Range::Binary,
            "integer_set" => Range::IntegerSet((0..=5).collect()),
            "integers" => Range::Integers,
            "reals" => Range::Reals,
            _ => {
                return Err(c.error_at(
                    range_at,
                    crate::io::lexer::token_at(line, range_at),
                    format!(
                        "unknown range `{}` (expected binary, integer_set, integers or reals)",
                        crate::io::error::show_token(crate::io::lexer::token_at(line, range_at))
                    ),
                ));
            }
        };
        c.skip_ws();
        if c.peek() == Some('[') {
            if !matches!(range, Range::IntegerSet(_)) {
                return Err(c.error("a value list `[…]` is only allowed after `integer_set`"));
            }
            let open = c.offset();
            c.bump();
            let mut vals = Vec::new();
            loop {
                c.skip_ws();
                if c.eat(',') {
                    continue;
                }
                if c.eat(']') {
                    break;
                }
                if c.peek().is_none() {
                    return Err(c.error_at(open, "[", "unclosed value list (expected `]`)"));
                }
                let at = c.offset();
                let tok = c.take_while(|ch| !(ch.is_whitespace() || ch == ',' || ch == ']'));
                match tok.parse::<i64>() {
                    Ok(v) => vals.push(v),
                    Err(_) => {
                        return Err(c.error_at(
                            at,
                            tok,
                            format!("bad integer `{tok}` in the value list of `{name}`"),
                        ));
                    }
                }
            }
            range = Range::IntegerSet(vals);
            c.skip_ws();
        }
        let def_at = if c.eat_str("<--") {
            Some(c.offset())
        } else {
            None
        };
        if kind == SymbolKind::Derived && def_at.is_none() {
            return Err(c.error(format!(
                "`{name}` is a {kind_word}: its definition must follow `<--`"
            )));
        }
        let id = vocab
            .add(Symbol {
                name: name.to_string(),
                arity,
                kind,
                range,
                definition: None,
            })
            .map_err(|e| c.error_at(name_at, name, e.to_string()))?;
        decls.push(Decl {
            id,
            line: n,
            text: line,
            kind_word,
            kind_at,
            def_at: if kind == SymbolKind::Derived {
                def_at
            } else {
                None
            },
        });
    }
    let mut at_line: HashMap<SymbolId, Pos> = HashMap::new();
    for d in &decls {
        let Some(def_at) = d.def_at else { continue };
        let mut c = LineCursor::new(d.text, d.line);
        c.set_offset(def_at);
        let def = read_definition(&mut c, &vocab, d)?;
        at_line.insert(d.id, c.pos_of(d.kind_at));
        vocab.set_definition(d.id, def);
    }
    if let Err((s, msg)) = check_definitions(&vocab) {
        let pos = at_line.get(&s).copied().unwrap_or_default();
        return Err(ParseError::new(pos, &vocab.symbol(s).name, msg));
    }
    Ok(vocab)
}

/// Skip tokens that start with an upper-case letter (or are digits, as the
/// reference's writer puts before `Sum`); return them.
fn skip_upper<'a>(c: &mut LineCursor<'a>) -> Vec<&'a str> {
    let mut out = Vec::new();
    loop {
        c.skip_ws();
        let save = c.offset();
        let tok = c.take_while(|ch| !ch.is_whitespace());
        let upper = (tok.starts_with(|ch: char| ch.is_ascii_uppercase())
            || (!tok.is_empty() && tok.bytes().all(|b| b.is_ascii_digit())))
            && !tok.contains('(');
        if upper {
            out.push(tok);
        } else {
            c.set_offset(save);
            return out;
        }
    }
}

fn read_definition(
    c: &mut LineCursor<'_>,
    vocab: &Vocabulary,
    d: &Decl<'_>,
) -> Result<Definition, ParseError> {
    let me = vocab.symbol(d.id);
    let name = me.name.clone();
    let arity = me.arity;
    let check_vars =
        |c: &LineCursor<'_>, raw: &RawLiteral<'_>, l: &Literal| -> Result<(), ParseError> {
            if let Some(a) = l.atom()
                && vocab.symbol(a.symbol).kind == SymbolKind::Action
            {
                return Err(ParseError::new(
                    c.pos_of(raw.name_at),
                    raw.name,
                    format!("action `{}` cannot appear in a definition", raw.name),
                ));
            }
            if matches!(l, Literal::Offset { .. }) {
                return Err(ParseError::new(
                    c.pos_of(raw.start),
                    &c.text()[raw.start..raw.end],
                    "an offset `+=` cannot appear in a definition",
                ));
            }
            Ok(())
        };
    let lits = |c: &mut LineCursor<'_>| -> Result<Vec<Literal>, ParseError> {
        let raws = parse_raw_list(c)?;
        let mut out = Vec::with_capacity(raws.len());
        for r in &raws {
            let l = resolve_abstract(c, vocab, r)?;
            check_vars(c, r, &l)?;
            out.push(l);
        }
        Ok(out)
    };
    let base_symbol =
        |c: &mut LineCursor<'_>, want_function: bool| -> Result<SymbolId, ParseError> {
            c.skip_ws();
            let at = c.offset();
            let b = c.take_while(|ch| !ch.is_whitespace() && ch != '#');
            if b.is_empty() {
                return Err(c.error(format!("expected the base symbol of `{name}`")));
            }
            let s = vocab.lookup(b).ok_or_else(|| {
                c.error_at(
                    at,
                    b,
                    format!("unknown symbol `{b}` (not declared in the symbols file)"),
                )
            })?;
            if want_function && !vocab.symbol(s).is_function() {
                return Err(c.error_at(
                    at,
                    b,
                    format!("`{b}` is not a function (non-binary) symbol"),
                ));
            }
            c.skip_ws();
            if !(c.peek().is_none() || c.peek() == Some('#')) {
                return Err(c.error(format!(
                    "unexpected `{}` after the base symbol",
                    crate::io::error::show_token(c.token())
                )));
            }
            Ok(s)
        };
    let kw = |c: &mut LineCursor<'_>, word: &str, required: bool| -> Result<(), ParseError> {
        let ups = skip_upper(c);
        if ups.contains(&word) || !required {
            Ok(())
        } else {
            Err(c.error(format!("expected `{word}` in the definition of `{name}`")))
        }
    };
    Ok(match d.kind_word {
        "conjunction" => {
            let ups = skip_upper(c);
            let mut quantifier = Quantifier::Exists;
            for u in ups {
                if u.starts_with('A') {
                    quantifier = Quantifier::All;
                } else if u.starts_with('E') {
                    quantifier = Quantifier::Exists;
                }
            }
            Definition::Conjunction {
                quantifier,
                body: lits(c)?,
            }
        }
        "transclosure" => {
            c.skip_ws();
            if !c.eat('+') {
                return Err(c.error(format!(
                    "a transclosure is defined as `<-- + base`, found `{}`",
                    crate::io::error::show_token(c.token())
                )));
            }
            let at = c.offset();
            let base = base_symbol(c, false)?;
            let b = vocab.symbol(base);
            if arity != 2 || b.arity != 2 || !b.is_predicate() {
                return Err(c.error_at(
                    at,
                    &b.name,
                    format!("transclosure `{name}` needs arity 2 and a binary base predicate of arity 2 (`{}` has arity {})", b.name, b.arity),
                ));
            }
            Definition::TransClosure { base }
        }
        "count" => {
            kw(c, "Num", false)?;
            let raws = parse_raw_list(c)?;
            if raws.len() != 1 {
                return Err(c.error(format!(
                    "a count is defined by exactly one literal (`<-- Num Y lit`), found {}",
                    raws.len()
                )));
            }
            let l = resolve_abstract(c, vocab, &raws[0])?;
            check_vars(c, &raws[0], &l)?;
            Definition::Count { body: l }
        }
        "sum" => {
            kw(c, "Sum", true)?;
            Definition::Sum {
                base: base_symbol(c, true)?,
            }
        }
        "avg" => {
            kw(c, "Avg", false)?;
            Definition::Avg {
                base: base_symbol(c, true)?,
            }
        }
        "max" => {
            kw(c, "Max", false)?;
            Definition::Max {
                base: base_symbol(c, true)?,
            }
        }
        "function_change" => {
            kw(c, "Change", false)?;
            Definition::FunctionChange {
                base: base_symbol(c, true)?,
            }
        }
        "function_reward" => {
            kw(c, "Reward", false)?;
            c.skip_ws();
            let at = c.offset();
            let tok = c.take_while(|ch| !ch.is_whitespace());
            let value = parse_number(tok).ok_or_else(|| {
                c.error_at(at, tok, format!("bad number `{tok}`: a function_reward is defined as `<-- Reward value literals`"))
            })?;
            Definition::FunctionReward {
                value: Value(value),
                body: lits(c)?,
            }
        }
        _ => {
            // function_difference: f(X1) f(X2) restriction…
            let raws = parse_raw_list(c)?;
            if raws.len() < 2 {
                return Err(c.error(format!("a function_difference is defined by two literals of one function and restriction literals, found {}", raws.len())));
            }
            let mut atoms = Vec::new();
            for r in &raws[..2] {
                let s = resolve_symbol(c, vocab, r)?;
                let sy = vocab.symbol(s);
                if !sy.is_function() || r.negated || r.cmp.is_some() {
                    return Err(ParseError::new(
                        c.pos_of(r.start),
                        &c.text()[r.start..r.end],
                        format!(
                            "expected a function atom like `f(X)` (function_difference `{name}`)"
                        ),
                    ));
                }
                let mut with_cmp = r.clone();
                with_cmp.cmp = Some((RawCmp::Any, r.end));
                let l = resolve_abstract(c, vocab, &with_cmp)?;
                atoms.push(l.atom().expect("atom").clone());
            }
            if atoms[0].symbol != atoms[1].symbol {
                return Err(ParseError::new(
                    c.pos_of(raws[1].name_at),
                    raws[1].name,
                    format!(
                        "the two atoms of function_difference `{name}` must be of one function symbol"
                    ),
                ));
            }
            let mut restriction = Vec::new();
            for r in &raws[2..] {
                let l = resolve_abstract(c, vocab, r)?;
                check_vars(c, r, &l)?;
                restriction.push(l);
            }
            let second = atoms.pop().expect("two");
            let first = atoms.pop().expect("two");
            Definition::FunctionDifference {
                first,
                second,
                restriction,
            }
        }
    })
}

fn write_range(r: &Range, out: &mut String) {
    crate::io::common::write_range(r, ("integer_set [", " ", "]"), out);
}

fn free_vars(lits: &[&Literal], arity: u32) -> Vec<VarId> {
    let mut out: Vec<VarId> = Vec::new();
    for l in lits {
        for v in l.vars() {
            if v.0 >= arity && !out.contains(&v) {
                out.push(v);
            }
        }
    }
    out
}

/// Is `clauses` exactly the transitive closure of a base predicate:
/// `p(X,Y) :- b(X,Y).  p(X,Y) :- b(X,Z), p(Z,Y).` (either order)?
fn as_transclosure(me: SymbolId, clauses: &[Vec<Literal>]) -> Option<SymbolId> {
    let (x, y, z) = (
        Term::var(VarId(0)),
        Term::var(VarId(1)),
        Term::var(VarId(2)),
    );
    if clauses.len() != 2 {
        return None;
    }
    let pos = |l: &Literal| match l {
        Literal::Pred {
            atom,
            positive: true,
        } => Some(atom.clone()),
        _ => None,
    };
    let find = |base_clause: &Vec<Literal>, rec_clause: &Vec<Literal>| -> Option<SymbolId> {
        if base_clause.len() != 1 || rec_clause.len() != 2 {
            return None;
        }
        let b = pos(&base_clause[0])?;
        if b.args.as_slice() != [x, y] || b.symbol == me {
            return None;
        }
        let r0 = pos(&rec_clause[0])?;
        let r1 = pos(&rec_clause[1])?;
        let ok = (r0 == Atom::new(b.symbol, [x, z]) && r1 == Atom::new(me, [z, y]))
            || (r1 == Atom::new(b.symbol, [x, z]) && r0 == Atom::new(me, [z, y]));
        ok.then_some(b.symbol)
    };
    find(&clauses[0], &clauses[1]).or_else(|| find(&clauses[1], &clauses[0]))
}

/// Write a vocabulary as a libPRADA symbols file, in declaration order.
///
/// Datalog clauses are written as a `transclosure` when they are exactly a
/// transitive closure, and as an (existential) `conjunction` when there is a
/// single non-recursive clause and the arity is not 2 (for arity 2 libPRADA's
/// conjunction only relates distinct objects, so it is not equivalent); any
/// other clause set cannot be written. avg, max, function_change and
/// function_reward use our extension of the syntax (`<-- Avg f`, `<-- Max f`,
/// `<-- Change f`, `<-- Reward v literals`), which the reference cannot read.
pub fn write_symbols(vocab: &Vocabulary) -> Result<String, WriteError> {
    let mut out = String::new();
    for (id, s) in vocab.symbols() {
        let mut def = String::new();
        let kind = match (&s.kind, &s.definition) {
            (SymbolKind::Action, _) => "action",
            (SymbolKind::Primitive, _) => "primitive",
            (SymbolKind::Derived, None) => {
                return Err(WriteError::new(format!(
                    "derived symbol `{}` has no definition",
                    s.name
                )));
            }
            (SymbolKind::Derived, Some(d)) => write_definition(vocab, id, s, d, &mut def)?,
        };
        let _ = write!(out, "{} {} {} ", s.name, s.arity, kind);
        write_range(&s.range, &mut out);
        if !def.is_empty() {
            out.push_str("  <-- ");
            out.push_str(&def);
        }
        out.push('\n');
    }
    Ok(out)
}

fn write_lits(vocab: &Vocabulary, lits: &[Literal], out: &mut String) -> Result<(), WriteError> {
    for (i, l) in lits.iter().enumerate() {
        if i > 0 {
            out.push(' ');
        }
        if l.terms().iter().any(|t| !t.is_var()) {
            return Err(WriteError::new(
                "libPRADA definitions cannot mention objects",
            ));
        }
        write_literal(vocab, l, out)?;
    }
    Ok(())
}

fn write_definition(
    vocab: &Vocabulary,
    id: SymbolId,
    s: &Symbol,
    d: &Definition,
    out: &mut String,
) -> Result<&'static str, WriteError> {
    let var_list = |vars: Vec<VarId>, out: &mut String| -> Result<(), WriteError> {
        for v in vars {
            let n = libprada_var_name(v).ok_or_else(|| {
                WriteError::new(format!(
                    "too many variables in the definition of `{}`",
                    s.name
                ))
            })?;
            out.push_str(n);
            out.push(' ');
        }
        Ok(())
    };
    Ok(match d {
        Definition::Conjunction { quantifier, body } => {
            if *quantifier == Quantifier::All {
                out.push_str("All ");
                let refs: Vec<&Literal> = body.iter().collect();
                var_list(free_vars(&refs, s.arity), out)?;
                out.push(' ');
            }
            write_lits(vocab, body, out)?;
            "conjunction"
        }
        Definition::Clauses(clauses) => {
            if let Some(base) = as_transclosure(id, clauses) {
                let _ = write!(out, "+ {}", vocab.symbol(base).name);
                return Ok("transclosure");
            }
            let recursive = clauses
                .iter()
                .flatten()
                .any(|l| l.atom().is_some_and(|a| a.symbol == id));
            if clauses.len() == 1 && s.arity != 2 && !recursive {
                write_lits(vocab, &clauses[0], out)?;
                return Ok("conjunction");
            }
            return Err(WriteError::new(format!(
                "the Datalog clauses of `{}` cannot be written in libPRADA syntax (only a transitive closure, or a single non-recursive clause of arity other than 2)",
                s.name
            )));
        }
        Definition::TransClosure { base } => {
            let _ = write!(out, "+ {}", vocab.symbol(*base).name);
            "transclosure"
        }
        Definition::Count { body } => {
            out.push_str("Num ");
            var_list(free_vars(&[body], s.arity), out)?;
            out.push(' ');
            write_lits(vocab, std::slice::from_ref(body), out)?;
            "count"
        }
        Definition::Sum { base } => {
            let _ = write!(out, "Sum {}", vocab.symbol(*base).name);
            "sum"
        }
        Definition::Avg { base } => {
            let _ = write!(out, "Avg {}", vocab.symbol(*base).name);
            "avg"
        }
        Definition::Max { base } => {
            let _ = write!(out, "Max {}", vocab.symbol(*base).name);
            "max"
        }
        Definition::FunctionChange { base } => {
            let _ = write!(out, "Change {}", vocab.symbol(*base).name);
            "function_change"
        }
        Definition::FunctionReward { value, body } => {
            let _ = write!(out, "Reward {}", fmt_value(*value));
            if !body.is_empty() {
                out.push(' ');
                write_lits(vocab, body, out)?;
            }
            "function_reward"
        }
        Definition::FunctionDifference {
            first,
            second,
            restriction,
        } => {
            let mut lits = vec![
                Literal::AnyValue {
                    atom: first.clone(),
                },
                Literal::AnyValue {
                    atom: second.clone(),
                },
            ];
            lits.extend(restriction.iter().cloned());
            let mut tmp = String::new();
            write_lits(vocab, &lits, &mut tmp)?;
            // The two function atoms are written without `=?`.
            out.push_str(&tmp.replacen("=?", "", 2));
            "function_difference"
        }
    })
}
