"""Worlds sampled for any domain (``world_sampler.py``): the same parameters and seed give the
same files in any process; the constraints hold on every seed; a sampled world is a scenario
``afplan run`` plays; bad sampler keys are refused at their place, exit 2."""

from __future__ import annotations

import os
import subprocess
import sys
from collections import deque
from pathlib import Path

import pytest

from antifragile_pddl.authoring.scenario import read_scenario
from antifragile_pddl.experiments.experiment_file import read_experiment
from antifragile_pddl.experiments.spec import Placement, SampledWorld, Template
from antifragile_pddl.experiments.world_sampler import Base, generate

ROOT = Path(__file__).resolve().parents[2]
ZOO = ROOT / "tests/domains/zoo"
ROVER, ROVER_PROBLEM = ZOO / "sample_rover/domain.pddl", ZOO / "sample_rover/problem.pddl"
COURIER, COURIER_PROBLEM = ZOO / "hospital_courier/domain.pddl", ZOO / "hospital_courier/problem.pddl"
SITES = ["crater", "dune", "plain", "lander", "ridge", "vent", "mesa"]  # the rover's sites: a line

ROVER_WORLD = SampledWorld(ROVER_PROBLEM, (Template("(at ?s)", "site", 3),),
                           (Placement("soft", 1, "site", on_route="road"), Placement("soft", 1, "site")),
                           ("(at lander)",), hazard_probability=0.5, max_hazards=6)


def _files(path: Path) -> tuple[bytes, bytes]:
    return path.read_bytes(), path.with_suffix(".pddl").read_bytes()


def test_the_same_parameters_and_seed_give_the_same_files_in_any_process(tmp_path):
    a = generate(ROVER_WORLD, 3, ROVER, tmp_path / "a")
    assert a.name == "world-3.toml" and _files(a) == _files(generate(ROVER_WORLD, 3, ROVER, tmp_path / "b"))
    assert _files(a) != _files(generate(ROVER_WORLD, 4, ROVER, tmp_path / "a"))
    code = ("import sys; from pathlib import Path; sys.path.insert(0, sys.argv[1]); "
            "from test_world_sampler import ROVER, ROVER_WORLD; "
            "from antifragile_pddl.experiments.world_sampler import generate; "
            "generate(ROVER_WORLD, 3, ROVER, Path(sys.argv[2]))")
    for hash_seed in ("0", "777"):
        subprocess.run([sys.executable, "-c", code, str(Path(__file__).parent), str(tmp_path / hash_seed)],
                       env={**os.environ, "PYTHONHASHSEED": hash_seed}, check=True, timeout=60)
        assert _files(tmp_path / hash_seed / "world-3.toml") == _files(a)


def test_the_constraints_hold_on_every_seed():
    """Goals new each mission, never the start; placements off the start and the goals, never
    two on one object, on a mission's way when one has room (a line: the way is unique)."""
    base = Base(ROVER, ROVER_PROBLEM)
    on_way = 0
    for seed in range(40):
        d = base.draw(ROVER_WORLD, seed)
        ends = ["lander"] + [g[4:-1] for g in d.goals]
        assert d.start == ("(at lander)",) and len(set(ends)) == 4 and all(g.startswith("(at ") for g in d.goals)
        placed = [o for _, o, _ in d.placed]
        assert len(placed) == 2 and len(set(placed)) == 2 and not set(placed) & set(ends), seed
        way = {c for a, b in zip(ends, ends[1:]) for c in _between(a, b)} - set(ends)
        if way:
            assert placed[0] in way, (seed, d)
            on_way += 1
    assert on_way > 20


def test_connected_by_keeps_the_places_without_the_fact_connected():
    """The courier's ward hangs off the corridor: wet floors drawn with connected_by never cut
    the dry places apart (so some seeds need the corridor dry); without it they may."""
    links = {("dock", "lobby"), ("lobby", "store"), ("store", "pharmacy"), ("lobby", "corridor"),
             ("corridor", "pharmacy"), ("corridor", "ward")}
    places = {p for link in links for p in link}
    base = Base(COURIER, COURIER_PROBLEM)

    def world(**kw) -> SampledWorld:
        return SampledWorld(COURIER_PROBLEM, (Template("(at ?p)", "place", 1),),
                            (Placement("wet", 2, "place", avoid=("start",), **kw),), ("(at dock)",))

    kept, cut = world(connected_by="link"), world()
    assert all(_connected(places - {o for _, o, _ in base.draw(kept, s).placed}, links) for s in range(40))
    assert not all(_connected(places - {o for _, o, _ in base.draw(cut, s).placed}, links) for s in range(40))


