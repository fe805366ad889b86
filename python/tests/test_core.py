"""The core API against the command line: the same rules (byte-identical
files) and scores from the same inputs, round trips through files, typed
errors with the command line's located messages, interrupts."""

import os
import pydoc
import re
import signal
import threading

import pytest

import relkin
from conftest import LIBPRADA

DATASETS = ["relational_learn", "tasksensitive_example", "playground"]


def _load(name):
    d = LIBPRADA / name
    vocab = relkin.load_symbols(d / "symbols.dat")
    return d, vocab, relkin.load_experiences(d / "data.dat", vocab)


@pytest.mark.parametrize("name", DATASETS)
@pytest.mark.parametrize("score", ["ts", "pasula"])
@pytest.mark.parametrize("ext", ["dat", "rk"])
def test_learning_gives_the_cli_rules_byte_for_byte_and_its_score(tmp_path, cli_json, name, score, ext):
    d, vocab, data = _load(name)
    out_cli = tmp_path / f"cli.{ext}"
    j = cli_json("learn", "--symbols", d / "symbols.dat", "--data", d / "data.dat",
                 "--score", score, "--seed", 3, "--restarts", 2, "-o", out_cli)
    r = relkin.learn(vocab, data, score=score, seed=3, restarts=2)
    out_py = tmp_path / f"py.{ext}"
    r.rules.save(out_py)
    assert out_py.read_bytes() == out_cli.read_bytes()
    assert r.score == j["score"]
    assert (r.log_likelihood, r.penalty, r.variance) == (j["log_likelihood"], j["penalty"], j["variance"])
    assert len(r.rules) == j["rules"]
    assert r.rounds == j["rounds"]
    assert r.stop_reason == relkin.StopReason.LOCAL_OPTIMUM
    assert str(r.stop_reason) == "local_optimum"
    # The rules learned explain data: scoring them again gives the same score.
    s = relkin.score(vocab, r.rules, data, score=score)
    assert s.score == pytest.approx(r.score, rel=1e-12, abs=1e-12)


@pytest.mark.parametrize("score", ["ts", "pasula"])
def test_score_cover_and_predict_agree_with_the_cli(tmp_path, cli, cli_json, score):
    d, vocab, data = _load("playground")
    rules = relkin.load_rules(d / "rules.dat", vocab)
    j = cli_json("score", "--symbols", d / "symbols.dat", "--rules", d / "rules.dat",
                 "--data", d / "data.dat", "--score", score)
    s = relkin.score(vocab, rules, data, score=score)
    assert (s.score, s.log_likelihood, s.penalty, s.variance) == (
        j["score"], j["log_likelihood"], j["penalty"], j["variance"])
    assert len(rules) == j["rules"]

    import json
    lines = cli("cover", "--symbols", d / "symbols.dat", "--rules", d / "rules.dat",
                "--data", d / "data.dat", "--json").stdout.splitlines()
    want = [json.loads(x) for x in lines if x.strip()]
    got = relkin.cover(vocab, rules, data)
    assert len(got) == len(want) == len(data)
    for g, w in zip(got, want):
        assert g.experience == w["experience"]
        assert g.action == w["action"]
        assert [list(c) for c in g.covering] == w["covering"]
        assert g.explained_by == w["explained_by"]
        assert g.default == w["default"]


def test_model_predicts_as_the_cli(tmp_path, cli_json):
    d = LIBPRADA / "planner"
    vocab = relkin.load_symbols(d / "symbols.dat")
    rules = relkin.load_rules(d / "rules.dat", vocab)
    state = relkin.load_state(d / "state.dat", vocab)
    action = f"grab({vocab.objects[1]})" if "grab" in vocab else None
    action = action or next(a for a in vocab.actions) + "(65)"
    j = cli_json("predict", "--symbols", d / "symbols.dat", "--rules", d / "rules.dat",
                 "--state", d / "state.dat", "--action", action)
    p = relkin.Model(vocab, rules).predict(state, action)
    assert p.rule == j["rule"]
    assert p.noise == pytest.approx(j["noise"]) if "noise" in j else True
    probs = [q for q, _ in p.outcomes]
    assert probs == [o["probability"] for o in j["outcomes"]]
    # Each successor is a state of the vocabulary; a sample is one of them
    # (or None for noise), the same for the same seed.
    succ = [s for _, s in p.outcomes]
    a = relkin.Model(vocab, rules).sample(state, action, seed=5)
    b = relkin.Model(vocab, rules).sample(state, action, seed=5)
    assert a == b
    assert a is None or a in succ


