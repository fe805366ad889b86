//! `relkin bench-domains`: the files it writes and their schema, on a tiny
//! domain folder in pddlgym's layout written by the test; bad input exits
//! 2; and one run on the real pddlgym installation when `RELKIN_PYTHON` is
//! set (a python with pddlgym: a missing package fails the test).

#[path = "support/cli.rs"]
mod cli;

use cli::{bad_input, fixture, ok, relkin, s};
use std::path::{Path, PathBuf};

fn tmpdir(name: &str) -> PathBuf {
    cli::tmpdir("bd", name)
}

/// The tire-world fixture as a pddlgym-layout folder: `tire.pddl`,
/// `tire/p1.pddl`, `tire_test/p1.pddl`.
fn tire_folder(name: &str) -> PathBuf {
    let d = tmpdir(name);
    std::fs::create_dir_all(d.join("tire")).unwrap();
    std::fs::create_dir_all(d.join("tire_test")).unwrap();
    std::fs::copy(fixture("tire.pddl"), d.join("tire.pddl")).unwrap();
    std::fs::copy(fixture("tire-p1.pddl"), d.join("tire/p1.pddl")).unwrap();
    std::fs::copy(fixture("tire-p1.pddl"), d.join("tire_test/p1.pddl")).unwrap();
    d
}

/// The files of a run in `out` and the schema of `summary.json`.
fn check_outputs(out: &Path, domain: &str, sizes: &[&str], seeds: u64) -> serde_json::Value {
    let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    for col in [
        "domain",
        "learner",
        "train",
        "seed",
        "no_ops",
        "vd_exact",
        "vd_sampled",
        "success_rate",
        "true_model_success_rate",
        "learn_seconds",
        "rules",
    ] {
        assert!(header.contains(&col), "{col} in {header:?}");
    }
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 2 * sizes.len() * seeds as usize);
    assert!(
        rows.iter()
            .all(|r| r.len() == header.len() && r[0] == domain)
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for learner in ["pasula", "ts"] {
        for n in sizes {
            let g = &summary[domain][learner][*n];
            for key in [
                "vd_exact_mean",
                "vd_exact_sd",
                "vd_sampled_mean",
                "success_rate_mean",
                "true_model_success_rate_mean",
                "learn_seconds_mean",
                "rules_mean",
            ] {
                assert!(g[key].is_number(), "{domain}/{learner}/{n}/{key}: {g}");
            }
            assert_eq!(g["seeds"], seeds, "{g}");
            let vd = g["vd_exact_mean"].as_f64().unwrap();
            assert!((0.0..=1.0).contains(&vd), "{vd}");
        }
    }
    let protocol: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("protocol.json")).unwrap()).unwrap();
    let p = &protocol["domains"][domain];
    assert!(p["test_pairs"].as_u64().unwrap() > 0, "{p}");
    assert_eq!(p["true_model"]["vd_exact_mean"], 0.0, "{p}");
    assert!(p["train_no_op_share"][sizes[0]].is_number(), "{p}");
    let png = std::fs::read(out.join(format!("{domain}.png"))).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let report = std::fs::read_to_string(out.join("REPORT.md")).unwrap();
    assert!(report.contains("| exact VD |"), "{report}");
    summary
}