def test_the_scenario_names_every_start_and_hides_what_is_not_known(tmp_path):
    params = SampledWorld(ROVER_PROBLEM, (Template("(at ?s)", "site", 2), Template("(have-sample crater)")),
                          (Placement("soft", 1, ("plain", "ridge")), Placement("shovel-out", 0, "site")),
                          Template("(at ?s)", "site"), active_from=2)
    path = generate(params, 5, ROVER, tmp_path)
    d = Base(ROVER, ROVER_PROBLEM).draw(params, 5)
    sc = read_scenario(path, ROVER)
    assert [str(m.goal) for m in sc.missions] == list(d.goals) and len(sc.missions) == 3
    assert [m.start for m in sc.missions] == ["start", "goal 1", "goal 2"]
    assert [str(a) for a in sc.waypoint("start").facts] == list(d.start)
    assert [str(a) for a in sc.world_facts] == [f"(soft {o})" for _, o, _ in d.placed]
    assert not any(a.predicate == "soft" for a in sc.problem.init)  # the agent does not know it
    assert {h.schema: h.active_from for h in sc.hazards} == {"sink": 2}
    assert str(next(a for a in sc.problem.init if a.predicate == "at")) == d.start[0]
    alone = generate(SampledWorld(ROVER_PROBLEM, (Template("(at ?s)", "site", 2),),
                                  (Placement("soft", 1, "site", known=True),), chain=False), 5, ROVER, tmp_path / "x")
    sc = read_scenario(alone, ROVER)
    assert [m.start for m in sc.missions] == ["start", "start"] and sc.world_facts == ()
    assert sum(a.predicate == "soft" for a in sc.problem.init) == 1  # known: in the problem


def test_a_sampled_world_is_a_scenario_afplan_run_plays(tmp_path):
    path = generate(ROVER_WORLD, 2, ROVER, tmp_path)
    run = subprocess.run([sys.executable, "-m", "antifragile_pddl.cli.main", "run", str(ROVER), "--scenario",
                          str(path), "--design", "antifragile"], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout + run.stderr
    assert run.stdout.count("mission") >= 3


def test_an_experiment_reads_a_sampled_family_and_its_first_world_is_checked():
    e = read_experiment(ROOT / "experiments/worlds-any-domain.toml")
    sampled = [s for s in e.scenarios if isinstance(s.world, SampledWorld)]
    assert sampled and all(s.missions == s.world.mission_count for s in sampled)


@pytest.mark.parametrize("fixture", ["sampler-unknown-predicate", "sampler-placement-does-not-fit"])
def test_bad_sampler_keys_exit_2_with_their_place_and_no_traceback(tmp_path, fixture):
    path = Path(__file__).parent / "bad" / f"{fixture}.toml"
    where = path.read_text().splitlines()[0].split()[2]  # "# expect: LINE:COL: ..."
    run = subprocess.run([sys.executable, "-m", "antifragile_pddl.cli.main", "batch", str(path), "-o",
                          str(tmp_path / "out")], capture_output=True, text=True, timeout=120)
    assert run.returncode == 2 and f"{path}:{where}" in run.stderr, run.stderr
    assert "Traceback" not in run.stderr
    assert not (tmp_path / "out").exists()


def _between(a: str, b: str) -> list[str]:
    i, j = SITES.index(a), SITES.index(b)
    return SITES[min(i, j) + 1:max(i, j)]


def _connected(nodes: set[str], links: set[tuple[str, str]]) -> bool:
    if not nodes:
        return True
    seen, todo = {min(nodes)}, deque([min(nodes)])
    while todo:
        c = todo.popleft()
        for a, b in links:
            for x, y in ((a, b), (b, a)):
                if x == c and y in nodes and y not in seen:
                    seen.add(y)
                    todo.append(y)
    return seen == nodes
