"""An analysis as the JSON object of ``afplan classify --json``, and as readable text."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from .deep import DeepResult, MissionDepth, depth_label

if TYPE_CHECKING:  # the one-step analysis is imported only when it is asked for (classify --ask)
    from .analyze import Analysis, PlanReport
    from .ground import GroundTask
    from .system import System
    from .unlock import Unlock
    from .verdicts import Properties, Witness


def to_json(a: Analysis | None, deep: DeepResult | None = None, policy: dict[str, Any] | None = None,
            system: System | None = None) -> dict[str, Any]:
    """The analysis as JSON; with ``deep`` (``--depth``) the deep verdicts too, and the size
    and kind of ``policy`` (the chosen mission's: its ``kind`` and ``size``, None: none).
    Without ``a`` (the one-step analysis not asked) only the deep verdicts of ``system``."""
    if a is None:
        out = {"source": system.source, "hazards_known": system.knowledge.value, "asked": sorted(deep.asked)}
    else:
        out = _one_step_json(a)
    if deep is not None:
        out.update(_deep_json(deep, policy))
    return out


def _deep_json(d: DeepResult, policy: dict[str, Any] | None) -> dict[str, Any]:
    return {
        "depth": depth_label(d.depth) if d.depth is None else d.depth,
        "k_resilient": d.k_resilient,
        "strong_cyclic": d.strong_cyclic,
        "strong": d.strong,
        "policy_kind": policy["kind"] if policy else None,
        "policy_size": policy["size"] if policy else None,
        "deep": {"actions": d.choice.label, "complete": d.complete,
                 "missions": [_deep_mission(m) for m in d.missions]},
    }


def _deep_mission(m: MissionDepth) -> dict[str, Any]:
    g = m.graph
    return {"name": m.name, "states": len(g) if g else None, "expanded": g.expanded if g else None,
            "steps": g.n_steps if g else None, "outcomes": g.n_outcomes if g else None,
            "complete": g.complete if g else False, "levels": list(m.levels), "levels_stable": m.stable,
            "k_resilient": m.k_resilient, "strong_cyclic": m.strong_cyclic, "strong": m.strong,
            "policy_kind": m.policy.kind if m.policy else None, "policy_size": m.policy.size if m.policy else None,
            "searched_policy_size": len(m.searched.policy) if m.searched else None,
            "searched_states": m.touched, "decided_by": "state graph" if g else "policy search" if m.touched else None}


def _one_step_json(a: Analysis) -> dict[str, Any]:
    task = a.system.ground
    g = a.visible.graph
    return {
        "source": a.system.source,
        "hazards_known": a.system.knowledge.value,
        "complete": a.complete,
        "visible": a.properties.as_dict(),
        "antifragile": a.antifragile,
        "antifragile_by_design": a.antifragile_by_design,
        "pathological": a.pathological,
        "min_unlock_robust": _names(a.unlock_robust),
        "min_unlock_resilient": _names(a.unlock_resilient),
        "unlock": {"robust": _unlock(a.unlock_robust), "resilient": _unlock(a.unlock_resilient)},
        "after_unlock": a.after.as_dict(),
        "after_unlock_set": list(a.after_set) if a.after_set is not None else None,
        "after_unlock_found": a.after_found,
        "witnesses": [_witness(task, w) for w in (a.visible.result.witnesses if a.visible.result else ())],
        "missions": [{"name": r.name, "starts": len(r.starts), "ends": len(r.ends),
                      "without_plan": r.without_plan, **r.properties.as_dict()}
                     for r in (a.visible.result.missions if a.visible.result else ())],
        "plan": _plan(task, a.plan),
        "states": len(g),
        "expanded": g.expanded,
        "edges": g.n_edges,
        "hazards": g.n_hazards,
        "notes": list(a.notes),
    }


def _names(u: Unlock) -> list[str] | None:
    return list(u.hidden) if u.hidden is not None and u.verified else None


def _unlock(u: Unlock) -> dict[str, Any]:
    return {"hidden": list(u.hidden) if u.hidden is not None else None, "empowering": list(u.empowering),
            "support_cost": u.support_cost, "method": u.method.value, "proven_minimal": u.proven,
            "verified": u.verified, "sets_checked": u.checked,
            "after": u.properties.as_dict() if u.properties else None, "note": u.note,
            "obtainable": u.obtainable,
            "obtainable_hidden": list(u.obtainable_hidden) if u.obtainable_hidden is not None else None,
            "obtainable_proven": u.obtainable_proven}


def _witness(task: GroundTask, w: Witness) -> dict[str, Any]:
    h = task.hazards[w.hazard] if w.hazard is not None else None
    return {
        "kind": w.kind.value,
        "mission": w.mission,
        "start": task.show(w.start) if w.start is not None else None,
        "plan": [str(task.actions[i]) for i in w.plan],
        "position": w.position,
        "state": task.show(w.state) if w.state is not None else None,
        "hazard": str(h) if h else None,
        "triggers": sorted(h.triggers) if h and h.triggers is not None else None,
        "action": str(task.actions[w.action]) if w.action is not None else None,
        "consequence": task.show(w.consequence) if w.consequence is not None else None,
        "goal_reachable_from_consequence": w.recoverable,
    }


def _plan(task: GroundTask, p: PlanReport | None) -> dict[str, Any] | None:
    if p is None:
        return None
    out: dict[str, Any] = {"source": p.source, "mission": p.mission, "actions": p.choice.label,
                           "steps": [str(task.actions[i]) for i in p.steps], "note": p.note}
    if p.classification is not None:
        out.update(p.classification.properties.as_dict())
        out["hazards_on_path"] = [_witness(task, w) for w in p.classification.hazards]
    return out


# ---------------------------------------------------------------- text


def _verdicts(p: Properties) -> str:
    def one(value: bool | None, word: str) -> str:
        return f"{word}?" if value is None else (word if value else f"not {word}")
    return ", ".join((one(p.fragile, "fragile"), one(p.robust, "robust"), one(p.resilient, "resilient")))


def to_text(a: Analysis) -> str:
    task = a.system.ground
    g = a.visible.graph
    size = (f"{len(g)} states, {g.n_hazards} hazard transitions" if g.complete else
            f"state limit reached after {len(g)} states: verdicts from the planner")
    lines = [f"visible actions: {_verdicts(a.properties)} ({size}, hazards {a.system.knowledge.value})"]
    for r in (a.visible.result.missions if a.visible.result else ()):
        extra = f", {r.without_plan} without any plan" if r.without_plan else ""
        lines.append(f"  mission '{r.name}' ({len(r.starts)} start state{'s' * (len(r.starts) != 1)}{extra}): "
                     f"{_verdicts(r.properties)}")
    for w in (a.visible.result.witnesses if a.visible.result else ()):
        lines.append("  " + _witness_text(task, w))
    for u in (a.unlock_robust, a.unlock_resilient):
        lines += _unlock_text(u)
    lines.append(_after_text(a))
    lines.append(f"antifragile: {_antifragile_text(a)}")
    if a.plan is not None:
        p = a.plan
        if p.classification is None:
            lines.append(f"plan ({p.source}): {p.note}")
        else:
            lines.append(f"plan ({p.source}, {len(p.steps)} steps, {p.choice.label}): "
                         f"{_verdicts(p.classification.properties)}")
            for w in p.classification.hazards:
                lines.append("  " + _witness_text(task, w))
    lines += [f"note: {n}" for n in a.notes]
    return "\n".join(lines)


def _witness_text(task: GroundTask, w: Witness) -> str:
    plan = " ".join(str(task.actions[i]) for i in w.plan)
    head = f"{w.kind.value}" + (f" in '{w.mission}'" if w.mission else "")
    if w.hazard is None:
        start = " ".join(task.show(w.start)) if w.start is not None else ""
        return f"{head}: from {start}" + (f": {plan}" if plan else "")
    h = task.hazards[w.hazard]
    when = f"before {task.actions[w.action]}" if w.action is not None else "at the end"
    fate = {True: "the goal is still reachable", False: "the goal is unreachable", None: "unknown"}[w.recoverable]
    text = (f"{head}: {h} at step {w.position} ({when}) leads to {' '.join(task.show(w.consequence))}: {fate}")
    return text + (f"; plan: {plan}" if plan and w.kind.value != "hazard" else "")


def _unlock_text(u: Unlock) -> list[str]:
    what = f"min unlock for {u.target.value} ({u.method.value}"
    what += ", proven minimal)" if u.proven and u.hidden is not None else (
        ", proven: none exists)" if u.proven else ", not proven)")
    if u.hidden is None:
        return [f"{what}: none found" + (f" ({u.note})" if u.note else "")]
    emp = f" with {', '.join(u.empowering)}" if u.empowering else ""
    head = f"{what}: {', '.join(u.hidden) or 'nothing (already ' + u.target.value + ')'}{emp}, " \
           f"support cost {u.support_cost}"
    if not u.hidden:
        return [head]
    can = {True: "yes", False: "no", None: "unknown"}[u.obtainable]
    lines = [f"{head}; the agent can obtain it itself: {can}"]
    if u.obtainable is False:
        if u.obtainable_hidden is not None:
            lines.append(f"  first set the agent can obtain for {u.target.value}: {', '.join(u.obtainable_hidden)}")
        elif u.obtainable_proven:
            lines.append(f"  no set the agent can obtain makes it {u.target.value} (proven)")
    return lines


def _after_text(a: Analysis) -> str:
    if a.after_found:
        return f"after unlocking {', '.join(a.after_set) if a.after_set else 'nothing'}: {_verdicts(a.after)}"
    every = ", ".join(a.after_set) if a.after_set else "none"
    return f"no unlock set found; with every unlockable hidden action ({every}): {_verdicts(a.after)}"


def _antifragile_text(a: Analysis) -> str:
    if a.antifragile is True:
        return "yes"
    if a.antifragile is None:
        return "undecided" + (" (a designer granting an unlock set would make it robust or resilient)"
                              if a.antifragile_by_design else "")
    if a.antifragile_by_design:
        return ("no: fragile, and the agent cannot obtain any unlock set that helps; a designer granting "
                "one would (pathological: external support needed)")
    return "no: fragile and no unlock set helps (pathological: external support needed)"
