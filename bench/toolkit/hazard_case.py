"""The replan after a hazard that bench/replan.py, crossover.py and grounding.py measure.

The robot has slid off its plan: it is displaced, off-centre on the edge of a cell, the oil
the camera saw is known, the slippery class is avoided, every action is visible after
empowering, the mode is robust, the configuration optimal.

- ``case``: the case study (problems/robot): (move c1_1 c2_1 east) on the oil slid the
  robot south into c1_0, on its north edge, facing east; the spill around it known;
- ``WxH``: a grid of the experiments' world generator (toolkit.grids), its oil known; the
  robot, on a shortest route from the dock to the goal, slid at right angles to its
  heading off the route's middle cell (oily too) into a free neighbour.
"""

from __future__ import annotations

from antifragile_pddl.agent.knowledge import Knowledge
from antifragile_pddl.authoring import robot_grid as rg
from antifragile_pddl.authoring.policy import Mode
from antifragile_pddl.pddl import model as m

from . import grids
from .paths import ROBOT_DOMAIN

CASE = "case"
POSITION = {"at", "facing", "fine-pos"}
LANDING = {"north": "s", "south": "n", "east": "w", "west": "e"}  # the edge a slide lands on


def case_study() -> tuple:
    """(authored, problem, known oil, displaced (cell, heading, offset), goal cell, info)."""
    from antifragile_pddl.agent.game import load

    scenario = load(str(ROBOT_DOMAIN), None)
    seen = [m.Atom("oil", (c,)) for c in ("c1_0", "c1_1", "c2_0", "c2_1", "c3_0", "c3_1")]
    info = {"cells": 30, "displaced": "c1_1 -> c1_0 (slid south), facing east, fine-pos n",
            "goal": "c4_0", "known oil": len(seen)}
    return scenario.authored, scenario.problem, seen, ("c1_0", "east", "n"), "c4_0", info


def grid_case(name: str, seed: int) -> tuple:
    """As ``case_study``, on the grid ``name`` of ``seed``."""
    from antifragile_pddl.authoring.declarations import read_authored

    world = grids.world(name, seed)
    path = grids.route(world)
    mid = path[len(path) // 2]
    heading = grids.heading(mid, path[len(path) // 2 + 1])
    back = tuple(-x for x in rg.DELTA[heading])
    for d in rg.DIRS:  # slide at right angles to the heading, into a free neighbour
        n = (mid[0] + rg.DELTA[d][0], mid[1] + rg.DELTA[d][1])
        if d != heading and rg.DELTA[d] != back and world.grid.free(n):
            break
    else:
        raise RuntimeError(f"{name}: no free cell beside {mid}")
    oil = sorted(grids.oil(world) | {mid})
    seen = [m.Atom("oil", (rg.cell(*c),)) for c in oil]
    goal = rg.cell(*world.goals[0])
    w, h = grids.size(name)
    info = {"cells": w * h, "blocked": len(world.grid.blocked), "seed": seed, "start": rg.cell(*world.dock),
            "goal": goal, "shortest_path_moves": len(path) - 1,
            "displaced": f"{rg.cell(*mid)} -> {rg.cell(*n)} (slid {d}), facing {heading}, fine-pos {LANDING[d]}",
            "known oil": len(seen)}
    problem = grids.problem(f"replan-{name}", world)
    return read_authored(ROBOT_DOMAIN), problem, seen, (rg.cell(*n), heading, LANDING[d]), goal, info


def build_case(name: str, seed: int) -> dict:
    """The replan of ``name`` (``case`` or ``WxH``): knowledge, displaced state, goal, mode."""
    authored, problem, seen, (at, heading, offset), goal, info = (
        case_study() if name == CASE else grid_case(name, seed))
    static = [a for a in problem.init if a.predicate not in POSITION]
    state = frozenset(static + seen + [m.Atom("at", (at,)), m.Atom("facing", (heading,)),
                                       m.Atom("fine-pos", (offset,)), m.Atom("fine-sensors-on")])
    knowledge = Knowledge.initial(authored, problem, state, frozenset(authored.visibility_predicates))
    for h in authored.hazards:  # the slippery class, as the agent learns it
        knowledge = knowledge.plan_around(h.name)
    return {"name": name, "authored": authored, "problem": problem, "knowledge": knowledge,
            "state": state, "goal": m.Atom("at", (goal,)), "mode": Mode.ROBUST, "info": info}


def new_planner(case: dict, route, config: str = "optimal"):
    from antifragile_pddl.agent.planner import Planner
    from antifragile_pddl.planning.solve import PlanRequest

    return Planner.for_scenario(case["authored"], case["problem"], PlanRequest(config=config, route=route))


def replan(planner, case: dict):
    return planner.plan(case["knowledge"], case["state"], case["goal"], case["mode"])


def planned_info(p) -> dict:
    """What a Planned answer says of itself, for the results."""
    return {"engine": p.engine, "route": p.route, "guarantee": p.guarantee.value if p.guarantee else None,
            "plan_length": len(p.plan) if p.plan is not None else None,
            "cost": p.plan.cost if p.plan is not None else None, "planner_s": p.planner_s,
            "failure": p.failure}