#[test]
fn bench_domains_writes_csv_summary_protocol_plot_and_report() {
    let dir = tire_folder("run");
    // `relkin bench-domains` on the tire folder into `out`.
    let bench = |out: &Path, args: &[&str]| {
        let mut all = vec![
            "bench-domains",
            "--domain-dir",
            s(&dir),
            "--domains",
            "tire",
        ];
        all.extend(args);
        all.extend(["--out", s(out)]);
        ok(&relkin(&all))
    };
    let out = dir.join("out");
    let common = [
        "--seeds",
        "2",
        "--test-per-action",
        "20",
        "--plan-runs",
        "2",
    ];
    let stdout = bench(&out, &[&["--train", "20,5"][..], &common].concat());
    assert!(stdout.contains("# relkin: the PDDL benchmark"), "{stdout}");
    let summary = check_outputs(&out, "tire", &["5", "20"], 2);
    // The true model reaches l3 on every run.
    assert_eq!(
        summary["tire"]["pasula"]["20"]["true_model_success_rate_mean"],
        1.0
    );
    // The same run again writes the same results (times aside).
    let out2 = dir.join("out2");
    let reordered = ["--train", "5,20", "--threads", "1"];
    bench(&out2, &[&reordered[..], &common].concat());
    let strip = |p: &Path| -> Vec<String> {
        std::fs::read_to_string(p.join("results.csv"))
            .unwrap()
            .lines()
            .map(|l| {
                let c: Vec<&str> = l.split(',').collect();
                // Without learn_seconds and learn_cpu_seconds.
                [&c[..11], &c[13..]].concat().join(",")
            })
            .collect()
    };
    assert_eq!(strip(&out), strip(&out2));
    // protocol.json says how the learners were set: the defaults, then
    // what the flags give.
    let protocol = |out: &Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(out.join("protocol.json")).unwrap()).unwrap()
    };
    let given = protocol(&out)["learner_settings"].clone();
    assert_eq!(given[0]["name"], "pasula", "{given}");
    assert_eq!(given[1]["name"], "ts", "{given}");
    for l in given.as_array().unwrap() {
        assert_eq!(
            (l["alpha"].as_f64(), l["restarts"].as_u64()),
            (Some(0.5), Some(8)),
            "{l}"
        );
    }
    let out3 = dir.join("out3");
    bench(
        &out3,
        &[
            "--train",
            "5",
            "--seeds",
            "1",
            "--no-planning",
            "--restarts",
            "1",
            "--alpha",
            "0.1",
            "--p-min",
            "1e-8",
            "--plan-search",
            "greedy",
            "--save-rules",
        ],
    );
    // --save-rules keeps each learned rule set, in a file `relkin check`
    // reads back, with as many rules as results.csv counts; without it
    // there are none.
    let csv = std::fs::read_to_string(out3.join("results.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|c| *c == name).unwrap();
    let counted: std::collections::BTreeMap<String, usize> = csv
        .lines()
        .skip(1)
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            (
                c[col("learner")].to_string(),
                c[col("rules")].parse().unwrap(),
            )
        })
        .collect();
    assert!(!out.join("rules").exists());
    let saved: Vec<String> = std::fs::read_dir(out3.join("rules/tire"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect::<std::collections::BTreeSet<_>>()
        .into_iter()
        .collect();
    assert_eq!(saved, ["pasula-5-seed0.rk", "ts-5-seed0.rk"]);
    for f in &saved {
        let p = out3.join("rules/tire").join(f);
        let text = std::fs::read_to_string(&p).unwrap();
        let learner = f.split('-').next().unwrap();
        let rules = text.lines().filter(|l| l.starts_with("  rule ")).count();
        assert_eq!(rules, counted[learner], "{text}");
        ok(&relkin(&["check", s(&p)]));
    }
    // And how the planner was set: the default search, then the flag's.
    let planner = protocol(&out)["planner_settings"].clone();
    assert_eq!(planner["search"], "astar:1", "{planner}");
    assert_eq!(planner["max_states"], 50_000, "{planner}");
    let planner = protocol(&out3)["planner_settings"].clone();
    assert_eq!(planner["search"], "greedy", "{planner}");
    for l in protocol(&out3)["learner_settings"].as_array().unwrap() {
        assert_eq!(l["restarts"], 1, "{l}");
        assert_eq!(l["alpha"], 0.1, "{l}");
        assert_eq!(
            (l["p_min"].as_f64(), l["p_min_nid"].as_f64()),
            (Some(1e-8), Some(1e-8)),
            "{l}"
        );
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn bench_domains_bad_input_exits_2_with_one_line() {
    let dir = tire_folder("bad");
    for args in [
        vec!["--domains", "nosuch"],
        vec!["--domains", "tire", "--learners", "ndr"],
        vec!["--domains", "tire", "--train", "0"],
        vec!["--domains", "tire", "--train-actions", "some"],
        vec!["--domains", "tire", "--test-actions", "none"],
        vec!["--domains", "tire", "--plan-search", "bfs"],
        vec!["--domains", "tire", "--plan-search", "astar:-1"],
        vec!["--domains", "tire", "--plan-search", "astar:x"],
        vec!["--domains", "tire", "--plan-search", "anytime:1"],
    ] {
        let mut all = vec!["bench-domains", "--domain-dir", s(&dir)];
        all.extend(args.iter().copied());
        let o = dir.join("o");
        all.extend(["--out", s(&o)]);
        bad_input(&relkin(&all));
    }
    let out = relkin(&["bench-domains", "--domain-dir", s(&dir.join("none"))]);
    assert_eq!(out.status.code(), Some(2));
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn bench_domains_runs_on_pddlgyms_domains() {
    let Ok(python) = std::env::var("RELKIN_PYTHON") else {
        eprintln!("skipped: RELKIN_PYTHON is not set (a python with pddlgym)");
        return;
    };
    let out = tmpdir("pddlgym");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_relkin"))
        .args([
            "bench-domains",
            "--domains",
            "explodingblocks,blocks",
            "--train",
            "25",
            "--seeds",
            "1",
            "--plan-runs",
            "1",
            "--out",
            s(&out),
        ])
        .env("RELKIN_PYTHON", &python)
        .output()
        .expect("run relkin");
    ok(&run);
    check_outputs_multi(&out);
    std::fs::remove_dir_all(out).unwrap();
}

/// Both pddlgym domains are in the outputs; the deterministic one's true
/// model reaches every goal.
fn check_outputs_multi(out: &Path) {
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for d in ["explodingblocks", "blocks"] {
        for l in ["pasula", "ts"] {
            let g = &summary[d][l]["25"];
            assert!(g["vd_exact_mean"].is_number(), "{d}/{l}: {g}");
            assert_eq!(g["seeds"], 1);
        }
        assert!(out.join(format!("{d}.png")).is_file());
    }
    let protocol: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("protocol.json")).unwrap()).unwrap();
    for d in ["explodingblocks", "blocks"] {
        let p = &protocol["domains"][d];
        assert_eq!(p["true_model"]["vd_exact_mean"], 0.0, "{d}: {p}");
        assert!(p["test_pairs"].as_u64().unwrap() >= 100, "{d}: {p}");
    }
}
