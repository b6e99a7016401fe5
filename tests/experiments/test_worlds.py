"""Generated robot worlds: the same parameters and seed give the same files; the worlds
are what the docstring promises (connected free cells, spills of one to three cells off
the dock and goals, goals far apart); every mission can be achieved; writing is safe
when workers generate the same world at once."""

from __future__ import annotations

import threading
from collections import deque
from pathlib import Path

import pytest

from antifragile_pddl.agent.planner import Planner
from antifragile_pddl.authoring.robot_grid import cell
from antifragile_pddl.authoring.scenario import read_scenario
from antifragile_pddl.experiments.spec import ScenarioSource, WorldParams
from antifragile_pddl.experiments.worlds import build, generate, scenario_path
from antifragile_pddl.pddl import model as m
from antifragile_pddl.planning.results import PlanStatus
from antifragile_pddl.planning.solve import PlanRequest

ROOT = Path(__file__).resolve().parents[2]  # not from conftest: tests/experiments has its own

ROBOT = ROOT / "domains/robot/domain.pddl"
PARAMS = WorldParams(width=7, height=6, blocked=0.2, oil=2, ice=1, sand=1, active_from=2, missions=4,
                     hazard_probability=0.75)


def test_the_same_params_and_seed_give_byte_identical_files_anywhere(tmp_path):
    a = generate(PARAMS, 42, ROBOT, tmp_path / "a")
    b = generate(PARAMS, 42, ROBOT, tmp_path / "elsewhere" / "b")
    assert a.name == "world-42.toml" and a.with_suffix(".pddl").is_file()
    for suffix in (".toml", ".pddl"):
        assert a.with_suffix(suffix).read_bytes() == b.with_suffix(suffix).read_bytes()
    other = generate(PARAMS, 43, ROBOT, tmp_path / "a")
    assert other.read_bytes() != a.read_bytes()
    bigger = generate(WorldParams(width=8, height=6, blocked=0.2, oil=2, ice=1, sand=1, active_from=2, missions=4),
                      42, ROBOT, tmp_path / "c")
    assert bigger.with_suffix(".pddl").read_bytes() != a.with_suffix(".pddl").read_bytes()


def test_an_unchanged_world_is_not_written_again_and_a_changed_one_is_replaced(tmp_path):
    path = generate(PARAMS, 5, ROBOT, tmp_path)
    inode = path.stat().st_ino
    assert generate(PARAMS, 5, ROBOT, tmp_path) == path and path.stat().st_ino == inode
    path.write_text("# tampered\n")
    generate(PARAMS, 5, ROBOT, tmp_path)
    assert path.stat().st_ino != inode and path.read_text().startswith("# A generated robot world")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["world-5.pddl", "world-5.toml"]


