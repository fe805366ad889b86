"""The AMLGym adapter on a small domain (typed blocks world) with traces in
AMLGym's format written here (AMLGym itself is not installed): the learned
domain keeps the input's operators and parameters, parses with the `pddl`
package from PyPI, and its preconditions and effects are the reference's
(the conservative method) or a subset of its preconditions (the search)."""

import random
import re

import pytest

import relkin
from relkin.amlgym import RelkinLearner

HEAD = """(define (domain blocks)
  (:requirements :strips :typing)
  (:types block)
  (:predicates (on ?x - block ?y - block) (ontable ?x - block) (clear ?x - block)
               (handempty) (holding ?x - block))
"""

# The reference: (operator, parameters, preconditions, adds, deletes).
OPS = {
    "pick_up": (["?x"], ["clear ?x", "ontable ?x", "handempty"], ["holding ?x"],
                ["ontable ?x", "clear ?x", "handempty"]),
    "put_down": (["?x"], ["holding ?x"], ["ontable ?x", "clear ?x", "handempty"], ["holding ?x"]),
    "stack": (["?x", "?y"], ["holding ?x", "clear ?y"], ["on ?x ?y", "clear ?x", "handempty"],
              ["holding ?x", "clear ?y"]),
    "unstack": (["?x", "?y"], ["on ?x ?y", "clear ?x", "handempty"], ["holding ?x", "clear ?y"],
                ["on ?x ?y", "clear ?x", "handempty"]),
}


def _domain(full):
    out = [HEAD]
    for name, (params, pre, add, dele) in OPS.items():
        ps = " ".join(f"{p} - block" for p in params)
        if full:
            p = " ".join(f"({x})" for x in pre)
            e = " ".join([f"({x})" for x in add] + [f"(not ({x}))" for x in dele])
        else:
            p = e = ""
        out.append(f"  (:action {name} :parameters ({ps})\n    :precondition (and {p})\n    :effect (and {e}))\n")
    out.append(")\n")
    return "".join(out)


def _ground(lit, binding):
    """A lifted literal `pred ?x c` grounded; a constant (no `?`) stays."""
    parts = lit.split()
    return (parts[0], *[binding.get(a, a) for a in parts[1:]])


def _trace_text(states, actions):
    """A trace in AMLGym's format: states and actions alternating."""
    text = ["(:trajectory"]
    for i, s in enumerate(states):
        text.append("(:state " + " ".join("(" + " ".join(a) + ")" for a in sorted(s)) + ")")
        if i < len(actions):
            text.append("(:action (" + " ".join(actions[i]) + "))")
    return "\n".join(text) + ")\n"


def _trace(rng, blocks, steps, skip=()):
    """A random walk of successful actions from a random tower layout
    (never taking the operators `skip`)."""
    state = {("handempty",)}
    for b in blocks:
        state |= {("ontable", b), ("clear", b)}
    states, actions = [set(state)], []
    for _ in range(steps):
        options = []
        for name, (params, pre, add, dele) in OPS.items():
            if name in skip:
                continue
            combos = [[x] for x in blocks] if len(params) == 1 else [
                [x, y] for x in blocks for y in blocks if x != y]
            for args in combos:
                binding = dict(zip(params, args))
                if all(_ground(p, binding) in state for p in pre):
                    options.append((name, args, binding))
        name, args, binding = rng.choice(sorted(options))
        _, pre, add, dele = OPS[name]
        state = (state - {_ground(d, binding) for d in dele}) | {_ground(a, binding) for a in add}
        states.append(set(state))
        actions.append((name, *args))
    return _trace_text(states, actions)


@pytest.fixture
def benchmark(tmp_path):
    (tmp_path / "domain.pddl").write_text(_domain(False))
    (tmp_path / "reference.pddl").write_text(_domain(True))
    rng = random.Random(0)
    paths = _write_traces(tmp_path, "blocks", 10,
                          lambda: _trace(rng, [f"b{k}" for k in range(1, 5)], 30))
    return tmp_path, paths


def _write_traces(folder, domain, n, make):
    """`n` trace files `<i>_<domain>_traj` (AMLGym's names) in `folder`,
    each the text of one call of `make`; their paths."""
    paths = []
    for i in range(n):
        p = folder / f"{i}_{domain}_traj"
        p.write_text(make())
        paths.append(str(p))
    return paths


def _sexpr(text):
    """The nested lists of an s-expression text."""
    tokens = re.findall(r"\(|\)|[^\s()]+", text.lower())
    stack = [[]]
    for t in tokens:
        if t == "(":
            stack.append([])
        elif t == ")":
            done = stack.pop()
            stack[-1].append(done)
        else:
            stack[-1].append(t)
    return stack[0][0]


