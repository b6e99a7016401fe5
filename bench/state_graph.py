#!/usr/bin/env python3
"""Benchmark of the one-step analysis's state graphs: states/s, seconds and peak MiB, old code against new.

Not a timed test.  Cases are gripper instances (two rooms, two grippers, n balls:
2 (2^n + 2n 2^(n-1) + n(n-1) 2^(n-2)) reachable states, no hazards):

- ``prob05``: ``../shared/benchmarks/classical/gripper/prob05.pddl`` (12 balls, 376,832 states),
  the issue's reference measurement, at --state-limit 2,000,000;
- ``g13`` and ``g14``: 13 and 14 balls (868,352 and 1,982,464 states), written to a
  temporary directory, at --state-limit 2,000,000;
- ``g14@1e6``: 14 balls stopped at the state limit 1,000,000: 10^6 states explored (the
  graph mode only: past the limit ``afplan classify`` asks the planner instead).

Each case runs in a fresh process in two modes: ``graph`` times grounding, exploring
(``graph.explore``) and the verdicts on the graph (``verdicts.classify_system``) one after
another, with the process's peak RSS after each; ``classify`` runs the command
``afplan classify DOMAIN PROBLEM --no-plan --state-limit N`` as a user would and gives
its wall and CPU seconds and peak RSS (the explored graph and every step after it).
Both run with the working tree's code ("new") and with the code of a base commit
("old", ``--base``; default the commit before the packed state graphs), whose
antifragile_pddl is extracted with git archive into a temporary directory and put first
on PYTHONPATH.  CPU seconds are the figure load does not inflate (the machine is
shared); wall seconds and the load average are reported too.

Target: 10^6 states explored in under 20 s and under 1 GiB.  Prints a table and writes
``bench/results/state_graph.json``.

    .venv/bin/python bench/state_graph.py                          # every case, both codes, both modes (~15 min)
    .venv/bin/python bench/state_graph.py --cases prob05,g14@1e6 --modes graph
    .venv/bin/python bench/state_graph.py --base none             # the new code only
"""

from __future__ import annotations

import io
import os
import shutil
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

from toolkit.cli import Benchmark, run
from toolkit.paths import ROOT, SHARED
from toolkit.report import aligned
from toolkit.workers import run_worker

BASE = "e0c406f"  # the commit before analysis/packed.py
GRIPPER = SHARED / "benchmarks" / "classical" / "gripper"
CASES = {  # name: (balls or the shared instance, state limit)
    "prob05": ("prob05", 2_000_000),
    "g13": (13, 2_000_000),
    "g14": (14, 2_000_000),
    "g14@1e6": (14, 1_000_000),
}
GRAPH_ONLY = {"g14@1e6"}
TARGET_STATES, TARGET_S, TARGET_MIB = 1_000_000, 20.0, 1024


def options(parser) -> None:
    parser.add_argument("--cases", default=",".join(CASES), help=f"comma-separated, of {', '.join(CASES)}")
    parser.add_argument("--modes", default="graph,classify", help="graph, classify or both")
    parser.add_argument("--base", default=BASE, help="the commit whose code is 'old' ('none': no old code)")
    parser.add_argument("--timeout", type=float, default=1800, help="seconds per case")


def gripper_problem(balls: int, folder: Path) -> Path:
    names = [f"ball{i}" for i in range(1, balls + 1)]
    text = (f"(define (problem gripper-{balls}) (:domain gripper-strips)\n"
            f" (:objects rooma roomb {' '.join(names)} left right)\n"
            " (:init (room rooma) (room roomb) " + " ".join(f"(ball {b})" for b in names)
            + " (at-robby rooma) (free left) (free right) " + " ".join(f"(at {b} rooma)" for b in names)
            + " (gripper left) (gripper right))\n"
            " (:goal (and " + " ".join(f"(at {b} roomb)" for b in names) + ")))\n")
    path = folder / f"gripper-{balls}.pddl"
    path.write_text(text)
    return path


def instance(case: str, folder: Path) -> tuple[Path, Path, int]:
    what, limit = CASES[case]
    problem = GRIPPER / f"{what}.pddl" if isinstance(what, str) else gripper_problem(what, folder)
    return GRIPPER / "domain.pddl", problem, limit


