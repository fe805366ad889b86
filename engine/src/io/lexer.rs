//! Lexical helpers shared by every reader: a line cursor (for libPRADA's
//! line-oriented files), a tokenizer with line and column tracking (for the
//! native syntax), and number scanning and formatting.
//!
//! Every scanning function consumes at least one character or returns, so the
//! parsers built on them always make progress (no input can make them hang).

use super::error::{ParseError, Pos};

/// The physical lines of `text` with their 1-based numbers. A line ends at
/// `\n`; a trailing `\r` is removed (CRLF files).
pub fn lines(text: &str) -> impl Iterator<Item = (u32, &str)> {
    text.split('\n').enumerate().map(|(i, l)| {
        let l = l.strip_suffix('\r').unwrap_or(l);
        (u32::try_from(i + 1).unwrap_or(u32::MAX), l)
    })
}

/// The physical lines of a text by number (the same lines as [`lines`]):
/// line `i` counts from 0 and is line number `i + 1`. Nothing is stored per
/// line (a `Vec` of [`lines`] costs 24 bytes a line, twice the text of a
/// rules file): it remembers where the last line asked for starts and walks
/// from there, so readers that move through a file line by line, now and
/// then looking a line back, take linear time.
pub struct LineIndex<'a> {
    text: &'a str,
    len: usize,
    /// The last line asked for and the byte offset of its start.
    at: std::cell::Cell<(usize, usize)>,
}

