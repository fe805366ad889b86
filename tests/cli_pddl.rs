//! PDDL on the command line: `check`, `convert`, `gen`, and the true rules
//! used by `score`, `cover` and `predict`.

#[path = "support/cli.rs"]
mod cli;

use cli::{bad_input, fixture, ok, relkin, s};
use std::path::{Path, PathBuf};

fn tmpdir(name: &str) -> PathBuf {
    cli::tmpdir("pddl", name)
}

#[test]
fn check_validates_domains_and_problems() {
    let d = fixture("boom.pddl");
    let out = ok(&relkin(&["check", s(&d), s(&fixture("tire.pddl"))]));
    assert!(
        out.contains("domain boom: 2 types, 11 predicates, 4 actions (4 operators), 6 exact rules"),
        "{out}"
    );
    assert!(out.contains("domain tire:"), "{out}");
    let out = ok(&relkin(&[
        "check",
        "--domain",
        s(&d),
        s(&fixture("boom-p1.pddl")),
    ]));
    assert!(out.contains("problem boom-p1: 4 objects"), "{out}");
    assert!(out.contains("goal of 2 literals"), "{out}");
    // A problem needs its domain; a problem of another domain is refused.
    let err = bad_input(&relkin(&["check", s(&fixture("boom-p1.pddl"))]));
    assert!(err.contains("--domain"), "{err}");
    let err = bad_input(&relkin(&[
        "check",
        "--domain",
        s(&d),
        s(&fixture("tire-p1.pddl")),
    ]));
    assert!(
        err.contains("tire-p1.pddl:1:1: the problem is for domain `tire`"),
        "{err}"
    );
}

#[test]
fn bad_and_unsupported_input_exits_2_with_a_location() {
    let err = bad_input(&relkin(&["check", s(&fixture("bad.pddl"))]));
    assert!(
        err.contains("bad.pddl:4:19: `p` takes 1 argument, got 2"),
        "{err}"
    );
    let err = bad_input(&relkin(&["check", s(&fixture("unsupported.pddl"))]));
    assert!(
        err.contains("unsupported.pddl:4:3: unsupported: section `:durative-action`"),
        "{err}"
    );
    let dir = tmpdir("bad");
    let f = dir.join("open.pddl");
    std::fs::write(&f, "(define (domain x)\n  (:predicates (p)\n").unwrap();
    let err = bad_input(&relkin(&["check", s(&f)]));
    assert!(err.contains("open.pddl:2:3: unclosed `(`"), "{err}");
}

#[test]
fn convert_writes_the_true_rules_and_gen_writes_transitions_they_explain() {
    let dir = tmpdir("gen");
    let (d, p) = (fixture("boom.pddl"), fixture("boom-p1.pddl"));
    let rules = dir.join("rules.rk");
    ok(&relkin(&["convert", s(&d), "-o", s(&rules)]));
    let text = std::fs::read_to_string(&rules).unwrap();
    assert!(text.contains("rule stack(X, Y):"), "{text}");
    assert!(text.contains("outcome 0.1:"), "{text}");
    let gen_to = |out: &Path| {
        relkin(&[
            "gen",
            "--domain",
            s(&d),
            "--problem",
            s(&p),
            "--n",
            "60",
            "--policy",
            "applicable",
            "--goal-reward",
            "--seed",
            "5",
            "-o",
            s(out),
        ])
    };
    let data = dir.join("data.rk");
    let out = ok(&gen_to(&data));
    assert!(out.starts_with("60 transitions"), "{out}");
    // The same seed gives the same file.
    let again = dir.join("again.rk");
    ok(&gen_to(&again));
    assert_eq!(
        std::fs::read(&data).unwrap(),
        std::fs::read(&again).unwrap()
    );
    // Every experience is explained by a rule (the policy only takes
    // applicable actions), none by the default rule.
    let out = ok(&relkin(&[
        "cover",
        "--symbols",
        s(&data),
        "--rules",
        s(&rules),
        "--data",
        s(&data),
    ]));
    assert_eq!(
        out.lines()
            .filter(|l| l.contains("explained by rule"))
            .count(),
        60,
        "{out}"
    );
    let out = ok(&relkin(&[
        "score",
        "--symbols",
        s(&data),
        "--rules",
        s(&rules),
        "--data",
        s(&data),
        "--score",
        "pasula",
        "--json",
    ]));
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    let ll = v["log_likelihood"].as_f64().unwrap();
    // Only the 0.9/0.1 branches of put-down and stack cost likelihood.
    assert!(ll < 0.0 && ll > -60.0 * 0.1f64.ln().abs(), "{ll}");
    // The initial state as a state file, and a prediction on it.
    let state = dir.join("state.rk");
    ok(&relkin(&[
        "convert",
        s(&p),
        "--domain",
        s(&d),
        "-o",
        s(&state),
    ]));
    let out = ok(&relkin(&[
        "predict",
        "--symbols",
        s(&state),
        "--rules",
        s(&rules),
        "--state",
        s(&state),
        "--action",
        "pickup(b)",
    ]));
    assert!(out.contains("explained by rule"), "{out}");
    assert!(out.contains("holding(b)"), "{out}");
}

#[test]
fn libprada_output_numbers_the_objects() {
    let dir = tmpdir("libprada");
    let (d, p) = (fixture("tire.pddl"), fixture("tire-p1.pddl"));
    let (rules, sym) = (dir.join("rules.dat"), dir.join("symbols.dat"));
    ok(&relkin(&[
        "convert",
        s(&d),
        "-o",
        s(&rules),
        "--symbols-out",
        s(&sym),
    ]));
    let data = dir.join("data.dat");
    ok(&relkin(&[
        "gen",
        "--domain",
        s(&d),
        "--problem",
        s(&p),
        "--n",
        "30",
        "--policy",
        "random",
        "-o",
        s(&data),
    ]));
    let map = std::fs::read_to_string(dir.join("data.dat.objects")).unwrap();
    assert_eq!(map, "10 l1\n11 l2\n12 l3\n");
    let out = ok(&relkin(&[
        "score",
        "--symbols",
        s(&sym),
        "--rules",
        s(&rules),
        "--data",
        s(&data),
        "--score",
        "pasula",
    ]));
    assert!(out.contains("30 experiences"), "{out}");
    // Rules with `X != Y` cannot be written in libPRADA syntax.
    let err = bad_input(&relkin(&[
        "convert",
        s(&fixture("boom.pddl")),
        "-o",
        s(&dir.join("b.dat")),
    ]));
    assert!(err.contains("libPRADA has no `X != Y`"), "{err}");
}
