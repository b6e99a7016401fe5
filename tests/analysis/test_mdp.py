"""The MDP of a mission (analysis/mdp.py) on the chain of tests/domains/chain, worked out by hand.

The slippery chain c0 -> c1 -> c2: walking (cost 1) on from c1 slips back to c0 with the
scenario's probability p; the hidden jump takes c0 straight to c2 at cost 5.  So
V(c1) = 1 + p V(c0), and V(c0) = min(1 + V(c1), 5): walking gives V(c0) = 2 / (1 - p), 4 at
p = 1/2 (the walk is optimal), 8 at p = 3/4 (the jump is, V(c0) = 5, V(c1) = 4.75).
"""

from __future__ import annotations

from collections import Counter
from dataclasses import replace

import pytest

from antifragile_pddl.agent.game import load
from antifragile_pddl.analysis import mdp
from antifragile_pddl.analysis.system import from_problem
from antifragile_pddl.environment import Environment
from antifragile_pddl.pddl import model as m
from antifragile_pddl.planning.plans import Step

from conftest import ROOT

CHAIN = ROOT / "tests" / "domains" / "chain"
FOND = ROOT.parent / "shared" / "benchmarks" / "fond" / "triangle-tireworld"


def _scenario(name: str, p: float | None = None):
    sc = load(str(CHAIN / "domain.pddl"), str(CHAIN / name))
    return sc if p is None else replace(sc, environment=replace(sc.environment, hazard_probability=p))


def _solved(scenario, merge: bool = True):
    """The MDP of the scenario's first mission from its true world, every action, and its values."""
    world = scenario.true_state()
    problem = replace(scenario.problem, init=tuple(sorted(world, key=str)))
    system = from_problem(scenario.authored, problem, "test")
    task, choice = system.ground, system.everything()
    start = task.encode(world | {m.Atom(v) for v in choice.visibility})
    hazards = frozenset(h.name for h in scenario.authored.hazards)
    model = mdp.explore_mdp(task, choice.actions, hazards, task.condition(scenario.missions[0].goal), start,
                            mdp.Draw(task, scenario.environment.hazard_probability),
                            mdp.StepCosts(task, scenario.authored.domain, scenario.problem), merge=merge)
    return task, model, mdp.solve(model)


def _at(task, model, values, cell: str) -> tuple[float, str | None]:
    """V of the state at ``cell`` and the ground action greedy there."""
    i = next(i for i, s in enumerate(model.states) if m.Atom("at", (cell,)) in task.full_state(s))
    k = values.step[i]
    return values.value[i], None if k < 0 else str(task.actions[model.step_action[k]])


@pytest.mark.parametrize("p, v0, v1, choice", [(0.5, 4.0, 3.0, "(walk c0 c1)"), (0.75, 5.0, 4.75, "(jump c0 c2)")])
def test_the_expected_cost_is_the_hand_computed_one_and_the_greedy_step_optimal(p, v0, v1, choice):
    task, model, values = _solved(_scenario("scenario.toml", p))
    assert len(model) == 3 and model.complete and values.converged
    assert _at(task, model, values, "c0") == (pytest.approx(v0, abs=1e-6), choice)
    assert _at(task, model, values, "c1") == (pytest.approx(v1, abs=1e-6), "(walk c1 c2)")
    assert _at(task, model, values, "c2") == (0.0, None)


def test_a_gust_the_agent_is_not_told_of_is_in_the_mdp_of_the_true_world():
    # the gust (its own 1/4) blows the walker back from c2 to c1: V(c1) = 1 + V(c0)/2 + V(c1)/8
    # and V(c0) = 1 + V(c1), so V(c1) = 4 and V(c0) = 5; the jump would cost 5 + V(c1)/4 = 6
    task, model, values = _solved(_scenario("scenario-windy.toml"))
    assert _at(task, model, values, "c0") == (pytest.approx(5.0, abs=1e-6), "(walk c0 c1)")
    assert _at(task, model, values, "c1")[0] == pytest.approx(4.0, abs=1e-6)


