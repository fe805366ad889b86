//! The `symbols:` section: declarations, Datalog clauses and definitions.

use super::parser::{Parser, TermMode, VarScope};
use crate::ids::SymbolId;
use crate::io::common::check_definitions;
use crate::io::error::{ParseError, Pos};
use crate::io::lexer::{TokKind, Token};
use crate::literal::Literal;
use crate::value::Value;
use crate::vocab::{Definition, Quantifier, Range, Symbol, SymbolKind};
use hashbrown::HashMap;

/// How a derived symbol is defined, as seen in the first pass.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum DefForm {
    Clauses,
    Other,
}

pub(super) fn default_range(keyword: &str) -> Range {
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
pub(super) fn read_symbols_section(p: &mut Parser<'_>) -> Result<(), ParseError> {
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
                        crate::io::error::show_token(t.shown())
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
