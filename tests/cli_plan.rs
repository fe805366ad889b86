//! `relkin plan`: the plan on the reference's planner demo, the JSON keys of
//! a planning call and of online simulation, and one-line errors (exit 2).

use serde_json::Value;
use std::path::PathBuf;
use std::process::{Command, Output};

fn fixture(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/libprada")
        .join(rel)
}

fn plan(args: &[&str]) -> Output {
    let f = |n: &str| fixture(&format!("planner/{n}")).display().to_string();
    let goal = if args.contains(&"--goal") {
        vec![]
    } else {
        vec!["--goal".to_string(), f("reward.dat")]
    };
    Command::new(env!("CARGO_BIN_EXE_relkin"))
        .args([
            "plan",
            "--symbols",
            &f("symbols.dat"),
            "--rules",
            &f("rules.dat"),
        ])
        .args(["--state", &f("state.dat")])
        .args(goal)
        .args(args)
        .output()
        .expect("run relkin")
}

/// Run relkin with `args`.
fn relkin<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_relkin"))
        .args(args)
        .output()
        .expect("run relkin")
}

/// The one JSON object a successful run printed.
fn one_json(out: Output) -> Value {
    let text = String::from_utf8(succeeded(out).stdout).unwrap();
    assert_eq!(text.trim().lines().count(), 1, "{text}");
    serde_json::from_str(text.trim()).unwrap()
}