def test_round_trips_through_files(tmp_path):
    d, vocab, data = _load("playground")
    rules = relkin.load_rules(d / "rules.dat", vocab)
    rules.save(tmp_path / "r.rk")
    back = relkin.RuleSet.load(tmp_path / "r.rk", vocab)
    assert str(back) == str(rules)
    assert len(back) == len(rules)
    assert [str(r) for r in back] == [str(r) for r in rules]
    r0 = rules[0]
    assert r0.action.startswith(r0.action_name + "(")
    assert "ACTION:" in r0.to_string("libprada")
    numbers = [r.number for r in rules]  # as the file numbers them
    assert 0 not in numbers and len(set(numbers)) == len(rules)
    # A learned rule's outcome distribution sums to 1 with its noise.
    for r in relkin.learn(vocab, data, restarts=1).rules:
        assert sum(o.probability for o in r.outcomes) + r.noise == pytest.approx(1.0)
    relkin.save_experiences(tmp_path / "d.rk", data, vocab)
    again = relkin.load_experiences(tmp_path / "d.rk", vocab)
    assert len(again) == len(data)
    for a, b in zip(again, data):
        assert (a.pre, a.action, a.post, a.rewards) == (b.pre, b.action, b.post, b.rewards)
    vocab.save(tmp_path / "s.rk")
    v2 = relkin.load_symbols(tmp_path / "s.rk")
    assert v2.symbols() == vocab.symbols()
    s = data[0].pre
    s.save(tmp_path / "state.rk")
    assert relkin.load_state(tmp_path / "state.rk", vocab) == s


def test_vocabularies_states_and_experiences_from_python_values():
    v = relkin.Vocabulary()
    v.declare("on", 2)
    v.declare("clear", 1)
    v.declare("move", 2, kind="action")
    a = relkin.State(v, "on(a, b), clear(a)")
    b = relkin.State(v, [("clear", "a"), "on(a, b)"])
    assert a == b and hash(a) == hash(b)
    assert list(a) == ["on(a, b)", "clear(a)"]  # in symbol order
    assert "on(a, b)" in a and "on(b, a)" not in a
    exps = [
        (f"on({x}, t), clear({x}), clear({y})", f"move({x}, {y})", f"on({x}, {y}), clear({x})", 1.0)
        for x, y in [("a", "b"), ("b", "c"), ("c", "a"), ("a", "c")]
    ]
    r = relkin.learn(v, exps, score="pasula", restarts=1)
    assert len(r.rules) == 1
    rule = r.rules[0]
    assert rule.action_name == "move"
    assert max(o.probability for o in rule.outcomes) > 0.9
    m = relkin.Model(v, r.rules)
    p = m.predict("on(a, t), clear(a), clear(c)", "move(a, c)")
    best = max(p.outcomes, key=lambda o: o[0])[1]
    assert "on(a, c)" in best
    # Incremental updates re-learn the actions the new data is of.
    m2 = relkin.Model(v, score="pasula", restarts=1)
    u = m2.update(exps)
    assert u["relearned"] == ["move"] and len(m2) == 4
    assert len(m2.rules) == 1


