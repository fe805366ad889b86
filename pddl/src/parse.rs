//! The reader of PDDL/PPDDL text: s-expressions to the syntax tree of
//! [`crate::ast`], checking the shape of every construct. Names are checked
//! against their declarations later, by [`crate::domain`] and
//! [`crate::instance`].

use crate::ast::{
    Action, At, AtomF, Derived, Domain, Effect, Formula, OBJECT, PredicateDecl, Probability,
    Problem, Term, TypedName,
};
use crate::error::PddlError;
use crate::sexpr::{self, SExpr};
use relkin_engine::io::Pos;

/// Tolerance of the check that the probabilities of a `probabilistic`
/// effect sum to at most 1.
pub const PROBABILITY_TOLERANCE: f64 = 1e-9;

fn syntax(e: &SExpr, message: impl Into<String>) -> PddlError {
    PddlError::syntax(e.pos(), &e.shown(), message)
}

fn unsupported(e: &SExpr, feature: &str, why: &str) -> PddlError {
    PddlError::unsupported(e.pos(), &e.shown(), feature, why)
}

/// The single `(define …)` of a file, split into its items.
fn define<'a>(doc: &'a sexpr::Document, what: &str) -> Result<&'a [SExpr], PddlError> {
    let Some(first) = doc.exprs.first() else {
        return Err(PddlError::syntax(
            doc.end,
            "end of file",
            format!("expected `(define ({what} …) …)`, the file is empty"),
        ));
    };
    if let Some(extra) = doc.exprs.get(1) {
        return Err(syntax(
            extra,
            "text after the `(define …)` (one domain or problem per file)",
        ));
    }
    match first.list() {
        Some(items) if first.head() == Some("define") => Ok(&items[1..]),
        _ => Err(syntax(first, format!("expected `(define ({what} …) …)`"))),
    }
}

/// `(<kw> name)`.
fn named(e: &SExpr, kw: &str) -> Result<String, PddlError> {
    match e.list() {
        Some([k, n]) if k.atom() == Some(kw) => match n.atom() {
            Some(name) => Ok(name.to_string()),
            None => Err(syntax(n, format!("expected a name after `{kw}`"))),
        },
        _ => Err(syntax(e, format!("expected `({kw} <name>)`"))),
    }
}

fn is_var(s: &str) -> bool {
    s.starts_with('?') && s.len() > 1
}

fn name_atom<'a>(e: &'a SExpr, what: &str) -> Result<&'a str, PddlError> {
    match e.atom() {
        Some(s) if is_name(s) => Ok(s),
        _ => Err(syntax(e, format!("expected {what}"))),
    }
}

/// Is `s` a name (not a variable, keyword or `-`)?
fn is_name(s: &str) -> bool {
    !s.starts_with('?') && !s.starts_with(':') && s != "-"
}

/// A typed list `a b - t c - (either …) d`: names (variables if `vars`) with
/// their types; names without a type get `object`.
fn typed_list(items: &[SExpr], vars: bool) -> Result<Vec<TypedName>, PddlError> {
    let mut out: Vec<TypedName> = Vec::new();
    let mut pending = 0usize;
    let mut i = 0;
    while i < items.len() {
        let e = &items[i];
        // `- type`, or `-type` written as one word (pddlgym reads both).
        let glued = e
            .atom()
            .and_then(|s| s.strip_prefix('-'))
            .filter(|t| !t.is_empty());
        if e.atom() == Some("-") || glued.is_some() {
            let (ty, step) = match glued {
                // The same names as after a separate `-`.
                Some(t) if is_name(t) => (t, 1),
                Some(_) => return Err(syntax(e, "expected a type name after `-`")),
                None => {
                    let Some(t) = items.get(i + 1) else {
                        return Err(syntax(e, "expected a type after `-`"));
                    };
                    if t.head() == Some("either") {
                        return Err(unsupported(t, "either types", "give each object one type"));
                    }
                    (name_atom(t, "a type name after `-`")?, 2)
                }
            };
            if pending == 0 {
                return Err(syntax(e, "`-` without names before it"));
            }
            let n = out.len();
            for x in &mut out[n - pending..] {
                x.ty = ty.to_string();
            }
            pending = 0;
            i += step;
            continue;
        }
        let name = match e.atom() {
            Some(s) if vars && is_var(s) => s,
            Some(s) if !vars && !s.starts_with('?') && !s.starts_with(':') => s,
            _ if vars => return Err(syntax(e, "expected a variable `?name`")),
            _ => return Err(syntax(e, "expected a name")),
        };
        out.push(TypedName {
            name: name.to_string(),
            ty: OBJECT.to_string(),
            at: At(e.pos()),
        });
        pending += 1;
        i += 1;
    }
    Ok(out)
}

