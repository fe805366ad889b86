//! The native relkin format (`.rk`): sections of `.`-terminated statements,
//! Datalog clauses for derived predicates, `#` and `%` comments. See
//! `docs/format.md` in the repository for the full description.
//!
//! Printing is canonical (variables `X Y Z V W U X6 X7 …`, floats in Rust's
//! shortest round-trip form), and `parse(print(x)) == x` holds exactly for
//! vocabularies, experience sets, states and goals (and, in relkin-rules, rule
//! sets).

use super::common::{
    DataFile, DataLayout, Goal, MAX_VAR, RawCmp, build_literal, canonical_var, check_definitions,
    var_name,
};
use super::error::{ParseError, Pos};
use super::lexer::{Lexer, TokKind, Token, fmt_f64, quote};
use crate::derive::Deriver;
use crate::experience::ExperienceSet;
use crate::ids::{ObjectId, SymbolId, VarId};
use crate::literal::{Args, Atom, Fact, GroundAtom, Literal, Term};
use crate::value::{Cmp, Value};
use crate::vocab::{Definition, Quantifier, Range, Symbol, SymbolKind, Vocabulary};
use hashbrown::HashMap;
use std::collections::VecDeque;
use std::fmt::Write as _;

/// The section keywords of the native format.
pub const SECTIONS: [&str; 6] = [
    "symbols",
    "objects",
    "experiences",
    "rules",
    "state",
    "goal",
];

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
/// rules crate parses its `rules:` section with it (see [`SectionHook`]).
///
/// Tokens are made as the parser moves on ([`Lexer`]) and forgotten once
/// passed, so memory does not grow with the file: a few tokens ahead are
/// kept for [`Parser::peek_at`], and everything from a [`Parser::hold`] on
/// for [`Parser::seek`]. A text that is not a token is an error once the
/// parser reaches it (see [`Parser::finish`]).
pub struct Parser<'a> {
    lexer: Lexer<'a>,
    /// Tokens `base..`: behind the cursor only those held, then the cursor's
    /// and [`LOOKAHEAD`] more (fewer at the end, the last being end-of-file).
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
    /// The current token.
    pub fn peek(&self) -> &Token<'a> {
        &self.toks[self.i - self.base]
    }
    /// The token `k` places ahead (the end-of-file token past the end);
    /// `k` is at most [`LOOKAHEAD`].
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
            super::error::show_token(t.shown())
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
                    super::error::show_token(t.shown())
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
                super::error::show_token(t.shown())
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

