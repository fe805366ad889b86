//! The PDDL benchmark (`relkin_lab::domains`) on a tiny tire world written
//! in pddlgym's layout by the test (no pddlgym needed): the metrics against
//! hand-computed values, the true model's distance and planning success,
//! GLIB's protocol (episode bounds, reset on goal, no-op counts) and
//! determinism across thread counts.

use relkin_lab::domains::{
    self, BenchConfig, BenchResults, Learner, LoadedDomain, distances, plan_success, stream_seed,
    test_pairs, training_stream,
};
use relkin_pddl::Predictor;
use relkin_pddl::layout::domain_files;
use relkin_rules::ScoreParams;
use std::path::{Path, PathBuf};

/// Moving flattens the tire with probability 0.8 (pddlgym's style: the
/// actions are predicates, so random exploration tries invalid ones too).
const DOMAIN: &str = "(define (domain tire)
  (:requirements :typing :probabilistic-effects)
  (:types location)
  (:predicates (vehicle-at ?l - location) (spare-in ?l - location)
               (road ?from - location ?to - location) (not-flattire)
               (movecar ?to - location) (changetire ?l - location))
  ; (:actions movecar changetire)
  (:action move-car
    :parameters (?from - location ?to - location)
    :precondition (and (movecar ?to) (vehicle-at ?from) (road ?from ?to) (not-flattire))
    :effect (and (vehicle-at ?to) (not (vehicle-at ?from))
                 (probabilistic 0.8 (not (not-flattire)))))
  (:action changetire
    :parameters (?l - location)
    :precondition (and (changetire ?l) (spare-in ?l) (vehicle-at ?l) (not (not-flattire)))
    :effect (and (not (spare-in ?l)) (not-flattire))))
";

fn problem(name: &str, spares: &str, goal: &str) -> String {
    format!(
        "(define (problem {name}) (:domain tire)
  (:objects l1 l2 l3 l4 - location)
  (:init (vehicle-at l1) (road l1 l2) (road l2 l3) (road l3 l4) (road l2 l1) (road l3 l2)
         {spares} (not-flattire))
  (:goal (vehicle-at {goal})))
"
    )
}

