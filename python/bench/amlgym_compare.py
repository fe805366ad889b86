#!/usr/bin/env python3
"""relkin beside AMLGym's built-in learners on AMLGym's benchmark, with
AMLGym's own metric functions (run by hand: AMLGym pulls in torch).

    python3 -m venv /work/amlgym-venv
    /work/amlgym-venv/bin/pip install amlgym ./python
    /work/amlgym-venv/bin/python python/bench/amlgym_compare.py --out python/bench/results/amlgym

For every domain and learner (``relkin`` = relkin.amlgym.RelkinLearner with
its default, the conservative method; ``relkin-safe`` = its safe method,
with SAM's negative preconditions; ``relkin-search`` = Pasula's search,
stopped after 60 s with the rules found so far; ``reference`` = the
reference domain itself, the protocol's ceiling;
``sam``, ``offlam``, ``nolam``, ``rosame`` from AMLGym's registry) one job
runs in a child process of its own, in a scratch directory of its own
(AMLGym's learners create and delete ``tmp/`` in the working directory),
under a wall-time limit (``--job-timeout``; a job killed at the limit is a
result: ``timeout``). The job writes AMLGym's input domain
(``amlgym.util.util.empty_domain`` of the reference, as AMLGym's tutorials
do), learns from the domain's 10 learning traces, and measures the learned
domain with AMLGym's functions:

* syntactic precision/recall (``syntactic_precision/recall``, the ``mean``
  over operators);
* solving and false-plan ratios (``problem_solving`` with Fast Downward from
  ``up-fast-downward``) on the first ``--solve-problems`` solving problems,
  ``--solve-timeout`` seconds per problem;
* predicted applicability and effects precision/recall
  (``applicability``, ``predicted_effects`` over ``UPEnv`` simulators) on the
  test states of the first ``--predict-problems`` predictive-power problems.

The table is written as Markdown (``<out>.md``), the rows as JSON
(``<out>.json``) and CSV (``<out>.csv``), each row as soon as its job ends.
"""

import argparse
import csv
import json
import os
import platform
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import warnings
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

LEARNERS = ["relkin", "relkin-safe", "relkin-search", "sam", "offlam", "nolam", "rosame"]
# relkin's search stops at this limit (seconds) with the rules found so far.
SEARCH_LIMIT = 60.0
COLS = ["precision", "recall", "solving", "false_plans", "app_precision", "app_recall",
        "eff_precision", "eff_recall", "learn_s"]


class Reference:
    """The ceiling: "learns" the reference domain itself (its text, set by
    the job), so that its row shows what the protocol allows — e.g. a
    solving problem that Fast Downward does not solve within the limit
    even with the true model."""

    path = None

    def learn(self, domain_path, trajectory_paths):
        return Path(self.path).read_text()


def make_learner(name):
    """The learner called `name` (relkin's three methods or AMLGym's registry)."""
    if name == "relkin":
        from relkin.amlgym import RelkinLearner

        return RelkinLearner()
    if name == "relkin-safe":
        from relkin.amlgym import RelkinLearner

        return RelkinLearner(method="safe")
    if name == "reference":
        return Reference()
    if name == "relkin-search":
        from relkin.amlgym import RelkinLearner

        return RelkinLearner(method="search", time_limit=SEARCH_LIMIT)
    from amlgym.algorithms import get_algorithm

    return get_algorithm(name)


def domains():
    """The domains with learning traces (AMLGym ships 25 domain files, 20
    with traces: the benchmark)."""
    from importlib import resources

    from amlgym.benchmarks import get_domain_names

    learning = resources.files("amlgym.benchmarks.trajectories.learning")
    return sorted(d for d in get_domain_names() if learning.joinpath(d).is_dir())


def measure(dom, learned, ref, a):
    """AMLGym's metrics of the learned domain file `learned`."""
    from amlgym import benchmarks, metrics

    p = metrics.syntactic_precision(learned, ref)
    r = metrics.syntactic_recall(learned, ref)
    row = {"precision": float(p["mean"]), "recall": float(r["mean"])}
    Path("row.json").write_text(json.dumps(row))
    try:
        semantic(dom, learned, ref, a, row)
    except Exception as e:  # e.g. a problem the learned domain cannot read
        row["error"] = f"solving/predictive: {type(e).__name__}: {e}"[:160]
    return row