/// A parser for sections the engine does not know (the rules crate's
/// `rules:` section).
pub trait SectionHook {
    /// Does this hook parse sections called `name`?
    fn handles(&self, name: &str) -> bool;
    /// Parse the statements of one such section: called just after its
    /// header; must stop at the next section header or the end of the input
    /// ([`Parser::at_section_header`], [`Parser::at_eof`]).
    fn parse_section(&mut self, name: &str, p: &mut Parser<'_>) -> Result<(), ParseError>;
}

/// What a native file holds.
#[derive(Clone, Debug, Default)]
pub struct NativeDocument {
    /// The vocabulary: the file's `symbols:` section if it has one, else the
    /// one given to the parser; objects of the file interned.
    pub vocab: Vocabulary,
    /// Whether the file has a `symbols:` section.
    pub has_symbols: bool,
    /// The `experiences:` sections, if any.
    pub experiences: Option<ExperienceSet>,
    /// The `state:` statement, if any (primitive facts, sorted).
    pub state: Option<Vec<Fact>>,
    /// The `goal:` statement, if any.
    pub goal: Option<Goal>,
    /// The section names in order of appearance.
    pub sections: Vec<String>,
}

/// Does `text` have a `symbols:` section?
pub fn has_symbols_section(text: &str) -> bool {
    match Parser::new(text, Vocabulary::new()) {
        Ok(mut p) => {
            while !p.at_eof() {
                if p.peek().is_ident("symbols") && p.peek_at(1).is_punct(":") {
                    return true;
                }
                p.bump();
            }
            false
        }
        Err(_) => false,
    }
}

/// Parse a native file. Without a `symbols:` section the vocabulary `base`
/// is used (an error if there is none and a section needs one); with one,
/// `base` is ignored. `hook` parses the sections the engine does not know.
pub fn parse_document(
    text: &str,
    base: Option<&Vocabulary>,
    mut hook: Option<&mut dyn SectionHook>,
) -> Result<NativeDocument, ParseError> {
    let own = has_symbols_section(text);
    let start_vocab = if own {
        Vocabulary::new()
    } else {
        base.cloned().unwrap_or_default()
    };
    let have_vocab = !own && base.is_some();
    let mut p = Parser::new(text, start_vocab)?;
    let mut doc = NativeDocument {
        has_symbols: own,
        ..NativeDocument::default()
    };
    let mut symbols_done = have_vocab;
    let mut deriver: Option<Deriver> = None;
    let mut sections = || -> Result<(), ParseError> {
        while !p.at_eof() {
            if !p.at_section_header() {
                return Err(p.expected("a section header (`symbols:`, `objects:`, `experiences:`, `state:`, `goal:` or `rules:`)"));
            }
            let header = p.bump();
            let name = header.text;
            doc.sections.push(name.to_string());
            let needs_vocab = |symbols_done: bool, p: &Parser<'_>| -> Result<(), ParseError> {
                if symbols_done {
                    Ok(())
                } else {
                    Err(p.error_at(
                    &header,
                    format!("section `{name}` needs a vocabulary: add a `symbols:` section before it, or give a symbols file"),
                ))
                }
            };
            match name {
                "objects" => {
                    p.expect_punct(":")?;
                    if !p.peek().is_punct(".") {
                        loop {
                            p.object()?;
                            if !p.eat_punct(",") {
                                break;
                            }
                        }
                    }
                    p.expect_punct(".")?;
                }
                "symbols" => {
                    p.expect_punct(":")?;
                    if symbols_done {
                        return Err(p.error_at(&header, "a second `symbols:` section (or one after data): a file has at most one, before its data"));
                    }
                    read_symbols_section(&mut p)?;
                    symbols_done = true;
                }
                "experiences" => {
                    p.expect_punct(":")?;
                    needs_vocab(symbols_done, &p)?;
                    if deriver.is_none() {
                        deriver = Some(
                            Deriver::new(&p.vocab)
                                .map_err(|e| p.error_at(&header, format!("vocabulary: {e}")))?,
                        );
                    }
                    let set = doc.experiences.get_or_insert_with(ExperienceSet::new);
                    read_experiences_section(&mut p, set, deriver.as_ref().expect("deriver"))?;
                }
                "state" => {
                    p.expect_punct(":")?;
                    needs_vocab(symbols_done, &p)?;
                    if doc.state.is_some() {
                        return Err(p.error_at(
                            &header,
                            "a second `state:` statement (a file holds at most one state)",
                        ));
                    }
                    doc.state = Some(p.state()?);
                }
                "goal" => {
                    needs_vocab(symbols_done, &p)?;
                    if doc.goal.is_some() {
                        return Err(p.error_at(&header, "a second `goal` statement"));
                    }
                    doc.goal = Some(read_goal_statement(&mut p)?);
                }
                _ => {
                    p.expect_punct(":")?;
                    needs_vocab(symbols_done, &p)?;
                    match hook.as_deref_mut() {
                        Some(h) if h.handles(name) => h.parse_section(name, &mut p)?,
                        _ => {
                            return Err(p.error_at(
                                &header,
                                format!("section `{name}` is not expected in this file"),
                            ));
                        }
                    }
                }
            }
        }
        Ok(())
    };
    let result = sections();
    p.finish(result)?;
    doc.vocab = p.vocab;
    Ok(doc)
}

fn read_goal_statement(p: &mut Parser<'_>) -> Result<Goal, ParseError> {
    let mut scope = VarScope::new();
    let goal = if p.eat_kw("maximize") {
        p.expect_punct(":")?;
        let at = p.peek().clone();
        let s = p.symbol_name()?;
        if !p.vocab.symbol(s).is_function() {
            return Err(p.error_at(&at, format!("`{}` is not a function", at.text)));
        }
        Goal::Maximize(s)
    } else if p.eat_kw("all") {
        p.expect_punct(":")?;
        Goal::All(p.literal_list(TermMode::Ground, &mut scope)?)
    } else {
        p.expect_punct(":")?;
        Goal::Literal(p.literal(TermMode::Ground, &mut scope)?)
    };
    let lits: Vec<&Literal> = match &goal {
        Goal::Literal(l) => vec![l],
        Goal::All(ls) => ls.iter().collect(),
        Goal::Maximize(_) => vec![],
    };
    for l in lits {
        if let Some(a) = l.atom()
            && p.vocab.symbol(a.symbol).kind == SymbolKind::Action
        {
            return Err(p.error(format!(
                "action `{}` in a goal",
                p.vocab.symbol(a.symbol).name
            )));
        }
    }
    p.expect_punct(".")?;
    Ok(goal)
}

// ---------------------------------------------------------------------------
// Symbols
// ---------------------------------------------------------------------------

/// How a derived symbol is defined, as seen in the first pass.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum DefForm {
    Clauses,
    Other,
}