fn term(e: &SExpr) -> Result<Term, PddlError> {
    match e {
        SExpr::Atom { text, .. } if is_var(text) => Ok(Term::Var(text.clone())),
        SExpr::Atom { text, .. } if !text.starts_with(':') && text != "?" => {
            Ok(Term::Name(text.clone()))
        }
        SExpr::List { .. } => Err(unsupported(
            e,
            "numeric fluents",
            "function terms like `(f ?x)` are not supported",
        )),
        _ => Err(syntax(e, "expected a variable or an object name")),
    }
}

pub(crate) fn atom(e: &SExpr) -> Result<AtomF, PddlError> {
    let Some(items) = e.list() else {
        return Err(syntax(e, "expected an atom `(predicate args…)`"));
    };
    let Some(first) = items.first() else {
        return Err(syntax(e, "expected an atom `(predicate args…)`, got `()`"));
    };
    let pred = name_atom(first, "a predicate name")?;
    Ok(AtomF {
        pred: pred.to_string(),
        args: items[1..].iter().map(term).collect::<Result<_, _>>()?,
        at: At(e.pos()),
    })
}

fn exactly<'a, const N: usize>(e: &'a SExpr, what: &str) -> Result<&'a [SExpr; N], PddlError> {
    let items = e.list().expect("list");
    <&[SExpr; N]>::try_from(&items[1..])
        .map_err(|_| syntax(e, format!("`{}` takes {what}", e.shown())))
}

fn quantified(e: &SExpr) -> Result<(Vec<TypedName>, &SExpr), PddlError> {
    let [vars, body] = exactly::<2>(e, "a variable list and a body")?;
    let Some(vl) = vars.list() else {
        return Err(syntax(vars, "expected a variable list `(?x - type …)`"));
    };
    Ok((typed_list(vl, true)?, body))
}

/// Read a goal description.
pub fn formula(e: &SExpr) -> Result<Formula, PddlError> {
    let at = At(e.pos());
    let Some(items) = e.list() else {
        return Err(syntax(e, "expected a formula `( … )`"));
    };
    if items.is_empty() {
        return Ok(Formula::And(Vec::new(), at));
    }
    let all = |xs: &[SExpr]| xs.iter().map(formula).collect::<Result<Vec<_>, _>>();
    Ok(match e.head() {
        Some("and") => Formula::And(all(&items[1..])?, at),
        Some("or") => Formula::Or(all(&items[1..])?, at),
        Some("not") => {
            let [x] = exactly::<1>(e, "one formula")?;
            Formula::Not(Box::new(formula(x)?), at)
        }
        Some("imply") => {
            let [a, b] = exactly::<2>(e, "two formulas")?;
            Formula::Imply(Box::new(formula(a)?), Box::new(formula(b)?), at)
        }
        Some("exists") => {
            let (vars, body) = quantified(e)?;
            Formula::Exists(vars, Box::new(formula(body)?), at)
        }
        Some("forall") => {
            let (vars, body) = quantified(e)?;
            Formula::Forall(vars, Box::new(formula(body)?), at)
        }
        Some("=") => {
            let [a, b] = exactly::<2>(e, "two terms")?;
            Formula::Eq(term(a)?, term(b)?, at)
        }
        Some(op @ ("<" | "<=" | ">" | ">=")) => {
            return Err(unsupported(
                e,
                "numeric fluents",
                &format!("comparison `{op}`"),
            ));
        }
        Some(_) => Formula::Atom(atom(e)?),
        None => return Err(syntax(e, "expected a formula, not a nested list")),
    })
}

