"""What one episode measured, mission by mission, read off its trace.

``mission_metrics(events, authored)`` gives one dict per mission, in mission order:

- ``number``, ``name``; ``achieved`` (bool); ``reason``: why it failed ("" if achieved);
  ``attempts``: attempts made (a reset starts another);
- ``steps``, ``cost``: the steps executed and their cost, as ``RunSummary`` counts them:
  every step of the mission's plans but those of empowering plans (purpose ``empower``),
  which ``empowering`` and ``empowering_cost`` count;
- ``hazards``: the hazards met (a ``hazard`` event each); ``hazards_before``: those
  met in the missions before this one (the x of a learning curve); ``surprises``: the
  hazards that struck at a source the agent did not know of (not ``recurring``): a first
  encounter that went wrong; a hazard at a source it knew -- met itself before, or recalled
  from a memory -- is not a surprise;
- ``recalled``: facts recalled from a memory before the mission; ``recalled_from_others``:
  those another agent (of a fleet, or of an earlier run with another name) learned;
- ``replans``: plans made to recover (purpose ``recovery:<leg>``);
- ``planning_s``: the planner time of the mission's ``plan`` and ``contingencies`` events;
- ``empowering``: empowering actions executed; ``unlocked``: visibility predicates those
  switched on (``visibility`` events, cause ``empowering``);
- ``support_cost``: the support cost carried, the sum over every step executed (empowering
  ones too) of the support costs of the actions visible at that step: the mission's
  ``visible`` list, changed by each ``visibility`` event in trace order;
- ``start``, ``goal``: the mission's true start fluents (its first attempt's ``mission``
  event) and its goal as written; None if it was never reached.  ``optimum.with_optima``
  puts the mission's hazard-free optimum in their place in a batch's record.

``authored`` is the ``AuthoredDomain`` or, better, the ``Scenario``: with it a task with no
metric costs a step apiece (as the agent counts it), a cost that depends on the state is
evaluated in the traced state, and missions the episode never reached (it stopped) are
listed too, not achieved, with ``attempts`` 0.
"""

from __future__ import annotations

from typing import Any

from ..authoring.declarations import AuthoredDomain, Partition
from ..pddl import model as m
from ..pddl.semantics import Semantics, State


def mission_metrics(events: list[dict], authored: Any) -> list[dict]:
    """One dict per mission number, in order (see the module docstring)."""
    scenario = authored if hasattr(authored, "authored") else None
    domain: AuthoredDomain = scenario.authored if scenario is not None else authored
    costs = _Costs(domain, scenario)
    support = {r.action: r.support_cost for r in domain.roles}
    shows: dict[str, list[str]] = {}
    for r in domain.roles:
        if r.visibility and r.partition is not Partition.EMPOWERING:
            shows.setdefault(r.visibility, []).append(r.action)
    empowering = {r.action for r in domain.roles if r.partition is Partition.EMPOWERING}

    out: dict[int, dict] = {}
    current, visible, executing, state = None, set(), None, None
    for e in events:
        kind = e.get("type")
        if kind == "mission":
            current = e["number"]
            rec = out.setdefault(current, _blank(current))
            rec["name"] = e.get("name", rec["name"])
            rec["attempts"] = max(rec["attempts"], e.get("attempt", 1))
            if rec["start"] is None:  # where the mission started, not where a reset put it
                rec["start"], rec["goal"] = e.get("start"), e.get("goal")
            visible, executing, state = set(e.get("visible", ())), None, e.get("start")
        elif kind == "plan":
            rec = out.setdefault(e["mission"], _blank(e["mission"]))
            rec["planning_s"] += e.get("planner_s") or 0.0
            purpose = e.get("purpose", "")
            if purpose.startswith("recovery:"):
                rec["replans"] += 1
            if purpose != "fewest-hidden":  # a plan the agent executes (fewest-hidden only names Pred_v)
                executing = purpose
        elif kind == "contingencies":
            out.setdefault(e["mission"], _blank(e["mission"]))["planning_s"] += e.get("planner_s") or 0.0
        elif kind == "step":
            rec = out.setdefault(e["mission"], _blank(e["mission"]))
            name, args = _step(e["action"])
            rec["support_cost"] += sum(support.get(a, 0) for a in visible)
            cost = costs.of(name, args, state)
            if executing == "empower":
                rec["empowering_cost"] += cost
            else:
                rec["steps"] += 1
                rec["cost"] += cost
            if name in empowering:
                rec["empowering"] += 1
            state = e.get("state", state)
        elif kind == "hazard":
            rec = out.setdefault(e["mission"], _blank(e["mission"]))
            rec["hazards"] += 1
            rec["surprises"] += not e.get("recurring")
        elif kind == "recalled":
            rec = out.setdefault(e["mission"], _blank(e["mission"]))
            rec["recalled"] += len(e["facts"])
            rec["recalled_from_others"] += sum(bool(f.get("other_agent")) for f in e["facts"])
        elif kind == "visibility":
            for a in shows.get(e["predicate"], ()):
                (visible.add if e["on"] else visible.discard)(a)
            if e["on"] and str(e.get("cause", "")).startswith("empowering") and current is not None:
                out[current]["unlocked"] += 1
        elif kind == "reset":
            state = e.get("state", state)
        elif kind == "goal_achieved":
            rec = out.setdefault(e["mission"], _blank(e["mission"]))
            rec["achieved"], rec["reason"] = True, ""
        elif kind == "mission_failed":
            rec = out.setdefault(e["mission"], _blank(e["mission"]))
            rec["achieved"], rec["reason"] = False, e.get("reason", "")
    if scenario is not None:
        for i, mission in enumerate(scenario.missions, 1):
            out.setdefault(i, _blank(i, mission.name))
    missions = [out[k] for k in sorted(out)]
    before = 0
    for rec in missions:
        rec["hazards_before"] = before
        before += rec["hazards"]
        rec["planning_s"] = round(rec["planning_s"], 6)
    return missions


