//! Planning success of the benchmark on pddlgym-style IPC domains written
//! by the test (no pddlgym needed): the true model must solve small
//! problems its domain makes easy.

use relkin_lab::domains::{
    BenchConfig, Learner, LoadedDomain, PlanSettings, plan_model, plan_success, stream_seed,
    training_stream,
};
use relkin_pddl::layout::domain_files;
use relkin_plan::replan::Search;
use relkin_rules::learn;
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

/// pddlgym's tireworld domain (its actions are predicates, so exploration
/// over all ground actions tries invalid ones).
const TIREWORLD: &str = "(define (domain tireworld)
  (:requirements :typing :strips :probabilistic-effects)
  (:types location)
  (:predicates (vehicle-at ?loc - location) (spare-in ?loc - location)
    (road ?from - location ?to - location) (not-flattire)
    (movecar ?to - location) (changetire ?loc - location))
  ; (:actions movecar changetire)
  (:action move-car
    :parameters (?from - location ?to - location)
    :precondition (and (vehicle-at ?from) (road ?from ?to) (not-flattire) (movecar ?to))
    :effect (and (vehicle-at ?to) (not (vehicle-at ?from))
       (probabilistic 0.8 (and (not (not-flattire))))))
  (:action changetire
    :parameters (?loc - location)
    :precondition (and (spare-in ?loc) (vehicle-at ?loc) (changetire ?loc) (not (not-flattire)))
    :effect (and (not (spare-in ?loc)) (not-flattire))))
";

/// Five locations on a two-way road `l1 … l5` with a spare on `l2 … l4`
/// and a shortcut `l1 → l3`; the car starts at `start`, the goal is `goal`.
fn tire_problem(name: &str, start: usize, goal: usize) -> String {
    let mut init = format!("(vehicle-at l{start}) (not-flattire) (road l1 l3)");
    for l in 1..=5 {
        init += &format!(" (movecar l{l}) (changetire l{l})");
        if (2..=4).contains(&l) {
            init += &format!(" (spare-in l{l})");
        }
        if l < 5 {
            init += &format!(" (road l{l} l{}) (road l{} l{l})", l + 1, l + 1);
        }
    }
    format!(
        "(define (problem {name}) (:domain tireworld)
  (:objects l1 l2 l3 l4 l5 - location)
  (:init {init})
  (:goal (and (vehicle-at l{goal}))))"
    )
}

/// The default training stream must teach preconditions: rules learned
/// from 100 transitions of it (the bench's Pasula learner) reach the goal
/// of a tireworld test problem in the true simulator. Rules learned from
/// valid-action walks only (the default before `mixed`) know no
/// preconditions — every example of an action is one where it applied — so
/// the replanner plans moves along roads that do not exist, which change
/// nothing, and no run succeeds: this test fails with
/// `ActionSpace::Valid` as the default (0 of 15 runs; `mixed`: 5 of 15 at
/// the default cap 0.1, 15 of 15 at 0.5).
#[test]
fn rules_learned_from_the_default_stream_plan_on_tireworld() {
    let dir = std::env::temp_dir().join(format!("relkin-plan-{}-tire", std::process::id()));
    for sub in ["tireworld", "tireworld_test"] {
        std::fs::create_dir_all(dir.join(sub)).unwrap();
    }
    std::fs::write(dir.join("tireworld.pddl"), TIREWORLD).unwrap();
    for (k, (s, g)) in [(1, 3), (5, 2), (2, 5)].into_iter().enumerate() {
        let p = tire_problem(&format!("p{k}"), s, g);
        std::fs::write(dir.join(format!("tireworld/p{k}.pddl")), p).unwrap();
    }
    std::fs::write(dir.join("tireworld_test/t1.pddl"), tire_problem("t1", 1, 5)).unwrap();
    let mut d = LoadedDomain::load(&domain_files(&dir.join("tireworld.pddl")).unwrap()).unwrap();
    let cfg = BenchConfig::new(&dir);
    if let Some(a) = cfg.train_actions {
        d.settings.action_space = a;
    }
    d.settings.max_no_op_share = cfg.max_no_op_share;
    let settings = PlanSettings {
        runs: 5,
        max_nodes: 2_000,
        ..PlanSettings::default()
    };
    let truth = plan_success(&d, d.domain.rules().unwrap(), &settings, 3);
    assert_eq!(truth.successes, truth.runs, "the true model: {truth:?}");
    let mut solved = 0;
    for seed in 0..3 {
        let stream = training_stream(&d, 100, stream_seed(seed, &d.name, 1)).unwrap();
        let data = relkin_pddl::explore::to_experiences(&d.domain, &stream.transitions).unwrap();
        let lc = Learner::pasula().config.with_seed(seed);
        let rules = learn(&d.domain.vocab, &data, &lc).unwrap().rules;
        let out = plan_success(&d, &rules, &settings, stream_seed(seed, &d.name, 3));
        assert_eq!(out.errors, 0, "{:?}", out.first_error);
        solved += out.successes;
    }
    // Measured: 5 of 15 with the default cap 0.1, 15 of 15 with 0.5, 0 of
    // 15 with valid walks.
    assert!(solved > 0, "{solved} of 3 seeds × 5 runs reached the goal");
    std::fs::remove_dir_all(dir).unwrap();
}

