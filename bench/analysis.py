#!/usr/bin/env python3
"""Benchmark of the fragility analysis: state graph construction and system classification.

Not a timed test.  Cases:

- robot grids (the case study's domain, ``domains/robot/domain.pddl``, problems from
  ``antifragile_pddl.authoring.robot_grid``) from 5x6 to 40x40, plus one sized to reach 10^5
  reachable states: 15 % of the cells blocked, 5 % of the free cells oily (the
  oil-slip hazard, triggered by move and turn, known to the analysis), the robot at
  the south-west corner facing north, the goal the north-east corner; each with the
  visible actions (move, turn) and with every action (small-move, small-turn and the
  fine sensors too, whose offsets multiply the states);
- the classical instances in ``../shared/benchmarks/classical`` (no hazards), every
  action visible, up to the state limit.

Every case runs in a fresh process, so its peak RSS is its own (measured after the
classification, and again after building the networkx view of S_Act, which is
optional and much larger).  Times are CPU seconds of that process (the machine
is shared; wall seconds are reported too).  "ground" includes generating or
reading the problem and compiling it.
Prints a table and writes ``bench/results/analysis.json``.

    .venv/bin/python bench/analysis.py              # everything (a few minutes)
    .venv/bin/python bench/analysis.py --quick      # robot grids up to 20x20 only
"""

from __future__ import annotations

import argparse
import json
import random
import resource
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SHARED = ROOT.parent / "shared"
RESULTS = ROOT / "bench" / "results"
ROBOT_SIZES = ["5x6", "10x10", "20x20", "40x40"]
BIG = "54x54"  # about 10^5 reachable states with every action
STATE_LIMIT = 400_000


def robot_system(size: str, seed: int = 1):
    from antifragile_pddl.authoring import robot_grid as rg
    from antifragile_pddl.analysis.system import from_problem
    from antifragile_pddl.authoring.declarations import read_authored
    from antifragile_pddl.pddl import model as m

    w, h = (int(x) for x in size.split("x"))
    rng = random.Random(f"{size}-{seed}")
    corners = {(0, 0), (w - 1, h - 1)}
    cells = [(x, y) for y in range(h) for x in range(w)]
    blocked = set(rng.sample([c for c in cells if c not in corners], int(0.15 * w * h)))
    free = [c for c in cells if c not in blocked and c not in corners]
    oil = set(rng.sample(free, max(1, int(0.05 * len(free)))))
    grid = rg.GridMap(w, h, frozenset(blocked), {"oil": frozenset(oil), "ice": frozenset(), "sand": frozenset()})
    authored = read_authored(ROOT / "domains/robot/domain.pddl")
    problem = rg.problem(f"grid-{size}", grid, (0, 0), "north", m.Atom("at", (rg.cell(w - 1, h - 1),)),
                         known_surfaces=True)
    return from_problem(authored, problem, f"robot {size}")


def classical_system(instance: Path):
    from antifragile_pddl.analysis.system import from_problem
    from antifragile_pddl.authoring.declarations import read_authored
    from antifragile_pddl.pddl.reader import read_problem

    authored = read_authored(instance.parent / "domain.pddl")
    return from_problem(authored, read_problem(instance, authored.domain), str(instance))


def run_case(spec: str) -> dict:
    """One case, in this process: ``robot:SIZE:visible|all`` or ``classical:PATH``."""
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


def specs(quick: bool) -> list[str]:
    sizes = ROBOT_SIZES[:3] if quick else ROBOT_SIZES + [BIG]
    out = [f"robot:{s}:{a}" for s in sizes for a in ("visible", "all") if not (s == BIG and a == "visible")]
    classical = SHARED / "benchmarks" / "classical"
    if not quick and classical.is_dir():
        for d in sorted(p for p in classical.iterdir() if p.is_dir()):
            out += [f"classical:{p}" for p in sorted(d.glob("*.pddl")) if p.name != "domain.pddl"]
    return out


def table(rows: list[dict]) -> str:
    head = ["case", "states", "edges", "hazards", "ground s", "explore s", "states/s", "classify s",
            "total s", "wall s", "RSS MB", "nx s", "+nx MB", "frag/rob/res"]
    lines = [head]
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
    widths = [max(len(str(x)) for x in col) for col in zip(*lines)]
    return "\n".join("  ".join(str(x).rjust(wd) if i else str(x).ljust(wd) for i, (x, wd) in
                               enumerate(zip(line, widths))) for line in lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", help="run one case in this process and print its JSON")
    ap.add_argument("--quick", action="store_true", help="robot grids up to 20x20 only")
    ap.add_argument("--timeout", type=float, default=600, help="seconds per case")
    args = ap.parse_args()
    if args.case:
        print(json.dumps(run_case(args.case)))
        return
    rows = []
    for spec in specs(args.quick):
        print(f"running {spec} ...", file=sys.stderr, flush=True)
        try:
            proc = subprocess.run([sys.executable, __file__, "--case", spec], capture_output=True, text=True,
                                  timeout=args.timeout, cwd=ROOT)
            rows.append(json.loads(proc.stdout) if proc.returncode == 0 else
                        {"case": spec, "error": proc.stderr.strip().splitlines()[-1] if proc.stderr else "failed"})
        except subprocess.TimeoutExpired:
            rows.append({"case": spec, "error": f"timeout after {args.timeout:g} s"})
    print(table(rows))
    big = [r for r in rows if "error" not in r and r["states"] >= 100_000 and r["complete"]]
    if big:
        print("\n10^5-state target (< 10 s to classify 10^5 reachable states):")
    for b in big:
        print(f"  {b['case']}: {b['states']:,} states classified in {b['total_s']:.2f} s CPU "
              f"({b['total_wall_s']:.2f} s wall; ground {b['ground_s']:.2f} + explore {b['explore_s']:.2f} + "
              f"classify {b['classify_s']:.2f}), peak RSS {b['peak_rss_mb']:.0f} MB: "
              f"{'met' if b['total_s'] < 10 else 'MISSED'}")
    RESULTS.mkdir(parents=True, exist_ok=True)
    out = RESULTS / "analysis.json"
    out.write_text(json.dumps({"generated": time.strftime("%Y-%m-%dT%H:%M:%S"), "python": sys.version.split()[0],
                               "cpus": _cpus(), "state_limit": STATE_LIMIT, "cases": rows}, indent=1))
    print(f"\nwrote {out.relative_to(ROOT)}")


def _cpus() -> int:
    import os

    return len(os.sched_getaffinity(0))


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    main()
