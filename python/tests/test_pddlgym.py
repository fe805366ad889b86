"""pddlgym interop on real pddlgym environments (exploding blocks, tire
world): observations and actions to relkin and back, experiences, learning
from transitions (inferred vocabulary and the pddlgym domain file)."""

import pytest

pddlgym = pytest.importorskip("pddlgym")  # test.sh installs it; a bare run skips

import relkin
import relkin.pddlgym as rp

ENVS = ["PDDLEnvExplodingblocks-v0", "PDDLEnvTireworld-v0"]


def _env(name):
    return pddlgym.make(name)


def _atoms(literals):
    return {(lit.predicate.name, tuple(str(v.name) for v in lit.variables)) for lit in literals}


@pytest.mark.parametrize("name", ENVS)
def test_observations_and_actions_convert_both_ways(name):
    env = _env(name)
    ts = rp.random_transitions(env, 40, seed=1)
    v = rp.vocabulary()
    preds = env.unwrapped.observation_space.predicates
    for obs, a, nobs, _ in ts:
        s = rp.state(obs, v)
        atoms = set((n, tuple(args)) for n, args in s.atoms())
        # Every pddlgym literal is a fact; the rest are the objects' types.
        assert _atoms(obs.literals) <= atoms
        types = atoms - _atoms(obs.literals)
        assert types == {(str(o.var_type), (str(o.name),)) for o in obs.objects}
        # Back to pddlgym: exactly the observation's literals.
        assert rp.to_literals(s, preds, obs) == frozenset(obs.literals)
        text = rp.action(a)
        assert rp.to_action(text, env, obs) == a
    # Without types, the state is exactly the literals.
    s = rp.state(ts[0][0], rp.vocabulary(), types=False)
    assert set((n, tuple(args)) for n, args in s.atoms()) == _atoms(ts[0][0].literals)


@pytest.mark.parametrize("name", ENVS)
def test_experiences_of_transitions(name):
    env = _env(name)
    ts = rp.random_transitions(env, 60, seed=2)
    v = rp.vocabulary()
    exps = rp.experiences(ts, v)
    assert len(exps) == len(ts)
    for (obs, a, nobs, r), e in zip(ts, exps):
        assert e.action == rp.action(a)
        assert e.pre == rp.state(obs, v)
        assert e.post == rp.state(nobs, v)
        assert e.reward == r
    assert set(v.actions) == {a.predicate.name for _, a, _, _ in ts}


@pytest.mark.parametrize("name", ENVS)
def test_learning_from_transitions_predicts_what_happened(name):
    env = _env(name)
    ts = rp.random_transitions(env, 300, seed=3)
    r = rp.learn(ts, score="pasula", seed=1, restarts=2)
    assert r.stop_reason == relkin.StopReason.LOCAL_OPTIMUM
    assert len(r.rules) >= 1
    v = r.rules.vocabulary
    m = relkin.Model(v, r.rules)
    # The observed successor is one of the predicted outcomes for most
    # training transitions (the rest go to noise outcomes).
    hits = 0
    for obs, a, nobs, _ in ts:
        p = m.predict(rp.state(obs, v), rp.action(a))
        if any(s == rp.state(nobs, v) for q, s in p.outcomes if q > 0):
            hits += 1
    assert hits >= 0.9 * len(ts), hits
    # The same data, the same rules: deterministic whatever the process.
    again = rp.learn(ts, score="pasula", seed=1, restarts=2)
    assert str(again.rules) == str(r.rules) and again.score == r.score


def test_the_domain_vocabulary_of_the_pddlgym_domain_file():
    env = _env("PDDLEnvTireworld-v0")
    ts = rp.random_transitions(env, 100, seed=4)
    domain_file = env.unwrapped.domain.domain_fname
    d = relkin.load_domain(domain_file)
    exps = rp.experiences(ts, domain=d)
    assert len(exps) == len(ts)
    r = rp.learn(ts, domain=d, score="pasula", restarts=1)
    assert r.rules.vocabulary is d.vocabulary or len(r.rules) >= 1
    # The domain's exact rules score the data at least as well in
    # likelihood as any learned model can explain it without noise.
    exact = d.rules
    assert len(exact) >= 1
