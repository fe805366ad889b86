//! libPRADA / mbrrl2 text formats: symbols files, state files, SAS_SAS and
//! SASAS transition files and the planner's reward (goal) files
//! (`docs/formats.md` of the shared notes; `docs/format.md` in this
//! repository says where we deviate).
//!
//! Every reader works line by line: a line is consumed before the next is
//! looked at, so no input can make a reader hang (the reference hangs on a `#`
//! after the literals of a state line; here it starts a comment).

use super::common::{
    DataFile, DataLayout, Goal, RawCmp, build_literal, check_definitions, libprada_var,
    libprada_var_name,
};
use super::error::{ParseError, Pos, WriteError};
use super::lexer::{LineCursor, fmt_f64, lines, parse_number, scan_number};
use crate::derive::Deriver;
use crate::experience::ExperienceSet;
use crate::ids::{ObjectId, SymbolId, VarId};
use crate::literal::{Args, Atom, Fact, GroundAtom, Literal, Term};
use crate::value::{Cmp, Value};
use crate::vocab::{Definition, Quantifier, Range, Symbol, SymbolKind, Vocabulary};
use hashbrown::HashMap;
use std::fmt::Write as _;

// ---------------------------------------------------------------------------
// Literals
// ---------------------------------------------------------------------------

/// A literal as written, before its names are resolved.
#[derive(Clone, Debug)]
pub struct RawLiteral<'a> {
    /// Byte offset of the literal (its `-` if negated) in the line.
    pub start: usize,
    /// Byte offset just after it.
    pub end: usize,
    /// Written with a leading `-`.
    pub negated: bool,
    /// The symbol name.
    pub name: &'a str,
    /// Byte offset of the name.
    pub name_at: usize,
    /// The arguments with their byte offsets.
    pub args: Vec<(&'a str, usize)>,
    /// The comparison after `)`, with its byte offset.
    pub cmp: Option<(RawCmp, usize)>,
}

fn is_arg_char(c: char) -> bool {
    !(c.is_whitespace() || matches!(c, ',' | '(' | ')' | '/' | '#' | '='))
}

fn is_name_char(c: char) -> bool {
    !(c.is_whitespace() || matches!(c, ',' | '(' | ')' | '#' | '=' | '<' | '>' | '!' | '+'))
}

/// Parse one literal at the cursor: `['-'] name '(' arg {SEP arg} ')' [cmp value]`
/// where SEP is whitespace or `,` and `/type` after an argument is ignored.
/// A comparison may follow `)` directly or after blanks.
pub fn parse_raw_literal<'a>(c: &mut LineCursor<'a>) -> Result<RawLiteral<'a>, ParseError> {
    c.skip_ws();
    let start = c.offset();
    let negated = c.eat('-');
    let name_at = c.offset();
    let name = c.take_while(is_name_char);
    if name.is_empty() {
        return Err(c.error(format!(
            "expected a literal like `name(args)`, found `{}`",
            super::error::show_token(c.token())
        )));
    }
    c.skip_ws();
    if !c.eat('(') {
        return Err(ParseError::new(
            c.pos_of(name_at),
            name,
            format!("expected `(` after `{name}` (0-ary literals are written `{name}()`)"),
        ));
    }
    let open = c.offset() - 1;
    let mut args = Vec::new();
    loop {
        c.skip_ws();
        if c.eat(',') {
            continue;
        }
        if c.eat(')') {
            break;
        }
        if c.peek().is_none() || c.peek() == Some('#') {
            return Err(ParseError::new(
                c.pos_of(open),
                &c.text()[start..c.offset()],
                format!(
                    "unclosed parenthesis in `{}` (expected `)`)",
                    super::error::show_token(c.text()[start..c.offset()].trim_end())
                ),
            ));
        }
        let at = c.offset();
        let a = c.take_while(is_arg_char);
        if a.is_empty() {
            let tok = c.peek().map(String::from).unwrap_or_default();
            return Err(c.error(format!("unexpected `{tok}` in the arguments of `{name}`")));
        }
        args.push((a, at));
        if c.eat('/') {
            // `/type` annotations are read and ignored, as libPRADA does.
            c.take_while(is_arg_char);
        }
    }
    let mut cmp = None;
    let save = c.offset();
    c.skip_ws();
    let cmp_at = c.offset();
    let op = if c.eat_str("+=") {
        Some("+=")
    } else if c.eat_str("-=") {
        Some("-=")
    } else if c.eat_str("==") || c.eat_str("=") {
        if c.eat('?') { Some("=?") } else { Some("=") }
    } else if c.eat_str("!=") {
        Some("!=")
    } else if c.eat_str("<=") {
        Some("<=")
    } else if c.eat_str(">=") {
        Some(">=")
    } else if c.peek() == Some('<') && !matches!(c.peek2(), Some(ch) if ch.is_alphabetic()) {
        c.bump();
        Some("<")
    } else if c.eat('>') {
        Some(">")
    } else if c.peek() == Some('+') {
        return Err(c.error("`+` must be followed by `=` (an offset is written `f(…)+=d`)"));
    } else {
        None
    };
    if let Some(op) = op {
        if op == "=?" {
            cmp = Some((RawCmp::Any, cmp_at));
        } else {
            c.skip_ws();
            let num_at = c.offset();
            let n = scan_number(c.rest()).unwrap_or(0);
            let text = &c.rest()[..n];
            let v = if n == 0 { None } else { parse_number(text) };
            let follows_ok = c.rest()[n..]
                .chars()
                .next()
                .is_none_or(|ch| ch.is_whitespace() || ch == ',' || ch == '#');
            let v = match v {
                Some(v) if follows_ok => v,
                _ => {
                    return Err(ParseError::new(
                        c.pos_of(num_at),
                        super::lexer::token_at(c.text(), num_at),
                        format!(
                            "bad number `{}` after `{op}` (expected a number like `3` or `-0.5`)",
                            super::error::show_token(super::lexer::token_at(c.text(), num_at))
                        ),
                    ));
                }
            };
            c.set_offset(num_at + n);
            let v = Value(v);
            cmp = Some((
                match op {
                    "+=" => RawCmp::Offset(v),
                    "-=" => RawCmp::Offset(Value(-v.0)),
                    "=" => RawCmp::Cmp(Cmp::Eq, v),
                    "!=" => RawCmp::Cmp(Cmp::Ne, v),
                    "<" => RawCmp::Cmp(Cmp::Lt, v),
                    "<=" => RawCmp::Cmp(Cmp::Le, v),
                    ">" => RawCmp::Cmp(Cmp::Gt, v),
                    _ => RawCmp::Cmp(Cmp::Ge, v),
                },
                cmp_at,
            ));
        }
    } else {
        c.set_offset(save);
    }
    Ok(RawLiteral {
        start,
        end: c.offset(),
        negated,
        name,
        name_at,
        args,
        cmp,
    })
}