impl<'a> LineIndex<'a> {
    /// Index the lines of `text`.
    pub fn new(text: &'a str) -> LineIndex<'a> {
        LineIndex {
            text,
            len: text.bytes().filter(|&b| b == b'\n').count() + 1,
            at: std::cell::Cell::new((0, 0)),
        }
    }

    /// Number of lines (at least 1).
    pub fn len(&self) -> usize {
        self.len
    }

    /// Always `false`: a text has at least one (possibly empty) line.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Line `i`: its number and its text (without `\n` and a trailing `\r`).
    pub fn get(&self, i: usize) -> Option<(u32, &'a str)> {
        if i >= self.len {
            return None;
        }
        let t = self.text;
        let (mut l, mut b) = self.at.get();
        if i < l && l - i > i {
            (l, b) = (0, 0);
        }
        while l < i {
            b += t[b..].find('\n').expect("a next line") + 1;
            l += 1;
        }
        while l > i {
            b = t[..b - 1].rfind('\n').map_or(0, |k| k + 1);
            l -= 1;
        }
        self.at.set((l, b));
        let end = t[b..].find('\n').map_or(t.len(), |k| b + k);
        let line = &t[b..end];
        Some((
            u32::try_from(i + 1).unwrap_or(u32::MAX),
            line.strip_suffix('\r').unwrap_or(line),
        ))
    }

    /// Line `i`; panics past the last line.
    pub fn at(&self, i: usize) -> (u32, &'a str) {
        self.get(i).expect("line index in range")
    }

    /// Every line, in order.
    pub fn iter(&self) -> impl Iterator<Item = (u32, &'a str)> + '_ {
        (0..self.len()).map(|i| self.at(i))
    }
}

/// The column (1-based, in characters) of byte `offset` of `line`.
pub fn column_of(line: &str, offset: usize) -> u32 {
    let mut off = offset.min(line.len());
    while !line.is_char_boundary(off) {
        off -= 1;
    }
    u32::try_from(line[..off].chars().count() + 1).unwrap_or(u32::MAX)
}

/// The text of the token starting at byte `offset` of `line`: up to the next
/// whitespace (at least one character; `end of line` at the end).
pub fn token_at(line: &str, offset: usize) -> &str {
    let mut off = offset.min(line.len());
    while !line.is_char_boundary(off) {
        off -= 1;
    }
    let rest = &line[off..];
    if rest.is_empty() {
        return "end of line";
    }
    let end = rest
        .char_indices()
        .find(|&(i, c)| i > 0 && c.is_whitespace())
        .map_or(rest.len(), |(i, _)| i);
    &rest[..end]
}

/// A cursor over one line of text, for the line-oriented libPRADA formats.
#[derive(Clone, Debug)]
pub struct LineCursor<'a> {
    text: &'a str,
    line: u32,
    pos: usize,
}

impl<'a> LineCursor<'a> {
    /// A cursor at the start of `text`, which is line `line` of its file.
    pub fn new(text: &'a str, line: u32) -> LineCursor<'a> {
        LineCursor { text, line, pos: 0 }
    }
    /// The whole line.
    pub fn text(&self) -> &'a str {
        self.text
    }
    /// The line number.
    pub fn line(&self) -> u32 {
        self.line
    }
    /// The byte offset in the line.
    pub fn offset(&self) -> usize {
        self.pos
    }
    /// Move to byte `offset` (must be a character boundary of the line).
    pub fn set_offset(&mut self, offset: usize) {
        debug_assert!(self.text.is_char_boundary(offset));
        self.pos = offset.min(self.text.len());
    }
    /// The position of byte `offset`.
    pub fn pos_of(&self, offset: usize) -> Pos {
        Pos::new(self.line, column_of(self.text, offset))
    }
    /// The current position.
    pub fn pos(&self) -> Pos {
        self.pos_of(self.pos)
    }
    /// The rest of the line.
    pub fn rest(&self) -> &'a str {
        &self.text[self.pos..]
    }
    /// The next character.
    pub fn peek(&self) -> Option<char> {
        self.rest().chars().next()
    }
    /// The character after the next one.
    pub fn peek2(&self) -> Option<char> {
        let mut it = self.rest().chars();
        it.next();
        it.next()
    }
    /// Consume and return the next character.
    pub fn bump(&mut self) -> Option<char> {
        let c = self.peek()?;
        self.pos += c.len_utf8();
        Some(c)
    }
    /// Consume `c` if it is next.
    pub fn eat(&mut self, c: char) -> bool {
        if self.peek() == Some(c) {
            self.pos += c.len_utf8();
            true
        } else {
            false
        }
    }
    /// Consume `s` if it is next.
    pub fn eat_str(&mut self, s: &str) -> bool {
        if self.rest().starts_with(s) {
            self.pos += s.len();
            true
        } else {
            false
        }
    }
    /// Skip whitespace.
    pub fn skip_ws(&mut self) {
        let rest = self.rest();
        let n = rest.len() - rest.trim_start().len();
        self.pos += n;
    }
    /// Is only whitespace left?
    pub fn at_end(&self) -> bool {
        self.rest().trim().is_empty()
    }
    /// Consume the longest prefix whose characters satisfy `f`.
    pub fn take_while(&mut self, mut f: impl FnMut(char) -> bool) -> &'a str {
        let rest = self.rest();
        let n = rest
            .char_indices()
            .find(|&(_, c)| !f(c))
            .map_or(rest.len(), |(i, _)| i);
        self.pos += n;
        &rest[..n]
    }
    /// The token at the cursor (for error messages).
    pub fn token(&self) -> &'a str {
        token_at(self.text, self.pos)
    }
    /// An error at the cursor naming the token there.
    pub fn error(&self, message: impl Into<String>) -> ParseError {
        ParseError::new(self.pos(), self.token(), message)
    }
    /// An error at byte `offset` about `token`.
    pub fn error_at(&self, offset: usize, token: &str, message: impl Into<String>) -> ParseError {
        ParseError::new(self.pos_of(offset), token, message)
    }
}

