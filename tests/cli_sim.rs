//! `relkin sim` and `relkin gen` end to end.

use std::process::Command;

fn relkin(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_relkin"))
        .args(args)
        .output()
        .expect("run relkin")
}

#[test]
fn sim_json_reports_the_revealed_joints_step_by_step() {
    // Seed 3 gives a 4-box chain whose revolute joint is 12–13 and whose
    // prismatic joint is 10–11 (yellow 10, red 11).
    let out = relkin(&[
        "sim",
        "--world",
        "chain",
        "--symbolic",
        "--seed",
        "3",
        "--json",
        "--actions",
        "pushRight(11);pushForward(13);pushRight(11);pushUp(10)",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let steps: Vec<serde_json::Value> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(steps.len(), 4);
    let rewards: Vec<f64> = steps
        .iter()
        .map(|s| s["reward"].as_f64().unwrap())
        .collect();
    assert_eq!(
        rewards,
        vec![-0.1, 1.0, 1.0, -0.1],
        "locked, revolute, unlocked prismatic, nothing"
    );
    assert_eq!(steps[1]["new_joints"][0], "revolute(12 13)");
    assert_eq!(steps[2]["new_joints"][0], "prismatic(10 11)");
    assert!(
        steps[3]["state"]
            .as_str()
            .unwrap()
            .contains("isPrismatic(11)")
    );
}

#[test]
fn bad_actions_exit_with_status_2() {
    let out = relkin(&[
        "sim",
        "--world",
        "chain",
        "--symbolic",
        "--actions",
        "pushSideways(11)",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(String::from_utf8_lossy(&out.stderr).lines().count(), 1);
}

#[test]
fn gen_writes_data_the_checker_and_learner_accept() {
    let dir = std::env::temp_dir().join(format!("relkin-gen-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (data, syms) = (dir.join("d.dat"), dir.join("s.dat"));
    let out = relkin(&[
        "gen",
        "--world",
        "chain",
        "--episodes",
        "3",
        "--seed",
        "1",
        "-o",
        data.to_str().unwrap(),
        "--symbols-out",
        syms.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = relkin(&[
        "check",
        "--symbols",
        syms.to_str().unwrap(),
        data.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("experiences"));
    let rules = dir.join("r.rk");
    let out = relkin(&[
        "learn",
        "--symbols",
        syms.to_str().unwrap(),
        "--data",
        data.to_str().unwrap(),
        "--json",
        "-o",
        rules.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(j["rules"].as_u64().unwrap() > 0 && j["score"].is_number());
    let _ = std::fs::remove_dir_all(&dir);
}
