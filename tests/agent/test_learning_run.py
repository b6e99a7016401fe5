"""``afplan run --hazards learn``: the world keeps the declared hazards, the agent is told none
and learns them from the deviations it observes (real Fast Downward, no mocks)."""

from __future__ import annotations

import json
import re

import pytest

from antifragile_pddl.agent import designs
from antifragile_pddl.agent.game import load, options_for, run_game
from antifragile_pddl.planning.solve import PlanRequest

from conftest import ROOT, afplan, read_trace, without_timings

DOMAIN = "domains/robot/domain.pddl"
REQUEST = PlanRequest(config="optimal")
SPILL_A = {"c1_1", "c2_1", "c3_1", "c1_0", "c2_0", "c3_0"}
SPILL_B = {"c2_4", "c2_5"}


def _events(run, type_, **match):
    return [e for e in run.trace.events if e["type"] == type_ and all(e.get(k) == v for k, v in match.items())]


def _sources(declarations: str) -> list[str]:
    return re.findall(r":source (\(and[^\n]*)", declarations)


@pytest.fixture(scope="module")
def case():
    return load(str(ROOT / DOMAIN), None)


@pytest.fixture(scope="module")
def learning(case):
    return run_game(case, options_for(case, designs.ANTIFRAGILE, hazards="learn"), REQUEST, seed=1)


@pytest.fixture(scope="module")
def visible_only(case):
    return run_game(case, options_for(case, designs.VISIBLE_ONLY), REQUEST, seed=1)


def test_the_agent_is_told_no_hazard_and_meets_the_first_spill_as_unknown(learning):
    run = learning.trace.events[0]
    assert run["type"] == "run" and run["hazards"] == "learn"
    first_plan = _events(learning, "plan")[0]
    assert first_plan["mode"] == "no known hazards" and first_plan["hazard_bound"] is None
    first_hazard = _events(learning, "hazard")[0]
    assert first_hazard["mission"] == 1 and not first_hazard["class_known"]
    assert first_hazard["action"].startswith("(move c1_1")  # the first step onto spill A's oil
    assert not any(h in json.dumps(learning.trace.events) for h in ("oil-slip", "ice-slip", "sand-slip"))
    # learned from that very deviation, before it was identified: the schema is the learner's
    types = [e["type"] for e in learning.trace.events]
    assert types.index("learned") < types.index("hazard")
    learned = _events(learning, "learned")[0]
    assert learned["strikes"] == 1 and [h["name"] for h in learned["hazards"]] == [first_hazard["hazard"]]
    assert learned["hazards"][0]["hazard_class"] == first_hazard["hazard_class"]
    (source,) = _sources(learned["declarations"])
    assert "(oil ?from)" in source  # what the camera recognised around it, true before the slip
    # a complete (and) would forbid every move: the sound bound until a quiet step forces a literal
    assert learned["hazards"][0]["bound"] == "sound"


def test_it_learns_the_oil_as_the_complete_source_and_later_plans_around_it(learning, visible_only):
    assert learning.all_achieved  # every mission, the ones visible-only cannot achieve among them
    assert not any(o.achieved for o in visible_only.summary.missions)
    complete = [(e, h) for e in _events(learning, "learned") for h in e["hazards"] if h["bound"] == "complete"]
    assert complete, "no learned source named a literal"
    e, h = complete[0]
    named = dict(zip((x["name"] for x in e["hazards"]), _sources(e["declarations"])))
    assert named[h["name"]].endswith("(oil ?from))")  # the trigger's precondition, then the oil
    last = _events(learning, "learned")[-1]
    assert any(s.endswith("(ice ?from))") for s in _sources(last["declarations"]))  # and the ice, of one class
    assert len({x["hazard_class"] for x in last["hazards"] if x["bound"] == "complete"}) == 1
    # mission 3 returns over spill B, learned in mission 2: planned against the complete bound,
    # it crosses B with the small actions (no move from a known oil cell) and meets no hazard,
    # where the visible-only agent slips there again
    plans = _events(learning, "plan", mission=3)
    assert plans and all(p["hazard_bound"] in ("complete", "mixed") for p in plans)
    moves_from = {re.match(r"\(move (\S+)", a).group(1) for p in plans for a in p["actions"] if a.startswith("(move ")}
    assert not moves_from & SPILL_B
    hazards = {o.number: o.hazards for o in learning.summary.missions}
    seen_by_visible_only = {o.number: o.hazards for o in visible_only.summary.missions}
    assert hazards[3] == 0 < seen_by_visible_only[3]
    assert sum(hazards.values()) == len(_events(learning, "hazard"))
    assert {e["hazard_bound"] for e in _events(learning, "plan")} >= {None, "sound", "mixed"}


def test_the_cli_learns_with_the_same_trace_for_the_same_seed(tmp_path, learning):
    trace = tmp_path / "learn.jsonl"
    r = afplan("run", DOMAIN, "--hazards", "learn", "--seed", "1", "--json", "--trace", str(trace))
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["exit"] == 0 and out["seed"] == 1 and all(m["achieved"] for m in out["missions"])
    assert out["hazards"] == len(_events(learning, "hazard"))
    events = read_trace(trace)
    paths = ("scenario", "domain", "problem")
    strip = lambda e: {k: v for k, v in without_timings(e).items() if e["type"] != "run" or k not in paths}
    assert [strip(e) for e in events] == [strip(e) for e in learning.trace.events]


def test_without_learning_the_trace_is_as_it_was(tmp_path, case):
    """The default (and --hazards declared) plays the declared game: no learning key, no
    learned event, and the same trace as the code path without the option."""
    traces = {}
    for name, extra in (("default", ()), ("declared", ("--hazards", "declared"))):
        path = tmp_path / f"{name}.jsonl"
        r = afplan("run", DOMAIN, "--seed", "1", "--trace", str(path), *extra)
        assert r.returncode == 0, r.stderr
        traces[name] = path.read_text()
    assert traces["default"] == traces["declared"] or \
        [without_timings(json.loads(x)) for x in traces["default"].splitlines()] == \
        [without_timings(json.loads(x)) for x in traces["declared"].splitlines()]
    direct = run_game(case, options_for(case, designs.ANTIFRAGILE), REQUEST, seed=1).trace.events
    events = read_trace(tmp_path / "default.jsonl")
    assert [without_timings(e) for e in events[1:]] == [without_timings(e) for e in direct[1:]]
    assert not any(e["type"] == "learned" or "hazard_bound" in e or "hazards" in e and e["type"] == "run"
                   for e in events)
    assert any(e["type"] == "hazard" and e["hazard"] == "oil-slip" for e in events)


def test_the_learning_design_runs_the_learning_agent(case):
    spec = designs.design("antifragile-learning")
    assert spec.learn and spec.mechanisms.unlocking and spec.mechanisms.identifies
    assert options_for(case, spec).learning
    assert not options_for(case, designs.design("antifragile")).learning