/// `out`, which must be a successful run.
fn succeeded(out: Output) -> Output {
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn json(args: &[&str]) -> Value {
    one_json(plan(args))
}

fn num(v: &Value, k: &str) -> f64 {
    v[k].as_f64().unwrap_or_else(|| panic!("`{k}` in {v}"))
}

#[test]
fn every_planner_plans_the_demo() {
    for p in ["prada", "aprada", "uct", "replan", "expectimax"] {
        let v = json(&["--planner", p, "--json"]);
        let plan: Vec<&str> = v["plan"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s.as_str().unwrap())
            .collect();
        assert_eq!(
            plan,
            ["grab(69)", "puton(67)", "grab(66)", "puton(69)"],
            "{p}"
        );
        assert_eq!(v["first_action"], "grab(69)");
        assert!(num(&v, "value") > 0.0 && num(&v, "seconds") >= 0.0);
        assert!(
            (num(&v, "exact_goal_probability") - 0.3357).abs() < 1e-3,
            "{p}: {v}"
        );
        assert!(num(&v, "goal_probability") > 0.2);
        assert_eq!(v["exact_method"], "enumeration");
        assert!(v["stop_reason"].is_string());
    }
}

#[test]
fn text_output_names_the_plan_and_both_values() {
    let out = plan(&["--planner", "replan", "--horizon", "8"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.starts_with("replan (horizon 8): grab(69) puton(67) grab(66) puton(69)"),
        "{text}"
    );
    assert!(text.contains("goal probability 0.9688"), "{text}");
}

#[test]
fn simulate_reports_the_online_success_rate() {
    let v = json(&[
        "--planner",
        "replan",
        "--simulate",
        "200",
        "--max-steps",
        "8",
        "--seed",
        "3",
        "--json",
    ]);
    for k in [
        "success_rate",
        "mean_steps",
        "mean_reward",
        "runs",
        "seconds",
        "plan",
        "value",
        "goal_probability",
    ] {
        assert!(!v[k].is_null(), "`{k}` missing: {v}");
    }
    assert_eq!(v["runs"], 200);
    // The best 8-step policy reaches the goal with 0.969.
    let r = num(&v, "success_rate");
    assert!(
        (r - 0.969).abs() < 4.0 * (0.969f64 * 0.031 / 200.0).sqrt(),
        "{r}"
    );
    assert!(num(&v, "mean_steps") >= 4.0 && num(&v, "mean_steps") <= 8.0);
    // With other true rules: puton always fails, so the goal is never reached.
    let dir = std::env::temp_dir().join(format!("relkin-plan-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let rules = std::fs::read_to_string(fixture("planner/rules.dat")).unwrap();
    let broken = rules.replace("0.71 on(Y X) upright(Y) -inhand(Y) ", "0.71 <no-change>");
    let path = dir.join("true_rules.dat");
    std::fs::write(&path, broken).unwrap();
    let v = json(&[
        "--planner",
        "replan",
        "--simulate",
        "20",
        "--max-steps",
        "6",
        "--true-rules",
        path.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(num(&v, "success_rate"), 0.0);
    assert_eq!(num(&v, "mean_steps"), 6.0);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_input_is_one_line_and_exit_status_2() {
    for args in [
        vec!["--horizon", "0"],
        vec!["--discount", "1.5"],
        vec!["--kappa", "2"],
        vec!["--time-limit=-2"],
        vec!["--true-rules", "/nonexistent/rules.dat", "--simulate", "1"],
    ] {
        let out = plan(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        assert!(err.starts_with("relkin: "), "{err}");
    }
    // The replanner's options with another planner, and bad values.
    for args in [
        vec!["--search", "greedy"],
        vec!["--max-nodes", "100"],
        vec!["--planner", "replan", "--search", "bfs"],
        vec!["--planner", "replan", "--search", "astar:-1"],
        vec!["--planner", "replan", "--max-nodes", "0"],
    ] {
        let out = plan(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        assert!(
            err.contains("--search") || err.contains("--max-nodes"),
            "{err}"
        );
    }
    // A goal over an action symbol.
    let dir = std::env::temp_dir().join(format!("relkin-plan-goal-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let goal = dir.join("goal.dat");
    std::fs::write(&goal, "1\ngrab(69)\n").unwrap();
    let out = plan(&["--goal", goal.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("action"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// From 1, `jump` reaches the goal 3 with p 0.3 (else the pit 4); two
/// `walk`s through 2 reach it with 0.975² ≈ 0.95: greedy best-first jumps,
/// A* (the default) and the anytime search walk.
#[test]
fn the_replanners_search_is_chosen_on_the_command_line() {
    let dir = std::env::temp_dir().join(format!("relkin-plan-search-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p.display().to_string()
    };
    let symbols = file(
        "symbols.dat",
        "jump 1 action binary\nwalk 1 action binary\nat 1 primitive binary\n\
         start 1 primitive binary\nmid 1 primitive binary\ntarget 1 primitive binary\n\
         pit 1 primitive binary\n",
    );
    let rules = file(
        "rules.dat",
        "ACTION:\n  default()\nCONTEXT:\n  --\nOUTCOMES:\n  1 <no-change>\n  0 <noise>\n\n\
         ACTION:\n  jump(X)\nCONTEXT:\n  at(X) start(X) target(Y) pit(Z)\n\
         OUTCOMES:\n  0.3 -at(X) at(Y)\n  0.7 -at(X) at(Z)\n  0 <noise>\n\n\
         ACTION:\n  walk(X)\nCONTEXT:\n  at(X) start(X) mid(Y) pit(Z)\n\
         OUTCOMES:\n  0.975 -at(X) at(Y)\n  0.025 -at(X) at(Z)\n  0 <noise>\n\n\
         ACTION:\n  walk(X)\nCONTEXT:\n  at(X) mid(X) target(Y) pit(Z)\n\
         OUTCOMES:\n  0.975 -at(X) at(Y)\n  0.025 -at(X) at(Z)\n  0 <noise>\n",
    );
    let state = file("state.dat", "at(1) start(1) mid(2) target(3) pit(4)\n");
    let goal = file("goal.dat", "1\nat(3)\n");
    let planned = |search: &[&str]| -> Vec<String> {
        let mut args = vec!["plan", "--symbols", &symbols, "--rules", &rules];
        args.extend(["--state", &state, "--goal", &goal]);
        args.extend(["--planner", "replan", "--horizon", "4", "--json"]);
        args.extend_from_slice(search);
        let v = one_json(relkin(&args));
        v["plan"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s.as_str().unwrap().to_string())
            .collect()
    };
    let walk = ["walk(1)", "walk(2)"];
    assert_eq!(planned(&[]), walk);
    assert_eq!(planned(&["--search", "astar"]), walk);
    assert_eq!(planned(&["--search", "anytime"]), walk);
    assert_eq!(planned(&["--search", "greedy"]), ["jump(1)"]);
    std::fs::remove_dir_all(&dir).ok();
}

/// `--domain D.pddl --problem P.pddl`: the problem's start, goal and action
/// space, the domain's exact rules as the model (tire: the first move
/// flattens the tire with probability 0.8, so the goal two steps away is
/// reached with probability 0.2 within 2 steps and, changing the spare, 1
/// within 3); a rules file whose `symbols:` section lists the same symbols
/// in another order is moved into the domain's vocabulary by name and plans
/// the same; a rules file with a symbol the domain lacks is refused.
#[test]
fn plans_pddl_problems_with_exact_or_given_rules() {
    let pddl = |f: &str| {
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("tests/fixtures/pddl")
            .join(f)
            .display()
            .to_string()
    };
    let (d, p) = (pddl("tire.pddl"), pddl("tire-p1.pddl"));
    let run = |extra: &[&str]| -> Output {
        let mut args = vec!["plan", "--domain", &d, "--problem", &p];
        args.extend_from_slice(extra);
        relkin(&args)
    };
    let ok = |extra: &[&str]| one_json(run(extra));
    let exact = |h: &str, extra: &[&str]| {
        let mut args = vec!["--planner", "expectimax", "--horizon", h, "--json"];
        args.extend_from_slice(extra);
        ok(&args)
    };
    let two = exact("2", &[]);
    let three = exact("3", &[]);
    let gp = |v: &Value| v["exact_goal_probability"].as_f64().unwrap();
    assert!((gp(&two) - 0.2).abs() < 1e-12, "{two}");
    assert!((gp(&three) - 1.0).abs() < 1e-12, "{three}");
    assert_eq!(
        three["plan"],
        serde_json::json!(["movecar(l2)", "changetire(l2)", "movecar(l3)"])
    );

    // The exact rules written out, their symbols listed in reverse order.
    let dir = std::env::temp_dir().join(format!("relkin-cli-plan-pddl-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let rk = dir.join("tire.rk");
    succeeded(relkin(&["convert", &d, "-o", rk.to_str().unwrap()]));
    let text = std::fs::read_to_string(&rk).unwrap();
    let (head, rest) = text.split_once("symbols:\n").unwrap();
    let (decls, tail) = rest.split_once("\n\n").unwrap();
    let mut lines: Vec<&str> = decls.lines().collect();
    lines.reverse();
    let reordered = format!("{head}symbols:\n{}\n\n{tail}", lines.join("\n"));
    assert_ne!(reordered, text);
    let moved = dir.join("reordered.rk");
    std::fs::write(&moved, &reordered).unwrap();
    for (h, want) in [("2", &two), ("3", &three)] {
        let got = exact(h, &["--rules", moved.to_str().unwrap()]);
        for k in ["plan", "exact_goal_probability", "exact_value"] {
            assert_eq!(got[k], want[k], "{k} at horizon {h}");
        }
    }

    // Online in the exact simulator: the replanner always arrives.
    const ONLINE: [&str; 7] = [
        "--planner",
        "replan",
        "--horizon",
        "3",
        "--simulate",
        "20",
        "--json",
    ];
    let sim = ok(&ONLINE);
    assert_eq!(sim["runs"], 20);
    assert_eq!(sim["success_rate"], 1.0);

    // Without --domain: the problem converted to a state file, its goal
    // written by hand, and the reordered rules as the simulated world, moved
    // into the planner's vocabulary by name.
    let state = dir.join("state.rk");
    succeeded(relkin(&[
        "convert",
        &p,
        "--domain",
        &d,
        "-o",
        state.to_str().unwrap(),
    ]));
    let goal = dir.join("goal.rk");
    std::fs::write(&goal, "goal: vehicle-at(l3).\n").unwrap();
    let (rk_s, state_s, goal_s, moved_s) = (
        rk.to_str().unwrap(),
        state.to_str().unwrap(),
        goal.to_str().unwrap(),
        moved.to_str().unwrap(),
    );
    let mut args = vec![
        "plan", "--rules", rk_s, "--state", state_s, "--goal", goal_s,
    ];
    args.extend(["--true-rules", moved_s]);
    args.extend(ONLINE);
    let files = one_json(relkin(&args));
    assert_eq!(files["plan"], three["plan"]);
    assert_eq!(files["success_rate"], 1.0);

    // A symbol the domain does not have.
    let alien = dir.join("alien.rk");
    std::fs::write(&alien, text.replace("vehicle-at", "car-at")).unwrap();
    let out = run(&["--rules", alien.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains("symbol `car-at` is not in the target vocabulary"),
        "{err}"
    );
    // --problem needs --domain.
    assert_eq!(relkin(&["plan", "--problem", &p]).status.code(), Some(2));
    let _ = std::fs::remove_dir_all(&dir);
}