fn default_range(keyword: &str) -> Range {
    match keyword {
        "count" | "sum" | "max" | "difference" | "change" => Range::Integers,
        "avg" | "reward" => Range::Reals,
        _ => Range::Binary,
    }
}

fn parse_range(p: &mut Parser<'_>) -> Result<Range, ParseError> {
    if p.eat_kw("binary") {
        return Ok(Range::Binary);
    }
    if p.eat_kw("integers") {
        return Ok(Range::Integers);
    }
    if p.eat_kw("reals") {
        return Ok(Range::Reals);
    }
    if p.eat_punct("{") {
        let mut vals = Vec::new();
        if !p.eat_punct("}") {
            loop {
                let at = p.peek().clone();
                let neg = p.eat_punct("-");
                let t = p.peek().clone();
                let v = match (t.kind, t.text.parse::<i64>()) {
                    (TokKind::Number, Ok(v)) => v,
                    _ => {
                        return Err(
                            p.error_at(&at, format!("bad integer `{}` in a value set", t.shown()))
                        );
                    }
                };
                p.bump();
                vals.push(if neg { -v } else { v });
                if p.eat_punct("}") {
                    break;
                }
                p.expect_punct(",")?;
            }
        }
        return Ok(Range::IntegerSet(vals));
    }
    Err(p.expected("a range (`binary`, `integers`, `reals` or a value set `{1, 2, 3}`)"))
}

struct Pending<'t> {
    id: SymbolId,
    stmt: usize,
    head: Token<'t>,
    form: DefForm,
}

