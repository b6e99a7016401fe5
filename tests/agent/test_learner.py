"""The hazard learner on observations of the real environment: the robot's oil and ice, FOND
outcomes, inconsistent observations, and the learned model as ``;@`` declarations."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from antifragile_pddl.agent.game import load
from antifragile_pddl.agent.learner import HazardModel, Transition, to_declarations
from antifragile_pddl.authoring.declarations import read_authored
from antifragile_pddl.authoring.scenario import HazardActivation, Waypoint
from antifragile_pddl.authoring.declarations_writer import write_authored
from antifragile_pddl.experiments.learning_quality import learn, quality, true_hazards, walk
from antifragile_pddl.pddl import model as m
from antifragile_pddl.pddl.semantics import Semantics

ROOT = Path(__file__).resolve().parents[2]
ROBOT = str(ROOT / "domains" / "robot" / "domain.pddl")
FOND = ROOT.parent / "shared" / "benchmarks" / "fond"
needs_fond = pytest.mark.skipif(not FOND.is_dir(), reason=f"the shared FOND benchmarks are absent ({FOND}): "
                                                           "set them up beside the repository as ../shared")


@pytest.fixture(scope="module")
def robot():
    return load(ROBOT, None)


def only(scenario, *hazards):
    return replace(scenario, hazards=tuple(HazardActivation(h) for h in hazards))


def upto(labelled, strikes):
    """The observations up to and including the ``strikes``-th strike."""
    seen = 0
    for i, x in enumerate(labelled):
        seen += x.strike is not None
        if seen == strikes:
            return labelled[:i + 1]
    raise AssertionError(f"the walk saw {seen} strikes, not {strikes}")


def literals(f: m.Formula) -> set:
    return {(not isinstance(c, m.Not), c.arg if isinstance(c, m.Not) else c) for c in m.conjuncts(f)}


def grounded(f: m.Formula, binding) -> set:
    """The literals of ``f`` under ``binding`` (equality left out: no state holds it)."""
    b = dict(binding)
    return {(pos, a.ground(b)) for pos, a in literals(f) if a.predicate != "="}


def test_one_strike_teaches_the_effect_exactly_and_a_sound_source_holding_the_true_one(robot):
    scenario = only(robot, "oil-slip")
    labelled = upto(walk(scenario, 2, 2000, strikes=1), 1)
    model = learn(scenario, labelled)
    (learned,) = model.learned("sound")
    strike = labelled[-1].strike
    true = scenario.authored.hazard("oil-slip")
    (i, binding), = learned.members
    assert i == len(labelled) - 1
    effect = {(isinstance(x, m.Add), x.atom.ground(dict(binding))) for x in m.literals(learned.schema.effect)}
    assert effect == {(isinstance(x, m.Add), x.atom.ground(dict(strike.binding))) for x in m.literals(true.effect)}
    assert grounded(true.source, strike.binding) <= grounded(learned.schema.source, binding)
    assert learned.schema.triggers == (labelled[-1].step.action,)
    assert learned.schema.trigger_args == ((labelled[-1].step.action, tuple(
        p.name for p in scenario.authored.domain.action(labelled[-1].step.action).parameters)),)
    assert learned.deterministic and learned.schema.probability is None


def test_the_bounds_refine_with_every_observation_and_complete_stays_within_sound(robot):
    scenario = only(robot, "oil-slip")
    labelled = walk(scenario, 4, 4000, strikes=20)
    sem = Semantics(scenario.authored.domain, scenario.problem)
    situations = [(x.before, x.step) for x in walk(scenario, 1004, 200)]
    previous: dict[str, tuple[set, set]] = {}
    scores = []
    for k in (1, 5, 20):
        part = upto(labelled, k)
        model = learn(scenario, part)
        sound = {s.name: literals(s.source) for s in model.schemas("sound")}
        complete = {s.name: literals(s.source) for s in model.schemas("complete")}
        assert sound.keys() == complete.keys()
        for name in sound:
            assert complete[name] <= sound[name], name
            if name in previous:  # the intersection shrinks, the forced literals grow
                assert sound[name] <= previous[name][0] and complete[name] >= previous[name][1], name
        previous = {n: (sound[n], complete[n]) for n in sound}
        s = quality(model, part, true_hazards(scenario), situations, sem, "sound").overall
        c = quality(model, part, true_hazards(scenario), situations, sem, "complete").overall
        assert s.source_recall == 1.0 and c.source_precision == 1.0  # T within sound, complete within T
        assert s.effect_precision == s.effect_recall == 1.0
        assert s.strike_precision in (None, 1.0)  # it strikes only where the true one does
        scores.append((s, c))
    (s1, c1), (s20, c20) = scores[0], scores[-1]
    assert c20.source_recall > c1.source_recall
    assert s20.strike_recall > s1.strike_recall and c20.agreement > c1.agreement
    assert c20.strike_recall == 1.0  # where oil-slip strikes, on the triggers seen, so does the complete bound


def test_ice_slip_is_learned_with_ice_in_its_source(robot):
    scenario = only(robot, "ice-slip")
    labelled = walk(scenario, 2, 1500, strikes=3)
    model = learn(scenario, labelled)
    for x in model.learned("sound"):
        i, binding = x.members[0]
        truth = grounded(scenario.authored.hazard("ice-slip").source, labelled[i].strike.binding)
        assert truth <= grounded(x.schema.source, binding)
        assert any(a.predicate == "ice" for _, a in literals(x.schema.source))
        assert not any(a.predicate == "oil" for _, a in literals(x.schema.source))


def test_oil_and_ice_slips_of_one_shape_are_told_apart(robot):
    """One effect shape, one trigger, two true sources: the covering keeps two schemas, each
    complete bound naming its own surface, the class shared."""
    aisle = Waypoint("west aisle", (m.Atom("at", ("c0_3",)), m.Atom("facing", ("north",)),
                                    m.Atom("fine-pos", ("mid",))))
    scenario = replace(only(robot, "oil-slip", "ice-slip"), waypoints=(*robot.waypoints, aisle))  # ice is far
    sem = Semantics(scenario.authored.domain, scenario.problem)
    labelled = walk(scenario, 2, 3000, strikes=60)
    assert {x.strike.hazard for x in labelled if x.strike} == {"oil-slip", "ice-slip"}
    model = learn(scenario, labelled)
    turn = [s for s in model.schemas("complete") if s.triggers == ("turn",)]
    surfaces = sorted(a.predicate for s in turn for _, a in literals(s.source) if a.predicate in ("oil", "ice"))
    assert surfaces == ["ice", "oil"], [str(s.source) for s in turn]
    assert len({s.hazard_class for s in model.schemas()}) == 1
    sampled = [(x.before, x.step) for x in labelled[::3]]
    q = quality(model, labelled, true_hazards(scenario), sampled, sem, "complete")
    assert dict(q.hazards)["ice-slip"].strike_recall == 1.0 and dict(q.hazards)["oil-slip"].strike_recall == 1.0


@needs_fond
@pytest.mark.parametrize("family, problem", [("triangle-tireworld", "p01.pddl"), ("blocksworld-ipc08", "p02.pddl")])
def test_fond_outcomes_are_learned_as_hazards_with_their_chance(family, problem):
    domain = FOND / family / "domain.pddl"
    truth = read_authored(domain).hazards  # the determinisation: non-intended outcomes as hazards
    assert truth
    scenario = load(str(domain), None, problem=str(FOND / family / problem))
    labelled = walk(scenario, 1, 3000, strikes=40)
    model = learn(scenario, labelled)
    sem = Semantics(scenario.authored.domain, scenario.problem)
    situations = [(x.before, x.step) for x in walk(scenario, 101, 200)]
    first = learn(scenario, upto(labelled, 1)).learned("sound")[0]
    (i, binding), = first.members
    strike = labelled[i].strike
    true = next(h for h in truth if h.name == strike.hazard)
    assert grounded(true.source, strike.binding) <= grounded(first.schema.source, binding)
    refuted = [x for x in model.learned("complete") if not x.deterministic]
    assert refuted, "a FOND outcome repeats in the same situation: nondeterminism"
    for x in refuted:
        assert x.schema.source == m.And(()) and 0 < x.schema.probability < 1
    if family == "triangle-tireworld":  # one chance outcome, probability 1/2
        (x,) = model.learned("complete")
        assert 0.3 < x.schema.probability < 0.7
        q = quality(model, labelled, truth, situations, sem, "complete").overall
        assert q.source_precision == q.source_recall == q.effect_recall == q.agreement == 1.0


def test_inconsistent_observations_are_kept_as_nondeterminism(robot):
    """The same state and action, three outcomes: a slip, the fine position lost, and nothing."""
    scenario = only(robot, "oil-slip")
    labelled = walk(scenario, 2, 2000, strikes=1)
    x = labelled[-1]
    centre = next(a for a in x.before if a.predicate == "fine-pos")
    jolted = x.before - {centre}  # an outcome no grounding of the slip gives (it always sets a fine position)
    model = HazardModel.empty(scenario.authored.domain, scenario.problem)
    model = model.observe(x.transition)
    assert model.learned()[0].deterministic
    twice = model.observe(Transition(x.before, x.step, x.expected, jolted)).observe_quiet(x.before, x.step)
    learned = twice.learned("complete")
    assert len(learned) == 2 and {y.schema.triggers for y in learned} == {(x.step.action,)}
    for y in learned:
        assert not y.deterministic and y.schema.source == m.And(())
        assert y.schema.probability == pytest.approx(1 / 3)
    assert model.learned()[0].deterministic  # the first model is as it was
    rivals = model.observe(Transition(x.before, x.step, x.expected, jolted)).learned("complete")
    assert len(rivals) == 2  # two hazards could strike; the environment drew one: no quiet step refutes either
    assert all(y.deterministic and y.schema.probability == pytest.approx(1 / 2) for y in rivals)
    again = model.observe_quiet(x.before, x.step).observe(x.transition)
    assert [y.schema.probability for y in again.learned()] == [pytest.approx(2 / 3)]


def test_a_step_that_went_as_expected_is_a_quiet_observation(robot):
    x = walk(only(robot, "oil-slip"), 2, 2000, strikes=1)[0]
    model = HazardModel.empty(robot.authored.domain, robot.problem)
    same = model.observe(Transition(x.before, x.step, x.expected, x.expected))
    assert same.strikes == 0 and same.schemas() == () and to_declarations(same) == ""
    with pytest.raises(ValueError):
        same.schemas("likely")


@pytest.mark.parametrize("bound", ["sound", "complete"])
def test_the_learned_model_reads_back_as_declarations(robot, tmp_path, bound):
    scenario = only(robot, "oil-slip")
    labelled = walk(scenario, 3, 2000, strikes=8)
    x = next(y for y in labelled if y.strike is not None)
    model = learn(scenario, labelled).observe_quiet(x.before, x.step)  # a probability to write
    schemas = model.schemas(bound)
    assert any(s.probability is not None for s in schemas)
    authored = replace(read_authored(ROBOT), hazards=schemas)
    path = tmp_path / "learned.pddl"
    path.write_text(write_authored(authored))
    assert read_authored(path).hazards == schemas
    text = to_declarations(model, bound)
    assert text.startswith("; hazards learned from") and text.count(";@ (:hazard") == len(schemas)
    beside = tmp_path / "beside.pddl"
    plain = Path(ROBOT).read_text()
    beside.write_text(text + "\n" + plain[plain.index("(define"):])  # the domain's own PDDL, its hazards gone
    assert read_authored(beside).hazards == schemas
