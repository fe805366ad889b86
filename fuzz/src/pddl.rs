//! The PDDL/PPDDL reader of `relkin-pddl`: a domain and (after the first
//! NUL byte of the input) a problem, each parsed into a syntax tree, printed
//! and re-parsed (the printer's contract: `parse(print(d)) == d`, the
//! reader's notes aside), then resolved ([`Domain::from_text`],
//! [`Instance::from_text`]) with the exact NID rules of the domain's
//! actions and the problem's goal as a relkin goal.

use relkin_pddl::{Domain, Instance, PddlError, parse, print};

/// Check a PDDL reader's error on `text` (see [`crate::check_error`]).
fn check(text: &str, e: &PddlError) {
    crate::check_error(text, &e.error);
}

/// Run the PDDL checks on one input: UTF-8 text, `domain` or
/// `domain NUL problem`.
pub fn run(data: &[u8]) {
    let Some(text) = crate::text(data) else {
        return;
    };
    let (dom, prob) = text.split_once('\0').unwrap_or((text, ""));
    match parse::parse_domain(dom) {
        Ok(d) => {
            let printed = print::domain(&d);
            let mut back = parse::parse_domain(&printed)
                .unwrap_or_else(|e| panic!("a printed domain does not read back: {e}\n{printed}"));
            back.notes.clone_from(&d.notes);
            assert!(
                back == d,
                "print → parse changed the domain:\n{printed}\n{d:?}\n{back:?}"
            );
        }
        Err(e) => check(dom, &e),
    }
    if !prob.is_empty() {
        match parse::parse_problem(prob) {
            Ok(p) => {
                let printed = print::problem(&p);
                let back = parse::parse_problem(&printed).unwrap_or_else(|e| {
                    panic!("a printed problem does not read back: {e}\n{printed}")
                });
                assert!(
                    back == p,
                    "print → parse changed the problem:\n{printed}\n{p:?}\n{back:?}"
                );
            }
            Err(e) => check(prob, &e),
        }
    }
    let mut domain = match Domain::from_text(dom) {
        Ok(d) => d,
        Err(e) => return check(dom, &e),
    };
    // The exact rules, or why there are none (an unsupported construct).
    if let Err(e) = domain.rules() {
        crate::check_error_shape(&e.error);
    }
    if prob.is_empty() {
        return;
    }
    match Instance::from_text(&mut domain, prob) {
        Ok(inst) => {
            let _ = inst.goal.to_engine();
            let _ = inst.init.facts();
        }
        Err(e) => check(prob, &e),
    }
}