/// Parse a `symbols:` section into `p.vocab`: first every declaration and
/// head (so definitions may refer to symbols declared later), then the
/// definitions.
fn read_symbols_section(p: &mut Parser<'_>) -> Result<(), ParseError> {
    let mut pending: Vec<Pending<'_>> = Vec::new();
    let mut forms: HashMap<SymbolId, (DefForm, usize)> = HashMap::new();
    // Pass 1: declarations and heads (their tokens are held for pass 2).
    p.hold();
    while !p.at_eof() && !p.at_section_header() {
        let stmt = p.index();
        let first = p.peek().clone();
        if first.kind != TokKind::Ident {
            return Err(p.expected("a symbol declaration (`action a/1.`, `primitive p/2.`) or a definition (`p(X) :- …`)"));
        }
        let decl_kind = match first.text {
            "action" => Some(SymbolKind::Action),
            "primitive" => Some(SymbolKind::Primitive),
            "derived" => Some(SymbolKind::Derived),
            _ => None,
        };
        if let Some(kind) = decl_kind
            && p.peek_at(1).kind == TokKind::Ident
        {
            p.bump();
            let name = p.bump();
            p.expect_punct("/")?;
            let arity = p.unsigned()?;
            let range = if p.eat_punct(":") {
                parse_range(p)?
            } else {
                Range::Binary
            };
            p.expect_punct(".")?;
            p.vocab
                .add(Symbol {
                    name: name.text.to_string(),
                    arity,
                    kind,
                    range,
                    definition: None,
                })
                .map_err(|e| p.error_at(&name, e.to_string()))?;
            continue;
        }
        // A head `name(V, …) [: range] (:- | :=) …`.
        let head = p.bump();
        p.expect_punct("(")?;
        let mut arity = 0u32;
        if !p.eat_punct(")") {
            loop {
                let t = p.peek().clone();
                if t.kind != TokKind::Var {
                    return Err(p.error(format!(
                        "expected a variable in the head of `{}`, found `{}` (head arguments are distinct variables)",
                        head.text,
                        super::error::show_token(t.shown())
                    )));
                }
                p.bump();
                arity += 1;
                if p.eat_punct(")") {
                    break;
                }
                p.expect_punct(",")?;
            }
        }
        let range = if p.eat_punct(":") {
            Some(parse_range(p)?)
        } else {
            None
        };
        let arrow = p.peek().clone();
        let (form, keyword) = if p.eat_punct(":-") {
            (DefForm::Clauses, "")
        } else if p.eat_punct(":=") {
            let k = p.peek().clone();
            if !matches!(
                k.text,
                "all"
                    | "some"
                    | "closure"
                    | "count"
                    | "sum"
                    | "avg"
                    | "max"
                    | "change"
                    | "difference"
                    | "reward"
            ) || k.kind != TokKind::Ident
            {
                return Err(p.expected("a definition keyword (`all`, `some`, `closure`, `count`, `sum`, `avg`, `max`, `change`, `difference`, `reward`)"));
            }
            (DefForm::Other, k.text)
        } else {
            return Err(p.expected("`:-` (Datalog clause) or `:=` (definition)"));
        };
        let _ = arrow;
        let range_given = range.is_some();
        let range = range.unwrap_or_else(|| default_range(keyword));
        let id = match p.vocab.lookup(head.text) {
            None => p
                .vocab
                .add(Symbol {
                    name: head.text.to_string(),
                    arity,
                    kind: SymbolKind::Derived,
                    range,
                    definition: None,
                })
                .map_err(|e| p.error_at(&head, e.to_string()))?,
            Some(id) => {
                let s = p.vocab.symbol(id);
                let prev = forms.get(&id).copied();
                if s.kind != SymbolKind::Derived || prev.is_none() {
                    return Err(p.error_at(
                        &head,
                        format!(
                            "`{}` is declared as {}, it cannot also be defined here",
                            head.text,
                            match s.kind {
                                SymbolKind::Action => "an action",
                                SymbolKind::Primitive => "a primitive",
                                SymbolKind::Derived => "a derived symbol without definition",
                            }
                        ),
                    ));
                }
                if form == DefForm::Other || prev.map(|x| x.0) == Some(DefForm::Other) {
                    return Err(p.error_at(&head, format!("`{}` is defined twice", head.text)));
                }
                if s.arity != arity {
                    return Err(p.error_at(
                        &head,
                        format!(
                            "`{}` was defined with {} arguments, here with {arity}",
                            head.text, s.arity
                        ),
                    ));
                }
                if range_given && s.range != range {
                    return Err(p.error_at(
                        &head,
                        format!("`{}` was defined with another range", head.text),
                    ));
                }
                id
            }
        };
        forms.entry(id).or_insert((form, stmt));
        pending.push(Pending {
            id,
            stmt,
            head,
            form,
        });
        p.skip_statement();
    }
    let end = p.index();
    // Pass 2: definitions.
    let mut clauses: HashMap<SymbolId, Vec<Vec<Literal>>> = HashMap::new();
    let mut order: Vec<SymbolId> = Vec::new();
    let mut first_head: HashMap<SymbolId, Pos> = HashMap::new();
    for pd in &pending {
        p.seek(pd.stmt);
        let arity = p.vocab.symbol(pd.id).arity as usize;
        p.bump(); // name
        p.expect_punct("(")?;
        let mut head_names: Vec<&str> = Vec::with_capacity(arity);
        let mut head_toks = Vec::new();
        while !p.eat_punct(")") {
            let t = p.bump();
            if t.kind == TokKind::Var {
                head_names.push(t.text);
                head_toks.push(t);
            }
        }
        let mut scope = VarScope::with_head(&head_names)
            .map_err(|i| p.error_at(&head_toks[i], format!("variable `{}` repeats in the head of `{}` (head arguments are distinct variables)", head_names[i], pd.head.text)))?;
        if p.eat_punct(":") {
            parse_range(p)?;
        }
        first_head.entry(pd.id).or_insert(pd.head.pos);
        if pd.form == DefForm::Clauses {
            p.expect_punct(":-")?;
            if p.peek().is_ident("false") && p.peek_at(1).is_punct(".") {
                // `p(X) :- false.`: no clause (an empty definition).
                p.bump();
                p.expect_punct(".")?;
                if !clauses.contains_key(&pd.id) {
                    order.push(pd.id);
                }
                clauses.entry(pd.id).or_default();
                continue;
            }
            let body = p.literal_list(TermMode::Mixed, &mut scope)?;
            check_body(p, &body, &pd.head)?;
            p.expect_punct(".")?;
            let map = scope.finish();
            let body = body.iter().map(|l| VarScope::remap(&map, l)).collect();
            if !clauses.contains_key(&pd.id) {
                order.push(pd.id);
            }
            clauses.entry(pd.id).or_default().push(body);
        } else {
            p.expect_punct(":=")?;
            let def = read_definition(p, &mut scope, pd)?;
            p.expect_punct(".")?;
            p.vocab.set_definition(pd.id, def);
        }
    }
    for id in order {
        let c = clauses.remove(&id).expect("clauses");
        p.vocab.set_definition(id, Definition::Clauses(c));
    }
    p.seek(end);
    p.release();
    if let Err((s, msg)) = check_definitions(&p.vocab) {
        let pos = first_head.get(&s).copied().unwrap_or_default();
        return Err(ParseError::new(pos, &p.vocab.symbol(s).name, msg));
    }
    Ok(())
}