/// A domain folder in pddlgym's layout: `tire.pddl`, two training problems
/// in `tire/`, one test problem in `tire_test/`.
fn layout(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("relkin-domains-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(dir.join("tire")).unwrap();
    std::fs::create_dir_all(dir.join("tire_test")).unwrap();
    std::fs::write(dir.join("tire.pddl"), DOMAIN).unwrap();
    let spares = "(spare-in l2) (spare-in l3)";
    std::fs::write(dir.join("tire/p1.pddl"), problem("p1", spares, "l3")).unwrap();
    std::fs::write(
        dir.join("tire/p2.pddl"),
        problem("p2", "(spare-in l2)", "l2"),
    )
    .unwrap();
    std::fs::write(dir.join("tire_test/t1.pddl"), problem("t1", spares, "l4")).unwrap();
    dir
}

fn load(dir: &Path) -> LoadedDomain {
    LoadedDomain::load(&domain_files(&dir.join("tire.pddl")).unwrap()).unwrap()
}

#[test]
fn exact_distance_matches_hand_computed_values_and_is_zero_for_the_true_model() {
    let dir = layout("metrics");
    let d = load(&dir);
    let test = test_pairs(&d, 30, 5).unwrap();
    assert!(test.complete, "{:?}", test.per_action);
    assert_eq!(test.per_action.values().sum::<usize>(), test.pairs.len());
    let truth = d.domain.rules().unwrap().clone();
    let pred = Predictor::of(&d.domain).unwrap();
    let exact = distances(&pred, &truth, &test.pairs, 1);
    assert!(exact.exact.abs() < 1e-12, "{exact:?}");
    // Pairs by kind: a valid move (two successors, 0.8 / 0.2), a valid tire
    // change (one successor), an invalid action (no change).
    let moves = test
        .pairs
        .iter()
        .filter(|p| p.truth.outcomes.len() == 2)
        .count();
    let no_ops = test.pairs.iter().filter(|p| p.is_no_op()).count();
    let n = test.pairs.len() as f64;
    assert!(moves > 0 && no_ops > 0, "{moves} moves, {no_ops} no-ops");
    // The moving rule with 0.5 / 0.5: |0.8 − 0.5| on a move, 0 elsewhere;
    // the default rule with noise 0.25 (no change 0.75): 0.25 on a no-op.
    let mut wrong = truth.clone();
    let two: Vec<usize> = (0..wrong.rules.len())
        .filter(|&i| wrong.rules[i].outcomes.len() == 2)
        .collect();
    assert!(!two.is_empty(), "the moving rules have two outcomes");
    for &i in &two {
        for o in &mut wrong.rules[i].outcomes {
            o.probability = 0.5;
        }
    }
    wrong.default.no_change = 0.75;
    wrong.default.noise = 0.25;
    wrong.action_defaults.clear();
    let got = distances(&pred, &wrong, &test.pairs, 1);
    let want = (0.3 * moves as f64 + 0.25 * no_ops as f64) / n;
    assert!((got.exact - want).abs() < 1e-12, "{} vs {want}", got.exact);
    assert!((got.exact_no_op - 0.25).abs() < 1e-12, "{got:?}");
    let changing = (test.pairs.len() - no_ops) as f64;
    assert!((got.exact_change - 0.3 * moves as f64 / changing).abs() < 1e-12);
    // Noise mass counts as wrong: outcomes 0.72 / 0.18, noise 0.1 → 0.1.
    let mut noisy = truth.clone();
    for &i in &two {
        noisy.rules[i].noise = 0.1;
        for o in &mut noisy.rules[i].outcomes {
            o.probability *= 0.9;
        }
    }
    let got = distances(&pred, &noisy, &test.pairs, 1);
    let want = 0.1 * moves as f64 / n;
    assert!((got.exact - want).abs() < 1e-12, "{} vs {want}", got.exact);
    // GLIB's sampled estimate: the true model misses exactly where the
    // outcome is random and the sample differs from the observation; every
    // pair with one successor is a hit.
    assert!(exact.sampled <= moves as f64 / n + 1e-12, "{exact:?}");
    // A rule set that is pure noise misses everything.
    let mut noise_only = truth.clone();
    noise_only.rules.clear();
    noise_only.action_defaults.clear();
    noise_only.default.no_change = 0.0;
    noise_only.default.noise = 1.0;
    let got = distances(&pred, &noise_only, &test.pairs, 1);
    assert!(
        (got.exact - 1.0).abs() < 1e-12 && got.sampled == 1.0,
        "{got:?}"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn training_streams_follow_glibs_episodes() {
    let dir = layout("stream");
    let d = load(&dir);
    assert_eq!(d.settings.action_space.name(), "all");
    let s = training_stream(&d, 400, 11).unwrap();
    assert_eq!(s.transitions.len(), 400);
    let inits: Vec<_> = d.train.iter().map(|i| i.init.clone()).collect();
    // An episode continues from the last successor unless it reached its
    // goal or took episode_len + 1 steps; then it restarts in an initial
    // state.
    let mut steps = 1;
    let mut restarts = 0;
    for w in s.transitions.windows(2) {
        let goal = w[0].reward == Some(1.0);
        if w[1].pre == w[0].post && !goal && steps <= d.settings.episode_len {
            steps += 1;
        } else {
            assert!(inits.contains(&w[1].pre), "a new episode starts at an init");
            assert!(goal || steps == d.settings.episode_len + 1, "{steps}");
            restarts += 1;
            steps = 1;
        }
    }
    assert!(s.goals > 0, "random walks reach l2 or l3");
    assert_eq!(restarts + 1, s.episodes);
    let no_ops = s.transitions.iter().filter(|t| t.pre == t.post).count();
    assert_eq!(s.no_ops(400), no_ops);
    assert!(no_ops > 0 && no_ops < 400, "{no_ops}");
    // Same seed, same stream; another seed, another one.
    let again = training_stream(&d, 400, 11).unwrap();
    assert_eq!(again.transitions, s.transitions);
    assert_ne!(
        training_stream(&d, 400, 12).unwrap().transitions,
        s.transitions
    );
    std::fs::remove_dir_all(dir).unwrap();
}

/// `mixed`: uniform draws from all ground actions with the no-ops capped —
/// on every prefix of the stream invalid actions never outnumber the valid
/// ones by more than one (≤ ⌊(n + 1)/2⌋ of n); in this domain every valid
/// action changes something, so the no-op transitions are exactly the
/// invalid actions. The stream has no-ops (most draws of `all` are
/// invalid), differs from `valid`'s and `all`'s, and is a function of the
/// seed.
#[test]
fn mixed_streams_cap_no_ops_at_half_and_are_deterministic() {
    let dir = layout("mixed");
    let mut d = load(&dir);
    d.settings.action_space = domains::ActionSpace::Mixed;
    d.settings.max_no_op_share = 0.5;
    assert_eq!(
        domains::ActionSpace::parse("mixed"),
        Some(d.settings.action_space)
    );
    assert_eq!(d.settings.action_space.name(), "mixed");
    assert_eq!(d.settings.action_space.label(0.5), "mixed(0.5)");
    assert_eq!(d.settings.action_space.label(0.1), "mixed");
    let n = 400;
    let s = training_stream(&d, n, 11).unwrap();
    assert_eq!(s.transitions.len(), n);
    let mut invalid = 0usize;
    for (i, t) in s.transitions.iter().enumerate() {
        let sim = d.sim(false, s.problems[i]);
        let inapplicable = sim.applicability(&t.pre, &t.action).unwrap()
            == relkin_pddl::Applicability::Inapplicable;
        // Valid actions of this domain always change the state.
        assert_eq!(inapplicable, t.pre == t.post, "transition {i}");
        invalid += usize::from(inapplicable);
        let len = i + 1;
        assert_eq!(s.no_ops(len), invalid);
        assert!(2 * invalid <= len + 1, "prefix {len}: {invalid} no-ops");
    }
    // Uniform draws are mostly invalid here, so the cap binds: close to half.
    assert!(invalid * 10 >= n * 4, "{invalid} no-ops of {n}");
    assert_eq!(
        training_stream(&d, n, 11).unwrap().transitions,
        s.transitions
    );
    assert_ne!(
        training_stream(&d, n, 12).unwrap().transitions,
        s.transitions
    );
    for other in [domains::ActionSpace::Valid, domains::ActionSpace::All] {
        d.settings.action_space = other;
        let o = training_stream(&d, n, 11).unwrap();
        assert_ne!(o.transitions, s.transitions, "{}", other.name());
        if other == domains::ActionSpace::All {
            assert!(o.no_ops(n) > invalid, "all: {} no-ops", o.no_ops(n));
        } else {
            assert_eq!(o.no_ops(n), 0);
        }
    }
    // A smaller cap: at most a quarter of every prefix (+ 1/4).
    d.settings.action_space = domains::ActionSpace::Mixed;
    d.settings.max_no_op_share = 0.25;
    assert_eq!(d.settings.action_space.label(0.25), "mixed(0.25)");
    let q = training_stream(&d, n, 11).unwrap();
    for len in 1..=n {
        assert!(
            4 * q.no_ops(len) <= len + 1,
            "prefix {len}: {}",
            q.no_ops(len)
        );
    }
    assert!(q.no_ops(n) * 10 >= n * 2, "{} no-ops of {n}", q.no_ops(n));
    d.settings.max_no_op_share = 0.5;
    // The test pairs can be collected with it too (the default cap).
    d.settings.max_no_op_share = domains::protocol::MAX_NO_OP_SHARE;
    d.settings.test_action_space = domains::ActionSpace::Mixed;
    let t = test_pairs(&d, 25, 5).unwrap();
    assert!(t.complete && t.pairs.iter().any(|p| p.is_no_op()));
    std::fs::remove_dir_all(dir).unwrap();
}

/// GLIB's runner's protocol (pddlgym's action space: invalid actions are
/// tried, so there are no-ops) and the ICRA 2014 scores.
fn config(dir: &Path) -> BenchConfig {
    let mut cfg = BenchConfig::new(dir);
    cfg.train_actions = None;
    cfg.test_actions = None;
    cfg.domains = vec!["tire".into()];
    cfg.train = vec![40, 10];
    cfg.seeds = 2;
    cfg.first_seed = 3;
    cfg.learners = vec![
        Learner::with_score("pasula", ScoreParams::paper_pasula()),
        Learner::with_score("ts", ScoreParams::paper_ts()),
    ];
    cfg.test_per_action = 25;
    cfg.plan.runs = 3;
    cfg
}

/// The results without the measured times.
fn timeless(r: &BenchResults) -> (String, String, String) {
    let mut r = r.clone();
    for row in &mut r.rows {
        row.learn_seconds = 0.0;
        row.learn_cpu_seconds = 0.0;
    }
    r.machine.clear();
    r.wall_seconds = 0.0;
    let mut p = r.protocol();
    p["machine"] = serde_json::Value::Null;
    p["wall_seconds"] = serde_json::Value::Null;
    (r.csv(), r.summary().to_string(), p.to_string())
}

#[test]
fn the_true_model_column_is_the_true_rules_planning_and_results_do_not_depend_on_threads() {
    let dir = layout("run");
    let cfg = config(&dir);
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| domains::run(&cfg, &|_| {}))
            .unwrap()
    };
    let one = run(1);
    let two = run(2);
    assert_eq!(timeless(&one), timeless(&two));
    // Rows: domain × seed × learner × size, sizes ascending.
    assert_eq!(one.train, vec![10, 40]);
    assert_eq!(one.rows.len(), 2 * 2 * 2);
    let info = &one.domains[0];
    assert_eq!(info.true_vd_exact, 0.0);
    assert_eq!(info.test_pairs, 50);
    // The true-model column is the same planner with the true rules.
    let d = load(&dir);
    let truth = d.domain.rules().unwrap();
    let mut rates = Vec::new();
    for &seed in &one.seeds {
        let out = plan_success(&d, truth, &cfg.plan, stream_seed(seed, "tire", 3));
        assert_eq!(out.runs, 3);
        assert_eq!(out.errors, 0, "{:?}", out.first_error);
        for row in one.rows.iter().filter(|r| r.seed == seed) {
            assert_eq!(row.true_success_rate, out.rate());
            assert!(row.vd_exact.is_finite() && (0.0..=1.0).contains(&row.vd_exact));
            assert!((0.0..=1.0).contains(&row.success_rate));
            assert!(row.no_ops <= row.train);
        }
        rates.push(out.rate());
    }
    // The goal (l4) is always reachable (a spare at l2 and l3, and the last
    // move may flatten the tire): the true model reaches it nearly always.
    let mean = rates.iter().sum::<f64>() / rates.len() as f64;
    assert!((info.true_success_rate - mean).abs() < 1e-12);
    assert!(mean > 0.5, "{rates:?}");
    // Learning from more data gets closer (mean over seeds and learners).
    let at = |n| {
        let v: Vec<f64> = one
            .rows
            .iter()
            .filter(|r| r.train == n)
            .map(|r| r.vd_exact)
            .collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    assert!(at(40) < at(10), "{} vs {}", at(40), at(10));
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn bad_configurations_and_missing_domains_are_errors() {
    let dir = layout("bad");
    let mut cfg = config(&dir);
    cfg.domains = vec!["nosuch".into()];
    let e = domains::run(&cfg, &|_| {}).unwrap_err().to_string();
    assert!(e.contains("no domain `nosuch`"), "{e}");
    let mut cfg = config(&dir);
    cfg.train = vec![0];
    assert!(domains::run(&cfg, &|_| {}).is_err());
    let mut cfg = config(&dir);
    cfg.seeds = 0;
    assert!(domains::run(&cfg, &|_| {}).is_err());
    let mut cfg = config(&dir);
    cfg.max_no_op_share = 1.5;
    let e = domains::run(&cfg, &|_| {}).unwrap_err().to_string();
    assert!(e.contains("no-op share"), "{e}");
    let cfg = config(&dir.join("missing"));
    let e = domains::run(&cfg, &|_| {}).unwrap_err().to_string();
    assert!(e.contains("does not exist"), "{e}");
    std::fs::remove_dir_all(dir).unwrap();
}

/// Actions without parameters (as in pddlgym's river): the learner's rules
/// have no variables at all; learned from enough data they predict well.
#[test]
fn domains_with_parameterless_actions_are_learned() {
    let dir = std::env::temp_dir().join(format!("relkin-domains-{}-ford", std::process::id()));
    std::fs::create_dir_all(dir.join("ford")).unwrap();
    std::fs::create_dir_all(dir.join("ford_test")).unwrap();
    std::fs::write(
        dir.join("ford.pddl"),
        "(define (domain ford)
  (:requirements :strips :probabilistic-effects)
  (:predicates (near) (far) (island) (wet) (wade) (swim))
  ; (:actions wade swim)
  (:action wade-across :parameters ()
     :precondition (and (near) (wade))
     :effect (and (not (near)) (probabilistic 0.6 (far) 0.4 (island))))
  (:action swim-on :parameters ()
     :precondition (and (island) (swim))
     :effect (and (not (island)) (far) (probabilistic 0.5 (wet)))))
",
    )
    .unwrap();
    let p = "(define (problem f1) (:domain ford) (:objects)
  (:init (near) (wade) (swim)) (:goal (and (far))))";
    std::fs::write(dir.join("ford/f1.pddl"), p).unwrap();
    std::fs::write(dir.join("ford_test/f1.pddl"), p).unwrap();
    // GLIB's runner's data (with no-ops): rules learned from valid-action
    // walks alone keep no preconditions and do not plan (docs/benchmarks.md
    // §4.3).
    let mut cfg = config(&dir);
    cfg.domains = vec!["ford".into()];
    cfg.train = vec![200];
    cfg.first_seed = 0;
    cfg.seeds = 1;
    cfg.test_per_action = 40;
    cfg.plan.runs = 2;
    let r = domains::run(&cfg, &|_| {}).unwrap();
    assert_eq!(r.domains[0].true_vd_exact, 0.0);
    for row in &r.rows {
        assert!(row.rules >= 2, "{row:?}");
        assert!(row.vd_exact < 0.1, "{row:?}");
        assert_eq!(row.success_rate, 1.0, "{row:?}");
    }
    std::fs::remove_dir_all(dir).unwrap();
}
