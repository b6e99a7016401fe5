#!/usr/bin/env python3
"""Replanning with learned hazards: ground once, or a fresh planner call each time.

A learned hazard is bound to its trigger's arguments (``(move ?from ?to ?d)`` slips from
?from), so avoiding it is a guard on ground steps.  The agent's fast path searches the task
grounded once with such guards in process (``planning/search.py``'s ``StepGuard``); before,
every plan that avoided a learned hazard was a fresh unified-planning call.  This plays the
same ``afplan run --hazards learn`` games both ways -- the second with the step guards
switched off (toolkit/internals.py: the Planner grounds no trigger-bound hazard, so each
such plan is a fresh call) -- and reports the game time, the planner time, the plans by
route and the ratios fresh / guarded, measured in the same run.
Every plan is validated either way; the missions achieved and their cost are reported side
by side (optimal plans of equal cost may differ in their steps).

    .venv/bin/python bench/learned_replan.py [--worlds 5x5,6x6]   # writes bench/results/learned_replan.json
"""

from __future__ import annotations

import collections
import sys
import tempfile
import time
from pathlib import Path

from toolkit import internals
from toolkit.cli import Benchmark, run
from toolkit.paths import ROBOT_DOMAIN as DOMAIN

from antifragile_pddl.agent import designs
from antifragile_pddl.agent.game import load, options_for, run_game
from antifragile_pddl.experiments.results_dir import cpu_model
from antifragile_pddl.experiments.spec import WorldParams
from antifragile_pddl.experiments.worlds import generate
from antifragile_pddl.planning.solve import PlanRequest

WORLDS = {"5x5": (WorldParams(width=5, height=5, oil=1, ice=1, sand=1, missions=3), 5001),
          "6x6": (WorldParams(width=6, height=6, oil=1, ice=1, sand=1, missions=4), 9003)}


def options(parser) -> None:
    parser.add_argument("--worlds", default=",".join(WORLDS), help=f"comma-separated, of {', '.join(WORLDS)}")


def play(scenario_path: Path) -> dict:
    scenario = load(str(DOMAIN), str(scenario_path))
    options = options_for(scenario, designs.ANTIFRAGILE, hazards="learn")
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


def measure_all(run) -> None:
    rows = []
    with tempfile.TemporaryDirectory() as d:
        for name in run.args.worlds.split(","):
            params, seed = WORLDS[name]
            path = generate(params, seed, DOMAIN, Path(d))
            guarded = play(path)
            with internals.learned_hazards_fresh():
                fresh = play(path)
            rows.append({"world": f"{name} (seed {seed})", "step_guards": guarded, "fresh_calls": fresh,
                         "game_ratio": round(fresh["game_s"] / guarded["game_s"], 1),
                         "planner_ratio": round(fresh["planner_s"] / max(guarded["planner_s"], 1e-6), 1)})
            run.result.update(cpu=cpu_model(), rows=rows)
            run.checkpoint()


def report(r: dict) -> None:
    print(f"{'world':<16} {'guards: game s':>15} {'planner s':>10} {'fresh: game s':>14} {'planner s':>10} "
          f"{'game x':>7} {'planner x':>10}  missions / cost (guards | fresh)")
    for x in r["rows"]:
        g, f = x["step_guards"], x["fresh_calls"]
        print(f"{x['world']:<16} {g['game_s']:>15.2f} {g['planner_s']:>10.2f} {f['game_s']:>14.2f} "
              f"{f['planner_s']:>10.2f} {x['game_ratio']:>7} {x['planner_ratio']:>10}  "
              f"{g['achieved']}/{g['missions']} {g['cost']:g} | {f['achieved']}/{f['missions']} {f['cost']:g}")


BENCHMARK = Benchmark("learned_replan", __doc__, measure_all, report, options, quick={"worlds": "5x5"})

if __name__ == "__main__":
    sys.exit(run(BENCHMARK, __file__))
