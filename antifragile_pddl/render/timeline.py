"""The timeline of a run, for every domain (grid or not), from its trace.

Time is counted in executed steps over the whole run: the k-th ``step`` event of
the trace ends at time k, and whatever the trace records after it (a hazard, a
replan, an escalation, a visibility change) is marked at time k.  The top panel
holds one row per mission attempt with its executed cost; the bottom one the
visible set: a bar for each action while it is visible.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from .canvas import pyplot, wrap
from ..agent.trace import atom_of
from .scene import Events
from ..authoring.declarations import AuthoredDomain, Partition
from ..pddl import model as m
from ..pddl.semantics import Semantics

HAZARD_PALETTE = ("#d62728", "#9467bd", "#8c564b", "#e377c2", "#17becf")
# kind: (marker, colour, offset from the row's centre -- marks at one time stay apart)
MARKS = {"hazard": ("X", "#d62728", 0.0), "replan": ("D", "#1f77b4", 0.18), "escalation": ("^", "#ff7f0e", -0.25),
         "unlock": ("v", "#2ca02c", 0.32), "reset": ("s", "#7f7f7f", 0.18)}


@dataclass(frozen=True)
class Span:
    mission: int
    attempt: int
    name: str
    start: int
    end: int
    achieved: bool | None  # None: the run stopped during it
    cost: float


@dataclass(frozen=True)
class TimelineMark:
    time: int
    kind: str  # a key of MARKS
    label: str
    mission: int | None
    attempt: int = 1


def _visibility_names(authored: AuthoredDomain) -> dict[str, str]:
    return {r.visibility: r.action for r in authored.roles if r.visibility}


def marks(events: Events, authored: AuthoredDomain) -> list[TimelineMark]:
    """The events worth a marker, each at its time in steps."""
    names, t, out, at, fresh = _visibility_names(authored), 0, [], (None, 1), True
    hidden = set(authored.actions_in(Partition.HIDDEN))
    for e in events:
        kind = e["type"]
        if kind == "step":
            t += 1
        elif kind == "mission":
            at, fresh = (e["number"], e.get("attempt", 1)), True
        elif kind == "hazard":
            out.append(TimelineMark(t, "hazard", e.get("hazard") or "unexplained change", *at))
        elif kind == "plan" and "not executed" not in (e.get("note") or "") and e["purpose"] != "continue":
            if not fresh:
                out.append(TimelineMark(t, "replan", e["purpose"], *at))
            fresh = fresh and e["purpose"] == "empower"  # the first mission plan may follow an empowering one
        elif kind == "escalation":
            out.append(TimelineMark(t, "escalation", f"{e.get('from')} -> {e.get('to')}", *at))
        elif kind == "visibility" and e["on"] and names.get(e["predicate"]) in hidden:
            # an unlock: a hidden action made visible (not a visible one given back)
            out.append(TimelineMark(t, "unlock", names.get(e["predicate"], e["predicate"]), *at))
        elif kind == "reset":
            out.append(TimelineMark(t, "reset", f"reset to {e['waypoint']}", *at))
    return out


def spans(events: Events, costs: dict[tuple[int, int], float]) -> list[Span]:
    """Each mission attempt from its first step to its last (in steps)."""
    out, t, open_ = [], 0, None
    for e in events:
        if e["type"] == "step":
            t += 1
        elif e["type"] == "mission":
            if open_:
                out.append(Span(*open_, t, False, costs.get(open_[:2], 0.0)))
            open_ = (e["number"], e["attempt"], e["name"], t)
        elif e["type"] in ("goal_achieved", "mission_failed") and open_:
            cost = e["cost"] if e["type"] == "goal_achieved" else costs.get(open_[:2], 0.0)
            out.append(Span(*open_, t, e["type"] == "goal_achieved", cost))
            open_ = None
    if open_:
        out.append(Span(*open_, t, None, costs.get(open_[:2], 0.0)))
    return out


def executed_costs(events: Events, authored: AuthoredDomain, problem: m.Problem) -> dict[tuple[int, int], float]:
    """The cost of the steps each mission attempt executed, by the domain's semantics
    (for missions the trace gives no cost of: failed or stopped ones)."""
    sem = Semantics(authored.domain, problem)
    fluents = {atom_of(a).predicate for e in events if e["type"] == "step" for a in e["state"]}
    static = frozenset(a for a in problem.init if a.predicate not in fluents)
    out: dict[tuple[int, int], float] = {}
    key, state = None, frozenset()
    for e in events:
        if e["type"] in ("mission", "reset"):
            key = (e["number"], e["attempt"]) if e["type"] == "mission" else key
            state = static | frozenset(atom_of(a) for a in e.get("start", e.get("state", [])))
        elif e["type"] == "step" and key:
            out[key] = out.get(key, 0.0) + _step_cost(sem, problem.metric is None, e["action"], state)
            state = static | frozenset(atom_of(a) for a in e["state"])
    return out


def _step_cost(sem: Semantics, unit: bool, action: str, state) -> float:
    if unit:
        return 1.0
    a = atom_of(action)
    try:
        return sem.apply(a.predicate, a.args, state).cost
    except KeyError:  # an action the domain does not have (a hand-made trace): count it as one
        return 1.0


def initial_visible(events: Events) -> list[str] | None:
    """The visible set the run started with: the ``run`` event's, else the first mission's."""
    for e in events:
        if e["type"] in ("run", "mission") and e.get("visible") is not None:
            return list(e["visible"])
    return None


def visible_over_time(events: Events, authored: AuthoredDomain) -> dict[str, list[tuple[int, int]]]:
    """For each visible or hidden action, the time intervals in which it was visible: the
    run's first visible set, changed by the ``visibility`` events and nothing else (the
    only events that change it; a mission's list of the visible set is not read again)."""
    names, t = _visibility_names(authored), 0
    since: dict[str, int] = {}
    out: dict[str, list[tuple[int, int]]] = {r.action: [] for r in authored.roles
                                             if r.partition is not Partition.EMPOWERING}

    def set_visible(action: str, on: bool) -> None:
        if on and action not in since:
            since[action] = t
        elif not on and action in since:
            out.setdefault(action, []).append((since.pop(action), t))

    for a in initial_visible(events) or ():
        set_visible(names.get(a, a), True)
    for e in events:
        if e["type"] == "step":
            t += 1
        elif e["type"] == "visibility":
            set_visible(names.get(e["predicate"], e["predicate"]), e["on"])
    for a in list(since):
        set_visible(a, False)
    return out


