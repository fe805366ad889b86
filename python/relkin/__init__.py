"""relkin: learn noisy indeterministic deictic (NID) rules (Pasula et al.
2007) with Pasula's or the task-sensitive score (Höfer, Lang & Brock, ICRA
2014), score and cover them, predict and plan with them.

The package is a thin layer over the relkin Rust crates (the same functions
the ``relkin`` command line calls). Vocabularies, states, experiences and
rules are read from the same files as the command line, or built from
Python values: literals as strings in the native syntax (``"on(a, b)"``),
tuples (``("on", "a", "b")``) or pddlgym ``Literal`` objects.

>>> import relkin
>>> v = relkin.Vocabulary()
>>> v.declare("on", 2); v.declare("stack", 2, kind="action")
>>> relkin.State(v, "on(a, b)")
relkin.State('on(a, b)')

Submodules: :mod:`relkin.sim` (the chain and furniture worlds and the
experiments' agents), :mod:`relkin.pddlgym` (pddlgym observations and
transitions), :mod:`relkin.amlgym` (a learner for the AMLGym benchmark).
"""

import functools as _functools
import inspect as _inspect

from . import _relkin
from ._relkin import (
    Cover,
    Experience,
    LearnReport,
    Model,
    Outcome,
    ParseError,
    PddlDomain,
    PlanReport,
    Prediction,
    Rule,
    RuleSet,
    ScoreParts,
    State,
    StopReason,
    Vocabulary,
    __version__,
    cover,
    load_domain,
    load_experiences,
    load_rules,
    load_state,
    load_symbols,
    plan,
    save_experiences,
)

#: The learner's options as ``(python name, command-line flag, default,
#: help)``, the text ``relkin learn --help`` shows.
LEARN_OPTIONS = _relkin.LEARN_OPTIONS


def _documented(native, doc):
    """``native`` with the docstring ``doc`` (generated in Rust from the
    options the command line documents) and its own signature."""

    @_functools.wraps(native)
    def call(*args, **kwargs):
        return native(*args, **kwargs)

    call.__doc__ = doc
    call.__signature__ = _inspect.signature(native)
    call.__module__ = __name__
    return call


learn = _documented(_relkin.learn, _relkin.LEARN_DOC)
score = _documented(_relkin.score, _relkin.SCORE_DOC)

from . import amlgym, pddlgym, sim  # noqa: E402  (they use the names above)

__all__ = [
    "Cover",
    "Experience",
    "LEARN_OPTIONS",
    "LearnReport",
    "Model",
    "Outcome",
    "ParseError",
    "PddlDomain",
    "PlanReport",
    "Prediction",
    "Rule",
    "RuleSet",
    "ScoreParts",
    "State",
    "StopReason",
    "Vocabulary",
    "__version__",
    "amlgym",
    "cover",
    "learn",
    "load_domain",
    "load_experiences",
    "load_rules",
    "load_state",
    "load_symbols",
    "pddlgym",
    "plan",
    "save_experiences",
    "score",
    "sim",
]