def test_errors_are_typed_with_the_cli_located_messages(tmp_path, cli):
    bad = tmp_path / "symbols.dat"
    bad.write_text("on 2 primitive binary\nclear x primitive binary\n")
    with pytest.raises(relkin.ParseError) as e:
        relkin.load_symbols(bad)
    assert isinstance(e.value, ValueError)
    msg = str(e.value)
    assert msg.startswith(f"{bad}:2:")
    assert (e.value.path, e.value.line) == (str(bad), 2)
    # The same line the command line prints (exit status 2).
    p = cli("check", bad, check=False)
    assert p.returncode == 2
    assert msg in p.stderr
    with pytest.raises(FileNotFoundError):
        relkin.load_symbols(tmp_path / "missing.dat")
    v = relkin.Vocabulary()
    v.declare("on", 2)
    with pytest.raises(relkin.ParseError, match=r"^1:1: wrong number of arguments"):
        relkin.State(v, "on(a)")
    with pytest.raises(ValueError, match="unknown symbol `off`"):
        relkin.State(v, [("off", "a")])
    d, vocab, data = _load("playground")
    with pytest.raises(ValueError, match=r"alpha \(--alpha\) must be a non-negative number"):
        relkin.learn(vocab, data, alpha=-1.0)
    with pytest.raises(ValueError, match="must be `pasula` or `ts`"):
        relkin.learn(vocab, data, score="bic")


def _normal(text):
    return re.sub(r"\s+", " ", text).strip()


def test_help_says_what_the_cli_help_says(cli):
    cli_help = _normal(cli("learn", "--help").stdout)
    doc = _normal(pydoc.render_doc(relkin.learn, renderer=pydoc.plaintext))
    assert relkin.LEARN_OPTIONS
    for name, flag, default, help_text in relkin.LEARN_OPTIONS:
        assert flag in cli_help, flag
        assert _normal(help_text) in cli_help, flag
        assert _normal(help_text) in doc, name
        assert f"{name} (default" in doc
    score_help = _normal(cli("score", "--help").stdout)
    sdoc = _normal(relkin.score.__doc__)
    for name in ["score", "alpha", "p_min", "beta"]:
        h = next(o[3] for o in relkin.LEARN_OPTIONS if o[0] == name)
        assert _normal(h) in score_help and _normal(h) in sdoc


def test_keyboard_interrupt_stops_learning_with_the_report_so_far():
    d, vocab, data = _load("relational_learn")
    # Python installs its Ctrl-C handler only if SIGINT was not ignored when
    # it started; a process started in the background by a shell without
    # job control (`cmd &` in a script, as CI runners and nohup jobs do)
    # inherits SIGINT ignored, and the signal below would be dropped. The
    # handler a terminal user gets is installed for this test.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        _interrupt_a_learn(vocab, data)
    finally:
        signal.signal(signal.SIGINT, previous)


def _interrupt_a_learn(vocab, data):
    # Long enough to be interrupted: many restarts; the interrupt is sent
    # once learning has started (the first progress of the GIL-free call).
    # In the full suite on an idle machine the interrupt was once missed
    # (learn ran to its end); alone it always arrives. Up to three attempts,
    # so a learner that never honours Ctrl-C still fails.
    for _attempt in range(3):
        timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
        timer.start()
        try:
            relkin.learn(vocab, data, restarts=20000, threads=1, time_limit=30)
        except KeyboardInterrupt as e:
            r = e.report
            assert r.stop_reason == relkin.StopReason.INTERRUPTED
            assert isinstance(r.rules, relkin.RuleSet)
            return
        finally:
            timer.cancel()
    pytest.fail("three learns ran to their end despite a SIGINT each")


def test_learning_releases_the_gil():
    """While a learner runs in another thread, this thread keeps running
    Python code: a call holding the interpreter lock would stop it until
    the call returns. (Counted in loop iterations, not in time.)"""
    d, vocab, data = _load("relational_learn")
    inside = threading.Event()
    done = threading.Event()
    result = []

    def work():
        inside.set()
        result.append(relkin.learn(vocab, data, restarts=32, threads=1))
        done.set()

    t = threading.Thread(target=work)
    t.start()
    inside.wait()
    ticks = 0
    while not done.is_set():
        ticks += 1
        done.wait(0.001)
    t.join()
    # Learning stays the same whatever runs beside it.
    assert result[0].score == relkin.learn(vocab, data, restarts=32, threads=1).score
    assert ticks >= 20, ticks