/// A probability: `0.1`, `1`, `.5`, `1/3`, in `[0, 1]`.
fn probability(e: &SExpr) -> Result<Probability, PddlError> {
    let bad = || {
        syntax(
            e,
            "expected a probability (`0.1`, `1`, `1/3`) before each outcome",
        )
    };
    let Some(text) = e.atom() else {
        return Err(bad());
    };
    let num = |s: &str| -> Option<f64> {
        let ok = !s.is_empty()
            && s.chars().all(|c| c.is_ascii_digit() || c == '.')
            && s.chars().filter(|&c| c == '.').count() <= 1
            && s != ".";
        ok.then(|| s.parse::<f64>().ok()).flatten()
    };
    let value = match text.split_once('/') {
        Some((a, b)) => match (num(a), num(b)) {
            (Some(a), Some(b)) if b > 0.0 => a / b,
            _ => return Err(bad()),
        },
        None => num(text).ok_or_else(bad)?,
    };
    if !(0.0..=1.0).contains(&value) {
        return Err(PddlError::invalid(
            e.pos(),
            text,
            format!("probability `{text}` is not between 0 and 1"),
        ));
    }
    Ok(Probability {
        value,
        text: text.to_string(),
    })
}

/// Read an effect.
pub fn effect(e: &SExpr) -> Result<Effect, PddlError> {
    let at = At(e.pos());
    let Some(items) = e.list() else {
        return Err(syntax(e, "expected an effect `( … )`"));
    };
    if items.is_empty() {
        return Ok(Effect::And(Vec::new(), at));
    }
    Ok(match e.head() {
        Some("and") => Effect::And(items[1..].iter().map(effect).collect::<Result<_, _>>()?, at),
        Some("not") => {
            let [x] = exactly::<1>(e, "one atom")?;
            if matches!(
                x.head(),
                Some("and" | "not" | "when" | "forall" | "probabilistic")
            ) {
                return Err(syntax(x, "`(not …)` in an effect takes an atom"));
            }
            Effect::Del(atom(x)?, at)
        }
        Some("probabilistic") => {
            let rest = &items[1..];
            if rest.len() % 2 != 0 {
                return Err(syntax(
                    e,
                    "`probabilistic` takes pairs `probability effect`",
                ));
            }
            let mut branches = Vec::new();
            let mut sum = 0.0;
            for pair in rest.chunks(2) {
                let p = probability(&pair[0])?;
                sum += p.value;
                branches.push((p, effect(&pair[1])?));
            }
            if sum > 1.0 + PROBABILITY_TOLERANCE {
                return Err(PddlError::invalid(
                    e.pos(),
                    "(probabilistic",
                    format!("the probabilities sum to {sum}, more than 1"),
                ));
            }
            Effect::Prob(branches, at)
        }
        Some("when") => {
            let [c, x] = exactly::<2>(e, "a condition and an effect")?;
            Effect::When(formula(c)?, Box::new(effect(x)?), at)
        }
        Some("forall") => {
            let (vars, body) = quantified(e)?;
            Effect::Forall(vars, Box::new(effect(body)?), at)
        }
        Some(op @ ("increase" | "decrease" | "assign" | "scale-up" | "scale-down")) => {
            return Err(unsupported(e, "numeric fluents", &format!("effect `{op}`")));
        }
        Some("oneof") => {
            return Err(unsupported(
                e,
                "oneof",
                "non-deterministic effects without probabilities",
            ));
        }
        Some(_) => Effect::Add(atom(e)?),
        None => return Err(syntax(e, "expected an effect, not a nested list")),
    })
}