fn check_body(p: &Parser<'_>, body: &[Literal], head: &Token<'_>) -> Result<(), ParseError> {
    for l in body {
        if let Some(a) = l.atom() {
            let s = p.vocab.symbol(a.symbol);
            if s.kind == SymbolKind::Action {
                return Err(p.error_at(
                    head,
                    format!("action `{}` in the definition of `{}`", s.name, head.text),
                ));
            }
        }
        if matches!(l, Literal::Offset { .. }) {
            return Err(p.error_at(
                head,
                format!("an offset `+=` in the definition of `{}`", head.text),
            ));
        }
    }
    Ok(())
}

fn read_definition(
    p: &mut Parser<'_>,
    scope: &mut VarScope,
    pd: &Pending<'_>,
) -> Result<Definition, ParseError> {
    let kw = p.bump();
    let name = pd.head.text;
    let function_base = |p: &mut Parser<'_>| -> Result<SymbolId, ParseError> {
        let at = p.peek().clone();
        let s = p.symbol_name()?;
        if !p.vocab.symbol(s).is_function() {
            return Err(p.error_at(
                &at,
                format!("`{}` is not a function (non-binary) symbol", at.text),
            ));
        }
        Ok(s)
    };
    let def = match kw.text {
        "all" | "some" => {
            let body = p.literal_list(TermMode::Mixed, scope)?;
            check_body(p, &body, &pd.head)?;
            let map = scope.finish();
            Definition::Conjunction {
                quantifier: if kw.text == "all" {
                    Quantifier::All
                } else {
                    Quantifier::Exists
                },
                body: body.iter().map(|l| VarScope::remap(&map, l)).collect(),
            }
        }
        "closure" => {
            let at = p.peek().clone();
            let base = p.symbol_name()?;
            let b = p.vocab.symbol(base);
            if p.vocab.symbol(pd.id).arity != 2 || b.arity != 2 || !b.is_predicate() {
                return Err(p.error_at(
                    &at,
                    format!(
                        "closure `{name}` needs arity 2 and a binary base predicate of arity 2"
                    ),
                ));
            }
            Definition::TransClosure { base }
        }
        "count" => {
            let body = p.literal(TermMode::Mixed, scope)?;
            check_body(p, std::slice::from_ref(&body), &pd.head)?;
            let map = scope.finish();
            Definition::Count {
                body: VarScope::remap(&map, &body),
            }
        }
        "sum" => Definition::Sum {
            base: function_base(p)?,
        },
        "avg" => Definition::Avg {
            base: function_base(p)?,
        },
        "max" => Definition::Max {
            base: function_base(p)?,
        },
        "change" => Definition::FunctionChange {
            base: function_base(p)?,
        },
        "difference" => {
            let at1 = p.peek().clone();
            let first = p.atom(TermMode::Mixed, scope)?;
            if !p.vocab.symbol(first.symbol).is_function() {
                return Err(p.error_at(
                    &at1,
                    format!("`{}` is not a function (difference `{name}`)", at1.text),
                ));
            }
            p.expect_punct(",")?;
            let at2 = p.peek().clone();
            let second = p.atom(TermMode::Mixed, scope)?;
            if second.symbol != first.symbol {
                return Err(p.error_at(
                    &at2,
                    format!("the two atoms of difference `{name}` must be of one function symbol"),
                ));
            }
            let mut restriction = Vec::new();
            if p.eat_kw("where") {
                restriction = p.literal_list(TermMode::Mixed, scope)?;
                check_body(p, &restriction, &pd.head)?;
            }
            let map = scope.finish();
            Definition::FunctionDifference {
                first: VarScope::remap_atom(&map, &first),
                second: VarScope::remap_atom(&map, &second),
                restriction: restriction
                    .iter()
                    .map(|l| VarScope::remap(&map, l))
                    .collect(),
            }
        }
        "reward" => {
            let value = Value(p.number()?);
            let mut body = Vec::new();
            if p.eat_kw("if") {
                body = p.literal_list(TermMode::Mixed, scope)?;
                check_body(p, &body, &pd.head)?;
            }
            let map = scope.finish();
            Definition::FunctionReward {
                value,
                body: body.iter().map(|l| VarScope::remap(&map, l)).collect(),
            }
        }
        _ => return Err(p.error_at(&kw, "unknown definition keyword")),
    };
    Ok(def)
}

// ---------------------------------------------------------------------------
// Experiences
// ---------------------------------------------------------------------------

