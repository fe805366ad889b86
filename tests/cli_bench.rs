//! `relkin bench`: the schema of `--quick --json` output (never timings)
//! and the error on a bad target.

use serde_json::Value;
use std::process::Command;

fn bench(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_relkin"))
        .arg("bench")
        .args(args)
        .output()
        .expect("run relkin")
}

fn json_of(args: &[&str]) -> Value {
    let out = bench(args);
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).expect("utf-8");
    assert_eq!(text.trim().lines().count(), 1, "one JSON object: {text}");
    serde_json::from_str(text.trim()).expect("JSON")
}

fn number(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("`{key}` is not a number in {v}"))
}

#[test]
fn quick_json_has_every_section_with_its_fields() {
    let v = json_of(&["all", "--quick", "--json"]);
    assert_eq!(v["quick"], Value::Bool(true));
    assert!(v["debug_build"].is_boolean());

    let m = &v["machine"];
    assert!(m["cores"].as_u64().is_some_and(|c| c >= 1), "{m}");
    assert!(m["os"].is_string() && m["arch"].is_string());
    match &m["loadavg"] {
        Value::Null => {}
        Value::Array(l) => assert!(l.len() == 3 && l.iter().all(Value::is_number), "{m}"),
        other => panic!("loadavg: {other}"),
    }

    let c = &v["coverage"];
    for key in [
        "states",
        "rules",
        "tests",
        "unique",
        "repetitions",
        "ns_per_test",
        "ns_per_test_min",
        "build_seconds",
        "mean_facts_per_state",
    ] {
        assert!(number(c, key) >= 0.0, "{key}");
    }
    assert_eq!(number(c, "tests"), number(c, "states") * number(c, "rules"));

    let learn = v["learn"].as_array().expect("learn rows");
    let mut seen: Vec<(u64, String)> = Vec::new();
    for r in learn {
        let n = r["n"].as_u64().expect("n");
        let kind = r["score_kind"].as_str().expect("score_kind").to_string();
        assert!(kind == "ts" || kind == "pasula", "{kind}");
        for key in ["wall_seconds", "rules", "rounds"] {
            assert!(number(r, key) >= 0.0, "{key}");
        }
        for key in ["score", "ts_score", "pasula_score"] {
            assert!(number(r, key).is_finite(), "{key}");
        }
        assert!(r["cpu_seconds"].is_null() || r["cpu_seconds"].is_number());
        seen.push((n, kind));
    }
    assert!(!seen.is_empty());
    for (n, _) in &seen {
        assert!(
            seen.contains(&(*n, "ts".into())) && seen.contains(&(*n, "pasula".into())),
            "both scores at n={n}"
        );
    }

    let physics = v["physics"].as_array().expect("physics rows");
    assert!(!physics.is_empty());
    for r in physics {
        assert!(r["name"].is_string());
        assert!(number(r, "actions") >= 1.0);
        assert!(number(r, "ms_per_action") >= 0.0 && number(r, "ms_min") >= 0.0);
    }

    let plan = &v["plan"];
    for h in ["4", "8"] {
        assert!(number(&plan["fixture"]["optimum"], h) > 0.0, "{plan}");
    }
    let rows = plan["fixture"]["planners"]
        .as_array()
        .expect("planner rows");
    assert_eq!(rows.len(), 4);
    for r in rows
        .iter()
        .chain(plan["blocks"].as_array().expect("blocks rows"))
    {
        assert!(r["planner"].is_string());
        assert!(number(&r["first_call"], "seconds") >= 0.0);
        let online: Vec<&Value> = match &r["online"] {
            Value::Array(a) => a.iter().collect(),
            o => vec![o],
        };
        for o in online {
            for key in [
                "success_rate",
                "mean_steps",
                "mean_reward",
                "seconds_per_call",
                "runs",
            ] {
                assert!(number(o, key) >= 0.0, "{key} in {o}");
            }
        }
    }
}

#[test]
fn one_target_leaves_the_others_null() {
    let v = json_of(&["physics", "--quick", "--json"]);
    assert!(v["physics"].is_array());
    assert!(v["coverage"].is_null() && v["learn"].is_null() && v["plan"].is_null());
}

#[test]
fn a_bad_target_is_an_error_not_a_panic() {
    let out = bench(&["everything", "--quick"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("everything"), "stderr: {err}");
    assert!(!err.contains("panicked"), "stderr: {err}");
}