def planner_demo():
    """The reference's planner demo: its folder, vocabulary, rules, start state, and the
    arguments of `relkin plan` that load them with its reward file as the goal."""
    d = LIBPRADA / "planner"
    vocab = relkin.load_symbols(d / "symbols.dat")
    rules = relkin.load_rules(d / "rules.dat", vocab)
    state = relkin.load_state(d / "state.dat", vocab)
    args = ("plan", "--symbols", d / "symbols.dat", "--rules", d / "rules.dat",
            "--state", d / "state.dat", "--goal", d / "reward.dat")
    return vocab, rules, state, args


@pytest.mark.parametrize("planner", ["prada", "uct"])
def test_planning_agrees_with_the_cli(cli_json, planner):
    vocab, rules, state, args = planner_demo()
    j = cli_json(*args, "--planner", planner, "--horizon", 3, "--samples", 100, "--seed", 2)
    r = relkin.plan(vocab, rules, state, "on(66, 69), on(69, 67)", planner=planner,
                    horizon=3, samples=100, seed=2)
    assert r.planner == j["planner"]
    assert r.plan == j["plan"]
    assert r.first_action == j["first_action"]
    assert r.value == j["value"]
    assert r.goal_probability == j["goal_probability"]
    assert r.exact_value == j["exact_value"]
    assert r.stop_reason == j["stop_reason"]
    with pytest.raises(ValueError, match="planner must be one of"):
        relkin.plan(vocab, rules, state, "on(66, 69)", planner="astar")


@pytest.mark.parametrize("search", ["astar", "astar:2", "greedy", "anytime"])
def test_the_replanners_search_agrees_with_the_cli(cli_json, search):
    vocab, rules, state, args = planner_demo()
    j = cli_json(*args, "--planner", "replan", "--horizon", 3, "--samples", 50, "--seed", 2,
                 "--search", search, "--max-nodes", 500)
    r = relkin.plan(vocab, rules, state, "on(66, 69), on(69, 67)", planner="replan",
                    horizon=3, samples=50, seed=2, search=search, max_nodes=500)
    assert (r.plan, r.value, r.work, r.stop_reason) == (j["plan"], j["value"], j["work"],
                                                         j["stop_reason"])
    with pytest.raises(ValueError, match="search: `bfs` is not"):
        relkin.plan(vocab, rules, state, "on(66, 69)", planner="replan", search="bfs")
    with pytest.raises(ValueError, match="replanner's"):
        relkin.plan(vocab, rules, state, "on(66, 69)", planner="prada", search=search)
    with pytest.raises(ValueError, match="max_nodes must be at least 1"):
        relkin.plan(vocab, rules, state, "on(66, 69)", planner="replan", max_nodes=0)


def test_pddl_domains_problems_and_models(cli):
    pddl = LIBPRADA.parent / "pddl"
    d = relkin.load_domain(pddl / "tire.pddl")
    v = d.vocabulary
    assert relkin.Vocabulary.from_pddl(pddl / "tire.pddl").symbols() == v.symbols()
    exact = d.rules
    assert len(exact) >= 1
    state, goal = d.load_problem(pddl / "tire-p1.pddl")
    assert "vehicle-at(l1)" in state and goal == ["vehicle-at(l3)"]
    p = relkin.plan(v, exact, state, goal, planner="expectimax", horizon=3)
    assert p.plan == ["movecar(l2)", "changetire(l2)", "movecar(l3)"]
    assert p.first_action == "movecar(l2)" and p.stop_reason == "solved"
    assert 0 < p.exact_goal_probability <= 1
    # A model of the exact rules predicts, samples and values as they say.
    m = relkin.Model(v, exact)
    pred = m.predict(state, p.first_action)
    assert pred.default is False and pred.noise == 0
    assert sum(q for q, _ in pred.outcomes) == pytest.approx(1.0)
    assert m.sample(state, p.first_action, seed=3) in [s for _, s in pred.outcomes]
    assert isinstance(m.value(state, p.first_action), float)
    # Located errors, the CLI's line.
    with pytest.raises(relkin.ParseError) as e:
        relkin.load_domain(pddl / "bad.pddl")
    assert str(e.value) == f"{pddl / 'bad.pddl'}:4:19: `p` takes 1 argument, got 2"
    assert str(e.value) in cli("check", pddl / "bad.pddl", check=False).stderr