def _operators(text):
    """Per operator of a flat STRIPS domain: (parameter names, precondition
    literals, effect literals), variables renamed positionally."""
    out = {}
    for item in _sexpr(text):
        if not (isinstance(item, list) and item and item[0] == ":action"):
            continue
        name, fields = item[1], dict(zip(item[2::2], item[3::2]))
        params = [p for p in fields[":parameters"] if p.startswith("?")]
        ren = {p: f"?p{i}" for i, p in enumerate(params)}

        def lits(f):
            f = f[1:] if f and f[0] == "and" else [f]
            out = set()
            for x in f:
                neg = x[0] == "not"
                atom = x[1] if neg else x
                s = " ".join(ren.get(a, a) for a in atom)
                out.add("not " + s if neg else s)
            return out

        out[name] = (params, lits(fields[":precondition"]), lits(fields[":effect"]))
    return out


def test_the_conservative_learner_recovers_the_reference(benchmark):
    tmp, paths = benchmark
    text = RelkinLearner().learn(str(tmp / "domain.pddl"), paths)
    got, ref = _operators(text), _operators(_domain(True))
    assert set(got) == set(ref)
    for name, (params, pre, eff) in ref.items():
        gparams, gpre, geff = got[name]
        assert gparams == params, name  # the input's parameter names
        assert gpre == pre, (name, gpre)
        assert geff == eff, (name, geff)
    # A real PDDL parser reads it.
    pddl = pytest.importorskip("pddl")
    from pddl import parse_domain

    out = tmp / "learned.pddl"
    out.write_text(text)
    d = parse_domain(str(out))
    assert sorted(a.name for a in d.actions) == sorted(OPS)


def test_the_search_keeps_a_subset_of_the_preconditions(benchmark):
    tmp, paths = benchmark
    learner = RelkinLearner(method="search", restarts=1)
    text = learner.learn(str(tmp / "domain.pddl"), paths)
    assert learner.report.stop_reason == relkin.StopReason.LOCAL_OPTIMUM
    got, ref = _operators(text), _operators(_domain(True))
    for name, (params, pre, eff) in ref.items():
        assert got[name][0] == params
        assert got[name][1] <= pre | {"not " + p for p in pre}, (name, got[name][1])
        assert got[name][2] == eff, name


def _pre_states(paths):
    """Per operator of the trace files: its ground arguments and the state
    before, for every step."""
    out = {}
    for p in paths:
        items = _sexpr(open(p).read())[1:]
        for before, act in zip(items[0::2], items[1::2]):
            assert before[0] == ":state" and act[0] == ":action"
            state = {tuple(a) for a in before[1:]}
            out.setdefault(act[1][0], []).append((act[1][1:], state))
    return out


def test_the_safe_learner_negates_exactly_what_no_pre_state_held(benchmark):
    import itertools

    tmp, paths = benchmark
    text = RelkinLearner(method="safe").learn(str(tmp / "domain.pddl"), paths)
    assert ":negative-preconditions" in text
    got, ref = _operators(text), _operators(_domain(True))
    arity = {"on": 2, "ontable": 1, "clear": 1, "handempty": 0, "holding": 1}
    steps = _pre_states(paths)
    for name, (params, pre, eff) in ref.items():
        # Brute force: every atom over the parameters (one may fill several
        # arguments; one type here) that held before no step of `name`.
        never = set()
        for pred, k in arity.items():
            for vs in itertools.product(range(len(params)), repeat=k):
                if not any((pred, *[args[v] for v in vs]) in state
                           for args, state in steps[name]):
                    never.add(" ".join(["not", pred, *[f"?p{v}" for v in vs]]))
        assert never, name
        assert got[name][0] == params
        assert got[name][1] == pre | never, (name, got[name][1] ^ (pre | never))
        assert got[name][2] == eff, name
    # The conservative method writes the positive part only.
    plain = _operators(RelkinLearner().learn(str(tmp / "domain.pddl"), paths))
    assert all(plain[n][1] == {x for x in got[n][1] if not x.startswith("not ")}
               for n in ref)
    pddl = pytest.importorskip("pddl")
    from pddl import parse_domain

    out = tmp / "learned.pddl"
    out.write_text(text)
    assert sorted(a.name for a in parse_domain(str(out)).actions) == sorted(OPS)
    with pytest.raises(ValueError, match="'conservative', 'safe' or 'search'"):
        RelkinLearner(method="sam")


def test_an_operator_the_traces_never_show_is_never_applicable(tmp_path):
    (tmp_path / "domain.pddl").write_text(_domain(False))
    rng = random.Random(1)
    paths = _write_traces(tmp_path, "blocks", 4,
                          lambda: _trace(rng, ["b1", "b2", "b3"], 20, skip=("put_down",)))
    text = RelkinLearner().learn(str(tmp_path / "domain.pddl"), paths)
    got = _operators(text)
    # Every positive literal over ?x (types permitting, ?x twice in `on`)
    # and the negation of the first: it never holds. No effect.
    every = {"on ?p0 ?p0", "ontable ?p0", "clear ?p0", "handempty", "holding ?p0"}
    assert got["put_down"][1] == every | {"not on ?p0 ?p0"}, got["put_down"]
    assert got["put_down"][2] == set()
    # The operators the traces show are learned as before.
    assert got["pick_up"][1] == {"clear ?p0", "ontable ?p0", "handempty"}
    # The search says nothing of it: (and) for both.
    search = _operators(RelkinLearner(method="search", restarts=1).learn(
        str(tmp_path / "domain.pddl"), paths))
    assert search["put_down"][1:] == (set(), set())
    pddl = pytest.importorskip("pddl")
    from pddl import parse_domain

    out = tmp_path / "learned.pddl"
    out.write_text(text)
    assert sorted(a.name for a in parse_domain(str(out)).actions) == sorted(OPS)