def test_workers_generating_the_same_world_at_once_leave_one_whole_copy(tmp_path):
    errors, paths = [], []

    def work():
        try:
            for seed in range(3):
                paths.append(generate(PARAMS, seed, ROBOT, tmp_path))
        except Exception as e:  # pragma: no cover - reported below
            errors.append(e)

    threads = [threading.Thread(target=work) for _ in range(6)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    reference = tmp_path / "ref"
    for seed in range(3):
        one = generate(PARAMS, seed, ROBOT, reference)
        assert (tmp_path / one.name).read_bytes() == one.read_bytes()
    assert sorted(p.name for p in tmp_path.iterdir() if p.is_file()) == [
        f"world-{s}.{x}" for s in range(3) for x in ("pddl", "toml")]  # no temporary file left


@pytest.mark.parametrize("params", [PARAMS, WorldParams(), WorldParams(width=10, height=4, blocked=0.6, oil=6,
                                                                       ice=3, sand=3, missions=6),
                                    WorldParams(width=3, height=3, blocked=0.0, oil=0, missions=1)],
                         ids=["7x6", "default", "crowded", "tiny"])
def test_worlds_are_what_the_docstring_promises(params):
    for seed in range(25):
        w = build(params, seed)
        cells = {(x, y) for x in range(params.width) for y in range(params.height)}
        free = cells - w.grid.blocked
        assert _connected(free), seed
        target = round(params.blocked * len(cells))
        assert len(w.grid.blocked) <= target and len(free) >= params.missions + 1
        if params.blocked <= 0.2:
            assert len(w.grid.blocked) >= target - 2, (seed, len(w.grid.blocked), target)
        ends = [w.dock, *w.goals]
        assert len(w.goals) == params.missions and len(set(ends)) == len(ends) and set(ends) <= free
        spilled = set()
        for kind, patch in w.spills:
            assert 1 <= len(patch) <= 3 and set(patch) <= free and not set(patch) & set(ends)
            assert _connected(set(patch)), (seed, patch)
            assert not set(patch) & spilled
            spilled |= set(patch)
        wanted = {"oil": params.oil, "ice": params.ice, "sand": params.sand}
        for kind, n in wanted.items():
            assert sum(k == kind for k, _ in w.spills) <= n
        if len(free) - len(ends) >= 3 * (params.oil + params.ice + params.sand):
            assert [k for k, _ in w.spills] == [k for k, n in wanted.items() for _ in range(n)]


def test_goals_are_far_apart():
    """Each goal is among the three farthest free cells from the dock and the goals before it."""
    for seed in range(10):
        w = build(PARAMS, seed)
        free = {(x, y) for x in range(PARAMS.width) for y in range(PARAMS.height)} - w.grid.blocked
        chosen = [w.dock]
        for g in w.goals:
            nearest = {c: min(_distances(free, p)[c] for p in chosen) for c in free if c not in chosen}
            ranked = sorted(set(nearest.values()), reverse=True)
            assert nearest[g] >= ranked[min(2, len(ranked) - 1)], (seed, g)
            chosen.append(g)


def test_the_scenario_says_what_the_world_is(tmp_path):
    path = generate(PARAMS, 11, ROBOT, tmp_path)
    w = build(PARAMS, 11)
    sc = read_scenario(path, ROBOT)
    assert [x.goal for x in sc.missions] == [m.Atom("at", (cell(*g),)) for g in w.goals]
    assert [x.start for x in sc.missions] == ["dock"] + [f"goal {k}" for k in range(1, PARAMS.missions)]
    assert sc.waypoint("dock").facts[0] == m.Atom("at", (cell(*w.dock),))
    assert set(sc.world_facts) == {m.Atom(k, (cell(*c),)) for k, patch in w.spills for c in patch}
    assert not any(a.predicate in ("oil", "ice", "sand") for a in sc.problem.init)  # unknown to the agent
    assert {h.schema: h.active_from for h in sc.hazards} == {"oil-slip": 2, "ice-slip": 2, "sand-slip": 2}
    assert sc.environment.hazard_probability == 0.75 and sc.environment.camera == ("oil", "ice", "sand")
    assert sc.environment.camera_near == "adj" and sc.seed == 11
    free = {a.args[0] for a in sc.problem.init if a.predicate == "free"}
    assert free == {cell(*c) for c in set(w.grid.cells()) - w.grid.blocked}


@pytest.mark.parametrize("seed", range(4))
def test_every_mission_can_be_achieved_with_the_whole_action_set(tmp_path, seed):
    sc = read_scenario(generate(PARAMS, seed, ROBOT, tmp_path), ROBOT)
    planner = Planner.for_scenario(sc.authored, sc.problem, PlanRequest(config="optimal"))
    for mission in sc.missions:
        start = sc.start_state(mission, sc.true_state())
        found = planner.with_every_action(sc.authored, sc.problem, start, mission.goal)
        assert found.status is PlanStatus.SOLVED, (seed, mission.name, found.status)


def test_scenario_path_is_the_file_or_the_world_of_seed_world_seed_plus_index(tmp_path):
    case = ROOT / "problems/robot/scenario.toml"
    assert scenario_path(ScenarioSource("case", ROBOT, file=case), 0, tmp_path) == case
    family = ScenarioSource("grid", ROBOT, world=PARAMS, count=3, world_seed=100)
    path = scenario_path(family, 2, tmp_path)
    assert path == tmp_path / "grid" / "world-102.toml"
    assert path.read_bytes() == generate(PARAMS, 102, ROBOT, tmp_path / "again").read_bytes()
    assert not list(tmp_path.glob("*.toml"))  # nothing written for a scenario file


def _distances(free, start):
    dist, todo = {start: 0}, deque([start])
    while todo:
        x, y = todo.popleft()
        for n in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
            if n in free and n not in dist:
                dist[n] = dist[(x, y)] + 1
                todo.append(n)
    return dist


def _connected(cells) -> bool:
    return not cells or len(_distances(set(cells), min(cells))) == len(cells)