/// Length in bytes of the number at the start of `s`, in the syntax
/// `[+-]? (digits [. digits*] | . digits) ([eE] [+-]? digits)?`, or `None`.
pub fn scan_number(s: &str) -> Option<usize> {
    let b = s.as_bytes();
    let mut i = 0;
    if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
        i += 1;
    }
    let int_start = i;
    while i < b.len() && b[i].is_ascii_digit() {
        i += 1;
    }
    let mut digits = i > int_start;
    if i < b.len() && b[i] == b'.' {
        let frac_start = i + 1;
        let mut j = frac_start;
        while j < b.len() && b[j].is_ascii_digit() {
            j += 1;
        }
        if j > frac_start || digits {
            digits = digits || j > frac_start;
            i = j;
        }
    }
    if !digits {
        return None;
    }
    if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
        let mut j = i + 1;
        if j < b.len() && (b[j] == b'+' || b[j] == b'-') {
            j += 1;
        }
        let exp_start = j;
        while j < b.len() && b[j].is_ascii_digit() {
            j += 1;
        }
        if j > exp_start {
            i = j;
        }
    }
    Some(i)
}

/// Length in bytes of the value at the start of `s`: a number
/// ([`scan_number`]) or, with an optional sign, `inf`, `infinity` or `nan`
/// in any case — everything [`parse_number`] reads, and so everything
/// [`fmt_f64`] writes (a value read as `1e999` is infinite and prints as
/// `inf`).
pub fn scan_value(s: &str) -> Option<usize> {
    if let Some(n) = scan_number(s) {
        return Some(n);
    }
    let sign = usize::from(s.starts_with(['+', '-']));
    let rest = &s[sign..];
    ["infinity", "inf", "nan"]
        .iter()
        .find(|w| {
            rest.get(..w.len())
                .is_some_and(|p| p.eq_ignore_ascii_case(w))
        })
        .map(|w| sign + w.len())
}

/// Parse a whole string as a number (see [`scan_number`]; also `inf`, `nan`).
pub fn parse_number(s: &str) -> Option<f64> {
    let t = s.strip_prefix('+').unwrap_or(s);
    if scan_number(s) == Some(s.len()) {
        return t.parse::<f64>().ok();
    }
    let bare = t.strip_prefix('-').unwrap_or(t);
    if bare.eq_ignore_ascii_case("inf")
        || bare.eq_ignore_ascii_case("infinity")
        || bare.eq_ignore_ascii_case("nan")
    {
        return t.parse::<f64>().ok();
    }
    None
}

/// Format a float so that it reads back to the same bits: Rust's shortest
/// round-trip `{}` form, switching to `{:e}` for very small or large
/// magnitudes where that is shorter (`1e-10` rather than `0.0000000001`);
/// `inf`, `-inf`, `nan` for the special values.
pub fn fmt_f64(x: f64) -> String {
    if x.is_nan() {
        return "nan".into();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf".into() } else { "-inf".into() };
    }
    let plain = format!("{x}");
    if plain.len() > 8 {
        let exp = format!("{x:e}");
        if exp.len() < plain.len() {
            return exp;
        }
    }
    plain
}

/// A value as written (both syntaxes): integers without a fraction, other
/// numbers in the shortest form that reads back to the same bits
/// ([`fmt_f64`]).
pub fn fmt_value(v: crate::value::Value) -> String {
    match v.as_int() {
        Some(i) => i.to_string(),
        None => fmt_f64(v.0),
    }
}

/// Format like C++ `ostream << x` at precision `digits` (the `%g` style the
/// reference writers use): `digits` significant digits, trailing zeros
/// removed, exponent form `1e-05` when the exponent is below −4 or at least
/// `digits`.
pub fn fmt_g(x: f64, digits: usize) -> String {
    let digits = digits.max(1);
    if x.is_nan() {
        return "nan".into();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf".into() } else { "-inf".into() };
    }
    if x == 0.0 {
        return if x.is_sign_negative() {
            "-0".into()
        } else {
            "0".into()
        };
    }
    let e = format!("{:.*e}", digits - 1, x);
    let (mant, exp) = e.split_once('e').expect("exponent");
    let exp: i32 = exp.parse().expect("exponent");
    if exp < -4 || exp >= digits as i32 {
        let mant = strip_zeros(mant);
        let sign = if exp < 0 { '-' } else { '+' };
        format!("{mant}e{sign}{:02}", exp.abs())
    } else {
        let decimals = (digits as i32 - 1 - exp).max(0) as usize;
        strip_zeros(&format!("{x:.decimals$}")).to_string()
    }
}

