"""The hazard-trigger convention has one home, HazardSchema.counts_at: its cases as a table."""

import pytest

from antifragile_pddl.authoring.hazards import HazardSchema, Strikes
from antifragile_pddl.pddl import model as m

SLIP = HazardSchema("slip", (), m.Atom("oil"), m.Add(m.Atom("skidded")), triggers=("move", "turn"))
JOLT = HazardSchema("jolt", (), m.Atom("rough"), m.Add(m.Atom("jolted")))

# hazard, the plan's next action at the state (None: the path ends there, or the agent waits), counts?
CASES = [
    (SLIP, "move", True),   # triggered, and the next action is a trigger
    (SLIP, "turn", True),
    (SLIP, "crawl", False),  # triggered, another action follows
    (SLIP, None, False),  # triggered, at the goal state / waiting: not triggered
    (JOLT, "move", True),  # unrestricted: every state of the path
    (JOLT, "crawl", True),
    (JOLT, None, True),  # unrestricted: the goal state included
]


@pytest.mark.parametrize("hazard,next_action,counts", CASES,
                         ids=[f"{h.name}-{a}" for h, a, _ in CASES])
def test_counts_at(hazard, next_action, counts):
    assert hazard.counts_at(next_action) is counts


@pytest.mark.parametrize("hazard,actions,counts", [
    (SLIP, {"crawl", "move"}, True), (SLIP, {"crawl"}, False), (SLIP, set(), False),
    (JOLT, set(), True), (JOLT, {"crawl"}, True)])
def test_counts_before_any(hazard, actions, counts):
    assert hazard.counts_before_any(actions) is counts


def test_unrestricted_hazards_strike_after_steps():
    assert JOLT.strikes is Strikes.AFTER and SLIP.strikes is Strikes.INSTEAD