/// pddlgym's gripper with typed parameters (pddlgym's own is untyped: its
/// types are the unary predicates `ball`, `room`, `gripper`).
const GRIPPER: &str = "(define (domain gripper-typed)
  (:requirements :typing)
  (:types room ball gripper)
  (:predicates (at-robby ?r - room) (at ?b - ball ?r - room) (free ?g - gripper)
    (carry ?o - ball ?g - gripper))
  (:action move
    :parameters (?from - room ?to - room)
    :precondition (at-robby ?from)
    :effect (and (at-robby ?to) (not (at-robby ?from))))
  (:action pick
    :parameters (?obj - ball ?room - room ?gripper - gripper)
    :precondition (and (at ?obj ?room) (at-robby ?room) (free ?gripper))
    :effect (and (carry ?obj ?gripper) (not (at ?obj ?room)) (not (free ?gripper))))
  (:action drop
    :parameters (?obj - ball ?room - room ?gripper - gripper)
    :precondition (and (carry ?obj ?gripper) (at-robby ?room))
    :effect (and (at ?obj ?room) (free ?gripper) (not (carry ?obj ?gripper)))))
";

/// `balls` balls in `rooma`, to be carried to `roomb`.
fn gripper_problem(name: &str, balls: usize) -> String {
    let mut objects = String::new();
    let mut init = String::from("(at-robby rooma) (free left) (free right)");
    let mut goal = String::new();
    for i in 0..balls {
        objects += &format!(" b{i}");
        init += &format!(" (at b{i} rooma)");
        goal += &format!(" (at b{i} roomb)");
    }
    format!(
        "(define (problem {name}) (:domain gripper-typed)
  (:objects rooma roomb - room{objects} - ball left right - gripper)
  (:init {init})
  (:goal (and{goal})))"
    )
}

/// Gripper's rules learned from valid-action walks (no contexts: every
/// example of an action is one where it applied), on a layout written by
/// the test.
fn gripper_rules(tag: &str, balls: usize) -> (PathBuf, LoadedDomain, relkin_rules::RuleSet) {
    let dir = layout(tag, "gripper", GRIPPER, &gripper_problem("g", balls));
    let mut d = LoadedDomain::load(&domain_files(&dir.join("gripper.pddl")).unwrap()).unwrap();
    d.settings.action_space = relkin_lab::domains::ActionSpace::Valid;
    let stream = training_stream(&d, 100, stream_seed(0, &d.name, 1)).unwrap();
    let data = relkin_pddl::explore::to_experiences(&d.domain, &stream.transitions).unwrap();
    let lc = Learner::pasula().config.with_seed(0);
    let rules = learn(&d.domain.vocab, &data, &lc).unwrap().rules;
    (dir, d, rules)
}

