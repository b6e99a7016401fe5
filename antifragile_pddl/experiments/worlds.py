"""Seeded robot worlds for ``domains/robot/domain.pddl``: scenarios nobody wrote by hand.

``generate(params, seed, domain, out_dir)`` writes ``world-<seed>.pddl`` (the problem)
and ``world-<seed>.toml`` (the scenario) and returns the scenario's path.  The world,
drawn with ``random.Random(seed)`` alone, so that the same parameters and seed give
byte-identical files:

- a ``width`` x ``height`` grid; about ``blocked`` of its cells are shelves, chosen so
  that the free cells stay connected (4-neighbour): every free cell can be reached;
- a dock (the robot's start, waypoint ``dock``) and one goal per mission, ``(at <cell>)``,
  at free cells far apart (each the farthest, by path, from the dock and the goals
  before it, give or take a little chance); mission 1 starts at the dock, mission k at
  goal k-1 (waypoint ``goal k-1``), so a failed mission does not strand the next one;
- ``oil``, ``ice`` and ``sand`` spills of one to three adjacent free cells each, none on
  the dock or a goal, each started on a shortest route between two consecutive mission
  ends when one has room (a spill nobody crosses measures nothing), as many as fit;
  the agent does not know them (``[world] facts``) and its camera sees them near it,
  as in ``problems/robot/scenario.toml``;
- a ``[[hazard]]`` for each surface present (``oil-slip``, ``ice-slip``, ``sand-slip``),
  active from mission ``active_from``, striking with ``hazard_probability``; the default
  <W, D, M> is the case study's <now, all, robust>, the strategy ``rejoin``.

The drawing is ``world_graphs.py``'s, which the worlds of any domain (``world_sampler.py``)
are drawn with too.  Files are written only when missing or different, each through a temporary name and
``os.replace``, so that workers generating the same world at once are safe.  The
scenario names no domain: run it with the robot domain (``afplan run
domains/robot/domain.pddl --scenario world-<seed>.toml``).
"""

from __future__ import annotations

import random
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from ..authoring.robot_grid import DELTA, DIRS, SURFACES, GridMap, cell, problem
from ..pddl import model as m
from ..pddl.reader import read_domain
from ..pddl.writer import write_problem
from .spec import SampledWorld, ScenarioSource, WorldParams
from .world_graphs import far_node, grow_patch, remove_keeping_connected, shortest_path
from .world_sampler import write_if_changed

Cell = tuple[int, int]
HAZARDS = {s: f"{s}-slip" for s in SURFACES}  # the hazard schema of each surface
_SYMBOL = {"oil": "o", "ice": "i", "sand": "a"}


@dataclass(frozen=True)
class World:
    """A generated world, before it is written."""

    grid: GridMap
    dock: Cell
    dock_facing: str
    goals: tuple[Cell, ...]
    goal_facing: tuple[str, ...]  # the heading of each goal's waypoint (the next mission's start)
    spills: tuple[tuple[str, tuple[Cell, ...]], ...]  # (surface, cells), in the order drawn


def build(params: WorldParams, seed: int) -> World:
    """The world of ``params`` and ``seed`` (nothing written)."""
    rng = random.Random(seed)
    w, h = params.width, params.height
    cells = [(x, y) for y in range(h) for x in range(w)]
    free = set(cells)
    order = list(cells)
    rng.shuffle(order)
    # the dock and a goal per mission need free cells
    blocked = remove_keeping_connected(order, free, round(params.blocked * w * h), params.missions + 1, _neighbours)
    dock = rng.choice(sorted(free))
    ends = [dock]
    for _ in range(params.missions):
        ends.append(far_node(free, ends, rng, _neighbours))
    route: list[Cell] = []  # the cells strictly between consecutive mission ends, in route order
    for a, b in zip(ends, ends[1:]):
        route += [c for c in shortest_path(free, a, b, _neighbours)[1:-1] if c not in route]
    spills = []
    taken = set(ends)
    kinds = ["oil"] * params.oil + ["ice"] * params.ice + ["sand"] * params.sand
    for kind in kinds:
        room = sorted(free - taken)
        if not room:
            break
        on_route = [c for c in route if c not in taken]
        start = rng.choice(on_route) if on_route else rng.choice(room)
        spills.append((kind, grow_patch(start, free, taken, rng.randint(1, 3), rng, _neighbours)))
    surfaces = {s: frozenset(c for k, p in spills if k == s for c in p) for s in SURFACES}
    grid = GridMap(w, h, frozenset(blocked), surfaces)
    return World(grid, dock, rng.choice(DIRS), tuple(ends[1:]),
                 tuple(rng.choice(DIRS) for _ in ends[1:]), tuple(spills))


def generate(params: WorldParams, seed: int, domain: Path, out_dir: Path) -> Path:
    """Write the world of ``params`` and ``seed`` into ``out_dir``; the scenario's path."""
    world = build(params, seed)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    name = world_name(seed)
    write_if_changed(out_dir / f"{name}.pddl", problem_text(world, params, seed, domain))
    toml = out_dir / f"{name}.toml"
    write_if_changed(toml, scenario_text(world, params, seed))
    return toml


