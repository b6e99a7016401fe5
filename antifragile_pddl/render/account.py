"""A readable account of a run, written from its trace.

Step numbers are the trace's own, so a reader can find the line in the trace:
0-based and counted within the plan being executed -- a step event's ``index``
and a hazard event's ``step`` (the account does not print step events, but the
numbers it gives are theirs).  Counts ("10 steps") are counts.
"""

from __future__ import annotations

import collections

from typing import Any


def _state(atoms: list[str]) -> str:
    return " ".join(atoms)


def plural(n: int, word: str) -> str:
    if n == 1:
        return f"{n} {word}"
    return f"{n} {word}{'es' if word.endswith(('s', 'sh', 'ch', 'x')) else 's'}"


def stop_reason(reason: str) -> str:
    """Why a run stopped, in words (older traces wrote an interrupt as 'KeyboardInterrupt: ')."""
    return "interrupted (Ctrl-C)" if reason.startswith("KeyboardInterrupt") else reason


def lines(e: dict[str, Any]) -> list[str]:
    """The account of one event (empty for events a reader can skip, such as steps)."""
    write = _WRITERS.get(e["type"])
    return write(e) if write else []


def _run(e) -> list[str]:
    files = f" ({e['domain']}, {e['problem']})" if e.get("domain") and e.get("problem") else ""
    return [f"afplan run: {e['scenario']}{files} -- seed {e['seed']}, {e['design']} agent, "
            f"strategy {e['strategy']}, recommendation {e['recommendation']}"]


def _mission(e) -> list[str]:
    again = f" (attempt {e['attempt']})" if e["attempt"] > 1 else ""
    return [f"\nmission {e['number']}{again}: {e['name']} -- goal {e['goal']}",
            f"  start: {_state(e['start'])}; visible: {' '.join(e['visible'])}"]


def _plan(e) -> list[str]:
    note = f"; {e['note']}" if e.get("note") else ""
    for hazard, actions in (e.get("forbidden") or {}).items():  # domain knowledge, in a met hazard's area
        note += f"; {' '.join(actions)} not used where {hazard} strikes"
    mode = f", {e['mode']}" if e.get("mode") else ""
    hidden = f", {plural(e['hidden_steps'], 'hidden step')}" if e["hidden_steps"] else ""
    visible = " ".join(e["visible"]) or "no action visible (empowering actions only)"
    return [f"  plan ({e['purpose']}{mode}{note}): {plural(len(e['actions']), 'step')}{hidden}, "
            f"cost {e['cost']:g}; visible: {visible}", "    " + (" ".join(e["actions"]) or "(no step: it holds already)")]


def _hazard(e) -> list[str]:
    what = e["hazard"] or "an unexplained change"
    if e.get("class_known"):
        what += f" -- of the known class '{e['hazard_class']}'"
    if "expected" not in e:  # a learner of no model (design q-learning) predicts nothing
        return [f"  HAZARD at step {e['step']}, {e['action']}: {what}", f"    actual   {_state(e['actual'])}"]
    out = [f"  HAZARD at step {e['step']} of the plan, {e['action']}: {what}",
           f"    expected {_state(e['expected'])}",
           f"    actual   {_state(e['actual'])}   (observed: {_state(e['observed'])})"]
    if e.get("camera"):
        out.append(f"    camera: {_state(e['camera'])}")
    if e.get("cost_violation"):
        c = e["cost_violation"]
        out.append(f"    cost violation: {e['action'].strip('()')} cost {c['executed']:g}, "
                   f"expected {c['expected']:g}")
    return out


def _escalation(e) -> list[str]:
    why = f" ({e['reason']})" if e.get("reason") else ""
    return [f"  ESCALATION at step {e['step']} of the plan, {e['hazard']} again: "
            f"{e['from']} -> {e['to']}{why}"]


def _analysis(e) -> list[str]:
    fresh = "fresh analysis" if e["fresh"] else f"known class '{e['hazard_class']}', no fresh analysis"
    return [f"  analysis: {e['hazard']} (class {e['hazard_class']}), handle {', '.join(e['handle'])}: "
            f"<{e['when']}, {e['duration']}, {e['mode']}>; {fresh}"]


def _goal_achieved(e) -> list[str]:
    return [f"  goal achieved: {plural(e['steps'], 'step')}, cost {e['cost']:g}, {plural(e['hazards'], 'hazard')}"]


def _end(e) -> list[str]:
    return [f"\n{e['achieved']}/{e['missions']} missions achieved; visible at the end: "
            f"{' '.join(e['visible'])}; {e['elapsed_s']:.1f} s"]


_FACT_WORDS = {"source": "known source", "hazard": "hazard record", "avoid": "avoided hazard",
               "class": "hazard class", "escalation": "escalation", "unlocked": "unlocked predicate",
               "learned": "learned hazard"}


def _facts(facts: list[dict]) -> str:
    kinds = collections.Counter(f["kind"] for f in facts)
    return ", ".join(plural(n, _FACT_WORDS.get(k, k)) for k, n in sorted(kinds.items()))


def _recalled(e) -> list[str]:
    facts = e["facts"]
    others = sorted({f["agent"] for f in facts if f["other_agent"]})
    out = [f"  memory: recalled {plural(len(facts), 'fact')} ({_facts(facts)})"
           + (f", from {' '.join(others)}" if others else ", from earlier runs")]
    out += [f"    {f['kind']} {f['key']}" + (f"  [from {f['agent']}]" if f["other_agent"] else "")
            for f in facts if f["kind"] in ("source", "class", "unlocked") and len(f["key"]) < 80]
    learned: dict[str, list[dict]] = {}
    for f in facts:  # in the order learned: the last of a name is the one the agent plans with
        if f["kind"] == "learned":
            learned.setdefault(f["name"], []).append(f)
    for name, versions in learned.items():
        f = versions[-1]
        earlier = f"; {plural(len(versions) - 1, 'earlier version')} set aside" if len(versions) > 1 else ""
        out.append(f"    learned hazard {name} ({f['bound']}{earlier})"
                   + (f"  [from {f['agent']}]" if f["other_agent"] else ""))
    return out


def _remembered(e) -> list[str]:
    return [f"  memory: wrote {_facts(e['facts'])}"]


def _learned(e) -> list[str]:
    schemas = ", ".join(f"{h['name']} ({h['bound']})" for h in e["hazards"]) or "none yet"
    return [f"  learned from {plural(e['strikes'], 'strike')} and {plural(e['quiet'], 'quiet step')}: {schemas}"]


_WRITERS = {
    "recalled": _recalled, "remembered": _remembered, "learned": _learned,
    "run": _run, "mission": _mission, "plan": _plan, "hazard": _hazard, "escalation": _escalation,
    "analysis": _analysis, "goal_achieved": _goal_achieved, "end": _end,
    "visibility": lambda e: [f"  visibility: {e['predicate']} {'on' if e['on'] else 'off'} "
                             f"({e['cause']}: {e['reason']})"],
    "reset": lambda e: [f"  reset to waypoint {e['waypoint']}: {_state(e['state'])}"],
    "mission_failed": lambda e: [f"  MISSION FAILED: {e['reason']}"],
    "stopped": lambda e: [f"\nrun stopped: {stop_reason(e['reason'])}"],
}
