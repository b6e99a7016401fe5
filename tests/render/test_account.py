"""The readable account, line by line, from hand-made trace events."""

from __future__ import annotations

from antifragile_pddl.render.account import lines


def _hazard(step: int) -> dict:
    return {"type": "hazard", "mission": 1, "step": step, "action": "(move c3 c4)", "expected": ["(at c4)"],
            "actual": ["(at c2)"], "observed": ["(at c2)"], "hazard": "skid", "hazard_class": "slippery",
            "class_known": False, "source": ["(at c3)"], "camera": []}


def _plan(hidden: int) -> dict:
    return {"type": "plan", "mission": 1, "purpose": "mission", "actions": ["(move a b)", "(crawl b c)"],
            "visible": ["move", "crawl"], "mode": "robust", "cost": 4, "hidden_steps": hidden, "note": ""}


def test_a_hazard_is_at_the_step_the_trace_gives():
    # the step events' index and the hazard's step are 0-based within the plan: the account says the same N
    trace = [{"type": "step", "mission": 1, "index": i, "action": "(move x y)", "state": []} for i in range(6)]
    trace.append(_hazard(5))
    text = [line for e in trace for line in lines(e)]  # as afplan run prints them, event by event
    assert text[0] == "  HAZARD at step 5 of the plan, (move c3 c4): skid"
    assert not any("step 6" in line for line in text)


def test_hidden_steps_are_counted_in_words():
    assert lines(_plan(1))[0] == ("  plan (mission, robust): 2 steps, 1 hidden step, cost 4; "
                                  "visible: move crawl")
    assert ", 2 hidden steps," in lines(_plan(2))[0]
    assert "hidden" not in lines(_plan(0))[0]
    assert not any("of hidden actions" in line for h in (0, 1, 2) for line in lines(_plan(h)))


def test_an_interrupt_is_said_as_such():
    old = {"type": "stopped", "reason": "KeyboardInterrupt: ", "elapsed_s": 1.0}
    new = {"type": "stopped", "reason": "interrupted (Ctrl-C)", "elapsed_s": 1.0}
    assert lines(old) == lines(new) == ["\nrun stopped: interrupted (Ctrl-C)"]
    failure = {"type": "stopped", "reason": "planner failure: timeout", "elapsed_s": 1.0}
    assert lines(failure) == ["\nrun stopped: planner failure: timeout"]


def test_an_escalation_is_told_with_the_trace_step():
    e = {"type": "escalation", "mission": 2, "step": 4, "hazard": "gust", "from": "resilient", "to": "robust",
         "reason": "gust struck again at a known source"}
    assert lines(e) == ["  ESCALATION at step 4 of the plan, gust again: resilient -> robust "
                        "(gust struck again at a known source)"]


def test_counts_agree_in_number():
    one = {"type": "goal_achieved", "mission": 1, "steps": 1, "cost": 1.0, "hazards": 1}
    two = {"type": "goal_achieved", "mission": 1, "steps": 2, "cost": 2.5, "hazards": 0}
    assert lines(one) == ["  goal achieved: 1 step, cost 1, 1 hazard"]
    assert lines(two) == ["  goal achieved: 2 steps, cost 2.5, 0 hazards"]


def test_the_run_line_names_the_domain_and_problem_when_the_trace_does():
    run = {"type": "run", "scenario": "s.toml", "seed": 1, "design": "antifragile", "strategy": "rejoin",
           "recommendation": "<now, all, robust>"}
    assert lines(run)[0].startswith("afplan run: s.toml -- seed 1")
    assert lines({**run, "domain": "d.pddl", "problem": "p.pddl"})[0].startswith("afplan run: s.toml (d.pddl, p.pddl)")


def test_steps_are_not_told():
    assert lines({"type": "step", "mission": 1, "index": 0, "action": "(move a b)", "state": []}) == []


def test_memory_and_learning_events_are_told():
    recalled = {"type": "recalled", "mission": 2, "facts": [
        {"kind": "source", "key": "(oil c1_1)", "agent": "agent-2", "run": "f", "other_agent": True},
        {"kind": "source", "key": "(oil c2_1)", "agent": "agent-1", "run": "f", "other_agent": False},
        {"kind": "class", "key": "{...}", "agent": "agent-2", "run": "f", "other_agent": True}]}
    out = lines(recalled)
    assert out[0] == "  memory: recalled 3 facts (1 hazard class, 2 known sources), from agent-2"
    assert "    source (oil c1_1)  [from agent-2]" in out and "    source (oil c2_1)" in out
    assert lines({"type": "remembered", "mission": 1, "facts": [{"kind": "avoid", "key": "oil-slip"}]}) == \
        ["  memory: wrote 1 avoided hazard"]
    learned = {"type": "learned", "mission": 1, "step": 1, "strikes": 2, "quiet": 1, "declarations": "",
               "hazards": [{"name": "h1", "hazard_class": "c", "bound": "sound"}]}
    assert lines(learned) == ["  learned from 2 strikes and 1 quiet step: h1 (sound)"]


def test_recalled_learned_hazards_are_told_once_a_name_the_latest_version():
    def learned(name, bound):
        return {"kind": "learned", "key": f"{name}-{bound}", "name": name, "bound": bound, "agent": "trainee",
                "run": "t", "other_agent": True}
    recalled = {"type": "recalled", "mission": 1, "facts": [
        learned("slip", "sound"), learned("slip", "complete"), learned("skid", "sound"),
        {"kind": "class", "key": "{...}", "agent": "trainee", "run": "t", "other_agent": True},
        {"kind": "class", "key": "{....}", "agent": "trainee", "run": "t", "other_agent": True}]}
    out = lines(recalled)
    assert out[0] == "  memory: recalled 5 facts (2 hazard classes, 3 learned hazards), from trainee"
    assert out[-2:] == ["    learned hazard slip (complete; 1 earlier version set aside)  [from trainee]",
                        "    learned hazard skid (sound)  [from trainee]"]
