#!/usr/bin/env python3
"""relkin beside AMLGym's built-in learners on AMLGym's benchmark, with
AMLGym's own metric functions (run by hand: AMLGym pulls in torch).

    python -m venv /work/amlgym-venv && /work/amlgym-venv/bin/pip install amlgym ./python
    /work/amlgym-venv/bin/python python/bench/amlgym_compare.py --out amlgym.md

For every domain and learner (``relkin`` = relkin.amlgym.RelkinLearner with
the conservative method, ``relkin-search`` = Pasula's search, and SAM,
OffLAM, NOLAM, ROSAME from AMLGym's registry) the learner runs on the
domain's learning traces in a scratch directory of its own (AMLGym's
learners create and delete ``tmp/`` in the working directory), and the
learned domain is measured: syntactic precision/recall
(``amlgym.metrics.syntactic_precision/recall`` against the reference),
solving and false-plan ratios (``problem_solving`` on the solving
problems, Fast Downward), predictive applicability and effects precision
and recall (``applicability`` / ``predicted_effects`` with UPEnv
simulators on the test states), and the learning time. The table is
written as Markdown (``--out``) and the raw numbers as JSON beside it.
"""

import argparse
import json
import os
import sys
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path


@contextmanager
def scratch(root):
    """A fresh working directory for one job."""
    old = os.getcwd()
    d = tempfile.mkdtemp(dir=root)
    os.chdir(d)
    try:
        yield Path(d)
    finally:
        os.chdir(old)


def learners(names):
    import relkin.amlgym
    from amlgym.algorithms import registry

    out = {}
    for n in names:
        if n == "relkin":
            out[n] = lambda: relkin.amlgym.RelkinLearner(method="conservative")
        elif n == "relkin-search":
            out[n] = lambda: relkin.amlgym.RelkinLearner(method="search")
        elif n in registry:
            out[n] = (lambda cls: (lambda: cls()))(registry[n])
        else:
            sys.exit(f"unknown learner {n!r}; AMLGym has {sorted(registry)}")
    return out


def domains():
    from importlib import resources

    files = resources.files("amlgym.benchmarks.domains").iterdir()
    return sorted(f.name[: -len(".pddl")] for f in files if f.name.endswith(".pddl"))


def empty_domain(ref_path, out_path):
    """AMLGym's input domain: the reference without preconditions and
    effects (written by unified-planning, as AMLGym's own runs do)."""
    from amlgym.util.util import empty_domain as make  # AMLGym >= 1.0

    make(ref_path, out_path)


def measure(domain, learned_path, ref_path, solve, predict):
    from amlgym import benchmarks, metrics

    row = {
        "precision": metrics.syntactic_precision(str(learned_path), ref_path),
        "recall": metrics.syntactic_recall(str(learned_path), ref_path),
    }
    if isinstance(row["precision"], dict):  # per operator + mean in recent versions
        row["precision"] = row["precision"].get("mean", row["precision"])
        row["recall"] = row["recall"].get("mean", row["recall"])
    if solve:
        problems = benchmarks.get_problems_path(domain, kind="solving")
        s = metrics.problem_solving(str(learned_path), ref_path, problems, timeout=60)
        row["solving"] = s.get("solving_ratio", s.get("solved"))
        row["false_plans"] = s.get("false_plans_ratio", s.get("false_plans"))
    if predict:
        from amlgym.modeling.UPEnv import UPEnv

        tests = benchmarks.get_test_states(domain)
        sims, refs, states = [], [], []
        for problem, sts in tests.items():
            problem = benchmarks.get_problems_path(domain, kind="predictive_power")[0].rsplit("/", 1)[0] + "/" + problem
            sims.append(UPEnv(str(learned_path), problem))
            refs.append(UPEnv(ref_path, problem))
            states.append(sts)
        a = metrics.applicability(sims, refs, states, show_progress=False)
        e = metrics.predicted_effects(sims, refs, states, show_progress=False)
        row.update(app_precision=a["mean_precision"], app_recall=a["mean_recall"],
                   eff_precision=e["mean_precision"], eff_recall=e["mean_recall"])
    return row


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--domains", nargs="*", help="default: every AMLGym domain")
    ap.add_argument("--learners", nargs="*",
                    default=["relkin", "relkin-search", "SAM", "OffLAM", "NOLAM", "ROSAME"])
    ap.add_argument("--no-solving", action="store_true")
    ap.add_argument("--no-predictive", action="store_true")
    ap.add_argument("--out", default="amlgym_compare.md")
    args = ap.parse_args()
    try:
        from amlgym import benchmarks
    except ImportError:
        sys.exit("amlgym is not installed (pip install amlgym; it pulls in torch)")
    ls = learners(args.learners)
    rows = []
    root = Path(tempfile.mkdtemp(prefix="amlgym_compare_"))
    for dom in args.domains or domains():
        ref = benchmarks.get_domain_path(dom)
        traces = benchmarks.get_trajectories_path(dom, kind="learning")
        for name, make in ls.items():
            with scratch(root) as d:
                inp = d / "input_domain.pddl"
                empty_domain(ref, inp)
                t0 = time.perf_counter()
                try:
                    text = make().learn(str(inp), traces)
                except Exception as e:  # a learner failing on a domain is a result
                    rows.append({"domain": dom, "learner": name, "error": repr(e)[:200]})
                    continue
                secs = time.perf_counter() - t0
                learned = d / "learned.pddl"
                learned.write_text(text)
                try:
                    row = measure(dom, learned, ref, not args.no_solving, not args.no_predictive)
                except Exception as e:
                    row = {"error": f"metrics: {e!r}"[:200]}
                rows.append({"domain": dom, "learner": name, "seconds": secs, **row})
                print(json.dumps(rows[-1]), flush=True)
    cols = ["precision", "recall", "solving", "false_plans", "app_precision", "app_recall",
            "eff_precision", "eff_recall", "seconds"]
    lines = ["| domain | learner | " + " | ".join(cols) + " |", "|" + "---|" * (len(cols) + 2)]
    for r in rows:
        cells = [f"{r[c]:.2f}" if isinstance(r.get(c), (int, float)) else r.get("error", "")[:40] if c == "precision" else "" for c in cols]
        lines.append(f"| {r['domain']} | {r['learner']} | " + " | ".join(cells) + " |")
    Path(args.out).write_text("\n".join(lines) + "\n")
    Path(args.out).with_suffix(".json").write_text(json.dumps(rows, indent=1))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
