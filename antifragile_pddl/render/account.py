"""A readable account of a run, written from its trace."""

from __future__ import annotations

from typing import Any, Iterable


def _state(atoms: list[str]) -> str:
    return " ".join(atoms)


def account(events: Iterable[dict[str, Any]]) -> list[str]:
    """One line (or a few) per event that matters to a reader."""
    return [line for e in events for line in lines(e)]


def lines(e: dict[str, Any]) -> list[str]:
    """The account of one event (empty for events a reader can skip, such as steps)."""
    out: list[str] = []
    t = e["type"]
    if t == "run":
        out.append(f"afplan run: {e['scenario']} -- seed {e['seed']}, {e['design']} agent, "
                   f"strategy {e['strategy']}, recommendation {e['recommendation']}")
    elif t == "mission":
        again = f" (attempt {e['attempt']})" if e["attempt"] > 1 else ""
        out.append(f"\nmission {e['number']}{again}: {e['name']} -- goal {e['goal']}")
        out.append(f"  start: {_state(e['start'])}; visible: {' '.join(e['visible'])}")
    elif t == "plan":
        note = f"; {e['note']}" if e.get("note") else ""
        mode = f", {e['mode']}" if e.get("mode") else ""
        n, hidden = len(e["actions"]), e["hidden_steps"]
        visible = " ".join(e["visible"]) or "no action visible (empowering actions only)"
        of_hidden = f", {hidden} of hidden actions" if hidden else ""
        out.append(f"  plan ({e['purpose']}{mode}{note}): {n} step{'s' * (n != 1)}{of_hidden}, "
                   f"cost {e['cost']:g}; visible: {visible}")
        out.append("    " + " ".join(e["actions"]))
    elif t == "hazard":
        what = e["hazard"] or "an unexplained change"
        if e.get("class_known"):
            what += f" -- of the known class '{e['hazard_class']}'"
        out.append(f"  HAZARD at step {e['step'] + 1} {e['action']}: {what}")
        out.append(f"    expected {_state(e['expected'])}")
        out.append(f"    actual   {_state(e['actual'])}   (observed: {_state(e['observed'])})")
        if e.get("camera"):
            out.append(f"    camera: {_state(e['camera'])}")
    elif t == "analysis":
        fresh = "fresh analysis" if e["fresh"] else f"known class '{e['hazard_class']}', no fresh analysis"
        out.append(f"  analysis: {e['hazard']} (class {e['hazard_class']}), handle {', '.join(e['handle'])}: "
                   f"<{e['when']}, {e['duration']}, {e['mode']}>; {fresh}")
    elif t == "visibility":
        out.append(f"  visibility: {e['predicate']} {'on' if e['on'] else 'off'} ({e['cause']}: {e['reason']})")
    elif t == "reset":
        out.append(f"  reset to waypoint {e['waypoint']}: {_state(e['state'])}")
    elif t == "goal_achieved":
        n = e["hazards"]
        out.append(f"  goal achieved: {e['steps']} steps, cost {e['cost']:g}, {n} hazard{'s' * (n != 1)}")
    elif t == "mission_failed":
        out.append(f"  MISSION FAILED: {e['reason']}")
    elif t == "end":
        out.append(f"\n{e['achieved']}/{e['missions']} missions achieved; visible at the end: "
                   f"{' '.join(e['visible'])}; {e['elapsed_s']:.1f} s")
    elif t == "stopped":
        out.append(f"\nrun stopped: {e['reason']}")
    return out
