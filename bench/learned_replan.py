#!/usr/bin/env python3
"""Replanning with learned hazards: ground once, or a fresh planner call each time.

A learned hazard is bound to its trigger's arguments (``(move ?from ?to ?d)`` slips from
?from), so avoiding it is a guard on ground steps.  The agent's fast path searches the task
grounded once with such guards in process (``planning/search.py``'s ``StepGuard``); before,
every plan that avoided a learned hazard was a fresh unified-planning call.  This plays the
same ``afplan run --hazards learn`` games both ways -- the second with the step guards
switched off (``Planner._trigger_sources`` answering None: a fresh call) -- and reports the
game time, the planner time, the plans by route and the ratios, measured in the same run.
Every plan is validated either way; the missions achieved and their cost are reported side
by side (optimal plans of equal cost may differ in their steps).

    .venv/bin/python bench/learned_replan.py        # writes bench/results/learned_replan.json
"""

from __future__ import annotations

import collections
import json
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from antifragile_pddl.agent import planner as planner_module  # noqa: E402
from antifragile_pddl.agent.design import Design  # noqa: E402
from antifragile_pddl.agent.episode import load, options_for, run_game  # noqa: E402
from antifragile_pddl.experiments.results import cpu_model  # noqa: E402
from antifragile_pddl.experiments.spec import WorldParams  # noqa: E402
from antifragile_pddl.experiments.worlds import generate  # noqa: E402
from antifragile_pddl.planning.solve import PlanRequest  # noqa: E402

DOMAIN = ROOT / "domains/robot/domain.pddl"
WORLDS = [("5x5", WorldParams(width=5, height=5, oil=1, ice=1, sand=1, missions=3), 5001),
          ("6x6", WorldParams(width=6, height=6, oil=1, ice=1, sand=1, missions=4), 9003)]
OUT = ROOT / "bench/results/learned_replan.json"


def play(scenario_path: Path) -> dict:
    scenario = load(str(DOMAIN), str(scenario_path))
    options = options_for(scenario, Design.ANTIFRAGILE, hazards="learn")
    start = time.perf_counter()
    result = run_game(scenario, options, PlanRequest(config="optimal"), seed=1)
    seconds = time.perf_counter() - start
    routes = collections.Counter(e.get("route") for e in result.trace.events if e["type"] == "plan")
    planner_s = sum(e.get("planner_s") or 0.0 for e in result.trace.events if e["type"] in ("plan", "contingencies"))
    missions = result.summary.missions
    return {"game_s": round(seconds, 3), "planner_s": round(planner_s, 3), "plans_by_route": dict(routes),
            "achieved": sum(o.achieved for o in missions), "missions": len(missions),
            "cost": float(sum(o.cost for o in missions)),
            "hazards": sum(1 for e in result.trace.events if e["type"] == "hazard")}


def main() -> int:
    rows = []
    with tempfile.TemporaryDirectory() as d:
        for name, params, seed in WORLDS:
            path = generate(params, seed, DOMAIN, Path(d))
            guarded = play(path)
            original = planner_module.Planner._trigger_sources
            planner_module.Planner._trigger_sources = lambda self, h, state: None  # every such plan fresh
            try:
                fresh = play(path)
            finally:
                planner_module.Planner._trigger_sources = original
            rows.append({"world": f"{name} (seed {seed})", "step_guards": guarded, "fresh_calls": fresh,
                         "game_ratio": round(fresh["game_s"] / guarded["game_s"], 1),
                         "planner_ratio": round(fresh["planner_s"] / max(guarded["planner_s"], 1e-6), 1)})
    print(f"{'world':<16} {'guards: game s':>15} {'planner s':>10} {'fresh: game s':>14} {'planner s':>10} "
          f"{'game x':>7} {'planner x':>10}  missions / cost (guards | fresh)")
    for r in rows:
        g, f = r["step_guards"], r["fresh_calls"]
        print(f"{r['world']:<16} {g['game_s']:>15.2f} {g['planner_s']:>10.2f} {f['game_s']:>14.2f} "
              f"{f['planner_s']:>10.2f} {r['game_ratio']:>7} {r['planner_ratio']:>10}  "
              f"{g['achieved']}/{g['missions']} {g['cost']:g} | {f['achieved']}/{f['missions']} {f['cost']:g}")
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps({"cpu": cpu_model(), "rows": rows}, indent=1) + "\n")
    print(f"wrote {OUT.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
