"""The MAPE-K components one by one, on the robot domain (tiny states, real planner)."""

from __future__ import annotations

from dataclasses import replace

import pytest

from antifragile_pddl.agent.analyzer import Analyzer
from antifragile_pddl.agent.executor import Executor, InvalidPlan
from antifragile_pddl.agent.knowledge import Knowledge
from antifragile_pddl.authoring.policy import Recommendation
from antifragile_pddl.agent.monitor import Monitor
from antifragile_pddl.environment import Environment
from antifragile_pddl.pddl import model as m
from antifragile_pddl.pddl.semantics import Semantics
from antifragile_pddl.planning.plans import Plan, Step
from antifragile_pddl.authoring.scenario import EnvironmentSettings, read_scenario
from antifragile_pddl.agent.trace import Trace

from conftest import ROOT


@pytest.fixture(scope="module")
def scenario():
    return read_scenario(ROOT / "problems/robot/scenario.toml")


@pytest.fixture(scope="module")
def sem(scenario):
    return Semantics(scenario.authored.domain, scenario.problem)


def A(text: str) -> m.Atom:
    words = text.strip("()").split()
    return m.Atom(words[0], tuple(words[1:]))


def test_the_monitor_sees_only_what_the_visible_actions_mention(scenario, sem):
    monitor = Monitor(scenario.authored, sem)
    world = frozenset(scenario.problem.init) - {A("(fine-pos mid)")} | {A("(fine-pos n)")}
    coarse = monitor.observe(world, ("move", "turn"))
    assert A("(at c0_1)") in coarse.atoms and not any(a.predicate == "fine-pos" for a in coarse.atoms)
    assert coarse.covers(A("(fine-pos mid)")) and not coarse.covers(A("(fine-pos n)"))
    fine = monitor.observe(world, ("move", "turn", "small-move", "small-turn"))
    assert A("(fine-pos n)") in fine.atoms


def _observation(monitor, sem, before, world, step):
    expected = sem.apply(step.action, step.args, before).state
    return monitor.after_step(world, ("move", "turn"), before, step, expected, None)


def test_the_analyzer_explains_a_slip_and_refines_the_belief(scenario, sem):
    analyzer = Analyzer(scenario.authored, sem, {}, Recommendation(), camera=("oil", "ice", "sand"),
                        told=scenario.problem.init)
    monitor = Monitor(scenario.authored, sem)
    before = frozenset(scenario.problem.init) - {A("(at c0_1)")} | {A("(at c1_1)"), A("(oil c1_1)"), A("(oil c1_0)")}
    world = before - {A("(at c1_1)"), A("(fine-pos mid)")} | {A("(at c1_0)"), A("(fine-pos n)")}
    move = Step("move", ("c1_1", "c2_1", "east"))
    found = analyzer.identify(_observation(monitor, sem, before, world, move), frozenset())
    assert found is not None and found.schema == "oil-slip" and not found.inferred
    assert A("(fine-pos n)") in found.consequence  # what the Monitor could not see
    # a turn in place explains nothing: no schema moves the robot that way
    turn = Step("small-turn", ("east", "north"))
    assert analyzer.identify(_observation(monitor, sem, before, world, turn), frozenset()) is None
    assert set(analyzer.same_class(scenario.authored.hazard("ice-slip"))) == {"oil-slip", "ice-slip", "sand-slip"}


def test_without_a_camera_the_analyzer_infers_the_source_from_the_deviation(scenario, sem):
    """No camera: the oil under the robot is not known, but the slip can only be explained by it."""
    analyzer = Analyzer(scenario.authored, sem, {}, Recommendation(), told=scenario.problem.init)
    monitor = Monitor(scenario.authored, sem)
    before = frozenset(scenario.problem.init) - {A("(at c0_1)")} | {A("(at c1_1)")}
    world = before - {A("(at c1_1)"), A("(fine-pos mid)")} | {A("(at c1_0)"), A("(fine-pos n)")}
    found = analyzer.identify(_observation(monitor, sem, before, world, Step("move", ("c1_1", "c2_1", "east"))),
                              frozenset())
    assert found is not None and found.schema.endswith("-slip")
    surface = found.schema.split("-")[0]
    assert found.inferred == found.source_facts == frozenset({A(f"({surface} c1_1)")})


def test_the_executor_refuses_a_plan_that_does_not_hold(scenario, sem, tmp_path):
    env = Environment(scenario)
    executor = Executor(env, Monitor(scenario.authored, sem), sem, Trace(), {"at", "facing", "fine-pos"})
    k = Knowledge.initial(scenario.authored, scenario.problem, frozenset(scenario.problem.init))
    assert "not visible" in executor.check(Plan((Step("small-turn", ("east", "north")),)), k, None)
    assert "precondition" in executor.check(Plan((Step("move", ("c0_1", "c0_2", "north")),)), k, None)
    assert "goal" in executor.check(Plan((Step("move", ("c0_1", "c1_1", "east")),)), k, A("(at c4_0)"))
    assert executor.check(Plan((Step("enable-fine-sensors", ()), Step("small-turn", ("east", "north")))), k, None) is None
    with pytest.raises(InvalidPlan, match="not visible"):  # never executed
        executor.run(Plan((Step("small-turn", ("east", "north")),)), k, 1, None)
    assert env.steps == 0


def test_the_environment_is_seeded(scenario):
    def slips(seed, probability=1.0):
        sc = replace(scenario, environment=replace(scenario.environment, hazard_probability=probability))
        env = Environment(sc, seed)
        env.mission_number = 1
        start = env.state - {A("(at c0_1)")} | {A("(at c1_1)")}
        out = []
        for _ in range(12):
            env.state = start
            strike = env.execute(Step("move", ("c1_1", "c2_1", "east")))
            out.append(None if strike is None else strike.consequence)
        return out

    assert slips(3) == slips(3)
    assert all(s is not None for s in slips(3))
    # sideways from c1_1 heading east: north is a shelf, so south into c1_0 every time
    assert {next(a.args[0] for a in s if a.predicate == "at") for s in slips(3)} == {"c1_0"}
    assert all(s is None for s in slips(3, probability=0.0))
    half = slips(5, probability=0.5)
    assert any(s is None for s in half) and any(s is not None for s in half)


def test_the_camera_sees_the_whole_spill_it_stands_in(scenario):
    env = Environment(scenario)
    seen = {a.args[0] for a in env.camera({"c1_1"})}
    assert seen == {"c1_1", "c2_1", "c3_1", "c1_0", "c2_0", "c3_0"}
    # without camera predicates the environment shows nothing, spill or not
    assert Environment(replace(scenario, environment=EnvironmentSettings())).camera({"c1_1"}) == frozenset()
