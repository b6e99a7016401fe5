"""Sweeps: scenario keys as axes, crossed or listed; each point in the job id and the record;
the episode plays (and its replay names) the scenario with those keys overridden."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest
from batch_support import env  # noqa: F401  (a fixture)
from batch_support import CASE_STUDY, DOMAIN, batch
from test_batch_replay import assert_replays

from antifragile_pddl.authoring.scenario import read_scenario
from antifragile_pddl.experiments.experiment_file import read_experiment
from antifragile_pddl.experiments.spec import jobs
from antifragile_pddl.experiments.variants import dump_toml, scenario_of

ROOT = Path(__file__).resolve().parents[2]
ROVER = ROOT / "tests/domains/zoo/sample_rover"


def _experiment(tmp_path: Path, sweep: str) -> Path:
    path = tmp_path / "sweep.toml"
    path.write_text(f"""
seeds = [1]
designs = ["antifragile"]
{sweep}
[[scenario]]
name = "case-study"
file = "{CASE_STUDY}"
[[scenario]]
name = "grid"
domain = "{DOMAIN}"
world = {{ width = 4, height = 4, missions = 2 }}
""")
    return path


def test_crossed_values_make_every_point_and_listed_points_only_those(tmp_path):
    crossed = read_experiment(_experiment(tmp_path, "[sweep]\nhazard_probability = [0.5, 1]\nmax_hazards = [4, 12]"))
    assert crossed.sweep == tuple((("hazard_probability", p), ("max_hazards", n))
                                  for p in (0.5, 1.0) for n in (4, 12))
    ids = [j.id for j in jobs(crossed)]
    assert len(ids) == 2 * 4 and ids[0] == "case-study/0/antifragile/1/hazard_probability=0.5,max_hazards=4"
    assert ids[3] == "case-study/0/antifragile/1/hazard_probability=1.0,max_hazards=12"
    listed = read_experiment(_experiment(tmp_path, "[[sweep.point]]\ncost_tolerance = 0.5\n"
                                                   "[[sweep.point]]\nhazard_probability = 0.25\nmax_hazards = 3\n"))
    assert listed.sweep == ((("cost_tolerance", 0.5),), (("hazard_probability", 0.25), ("max_hazards", 3)))
    assert [j.id for j in jobs(listed)][:2] == ["case-study/0/antifragile/1/cost_tolerance=0.5",
                                                "case-study/0/antifragile/1/hazard_probability=0.25,max_hazards=3"]
    plain = read_experiment(_experiment(tmp_path, ""))
    assert plain.sweep == ((),) and [j.id for j in jobs(plain)] == ["case-study/0/antifragile/1", "grid/0/antifragile/1"]


def test_the_variant_is_the_scenario_with_the_keys_overridden(tmp_path):
    e = read_experiment(_experiment(tmp_path, "[[sweep.point]]\nhazard_probability = 0.25\nmax_hazards = 3\n"
                                              "cost_tolerance = 1.5"))
    job = jobs(e)[0]
    path = scenario_of(job, tmp_path / "out" / "worlds")
    name = "scenario.hazard_probability=0.25,max_hazards=3,cost_tolerance=1.5.toml"
    assert path == tmp_path / "out/worlds/case-study" / name
    base, variant = read_scenario(CASE_STUDY), read_scenario(path)
    assert (variant.environment.hazard_probability, variant.max_hazards, variant.cost_tolerance) == (0.25, 3, 1.5)
    assert variant.environment.camera == base.environment.camera
    for field in ("missions", "waypoints", "world_facts", "hazards", "recommendation", "strategy", "seed", "visible"):
        assert getattr(variant, field) == getattr(base, field), field
    assert variant.problem.init == base.problem.init
    assert scenario_of(job, tmp_path / "out" / "worlds", write=False) == path


@pytest.mark.parametrize("scenario", [CASE_STUDY, *sorted((ROOT / "tests/domains/zoo").glob("*/scenario.toml"))],
                         ids=lambda p: p.parent.name)
def test_a_scenario_written_back_reads_as_it_was(scenario):
    data = tomllib.loads(scenario.read_text())
    assert tomllib.loads(dump_toml(data)) == data


def test_a_swept_episode_plays_its_point_and_replays(tmp_path, env, isolated):
    """A sampled rover world with hazards that never strike and that always do."""
    exp = tmp_path / "swept.toml"
    exp.write_text(f"""
seeds = [1]
designs = ["antifragile"]
[sweep]
hazard_probability = [0.0, 1.0]
[[scenario]]
name = "rover"
domain = "{ROVER / 'domain.pddl'}"
problem = "{ROVER / 'problem.pddl'}"
world_seed = 2
[scenario.world]
start = ["(at lander)"]
missions = [{{ goal = "(at ?s)", over = "site", count = 3 }}]
place = [{{ predicate = "soft", count = 2, on_route = "road" }}]
""")
    out = tmp_path / "out"
    run = batch(env, exp, "-o", out, "--traces", "--workers", 2, timeout=300)
    assert run.returncode == 0, run.stderr
    rs = {r["sweep"]["hazard_probability"]: r for r in assert_replays(out, tmp_path, env)}
    assert sorted(rs) == [0.0, 1.0]
    assert rs[0.0]["id"] == "rover/0/antifragile/1/hazard_probability=0.0" and rs[0.0]["order"] == "as-written"
    assert rs[0.0]["scenario"] == "worlds/rover/world-2.hazard_probability=0.0.toml"
    assert sum(m["hazards"] for m in rs[0.0]["missions"]) == 0 < sum(m["hazards"] for m in rs[1.0]["missions"])
    assert all(m["achieved"] for r in rs.values() for m in r["missions"])
    variant = tomllib.loads((out / rs[0.0]["scenario"]).read_text())
    assert variant["environment"]["hazard_probability"] == 0.0
    assert variant["problem"] == str(out / "worlds/rover/world-2.pddl")