def constraints_over_time(events: Events) -> dict[str, list[tuple[int, int, str]]]:
    """For each action, the intervals in which the plan followed kept it out of where a met
    hazard strikes (a plan's ``forbidden``: a planning constraint, the action stays visible),
    with the hazard: from the plan until the next plan followed (a plan's ``continue`` keeps
    the earlier plan's constraints) or the mission's end."""
    t, since, active = 0, 0, {}
    out: dict[str, list[tuple[int, int, str]]] = {}

    def close() -> None:
        for hazard, actions in active.items():
            for a in actions:
                out.setdefault(a, []).append((since, t, hazard))

    for e in events:
        kind = e["type"]
        if kind == "step":
            t += 1
        elif kind == "plan" and "not executed" not in (e.get("note") or "") and (
                e["purpose"] != "continue" or e.get("forbidden")):
            close()
            since, active = t, dict(e.get("forbidden") or {})
        elif kind in ("mission", "goal_achieved", "mission_failed", "end", "stopped", "reset"):
            close()
            since, active = t, {}
    close()
    return out


def timeline_title(events: Events, authored: AuthoredDomain) -> str:
    hazards: dict[str, int] = {}
    for e in events:
        if e["type"] == "hazard":
            name = e.get("hazard") or "unexplained"
            name += f" ({e['hazard_class']})" if e.get("hazard_class") else ""
            hazards[name] = hazards.get(name, 0) + 1
    end = next((e for e in reversed(events) if e["type"] in ("end", "stopped")), None)
    result = (f"{end['achieved']}/{end['missions']} missions achieved" if end and end["type"] == "end"
              else "run stopped")
    met = ", ".join(f"{n} x{k}" for n, k in hazards.items()) or "none"
    return f"{authored.domain.name}: {result}; hazards met: {met}"