def graph_case(domain: str, problem: str, limit: str) -> dict:
    """Worker: ground, explore and classify one instance in this process (the code on PYTHONPATH)."""
    import resource

    import antifragile_pddl
    from antifragile_pddl.analysis.graph import explore
    from antifragile_pddl.analysis.system import from_problem
    from antifragile_pddl.analysis.verdicts import classify_system
    from antifragile_pddl.authoring.declarations import read_authored
    from antifragile_pddl.pddl.reader import read_problem

    def rss() -> float:
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024

    def now() -> tuple[float, float]:
        return time.perf_counter(), time.process_time()

    w0, c0 = now()
    authored = read_authored(Path(domain))
    system = from_problem(authored, read_problem(Path(problem), authored.domain), problem)
    task = system.ground
    choice, ms = system.visible_only(), system.missions[0]
    start = system.start_state(ms, choice)
    w1, c1 = now()
    ground_mib = rss()
    graph = explore(task, choice.actions, [start], frozenset(h.name for h in system.hazards), int(limit))
    w2, c2 = now()
    explore_mib = rss()
    verdicts = None
    if graph.complete:
        result = classify_system(graph, [(ms.name, task.condition(ms.goal), [graph.ids[start]], ms.hazards)])
        verdicts = result.properties.as_dict()
    w3, c3 = now()
    return {"package": str(Path(antifragile_pddl.__file__).parent), "states": len(graph), "edges": graph.n_edges,
            "expanded": graph.expanded, "complete": graph.complete,
            "ground_s": round(c1 - c0, 3), "explore_s": round(c2 - c1, 3), "explore_wall_s": round(w2 - w1, 3),
            "states_per_s": round(len(graph) / max(c2 - c1, 1e-9)),
            "classify_s": round(c3 - c2, 3) if graph.complete else None,
            "classify_wall_s": round(w3 - w2, 3) if graph.complete else None,
            "total_s": round(c3 - c0, 3), "total_wall_s": round(w3 - w0, 3),
            "rss_ground_mib": round(ground_mib), "rss_explore_mib": round(explore_mib), "peak_rss_mib": round(rss()),
            "verdicts": verdicts}


def classify_case(domain: str, problem: str, limit: str) -> dict:
    """Worker: the command ``afplan classify`` as a child process: wall, CPU, peak RSS, its report's head."""
    cmd = [sys.executable, "-m", "antifragile_pddl", "classify", domain, problem, "--no-plan",
           "--state-limit", limit]
    where = [sys.executable, "-c", "import antifragile_pddl, os; print(os.path.dirname(antifragile_pddl.__file__))"]
    # not from the repository: ``-m`` puts the working directory before PYTHONPATH (the code measured)
    with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryDirectory() as away:
        package = subprocess.run(where, cwd=away, capture_output=True, text=True).stdout.strip()
        start = time.perf_counter()
        proc = subprocess.Popen(cmd, cwd=away, stdin=subprocess.DEVNULL, stdout=out, stderr=subprocess.DEVNULL)
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - start
        out.seek(0)
        head = out.read().splitlines()[:1]
    return {"exit": os.waitstatus_to_exitcode(status), "wall_s": round(wall, 3),
            "cpu_s": round(usage.ru_utime + usage.ru_stime, 3), "peak_rss_mib": round(usage.ru_maxrss / 1024),
            "report": head[0] if head else "", "package": package}


def old_code(commit: str, folder: Path) -> Path:
    """``commit``'s antifragile_pddl, extracted under ``folder``."""
    tar = subprocess.run(["git", "archive", "--format=tar", commit, "--", "antifragile_pddl"], cwd=ROOT,
                         capture_output=True, check=True).stdout
    with tarfile.open(fileobj=io.BytesIO(tar)) as t:
        t.extractall(folder, filter="data")
    return folder


