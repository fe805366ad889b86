//! The libPRADA literal syntax: `[-]name(args)[cmp value]`, parsed to raw
//! literals, resolved against a vocabulary (abstract or ground), and written.

use crate::ids::{ObjectId, SymbolId, VarId};
use crate::io::common::{RawCmp, build_literal, libprada_var, libprada_var_name};
use crate::io::error::{ParseError, WriteError};
use crate::io::lexer::{LineCursor, fmt_value, parse_number, scan_value};
use crate::literal::{Args, Literal, Term};
use crate::value::{Cmp, Value};
use crate::vocab::Vocabulary;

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
            crate::io::error::show_token(c.token())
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
                    crate::io::error::show_token(c.text()[start..c.offset()].trim_end())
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
            // `inf` and `nan` too: what the writers print for a value
            // read as `1e999` (or from the native syntax) reads back.
            let n = scan_value(c.rest()).unwrap_or(0);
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
                        crate::io::lexer::token_at(c.text(), num_at),
                        format!(
                            "bad number `{}` after `{op}` (expected a number like `3` or `-0.5`)",
                            crate::io::error::show_token(crate::io::lexer::token_at(
                                c.text(),
                                num_at
                            ))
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