def test_bad_traces_are_located_errors(tmp_path):
    (tmp_path / "domain.pddl").write_text(_domain(False))
    bad = tmp_path / "1_bad_traj"
    bad.write_text("(:trajectory (:state (handempty)) (:state (handempty)))")
    with pytest.raises(relkin.ParseError, match=r"1_bad_traj:1:\d+: two states in a row"):
        RelkinLearner().learn(str(tmp_path / "domain.pddl"), [str(bad)])


# A domain with a constant (as childsnack's `kitchen`): the reference names
# it in a precondition and in an effect. The input domain keeps
# `(:constants …)`; the traces name `kitchen` like any other object.
SNACK_HEAD = """(define (domain snack)
  (:requirements :strips :typing)
  (:types sandwich tray place)
  (:constants kitchen - place)
  (:predicates (at_kitchen_sandwich ?s - sandwich) (ontray ?s - sandwich ?t - tray)
               (at ?t - tray ?p - place) (served ?s - sandwich ?p - place))
"""

# (operator, typed parameters, preconditions, adds, deletes).
SNACK_OPS = {
    "put_on_tray": ([("?s", "sandwich"), ("?t", "tray")], ["at_kitchen_sandwich ?s", "at ?t kitchen"],
                    ["ontray ?s ?t"], ["at_kitchen_sandwich ?s"]),
    "move_tray": ([("?t", "tray"), ("?p1", "place"), ("?p2", "place")], ["at ?t ?p1"],
                  ["at ?t ?p2"], ["at ?t ?p1"]),
    "return_tray": ([("?t", "tray"), ("?p", "place")], ["at ?t ?p"], ["at ?t kitchen"], ["at ?t ?p"]),
    "serve": ([("?s", "sandwich"), ("?t", "tray"), ("?p", "place")], ["ontray ?s ?t", "at ?t ?p"],
              ["served ?s ?p"], ["ontray ?s ?t"]),
}


def _snack_domain(full):
    out = [SNACK_HEAD]
    for name, (params, pre, add, dele) in SNACK_OPS.items():
        ps = " ".join(f"{p} - {t}" for p, t in params)
        p = " ".join(f"({x})" for x in pre) if full else ""
        e = " ".join([f"({x})" for x in add] + [f"(not ({x}))" for x in dele]) if full else ""
        out.append(f"  (:action {name} :parameters ({ps})\n    :precondition (and {p})\n    :effect (and {e}))\n")
    out.append(")\n")
    return "".join(out)


def _snack_trace(rng, steps):
    """A random walk of successful actions that change something: two
    sandwiches in the kitchen, two trays, one at the kitchen, one at a
    table."""
    objects = {"sandwich": ["s1", "s2"], "tray": ["t1", "t2"], "place": ["kitchen", "table1", "table2"]}
    state = {("at_kitchen_sandwich", "s1"), ("at_kitchen_sandwich", "s2"), ("at", "t1", "kitchen"),
             ("at", "t2", "table1")}
    states, actions = [set(state)], []
    for _ in range(steps):
        options = []
        for name, (params, pre, add, dele) in SNACK_OPS.items():
            combos = [[]]
            for _, ty in params:
                combos = [c + [o] for c in combos for o in objects[ty]]
            for args in combos:
                binding = dict(zip([p for p, _ in params], args))
                changes = {_ground(a, binding) for a in add} ^ {_ground(d, binding) for d in dele}
                # No no-op steps (a tray moved to where it is), as a planner's plans.
                if all(_ground(x, binding) in state for x in pre) and changes:
                    options.append((name, args, binding))
        name, args, binding = rng.choice(sorted(options))
        _, _, add, dele = SNACK_OPS[name]
        state = (state - {_ground(d, binding) for d in dele}) | {_ground(a, binding) for a in add}
        states.append(set(state))
        actions.append((name, *args))
    return _trace_text(states, actions)


def test_a_domain_constant_is_named_in_preconditions_and_effects(tmp_path):
    (tmp_path / "domain.pddl").write_text(_snack_domain(False))
    rng = random.Random(3)
    paths = _write_traces(tmp_path, "snack", 8, lambda: _snack_trace(rng, 25))
    text = RelkinLearner().learn(str(tmp_path / "domain.pddl"), paths)
    assert "(:constants kitchen - place)" in text, text
    got, ref = _operators(text), _operators(_snack_domain(True))
    assert set(got) == set(ref)
    for name, (params, pre, eff) in ref.items():
        gparams, gpre, geff = got[name]
        assert gparams == params, name
        assert gpre == pre, (name, gpre)
        assert geff == eff, (name, geff)
    pddl = pytest.importorskip("pddl")
    from pddl import parse_domain

    out = tmp_path / "learned.pddl"
    out.write_text(text)
    assert sorted(a.name for a in parse_domain(str(out)).actions) == sorted(SNACK_OPS)
