"""An unlock set is obtainable only if it is usable: the analysis against the brute-force oracle.

Each random system has places, a visible action ``act-a``, a hidden action ``act-b`` (gated
by ``visible-act-b``) and an empowering action ``emp`` that moves the robot and makes
``act-b`` visible; hazards move it and may set or clear ``visible-act-b``.  It goes through
the whole pipeline as authored PDDL; the oracle (oracle.py: plans and walks enumerated, the
definition read literally) sees the explicit systems whose states are (place,
visible-act-b) pairs -- the visible-only one, and the one of the agent's own actions while it
sets out to obtain ``act-b`` (which is also "visible + act-b": the same actions).  Walks
that end on a one-way edge, or on an empowering step, are where obtaining strands the agent.
"""

from __future__ import annotations

from hypothesis import HealthCheck, event, example, given, settings
from hypothesis import strategies as st

import oracle
from place_systems import GAIN, KEEP, LOSS, Case, Schema, explicit_system, state, system_of, to_pddl
from antifragile_pddl.analysis import unlock as ul
from antifragile_pddl.analysis.evaluate import Evaluations
from antifragile_pddl.analysis.system import System
from antifragile_pddl.analysis.verdicts import Verdict

ACTION = {"a": "act-a", "b": "act-b", "e": "emp"}

DECLARATIONS = [";@ (:visible act-a)", ";@ (:hidden act-b)", ";@ (:empowering (emp :makes-visible (act-b)))"]


@st.composite
def cases(draw) -> Case:
    n = draw(st.integers(1, 4))
    place = st.integers(0, n - 1)
    edges = tuple(draw(st.lists(st.tuples(place, st.sampled_from("aabe"), place), max_size=8, unique=True)))
    schemas = []
    for k in range(draw(st.integers(0, 2))):
        trig = draw(st.none() | st.frozensets(st.sampled_from(sorted(ACTION.values())), min_size=1))
        vis = draw(st.sampled_from([GAIN, LOSS, KEEP, KEEP]))
        pairs = tuple(draw(st.lists(st.tuples(place, place), min_size=1, max_size=2, unique=True)))
        schemas.append(Schema(f"hz{k}", trig, vis, pairs))
    names = st.frozensets(st.sampled_from([s.name for s in schemas])) if schemas else st.just(frozenset())
    goal = st.frozensets(place, min_size=1)
    missions = [(draw(place), draw(goal), draw(names))]
    if draw(st.booleans()):
        missions.append((draw(st.none() | place), draw(goal), draw(names)))
    return Case(n, edges, tuple(schemas), tuple(missions))


def explicit(c: Case, empowering: bool) -> oracle.ExplicitSystem:
    """The visible-only system, or (``empowering``) the agent's own actions with ``emp`` added."""
    edges = []
    for s, a, t in c.edges:
        for v in (0, 1):
            if a == "a" or (a == "b" and v == 1):  # act-b applies only where it is visible
                edges.append(oracle.Edge(state(s, v), ACTION[a], state(t, v)))
            elif a == "e" and empowering:
                edges.append(oracle.Edge(state(s, v), "emp", state(t, 1)))
    return explicit_system(c, edges)


def build(c: Case) -> System:
    return system_of("obtain", *to_pddl(c, "obtain", ACTION, DECLARATIONS), list(c.missions))


def starts(c: Case, ex: oracle.ExplicitSystem) -> list[tuple[frozenset[int], frozenset[int]]]:
    """(starts, goal) per mission in ``ex``: a mission without a start starts where the previous
    one can end there."""
    out: list[tuple[frozenset[int], frozenset[int]]] = []
    for start, places, active in c.missions:
        goal = frozenset(state(p, v) for p in places for v in (0, 1))
        if start is not None:
            out.append((frozenset({state(start, 0)}), goal))
        else:
            prev_starts, prev_goal = out[-1]
            out.append((oracle.ends(ex, prev_starts, prev_goal, c.missions[len(out) - 1][2]), goal))
    return out


def expected(c: Case, unlocked: frozenset[str], target: str, everywhere: bool = False) -> bool:
    """The oracle's answer; ``everywhere``: every mission counts as needing the set."""
    visible, own = explicit(c, False), explicit(c, True)
    if not unlocked:  # nothing to obtain: the agent's actions are the visible ones, visible everywhere
        own, visible_u = visible, frozenset(range(visible.n))
    else:
        visible_u = frozenset(state(p, 1) for p in range(c.places))
    needed = [everywhere or oracle.needs(visible, s, g, active, target)
              for (s, g), (_, _, active) in zip(starts(c, visible), c.missions)]
    return oracle.obtainable(own, own, visible_u, starts(c, own), needed)


SETTINGS = dict(deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
TARGETS = {Verdict.ROBUST: "robust", Verdict.RESILIENT: "resilient"}


# With the visible actions alone the first mission has no plan, so the second cannot start and
# has no verdict of its own; obtaining act-b on the way, the robot may end the first at s1, from
# where the second's goal is out of reach: the second needs the set, and it is not usable there.
CANNOT_START = Case(4, ((0, "e", 1), (0, "e", 2), (2, "b", 3)), (),
                    ((0, frozenset({1, 2}), frozenset()), (None, frozenset({3}), frozenset())))


@settings(max_examples=300, **SETTINGS)
@given(cases())
@example(CANNOT_START)
def test_obtainable_on_the_graph_is_the_definition(c: Case) -> None:
    system = build(c)
    ev = Evaluations(system)
    for unlocked in (frozenset(), frozenset({"act-b"})):
        for target, name in TARGETS.items():
            got = ul.obtainable(system, unlocked, ev, target)
            want = expected(c, unlocked, name)
            event(f"{sorted(unlocked)} {name}: {want}")
            assert got is want, (sorted(unlocked), name, c)


@settings(max_examples=12, **SETTINGS)
@given(cases())
def test_obtainable_by_the_planner_is_the_definition(c: Case) -> None:
    # past the state limit (0: nothing is explored) every mission needs the set; a mission without a start has starts
    # only the graph can enumerate, so the planner does not answer for it
    system = build(c)
    got = ul.obtainable(system, frozenset({"act-b"}), Evaluations(system, limit=0), Verdict.RESILIENT)
    event(f"planner: {got}")
    if any(start is None for start, _, _ in c.missions):
        assert got is None or got is False, c
        if got is False:  # a proof from a mission with a start
            assert not expected(c, frozenset({"act-b"}), "resilient", everywhere=True), c
        return
    assert got is expected(c, frozenset({"act-b"}), "resilient", everywhere=True), c
