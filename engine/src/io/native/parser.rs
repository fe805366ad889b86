//! The token cursor over a native file and the parsers of its common
//! pieces: numbers, objects, terms, literals, atoms, states and actions.

use super::SECTIONS;
use crate::ids::{ObjectId, SymbolId, VarId};
use crate::io::common::{MAX_VAR, RawCmp, build_literal, canonical_var};
use crate::io::error::ParseError;
use crate::io::lexer::{Lexer, TokKind, Token};
use crate::literal::{Args, Atom, Fact, GroundAtom, Literal, Term};
use crate::value::{Cmp, Value};
use crate::vocab::{SymbolKind, Vocabulary};
use hashbrown::HashMap;
use std::collections::VecDeque;

/// Which terms a literal may contain.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum TermMode {
    /// Objects only (states, actions, goals).
    Ground,
    /// Variables only (rules).
    Abstract,
    /// Both (definitions).
    Mixed,
}

/// Variable names of one scope (a clause, a definition or a rule), mapped to
/// variable ids when the scope is complete (see [`VarScope::finish`]).
#[derive(Clone, Debug, Default)]
pub struct VarScope {
    names: Vec<String>,
    fixed: usize,
}

impl VarScope {
    /// An empty scope.
    pub fn new() -> VarScope {
        VarScope::default()
    }

    /// A scope whose first variables are a head's arguments: they get the
    /// ids `0..n` in order. Returns `Err(i)` if argument `i` repeats one.
    pub fn with_head(head: &[&str]) -> Result<VarScope, usize> {
        let mut s = VarScope::new();
        for (i, h) in head.iter().enumerate() {
            if s.names.iter().any(|n| n == h) {
                return Err(i);
            }
            s.names.push((*h).to_string());
        }
        s.fixed = head.len();
        Ok(s)
    }

    /// The temporary id of a name (interned in order of appearance).
    pub fn temp(&mut self, name: &str) -> VarId {
        if let Some(i) = self.names.iter().position(|n| n == name) {
            return VarId::from(i);
        }
        self.names.push(name.to_string());
        VarId::from(self.names.len() - 1)
    }

    /// The final id of every temporary id: head variables keep `0..n`;
    /// canonical names (`X`=0, `Y`=1, … `U`=5, `X<k>`=k) keep their index where
    /// it is free; other names get the lowest free indices in order of
    /// appearance. Printing uses the canonical names, so printed scopes parse
    /// back to the same ids.
    pub fn finish(&self) -> Vec<VarId> {
        let n = self.names.len();
        let mut out = vec![VarId(u32::MAX); n];
        let mut taken: hashbrown::HashSet<u32> = hashbrown::HashSet::new();
        for (i, o) in out.iter_mut().enumerate().take(self.fixed) {
            *o = VarId::from(i);
            taken.insert(i as u32);
        }
        let mut deferred = Vec::new();
        for (i, name) in self.names.iter().enumerate().skip(self.fixed) {
            match canonical_var(name) {
                Some(k) if k as usize >= self.fixed && !taken.contains(&k) => {
                    out[i] = VarId(k);
                    taken.insert(k);
                }
                _ => deferred.push(i),
            }
        }
        let mut next = self.fixed as u32;
        for i in deferred {
            while taken.contains(&next) {
                next += 1;
            }
            out[i] = VarId(next);
            taken.insert(next);
        }
        out
    }

    /// Map a literal built with temporary ids to the final ids.
    pub fn remap(map: &[VarId], l: &Literal) -> Literal {
        l.map_terms(|t| match t.as_var() {
            Some(v) => Term::var(map[v.index()]),
            None => t,
        })
    }

    /// Map an atom built with temporary ids to the final ids.
    pub fn remap_atom(map: &[VarId], a: &Atom) -> Atom {
        a.map_terms(|t| match t.as_var() {
            Some(v) => Term::var(map[v.index()]),
            None => t,
        })
    }
}

