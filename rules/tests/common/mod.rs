//! Test helpers: a tiny reader for the libPRADA symbol and data files used by
//! the demo fixtures (test code only; the real readers live in `io`).
#![allow(dead_code)]

pub mod chain;

use relkin_engine::{
    Atom, Cmp, Definition, Deriver, ExperienceSet, Fact, GroundAtom, Literal, Quantifier, Range,
    Symbol, SymbolKind, Term, Value, VarId, Vocabulary,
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

/// Read a libPRADA symbols file (the definition kinds used by the demos).
pub fn read_symbols(text: &str) -> Vocabulary {
    let mut vocab = Vocabulary::new();
    let mut defs = Vec::new();
    for line in text.lines() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let (head, def) = match line.find("<--") {
            Some(i) => (&line[..i], Some(line[i + 3..].trim().to_string())),
            None => (line, None),
        };
        let f: Vec<&str> = head.split_whitespace().collect();
        let (name, arity, kind, range) = (f[0], f[1].parse::<u32>().unwrap(), f[2], f[3]);
        let range = match range {
            "binary" => Range::Binary,
            "integer_set" => Range::IntegerSet((0..=5).collect()),
            "integers" => Range::Integers,
            _ => Range::Reals,
        };
        let k = match kind {
            "action" => SymbolKind::Action,
            "primitive" => SymbolKind::Primitive,
            _ => SymbolKind::Derived,
        };
        if vocab.lookup(name).is_some() {
            continue;
        }
        let id = vocab
            .add(Symbol {
                name: name.into(),
                arity,
                kind: if k == SymbolKind::Derived {
                    SymbolKind::Primitive
                } else {
                    k
                },
                range,
                definition: None,
            })
            .unwrap();
        if k == SymbolKind::Derived {
            defs.push((id, kind.to_string(), def.unwrap_or_default()));
        }
    }
    for (id, kind, def) in defs {
        let toks: Vec<String> = tokens(&def);
        let d = match kind.as_str() {
            "transclosure" => Definition::TransClosure {
                base: vocab.lookup(&toks[1]).unwrap(),
            },
            "sum" => Definition::Sum {
                base: vocab.lookup(&toks[1]).unwrap(),
            },
            "count" => {
                let lit = toks.iter().find(|t| t.contains('(')).unwrap();
                Definition::Count {
                    body: parse_literal(&mut vocab, lit),
                }
            }
            _ => {
                let quantifier = if toks.first().map(|s| s.as_str()) == Some("All") {
                    Quantifier::All
                } else {
                    Quantifier::Exists
                };
                let body = toks
                    .iter()
                    .filter(|t| t.contains('('))
                    .map(|t| parse_literal(&mut vocab, t))
                    .collect();
                Definition::Conjunction { quantifier, body }
            }
        };
        vocab.set_definition(id, d);
    }
    vocab
}

/// Read SAS_SAS data: pre line, action line, post line, optional reward.
pub fn read_sas_sas(vocab: &mut Vocabulary, text: &str) -> ExperienceSet {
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
        i += 3;
        let mut reward = 0.0;
        if let Some(l) = lines.get(i)
            && (l.starts_with('-') && !l.contains('(')
                || l.starts_with(|c: char| c.is_ascii_digit()))
        {
            reward = l.parse().unwrap();
            i += 1;
        }
        set.push(vocab, &deriver, pre, action, post, [reward], 1.0)
            .unwrap();
    }
    set
}

/// Read SASAS data: alternating state and action lines.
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
