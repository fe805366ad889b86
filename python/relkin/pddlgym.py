"""pddlgym interop: observations, actions and transitions of pddlgym
environments as relkin states, actions and experiences, and back.

pddlgym ``Literal`` objects are read by attribute (``predicate.name``,
``variables``) and converted straight to engine facts, with no text in
between. Two vocabularies are possible:

* **inferred** (the default): predicates and action predicates are declared
  as the data shows them, and each object's pddlgym type becomes a unary
  predicate (``block(a)``) unless ``types=False``;
* **a PDDL domain** (``domain=``, a path or a :class:`relkin.PddlDomain`):
  the domain's vocabulary, with its static facts (types, constants) added to
  every state as the relkin-pddl reader adds them to a problem's states.

>>> import pddlgym, relkin.pddlgym
>>> env = pddlgym.make("PDDLEnvExplodingblocks-v0")
>>> transitions = relkin.pddlgym.random_transitions(env, 200, seed=0)
>>> report = relkin.pddlgym.learn(transitions, score="pasula")
"""

import random as _random
import re as _re

from . import _relkin
from ._relkin import PddlDomain, State, Vocabulary

__all__ = [
    "action",
    "experiences",
    "learn",
    "random_transitions",
    "state",
    "to_action",
    "to_literals",
    "vocabulary",
]


def vocabulary():
    """An empty vocabulary that grows with the data converted into it."""
    return Vocabulary()


def _domain(domain):
    if domain is None or isinstance(domain, PddlDomain):
        return domain
    return _relkin.load_domain(str(domain))


def state(obs, vocab=None, *, domain=None, types=True):
    """The :class:`relkin.State` of a pddlgym observation (``obs.literals``
    and ``obs.objects``) over ``vocab`` (inferred, declared as needed) or
    over ``domain``'s vocabulary (a path or a :class:`relkin.PddlDomain`)."""
    d = _domain(domain)
    if d is not None:
        return d.pddlgym_state(obs)
    if vocab is None:
        raise TypeError("state() needs a vocabulary or a domain")
    return _relkin.pddlgym_state(vocab, obs, types)


def _name(n):
    """An object name as the native syntax writes it: bare when it is a
    lower-case word or starts with a digit, quoted otherwise (``'l-1-1'``)."""
    n = str(n)
    if _re.fullmatch(r"[a-z0-9][A-Za-z0-9_]*", n):
        return n
    return "'" + n.replace("\\", "\\\\").replace("'", "\\'") + "'"


def action(literal):
    """A pddlgym action literal as a relkin action string in the native
    syntax: ``pickup(a:block)`` → ``"pickup(a)"``, ``movecar(l-1-1:location)``
    → ``"movecar('l-1-1')"``."""
    args = ", ".join(_name(getattr(v, "name", v)) for v in literal.variables)
    return f"{literal.predicate.name}({args})"


_TOKEN = _re.compile(r"'((?:[^'\\]|\\.)*)'|([^\s(),']+)|([(),])")


def _split_action(text):
    """Name and arguments of an action in the native syntax."""
    toks = []
    for quoted, plain, punct in _TOKEN.findall(text):
        if punct:
            toks.append(punct)
        else:
            toks.append(_re.sub(r"\\(.)", r"\1", quoted) if quoted or not plain else plain)
    if not toks or toks[0] in "(),":
        raise ValueError(f"not an action: {text!r}")
    name, rest = toks[0], toks[1:]
    if not rest:
        return name, []
    if rest[0] != "(" or rest[-1] != ")":
        raise ValueError(f"not an action: {text!r}")
    return name, [t for t in rest[1:-1] if t != ","]


def _predicates(space_or_predicates):
    if isinstance(space_or_predicates, dict):
        return space_or_predicates
    preds = getattr(space_or_predicates, "predicates", None)
    if preds is None:
        unwrapped = getattr(space_or_predicates, "unwrapped", space_or_predicates)
        preds = getattr(getattr(unwrapped, "action_space", None), "predicates", None)
        if preds is None and hasattr(unwrapped, "observation_space"):
            preds = unwrapped.observation_space.predicates
    if preds is None:
        preds = space_or_predicates
    return {p.name: p for p in preds}