fn read_experiences_section(
    p: &mut Parser<'_>,
    set: &mut ExperienceSet,
    deriver: &Deriver,
) -> Result<(), ParseError> {
    while !p.at_eof() && !p.at_section_header() {
        let hdr = p.peek().clone();
        p.expect_kw("experience")?;
        if !p.peek().is_punct(":") {
            match p.peek().kind {
                TokKind::Number | TokKind::Ident | TokKind::Word | TokKind::Quoted => {
                    p.bump();
                }
                _ => return Err(p.expected("`:` after `experience` (or a label)")),
            }
        }
        p.expect_punct(":")?;
        let (mut pre, mut action, mut post, mut rewards, mut weight) =
            (None, None, None, None, None);
        loop {
            let f = p.peek().clone();
            if f.kind != TokKind::Ident || !p.peek_at(1).is_punct(":") {
                break;
            }
            let dup = |p: &Parser<'_>| {
                p.error_at(&f, format!("`{}` given twice in one experience", f.text))
            };
            match f.text {
                "pre" => {
                    p.bump();
                    p.bump();
                    if pre.is_some() {
                        return Err(dup(p));
                    }
                    pre = Some(p.state()?);
                }
                "post" => {
                    p.bump();
                    p.bump();
                    if post.is_some() {
                        return Err(dup(p));
                    }
                    post = Some(p.state()?);
                }
                "action" => {
                    p.bump();
                    p.bump();
                    if action.is_some() {
                        return Err(dup(p));
                    }
                    action = Some(p.action()?);
                    p.expect_punct(".")?;
                }
                "reward" => {
                    p.bump();
                    p.bump();
                    if rewards.is_some() {
                        return Err(dup(p));
                    }
                    let mut r = Vec::new();
                    if !p.peek().is_punct(".") {
                        loop {
                            r.push(p.number()?);
                            if !p.eat_punct(",") {
                                break;
                            }
                        }
                    }
                    p.expect_punct(".")?;
                    rewards = Some(r);
                }
                "weight" => {
                    p.bump();
                    p.bump();
                    if weight.is_some() {
                        return Err(dup(p));
                    }
                    let at = p.peek().clone();
                    let w = p.number()?;
                    if w.is_nan() || w < 0.0 {
                        return Err(p.error_at(
                            &at,
                            format!("bad weight `{}` (weights are ≥ 0)", fmt_f64(w)),
                        ));
                    }
                    p.expect_punct(".")?;
                    weight = Some(w);
                }
                _ => break,
            }
        }
        let missing = |what: &str| {
            p.error(format!(
                "experience without `{what}:` (expected `{what}: …` here)"
            ))
        };
        let pre = pre.ok_or_else(|| missing("pre"))?;
        let action = action.ok_or_else(|| missing("action"))?;
        let post = post.ok_or_else(|| missing("post"))?;
        set.push(
            &p.vocab,
            deriver,
            pre,
            action,
            post,
            rewards.unwrap_or_default(),
            weight.unwrap_or(1.0),
        )
        .map_err(|e| p.error_at(&hdr, e.to_string()))?;
    }
    Ok(())
}

// ---------------------------------------------------------------------------
// Printing
// ---------------------------------------------------------------------------

/// A value as written: integers without a fraction, other numbers in the
/// shortest form that reads back to the same bits ([`fmt_f64`]).
pub fn fmt_value(v: Value) -> String {
    match v.as_int() {
        Some(i) => i.to_string(),
        None => fmt_f64(v.0),
    }
}

/// An object name as written: bare when it is a lower-case word or starts
/// with a digit (`a`, `box_1`, `31`), quoted otherwise.
pub fn object_text(name: &str) -> std::borrow::Cow<'_, str> {
    let b = name.as_bytes();
    let simple = !b.is_empty()
        && (b[0].is_ascii_lowercase() || b[0].is_ascii_digit())
        && b.iter().all(|&c| c.is_ascii_alphanumeric() || c == b'_');
    if simple {
        std::borrow::Cow::Borrowed(name)
    } else {
        std::borrow::Cow::Owned(quote(name))
    }
}

/// Write a term: a variable by its canonical name, an object by name.
pub fn write_term(vocab: &Vocabulary, t: Term, out: &mut String) {
    match t.as_var() {
        Some(v) => out.push_str(&var_name(v)),
        None => out.push_str(&object_text(vocab.object_name(t.as_obj().expect("object")))),
    }
}

/// Write an atom `name(t, …)`.
pub fn write_atom(vocab: &Vocabulary, a: &Atom, out: &mut String) {
    out.push_str(&vocab.symbol(a.symbol).name);
    out.push('(');
    for (i, &t) in a.args.iter().enumerate() {
        if i > 0 {
            out.push_str(", ");
        }
        write_term(vocab, t, out);
    }
    out.push(')');
}