def semantic(dom, learned, ref, a, row):
    """Solving and predictive power, into `row`."""
    from amlgym import benchmarks, metrics

    if a.solve_problems > 0:
        problems = benchmarks.get_problems_path(dom, kind="solving")[: a.solve_problems]
        s = metrics.problem_solving(learned, ref, problems, timeout=a.solve_timeout,
                                    show_progress=False)
        row.update(solving=s["solving_ratio"], false_plans=s["false_plans_ratio"],
                   solve_unsolvable=s["unsolvable_ratio"], solve_timed_out=s["timed_out"],
                   solve_syntax_errors=s["syntax_errors"],
                   solve_problems=len(problems))
        # Kept if the predictive-power part is killed at the job's limit.
        Path("row.json").write_text(json.dumps(row))
    if a.predict_problems > 0:
        from amlgym.modeling.UPEnv import UPEnv

        tests = benchmarks.get_test_states(dom)
        problems = benchmarks.get_problems_path(dom, kind="predictive_power")
        problems = [p for p in problems if Path(p).name in tests][: a.predict_problems]
        sims = [UPEnv(learned, p) for p in problems]
        refs = [UPEnv(ref, p) for p in problems]
        states = [tests[Path(p).name] for p in problems]
        ap = metrics.applicability(sims, refs, states, show_progress=False)
        ef = metrics.predicted_effects(sims, refs, states, show_progress=False)
        row.update(app_precision=float(ap["mean_precision"]), app_recall=float(ap["mean_recall"]),
                   eff_precision=float(ef["mean_precision"]), eff_recall=float(ef["mean_recall"]),
                   predict_states=sum(len(s) for s in states))


def job(a):
    """One (domain, learner) job in the current directory; prints one JSON row."""
    from amlgym import benchmarks
    from amlgym.util.util import empty_domain

    warnings.simplefilter("ignore")
    import unified_planning.shortcuts

    unified_planning.shortcuts.get_environment().credits_stream = None
    dom, name = a.job
    ref = benchmarks.get_domain_path(dom)
    traces = benchmarks.get_trajectories_path(dom, kind="learning")
    empty_domain(ref, "input_domain.pddl")
    if a.with_constants:
        with_constants(ref, "input_domain.pddl")
    learner = make_learner(name)
    if isinstance(learner, Reference):
        learner.path = ref
    t0 = time.perf_counter()
    text = learner.learn("input_domain.pddl", traces)
    secs = time.perf_counter() - t0
    Path("learned.pddl").write_text(text)
    # The learn time is known even if the metrics are killed at the limit.
    Path("learned.json").write_text(json.dumps({"learn_s": secs}))
    row = measure(dom, str(Path("learned.pddl").resolve()), ref, a)
    row["learn_s"] = secs
    Path("row.json").write_text(json.dumps(row))
    Path("done").write_text("")


def with_constants(ref, path):
    """Put the reference's `(:constants …)` back into the input domain
    (unified-planning's writer, which `empty_domain` uses, drops the
    constants no schema uses: all of them once the schemas are empty)."""
    import re

    m = re.search(r"\(:constants[^()]*\)", Path(ref).read_text())
    text = Path(path).read_text()
    if m and ":constants" not in text:
        Path(path).write_text(text.replace(" (:predicates", f" {m.group(0)}\n (:predicates", 1))


