//! Planning success of the benchmark on pddlgym-style IPC domains written
//! by the test (no pddlgym needed): the true model must solve small
//! problems its domain makes easy.

use relkin_lab::domains::{LoadedDomain, PlanSettings, plan_success};
use relkin_pddl::layout::domain_files;
use std::path::PathBuf;

/// pddlgym's ferry (IPC): the action predicates `board`, `sail`, `debark`
/// are facts of every problem's initial state.
const FERRY: &str = "(define (domain ferry)
  (:requirements :typing)
  (:types obj ferry)
  (:predicates (board ?v0 - obj) (not-eq ?v0 - obj ?v1 - obj) (car ?v0 - obj)
    (full-ferry ?v0 - ferry) (at-ferry ?v0 - obj) (empty-ferry ?v0 - ferry)
    (location ?v0 - obj) (on ?v0 - obj) (sail ?v0 - obj) (debark ?v0 - obj)
    (at ?v0 - obj ?v1 - obj))
  ; (:actions board sail debark)
  (:action board
    :parameters (?car - obj ?loc - obj ?ferry - ferry)
    :precondition (and (at ?car ?loc) (at-ferry ?loc) (board ?car) (car ?car)
                       (empty-ferry ?ferry) (location ?loc))
    :effect (and (on ?car) (not (at ?car ?loc)) (not (empty-ferry ?ferry)) (full-ferry ?ferry)))
  (:action sail
    :parameters (?from - obj ?to - obj)
    :precondition (and (at-ferry ?from) (location ?from) (location ?to) (not-eq ?from ?to) (sail ?to))
    :effect (and (at-ferry ?to) (not (at-ferry ?from))))
  (:action debark
    :parameters (?car - obj ?loc - obj ?ferry - ferry)
    :precondition (and (at-ferry ?loc) (car ?car) (debark ?car) (full-ferry ?ferry)
                       (location ?loc) (on ?car))
    :effect (and (at ?car ?loc) (empty-ferry ?ferry) (not (full-ferry ?ferry)) (not (on ?car)))))
";

/// `cars` cars on `cars + 1` locations, car `i` from `l<i>` to `l<i+1>`,
/// the ferry at the last location: a plan of about 4 steps per car.
fn ferry_problem(cars: usize) -> String {
    let locs = cars + 1;
    let mut objects = String::new();
    let mut init = String::from("(empty-ferry ferry)");
    let mut goal = String::new();
    for i in 0..cars {
        objects += &format!(" c{i}");
        init += &format!(" (car c{i}) (at c{i} l{i})");
        goal += &format!(" (at c{i} l{})", i + 1);
    }
    for l in 0..locs {
        objects += &format!(" l{l}");
        init += &format!(" (location l{l})");
        for m in 0..locs {
            if m != l {
                init += &format!(" (not-eq l{l} l{m})");
            }
        }
    }
    for o in objects.split_whitespace() {
        init += &format!(" (board {o}) (debark {o}) (sail {o})");
    }
    format!(
        "(define (problem f{cars}) (:domain ferry)
  (:objects{objects} - obj ferry - ferry)
  (:init {init} (at-ferry l{cars}))
  (:goal (and{goal})))"
    )
}

fn layout(tag: &str, name: &str, domain: &str, problem: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("relkin-plan-{}-{tag}", std::process::id()));
    for sub in [name.to_string(), format!("{name}_test")] {
        std::fs::create_dir_all(dir.join(&sub)).unwrap();
        std::fs::write(dir.join(sub).join("p1.pddl"), problem).unwrap();
    }
    std::fs::write(dir.join(format!("{name}.pddl")), domain).unwrap();
    dir
}

/// With `−ln p` step costs alone, every step of a deterministic domain
/// cost 0, so `g` and `h_FF` were 0 everywhere and A* searched blind: the
/// true ferry model solved none of pddlgym's ferry test problems within
/// 1,000 expansions (while learned rules, whose probabilities are below 1,
/// did). Four cars need about 16 steps.
#[test]
fn the_true_ferry_model_solves_a_four_car_problem_within_a_small_budget() {
    let dir = layout("ferry", "ferry", FERRY, &ferry_problem(4));
    let d = LoadedDomain::load(&domain_files(&dir.join("ferry.pddl")).unwrap()).unwrap();
    let truth = d.domain.rules().unwrap();
    let settings = PlanSettings {
        runs: 2,
        max_nodes: 1_000,
        ..PlanSettings::default()
    };
    let out = plan_success(&d, truth, &settings, 7);
    assert_eq!(out.errors, 0, "{:?}", out.first_error);
    assert_eq!(out.runs, 2);
    assert_eq!(out.successes, 2, "{out:?}");
    std::fs::remove_dir_all(dir).unwrap();
}