/// Write a literal in native syntax.
pub fn write_literal(vocab: &Vocabulary, l: &Literal, out: &mut String) {
    match l {
        Literal::Pred { atom, positive } => {
            if !positive {
                out.push('-');
            }
            write_atom(vocab, atom, out);
        }
        Literal::Cmp { atom, cmp, value } => {
            write_atom(vocab, atom, out);
            let _ = write!(out, " {} {}", cmp.as_str(), fmt_value(*value));
        }
        Literal::AnyValue { atom } => {
            write_atom(vocab, atom, out);
            out.push_str(" = ?");
        }
        Literal::Offset { atom, delta } => {
            write_atom(vocab, atom, out);
            let _ = write!(out, " += {}", fmt_value(*delta));
        }
        Literal::Distinct(a, b) => {
            write_term(vocab, *a, out);
            out.push_str(" != ");
            write_term(vocab, *b, out);
        }
    }
}

/// Write a comma-separated literal list (`true` when empty).
pub fn write_literals(vocab: &Vocabulary, ls: &[Literal], out: &mut String) {
    if ls.is_empty() {
        out.push_str("true");
    }
    for (i, l) in ls.iter().enumerate() {
        if i > 0 {
            out.push_str(", ");
        }
        write_literal(vocab, l, out);
    }
}

fn write_range(r: &Range, out: &mut String) {
    super::common::write_range(r, ("{", ", ", "}"), out);
}

fn def_keyword(d: &Definition) -> &'static str {
    match d {
        Definition::Conjunction {
            quantifier: Quantifier::All,
            ..
        } => "all",
        Definition::Conjunction { .. } => "some",
        Definition::Clauses(_) => "",
        Definition::TransClosure { .. } => "closure",
        Definition::Count { .. } => "count",
        Definition::Sum { .. } => "sum",
        Definition::Avg { .. } => "avg",
        Definition::Max { .. } => "max",
        Definition::FunctionDifference { .. } => "difference",
        Definition::FunctionReward { .. } => "reward",
        Definition::FunctionChange { .. } => "change",
    }
}

fn write_head(s: &Symbol, out: &mut String) {
    out.push_str(&s.name);
    out.push('(');
    for i in 0..s.arity {
        if i > 0 {
            out.push_str(", ");
        }
        out.push_str(&var_name(VarId(i)));
    }
    out.push(')');
}

/// Write the `objects:` statement (nothing when there are no objects).
pub fn write_objects(vocab: &Vocabulary, out: &mut String) {
    if vocab.num_objects() == 0 {
        return;
    }
    out.push_str("objects: ");
    for i in 0..vocab.num_objects() {
        if i > 0 {
            out.push_str(", ");
        }
        out.push_str(&object_text(vocab.object_name(ObjectId::from(i))));
    }
    out.push_str(".\n\n");
}

/// Write the `symbols:` section, in declaration order.
pub fn write_symbols_section(vocab: &Vocabulary, out: &mut String) {
    out.push_str("symbols:\n");
    for (_, s) in vocab.symbols() {
        let decl = match (&s.kind, &s.definition) {
            (SymbolKind::Action, _) => Some("action"),
            (SymbolKind::Primitive, _) => Some("primitive"),
            (SymbolKind::Derived, None) => Some("derived"),
            (SymbolKind::Derived, Some(_)) => None,
        };
        if let Some(kw) = decl {
            let _ = write!(out, "  {kw} {}/{}", s.name, s.arity);
            if !s.range.is_binary() {
                out.push_str(": ");
                write_range(&s.range, out);
            }
            out.push_str(".\n");
            continue;
        }
        let d = s.definition.as_ref().expect("definition");
        let kw = def_keyword(d);
        let range_suffix = |out: &mut String| {
            if s.range != default_range(kw) {
                out.push_str(": ");
                write_range(&s.range, out);
            }
        };
        if let Definition::Clauses(cs) = d {
            if cs.is_empty() {
                out.push_str("  ");
                write_head(s, out);
                range_suffix(out);
                out.push_str(" :- false.\n");
            }
            for (k, c) in cs.iter().enumerate() {
                out.push_str("  ");
                write_head(s, out);
                if k == 0 {
                    range_suffix(out);
                }
                out.push_str(" :- ");
                write_literals(vocab, c, out);
                out.push_str(".\n");
            }
            continue;
        }
        out.push_str("  ");
        write_head(s, out);
        range_suffix(out);
        let _ = write!(out, " := {kw} ");
        match d {
            Definition::Conjunction { body, .. } => write_literals(vocab, body, out),
            Definition::TransClosure { base }
            | Definition::Sum { base }
            | Definition::Avg { base }
            | Definition::Max { base }
            | Definition::FunctionChange { base } => out.push_str(&vocab.symbol(*base).name),
            Definition::Count { body } => write_literal(vocab, body, out),
            Definition::FunctionDifference {
                first,
                second,
                restriction,
            } => {
                write_atom(vocab, first, out);
                out.push_str(", ");
                write_atom(vocab, second, out);
                if !restriction.is_empty() {
                    out.push_str(" where ");
                    write_literals(vocab, restriction, out);
                }
            }
            Definition::FunctionReward { value, body } => {
                out.push_str(&fmt_value(*value));
                if !body.is_empty() {
                    out.push_str(" if ");
                    write_literals(vocab, body, out);
                }
            }
            Definition::Clauses(_) => unreachable!(),
        }
        out.push_str(".\n");
    }
    out.push('\n');
}