def run_one(dom, name, a, root):
    """Run one job in a child process under the time limit; its row."""
    d = Path(tempfile.mkdtemp(prefix=f"{dom}-{name}-", dir=root))
    cmd = [sys.executable, os.path.abspath(__file__), "--job", dom, name,
           "--solve-problems", str(a.solve_problems), "--solve-timeout", str(a.solve_timeout),
           "--predict-problems", str(a.predict_problems)] + (["--with-constants"] if a.with_constants else [])
    row = {"domain": dom, "learner": name}
    t0 = time.perf_counter()
    p = subprocess.Popen(cmd, cwd=d, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                         start_new_session=True)
    try:
        _, err = p.communicate(timeout=a.job_timeout)
        if (d / "done").exists():
            row.update(json.loads((d / "row.json").read_text()))
        else:
            last = [x for x in err.strip().splitlines() if x.strip()][-1:] or [f"exit {p.returncode}"]
            row["error"] = last[0][:160]
    except subprocess.TimeoutExpired:
        # The whole session: Fast Downward and any workers of the learner.
        os.killpg(p.pid, signal.SIGKILL)
        p.communicate()
        row["error"] = f"timeout after {a.job_timeout:.0f} s"
    if "error" in row and not (d / "done").exists() and (d / "learned.json").exists():
        row["learn_s"] = json.loads((d / "learned.json").read_text())["learn_s"]
        row["error"] += " (in the metrics; learning finished)"
        if (d / "row.json").exists():  # the syntactic metrics were done
            row.update(json.loads((d / "row.json").read_text()))
    elif "error" in row and "timeout" in row["error"]:
        row["error"] += " (while learning)"
    row["wall_s"] = time.perf_counter() - t0
    if (d / "learned.pddl").exists() and a.keep:
        keep = Path(a.keep) / f"{dom}-{name}.pddl"
        keep.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(d / "learned.pddl", keep)
    shutil.rmtree(d, ignore_errors=True)
    return row


def cell(r, c):
    v = r.get(c)
    if isinstance(v, (int, float)):
        return f"{v:.1f}" if c == "learn_s" and v >= 10 else f"{v:.2f}"
    return ""


def write(rows, out):
    lines = ["| domain | learner | prec | rec | solve | false | app P | app R | eff P | eff R "
             "| learn s | note |", "|" + "---|" * (len(COLS) + 3)]
    for r in rows:
        cells = [cell(r, c) for c in COLS]
        lines.append(f"| {r['domain']} | {r['learner']} | " + " | ".join(cells)
                     + f" | {r.get('error', '')} |")
    Path(out + ".md").write_text("\n".join(lines) + "\n")
    Path(out + ".json").write_text(json.dumps(rows, indent=1) + "\n")
    keys = ["domain", "learner"] + COLS + ["error", "wall_s"]
    with open(out + ".csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow(r)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--domains", nargs="*", help="default: every AMLGym domain")
    ap.add_argument("--learners", nargs="*", default=LEARNERS)
    ap.add_argument("--solve-problems", type=int, default=10, help="0: no solving")
    ap.add_argument("--solve-timeout", type=int, default=60, help="seconds per problem")
    ap.add_argument("--predict-problems", type=int, default=100, help="0: no predictive power")
    ap.add_argument("--job-timeout", type=float, default=600, help="seconds per job")
    ap.add_argument("--jobs", type=int, default=1, help="jobs run at once")
    ap.add_argument("--keep", help="copy each learned domain into this directory")
    ap.add_argument("--with-constants", action="store_true",
                    help="input domains keep the reference's (:constants …), which "
                         "AMLGym's empty_domain drops (childsnack's kitchen)")
    ap.add_argument("--out", default="amlgym_compare", help="output path without extension")
    ap.add_argument("--job", nargs=2, metavar=("DOMAIN", "LEARNER"), help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.job:
        return job(a)
    try:
        import amlgym  # noqa: F401
    except ImportError:
        sys.exit("amlgym is not installed (pip install amlgym; it pulls in torch)")
    pairs = [(d, n) for d in (a.domains or domains()) for n in a.learners]
    root = tempfile.mkdtemp(prefix="amlgym_compare_")
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    print(f"{len(pairs)} jobs, {a.jobs} at once, python {platform.python_version()}, "
          f"load {os.getloadavg()}", flush=True)
    rows = {}
    t0 = time.perf_counter()
    with ThreadPoolExecutor(a.jobs) as pool:
        futures = {pool.submit(run_one, d, n, a, root): (d, n) for d, n in pairs}
        for f in futures:
            rows[futures[f]] = r = f.result()
            print(json.dumps(r), flush=True)
            write([rows[p] for p in pairs if p in rows], a.out)
    shutil.rmtree(root, ignore_errors=True)
    print(f"{time.perf_counter() - t0:.0f} s in all; load {os.getloadavg()}")


if __name__ == "__main__":
    main()