def scenario_path(source: ScenarioSource, world: int, out_dir: Path, write: bool = True) -> Path:
    """The scenario of world ``world`` of a family: its file, or the generated world -- a
    robot world, or a sampled world of any domain (``world_sampler.py``) -- of seed
    ``world_seed + world`` written under ``out_dir / <family>`` (with ``write``
    false, only where it is written: what a record's replay command names)."""
    if source.file is not None:
        return Path(source.file)
    if source.problem is not None:
        return Path(source.problem)
    if source.world is None:
        raise ValueError(f"scenario family '{source.name}' has neither a file nor world parameters")
    seed, where = source.world_seed + world, Path(out_dir) / source.name
    if not write:
        return where / f"{world_name(seed)}.toml"
    if isinstance(source.world, SampledWorld):
        from .world_sampler import generate as sample

        return sample(source.world, seed, source.domain, where)
    return generate(source.world, seed, source.domain, where)


def world_name(seed: int) -> str:
    """The stem of a generated world's files."""
    return f"world-{seed}"


# ---------------------------------------------------------------- the files


def problem_text(world: World, params: WorldParams, seed: int, domain: Path) -> str:
    goal = m.Atom("at", (cell(*world.goals[0]),)) if world.goals else m.TRUE
    p = problem(f"world-{seed}", world.grid, world.dock, world.dock_facing, goal)
    return (f"; A generated robot world (afplan experiments, worlds.generate): seed {seed}\n"
            f"; {_describe(params)}\n" + write_problem(p, _domain(str(Path(domain).resolve()))))


def scenario_text(world: World, params: WorldParams, seed: int) -> str:
    out = [f"# A generated robot world (afplan experiments, worlds.generate): seed {seed},",
           f"# {_describe(params)}.",
           f"# Run it with the robot domain: afplan run domains/robot/domain.pddl --scenario world-{seed}.toml",
           "#"]
    out += [f"#   {line}" for line in _map(world)]
    out += ["#   D: the dock; 1, 2, ...: the goals of missions 1, 2, ... (* from 10 on);",
            "#   o, i, a: oil, ice, sand (unknown to the agent); #: shelves",
            f'problem = "world-{seed}.pddl"',
            f"seed = {seed}",
            'strategy = "rejoin"',
            "",
            "[recommendation]",
            'when = "now"',
            'duration = "all"',
            'mode = "robust"',
            ""]
    out += _waypoint("dock", world.dock, world.dock_facing)
    for k, (g, facing) in enumerate(zip(world.goals[:-1], world.goal_facing), 1):
        out += _waypoint(f"goal {k}", g, facing)
    for k, g in enumerate(world.goals, 1):
        out += ["[[mission]]", f'name = "mission {k}: to {cell(*g)}"', f'goal = "(at {cell(*g)})"',
                f'start = "{"dock" if k == 1 else f"goal {k - 1}"}"', ""]
    facts = [f"({kind} {cell(*c)})" for kind, patch in world.spills for c in patch]
    if params.max_hazards != WorldParams.max_hazards:  # the default: written as before
        out += ["[agent]", f"max_hazards = {params.max_hazards}", ""]
    out += ["[world]", "facts = [" + ", ".join(f'"{f}"' for f in facts) + "]", "",
            "[environment]",
            f"hazard_probability = {float(params.hazard_probability)!r}",
            'camera = ["oil", "ice", "sand"]',
            'camera_near = "adj"']
    for kind in SURFACES:
        if any(k == kind for k, _ in world.spills):
            out += ["", "[[hazard]]", f'schema = "{HAZARDS[kind]}"', f"active_from = {params.active_from}"]
    return "\n".join(out) + "\n"


def _describe(p: WorldParams) -> str:
    return (f"{p.width}x{p.height}, blocked {p.blocked}, oil {p.oil}, ice {p.ice}, sand {p.sand}, "
            f"hazards from mission {p.active_from} (probability {p.hazard_probability}), {p.missions} missions")


def _waypoint(name: str, c: Cell, facing: str) -> list[str]:
    return ["[[waypoint]]", f'name = "{name}"',
            f'state = ["(at {cell(*c)})", "(facing {facing})", "(fine-pos mid)"]', ""]


def _map(world: World) -> list[str]:
    g = world.grid
    marks = {world.dock: "D"}
    for kind, patch in world.spills:
        marks.update({c: _SYMBOL[kind] for c in patch})
    for k, c in enumerate(world.goals, 1):
        marks[c] = str(k) if k < 10 else "*"
    rows = []
    for y in range(g.height - 1, -1, -1):
        row = ["#" if (x, y) in g.blocked else marks.get((x, y), ".") for x in range(g.width)]
        rows.append(f"y={y:<3}" + "  ".join(row))
    return rows


@lru_cache(maxsize=8)
def _domain(path: str) -> m.Domain:
    return read_domain(path)


# ---------------------------------------------------------------- the grid


def _neighbours(c: Cell) -> list[Cell]:
    return [(c[0] + dx, c[1] + dy) for dx, dy in (DELTA[d] for d in DIRS)]