def _blank(number: int, name: str | None = None) -> dict:
    return {"number": number, "name": name or f"mission {number}", "achieved": False, "reason": "",
            "attempts": 0, "steps": 0, "cost": 0.0, "hazards": 0, "hazards_before": 0, "surprises": 0,
            "recalled": 0, "recalled_from_others": 0, "replans": 0,
            "planning_s": 0.0, "empowering": 0, "empowering_cost": 0.0, "unlocked": 0, "support_cost": 0,
            "start": None, "goal": None}


def _step(text: str) -> tuple[str, tuple[str, ...]]:
    words = text.strip().strip("()").split()
    return (words[0].lower(), tuple(w.lower() for w in words[1:])) if words else ("", ())


class _Costs:
    """The cost of an executed step: the action's constant ``(increase (total-cost) N)``; one a
    step for a task with no metric; else (a cost that depends on the state) evaluated in the
    traced state, which needs the scenario."""

    def __init__(self, domain: AuthoredDomain, scenario):
        self.scenario = scenario
        self.actions = {a.name: a for a in domain.domain.actions}
        self.constant: dict[str, float | None] = {name: _constant_cost(a.effect) for name, a in self.actions.items()}
        if scenario is not None:
            self.unit = scenario.problem.metric is None
        else:  # no problem to ask: a domain that never increases total-cost is counted in steps
            self.unit = all(c == 0.0 for c in self.constant.values())
        self._semantics: Semantics | None = None
        self._static: frozenset[m.Atom] | None = None

    def of(self, action: str, args: tuple[str, ...], state: list[str] | None) -> float:
        if self.unit:
            return 1.0
        c = self.constant.get(action, 0.0)
        if c is not None:
            return c
        if self.scenario is None or state is None:
            raise ValueError(f"the cost of '{action}' depends on the state: pass the scenario to mission_metrics")
        if self._semantics is None:
            self._semantics = Semantics(self.scenario.authored.domain, self.scenario.problem)
            fluents = set(self.scenario.authored.fluent_predicates)
            self._static = frozenset(a for a in self.scenario.true_state() if a.predicate not in fluents)
        before = State(self._static | {m.Atom(*_step(s)) for s in state})
        return self._semantics.apply(action, args, before).cost


def _constant_cost(effect) -> float | None:
    """The total-cost an effect adds, when it is a constant (None: it depends on the state)."""
    if isinstance(effect, m.Increase):
        if effect.function.name != "total-cost":
            return 0.0
        return float(effect.amount) if isinstance(effect.amount, (int, float)) else None
    if isinstance(effect, m.AndEffect):
        total = 0.0
        for part in effect.parts:
            c = _constant_cost(part)
            if c is None:
                return None
            total += c
        return total
    if isinstance(effect, (m.When, m.ForallEffect)):  # constant only if it adds no cost
        inner = _constant_cost(effect.effect)
        return 0.0 if inner == 0.0 else None
    return 0.0