/// Parse a literal list (separated by blanks or commas) up to the end of the
/// line or a `#`, which starts a comment.
pub fn parse_raw_list<'a>(c: &mut LineCursor<'a>) -> Result<Vec<RawLiteral<'a>>, ParseError> {
    let mut out = Vec::new();
    loop {
        c.skip_ws();
        while c.eat(',') {
            c.skip_ws();
        }
        match c.peek() {
            None | Some('#') => return Ok(out),
            _ => out.push(parse_raw_literal(c)?),
        }
    }
}

/// Look a literal's symbol up.
pub fn resolve_symbol(
    c: &LineCursor<'_>,
    vocab: &Vocabulary,
    raw: &RawLiteral<'_>,
) -> Result<SymbolId, ParseError> {
    vocab.lookup(raw.name).ok_or_else(|| {
        ParseError::new(
            c.pos_of(raw.name_at),
            raw.name,
            format!(
                "unknown symbol `{}` (not declared in the symbols file)",
                raw.name
            ),
        )
    })
}

fn finish_literal(
    c: &LineCursor<'_>,
    vocab: &Vocabulary,
    raw: &RawLiteral<'_>,
    sym: SymbolId,
    args: Args,
) -> Result<Literal, ParseError> {
    build_literal(vocab, sym, raw.negated, args, raw.cmp.map(|x| x.0))
        .map_err(|m| ParseError::new(c.pos_of(raw.start), &c.text()[raw.start..raw.end], m))
}

/// Resolve a literal over variables (rules and definitions): `X Y Z V W U`
/// and the digits `0`–`9` are variables; anything else is an error.
pub fn resolve_abstract(
    c: &LineCursor<'_>,
    vocab: &Vocabulary,
    raw: &RawLiteral<'_>,
) -> Result<Literal, ParseError> {
    let sym = resolve_symbol(c, vocab, raw)?;
    let mut args = Args::new();
    for &(a, at) in &raw.args {
        match libprada_var(a) {
            Some(v) => args.push(Term::var(VarId(v))),
            None => {
                return Err(ParseError::new(
                    c.pos_of(at),
                    a,
                    format!(
                        "`{a}` is not a variable (libPRADA variables are X Y Z V W U 6 7 8 9; rules and definitions mention no objects)"
                    ),
                ));
            }
        }
    }
    finish_literal(c, vocab, raw, sym, args)
}