fn strip_zeros(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

/// The kind of a native-syntax token.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum TokKind {
    /// A name starting with a lower-case letter: symbols, objects, keywords.
    Ident,
    /// A name starting with an upper-case letter or `_`: a variable.
    Var,
    /// A number (`2`, `-` is a separate token).
    Number,
    /// A word starting with a digit that is not a number (`3b`): an object.
    Word,
    /// A quoted name `'…'`.
    Quoted,
    /// Punctuation.
    Punct,
    /// End of input.
    Eof,
}

/// A native-syntax token.
#[derive(Clone, Debug, PartialEq)]
pub struct Token<'a> {
    /// Its kind.
    pub kind: TokKind,
    /// The text as written (with quotes for [`TokKind::Quoted`]).
    pub text: &'a str,
    /// Where it starts.
    pub pos: Pos,
}

impl Token<'_> {
    /// Is this the punctuation `p`?
    pub fn is_punct(&self, p: &str) -> bool {
        self.kind == TokKind::Punct && self.text == p
    }
    /// Is this the identifier (keyword) `w`?
    pub fn is_ident(&self, w: &str) -> bool {
        self.kind == TokKind::Ident && self.text == w
    }
    /// The token as shown in error messages.
    pub fn shown(&self) -> &str {
        if self.kind == TokKind::Eof {
            "end of file"
        } else {
            self.text
        }
    }
    /// The name a quoted token denotes (escapes `\\` and `\'` resolved).
    pub fn unquoted(&self) -> String {
        let inner = &self.text[1..self.text.len() - 1];
        let mut out = String::with_capacity(inner.len());
        let mut it = inner.chars();
        while let Some(c) = it.next() {
            if c == '\\' {
                if let Some(d) = it.next() {
                    out.push(d);
                }
            } else {
                out.push(c);
            }
        }
        out
    }
}

/// Quote a name for the native syntax: `'…'` with `\\` and `\'` escaped.
pub fn quote(name: &str) -> String {
    let mut out = String::with_capacity(name.len() + 2);
    out.push('\'');
    for c in name.chars() {
        if c == '\\' || c == '\'' {
            out.push('\\');
        }
        out.push(c);
    }
    out.push('\'');
    out
}

const PUNCT2: [&str; 8] = [":-", ":=", "!=", "<=", ">=", "+=", "-=", "=="];
const PUNCT1: &str = "(),.:=<>-+?{}/;";

fn is_name_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

/// Length in bytes of the native identifier at the start of `b`, 0 if none.
/// An identifier is a lower-case ASCII letter, then letters, digits and `_`,
/// where a `-` continues it only between two of those (`no-change`, not
/// `a--b` or `a-`): `[a-z][A-Za-z0-9_]*(-[A-Za-z0-9_]+)*`. This is the one
/// definition of an identifier: the lexer's [`TokKind::Ident`] tokens and
/// the symbol names [`Vocabulary::add`](crate::vocab::Vocabulary::add)
/// accepts (so every symbol a reader accepts prints natively).
pub fn ident_len(b: &[u8]) -> usize {
    if !b.first().is_some_and(u8::is_ascii_lowercase) {
        return 0;
    }
    let name = |i: usize| b.get(i).is_some_and(|&c| is_name_char(c as char));
    let mut i = 1;
    loop {
        while name(i) {
            i += 1;
        }
        if b.get(i) == Some(&b'-') && name(i + 1) {
            i += 1;
        } else {
            return i;
        }
    }
}

/// Is all of `s` one native identifier (see [`ident_len`])?
pub fn is_identifier(s: &str) -> bool {
    !s.is_empty() && ident_len(s.as_bytes()) == s.len()
}

/// A tokenizer of native-syntax text that produces the tokens one at a
/// time ([`Lexer::next_token`]), so that a parser keeps only the tokens it
/// still needs. `#` and `%` start comments that run to the end of the line.
/// After the last token it returns the [`TokKind::Eof`] token, again and
/// again.
pub struct Lexer<'a> {
    text: &'a str,
    /// Byte offset of the next token or blank.
    i: usize,
    line: u32,
    /// The column of a byte on the current line: its offset and column
    /// (columns are counted on from there, so a long line costs linear time).
    mark: (usize, u32),
}