def _objects(obs):
    return {str(o.name if hasattr(o, "name") else o): o for o in obs.objects}


def to_action(text, env, obs):
    """The pddlgym action literal of a relkin action (``"pickup(a)"``) in
    ``obs``: the action predicate is looked up in ``env``'s action space
    (or a list/dict of predicates), the objects in ``obs.objects``."""
    name, args = _split_action(str(text))
    preds = _predicates(env)
    if name not in preds:
        raise ValueError(f"unknown action predicate `{name}`")
    objs = _objects(obs)
    missing = [a for a in args if a not in objs]
    if missing:
        raise ValueError(f"unknown objects {missing} in `{text}`")
    return preds[name](*[objs[a] for a in args])


def to_literals(st, predicates, obs):
    """The pddlgym literals of a :class:`relkin.State` (a frozenset), for
    the predicates in ``predicates`` (pddlgym ``Predicate`` objects, e.g.
    ``env.observation_space.predicates``, or an env); facts of other
    symbols (the type predicates relkin adds) are left out. Objects are
    taken from ``obs.objects``."""
    preds = _predicates(predicates)
    objs = _objects(obs)
    out = set()
    for name, args in st.atoms():
        p = preds.get(name)
        if p is None or p.arity != len(args) or any(a not in objs for a in args):
            continue
        out.add(p(*[objs[a] for a in args]))
    return frozenset(out)


def experiences(transitions, vocab=None, *, domain=None, types=True):
    """Experiences (a list of :class:`relkin.Experience`) of pddlgym
    transitions ``(obs, action, next_obs[, reward])``, over ``vocab``
    (inferred: declared as the data shows) or over ``domain``."""
    d = _domain(domain)
    if d is not None:
        return d.pddlgym_experiences(list(transitions))
    if vocab is None:
        raise TypeError("experiences() needs a vocabulary or a domain")
    return _relkin.pddlgym_experiences(vocab, list(transitions), types)


def learn(transitions, *, vocab=None, domain=None, types=True, **learn_options):
    """Learn NID rules from a list of pddlgym transitions ``(obs, action,
    next_obs[, reward])``, as ``env.reset()`` / ``env.step()`` return them.

    The vocabulary is inferred from the data (a new one unless ``vocab`` is
    given) or is ``domain``'s (a PDDL file path or a
    :class:`relkin.PddlDomain`). ``learn_options`` are those of
    :func:`relkin.learn` (score, alpha, p_min, beta, seed, restarts,
    time_limit, …). Returns a :class:`relkin.LearnReport`; its
    ``rules.vocabulary`` is the vocabulary used."""
    from . import learn as _learn

    d = _domain(domain)
    if d is not None:
        v = d.vocabulary
        exps = d.pddlgym_experiences(list(transitions))
    else:
        v = Vocabulary() if vocab is None else vocab
        exps = _relkin.pddlgym_experiences(v, list(transitions), types)
    return _learn(v, exps, **learn_options)


def random_transitions(env, steps, *, seed=0, problem=None, reset_every=None):
    """``steps`` transitions ``(obs, action, next_obs, reward)`` of a random
    walk through a pddlgym environment: each step draws one of the actions
    valid in the current state (pddlgym's own validity test), and the walk
    restarts from a reset when an episode ends (or every ``reset_every``
    steps). ``problem`` fixes the problem index. pddlgym samples outcomes
    with the global ``numpy.random``, which is seeded with ``seed`` too."""
    import numpy as np

    np.random.seed(seed)
    rng = _random.Random(seed)
    u = env.unwrapped
    if problem is not None:
        u.fix_problem_index(problem)
    out = []
    obs, _ = env.reset()
    since = 0
    while len(out) < steps:
        acts = sorted(
            (a for a in u.action_space.all_ground_literals(obs) if u._action_valid_test(obs, a)),
            key=str,
        )
        if not acts:
            obs, _ = env.reset()
            since = 0
            continue
        a = rng.choice(acts)
        nobs, reward, done, *_ = env.step(a)
        out.append((obs, a, nobs, float(reward)))
        obs, since = nobs, since + 1
        if done or (reset_every is not None and since >= reset_every):
            obs, _ = env.reset()
            since = 0
    return out