/// Resolve a ground literal (states, actions, goals): every argument is an
/// object name (numbers are what libPRADA writes; any other word is accepted
/// too, except the variable letters `X Y Z V W U`).
pub fn resolve_ground(
    c: &LineCursor<'_>,
    vocab: &mut Vocabulary,
    raw: &RawLiteral<'_>,
) -> Result<Literal, ParseError> {
    let sym = resolve_symbol(c, vocab, raw)?;
    let mut args = Args::new();
    for &(a, at) in &raw.args {
        if matches!(a, "X" | "Y" | "Z" | "V" | "W" | "U") {
            return Err(ParseError::new(
                c.pos_of(at),
                a,
                format!("`{a}` is a variable, but this literal must be ground (objects only)"),
            ));
        }
        args.push(Term::obj(vocab.intern_object(a)));
    }
    finish_literal(c, vocab, raw, sym, args)
}

/// Write a literal in libPRADA syntax (`-on(X Y)`, `size(X)=4`,
/// `scaleBalance(Z)+=-1`, `f(X)=?`).
pub fn write_literal(vocab: &Vocabulary, l: &Literal, out: &mut String) -> Result<(), WriteError> {
    let (atom, prefix, suffix) = match l {
        Literal::Pred { atom, positive } => (atom, if *positive { "" } else { "-" }, String::new()),
        Literal::Cmp { atom, cmp, value } => {
            if *cmp == Cmp::Ne {
                return Err(WriteError::new(format!(
                    "libPRADA has no `!=` comparison (in a literal on `{}`)",
                    vocab.symbol(atom.symbol).name
                )));
            }
            (atom, "", format!("{}{}", cmp.as_str(), fmt_value(*value)))
        }
        Literal::AnyValue { atom } => (atom, "", "=?".to_string()),
        Literal::Offset { atom, delta } => (atom, "", format!("+={}", fmt_value(*delta))),
        Literal::Distinct(..) => {
            return Err(WriteError::new("libPRADA has no `X != Y` literal"));
        }
    };
    out.push_str(prefix);
    out.push_str(&vocab.symbol(atom.symbol).name);
    out.push('(');
    for (i, t) in atom.args.iter().enumerate() {
        if i > 0 {
            out.push(' ');
        }
        write_term(vocab, *t, out)?;
    }
    out.push(')');
    out.push_str(&suffix);
    Ok(())
}

fn fmt_value(v: Value) -> String {
    match v.as_int() {
        Some(i) => i.to_string(),
        None => fmt_f64(v.0),
    }
}

/// Write a term: variables as `X Y Z V W U 6 7 8 9`, objects by name, which
/// must be an integer ≥ 10 (libPRADA's constants).
pub fn write_term(vocab: &Vocabulary, t: Term, out: &mut String) -> Result<(), WriteError> {
    if let Some(v) = t.as_var() {
        let n = libprada_var_name(v).ok_or_else(|| {
            WriteError::new(format!(
                "variable {} cannot be written in libPRADA syntax (at most 10 variables, X Y Z V W U 6 7 8 9)",
                v.0
            ))
        })?;
        out.push_str(n);
    } else {
        let o = t.as_obj().expect("object");
        out.push_str(libprada_object(vocab, o)?);
    }
    Ok(())
}

/// The name of an object, if libPRADA can represent it (an integer ≥ 10).
pub fn libprada_object(vocab: &Vocabulary, o: ObjectId) -> Result<&str, WriteError> {
    let name = vocab.object_name(o);
    let ok = !name.is_empty()
        && name.bytes().all(|b| b.is_ascii_digit())
        && (name.len() > 2 || name.parse::<u32>().is_ok_and(|n| n >= 10))
        && !(name.len() > 1 && name.starts_with('0'));
    if ok {
        Ok(name)
    } else {
        Err(WriteError::new(format!(
            "object `{name}` cannot be written in libPRADA syntax (objects must be integers ≥ 10)"
        )))
    }
}

// ---------------------------------------------------------------------------
// Symbols files
// ---------------------------------------------------------------------------

struct Decl<'a> {
    id: SymbolId,
    line: u32,
    text: &'a str,
    kind_word: &'a str,
    kind_at: usize,
    def_at: Option<usize>,
}

fn is_comment(line: &str) -> bool {
    line.trim_start().starts_with('#')
}