impl<'a> Lexer<'a> {
    /// A tokenizer at the start of `text`.
    pub fn new(text: &'a str) -> Lexer<'a> {
        Lexer {
            text,
            i: 0,
            line: 1,
            mark: (0, 1),
        }
    }

    /// The column of byte `i` of the current line (not before the last
    /// position asked for).
    fn col(&mut self, i: usize) -> u32 {
        let n = u32::try_from(self.text[self.mark.0..i].chars().count()).unwrap_or(u32::MAX);
        self.mark = (i, self.mark.1.saturating_add(n));
        self.mark.1
    }

    /// The next token, or the error of the text that is not one.
    pub fn next_token(&mut self) -> Result<Token<'a>, ParseError> {
        let text = self.text;
        let b = text.as_bytes();
        let mut i = self.i;
        while i < b.len() {
            let c = b[i];
            if c == b'\n' {
                i += 1;
                self.line = self.line.saturating_add(1);
                self.mark = (i, 1);
                continue;
            }
            if c == b' ' || c == b'\t' || c == b'\r' {
                i += 1;
                continue;
            }
            if c == b'#' || c == b'%' {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
                continue;
            }
            let start = i;
            let pos = Pos::new(self.line, self.col(i));
            let kind;
            if c.is_ascii_lowercase() {
                i += ident_len(&b[i..]);
                kind = TokKind::Ident;
            } else if c.is_ascii_uppercase() || c == b'_' {
                i += 1;
                while i < b.len() && is_name_char(b[i] as char) {
                    i += 1;
                }
                kind = TokKind::Var;
            } else if c.is_ascii_digit() {
                let mut n = scan_number(&text[i..]).unwrap_or(1);
                if text[i..i + n].ends_with('.') {
                    // `2.` ends a statement: the dot is not part of the number.
                    n -= 1;
                }
                i += n;
                if i < b.len() && is_name_char(b[i] as char) {
                    while i < b.len() && is_name_char(b[i] as char) {
                        i += 1;
                    }
                    kind = TokKind::Word;
                } else {
                    kind = TokKind::Number;
                }
            } else if c == b'\'' {
                i += 1;
                loop {
                    if i >= b.len() || b[i] == b'\n' {
                        self.i = i;
                        return Err(ParseError::new(
                            pos,
                            &text[start..i],
                            "unterminated quoted name (expected a closing `'` on the same line)",
                        ));
                    }
                    if b[i] == b'\\' && i + 1 < b.len() && b[i + 1] != b'\n' {
                        i += 2;
                        // Keep `i` on a character boundary.
                        while i < b.len() && !text.is_char_boundary(i) {
                            i += 1;
                        }
                        continue;
                    }
                    if b[i] == b'\'' {
                        i += 1;
                        break;
                    }
                    i += 1;
                }
                kind = TokKind::Quoted;
            } else if let Some(p) = PUNCT2.iter().find(|p| text[i..].starts_with(**p)) {
                i += p.len();
                kind = TokKind::Punct;
            } else if PUNCT1.as_bytes().contains(&c) {
                i += 1;
                kind = TokKind::Punct;
            } else {
                let ch = text[i..].chars().next().expect("char");
                return Err(ParseError::new(
                    pos,
                    &ch.to_string(),
                    format!("unexpected character `{}`", ch.escape_default()),
                ));
            }
            self.i = i;
            return Ok(Token {
                kind,
                text: &text[start..i],
                pos,
            });
        }
        self.i = i;
        // The end of the last line, without a final `\r` (a line ending, as
        // `lines` and `ParseError::at_end` count it; once the end-of-file
        // token stood one column past the line, a fuzz finding).
        let end = b.len() - usize::from(text.ends_with('\r'));
        Ok(Token {
            kind: TokKind::Eof,
            text: "",
            pos: Pos::new(self.line, self.col(end.max(self.mark.0))),
        })
    }
}

