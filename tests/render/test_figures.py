"""The figures of a run, drawn from its trace for domains nobody here wrote the figures for.

Real runs of ``afplan run --figures`` (the drone of tests/domains/drone, the
warehouse, blocksworld from the shared benchmarks), the PNGs they write, and the
pure functions that decide what the figures show.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from antifragile_pddl.authoring.scenario import read_scenario
from antifragile_pddl.render.figures import fig3b_title, hazard_cell_labels, hazard_label, scene_of
from antifragile_pddl.render.layout import coordinate_cells, find_grid
from antifragile_pddl.render.timeline import marks, spans, timeline_title, visible_over_time

from conftest import BENCHMARKS, ROOT, afplan, read_trace, require_benchmarks

DRONE = ROOT / "tests/domains/drone"
WAREHOUSE = ROOT / "problems/warehouse/scenario.toml"
PNG = b"\x89PNG\r\n\x1a\n"
GRID_FIGURES = ["fig3a-planned-path.png", "fig3b-hazard-mode.png", "fig4-second-sequence.png"]


def _grid(scenario: str | Path):
    sc = read_scenario(scenario)
    return find_grid(sc.problem, sc.authored.domain)


def _run(tmp: Path, domain: str | Path, scenario: str | Path, *extra: str) -> tuple[list[dict], Path, str]:
    trace, figs = tmp / "trace.jsonl", tmp / "figs"
    r = afplan("run", str(domain), "--scenario", str(scenario), "--trace", str(trace),
               "--figures", str(figs), *extra)
    assert r.returncode in (0, 1), r.stderr  # 1: a mission failed -- the figures are drawn all the same
    return read_trace(trace), figs, r.stderr


@pytest.fixture(scope="module")
def drone_run(tmp_path_factory):
    return _run(tmp_path_factory.mktemp("drone"), DRONE / "domain.pddl", DRONE / "scenario.toml")


@pytest.fixture(scope="module")
def failed_drone_run(tmp_path_factory):
    # the fragile agent cannot get past the gust: missions fail
    return _run(tmp_path_factory.mktemp("fragile"), DRONE / "domain.pddl", DRONE / "scenario.toml",
                "--design", "visible-only")


def _assert_pngs(figs: Path, names: list[str], stderr: str) -> None:
    import matplotlib.image

    assert sorted(p.name for p in figs.iterdir()) == sorted(names)
    for name in names:
        path = figs / name
        data = path.read_bytes()
        assert data[:8] == PNG and len(data) > 15_000, name
        height, width = matplotlib.image.imread(path).shape[:2]
        assert 300 <= width <= 2500 and 300 <= height <= 2500, (name, width, height)
        assert f"wrote {path}" in stderr  # every file named on stderr


# ---------------------------------------------------------------- finding the grid


def test_the_drone_has_a_coordinate_grid_with_its_towers_blocked():
    g = _grid(DRONE / "scenario.toml")
    assert g.kind == "coordinates" and len(g.cells) == 16 and (g.width, g.height) == (4, 4)
    assert g.cells["c3_1"] == (3, 1) and g.position == ("at", 0)
    assert g.blocked == {"c1_1", "c2_1", "c1_2", "c2_2"}  # the cells the problem leaves not (free ...)
    assert g.fine is None  # no sub-cells: that is the robot's fine grid only


def test_the_robot_keeps_its_shelves_and_its_fine_grid():
    g = _grid(ROOT / "problems/robot/scenario.toml")
    assert g.kind == "coordinates" and g.fine == "fine-pos"
    assert g.blocked == {f"c{x}_{y}" for x in (1, 2, 3) for y in (2, 3)}


def test_the_warehouse_is_a_graph_of_its_roads_aisle_and_door():
    g = _grid(WAREHOUSE)
    assert g.kind == "graph" and g.position == ("at", 0) and not g.blocked
    places = {"bay", "n1", "n2", "dock", "c1", "c2", "c3", "c4", "c5", "west", "east"}
    assert set(g.cells) == places and len(set(g.cells.values())) == len(places)  # a point each
    assert ("door", "west", "east") in g.ways and ("aisle", "bay", "n1") in g.ways
    assert {r for r, _, _ in g.ways} == {"road", "aisle", "door"}


def test_blocksworld_has_no_grid():
    require_benchmarks()
    from antifragile_pddl.pddl.reader import read_domain, read_problem

    d = read_domain(BENCHMARKS / "classical/blocks/domain.pddl")
    assert find_grid(read_problem(BENCHMARKS / "classical/blocks/probBLOCKS-4-0.pddl", d), d) is None


def test_coordinate_names_must_make_a_map():
    from antifragile_pddl.pddl import model as m

    def problem(*names):
        return m.Problem("p", "d", objects=tuple(m.Typed(n, "place") for n in names))

    assert coordinate_cells(problem("x0y0", "x1y0", "x0y1", "x1y1")) == {
        "x0y0": (0, 0), "x1y0": (1, 0), "x0y1": (0, 1), "x1y1": (1, 1)}
    assert coordinate_cells(problem("p1_2", "p9_7", "p4_4", "p2_8")) == {}  # labels, too sparse for a map
    assert coordinate_cells(problem("c0_0", "c1_0", "c2_0", "c3_0")) == {}  # one line: not a grid


# ---------------------------------------------------------------- what the figures say


def test_hazard_places_come_from_the_hazard_source_and_the_world():
    sc = read_scenario(DRONE / "scenario.toml")
    scene, _, _ = scene_of([], sc)
    assert scene.hazard_predicates("gust") == {"windy"}  # not free, not at: the agent's own cell
    # known: the problem says so; not known: only the scenario's [world] does
    assert scene.known_places(None) == {("c0_2", "gust"): True, ("c2_0", "gust"): False}
    wh, _, _ = scene_of([], read_scenario(WAREHOUSE))
    assert wh.known_places(None) == {("c3", "skid"): True, ("c4", "skid"): False}


def test_titles_and_legends_use_the_domains_hazard_names():
    gust = {"hazard": "gust", "hazard_class": "turbulence", "mission": 1}
    assert hazard_label(gust) == "gust (class turbulence)"
    assert "gust" in fig3b_title(gust) and "oil" not in fig3b_title(gust).lower()
    unexplained = {"hazard": None, "hazard_class": None, "mission": 2}
    assert fig3b_title(unexplained, ["gust"]).endswith("an unexplained change (the domain declares gust), mission 2")
    assert hazard_cell_labels("skid", {"wet"}) == ("wet: source of skid (known at the start)",
                                                  "wet: source of skid (unknown at the start)")


def test_the_goal_marker_stays_at_the_goal_of_a_failed_mission(failed_drone_run):
    events, _, _ = failed_drone_run
    assert any(e["type"] == "mission_failed" and e["mission"] == 1 for e in events)
    scene, _, _ = scene_of(events, read_scenario(DRONE / "scenario.toml"))
    assert scene.goal_point(1) == (3, 3)  # (at c3_3)
    assert scene.executed(1)[-1] != (3, 3)  # where the drone gave up


def test_the_planned_path_follows_the_plan(drone_run):
    events, _, _ = drone_run
    scene, _, _ = scene_of(events, read_scenario(DRONE / "scenario.toml"))
    plan = next(i for i, e in enumerate(events) if e["type"] == "plan" and e["purpose"] == "mission")
    path = scene.planned(plan)
    assert path[0] == (0, 0) and path[-1] == (3, 3) and len(path) == len(events[plan]["actions"]) + 1


# ---------------------------------------------------------------- the files


def test_the_drone_gets_the_grid_figures_and_the_timeline(drone_run):
    events, figs, stderr = drone_run
    assert any(e["type"] == "hazard" and e["hazard"] == "gust" for e in events)
    _assert_pngs(figs, GRID_FIGURES + ["timeline.png"], stderr)


def test_a_failed_run_is_drawn_too(failed_drone_run):
    _, figs, stderr = failed_drone_run
    _assert_pngs(figs, GRID_FIGURES + ["timeline.png"], stderr)


def test_the_warehouse_figures_are_drawn(tmp_path):
    _, figs, stderr = _run(tmp_path, ROOT / "domains/warehouse/domain.pddl", WAREHOUSE)
    _assert_pngs(figs, GRID_FIGURES + ["timeline.png"], stderr)


def test_blocksworld_gets_the_timeline_only(tmp_path):
    bench = require_benchmarks() / "classical/blocks"
    text = (ROOT / "tests/scenarios/blocks/scenario.toml").read_text()
    scenario = tmp_path / "scenario.toml"  # wherever the shared folder is
    scenario.write_text(text.replace("../../../../shared/benchmarks/classical/blocks", str(bench)))
    _, figs, stderr = _run(tmp_path, bench / "domain.pddl", scenario)
    _assert_pngs(figs, ["timeline.png"], stderr)


def test_figures_are_drawn_without_the_agent_or_a_planner(drone_run, tmp_path):
    """Drawing reads the trace: with the agent and the planners unimportable it still works."""
    code = (
        "import sys\n"
        "for m in ('antifragile_pddl.agent.game', 'antifragile_pddl.agent.manager',"
        " 'antifragile_pddl.planning.solve', 'unified_planning'):\n"
        "    sys.modules[m] = None\n"
        "import json\n"
        "from antifragile_pddl.authoring.scenario import read_scenario\n"
        "from antifragile_pddl.render.figures import draw_figures\n"
        "events = [json.loads(line) for line in open(sys.argv[1]) if line.strip()]\n"
        "files = draw_figures(events, read_scenario(sys.argv[2]), sys.argv[3])\n"
        "print(' '.join(sorted(f.name for f in files)))\n")
    events, figs, _ = drone_run
    done = subprocess.run([sys.executable, "-c", code, str(figs.parent / "trace.jsonl"),
                           str(DRONE / "scenario.toml"), str(tmp_path)], capture_output=True, text=True,
                          cwd=ROOT, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == sorted(GRID_FIGURES + ["timeline.png"])


# ---------------------------------------------------------------- the timeline's content


def _trace() -> list[dict]:
    """A hand-made drone run: a gust, an escalation, hover-climb unlocked, a failed second try."""
    def step(i, cell):
        return {"type": "step", "mission": 1, "index": i, "action": "(fly x y)", "state": [f"(at {cell})"]}

    return [
        {"type": "run", "scenario": "s.toml", "seed": 1, "design": "antifragile", "strategy": "rejoin",
         "recommendation": "<now, all, robust>"},
        {"type": "mission", "number": 1, "name": "deliver", "attempt": 1, "goal": "(at c3_3)",
         "start": ["(at c0_0)"], "visible": ["fly"]},
        {"type": "plan", "mission": 1, "purpose": "mission", "actions": [], "note": ""},
        step(0, "c0_1"), step(1, "c0_2"), step(2, "c0_1"),
        {"type": "hazard", "mission": 1, "step": 2, "hazard": "gust", "hazard_class": "turbulence"},
        {"type": "escalation", "mission": 1, "step": 2, "hazard": "gust", "from": "resilient",
         "to": "robust", "reason": "again"},
        {"type": "plan", "mission": 1, "purpose": "empower", "actions": [], "note": ""},
        {"type": "visibility", "predicate": "visible-hover-climb", "on": True, "cause": "empowering",
         "reason": "executed (deploy-stabiliser)"},
        {"type": "visibility", "predicate": "visible-fly", "on": True, "cause": "manager", "reason": "left"},
        step(0, "c1_0"),
        {"type": "mission_failed", "mission": 1, "reason": "too many hazards"},
        {"type": "mission", "number": 1, "name": "deliver", "attempt": 2, "goal": "(at c3_3)",
         "start": ["(at c1_0)"], "visible": ["fly"]},
        step(0, "c2_0"),
        {"type": "goal_achieved", "mission": 1, "steps": 1, "cost": 1.0, "hazards": 0},
        {"type": "end", "achieved": 1, "missions": 1, "visible": ["fly"], "exit": 0, "elapsed_s": 0.1},
    ]


def test_the_timeline_marks_hazards_escalations_and_unlocks_at_their_step():
    authored = read_scenario(DRONE / "scenario.toml").authored
    got = [(mk.time, mk.kind, mk.label) for mk in marks(_trace(), authored)]
    # fly made visible again is no unlock: only a hidden action made visible is
    assert got == [(3, "hazard", "gust"), (3, "escalation", "resilient -> robust"), (3, "replan", "empower"),
                   (3, "unlock", "hover-climb")]


def test_the_timeline_spans_and_costs_each_attempt():
    got = [(s.mission, s.attempt, s.start, s.end, s.achieved, s.cost) for s in spans(_trace(), {(1, 1): 4.0})]
    assert got == [(1, 1, 0, 4, False, 4.0), (1, 2, 4, 5, True, 1.0)]


def test_the_visible_set_over_time_is_the_visibility_events_only():
    authored = read_scenario(DRONE / "scenario.toml").authored
    vis = visible_over_time(_trace(), authored)
    # hover-climb stays visible in the second attempt: no visibility event switched it off,
    # whatever the second mission event lists
    assert vis == {"fly": [(0, 5)], "hover-climb": [(3, 5)]}
    off = _trace()
    off.insert(12, {"type": "visibility", "predicate": "visible-hover-climb", "on": False, "cause": "manager",
                    "reason": "D=current: the mission is over"})
    assert visible_over_time(off, authored) == {"fly": [(0, 5)], "hover-climb": [(3, 4)]}
    assert timeline_title(_trace(), authored) == "drone: 1/1 missions achieved; hazards met: gust (turbulence) x1"