def measure_all(r) -> None:
    args, out = r.args, r.result
    folder = Path(tempfile.mkdtemp(prefix="afplan-bench-state-graph-"))
    try:
        codes = [("new", None)]
        if args.base.lower() != "none":
            commit = subprocess.run(["git", "rev-parse", "--short", args.base], cwd=ROOT, capture_output=True,
                                    text=True, check=True).stdout.strip()
            codes.append((f"old ({commit})", old_code(commit, folder / "old")))
        out.update(python=sys.version.split()[0], cpus=len(os.sched_getaffinity(0)), base=args.base, rows=[])
        for case in [c for c in args.cases.split(",") if c]:
            domain, problem, limit = instance(case, folder)
            for mode in [m for m in args.modes.split(",") if m and not (m == "classify" and case in GRAPH_ONLY)]:
                for label, path in codes:
                    print(f"running {case} {mode} {label} ...", file=sys.stderr, flush=True)
                    old_path = os.environ.get("PYTHONPATH")
                    if path is not None:
                        os.environ["PYTHONPATH"] = os.pathsep.join(x for x in (str(path), old_path) if x)
                    try:
                        row = run_worker(__file__, [mode, str(domain), str(problem), str(limit)], args.timeout)
                    finally:
                        if old_path is None:
                            os.environ.pop("PYTHONPATH", None)
                        else:
                            os.environ["PYTHONPATH"] = old_path
                    row.update(case=case, mode=mode, code=label, limit=limit, load=round(os.getloadavg()[0], 2))
                    out["rows"].append(row)
                    r.checkpoint()
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def report(result: dict) -> None:
    rows = result["rows"]
    graph = [x for x in rows if x["mode"] == "graph"]
    if graph:
        head = ["case", "code", "states", "explore s", "wall s", "states/s", "RSS MiB", "verdicts s", "wall s",
                "peak MiB", "load", "frag/rob/res"]
        lines = []
        for x in graph:
            if "error" in x:
                lines.append([x["case"], x["code"], "error: " + x["error"][-60:]] + [""] * (len(head) - 3))
                continue
            v = x["verdicts"]
            verdict = "?" if v is None else "/".join("y" if v[k] else "n" for k in ("fragile", "robust", "resilient"))
            lines.append([x["case"], x["code"], f"{x['states']:,}" + ("" if x["complete"] else "+"),
                          f"{x['explore_s']:.2f}", f"{x['explore_wall_s']:.2f}", f"{x['states_per_s']:,}",
                          x["rss_explore_mib"], "-" if x["classify_s"] is None else f"{x['classify_s']:.2f}",
                          "-" if x["classify_wall_s"] is None else f"{x['classify_wall_s']:.2f}",
                          x["peak_rss_mib"], x["load"], verdict])
        print("ground, explore, classify_system in one process (seconds: CPU, and wall):")
        print(aligned(head, lines))
    command = [x for x in rows if x["mode"] == "classify"]
    if command:
        head = ["case", "code", "limit", "CPU s", "wall s", "peak MiB", "exit", "load", "report"]
        lines = [[x["case"], x["code"], f"{x['limit']:,}"] + (
            ["error: " + x["error"][-60:], "", "", "", "", ""] if "error" in x else
            [f"{x['cpu_s']:.2f}", f"{x['wall_s']:.2f}", x["peak_rss_mib"], x["exit"], x["load"], x["report"][:70]])
            for x in command]
        print("\nafplan classify DOMAIN PROBLEM --no-plan --state-limit LIMIT:")
        print(aligned(head, lines))
    target = [x for x in graph if x["code"] == "new" and "error" not in x and x["states"] >= TARGET_STATES]
    for x in target:
        met = x["explore_wall_s"] < TARGET_S and x["rss_explore_mib"] < TARGET_MIB
        print(f"\n10^6-state target ({x['case']}): {x['states']:,} states explored in {x['explore_s']:.2f} s CPU "
              f"({x['explore_wall_s']:.2f} s wall), {x['rss_explore_mib']} MiB: {'met' if met else 'MISSED'}")


BENCHMARK = Benchmark("state_graph", __doc__, measure_all, report, options,
                      quick={"cases": "prob05", "modes": "graph", "base": "none"},
                      workers={"graph": graph_case, "classify": classify_case})

if __name__ == "__main__":
    sys.exit(run(BENCHMARK, __file__))
