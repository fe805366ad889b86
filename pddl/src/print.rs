//! The printer: a syntax tree back to PDDL text that reads back to the same
//! tree (`parse(print(d)) == d`, positions aside). pddlgym's action
//! predicates are written as its `; (:actions …)` comment.

use crate::ast::{Action, AtomF, Domain, Effect, Formula, Problem, Term, TypedName};
use std::fmt::Write;

fn typed(out: &mut String, xs: &[TypedName]) {
    for (i, x) in xs.iter().enumerate() {
        if i > 0 {
            out.push(' ');
        }
        let _ = write!(out, "{} - {}", x.name, x.ty);
    }
}

fn atom(out: &mut String, a: &AtomF) {
    out.push('(');
    out.push_str(&a.pred);
    for t in &a.args {
        out.push(' ');
        out.push_str(t.text());
    }
    out.push(')');
}

fn term(out: &mut String, t: &Term) {
    out.push_str(t.text());
}

/// A formula as PDDL.
pub fn formula(out: &mut String, f: &Formula) {
    let list = |out: &mut String, kw: &str, xs: &[Formula]| {
        out.push('(');
        out.push_str(kw);
        for x in xs {
            out.push(' ');
            formula(out, x);
        }
        out.push(')');
    };
    match f {
        Formula::Atom(a) => atom(out, a),
        Formula::Eq(a, b, _) => {
            out.push_str("(= ");
            term(out, a);
            out.push(' ');
            term(out, b);
            out.push(')');
        }
        Formula::Not(x, _) => {
            out.push_str("(not ");
            formula(out, x);
            out.push(')');
        }
        Formula::And(xs, _) => list(out, "and", xs),
        Formula::Or(xs, _) => list(out, "or", xs),
        Formula::Imply(a, b, _) => {
            out.push_str("(imply ");
            formula(out, a);
            out.push(' ');
            formula(out, b);
            out.push(')');
        }
        Formula::Exists(vs, x, _) | Formula::Forall(vs, x, _) => {
            let kw = if matches!(f, Formula::Exists(..)) {
                "exists"
            } else {
                "forall"
            };
            let _ = write!(out, "({kw} (");
            typed(out, vs);
            out.push_str(") ");
            formula(out, x);
            out.push(')');
        }
    }
}

/// An effect as PDDL.
pub fn effect(out: &mut String, e: &Effect) {
    match e {
        Effect::Add(a) => atom(out, a),
        Effect::Del(a, _) => {
            out.push_str("(not ");
            atom(out, a);
            out.push(')');
        }
        Effect::And(es, _) => {
            out.push_str("(and");
            for x in es {
                out.push(' ');
                effect(out, x);
            }
            out.push(')');
        }
        Effect::Prob(bs, _) => {
            out.push_str("(probabilistic");
            for (p, x) in bs {
                let _ = write!(out, " {} ", p.text);
                effect(out, x);
            }
            out.push(')');
        }
        Effect::When(c, x, _) => {
            out.push_str("(when ");
            formula(out, c);
            out.push(' ');
            effect(out, x);
            out.push(')');
        }
        Effect::Forall(vs, x, _) => {
            out.push_str("(forall (");
            typed(out, vs);
            out.push_str(") ");
            effect(out, x);
            out.push(')');
        }
    }
}

fn action(out: &mut String, a: &Action) {
    let _ = write!(out, "  (:action {}\n    :parameters (", a.name);
    typed(out, &a.params);
    out.push(')');
    if let Some(p) = &a.precondition {
        out.push_str("\n    :precondition ");
        formula(out, p);
    }
    if let Some(e) = &a.effect {
        out.push_str("\n    :effect ");
        effect(out, e);
    }
    out.push_str(")\n");
}

/// A domain as PDDL text.
pub fn domain(d: &Domain) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "(define (domain {})", d.name);
    if !d.requirements.is_empty() {
        let _ = writeln!(out, "  (:requirements {})", d.requirements.join(" "));
    }
    if !d.types.is_empty() {
        out.push_str("  (:types ");
        typed(&mut out, &d.types);
        out.push_str(")\n");
    }
    if !d.constants.is_empty() {
        out.push_str("  (:constants ");
        typed(&mut out, &d.constants);
        out.push_str(")\n");
    }
    out.push_str("  (:predicates");
    for p in &d.predicates {
        let _ = write!(out, "\n    ({}", p.name);
        if !p.params.is_empty() {
            out.push(' ');
            typed(&mut out, &p.params);
        }
        out.push(')');
    }
    out.push_str(")\n");
    if let Some(acts) = &d.action_predicates {
        let names: Vec<&str> = acts.iter().map(|(n, _)| n.as_str()).collect();
        let _ = writeln!(out, "  ; (:actions {})", names.join(" "));
    }
    for x in &d.derived {
        let _ = write!(out, "  (:derived ({}", x.name);
        for a in &x.args {
            let _ = write!(out, " {a}");
        }
        out.push_str(") ");
        formula(&mut out, &x.body);
        out.push_str(")\n");
    }
    for a in &d.actions {
        action(&mut out, a);
    }
    out.push_str(")\n");
    out
}

/// A problem as PDDL text.
pub fn problem(p: &Problem) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "(define (problem {})", p.name);
    let _ = writeln!(out, "  (:domain {})", p.domain);
    out.push_str("  (:objects ");
    typed(&mut out, &p.objects);
    out.push_str(")\n  (:init");
    for a in &p.init {
        out.push_str("\n    ");
        atom(&mut out, a);
    }
    out.push_str(")\n");
    if let Some(g) = &p.goal {
        out.push_str("  (:goal ");
        formula(&mut out, g);
        out.push_str(")\n");
    }
    out.push_str(")\n");
    out
}