/// pddlgym's action predicates: `(:actions a b …)`, as a section or in a
/// comment.
fn action_predicates(
    doc: &sexpr::Document,
    items: &[SExpr],
) -> Result<Option<Vec<(String, At)>>, PddlError> {
    let read = |e: &SExpr| -> Result<Vec<(String, At)>, PddlError> {
        let names = &e.list().expect("list")[1..];
        names
            .iter()
            .map(|n| {
                Ok((
                    name_atom(n, "an action predicate name")?.to_string(),
                    At(n.pos()),
                ))
            })
            .collect()
    };
    if let Some(sec) = items.iter().find(|x| x.head() == Some(":actions")) {
        return Ok(Some(read(sec)?));
    }
    for c in &doc.comments {
        if !c.text.starts_with("(:actions") {
            continue;
        }
        let Ok(mut inner) = sexpr::parse(&c.text) else {
            return Err(PddlError::syntax(
                c.pos,
                "(:actions",
                "unbalanced parentheses in the `(:actions …)` comment",
            ));
        };
        if let Some(e) = inner.exprs.first_mut() {
            e.relocate(c.pos);
            return Ok(Some(read(e)?));
        }
    }
    Ok(None)
}

fn action(e: &SExpr) -> Result<Action, PddlError> {
    let items = e.list().expect("list");
    let Some(name) = items.get(1) else {
        return Err(syntax(e, "expected an action name after `:action`"));
    };
    let name = name_atom(name, "an action name after `:action`")?.to_string();
    let mut a = Action {
        name,
        params: Vec::new(),
        precondition: None,
        effect: None,
        at: At(e.pos()),
    };
    let mut i = 2;
    while i < items.len() {
        let key = &items[i];
        let Some(value) = items.get(i + 1) else {
            return Err(syntax(key, "expected a value after this key"));
        };
        match key.atom() {
            Some(":parameters") => {
                let Some(vl) = value.list() else {
                    return Err(syntax(value, "expected a parameter list `(?x - type …)`"));
                };
                a.params = typed_list(vl, true)?;
            }
            Some(":precondition") => a.precondition = Some(formula(value)?),
            Some(":effect") => a.effect = Some(effect(value)?),
            Some(k @ (":observation" | ":duration" | ":condition")) => {
                return Err(unsupported(key, &format!("action key `{k}`"), ""));
            }
            _ => {
                return Err(syntax(
                    key,
                    "expected `:parameters`, `:precondition` or `:effect`",
                ));
            }
        }
        i += 2;
    }
    Ok(a)
}

fn derived(e: &SExpr) -> Result<Derived, PddlError> {
    let [head, body] = exactly::<2>(e, "a head `(p ?x …)` and a body")?;
    let h = atom(head)?;
    let mut args = Vec::new();
    for (t, x) in h.args.iter().zip(&head.list().expect("list")[1..]) {
        match t {
            Term::Var(v) => args.push(v.clone()),
            Term::Name(_) => return Err(syntax(x, "the head of `:derived` takes variables")),
        }
    }
    Ok(Derived {
        name: h.pred,
        args,
        body: formula(body)?,
        at: At(e.pos()),
    })
}

fn section_list(e: &SExpr) -> &[SExpr] {
    &e.list().expect("list")[1..]
}