def draw_timeline(events: Events, authored: AuthoredDomain, problem: m.Problem, out: Path) -> Path:
    plt = pyplot()
    ss = spans(events, executed_costs(events, authored, problem))
    vis = visible_over_time(events, authored)
    # a mission's row is taller than a visible action's: it holds marks and labels above and below
    heights = [0.65 * (max(len(ss), 1) + 1), 0.45 * (max(len(vis), 1) + 1)]
    fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(11, 1.3 + sum(heights)),
                                      gridspec_kw={"height_ratios": heights})
    end = max([s.end for s in ss] + [1])
    right = end + max(2.0, 0.25 * end)  # room for the cost labels
    # a 7-point character's width in steps: the axes are some 8.5 of the figure's 11 inches
    _missions(top, ss, marks(events, authored), (right + 0.5) / (8.5 * 72) * 3.9)
    _visible(bottom, vis, constraints_over_time(events))
    top.set_title(wrap(timeline_title(events, authored), 110), fontsize=10)
    bottom.set_xlabel("time (executed steps, whole run)")
    bottom.set_xlim(-0.5, right)
    fig.savefig(out, dpi=110, bbox_inches="tight", pad_inches=0.15)  # nothing clipped
    plt.close(fig)
    return out


def _missions(ax, ss: list[Span], ms: list[TimelineMark], char: float) -> None:
    colour = {True: "#98df8a", False: "#ff9896", None: "#dddddd"}
    rows = {(s.mission, s.attempt): i for i, s in enumerate(ss)}
    for i, s in enumerate(ss):
        ax.broken_barh([(s.start, max(s.end - s.start, 0.3))], (i - 0.35, 0.7), facecolors=colour[s.achieved],
                       edgecolor="#555555")
        verdict = {True: "achieved", False: "FAILED", None: "stopped"}[s.achieved]
        ax.annotate(f"cost {s.cost:g}, {verdict}", (s.end, i), xytext=(10, 0), textcoords="offset points",
                    va="center", fontsize=8)
    _marks(ax, ms, rows, char)
    ax.set_yticks(range(len(ss)), [wrap(f"{s.mission}{'' if s.attempt == 1 else f' (try {s.attempt})'}: {s.name}",
                                        40) for s in ss], fontsize=8)
    ax.set_ylim(len(ss) - 0.4, -0.8)
    if ms:  # beside the rows, not over the marks
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False)


def _marks(ax, ms: list[TimelineMark], rows: dict[tuple[int, int], int], char: float) -> None:
    """The markers; hazards coloured by the domain's hazard name (in the legend: many hazards
    close together would bury labels), escalations labelled above, unlocks below (``char``:
    a label character's width in steps, to keep labels off each other)."""
    hazard_names = list(dict.fromkeys(mk.label for mk in ms if mk.kind == "hazard"))
    seen: set[str] = set()
    for mk in ms:
        row = _row(mk, rows)
        symbol, col, dy = MARKS[mk.kind]
        legend = mk.kind
        if mk.kind == "hazard":
            col = HAZARD_PALETTE[hazard_names.index(mk.label) % len(HAZARD_PALETTE)]
            legend = f"hazard: {mk.label}"
        ax.plot([mk.time], [row + dy], symbol, color=col, markersize=9 if mk.kind == "hazard" else 6,
                label=None if legend in seen else legend, zorder=3)
        seen.add(legend)
    labels = [(key, text + (f" x{n}" if n > 1 else "")) for key, text, n in mark_labels(ms, rows)]
    merged = merged_labels(labels, char)
    for ((row, kind, time), text), (x, y) in zip(merged, placed_labels(merged, char)):
        _, col, dy = MARKS[kind]
        leader = dict(arrowstyle="-", color=col, linewidth=0.5) if x > time + 2 * char else None
        ax.annotate(text, (time, row + dy), xytext=(x, y), textcoords="data", va="center", fontsize=7, color=col,
                    arrowprops=leader)