/// The planner grounds only the problem's action space: the actions it
/// may choose in the start state are exactly those of all object tuples
/// whose arguments have the operator's parameter types and are distinct
/// (a brute-force filter) and that a learned rule explains — while the
/// same rules without the action space explain ill-typed ones too
/// (`pick(rooma, b0, left)`), so the filter is not vacuous.
#[test]
fn the_planner_chooses_among_the_typed_action_space_only() {
    let (dir, d, rules) = gripper_rules("grip-typed", 3);
    let inst = &d.test[0];
    let goal = inst.goal.to_engine().unwrap();
    let model = plan_model(&d, &rules, &goal, 0).unwrap();
    let state = model.state(inst.init.facts()).unwrap();
    let chosen = model.applicable(state.view());
    let objects: Vec<_> = inst.objects.iter().map(|&(o, _)| o).collect();
    let mut brute = Vec::new();
    for sig in &d.domain.actions {
        let n = sig.types.len();
        let doms = vec![objects.as_slice(); n];
        for args in relkin_pddl::sim::product(&doms) {
            let typed = args
                .iter()
                .zip(&sig.types)
                .all(|(o, &t)| inst.of_type(t).contains(o));
            let distinct = (0..n).all(|i| (0..i).all(|j| args[i] != args[j]));
            let a = relkin_engine::GroundAtom::new(sig.symbol, args);
            if typed && distinct && model.explaining(state.view(), &a).is_some() {
                brute.push(a);
            }
        }
    }
    brute.sort();
    assert!(!chosen.is_empty());
    assert_eq!(chosen, brute);
    // The generated path of the same domain gives the same set.
    assert_eq!(model.applicable_generated(state.view()), chosen);
    // Without the action space the learned rules explain more, ill-typed
    // actions among them.
    let untyped = relkin_plan::Domain::new(
        &d.domain.vocab,
        &rules,
        Some(&goal),
        relkin_plan::Semantics::default(),
    )
    .unwrap();
    let all = untyped.applicable(state.view());
    assert!(
        all.len() > chosen.len(),
        "{} vs {}",
        all.len(),
        chosen.len()
    );
    assert!(chosen.iter().all(|a| all.contains(a)));
    std::fs::remove_dir_all(dir).unwrap();
}

/// When an action leaves the state unchanged (a learned rule without
/// context plans `pick` of a ball in the other room, which does nothing in
/// the true simulator), the benchmark takes the last plan's first action
/// again instead of searching again: the runs are the same as when every
/// step searches, with fewer planner calls.
#[test]
fn repeating_the_plan_of_an_unchanged_state_gives_the_same_runs() {
    let (dir, d, rules) = gripper_rules("grip-repeat", 4);
    let settings = PlanSettings {
        runs: 3,
        max_nodes: 300,
        ..PlanSettings::default()
    };
    let again = PlanSettings {
        search_again: true,
        ..settings.clone()
    };
    let mut repeated = 0;
    for seed in 0..3 {
        let fast = plan_success(&d, &rules, &settings, seed);
        let slow = plan_success(&d, &rules, &again, seed);
        assert_eq!(fast.errors, 0, "{:?}", fast.first_error);
        assert_eq!(slow.repeated, 0);
        assert_eq!(
            (fast.runs, fast.successes, fast.errors, fast.calls),
            (slow.runs, slow.successes, slow.errors, slow.calls),
            "seed {seed}"
        );
        assert!(fast.states <= slow.states);
        repeated += fast.repeated;
    }
    assert!(
        repeated > 0,
        "no step repeated a plan: the test tests nothing"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

/// A* (weight 1) with `h_FF` searches gripper's plateaus breadth-first:
/// with the true model and 1,000 expansions it plans no 7-ball problem
/// (the first call stops at the budget), while greedy best-first (FF's
/// search) and weighted A* find a plan within the 25 steps of the horizon
/// and reach the goal (docs/benchmarks.md §4.3).
#[test]
fn greedy_search_plans_a_gripper_problem_that_a_star_does_not_within_the_budget() {
    let dir = layout("grip-search", "gripper", GRIPPER, &gripper_problem("g", 7));
    let d = LoadedDomain::load(&domain_files(&dir.join("gripper.pddl")).unwrap()).unwrap();
    let truth = d.domain.rules().unwrap();
    let with = |search| {
        let settings = PlanSettings {
            runs: 1,
            max_nodes: 1_000,
            search,
            ..PlanSettings::default()
        };
        let out = plan_success(&d, truth, &settings, 7);
        assert_eq!(out.errors, 0, "{:?}", out.first_error);
        out
    };
    let astar = with(Search::AStar { weight: 1.0 });
    assert_eq!(
        (astar.runs, astar.successes, astar.calls),
        (1, 0, 1),
        "{astar:?}"
    );
    for search in [Search::Greedy, Search::AStar { weight: 5.0 }] {
        let out = with(search);
        assert_eq!(out.successes, 1, "{search:?}: {out:?}");
        assert!(out.calls <= d.settings.horizon, "{out:?}");
    }
    std::fs::remove_dir_all(dir).unwrap();
}