/// A token cursor over a native file, owning the vocabulary being read. The
/// rules crate parses its `rules:` section with it (see [`SectionHook`](super::SectionHook)).
///
/// Tokens are made as the parser moves on ([`Lexer`]) and forgotten once
/// passed, so memory does not grow with the file: a few tokens ahead are
/// kept for [`Parser::peek_at`], and everything from a [`Parser::hold`] on
/// for [`Parser::seek`]. A text that is not a token is an error once the
/// parser reaches it (see [`Parser::finish`]).
pub struct Parser<'a> {
    lexer: Lexer<'a>,
    /// Tokens `base..`: behind the cursor only those held, then the cursor's
    /// and `LOOKAHEAD` more (fewer at the end, the last being end-of-file).
    toks: VecDeque<Token<'a>>,
    /// Index of `toks[0]`.
    base: usize,
    /// Index of the current token.
    i: usize,
    /// Tokens from this index on are kept (see [`Parser::hold`]).
    held: Option<usize>,
    /// The tokenizer's error: the tokens end there.
    lex_error: Option<ParseError>,
    /// The vocabulary (symbols of the file or given, objects interned so far).
    pub vocab: Vocabulary,
}

/// Tokens kept ahead of the cursor: [`Parser::peek_at`] looks at most this
/// far.
const LOOKAHEAD: usize = 3;