def test_plans_among_a_pddl_problems_ground_actions(cli_json):
    pddl = LIBPRADA.parent / "pddl"
    d = relkin.load_domain(pddl / "tire.pddl")
    v, problem = d.vocabulary, pddl / "tire-p1.pddl"
    state, goal = d.load_problem(problem)
    acts = d.ground_actions(problem)
    assert len(set(acts)) == len(acts) == 6
    assert {a.split("(")[0] for a in acts} == {"movecar", "changetire"}
    p = relkin.plan(v, d.rules, state, goal, planner="expectimax", horizon=3, actions=acts)
    assert p.exact_goal_probability == pytest.approx(1.0)
    # The command line plans the same for --domain/--problem.
    j = cli_json("plan", "--domain", pddl / "tire.pddl", "--problem", problem,
                 "--planner", "expectimax", "--horizon", "3")
    assert (p.plan, p.exact_value) == (j["plan"], pytest.approx(j["exact_value"]))
    # Without changetire the tire stays flat with probability 0.8.
    moves = [a for a in acts if a.startswith("movecar")]
    q = relkin.plan(v, d.rules, state, goal, planner="expectimax", horizon=3, actions=moves)
    assert q.exact_goal_probability == pytest.approx(0.2)
    assert "changetire(l2)" not in q.plan
    with pytest.raises(ValueError, match="not an action"):
        relkin.plan(v, d.rules, state, goal, planner="expectimax", actions=[3])


def test_model_explains_the_experiences_it_took_in():
    d, vocab, data = _load("playground")
    m = relkin.Model(vocab, score="pasula", restarts=1)
    m.update(data)
    assert len(m) == len(data)
    cov = relkin.cover(vocab, m.rules, data)
    for i in range(len(data)):
        e = m.explain(i)
        assert e["rule"] == cov[i].explained_by and e["default"] == cov[i].default
    with pytest.raises(IndexError):
        m.explain(len(data))


@pytest.mark.parametrize("method", ["conservative", "safe"])
@pytest.mark.parametrize("name", DATASETS)
def test_the_conservative_method_gives_the_cli_rules(tmp_path, cli_json, name, method):
    d, vocab, data = _load(name)
    j = cli_json("learn", "--symbols", d / "symbols.dat", "--data", d / "data.dat",
                 "--method", method, "--score", "pasula", "-o", tmp_path / "cli.rk")
    r = relkin.learn(vocab, data, method=method, score="pasula")
    r.rules.save(tmp_path / "py.rk")
    assert (tmp_path / "py.rk").read_bytes() == (tmp_path / "cli.rk").read_bytes()
    assert r.score == j["score"] and r.rounds == 0
    # One rule per action symbol of the data, none with a deictic reference.
    assert len(r.rules) == len({e.action.split("(")[0] for e in data}) == j["rules"]
    # The safe method adds negated literals, and only those.
    plain = relkin.learn(vocab, data, method="conservative", score="pasula").rules
    for rule, base in zip(r.rules, plain):
        extra = [c for c in rule.context if c not in base.context]
        assert base.context == rule.context[:len(base.context)]
        assert all(c.startswith("-") for c in extra), extra
        assert bool(extra) == (method == "safe"), extra
    with pytest.raises(ValueError, match="must be `search`, `conservative` or `safe`"):
        relkin.learn(vocab, data, method="sam")
