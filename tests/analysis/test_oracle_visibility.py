"""Act_v follows the state's visibility: the analysis against the brute-force oracle on random
systems whose hazards make a hidden action visible (or invisible).

Each random system has places, a visible action ``act-a`` and a hidden action ``act-b``
(gated by ``visible-act-b``), and hazards that move the robot and may set or clear
``visible-act-b``.  It goes through the whole pipeline as authored PDDL; the oracle
(analysis/oracle.py, the definitions read literally) sees the explicit system whose
states are (place, visible-act-b) pairs: ``act-b`` leaves only states where it is
visible, as the agent's Act_v does.
"""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import oracle
from place_systems import GAIN, KEEP, LOSS, Case, Schema, explicit_system, state, system_of, to_pddl
from antifragile_pddl.analysis.verdicts import Properties
from antifragile_pddl.analysis.evaluate import evaluate
from antifragile_pddl.analysis.system import System
DECLARATIONS = [";@ (:visible act-a)", ";@ (:hidden act-b)"]


@st.composite
def cases(draw) -> Case:
    n = draw(st.integers(1, 4))
    place = st.integers(0, n - 1)
    edges = tuple(draw(st.lists(st.tuples(place, st.sampled_from("ab"), place), max_size=7, unique=True)))
    schemas = []
    for k in range(draw(st.integers(1, 3))):
        trig = draw(st.none() | st.frozensets(st.sampled_from(["act-a", "act-b"]), min_size=1))
        vis = draw(st.sampled_from([GAIN, GAIN, LOSS, KEEP]))
        pairs = tuple(draw(st.lists(st.tuples(place, place), min_size=1, max_size=3, unique=True)))
        schemas.append(Schema(f"hz{k}", trig, vis, pairs))
    names = st.frozensets(st.sampled_from([s.name for s in schemas]))
    goal = st.frozensets(place, min_size=1)
    missions = [(draw(place), draw(goal), draw(names))]
    if draw(st.booleans()):
        missions.append((draw(st.none() | place), draw(goal), draw(names)))
    return Case(n, edges, tuple(schemas), tuple(missions))


def explicit(c: Case) -> oracle.ExplicitSystem:
    edges = []
    for s, a, t in c.edges:
        for v in (0, 1):
            if a == "a" or v == 1:  # act-b applies only where it is visible
                edges.append(oracle.Edge(state(s, v), f"act-{a}", state(t, v)))
    return explicit_system(c, edges)


def build(c: Case) -> System:
    return system_of("vis", *to_pddl(c, "vis", {"a": "act-a", "b": "act-b"}, DECLARATIONS), list(c.missions))


def explicit_id(system: System, s: int) -> int:
    atoms = {str(a) for a in system.ground.fluents(s)}
    p = next(int(a[5:-1]) for a in atoms if a.startswith("(at s"))
    return state(p, int("(visible-act-b)" in atoms))


SETTINGS = dict(deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


@settings(max_examples=200, **SETTINGS)
@given(cases())
def test_verdicts_follow_the_visibility_hazards_give_and_take(c: Case) -> None:
    system = build(c)
    ex = explicit(c)
    e = evaluate(system, system.visible_only())
    assert e.complete
    prev_ends: frozenset[int] = frozenset()
    for res, (start, goal_places, active) in zip(e.result.missions, c.missions):
        goal = frozenset(state(p, v) for p in goal_places for v in (0, 1))
        starts = frozenset({state(start, 0)}) if start is not None else prev_ends
        per = [oracle.classify_start(ex, s, goal, active) for s in starts]
        want = Properties(any(v.fragile for v in per), all(v.robust for v in per), all(v.resilient for v in per))
        assert {explicit_id(system, e.graph.states[i]) for i in res.starts} == set(starts), (res.name, c)
        assert res.properties == want, (res.name, c)
        ends = oracle.ends(ex, starts, goal, active)
        assert {explicit_id(system, e.graph.states[i]) for i in res.ends} == set(ends), (res.name, c)
        prev_ends = ends