impl<'a> Parser<'a> {
    /// A parser at the start of `text`. (Tokenizer errors come later, when
    /// the parser reaches them; the `Result` is kept for compatibility.)
    pub fn new(text: &'a str, vocab: Vocabulary) -> Result<Parser<'a>, ParseError> {
        let mut p = Parser {
            lexer: Lexer::new(text),
            toks: VecDeque::new(),
            base: 0,
            i: 0,
            held: None,
            lex_error: None,
            vocab,
        };
        p.fill();
        Ok(p)
    }
    /// Make tokens up to `LOOKAHEAD` past the cursor (or to the end).
    fn fill(&mut self) {
        while self.base + self.toks.len() <= self.i + LOOKAHEAD
            && self.toks.back().is_none_or(|t| t.kind != TokKind::Eof)
        {
            match self.lexer.next_token() {
                Ok(t) => self.toks.push_back(t),
                Err(e) => {
                    // The tokens end here; the error is reported by `finish`.
                    self.toks.push_back(Token {
                        kind: TokKind::Eof,
                        text: "",
                        pos: e.pos(),
                    });
                    self.lex_error = Some(e);
                }
            }
        }
    }
    /// Forget the tokens behind the cursor that are not held.
    fn forget(&mut self) {
        let keep = self.held.unwrap_or(self.i).min(self.i);
        if keep - self.base > 64 {
            self.toks.drain(..keep - self.base);
            self.base = keep;
        }
    }
    /// Run `f` on a parser over `text` that works on `vocab` in place: the
    /// vocabulary (with the objects `f` interned) is given back whatever
    /// `f` returns (lexical errors surface as `f`'s parse errors).
    pub fn borrowing<T>(
        text: &'a str,
        vocab: &mut Vocabulary,
        f: impl FnOnce(&mut Parser<'a>) -> Result<T, ParseError>,
    ) -> Result<T, ParseError> {
        let mut p = Parser::new(text, std::mem::take(vocab))?;
        let r = f(&mut p);
        *vocab = std::mem::take(&mut p.vocab);
        r
    }

    /// The current token.
    pub fn peek(&self) -> &Token<'a> {
        &self.toks[self.i - self.base]
    }
    /// The token `k` places ahead (the end-of-file token past the end);
    /// `k` is at most `LOOKAHEAD` (3).
    pub fn peek_at(&self, k: usize) -> &Token<'a> {
        debug_assert!(k <= LOOKAHEAD, "peek_at({k}): at most {LOOKAHEAD} ahead");
        &self.toks[(self.i - self.base + k).min(self.toks.len() - 1)]
    }
    /// Consume and return the current token (never moves past the end).
    pub fn bump(&mut self) -> Token<'a> {
        let t = self.peek().clone();
        if self.i + 1 < self.base + self.toks.len() {
            self.i += 1;
            self.forget();
            self.fill();
        }
        t
    }
    /// The index of the current token.
    pub fn index(&self) -> usize {
        self.i
    }
    /// Keep every token from the current one on (until [`Parser::release`]),
    /// so that [`Parser::seek`] can move back to them.
    pub fn hold(&mut self) {
        self.held = Some(self.i);
    }
    /// Stop keeping the tokens behind the cursor.
    pub fn release(&mut self) {
        self.held = None;
        self.forget();
    }
    /// Move back (to a held token) or forward to token `i`.
    pub fn seek(&mut self, i: usize) {
        assert!(
            i >= self.base,
            "seek({i}) behind the tokens kept (from {}): hold them first",
            self.base
        );
        while self.i < i && self.peek().kind != TokKind::Eof {
            self.bump();
        }
        self.i = i.min(self.base + self.toks.len() - 1);
        self.fill();
    }
    /// The result of a parse that ended here: a tokenizer error wins over
    /// success and over a parse error further on (which it may have caused,
    /// as the tokens end at it).
    pub fn finish<T>(&mut self, result: Result<T, ParseError>) -> Result<T, ParseError> {
        match (result, self.lex_error.take()) {
            (r, None) => r,
            (Ok(_), Some(le)) => Err(le),
            (Err(pe), Some(le)) => Err(if pe.line == 0 || le.pos() <= pe.pos() {
                le
            } else {
                pe
            }),
        }
    }
    /// Is the input exhausted?
    pub fn at_eof(&self) -> bool {
        self.peek().kind == TokKind::Eof
    }
    /// An error at the current token.
    pub fn error(&self, message: impl Into<String>) -> ParseError {
        let t = self.peek();
        ParseError::new(t.pos, t.shown(), message)
    }
    /// An error at token `t`.
    pub fn error_at(&self, t: &Token<'_>, message: impl Into<String>) -> ParseError {
        ParseError::new(t.pos, t.shown(), message)
    }
    /// An error at the current token: "expected `what`, found `tok`".
    pub fn expected(&self, what: &str) -> ParseError {
        let t = self.peek();
        self.error(format!(
            "expected {what}, found `{}`",
            crate::io::error::show_token(t.shown())
        ))
    }
    /// Consume punctuation `p` if it is next.
    pub fn eat_punct(&mut self, p: &str) -> bool {
        if self.peek().is_punct(p) {
            self.bump();
            true
        } else {
            false
        }
    }
    /// Consume punctuation `p` or fail.
    pub fn expect_punct(&mut self, p: &str) -> Result<Token<'a>, ParseError> {
        if self.peek().is_punct(p) {
            Ok(self.bump())
        } else {
            Err(self.expected(&format!("`{p}`")))
        }
    }
    /// Consume keyword `w` if it is next.
    pub fn eat_kw(&mut self, w: &str) -> bool {
        if self.peek().is_ident(w) {
            self.bump();
            true
        } else {
            false
        }
    }
    /// Consume keyword `w` or fail.
    pub fn expect_kw(&mut self, w: &str) -> Result<Token<'a>, ParseError> {
        if self.peek().is_ident(w) {
            Ok(self.bump())
        } else {
            Err(self.expected(&format!("`{w}`")))
        }
    }
    /// Does a section header (`symbols:`, …, `goal all:`) start here?
    pub fn at_section_header(&self) -> bool {
        let t = self.peek();
        if t.kind != TokKind::Ident || !SECTIONS.contains(&t.text) {
            return false;
        }
        if self.peek_at(1).is_punct(":") {
            return true;
        }
        t.text == "goal"
            && (self.peek_at(1).is_ident("all") || self.peek_at(1).is_ident("maximize"))
            && self.peek_at(2).is_punct(":")
    }

    /// Parse a number: `[-|+] number`, or `inf`, `nan`.
    pub fn number(&mut self) -> Result<f64, ParseError> {
        let start = self.peek().clone();
        let neg = if self.eat_punct("-") {
            true
        } else {
            self.eat_punct("+");
            false
        };
        let t = self.peek().clone();
        let v = match t.kind {
            TokKind::Number => t.text.parse::<f64>().ok(),
            TokKind::Ident if matches!(t.text, "inf" | "nan" | "infinity") => {
                t.text.parse::<f64>().ok()
            }
            _ => None,
        };
        match v {
            Some(v) => {
                self.bump();
                Ok(if neg { -v } else { v })
            }
            None => Err(ParseError::new(
                start.pos,
                t.shown(),
                format!(
                    "bad number `{}` (expected a number like `3`, `-0.5` or `1e-5`)",
                    crate::io::error::show_token(t.shown())
                ),
            )),
        }
    }

    /// Parse a non-negative integer.
    pub fn unsigned(&mut self) -> Result<u32, ParseError> {
        let t = self.peek().clone();
        match (t.kind, t.text.parse::<u32>()) {
            (TokKind::Number, Ok(n)) if t.text.bytes().all(|b| b.is_ascii_digit()) => {
                self.bump();
                Ok(n)
            }
            _ => Err(self.error(format!(
                "bad number `{}` (expected a non-negative integer)",
                crate::io::error::show_token(t.shown())
            ))),
        }
    }

    /// Parse an object name (a lower-case word, a number, or a quoted name)
    /// and intern it.
    pub fn object(&mut self) -> Result<ObjectId, ParseError> {
        let t = self.peek().clone();
        let name = match t.kind {
            TokKind::Ident | TokKind::Number | TokKind::Word => t.text.to_string(),
            TokKind::Quoted => t.unquoted(),
            _ => return Err(self.expected("an object name")),
        };
        self.bump();
        Ok(self.vocab.intern_object(&name))
    }

    fn term(&mut self, mode: TermMode, scope: &mut VarScope) -> Result<Term, ParseError> {
        let t = self.peek().clone();
        match t.kind {
            TokKind::Var => {
                if mode == TermMode::Ground {
                    return Err(self.error(format!(
                        "variable `{}` where an object is expected (this literal must be ground)",
                        t.text
                    )));
                }
                if scope.names.len() as u32 > MAX_VAR {
                    return Err(self.error("too many variables in one rule or definition"));
                }
                self.bump();
                Ok(Term::var(scope.temp(t.text)))
            }
            TokKind::Ident | TokKind::Number | TokKind::Word | TokKind::Quoted => {
                if mode == TermMode::Abstract {
                    return Err(self.error(format!(
                        "object `{}` in a rule (rules are abstract: use variables, which start with an upper-case letter)",
                        t.shown()
                    )));
                }
                Ok(Term::obj(self.object()?))
            }
            _ => Err(self.expected("a variable or an object")),
        }
    }

    /// Parse one literal: `p(t, …)`, `-p(t, …)`, `f(t, …) ⊙ v` (⊙ one of
    /// `= == != < <= > >=`), `f(t, …) = ?`, `f(t, …) += d`, `f(t, …) -= d`, or
    /// `t != t`. Variables get temporary ids of `scope`.
    pub fn literal(&mut self, mode: TermMode, scope: &mut VarScope) -> Result<Literal, ParseError> {
        let start = self.peek().clone();
        // `t != t`
        if matches!(
            start.kind,
            TokKind::Var | TokKind::Number | TokKind::Word | TokKind::Quoted
        ) || (start.kind == TokKind::Ident && self.peek_at(1).is_punct("!="))
        {
            let a = self.term(mode, scope)?;
            self.expect_punct("!=")?;
            let b = self.term(mode, scope)?;
            return Ok(Literal::Distinct(a, b));
        }
        let negated = self.eat_punct("-");
        let (name_tok, sym, args) = self.atom_parts(mode, scope)?;
        let t = self.peek().clone();
        let cmp = if t.kind == TokKind::Punct {
            match t.text {
                "=" | "==" if self.peek_at(1).is_punct("?") => {
                    self.bump();
                    self.bump();
                    Some(RawCmp::Any)
                }
                "=" | "==" | "!=" | "<" | "<=" | ">" | ">=" => {
                    self.bump();
                    let c = match t.text {
                        "=" | "==" => Cmp::Eq,
                        "!=" => Cmp::Ne,
                        "<" => Cmp::Lt,
                        "<=" => Cmp::Le,
                        ">" => Cmp::Gt,
                        _ => Cmp::Ge,
                    };
                    Some(RawCmp::Cmp(c, Value(self.number()?)))
                }
                "+=" => {
                    self.bump();
                    Some(RawCmp::Offset(Value(self.number()?)))
                }
                "-=" => {
                    self.bump();
                    Some(RawCmp::Offset(Value(-self.number()?)))
                }
                _ => None,
            }
        } else {
            None
        };
        build_literal(&self.vocab, sym, negated, args, cmp)
            .map_err(|m| ParseError::new(start.pos, name_tok.text, m))
    }

    fn atom_parts(
        &mut self,
        mode: TermMode,
        scope: &mut VarScope,
    ) -> Result<(Token<'a>, SymbolId, Args), ParseError> {
        let name_tok = self.peek().clone();
        if name_tok.kind != TokKind::Ident {
            return Err(self.expected("a literal like `name(args)`"));
        }
        let sym = self.vocab.lookup(name_tok.text).ok_or_else(|| {
            self.error(format!(
                "unknown symbol `{}` (not declared in the symbols section)",
                name_tok.text
            ))
        })?;
        self.bump();
        let open = self.peek().clone();
        if !self.eat_punct("(") {
            return Err(self.error_at(
                &name_tok,
                format!(
                    "expected `(` after `{}` (0-ary literals are written `{}()`)",
                    name_tok.text, name_tok.text
                ),
            ));
        }
        let mut args = Args::new();
        let unclosed = |p: &Self| {
            p.error_at(
                &open,
                format!(
                    "unclosed parenthesis after `{}` (expected `)`)",
                    name_tok.text
                ),
            )
        };
        if !self.eat_punct(")") {
            loop {
                if self.at_eof() || self.peek().is_punct(".") {
                    return Err(unclosed(self));
                }
                args.push(self.term(mode, scope)?);
                if self.eat_punct(")") {
                    break;
                }
                if !self.eat_punct(",") {
                    if self.at_eof() || self.peek().is_punct(".") {
                        return Err(unclosed(self));
                    }
                    return Err(self.expected("`,` or `)`"));
                }
            }
        }
        Ok((name_tok, sym, args))
    }

    /// Parse an atom `name(t, …)` (no sign, no comparison), checking its arity.
    pub fn atom(&mut self, mode: TermMode, scope: &mut VarScope) -> Result<Atom, ParseError> {
        let (name_tok, symbol, args) = self.atom_parts(mode, scope)?;
        let s = self.vocab.symbol(symbol);
        if s.arity as usize != args.len() {
            return Err(self.error_at(
                &name_tok,
                format!(
                    "wrong number of arguments: `{}` takes {}, got {}",
                    s.name,
                    s.arity,
                    args.len()
                ),
            ));
        }
        Ok(Atom { symbol, args })
    }

    /// Parse a comma-separated literal list up to (not including) the `.`
    /// that ends the statement; `true` (or nothing) is the empty list.
    pub fn literal_list(
        &mut self,
        mode: TermMode,
        scope: &mut VarScope,
    ) -> Result<Vec<Literal>, ParseError> {
        let mut out = Vec::new();
        if self.peek().is_punct(".") {
            return Ok(out);
        }
        if self.peek().is_ident("true") && self.peek_at(1).is_punct(".") {
            self.bump();
            return Ok(out);
        }
        loop {
            out.push(self.literal(mode, scope)?);
            if !self.eat_punct(",") {
                return Ok(out);
            }
        }
    }

    /// Parse `literal_list .` as a ground state: primitive facts (sorted);
    /// derived literals are checked and dropped, actions, negations and
    /// comparisons other than `=` are errors.
    pub fn state(&mut self) -> Result<Vec<Fact>, ParseError> {
        let mut facts = Vec::new();
        let mut seen: HashMap<GroundAtom, Value> = HashMap::new();
        let mut scope = VarScope::new();
        if self.peek().is_ident("true") && self.peek_at(1).is_punct(".") {
            self.bump();
        } else if !self.peek().is_punct(".") {
            loop {
                let at = self.peek().clone();
                let l = self.literal(TermMode::Ground, &mut scope)?;
                let (atom, value) = match l {
                    Literal::Pred {
                        atom,
                        positive: true,
                    } => (atom, Value(1.0)),
                    Literal::Cmp {
                        atom,
                        cmp: Cmp::Eq,
                        value,
                    } => (atom, value),
                    Literal::Pred {
                        positive: false, ..
                    } => {
                        return Err(self.error_at(
                            &at,
                            "negated literal in a state (states list only what is true)",
                        ));
                    }
                    _ => {
                        return Err(
                            self.error_at(&at, "a state gives function values as `f(args) = v`")
                        );
                    }
                };
                let sym = self.vocab.symbol(atom.symbol);
                if sym.kind == SymbolKind::Action {
                    return Err(self.error_at(&at, format!("action `{}` in a state", sym.name)));
                }
                let ga = GroundAtom::new(
                    atom.symbol,
                    atom.args.iter().map(|t| t.as_obj().expect("ground")),
                );
                match seen.get(&ga) {
                    Some(v) if *v != value => {
                        return Err(self.error_at(
                            &at,
                            format!(
                                "this literal contradicts an earlier value {v} of the same atom"
                            ),
                        ));
                    }
                    Some(_) => {}
                    None => {
                        seen.insert(ga.clone(), value);
                        if sym.kind == SymbolKind::Primitive {
                            facts.push(Fact { atom: ga, value });
                        }
                    }
                }
                if !self.eat_punct(",") {
                    break;
                }
            }
        }
        self.expect_punct(".")?;
        crate::state::normalize_facts(&mut facts).map_err(|e| self.error(e.to_string()))?;
        Ok(facts)
    }

    /// Parse a ground action literal (no `.`).
    pub fn action(&mut self) -> Result<GroundAtom, ParseError> {
        let at = self.peek().clone();
        let mut scope = VarScope::new();
        let l = self.literal(TermMode::Ground, &mut scope)?;
        match l {
            Literal::Pred {
                atom,
                positive: true,
            } if self.vocab.symbol(atom.symbol).kind == SymbolKind::Action => Ok(GroundAtom::new(
                atom.symbol,
                atom.args.iter().map(|t| t.as_obj().expect("ground")),
            )),
            _ => Err(self.error_at(&at, format!("`{}` is not an action literal", at.shown()))),
        }
    }

    /// Parse a symbol name and look it up.
    pub fn symbol_name(&mut self) -> Result<SymbolId, ParseError> {
        let t = self.peek().clone();
        if t.kind != TokKind::Ident {
            return Err(self.expected("a symbol name"));
        }
        let s = self.vocab.lookup(t.text).ok_or_else(|| {
            self.error(format!(
                "unknown symbol `{}` (not declared in the symbols section)",
                t.text
            ))
        })?;
        self.bump();
        Ok(s)
    }

    /// Skip to just after the next `.` (used to skip a statement).
    pub fn skip_statement(&mut self) {
        while !self.at_eof() && !self.peek().is_punct(".") {
            self.bump();
        }
        self.eat_punct(".");
    }
}