/// Read a domain file.
pub fn parse_domain(text: &str) -> Result<Domain, PddlError> {
    let doc = sexpr::parse(text)?;
    let items = define(&doc, "domain")?;
    let Some(first) = items.first() else {
        return Err(syntax(&doc.exprs[0], "expected `(domain <name>)`"));
    };
    let mut d = Domain {
        name: named(first, "domain")?,
        requirements: Vec::new(),
        types: Vec::new(),
        constants: Vec::new(),
        predicates: Vec::new(),
        action_predicates: action_predicates(&doc, items)?,
        derived: Vec::new(),
        actions: Vec::new(),
        notes: doc
            .unclosed
            .map(|p| {
                format!(
                    "the `(define` at {}:{} is not closed (the file ends first); read as if it were",
                    p.line, p.column
                )
            })
            .into_iter()
            .collect(),
        at: At(doc.exprs[0].pos()),
    };
    for s in &items[1..] {
        let Some(head) = s.head() else {
            return Err(syntax(s, "expected a section `(:name …)`"));
        };
        match head {
            ":requirements" => {
                for r in section_list(s) {
                    match r.atom() {
                        Some(x) if x.starts_with(':') => d.requirements.push(x.to_string()),
                        _ => return Err(syntax(r, "expected a requirement flag `:name`")),
                    }
                }
            }
            ":types" => d.types.extend(typed_list(section_list(s), false)?),
            ":constants" => d.constants.extend(typed_list(section_list(s), false)?),
            ":predicates" => {
                for p in section_list(s) {
                    let Some(pi) = p.list() else {
                        return Err(syntax(p, "expected a predicate `(name ?x - type …)`"));
                    };
                    let Some(n) = pi.first() else {
                        return Err(syntax(p, "expected a predicate `(name ?x - type …)`"));
                    };
                    d.predicates.push(PredicateDecl {
                        name: name_atom(n, "a predicate name")?.to_string(),
                        params: typed_list(&pi[1..], true)?,
                        at: At(p.pos()),
                    });
                }
            }
            ":action" => d.actions.push(action(s)?),
            ":derived" => d.derived.push(derived(s)?),
            ":actions" => {}
            ":functions" => return Err(unsupported(s, "numeric fluents", "section `:functions`")),
            other => return Err(unsupported(s, &format!("section `{other}`"), "")),
        }
    }
    Ok(d)
}

/// Read a problem file.
pub fn parse_problem(text: &str) -> Result<Problem, PddlError> {
    let doc = sexpr::parse(text)?;
    let items = define(&doc, "problem")?;
    let Some(first) = items.first() else {
        return Err(syntax(&doc.exprs[0], "expected `(problem <name>)`"));
    };
    let mut p = Problem {
        name: named(first, "problem")?,
        domain: String::new(),
        objects: Vec::new(),
        init: Vec::new(),
        goal: None,
        at: At(doc.exprs[0].pos()),
    };
    let mut have_domain = false;
    for s in &items[1..] {
        let Some(head) = s.head() else {
            return Err(syntax(s, "expected a section `(:name …)`"));
        };
        match head {
            ":domain" => {
                p.domain = named(s, ":domain")?;
                have_domain = true;
            }
            ":requirements" => {}
            ":objects" => p.objects.extend(typed_list(section_list(s), false)?),
            ":init" => {
                for f in section_list(s) {
                    match f.head() {
                        Some("=") => {
                            return Err(unsupported(f, "numeric fluents", "`=` in `:init`"));
                        }
                        Some("not") => {
                            return Err(syntax(
                                f,
                                "`(not …)` in `:init`: the initial state lists the true atoms",
                            ));
                        }
                        _ => p.init.push(atom(f)?),
                    }
                }
            }
            ":goal" => {
                let [g] = exactly::<1>(s, "one formula")?;
                p.goal = Some(formula(g)?);
            }
            other => return Err(unsupported(s, &format!("section `{other}`"), "")),
        }
    }
    if !have_domain {
        return Err(syntax(
            &doc.exprs[0],
            "expected a `(:domain <name>)` section",
        ));
    }
    Ok(p)
}