/// Split native-syntax text into tokens (see [`Lexer`]). The last token is
/// [`TokKind::Eof`].
pub fn tokenize(text: &str) -> Result<Vec<Token<'_>>, ParseError> {
    let mut lexer = Lexer::new(text);
    let mut toks = Vec::new();
    loop {
        let t = lexer.next_token()?;
        let eof = t.kind == TokKind::Eof;
        toks.push(t);
        if eof {
            return Ok(toks);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn g_format_matches_cpp_precision_3() {
        assert_eq!(fmt_g(0.71, 3), "0.71");
        assert_eq!(fmt_g(1.0, 3), "1");
        assert_eq!(fmt_g(0.6666, 3), "0.667");
        assert_eq!(fmt_g(1e-5, 3), "1e-05");
        assert_eq!(fmt_g(0.0001, 3), "0.0001");
        assert_eq!(fmt_g(1234.0, 3), "1.23e+03");
        assert_eq!(fmt_g(123.4, 3), "123");
        assert_eq!(fmt_g(-0.01, 3), "-0.01");
        assert_eq!(fmt_g(0.833679, 3), "0.834");
    }

    #[test]
    fn shortest_floats_round_trip() {
        for x in [
            0.1,
            1e-10,
            1e300,
            -2.5,
            0.30000000000000004,
            1e-5,
            123456789.125,
        ] {
            let s = fmt_f64(x);
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{s}");
        }
        assert_eq!(fmt_f64(1e-10), "1e-10");
        assert_eq!(fmt_f64(0.5), "0.5");
    }

    /// The identifier rule, against a plain reading of it and against the
    /// lexer, on every string of up to 5 characters over `a B 1 _ - .`.
    #[test]
    fn identifiers_are_what_the_lexer_reads_as_one_ident() {
        let spec = |s: &str| {
            let b = s.as_bytes();
            b.first().is_some_and(u8::is_ascii_lowercase)
                && b.iter()
                    .all(|&c| c.is_ascii_alphanumeric() || c == b'_' || c == b'-')
                && !s.contains("--")
                && !s.ends_with('-')
        };
        let alphabet = ['a', 'B', '1', '_', '-', '.'];
        let mut words = vec![String::new()];
        let mut checked = 0;
        for _ in 0..5 {
            let mut next = Vec::new();
            for w in &words {
                for c in alphabet {
                    let s = format!("{w}{c}");
                    let lexed = tokenize(&s).is_ok_and(|t| {
                        t.len() == 2 && t[0].kind == TokKind::Ident && t[0].text == s
                    });
                    assert_eq!(is_identifier(&s), spec(&s), "{s}");
                    assert_eq!(is_identifier(&s), lexed, "{s}");
                    checked += usize::from(spec(&s));
                    next.push(s);
                }
            }
            words = next;
        }
        assert_eq!(checked, 585);
        assert!(!is_identifier(""));
        assert!(is_identifier("no-change") && is_identifier("aboveNotable"));
        assert!(!is_identifier("g--rab") && !is_identifier("grab-"));
        assert_eq!(ident_len(b"g--rab"), 1);
        assert_eq!(ident_len(b"on-table(x)"), 8);
    }

    #[test]
    fn numbers_scan_like_the_reference_plus_our_fix() {
        assert_eq!(scan_number("1.0"), Some(3));
        assert_eq!(scan_number("+1"), Some(2));
        assert_eq!(scan_number(".5"), Some(2));
        assert_eq!(scan_number("-0.01 x"), Some(5));
        assert_eq!(scan_number("1e-3"), Some(4));
        assert_eq!(scan_number("1e"), Some(1));
        assert_eq!(scan_number("-on(1)"), None);
        assert_eq!(scan_number("."), None);
        assert_eq!(scan_value("-inf, x"), Some(4));
        assert_eq!(scan_value("NaN"), Some(3));
        assert_eq!(scan_value("infinity"), Some(8));
        assert_eq!(scan_value("2e5x"), Some(3));
        assert_eq!(scan_value("in"), None);
        assert_eq!(scan_value("-"), None);
        for x in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN, 1e308] {
            let t = fmt_f64(x);
            assert_eq!(scan_value(&t), Some(t.len()), "{t}");
            assert_eq!(parse_number(&t).map(f64::to_bits), Some(x.to_bits()), "{t}");
        }
        assert_eq!(parse_number("+1"), Some(1.0));
        assert_eq!(parse_number("1x"), None);
    }

    #[test]
    fn tokens_carry_positions() {
        let t = tokenize("p(X) :- q(X, 'a b'). # c\n  r(31).").unwrap();
        let kinds: Vec<_> = t
            .iter()
            .map(|t| (t.text, t.pos.line, t.pos.column))
            .collect();
        assert_eq!(kinds[0], ("p", 1, 1));
        assert_eq!(kinds[4], (":-", 1, 6));
        assert_eq!(t[9].unquoted(), "a b");
        assert_eq!(kinds[12], ("r", 2, 3));
        assert_eq!(t[14].kind, TokKind::Number);
        assert_eq!(t.last().unwrap().kind, TokKind::Eof);
        assert!(tokenize("p('ab").is_err());
        assert!(tokenize("p(@)").is_err());
        assert_eq!(tokenize("no-change").unwrap()[0].text, "no-change");
        assert_eq!(tokenize("2.").unwrap()[0].text, "2");
    }

    /// The end-of-file token is on the last line as [`lines`] has it (a
    /// final `\r` ends that line) and where `ParseError::at_end` puts it;
    /// after `t\r` it stood at column 3 of a 1-character line (found by the
    /// `native` fuzz target, `tests/fuzz_regressions/native-eof-after-cr`).
    #[test]
    fn end_of_file_is_on_the_last_line() {
        for text in ["a t\r", "a t", "a\r\nt\r", "a\n\r", "\r", "a\r\r", "'é'\r"] {
            let eof = tokenize(text).unwrap().last().unwrap().pos;
            let (n, last) = lines(text).last().unwrap();
            assert_eq!(eof.line, n, "{text:?}");
            assert!(eof.column as usize <= last.chars().count() + 1, "{text:?}");
            let at_end = super::super::error::ParseError::at_end(text, "x").pos();
            assert_eq!(
                (eof.line, eof.column),
                (at_end.line, at_end.column),
                "{text:?}"
            );
        }
    }

    #[test]
    fn line_index_has_the_lines_of_lines() {
        for text in ["", "a", "a\n", "a\r\nb\n\nc", "\n\n", "é\r\n"] {
            let idx = LineIndex::new(text);
            let want: Vec<(u32, &str)> = lines(text).collect();
            assert_eq!(idx.iter().collect::<Vec<_>>(), want, "{text:?}");
            assert_eq!(idx.len(), want.len());
            assert_eq!(idx.get(want.len()), None);
            // Any order of access.
            for k in (0..want.len())
                .rev()
                .chain([0, want.len() - 1, want.len() / 2])
            {
                assert_eq!(idx.at(k), want[k], "{text:?} line {k}");
            }
        }
    }

    /// Columns are counted on from the previous token: a long line takes
    /// linear time (it took quadratic time, 0.36 s for 65 000 commas, so
    /// a million would take minutes), with multi-byte characters counted
    /// once each.
    #[test]
    fn long_lines_are_tokenized_in_linear_time() {
        let n = 1_000_000;
        let text = format!("'é'{}\nx", ",".repeat(n));
        let t = tokenize(&text).unwrap();
        assert_eq!(t.len(), n + 3, "the name, the commas, `x` and the end");
        assert_eq!((t[n].pos.line, t[n].pos.column), (1, n as u32 + 3));
        assert_eq!(
            (t[n + 1].text, t[n + 1].pos.line, t[n + 1].pos.column),
            ("x", 2, 1)
        );
        assert_eq!(t[n + 2].pos.column, 2);
    }
}