def test_a_dead_end_costs_the_stated_penalty():
    sc = load(str(CHAIN / "domain.pddl"), None, problem=str(CHAIN / "crumbling.pddl"))
    task, model, values = _solved(sc)  # the fall is certain (hazard probability 1): the jump it is
    # nothing reads 'fallen': the fallen walker's relevant part is the state where it is nowhere
    fallen = next(i for i, s in enumerate(model.states) if not any(a.predicate == "at" for a in task.full_state(s)))
    assert values.dead[fallen] and values.value[fallen] == mdp.DEAD_END_COST
    assert _at(task, model, values, "c0") == (5.0, "(jump c0 c2)")
    # from c1 the only step falls, for certain: c1 is a dead end too, not a step from one
    assert _at(task, model, values, "c1") == (mdp.DEAD_END_COST, None)


def test_the_outcomes_of_a_step_are_drawn_as_the_environment_draws_them():
    """From c1 on the rough chain: trip (its own 0.3); else slip or fall, half the rest between
    them; else the walk, and at c2 the gust (its own 0.25) -- checked against the shares
    computed by hand and against 20,000 steps of the real Environment."""
    sc = _scenario("scenario-rough.toml")
    task, model, _ = _solved(sc)
    at_c1 = next(i for i, s in enumerate(model.states) if m.Atom("at", ("c1",)) in task.full_state(s))
    (k,) = [k for k in model.steps(at_c1) if str(task.actions[model.step_action[k]]) == "(walk c1 c2)"]
    shares = Counter()
    for j in model.outcomes(k):
        world, _ = sc.authored.split_visibility(task.full_state(model.states[model.target[j]]))
        shares[_where(world)] += model.probability[j]
    assert shares == pytest.approx({"c1": 0.3 + 0.35 * 0.25, "c0": 0.175, "fallen": 0.175, "c2": 0.35 * 0.75})
    assert sum(model.cost[j] * model.probability[j] for j in model.outcomes(k)) == pytest.approx(1.0)

    env, seen, n = Environment(sc, seed=7), Counter(), 20_000
    start = sc.true_state() - {m.Atom("at", ("c0",))} | {m.Atom("at", ("c1",))}
    next(env.missions())
    for _ in range(n):
        env.state = start
        env.execute(Step("walk", ("c1", "c2")))
        seen[_where(env.state)] += 1
    assert {w: c / n for w, c in seen.items()} == pytest.approx(dict(shares), abs=0.012)


def _where(world) -> str:
    at = [a.args[0] for a in world if a.predicate == "at"]
    return at[0] if at else "fallen"


def test_past_the_state_limit_the_mdp_is_incomplete_and_not_solved():
    sc = _scenario("scenario.toml")
    world = sc.true_state()
    system = from_problem(sc.authored, replace(sc.problem, init=tuple(sorted(world, key=str))), "test")
    task, choice = system.ground, system.everything()
    model = mdp.explore_mdp(task, choice.actions, frozenset({"slip"}), task.condition(sc.missions[0].goal),
                            task.encode(world | {m.Atom(v) for v in choice.visibility}),
                            mdp.Draw(task, 0.5), mdp.StepCosts(task, sc.authored.domain, sc.problem), limit=2)
    assert not model.complete
    with pytest.raises(ValueError, match="incomplete"):
        mdp.solve(model)


@pytest.mark.skipif(not FOND.is_dir(), reason=f"the FOND benchmarks are absent ({FOND})")
def test_states_merged_by_what_can_still_be_read_give_the_same_values():
    """Triangle-tireworld p03: the spares left behind multiply the states, not the values."""
    sc = load(str(FOND / "domain.pddl"), None, problem=str(FOND / "p03.pddl"))
    task, merged, v = _solved(sc)
    _, whole, w = _solved(sc, merge=False)
    assert len(merged) < len(whole) // 10 and v.converged and w.converged
    assert v.value[0] == pytest.approx(w.value[0], abs=1e-6) == pytest.approx(17.5, abs=1e-6)
    for i, s in enumerate(whole.states):  # every state's value is its relevant part's
        assert w.value[i] == pytest.approx(v.value[merged.id_of(s)], abs=1e-6)