def placed_labels(labels: list[tuple[tuple[int, str, int], str]], char: float) -> list[tuple[float, float]]:
    """Where each label's text starts: in the gap above its row for an escalation, below it
    for an unlock (the gap between two rows holds both), moved right past the label before
    it in that gap (with a leader line back to its mark) rather than printed over it."""
    out, ends = [], {}
    for (row, kind, time), text in labels:
        lane = row - 0.5 if kind == "escalation" else row + 0.5
        x = max(time + 0.5 * char, ends.get(lane, float("-inf")))
        ends[lane] = x + (len(text) + 2) * char
        out.append((x, lane))
    return out


def merged_labels(labels: list[tuple[tuple[int, str, int], str]], char: float) -> list[tuple[tuple[int, str, int], str]]:
    """The labels ((row, kind, time), text) with each that would start before the one before
    it on its row and kind ends joined to that one (``char``: a character's width in steps):
    ``stand-up, pick-from-floor``; escalations in a chain, ``recommended -> robust -> unlock``."""
    out: list[tuple[tuple[int, str, int], str]] = []
    last: dict[tuple[int, str], int] = {}
    for key, text in labels:
        i = last.get(key[:2])
        if i is not None and key[2] <= out[i][0][2] + (len(out[i][1]) + 1) * char:
            before = out[i][1]
            head, _, rest = text.partition(" -> ")
            chained = key[1] == "escalation" and rest and before.endswith(f"-> {head}")
            out[i] = (out[i][0], f"{before} -> {rest}" if chained else f"{before}, {text}")
            continue
        last[key[:2]] = len(out)
        out.append((key, text))
    return out


def mark_labels(ms: list[TimelineMark],
                rows: dict[tuple[int, int], int]) -> list[tuple[tuple[int, str, int], str, int]]:
    """The escalations' and unlocks' labels: those at one time on one row in one label (two
    actions unlocked at once), each label once on its row, at its first time, with how many."""
    at: dict[tuple[int, str, int], list[str]] = {}
    for mk in ms:
        if mk.kind in ("escalation", "unlock"):
            at.setdefault((_row(mk, rows), mk.kind, mk.time), []).append(mk.label)
    first: dict[tuple[int, str, str], tuple[int, str, int]] = {}
    count: dict[tuple[int, str, str], int] = {}
    for key, labels in at.items():
        text = ", ".join(dict.fromkeys(labels))
        first.setdefault((key[0], key[1], text), key)
        count[(key[0], key[1], text)] = count.get((key[0], key[1], text), 0) + 1
    return [(key, text, count[(row, kind, text)]) for (row, kind, text), key in first.items()]


def _row(mk: TimelineMark, rows: dict[tuple[int, int], int]) -> int:
    """The row of the mark's mission attempt (the mission's latest one, if it has no row)."""
    if (mk.mission, mk.attempt) in rows:
        return rows[(mk.mission, mk.attempt)]
    return max((r for (n, _), r in rows.items() if n == mk.mission), default=0)


def _visible(ax, vis: dict[str, list[tuple[int, int]]], kept_out: dict[str, list[tuple[int, int, str]]]) -> None:
    """The visible set's bars; hatched over them, where the plan followed kept the action out
    of a met hazard's strikes (it stays visible: a constraint, not a visibility change)."""
    names = list(vis)
    labels: set[str] = set()
    for i, a in enumerate(names):
        ax.broken_barh([(t0, max(t1 - t0, 0.2)) for t0, t1 in vis[a]], (i - 0.3, 0.6), facecolors="#9ecae1")
        for t0, t1, hazard in kept_out.get(a, ()):
            label = f"not used where {hazard} strikes (the plan's constraint)"
            ax.broken_barh([(t0, max(t1 - t0, 0.2))], (i - 0.3, 0.6), facecolors="none", edgecolor="#d62728",
                           hatch="////", linewidth=0.8, label=None if label in labels else label)
            labels.add(label)
    if labels:
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False)
    ax.set_yticks(range(len(names)), names, fontsize=8)
    ax.set_ylim(len(names) - 0.4, -0.8)
    ax.set_ylabel("visible", fontsize=8)
