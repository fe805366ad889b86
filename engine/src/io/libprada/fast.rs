//! Fast paths for the common form of the lines of large transition files:
//! plain ASCII literals `p(a b)` and `f(a)=v`. They accept a subset of what
//! the checked parsers accept and give the same result on it; on anything
//! else they give up (`None`) and the caller runs the checked parser, which
//! also produces the error messages. The tests compare both on random lines.

use crate::io::lexer::{LineCursor, parse_number, scan_number};
use crate::literal::{Fact, GroundAtom};
use crate::value::Value;
use crate::vocab::{SymbolKind, Vocabulary};
use smallvec::SmallVec;

/// ASCII whitespace (what `char::is_whitespace` accepts below 128).
#[inline]
fn is_ws(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\n' | 0x0b | 0x0c | b'\r')
}

/// An ASCII byte of a symbol name (see `literal::is_name_char`).
#[inline]
fn is_name_byte(b: u8) -> bool {
    b.is_ascii()
        && !is_ws(b)
        && !matches!(
            b,
            b',' | b'(' | b')' | b'#' | b'=' | b'<' | b'>' | b'!' | b'+'
        )
}

/// An ASCII byte of an argument (see `literal::is_arg_char`).
#[inline]
fn is_arg_byte(b: u8) -> bool {
    b.is_ascii() && !is_ws(b) && !matches!(b, b',' | b'(' | b')' | b'/' | b'#' | b'=')
}

/// The primitive facts of a state line, sorted, or `None` if the line is not
/// in the common form (negations, comparisons other than `=v`, `=1`/`=0` on
/// predicates, type annotations, variables, unknown symbols, wrong arities,
/// actions, duplicate atoms, non-ASCII text, …). On success the cursor is
/// left where the checked parser leaves it (at the end or at a `#`).
pub(super) fn state_line(c: &mut LineCursor<'_>, vocab: &mut Vocabulary) -> Option<Vec<Fact>> {
    let text = c.text();
    let b = text.as_bytes();
    let mut i = c.offset();
    // A literal takes at least 4 bytes (`p(a)`): no reallocation.
    let mut facts: Vec<Fact> = Vec::with_capacity((b.len() - i) / 4 + 1);
    let mut derived = false;
    loop {
        while i < b.len() && (is_ws(b[i]) || b[i] == b',') {
            i += 1;
        }
        if i == b.len() || b[i] == b'#' {
            break;
        }
        if b[i] == b'-' {
            return None;
        }
        let name_start = i;
        while i < b.len() && is_name_byte(b[i]) {
            i += 1;
        }
        let name = &text[name_start..i];
        while i < b.len() && is_ws(b[i]) {
            i += 1;
        }
        if name.is_empty() || b.get(i) != Some(&b'(') {
            return None;
        }
        i += 1;
        let sym = vocab.lookup(name)?;
        let s = vocab.symbol(sym);
        let (arity, kind, binary) = (s.arity as usize, s.kind, s.range.is_binary());
        if kind == SymbolKind::Action {
            return None;
        }
        let mut args: SmallVec<[_; 3]> = SmallVec::new();
        loop {
            while i < b.len() && (is_ws(b[i]) || b[i] == b',') {
                i += 1;
            }
            match b.get(i) {
                None => return None,
                Some(b')') => {
                    i += 1;
                    break;
                }
                Some(_) => {}
            }
            let arg_start = i;
            while i < b.len() && is_arg_byte(b[i]) {
                i += 1;
            }
            let a = &text[arg_start..i];
            if a.is_empty() || matches!(a, "X" | "Y" | "Z" | "V" | "W" | "U") {
                return None;
            }
            args.push(vocab.intern_object(a));
        }
        if args.len() != arity {
            return None;
        }
        // An optional `= number`; any other comparison is for the checked
        // parser.
        let mut j = i;
        while j < b.len() && is_ws(b[j]) {
            j += 1;
        }
        let value = match b.get(j) {
            Some(b'=') => {
                if matches!(b.get(j + 1), Some(b'=' | b'?')) {
                    return None;
                }
                let mut k = j + 1;
                while k < b.len() && is_ws(b[k]) {
                    k += 1;
                }
                let n = scan_number(&text[k..])?;
                let v = parse_number(&text[k..k + n])?;
                match b.get(k + n) {
                    None => {}
                    Some(&x) if is_ws(x) || x == b',' || x == b'#' => {}
                    Some(_) => return None,
                }
                i = k + n;
                Some(v)
            }
            Some(b'+' | b'<' | b'>' | b'!') => return None,
            Some(b'-') if b.get(j + 1) == Some(&b'=') => return None,
            _ => None,
        };
        let value = match (binary, value) {
            (true, None) => Value(1.0),
            (false, Some(v)) => Value(v),
            _ => return None,
        };
        derived |= kind == SymbolKind::Derived;
        facts.push(Fact {
            atom: GroundAtom { symbol: sym, args },
            value,
        });
    }
    facts.sort_unstable_by(|x, y| x.atom.cmp(&y.atom));
    if facts.windows(2).any(|w| w[0].atom == w[1].atom) {
        return None;
    }
    if derived {
        facts.retain(|f| vocab.symbol(f.atom.symbol).kind == SymbolKind::Primitive);
    }
    c.set_offset(i);
    Some(facts)
}