/// Write a vocabulary: its objects and its symbols.
pub fn write_vocabulary(vocab: &Vocabulary) -> String {
    let mut out = String::from("# relkin native format\n");
    write_objects(vocab, &mut out);
    write_symbols_section(vocab, &mut out);
    out
}

fn preamble(vocab: &Vocabulary, with_symbols: bool) -> String {
    if with_symbols {
        write_vocabulary(vocab)
    } else {
        let mut out = String::from("# relkin native format\n");
        write_objects(vocab, &mut out);
        out
    }
}

/// Write facts as a comma-separated list (`true` when empty).
pub fn write_facts(vocab: &Vocabulary, facts: impl IntoIterator<Item = Fact>, out: &mut String) {
    let mut first = true;
    for f in facts {
        if !first {
            out.push_str(", ");
        }
        first = false;
        write_fact(vocab, &f, out);
    }
    if first {
        out.push_str("true");
    }
}

/// Write one fact: `on(a, b)` or `size(a) = 3`.
pub fn write_fact(vocab: &Vocabulary, f: &Fact, out: &mut String) {
    write_atom(vocab, &f.atom.to_atom(), out);
    if vocab.symbol(f.atom.symbol).is_function() {
        out.push_str(" = ");
        out.push_str(&fmt_value(f.value));
    }
}

/// Write an experience set (with the vocabulary's objects, and its symbols
/// when `with_symbols`). States are written with their primitive facts.
pub fn write_experiences(vocab: &Vocabulary, set: &ExperienceSet, with_symbols: bool) -> String {
    let mut out = preamble(vocab, with_symbols);
    out.push_str("experiences:\n");
    let prim = |f: &Fact| vocab.symbol(f.atom.symbol).kind == SymbolKind::Primitive;
    for (i, e) in set.iter().enumerate() {
        let _ = writeln!(out, "  experience {i}:");
        out.push_str("    pre: ");
        write_facts(vocab, set.pre(i).facts().filter(prim), &mut out);
        out.push_str(".\n    action: ");
        write_atom(vocab, &e.action.to_atom(), &mut out);
        out.push_str(".\n    post: ");
        write_facts(vocab, set.post(i).facts().filter(prim), &mut out);
        out.push_str(".\n");
        if !e.rewards.is_empty() {
            out.push_str("    reward: ");
            let r: Vec<String> = e.rewards.iter().map(|&r| fmt_f64(r)).collect();
            out.push_str(&r.join(", "));
            out.push_str(".\n");
        }
        if e.weight.to_bits() != 1.0f64.to_bits() {
            let _ = writeln!(out, "    weight: {}.", fmt_f64(e.weight));
        }
    }
    out
}

/// Write a state (its primitive facts).
pub fn write_state(vocab: &Vocabulary, facts: &[Fact], with_symbols: bool) -> String {
    let mut out = preamble(vocab, with_symbols);
    out.push_str("state: ");
    write_facts(
        vocab,
        facts
            .iter()
            .filter(|f| vocab.symbol(f.atom.symbol).kind == SymbolKind::Primitive)
            .cloned(),
        &mut out,
    );
    out.push_str(".\n");
    out
}

/// Write a goal.
pub fn write_goal(vocab: &Vocabulary, g: &Goal, with_symbols: bool) -> String {
    let mut out = preamble(vocab, with_symbols);
    match g {
        Goal::Literal(l) => {
            out.push_str("goal: ");
            write_literal(vocab, l, &mut out);
        }
        Goal::All(ls) => {
            out.push_str("goal all: ");
            write_literals(vocab, ls, &mut out);
        }
        Goal::Maximize(s) => {
            out.push_str("goal maximize: ");
            out.push_str(&vocab.symbol(*s).name);
        }
    }
    out.push_str(".\n");
    out
}

/// The experiences of a native file, as a [`DataFile`].
pub fn data_file(doc: NativeDocument) -> DataFile {
    DataFile {
        experiences: doc.experiences.unwrap_or_default(),
        layout: DataLayout::SasSas,
    }
}
