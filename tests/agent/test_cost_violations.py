"""Cost violations as hazards (issue 13): a step that costs more than the agent's model says,
beyond ``[agent] cost_tolerance``, is a deviation the agent learns from like any other.

The fixture (``fixtures/drag``): a rover whose move out of a sandy cell costs 5, not 1,
and ends where it was planned to (a *drag*: a hazard that changes nothing but the cost).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from antifragile_pddl.agent import designs
from antifragile_pddl.agent.game import options_for, run_game
from antifragile_pddl.agent.knowledge import Knowledge
from antifragile_pddl.agent.learner import HazardModel, Transition, to_declarations
from antifragile_pddl.agent.monitor import Monitor
from antifragile_pddl.authoring.declarations import read_authored
from antifragile_pddl.authoring.scenario import read_scenario
from antifragile_pddl.environment import Environment
from antifragile_pddl.errors import InputError
from antifragile_pddl.pddl import model as m
from antifragile_pddl.pddl.semantics import Semantics
from antifragile_pddl.planning.plans import Step
from antifragile_pddl.render.account import lines

DRAG = Path(__file__).parent / "fixtures" / "drag"
REQUEST_CONFIG = "optimal"


def _request():
    from antifragile_pddl.planning.solve import PlanRequest
    return PlanRequest(config=REQUEST_CONFIG)


def _events(run, type_):
    return [e for e in run.trace.events if e["type"] == type_]


def at(cell: str) -> m.Atom:
    return m.Atom("at", (cell,))


@pytest.fixture(scope="module")
def scenario():
    return read_scenario(DRAG / "scenario.toml")


@pytest.fixture(scope="module")
def declared(scenario):
    return run_game(scenario, options_for(scenario, designs.ANTIFRAGILE), _request())


@pytest.fixture(scope="module")
def learning(scenario):
    return run_game(scenario, options_for(scenario, designs.ANTIFRAGILE, hazards="learn"), _request())


# ---------------------------------------------------------------- the world


def test_the_environment_reports_each_steps_executed_cost(scenario):
    env = Environment(scenario)
    assert env.execute(Step("move", ("c0_0", "c1_0"))) is None
    assert env.step_cost == 1  # the action's own cost
    strike = env.execute(Step("move", ("c1_0", "c2_0")))  # out of the sand
    assert strike is not None and strike.hazard == "drag" and strike.cost == 4
    assert env.step_cost == 5 and at("c2_0") in env.state  # where the move would have left it
    assert env.execute(Step("move", ("c0_0", "c1_0"))) is None  # not at c0_0: it does nothing
    assert env.step_cost == 0 and at("c2_0") in env.state  # and costs nothing


def test_an_inapplicable_step_costs_nothing(scenario):
    env = Environment(replace(scenario, world_facts=()))  # no sand: no hazard at all
    env.execute(Step("move", ("c1_0", "c2_0")))  # the rover is at c0_0
    assert env.step_cost == 0 and at("c0_0") in env.state


# ---------------------------------------------------------------- the Monitor


def _monitor(scenario, tolerance):
    authored = scenario.authored
    sem = Semantics(authored.domain, scenario.problem)
    return Monitor(authored, sem, frozenset({"at"}), cost_tolerance=tolerance)


@pytest.mark.parametrize("tolerance,executed,flagged", [
    (0.25, 1.0, False), (0.25, 1.25, False), (0.25, 1.3, True), (0.25, 5.0, True),
    (0.0, 1.0, False), (0.0, 1.01, True), (3.0, 4.0, False), (3.0, 5.0, True),
])
def test_the_monitor_flags_a_cost_violation_above_the_tolerance_only(scenario, tolerance, executed, flagged):
    mon = _monitor(scenario, tolerance)
    before = frozenset({at("c0_0")}) | frozenset(a for a in scenario.problem.init if a.predicate == "adj")
    expected = (before - {at("c0_0")}) | {at("c1_0")}
    o = mon.after_step(expected, ("move",), before, Step("move", ("c0_0", "c1_0")), expected, None,
                       (1.0, executed))
    assert o.deviation is flagged
    assert o.cost == ((1.0, executed) if flagged else None)


def test_a_cost_within_the_tolerance_leaves_a_state_deviation_a_plain_one(scenario):
    mon = _monitor(scenario, 0.25)
    before = frozenset({at("c0_0")})
    expected = frozenset({at("c1_0")})
    o = mon.after_step(before, ("move",), before, Step("move", ("c0_0", "c1_0")), expected, None, (1.0, 1.0))
    assert o.deviation and o.cost is None  # the world is not as expected; the cost is


def test_the_scenario_reads_cost_tolerance_and_refuses_a_bad_one(scenario, tmp_path):
    assert scenario.cost_tolerance == 0.25
    text = (DRAG / "scenario.toml").read_text()
    for bad in ("-1", '"high"', "true", "nan"):
        path = tmp_path / "scenario.toml"
        path.write_text(text.replace("cost_tolerance = 0.25", f"cost_tolerance = {bad}"))
        for f in ("domain.pddl", "problem.pddl"):
            (tmp_path / f).write_text((DRAG / f).read_text())
        with pytest.raises(InputError) as e:
            read_scenario(path)
        line = next(i for i, t in enumerate(path.read_text().splitlines(), 1) if t.startswith("cost_tolerance"))
        assert f"scenario.toml:{line}:" in str(e.value) and "cost_tolerance" in str(e.value)
    path.write_text(text.replace("cost_tolerance = 0.25\n", ""))
    assert read_scenario(path).cost_tolerance == 0.25  # the default


# ---------------------------------------------------------------- a game, hazards declared


def test_a_drag_is_a_hazard_identified_traced_and_told(declared):
    assert declared.all_achieved
    hazards = _events(declared, "hazard")
    assert len(hazards) == 1
    h = hazards[0]
    assert h["hazard"] == "drag" and h["hazard_class"] == "sandy"
    assert h["expected"] == h["actual"] == ["(at c2_0)"]  # the state is as expected: only the cost is not
    assert h["cost_violation"] == {"expected": 1, "executed": 5}
    text = "\n".join(line for e in declared.trace.events for line in lines(e))
    assert "cost violation: move c1_0 c2_0 cost 5, expected 1" in text
    record = declared.summary.knowledge.history[0]
    assert record.cost == (1.0, 5.0) and record.hazard == "drag"
    k = declared.summary.knowledge
    again = Knowledge.from_json(k.authored, k.problem, k.to_json())
    assert again.history[0].cost == (1.0, 5.0)


def test_the_agent_handles_the_drag_as_any_hazard_it_unlocks_the_tracks(declared):
    # in the sand it knows, move triggers the drag: hidden there, and the tracks unlocked
    plans = _events(declared, "plan")
    assert any(p["purpose"] == "empower" and p["actions"] == ["(lower-tracks)"] for p in plans)
    steps = [e["action"] for e in _events(declared, "step")]
    assert steps[-1] == "(crawl c2_0 c3_0)"


def test_no_hazard_when_the_tolerance_covers_the_extra_cost(scenario):
    lax = replace(scenario, cost_tolerance=4.0)  # 5 <= 1 * (1 + 4)
    run = run_game(lax, options_for(lax, designs.ANTIFRAGILE), _request())
    assert run.all_achieved and not _events(run, "hazard")
    assert [e["action"] for e in _events(run, "step")][-1] == "(move c2_0 c3_0)"


# ---------------------------------------------------------------- a game, hazards learned


def test_the_learned_drag_has_the_cost_effect_and_reads_back(learning, tmp_path):
    assert learning.all_achieved
    learned = _events(learning, "learned")
    assert learned and all("(increase (total-cost) 4)" in e["declarations"] for e in learned)
    hazards = _events(learning, "hazard")
    assert hazards and all(h["cost_violation"] == {"expected": 1, "executed": 5} for h in hazards)
    model = learning.summary.knowledge.hazard_model
    for bound in ("sound", "complete"):
        schemas = model.schemas(bound)
        assert len(schemas) == 1
        (s,) = schemas
        assert "total-cost" in s.hazard_class  # the class shape includes the cost
        costs = [e for e in m.effect_parts(s.effect) if isinstance(e, m.Increase)]
        assert [c.amount for c in costs] == [4]
        text = to_declarations(model, bound)
        plain = (DRAG / "domain.pddl").read_text()
        path = tmp_path / f"{bound}.pddl"
        path.write_text(text + "\n" + plain[plain.index("(define"):])
        assert read_authored(path).hazards == schemas
    (complete,) = model.schemas("complete")
    assert m.Atom("sand", ("?from",)) in m.conjuncts(complete.source)  # forced by the quiet move off c0_0


# ---------------------------------------------------------------- the learner alone


def _sem(scenario):
    return Semantics(scenario.authored.domain, scenario.problem)


def _move(scenario, frm, to, sand=()):
    static = frozenset(a for a in scenario.problem.init if a.predicate == "adj") | \
        frozenset(m.Atom("sand", (c,)) for c in sand)
    before = static | {at(frm)}
    after = static | {at(to)}
    return before, Step("move", (frm, to)), after


def test_a_quiet_step_with_the_expected_cost_is_a_negative(scenario):
    model = HazardModel.empty(scenario.authored.domain, scenario.problem)
    before, step, after = _move(scenario, "c0_0", "c1_0")
    model = model.observe(Transition(before, step, after, after))
    assert model.strikes == 0 and len(model.observations) == 1 and model.schemas() == ()
    model = model.observe(Transition(before, step, after, after, extra_cost=4.0))
    assert model.strikes == 1
    (s,) = model.schemas("sound")
    assert any(isinstance(e, m.Increase) and e.amount == 4 for e in m.effect_parts(s.effect))


def test_inconsistent_costs_never_crash_the_learner_and_are_nondeterminism(scenario):
    model = HazardModel.empty(scenario.authored.domain, scenario.problem)
    before, step, after = _move(scenario, "c1_0", "c2_0", sand=("c1_0",))
    for extra in (4.0, 0.0, 2.0, 4.0, 0.0):  # the same state and action: dragged, quiet, dragged less
        model = model.observe(Transition(before, step, after, after, extra_cost=extra))
    wrong = (before - {at("c1_0")}) | {at("c1_1")}  # and once somewhere else, at no extra cost
    model = model.observe(Transition(before, step, after, wrong))
    assert model.strikes == 4
    for bound in ("sound", "complete"):
        learned = model.learned(bound)
        costs = sorted(sum(e.amount for e in m.effect_parts(x.schema.effect) if isinstance(e, m.Increase))
                       for x in learned)
        assert costs == [0, 2, 4]  # three outcomes of one situation: three schemas of one trigger
        assert not any(x.deterministic for x in learned)  # the same situation went otherwise: (D) refuted
        probs = {sum(e.amount for e in m.effect_parts(x.schema.effect) if isinstance(e, m.Increase)):
                 x.schema.probability for x in learned}
        assert probs[4] == pytest.approx(2 / 6)  # its 2 strikes of the 6 times the situation was met
    (complete_four,) = [x.schema for x in model.learned("complete")
                        if any(isinstance(e, m.Increase) and e.amount == 4 for e in m.effect_parts(x.schema.effect))]
    assert m.conjuncts(complete_four.source) == ()  # a quiet step may be chance: it rules nothing out
    assert to_declarations(model).count(";@ (:hazard") == 3