#[cfg(test)]
mod tests {
    use super::super::state::parse_state_line_checked;
    use super::*;
    use crate::io::common::vocabularies_equal;
    use crate::io::libprada::{parse_state_line, read_symbols};
    use proptest::prelude::*;

    const SYMBOLS: &str = "act 1 action binary
p 1 primitive binary
q 2 primitive binary
z 0 primitive binary
f 1 primitive integers
g 0 primitive reals
d 1 conjunction binary <-- p(X)
h 1 count integers <-- Num Y q(X Y)
";

    fn vocab() -> Vocabulary {
        let mut v = read_symbols(SYMBOLS).expect("symbols");
        v.intern_object("10");
        v
    }

    /// Parse `line` both ways on equal vocabularies; both must agree on the
    /// result (or the error), the cursor and the interned objects. Returns
    /// whether the fast path took the line.
    fn agree(line: &str) -> Result<bool, TestCaseError> {
        let (mut v1, mut v2) = (vocab(), vocab());
        let mut c1 = LineCursor::new(line, 7);
        let mut c2 = LineCursor::new(line, 7);
        let fast = state_line(&mut c1.clone(), &mut vocab()).is_some();
        let r1 = parse_state_line(&mut c1, &mut v1);
        let r2 = parse_state_line_checked(&mut c2, &mut v2);
        let bits = |r: &Result<Vec<Fact>, _>| {
            r.as_ref()
                .map(|f: &Vec<Fact>| f.iter().map(|f| f.value.0.to_bits()).collect::<Vec<_>>())
                .ok()
        };
        prop_assert_eq!(format!("{r1:?}"), format!("{r2:?}"), "line {:?}", line);
        prop_assert_eq!(bits(&r1), bits(&r2));
        if r1.is_ok() {
            prop_assert_eq!(c1.offset(), c2.offset());
        }
        prop_assert!(
            vocabularies_equal(&v1, &v2),
            "objects differ for {:?}",
            line
        );
        Ok(fast)
    }

    #[test]
    fn common_lines_take_the_fast_path_and_agree() {
        for line in [
            "p(10) q(10 11) f(11)=3 z() g()=-0.5",
            "q(11, 10), p(11) d(11) h(10)=1 # derived literals are dropped",
            "  f(12) = 1e3\tp(12)",
            "",
        ] {
            assert!(agree(line).expect("agree"), "{line:?}");
        }
        for line in [
            "p(10) -p(11)",
            "p(10) p(10)",
            "f(10)=1 f(10)=2",
            "p(10)=1",
            "f(10)==2",
            "p(X)",
            "p(10/box)",
            "act(10)",
            "p(10",
            "r(10)",
            "p(10 11)",
            "f(10)<3",
            "p(é)",
        ] {
            assert!(!agree(line).expect("agree"), "{line:?}");
        }
    }

    const NAMES: [&str; 12] = [
        "p", "q", "z", "f", "g", "d", "h", "p", "q", "f", "act", "nope",
    ];
    const ARGS: [&str; 12] = [
        "10", "11", "12", "a", "10", "11", "12", "X", "b/t", "1.5", "é", "",
    ];
    const SUFFIXES: [&str; 20] = [
        "", "", "", "", "", "=3", "=3", "= -2.5", "=1", "=0", "=?", "==2", "<3", "+=1", "-=1",
        "=x", "=1e3", "=2#c", " =4", "=5",
    ];
    const SEPS: [&str; 6] = [" ", ",", ", ", "\t", "  ", " #c "];

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]

        #[test]
        fn the_fast_path_agrees_with_the_checked_parser(
            lits in prop::collection::vec(
                (any::<bool>(), 0..NAMES.len(), prop::collection::vec(0..ARGS.len(), 0..3),
                 0..SUFFIXES.len(), 0..SEPS.len(), 0u8..20),
                0..6,
            )
        ) {
            let mut line = String::new();
            for (neg, name, args, suffix, sep, noise) in lits {
                if neg && noise < 3 {
                    line.push('-');
                }
                line.push_str(NAMES[name]);
                line.push_str(if noise == 4 { " (" } else { "(" });
                let args: Vec<&str> = args.iter().map(|&a| ARGS[a]).collect();
                line.push_str(&args.join(if noise % 2 == 0 { " " } else { "," }));
                if noise != 5 {
                    line.push(')');
                }
                line.push_str(SUFFIXES[suffix]);
                line.push_str(SEPS[sep]);
            }
            agree(&line)?;
        }
    }
}
