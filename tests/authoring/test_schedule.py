"""Injection schedules: reading them (every bad file located), and the Environment striking with
them -- blast radius, exceptions, min_gap, missions, planting -- on Strike objects, no planner."""

from __future__ import annotations

import re
from dataclasses import replace
from pathlib import Path

import pytest

from antifragile_pddl.authoring.scenario import override, read_scenario
from antifragile_pddl.authoring.schedule import Injection, Schedule, SteadyState, read_schedule
from antifragile_pddl.environment import Environment
from antifragile_pddl.errors import InputError
from antifragile_pddl.pddl import model as m
from antifragile_pddl.planning.plans import Step
from conftest import ROOT

HERE = Path(__file__).parent
BAD = sorted((HERE / "bad_schedules").glob("*.toml"))
EXAMPLE = ROOT / "experiments/schedules/robot-spills.toml"


@pytest.fixture(scope="module")
def case():
    return read_scenario(ROOT / "problems/robot/scenario.toml")


def objects(sc) -> set[str]:
    return {o.name for o in sc.problem.objects} | {c.name for c in sc.authored.domain.constants}


def read(sc, path) -> Schedule:
    return read_schedule(path, sc.authored, objects(sc), sc.problem.init)


# ---------------------------------------------------------------- reading


def test_the_example_schedule_reads_with_its_defaults(case):
    s = read(case, EXAMPLE)
    (oil,) = s.injections
    assert oil.hazard == "oil-slip" and oil.probability == 0.5 and oil.min_gap == 2
    assert oil.where == {f"c4_{y}" for y in range(6)} and oil.exceptions == {"c4_0", "c4_5"}
    assert oil.missions is None
    assert oil.plant == ("oil",)  # static, in no atom of the init: what the world hides
    assert (oil.loc.line, oil.loc.col) == (14, 1)
    assert s.steady_state == SteadyState(1.0, 0.5)


def test_a_schedule_with_no_tables_injects_nothing_and_expects_every_mission(case, tmp_path):
    p = tmp_path / "empty.toml"
    p.write_text("")
    assert read(case, p) == Schedule(str(p), (), SteadyState())


@pytest.mark.parametrize("fixture", BAD, ids=lambda p: p.stem)
def test_bad_schedules_are_refused_with_their_location(case, fixture):
    expect = re.match(r"# expect: (\d+):(\d+): (.*)", fixture.read_text().splitlines()[0])
    with pytest.raises(InputError) as e:
        read(case, fixture)
    assert (e.value.loc.file, e.value.loc.line, e.value.loc.col) == (
        str(fixture), int(expect[1]), int(expect[2])), str(e.value)
    assert e.value.message == expect[3]


def test_a_missing_schedule_file_is_an_input_error(case, tmp_path):
    with pytest.raises(InputError, match="no such schedule file"):
        read(case, tmp_path / "nowhere.toml")


# ---------------------------------------------------------------- injecting

def env_at(sc, schedule: Schedule | None, cell: str = "c4_1", facing: str = "north", seed: int = 0,
           mission: int = 1) -> Environment:
    """An Environment in ``mission`` with the robot centred on ``cell``; no oil in the world."""
    env = Environment(replace(sc, world_facts=()), seed, schedule)
    env.mission_number = mission
    env.state = override(env.state, (m.Atom("at", (cell,)), m.Atom("facing", (facing,)),
                                     m.Atom("fine-pos", ("mid",))))
    return env


def spin(env: Environment, n: int) -> list:
    """``n`` turns on the spot (each triggers oil-slip where the robot stands): the strikes."""
    out = []
    for _ in range(n):
        face = next(a.args[0] for a in env.state if a.predicate == "facing")
        out.append(env.execute(Step("turn", (face, "west" if face == "north" else "north"))))
    return out


def schedule(**kw) -> Schedule:
    return Schedule("test.toml", (Injection("oil-slip", plant=("oil",), **kw),))


def test_an_injection_plants_its_source_and_the_spill_stays(case):
    env = env_at(case, schedule(where=frozenset({"c4_1"})))
    (first,) = spin(env, 1)
    assert first.injected and first.hazard == "oil-slip" and dict(first.binding)["?c"] == "c4_1"
    assert m.Atom("oil", ("c4_1",)) in first.source and m.Atom("oil", ("c4_1",)) in env.state
    assert env.strikes[0]["planted"] == ["(oil c4_1)"] and env.strikes[0]["injected"]
    # the camera sees it, and the declared hazard strikes there from now on
    assert m.Atom("oil", ("c4_1",)) in env.camera({"c4_1"})


def test_the_blast_radius_and_its_exceptions_are_respected(case):
    outside = env_at(case, schedule(where=frozenset({"c4_2", "c4_3"})), "c4_1")
    assert spin(outside, 4) == [None] * 4  # no grounding plants inside the radius
    excepted = env_at(case, schedule(exceptions=frozenset({"c4_1"})), "c4_1")
    assert spin(excepted, 4) == [None] * 4
    everywhere = env_at(case, schedule(exceptions=frozenset({"c3_1"})), "c4_1")
    assert spin(everywhere, 1)[0].injected


def test_min_gap_leaves_steps_between_two_strikes(case):
    # c4_4 north of the shelves: a skid lands in c3_4, outside the radius, so the declared
    # hazard (no oil there) cannot strike and every strike is the injection's
    env = env_at(case, schedule(where=frozenset({"c4_4", "c3_4", "c2_4"}), min_gap=2), "c4_4")
    for _ in range(9):
        env.execute(Step("turn", ("north", "north")))  # an inapplicable turn: it triggers, moves nothing
    strikes = [s for s in env.strikes if s["injected"]]
    steps = [s["step"] for s in strikes]
    assert len(steps) >= 2 and all(b - a > 2 for a, b in zip(steps, steps[1:])), steps


def test_missions_bound_when_an_entry_strikes(case):
    later = env_at(case, schedule(missions=(2, 3)), "c4_1", mission=1)
    assert spin(later, 3) == [None] * 3
    now = env_at(case, schedule(missions=(2, 3)), "c4_1", mission=2)
    assert spin(now, 1)[0].injected


def test_probability_zero_never_strikes_and_the_draw_is_the_seeds(case):
    assert spin(env_at(case, schedule(probability=0.0)), 5) == [None] * 5
    runs = [[s and s.binding for s in spin(env_at(case, schedule(probability=0.5), seed=7), 8)]
            for _ in range(2)]
    assert runs[0] == runs[1]


def test_no_schedule_and_an_empty_one_leave_the_game_as_it_was(case):
    """The declared hazards' draws are the same with and without a schedule that injects nothing."""
    def strikes(sched):
        env = Environment(case, 3, sched)
        next(env.missions())
        env.state = override(env.state, (m.Atom("at", ("c1_1",)), m.Atom("facing", ("east",))))
        return [s and (s.hazard, s.binding, s.injected) for s in spin(env, 6)], env.rng.getstate()
    assert strikes(None) == strikes(Schedule("empty.toml", ()))
    assert any(strikes(None)[0])
