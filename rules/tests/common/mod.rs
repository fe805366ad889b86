//! Test helpers: the libPRADA demo fixtures (read with `relkin_engine::io`),
//! and tiny parsers for literals, rules and states written in test code.
#![allow(dead_code)]

use relkin_engine::io::{DataLayout, libprada};
use relkin_engine::{
    Atom, Cmp, Deriver, ExperienceSet, Fact, GroundAtom, Literal, Term, Value, VarId, Vocabulary,
};

/// The reference's fixture files, as copied into the repository.
pub const FIXTURES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/fixtures/libprada");

fn var_index(s: &str) -> Option<u32> {
    match s {
        "X" => Some(0),
        "Y" => Some(1),
        "Z" => Some(2),
        "V" => Some(3),
        "W" => Some(4),
        "U" => Some(5),
        _ => None,
    }
}

/// Split `a(b c)=3 -d(e)` into literal tokens.
fn tokens(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut depth = 0;
    for c in line.chars() {
        match c {
            '(' => {
                depth += 1;
                cur.push(c)
            }
            ')' => {
                depth -= 1;
                cur.push(c)
            }
            ' ' | '\t' | ',' if depth == 0 => {
                if !cur.is_empty() {
                    out.push(std::mem::take(&mut cur));
                }
            }
            ',' => cur.push(' '),
            _ => cur.push(c),
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

/// Parse a literal token over variables (letters) or objects (other names).
pub fn parse_literal(vocab: &mut Vocabulary, tok: &str) -> Literal {
    let (neg, t) = match tok.strip_prefix('-') {
        Some(r) => (true, r),
        None => (false, tok),
    };
    let open = t.find('(').expect("(");
    let close = t.rfind(')').expect(")");
    let name = &t[..open];
    let sym = vocab
        .lookup(name)
        .unwrap_or_else(|| panic!("unknown symbol {name}"));
    let args: Vec<Term> = t[open + 1..close]
        .split_whitespace()
        .map(|a| match var_index(a) {
            Some(v) => Term::var(VarId(v)),
            None => Term::obj(vocab.intern_object(a)),
        })
        .collect();
    let atom = Atom::new(sym, args);
    let rest = &t[close + 1..];
    if let Some(v) = rest.strip_prefix("=") {
        Literal::Cmp {
            atom,
            cmp: Cmp::Eq,
            value: Value(v.parse().expect("value")),
        }
    } else if neg {
        Literal::neg(atom)
    } else {
        Literal::pos(atom)
    }
}

/// Parse a ground fact list (a state line).
pub fn parse_facts(vocab: &mut Vocabulary, line: &str) -> Vec<Fact> {
    tokens(line)
        .iter()
        .map(|t| {
            let l = parse_literal(vocab, t);
            let atom = l.atom().expect("atom");
            let g = GroundAtom::new(
                atom.symbol,
                atom.args.iter().map(|a| a.as_obj().expect("ground")),
            );
            match l {
                Literal::Cmp { value, .. } => Fact { atom: g, value },
                _ => Fact {
                    atom: g,
                    value: Value(1.0),
                },
            }
        })
        .collect()
}

pub fn parse_action(vocab: &mut Vocabulary, line: &str) -> GroundAtom {
    let t = line.split('#').next().expect("line").trim();
    let l = parse_literal(vocab, t);
    let a = l.atom().expect("atom");
    GroundAtom::new(a.symbol, a.args.iter().map(|x| x.as_obj().expect("ground")))
}

/// Read a libPRADA symbols file.
pub fn read_symbols(text: &str) -> Vocabulary {
    libprada::read_symbols(text).unwrap()
}

/// Read SAS_SAS data: pre line, action line, post line, optional reward.
pub fn read_sas_sas(vocab: &mut Vocabulary, text: &str) -> ExperienceSet {
    libprada::read_transitions(text, vocab, Some(DataLayout::SasSas))
        .unwrap()
        .experiences
}

/// Read SASAS data: alternating state and action lines, each step with
/// reward 0 (the real reader gives a SASAS trajectory no reward column).
pub fn read_sasas(vocab: &mut Vocabulary, text: &str) -> ExperienceSet {
    let deriver = Deriver::new(vocab).unwrap();
    let lines: Vec<&str> = text
        .lines()
        .map(|l| l.trim())
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .collect();
    let mut set = ExperienceSet::new();
    let mut i = 0;
    while i + 2 < lines.len() {
        let pre = parse_facts(vocab, lines[i]);
        let action = parse_action(vocab, lines[i + 1]);
        let post = parse_facts(vocab, lines[i + 2]);
        set.push(vocab, &deriver, pre, action, post, [0.0], 1.0)
            .unwrap();
        i += 2;
    }
    set
}

/// The tasksensitive_example demo.
pub fn ts_demo() -> (Vocabulary, ExperienceSet) {
    let mut v = read_symbols(
        &std::fs::read_to_string(format!("{FIXTURES}/tasksensitive_example/symbols.dat")).unwrap(),
    );
    let d = read_sas_sas(
        &mut v,
        &std::fs::read_to_string(format!("{FIXTURES}/tasksensitive_example/data.dat")).unwrap(),
    );
    (v, d)
}

/// The relational_learn demo (blocks world).
pub fn blocks_demo() -> (Vocabulary, ExperienceSet) {
    let mut v = read_symbols(
        &std::fs::read_to_string(format!("{FIXTURES}/relational_learn/symbols.dat")).unwrap(),
    );
    let d = read_sasas(
        &mut v,
        &std::fs::read_to_string(format!("{FIXTURES}/relational_learn/data.dat")).unwrap(),
    );
    (v, d)
}

/// Parse a rule from `action`, `context` and `(probability, outcome)` lines.
pub fn rule(
    vocab: &mut Vocabulary,
    action: &str,
    context: &str,
    outcomes: &[(f64, &str)],
    noise: f64,
) -> relkin_rules::Rule {
    let a = parse_literal(vocab, action).atom().unwrap().clone();
    let context = tokens(context)
        .iter()
        .map(|t| parse_literal(vocab, t))
        .collect();
    relkin_rules::Rule {
        action: a,
        context,
        outcomes: outcomes
            .iter()
            .map(|(p, o)| relkin_rules::Outcome {
                literals: tokens(o).iter().map(|t| parse_literal(vocab, t)).collect(),
                probability: *p,
                reward: None,
            })
            .collect(),
        noise,
        noise_reward: None,
    }
}

/// Print a rule set.
pub fn show(vocab: &Vocabulary, rs: &relkin_rules::RuleSet) -> String {
    let term = |t: &Term| match t.as_var() {
        Some(v) => ["X", "Y", "Z", "V", "W", "U", "6", "7", "8", "9"]
            .get(v.index())
            .unwrap_or(&"?")
            .to_string(),
        None => vocab.object_name(t.as_obj().unwrap()).to_string(),
    };
    let atom = |a: &Atom| {
        format!(
            "{}({})",
            vocab.symbol(a.symbol).name,
            a.args.iter().map(term).collect::<Vec<_>>().join(" ")
        )
    };
    let lit = |l: &Literal| match l {
        Literal::Pred { atom: a, positive } => {
            format!("{}{}", if *positive { "" } else { "-" }, atom(a))
        }
        Literal::Cmp {
            atom: a,
            cmp,
            value,
        } => format!("{}{}{}", atom(a), cmp.as_str(), value),
        Literal::AnyValue { atom: a } => format!("{}=?", atom(a)),
        Literal::Offset { atom: a, delta } => format!("{}+={}", atom(a), delta),
        Literal::Distinct(x, y) => format!("{}!={}", term(x), term(y)),
    };
    let mut s = String::new();
    for r in &rs.rules {
        s += &format!(
            "{}: {} ->",
            atom(&r.action),
            r.context.iter().map(lit).collect::<Vec<_>>().join(" ")
        );
        for o in &r.outcomes {
            s += &format!(
                " {:.3} [{}]",
                o.probability,
                o.literals.iter().map(lit).collect::<Vec<_>>().join(" ")
            );
        }
        s += &format!(" {:.2e} noise\n", r.noise);
    }
    s
}

/// Build a vocabulary and data from symbols-file and SAS_SAS text.
pub fn world(symbols: &str, data: &str) -> (Vocabulary, ExperienceSet) {
    let mut v = read_symbols(symbols);
    let d = read_sas_sas(&mut v, data);
    (v, d)
}

/// Parse a context (space-separated literals over X, Y, Z …).
pub fn ctx(vocab: &mut Vocabulary, s: &str) -> Vec<Literal> {
    tokens(s).iter().map(|t| parse_literal(vocab, t)).collect()
}

/// The action pattern `name(X, …)`.
pub fn pattern(vocab: &Vocabulary, name: &str) -> Atom {
    let s = vocab.lookup(name).unwrap();
    relkin_rules::Rule::action_pattern(s, vocab.symbol(s).arity as usize)
}

/// Parse a context over variables only (no objects are interned).
pub fn lits(vocab: &Vocabulary, s: &str) -> Vec<Literal> {
    let mut v = vocab.clone();
    ctx(&mut v, s)
}
