#!/usr/bin/env python3
"""Benchmark of the fragility analysis: state graph construction and system classification.

Not a timed test.  Cases:

- robot grids (the case study's domain, ``domains/robot/domain.pddl``) of the experiments'
  world generator (toolkit/grids.py) from 5x6 to 40x40, plus one sized to reach 10^5
  reachable states: about 15 % of the cells blocked, the free cells connected, about 5 %
  of the cells oily in spills (the oil-slip hazard, triggered by move and turn, known to
  the analysis), the robot at the dock, the goal a cell far from it; each with the
  visible actions (move, turn) and with every action (small-move, small-turn and the
  fine sensors too, whose offsets multiply the states);
- the classical instances in ``../shared/benchmarks/classical`` (no hazards), every
  action visible, up to the state limit.

Every case runs in a fresh process, so its peak RSS is its own (measured after the
classification, and again after building the networkx view of S_Act, which is
optional and much larger).  Times are CPU seconds of that process (the machine
is shared; wall seconds are reported too).  "ground" includes generating or
reading the problem and compiling it.
Reports, beside the 10^5-state target (classified in under 10 s of CPU), the ratio of the
states with every action to those with the visible ones on each grid, measured in the
same run.  Prints a table and writes ``bench/results/analysis.json``.

    .venv/bin/python bench/analysis.py                      # everything (a few minutes)
    .venv/bin/python bench/analysis.py --sizes 5x6,10x10,20x20 --no-classical
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

from toolkit import grids
from toolkit.cli import Benchmark, run
from toolkit.paths import ROBOT_DOMAIN, SHARED
from toolkit.report import aligned
from toolkit.workers import run_worker

ROBOT_SIZES = ["5x6", "10x10", "20x20", "40x40"]
BIG = "54x54"  # about 10^5 reachable states with every action
STATE_LIMIT = 400_000


def options(parser) -> None:
    parser.add_argument("--sizes", default=",".join(ROBOT_SIZES + [BIG]), help="robot grids, WxH, comma-separated")
    parser.add_argument("--no-classical", action="store_true", help="no instances of the shared classical benchmarks")
    parser.add_argument("--timeout", type=float, default=600, help="seconds per case")


def robot_system(size: str, seed: int = 1):
    from antifragile_pddl.analysis.system import from_problem
    from antifragile_pddl.authoring.declarations import read_authored

    problem = grids.problem(f"grid-{size}", grids.world(size, seed), known_surfaces=True)
    return from_problem(read_authored(ROBOT_DOMAIN), problem, f"robot {size}")


def classical_system(instance: Path):
    from antifragile_pddl.analysis.system import from_problem
    from antifragile_pddl.authoring.declarations import read_authored
    from antifragile_pddl.pddl.reader import read_problem

    authored = read_authored(instance.parent / "domain.pddl")
    return from_problem(authored, read_problem(instance, authored.domain), str(instance))


def run_case(spec: str) -> dict:
    """Worker: one case, in this (fresh) process: ``robot:SIZE:visible|all`` or ``classical:PATH``."""
    import resource

    from antifragile_pddl.analysis.verdicts import classify_system
    from antifragile_pddl.analysis.graph import explore

    kind, _, rest = spec.partition(":")
    c0, w0 = time.process_time(), time.perf_counter()
    if kind == "robot":
        size, actions = rest.split(":")
        system = robot_system(size)
        name = f"robot {size} {actions}"
    else:
        system = classical_system(Path(rest))
        actions = "all"
        name = f"{Path(rest).parent.name}/{Path(rest).stem}"
    task = system.ground
    c1 = time.process_time()
    choice = system.everything() if actions == "all" else system.visible_only()
    ms = system.missions[0]
    start = system.start_state(ms, choice)
    graph = explore(task, choice.actions, [start], ms.hazards, limit=STATE_LIMIT)
    c2 = time.process_time()
    verdicts = None
    if graph.complete:
        result = classify_system(graph, [(ms.name, task.condition(ms.goal), [graph.ids[start]], ms.hazards)])
        verdicts = result.properties.as_dict()
    c3, w3 = time.process_time(), time.perf_counter()
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    nx_s = None
    if kind == "robot" and graph.complete:
        graph.digraph()
        nx_s = round(time.process_time() - c3, 3)
    return {
        "case": name, "spec": spec, "states": len(graph), "edges": graph.n_edges, "hazards": graph.n_hazards,
        "complete": graph.complete, "ground_actions": len(task.actions), "ground_hazards": len(task.hazards),
        "fluent_atoms": len(task.atoms),
        "ground_s": round(c1 - c0, 3), "explore_s": round(c2 - c1, 3),
        "states_per_s": round(len(graph) / max(c2 - c1, 1e-9)), "classify_s": round(c3 - c2, 3),
        "total_s": round(c3 - c0, 3), "total_wall_s": round(w3 - w0, 3), "networkx_s": nx_s,
        "verdicts": verdicts, "peak_rss_mb": round(rss, 1),
        "peak_rss_with_networkx_mb": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1),
    }


def specs(sizes: list[str], classical: bool) -> list[str]:
    out = [f"robot:{s}:{a}" for s in sizes for a in ("visible", "all") if not (s == BIG and a == "visible")]
    folder = SHARED / "benchmarks" / "classical"
    if classical and folder.is_dir():
        for d in sorted(p for p in folder.iterdir() if p.is_dir()):
            out += [f"classical:{p}" for p in sorted(d.glob("*.pddl")) if p.name != "domain.pddl"]
    return out


def table(rows: list[dict]) -> str:
    head = ["case", "states", "edges", "hazards", "ground s", "explore s", "states/s", "classify s",
            "total s", "wall s", "RSS MB", "nx s", "+nx MB", "frag/rob/res"]
    lines = []
    for r in rows:
        if "error" in r:
            lines.append([r["case"], "error: " + r["error"][:60]] + [""] * (len(head) - 2))
            continue
        v = r["verdicts"]
        verdict = "/".join("?" if v is None else ("y" if v[k] else "n") for k in ("fragile", "robust", "resilient"))
        lines.append([r["case"], f"{r['states']:,}" + ("" if r["complete"] else "+"), f"{r['edges']:,}",
                      f"{r['hazards']:,}", f"{r['ground_s']:.2f}", f"{r['explore_s']:.2f}",
                      f"{r['states_per_s']:,}", f"{r['classify_s']:.2f}", f"{r['total_s']:.2f}",
                      f"{r['total_wall_s']:.2f}", f"{r['peak_rss_mb']:.0f}",
                      "" if r["networkx_s"] is None else f"{r['networkx_s']:.2f}",
                      "" if r["networkx_s"] is None else f"{r['peak_rss_with_networkx_mb']:.0f}", verdict])
    return aligned(head, lines)


def measure_all(run) -> None:
    args, out = run.args, run.result
    out.update(python=sys.version.split()[0], cpus=len(os.sched_getaffinity(0)), state_limit=STATE_LIMIT, cases=[])
    for spec in specs([s for s in args.sizes.split(",") if s], not args.no_classical):
        print(f"running {spec} ...", file=sys.stderr, flush=True)
        row = run_worker(__file__, ["case", spec], args.timeout)
        if "error" in row:
            error = row["error"].strip().splitlines()
            row = {"case": spec, "error": f"timeout after {args.timeout:g} s" if "timed out" in row["error"]
                   else (error[-1] if error else "failed")}
        out["cases"].append(row)
        run.checkpoint()


def report(r: dict) -> None:
    rows = r["cases"]
    print(table(rows))
    states = {x["case"]: x["states"] for x in rows if "error" not in x and x["complete"]}
    ratios = [f"{c[:-4]} {states[c] / states[c[:-4] + ' visible']:.1f}x" for c in states
              if c.endswith(" all") and c[:-4] + " visible" in states]
    if ratios:
        print("\nstates with every action / with the visible ones: " + ", ".join(ratios))
    big = [x for x in rows if "error" not in x and x["states"] >= 100_000 and x["complete"]]
    if big:
        print("\n10^5-state target (< 10 s to classify 10^5 reachable states):")
    for b in big:
        print(f"  {b['case']}: {b['states']:,} states classified in {b['total_s']:.2f} s CPU "
              f"({b['total_wall_s']:.2f} s wall; ground {b['ground_s']:.2f} + explore {b['explore_s']:.2f} + "
              f"classify {b['classify_s']:.2f}), peak RSS {b['peak_rss_mb']:.0f} MB: "
              f"{'met' if b['total_s'] < 10 else 'MISSED'}")


BENCHMARK = Benchmark("analysis", __doc__, measure_all, report, options,
                      quick={"sizes": "5x6,10x10", "no_classical": True}, workers={"case": run_case})

if __name__ == "__main__":
    sys.exit(run(BENCHMARK, __file__))
