"""A learner for the AMLGym benchmark (PyPI ``amlgym``): reads AMLGym's
input domain (the reference with preconditions and effects removed) and its
traces ``(:trajectory (:state …) (:action …) …)``, learns NID rules, and
returns a deterministic PDDL domain with the input's operators.

How the rules are rendered (``relkin_pddl::learned``): per operator its
first rule (the one explaining the most experiences) gives the
precondition, its context literals over the operator's parameters
(``(not …)`` for negated ones); literals with a deictic reference (a
variable that is no parameter) are dropped — except the domain's
constants: the conservative method names them through a deictic variable
``Y`` with the guard ``is-c(Y)``, written ``c`` — and so are type literals
and ``X != Y``. (AMLGym's own input domains, written by
``amlgym.util.util.empty_domain``, drop the ``(:constants …)`` no schema
uses, e.g. childsnack's ``kitchen``: then no learner can name it.)
The effect is the rule's most probable outcome. An operator without
experiences gets, with the conservative and safe methods, a precondition
that never holds and no effect: every positive literal over its parameters
(what held in all of its zero pre-states, as SAM and OffLAM start) and the
negation of the first, so that no planner applies an action nothing is
known of
(unified-planning drops such an operator; one without effects it would
write without ``:effect``, which Fast Downward refuses). With the search
it gets ``(and)`` for both
(``PddlDomain.deterministic_domain(rules, unseen=…)``).

Three methods: ``"conservative"`` (the default) keeps, per action, every
literal over its arguments that held in all of its pre-states (SAM's
preconditions: sound on traces of successful actions); ``"safe"`` also
keeps the negation of every well-typed atom over its arguments that held in
none of them (SAM's negative preconditions: a plan of the learned domain
never applies an action where a fact about its arguments differs from every
trace, so an effect no trace showed cannot break it — at the price of
preconditions the reference does not have, which lower syntactic
precision); ``"search"`` is Pasula's search with its simplicity bias, which
drops preconditions that no failed action contradicts (traces hold none). Register it with
``amlgym.algorithms.registry["relkin"] = RelkinLearner``.

>>> from relkin.amlgym import RelkinLearner
>>> pddl_text = RelkinLearner().learn("domain.pddl", ["1_traj", "2_traj"])
"""

from . import _relkin

__all__ = ["RelkinLearner"]


class RelkinLearner:
    """AMLGym's passive learner interface: ``learn(domain_path,
    trajectory_paths) -> str`` (a PDDL domain).

    ``method`` is ``"conservative"``, ``"safe"`` or ``"search"``; other keyword
    arguments go to :func:`relkin.learn` (score, alpha, p_min, seed,
    restarts, time_limit, …). The last call's :class:`relkin.LearnReport`
    is kept as ``report``."""

    def __init__(self, method="conservative", **learn_options):
        if method not in ("conservative", "safe", "search"):
            raise ValueError(
                f"method must be 'conservative', 'safe' or 'search', got {method!r}")
        self.method = method
        self.learn_options = dict(learn_options)
        self.learn_options.setdefault("score", "pasula")
        self.report = None

    def learn(self, domain_path, trajectory_paths):
        """Learn from the traces ``trajectory_paths`` over the input domain
        ``domain_path``; returns the learned domain as PDDL text."""
        from . import learn as _learn

        domain = _relkin.load_domain(str(domain_path))
        exps = domain.trace_experiences([str(p) for p in trajectory_paths])
        options = dict(self.learn_options)
        options.setdefault("constants", domain.constants)
        self.report = _learn(domain.vocabulary, exps, method=self.method, **options)
        unseen = "empty" if self.method == "search" else "never"
        return domain.deterministic_domain(self.report.rules, unseen=unseen)