fn is_blank(line: &str) -> bool {
    line.trim().is_empty()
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
                    super::lexer::token_at(line, arity_at),
                    format!(
                        "expected the arity of `{name}` (a non-negative integer), found `{}`",
                        super::error::show_token(super::lexer::token_at(line, arity_at))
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
                    super::lexer::token_at(line, kind_at),
                    format!(
                        "unknown symbol type `{}` (expected action, primitive, conjunction, transclosure, count, sum, avg, max, function_change, function_reward or function_difference)",
                        super::error::show_token(super::lexer::token_at(line, kind_at))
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
                    super::lexer::token_at(line, range_at),
                    format!(
                        "unknown range `{}` (expected binary, integer_set, integers or reals)",
                        super::error::show_token(super::lexer::token_at(line, range_at))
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
                    super::error::show_token(c.token())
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
                    super::error::show_token(c.token())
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
    super::common::write_range(r, ("integer_set [", " ", "]"), out);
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

// ---------------------------------------------------------------------------
// States
// ---------------------------------------------------------------------------

/// Parse a state (a literal list on one line) into its primitive facts.
/// Derived literals are checked and dropped (they are recomputed); action
/// literals, negated literals and comparisons other than `=` are errors.
/// Returns `(facts, derived literals dropped)`.
pub fn parse_state_line(
    c: &mut LineCursor<'_>,
    vocab: &mut Vocabulary,
) -> Result<Vec<Fact>, ParseError> {
    let raws = parse_raw_list(c)?;
    let mut facts: Vec<Fact> = Vec::with_capacity(raws.len());
    let mut seen: HashMap<GroundAtom, (Value, usize)> = HashMap::new();
    for r in &raws {
        let l = resolve_ground(c, vocab, r)?;
        let lit_text = &c.text()[r.start..r.end];
        let (atom, value) = match l {
            Literal::Pred {
                atom,
                positive: true,
            } => (atom, Value(1.0)),
            Literal::Pred {
                positive: false, ..
            } => {
                return Err(ParseError::new(
                    c.pos_of(r.start),
                    lit_text,
                    format!(
                        "negated literal `{lit_text}` in a state (states list only what is true)"
                    ),
                ));
            }
            Literal::Cmp {
                atom,
                cmp: Cmp::Eq,
                value,
            } => (atom, value),
            _ => {
                return Err(ParseError::new(
                    c.pos_of(r.start),
                    lit_text,
                    format!("`{lit_text}`: a state gives function values as `f(args)=v`"),
                ));
            }
        };
        let sym = vocab.symbol(atom.symbol);
        if sym.kind == SymbolKind::Action {
            return Err(ParseError::new(
                c.pos_of(r.name_at),
                r.name,
                format!("action `{}` in a state", r.name),
            ));
        }
        let ga = GroundAtom::new(
            atom.symbol,
            atom.args.iter().map(|t| t.as_obj().expect("ground")),
        );
        if let Some((v0, _)) = seen.get(&ga) {
            if *v0 != value {
                return Err(ParseError::new(
                    c.pos_of(r.start),
                    lit_text,
                    format!(
                        "`{lit_text}` contradicts an earlier value {} of the same atom",
                        v0
                    ),
                ));
            }
            continue;
        }
        seen.insert(ga.clone(), (value, r.start));
        if sym.kind == SymbolKind::Primitive {
            facts.push(Fact { atom: ga, value });
        }
    }
    crate::state::normalize_facts(&mut facts).map_err(|e| c.error(e.to_string()))?;
    Ok(facts)
}

/// Parse an action line: exactly one positive ground literal of an action
/// symbol; text after `#` is cut off.
pub fn parse_action_line(
    c: &mut LineCursor<'_>,
    vocab: &mut Vocabulary,
) -> Result<GroundAtom, ParseError> {
    let raws = parse_raw_list(c)?;
    let Some(r) = raws.first() else {
        return Err(c.error("expected an action literal"));
    };
    if let Some(r2) = raws.get(1) {
        return Err(ParseError::new(
            c.pos_of(r2.start),
            &c.text()[r2.start..r2.end],
            "an action line holds exactly one literal",
        ));
    }
    let l = resolve_ground(c, vocab, r)?;
    let lit_text = &c.text()[r.start..r.end];
    match l {
        Literal::Pred {
            atom,
            positive: true,
        } if vocab.symbol(atom.symbol).kind == SymbolKind::Action => Ok(GroundAtom::new(
            atom.symbol,
            atom.args.iter().map(|t| t.as_obj().expect("ground")),
        )),
        _ => Err(ParseError::new(
            c.pos_of(r.start),
            lit_text,
            format!("`{lit_text}` is not an action (expected an action literal like `grab(61)`)"),
        )),
    }
}

/// Read a state file: one literal list (possibly spread over several lines;
/// `#` comment lines are skipped). Returns the primitive facts, sorted.
pub fn read_state(text: &str, vocab: &mut Vocabulary) -> Result<Vec<Fact>, ParseError> {
    let mut facts = Vec::new();
    for (n, line) in lines(text) {
        if is_blank(line) || is_comment(line) {
            continue;
        }
        let mut c = LineCursor::new(line, n);
        facts.extend(parse_state_line(&mut c, vocab)?);
    }
    crate::state::normalize_facts(&mut facts).map_err(|e| ParseError::whole_file(e.to_string()))?;
    Ok(facts)
}

/// Write facts as one libPRADA state line (no newline), sorted by symbol and
/// object names.
pub fn write_state_line(
    vocab: &Vocabulary,
    facts: impl IntoIterator<Item = Fact>,
    out: &mut String,
) -> Result<(), WriteError> {
    // Sorted by symbol and then by object names (numerically for numbers),
    // so that the output does not depend on the order objects were interned.
    let mut facts: Vec<Fact> = facts.into_iter().collect();
    facts.sort_by_cached_key(|f| {
        let names: Vec<(usize, String)> = f
            .atom
            .args
            .iter()
            .map(|&o| {
                let n = vocab.object_name(o);
                (n.len(), n.to_string())
            })
            .collect();
        (f.atom.symbol, names)
    });
    let mut first = true;
    for f in facts {
        if !first {
            out.push(' ');
        }
        first = false;
        write_fact(vocab, &f, out)?;
    }
    Ok(())
}

/// Write one fact: `on(31 32)` or `size(31)=4`.
pub fn write_fact(vocab: &Vocabulary, f: &Fact, out: &mut String) -> Result<(), WriteError> {
    let s = vocab.symbol(f.atom.symbol);
    out.push_str(&s.name);
    out.push('(');
    for (i, &o) in f.atom.args.iter().enumerate() {
        if i > 0 {
            out.push(' ');
        }
        out.push_str(libprada_object(vocab, o)?);
    }
    out.push(')');
    if s.is_function() {
        out.push('=');
        out.push_str(&fmt_value(f.value));
    }
    Ok(())
}

/// Write a state file (primitive facts only).
pub fn write_state(vocab: &Vocabulary, facts: &[Fact]) -> Result<String, WriteError> {
    let mut out = String::new();
    let prim = facts
        .iter()
        .filter(|f| vocab.symbol(f.atom.symbol).kind == SymbolKind::Primitive)
        .cloned();
    write_state_line(vocab, prim, &mut out)?;
    out.push('\n');
    Ok(out)
}

// ---------------------------------------------------------------------------
// Transitions
// ---------------------------------------------------------------------------

#[derive(Copy, Clone, PartialEq, Eq, Debug)]
enum Class {
    Blank,
    Comment,
    Reward,
    Action,
    State,
}

fn reward_of(line: &str) -> Option<f64> {
    let t = line.split('#').next().unwrap_or("").trim();
    if t.is_empty() { None } else { parse_number(t) }
}

fn classify(vocab: &Vocabulary, line: &str) -> Class {
    if is_blank(line) {
        return Class::Blank;
    }
    if is_comment(line) {
        return Class::Comment;
    }
    if reward_of(line).is_some() {
        return Class::Reward;
    }
    let mut c = LineCursor::new(line, 0);
    match parse_raw_list(&mut c) {
        Ok(raws) if raws.len() == 1 => match vocab.lookup(raws[0].name) {
            Some(s) if vocab.symbol(s).kind == SymbolKind::Action => Class::Action,
            _ => Class::State,
        },
        _ => Class::State,
    }
}

/// Guess the layout of a transition file: a strict alternation
/// `state action state action … state` with at least two actions and no
/// reward lines is a SASAS trajectory; anything else is SAS_SAS.
pub fn detect_layout(text: &str, vocab: &Vocabulary) -> DataLayout {
    let seq: Vec<Class> = lines(text)
        .map(|(_, l)| classify(vocab, l))
        .filter(|c| !matches!(c, Class::Blank | Class::Comment))
        .collect();
    let actions = seq.iter().filter(|&&c| c == Class::Action).count();
    let alternating = seq.len() % 2 == 1
        && seq.iter().enumerate().all(|(i, &c)| {
            if i % 2 == 0 {
                c == Class::State
            } else {
                c == Class::Action
            }
        });
    if alternating && actions >= 2 {
        DataLayout::Sasas
    } else {
        DataLayout::SasSas
    }
}

/// Header comment of a block: `#<index>` optionally with `weight=<w>` and
/// `rewards=<r1>,<r2>,…` (written by our writer where libPRADA has no syntax).
fn header_extras(line: &str) -> (Option<f64>, Option<Vec<f64>>) {
    let t = line.trim_start().trim_start_matches('#');
    let mut words = t.split_whitespace();
    let Some(first) = words.next() else {
        return (None, None);
    };
    if !first.bytes().all(|b| b.is_ascii_digit()) {
        return (None, None);
    }
    let (mut w, mut r) = (None, None);
    for word in words {
        if let Some(v) = word.strip_prefix("weight=") {
            w = parse_number(v);
        } else if let Some(v) = word.strip_prefix("rewards=") {
            let vals: Option<Vec<f64>> = v.split(',').map(parse_number).collect();
            r = vals;
        }
    }
    (w, r)
}

/// Read a transition file (SAS_SAS blocks or one SASAS trajectory, detected
/// unless `layout` is given) against `vocab`, interning its objects.
pub fn read_transitions(
    text: &str,
    vocab: &mut Vocabulary,
    layout: Option<DataLayout>,
) -> Result<DataFile, ParseError> {
    let layout = layout.unwrap_or_else(|| detect_layout(text, vocab));
    let deriver =
        Deriver::new(vocab).map_err(|e| ParseError::whole_file(format!("vocabulary: {e}")))?;
    let all = super::lexer::LineIndex::new(text);
    let mut set = ExperienceSet::new();
    let push = |vocab: &Vocabulary,
                set: &mut ExperienceSet,
                at: (u32, &str),
                pre: Vec<Fact>,
                action: GroundAtom,
                post: Vec<Fact>,
                rewards: Vec<f64>,
                weight: f64|
     -> Result<(), ParseError> {
        set.push(vocab, &deriver, pre, action, post, rewards, weight)
            .map(|_| ())
            .map_err(|e| {
                ParseError::new(
                    Pos::new(at.0, 1),
                    super::lexer::token_at(at.1, 0),
                    e.to_string(),
                )
            })
    };
    match layout {
        DataLayout::SasSas => {
            let mut i = 0;
            let mut header: Option<&str> = None;
            loop {
                // Pre-state.
                while i < all.len() && (is_blank(all.at(i).1) || is_comment(all.at(i).1)) {
                    if is_comment(all.at(i).1) {
                        header = Some(all.at(i).1);
                    }
                    i += 1;
                }
                if i >= all.len() {
                    break;
                }
                let (pre_n, pre_line) = all.at(i);
                let (weight, rewards_override) = header.map_or((None, None), header_extras);
                header = None;
                let pre = parse_state_line(&mut LineCursor::new(pre_line, pre_n), vocab)?;
                i += 1;
                // Action.
                while i < all.len() && (is_blank(all.at(i).1) || is_comment(all.at(i).1)) {
                    i += 1;
                }
                if i >= all.len() {
                    let last = all.at(all.len() - 1);
                    return Err(ParseError::new(
                        Pos::new(last.0, last.1.chars().count() as u32 + 1),
                        "end of file",
                        format!(
                            "unexpected end of file: the block starting at line {pre_n} has no action line"
                        ),
                    ));
                }
                let (act_n, act_line) = all.at(i);
                let action = parse_action_line(&mut LineCursor::new(act_line, act_n), vocab)?;
                i += 1;
                // Post-state: the next line that is not a comment (blank = empty state).
                while i < all.len() && is_comment(all.at(i).1) {
                    i += 1;
                }
                if i >= all.len() {
                    return Err(ParseError::new(
                        Pos::new(act_n, act_line.chars().count() as u32 + 1),
                        "end of file",
                        format!(
                            "unexpected end of file: the block starting at line {pre_n} has no post-state line"
                        ),
                    ));
                }
                let (post_n, post_line) = all.at(i);
                let post = parse_state_line(&mut LineCursor::new(post_line, post_n), vocab)?;
                i += 1;
                // Optional reward.
                let mut j = i;
                while j < all.len() && (is_blank(all.at(j).1) || is_comment(all.at(j).1)) {
                    j += 1;
                }
                let mut rewards = Vec::new();
                if j < all.len()
                    && let Some(r) = reward_of(all.at(j).1)
                {
                    rewards.push(r);
                    i = j + 1;
                }
                if let Some(r) = rewards_override {
                    rewards = r;
                }
                push(
                    vocab,
                    &mut set,
                    (pre_n, pre_line),
                    pre,
                    action,
                    post,
                    rewards,
                    weight.unwrap_or(1.0),
                )?;
            }
        }
        DataLayout::Sasas => {
            let content: Vec<(u32, &str)> = all
                .iter()
                .filter(|(_, l)| !is_blank(l) && !is_comment(l))
                .collect();
            if content.is_empty() {
                return Ok(DataFile {
                    experiences: set,
                    layout,
                });
            }
            let (n0, l0) = content[0];
            let mut state = parse_state_line(&mut LineCursor::new(l0, n0), vocab)?;
            let mut k = 1;
            while k < content.len() {
                let (an, al) = content[k];
                let action = parse_action_line(&mut LineCursor::new(al, an), vocab)?;
                let Some(&(sn, sl)) = content.get(k + 1) else {
                    return Err(ParseError::new(
                        Pos::new(an, al.chars().count() as u32 + 1),
                        "end of file",
                        "unexpected end of file: a trajectory ends with a state, not an action",
                    ));
                };
                let next = parse_state_line(&mut LineCursor::new(sl, sn), vocab)?;
                push(
                    vocab,
                    &mut set,
                    (an, al),
                    state,
                    action,
                    next.clone(),
                    Vec::new(),
                    1.0,
                )?;
                state = next;
                k += 2;
            }
        }
    }
    Ok(DataFile {
        experiences: set,
        layout,
    })
}

fn primitive_facts(vocab: &Vocabulary, v: crate::state::StateView<'_>) -> std::vec::IntoIter<Fact> {
    v.facts()
        .filter(|f| vocab.symbol(f.atom.symbol).kind == SymbolKind::Primitive)
        .collect::<Vec<_>>()
        .into_iter()
}

fn write_action(vocab: &Vocabulary, a: &GroundAtom, out: &mut String) -> Result<(), WriteError> {
    let f = Fact {
        atom: a.clone(),
        value: Value(1.0),
    };
    write_fact(vocab, &f, out)
}

/// Can `set` be written as one SASAS trajectory: at least two experiences,
/// each starting where the previous one ended, without rewards or weights?
pub fn is_trajectory(set: &ExperienceSet) -> bool {
    set.len() >= 2
        && set
            .iter()
            .all(|e| e.rewards.is_empty() && e.weight.to_bits() == 1.0f64.to_bits())
        && (1..set.len()).all(|i| set.post(i - 1) == set.pre(i))
}

/// Write experiences as a libPRADA transition file. SAS_SAS: one block per
/// experience with a `#<index>` header (carrying `weight=` and `rewards=`
/// where libPRADA has no syntax for them) and a reward line when there is a
/// reward. SASAS: only possible when every post-state is the next pre-state
/// and there are no rewards or weights.
pub fn write_transitions(
    vocab: &Vocabulary,
    set: &ExperienceSet,
    layout: DataLayout,
) -> Result<String, WriteError> {
    let mut out = String::new();
    let empty_check = |v: crate::state::StateView<'_>, i: usize| -> Result<(), WriteError> {
        if primitive_facts(vocab, v).next().is_none() {
            Err(WriteError::new(format!(
                "experience {i} has an empty state, which libPRADA cannot represent"
            )))
        } else {
            Ok(())
        }
    };
    match layout {
        DataLayout::SasSas => {
            for (i, e) in set.iter().enumerate() {
                empty_check(set.pre(i), i)?;
                let _ = write!(out, "#{i}");
                if e.weight.to_bits() != 1.0f64.to_bits() {
                    let _ = write!(out, " weight={}", fmt_f64(e.weight));
                }
                if e.rewards.len() > 1 {
                    let r: Vec<String> = e.rewards.iter().map(|&r| fmt_f64(r)).collect();
                    let _ = write!(out, " rewards={}", r.join(","));
                }
                out.push('\n');
                write_state_line(vocab, primitive_facts(vocab, set.pre(i)), &mut out)?;
                out.push('\n');
                write_action(vocab, &e.action, &mut out)?;
                out.push('\n');
                write_state_line(vocab, primitive_facts(vocab, set.post(i)), &mut out)?;
                out.push('\n');
                if let Some(r) = e.rewards.first() {
                    out.push_str(&fmt_f64(*r));
                    out.push('\n');
                }
                out.push('\n');
            }
        }
        DataLayout::Sasas => {
            for (i, e) in set.iter().enumerate() {
                if !e.rewards.is_empty() || e.weight.to_bits() != 1.0f64.to_bits() {
                    return Err(WriteError::new(format!(
                        "experience {i} has a reward or weight, which a SASAS trajectory cannot hold"
                    )));
                }
                if i > 0 && set.post(i - 1) != set.pre(i) {
                    return Err(WriteError::new(format!(
                        "experience {i} does not start where experience {} ended: not a trajectory (write SAS_SAS instead)",
                        i - 1
                    )));
                }
                empty_check(set.pre(i), i)?;
                empty_check(set.post(i), i)?;
                if i == 0 {
                    out.push_str("# t=0\n");
                    write_state_line(vocab, primitive_facts(vocab, set.pre(0)), &mut out)?;
                    out.push('\n');
                }
                write_action(vocab, &e.action, &mut out)?;
                let _ = write!(out, "\n# t={}\n", i + 1);
                write_state_line(vocab, primitive_facts(vocab, set.post(i)), &mut out)?;
                out.push('\n');
            }
        }
    }
    Ok(out)
}

// ---------------------------------------------------------------------------
// Goals (reward files)
// ---------------------------------------------------------------------------

/// Read a planner reward file: a type line (`0`, `1` or `2`), then one ground
/// literal (type 0), ground literals one per line (type 1), or the name of a
/// function to maximise (type 2).
pub fn read_goal(text: &str, vocab: &mut Vocabulary) -> Result<Goal, ParseError> {
    let content: Vec<(u32, &str)> = lines(text)
        .filter(|(_, l)| !is_blank(l) && !is_comment(l))
        .collect();
    let Some(&(n0, l0)) = content.first() else {
        return Err(ParseError::at_end(
            text,
            "empty reward file (expected a type line 0, 1 or 2)",
        ));
    };
    let ty = l0.trim();
    let lits = |vocab: &mut Vocabulary, rest: &[(u32, &str)]| -> Result<Vec<Literal>, ParseError> {
        let mut out = Vec::new();
        for &(n, l) in rest {
            let mut c = LineCursor::new(l, n);
            for r in parse_raw_list(&mut c)? {
                let lit = resolve_ground(&c, vocab, &r)?;
                if let Literal::Pred { atom, .. } = &lit
                    && vocab.symbol(atom.symbol).kind == SymbolKind::Action
                {
                    return Err(ParseError::new(
                        c.pos_of(r.name_at),
                        r.name,
                        format!("action `{}` in a goal", r.name),
                    ));
                }
                out.push(lit);
            }
        }
        Ok(out)
    };
    match ty {
        "0" => {
            let l = lits(vocab, &content[1..])?;
            if l.len() != 1 {
                let at = content.get(1).copied().unwrap_or((n0, l0));
                return Err(ParseError::new(
                    Pos::new(at.0, 1),
                    super::lexer::token_at(at.1, 0),
                    format!(
                        "a type-0 reward file holds exactly one literal, found {}",
                        l.len()
                    ),
                ));
            }
            Ok(Goal::Literal(l.into_iter().next().expect("one")))
        }
        "1" => Ok(Goal::All(lits(vocab, &content[1..])?)),
        "2" => {
            let Some(&(n, l)) = content.get(1) else {
                return Err(ParseError::new(
                    Pos::new(n0, l0.chars().count() as u32 + 1),
                    "end of file",
                    "a type-2 reward file names a function on the next line",
                ));
            };
            let name = l.trim();
            let at = l.len() - l.trim_start().len();
            let c = LineCursor::new(l, n);
            let s = vocab
                .lookup(name)
                .ok_or_else(|| c.error_at(at, name, format!("unknown symbol `{name}`")))?;
            if !vocab.symbol(s).is_function() {
                return Err(c.error_at(at, name, format!("`{name}` is not a function")));
            }
            if let Some(&(n2, l2)) = content.get(2) {
                return Err(ParseError::new(
                    Pos::new(n2, 1),
                    super::lexer::token_at(l2, 0),
                    "unexpected line after the function name",
                ));
            }
            Ok(Goal::Maximize(s))
        }
        _ => Err(ParseError::new(
            Pos::new(
                n0,
                super::lexer::column_of(l0, l0.len() - l0.trim_start().len()),
            ),
            super::lexer::token_at(l0, l0.len() - l0.trim_start().len()),
            format!(
                "bad reward type `{}` (expected 0, 1 or 2)",
                super::error::show_token(ty)
            ),
        )),
    }
}

/// Write a goal as a planner reward file.
pub fn write_goal(vocab: &Vocabulary, g: &Goal) -> Result<String, WriteError> {
    let mut out = String::new();
    match g {
        Goal::Literal(l) => {
            out.push_str("0\n");
            write_literal(vocab, l, &mut out)?;
            out.push('\n');
        }
        Goal::All(ls) => {
            out.push_str("1\n");
            for l in ls {
                write_literal(vocab, l, &mut out)?;
                out.push('\n');
            }
        }
        Goal::Maximize(s) => {
            let _ = writeln!(out, "2\n{}", vocab.symbol(*s).name);
        }
    }
    Ok(out)
}