/// Where the first top-level `(define` of a text is (for whole-file errors).
pub fn start(text: &str) -> Pos {
    sexpr::parse(text)
        .ok()
        .and_then(|d| d.exprs.first().map(SExpr::pos))
        .unwrap_or(Pos::new(1, 1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn probabilities_accept_decimals_integers_and_fractions() {
        let e = |s: &str| {
            effect(&sexpr::parse(s).unwrap().exprs[0]).map(|x| match x {
                Effect::Prob(b, _) => b.iter().map(|(p, _)| p.value).collect::<Vec<_>>(),
                _ => panic!(),
            })
        };
        assert_eq!(
            e("(probabilistic 0.1 (p) 1/3 (q))").unwrap(),
            vec![0.1, 1.0 / 3.0]
        );
        assert_eq!(e("(probabilistic 1 (p))").unwrap(), vec![1.0]);
        // 0.05 + 0.55 + 0.3 + 0.1 exceeds 1 in floating point but not by 1e-9.
        assert!(e("(probabilistic 0.05 (a) 0.55 (b) 0.3 (c) 0.1 (d))").is_ok());
        let err = e("(probabilistic 0.6 (a) 0.5 (b))").unwrap_err();
        assert!(err.to_string().contains("sum to"), "{err}");
        assert!(e("(probabilistic x (a))").is_err());
        assert!(e("(probabilistic 2 (a))").is_err());
    }

    #[test]
    fn a_type_glued_to_its_dash_is_checked_like_a_separate_one() {
        let typed = |s: &str| {
            let d = sexpr::parse(s).unwrap();
            typed_list(d.exprs[0].list().unwrap(), true)
                .map(|t| t.into_iter().map(|x| x.ty).collect::<Vec<_>>())
        };
        assert_eq!(typed("(?a -t ?b - u)").unwrap(), vec!["t", "u"]);
        // Found by the `pddl` fuzz target: `-:t` became the type `:t`.
        for bad in ["(?a -:t)", "(?a -?t)", "(?a - :t)", "(?a - ?t)"] {
            let e = typed(bad).unwrap_err();
            assert!(e.to_string().contains("type name after `-`"), "{bad}: {e}");
        }
    }

    #[test]
    fn typed_lists_give_untyped_names_the_root_type() {
        let d = sexpr::parse("(a b - t c ?d)").unwrap();
        let l = d.exprs[0].list().unwrap();
        let t = typed_list(&l[..5], false).unwrap();
        assert_eq!(
            t.iter()
                .map(|x| (x.name.as_str(), x.ty.as_str()))
                .collect::<Vec<_>>(),
            vec![("a", "t"), ("b", "t"), ("c", "object")]
        );
        assert!(typed_list(l, false).is_err());
    }

    #[test]
    fn unsupported_constructs_are_named() {
        let e = parse_domain("(define (domain d) (:functions (f)))").unwrap_err();
        assert!(
            e.to_string()
                .starts_with("1:20: unsupported: numeric fluents"),
            "{e}"
        );
        let e = parse_domain(
            "(define (domain d) (:predicates (p)) (:action a :parameters () :effect (oneof (p) (p))))",
        )
        .unwrap_err();
        assert!(e.is_unsupported() && e.to_string().contains("oneof"), "{e}");
        let e = parse_domain("(define (domain d) (:durative-action a))").unwrap_err();
        assert!(
            e.to_string()
                .contains("unsupported: section `:durative-action`"),
            "{e}"
        );
    }

    #[test]
    fn action_predicates_are_read_from_a_comment() {
        let d = parse_domain(
            "(define (domain d)\n  ; (:actions pick Put)\n  (:predicates (pick ?x) (put ?x)))",
        )
        .unwrap();
        let names: Vec<_> = d
            .action_predicates
            .unwrap()
            .into_iter()
            .map(|(n, at)| (n, at.0))
            .collect();
        assert_eq!(
            names,
            vec![
                ("pick".to_string(), Pos::new(2, 15)),
                ("put".to_string(), Pos::new(2, 20))
            ]
        );
    }
}
