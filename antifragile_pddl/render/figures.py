"""Figures of a run, drawn from its trace alone (PNG, matplotlib's Agg backend).

``draw_figures(events, scenario, out_dir)`` writes, for any domain:

- ``timeline.png`` always: missions on a time axis of steps with hazards,
  replans, escalations and unlocks, the executed cost of each mission, and the
  visible set over time (``timeline.py``).

and, when the problem has places (``layout.find_grid``: a grid of cells, or a graph
of places), the paper's figures:

- ``fig3a-planned-path.png``: the first mission's plan as it was planned;
- ``fig3b-hazard-mode.png`` (when a hazard struck): the followed path, the
  hazard (1) where it struck, where it threw the agent if it moved it, and the way
  the agent actually took from there, coloured by its recovery strategy.  Only the
  way taken is drawn: the figures never re-run missions to show the others;
- ``fig4-second-sequence.png`` (with two missions or more): the second mission's
  plan, what happened on the way (4), and the third mission's path if there is one (5).

Each map draws every hazard source of the true world (``sources.py``): solid where
the agent knew it at the figure's time (the start; just after (1); the start of
mission 2), faint and edged in red where it did not yet; sources no place ties down
(a greasy gripper) are listed in the legend.  A hazard that moved the agent is an
arrow from where it struck to where it threw the agent; one that moved nothing (a
bump that drops a cup, grease, a fall where the agent stands) a mark where it struck,
named.  Hazard names and classes are the domain's.  The goal marker is where the goal
puts the agent, so a failed mission's marker stays at its goal.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from .canvas import HAZARD_COLOURS, Shade, Sketch, Slip, render
from .layout import find_grid
from .scene import Events, Scene, SceneStrike
from .timeline import draw_timeline
from ..authoring.scenario import Scenario

STRATEGY_COLOURS = {"rejoin": "#d62728", "leave-first": "#e6b800", "direct": "#2ca02c", "goal": "#2ca02c"}
STRATEGY_WORDS = {"rejoin": "back to the earlier plan", "leave-first": "out of the hazard area first",
                  "direct": "straight to the goal", "goal": "straight to the goal"}


def hazard_label(event: dict[str, Any], declared: list[str] = ()) -> str:
    """A hazard event in words: the domain's hazard name and class (an unidentified one
    with the hazards the domain declares, which the agent did not match it to)."""
    if not event.get("hazard"):
        return "an unexplained change" + (f" (the domain declares {', '.join(declared)})" if declared else "")
    name = event["hazard"]
    return f"{name} (class {event['hazard_class']})" if event.get("hazard_class") else name


def fig3b_title(event: dict[str, Any], declared: list[str] = ()) -> str:
    return f"Fig. 3b  Hazard mode: {hazard_label(event, declared)}, mission {event['mission']}"


def hazard_cell_labels(schema: str, preds: set[str], when: str = "at the start") -> tuple[str, str]:
    """Legend labels for a hazard's source places: (known ``when``, unknown ``when``)."""
    what = "/".join(sorted(preds)) or "source"
    return (f"{what}: source of {schema} (known {when})", f"{what}: source of {schema} (unknown {when})")


def unplaced_note(schema: str, facts, known: bool, when: str) -> str:
    """The legend line of a hazard source no place ties down."""
    if not facts:
        return f"{schema}: no fixed source (it can strike wherever its source holds)"
    status = "known" if known else "unknown"
    return f"{schema}, no place on the map: source {' '.join(map(str, facts))} ({status} {when})"


def recovery_strategy(scene: Scene, after: int) -> str | None:
    """The strategy of the first recovery plan after event ``after``."""
    for e in scene.events[after:]:
        if e["type"] == "plan" and e["purpose"].startswith("recovery:"):
            return e["purpose"].split(":", 1)[1]
        if e["type"] in ("goal_achieved", "mission_failed", "mission"):
            return None
    return None


def _schemas(scene: Scene) -> list[str]:
    return [h.name for h in scene.authored.hazards]


def _hazard_colour(scene: Scene, schema: str) -> str:
    names = _schemas(scene)
    return HAZARD_COLOURS[names.index(schema) % len(HAZARD_COLOURS)] if schema in names else "#7f7f7f"


def sources(sk: Sketch, scene: Scene, until: int | None, when: str) -> None:
    """Every hazard source of the true world, shaded by what the agent knew after the events
    before ``until``; those with no place as notes."""
    order = {n: i for i, n in enumerate(_schemas(scene))}
    status = scene.known_places(until)
    for (place, schema), known in sorted(status.items(), key=lambda kv: (order[kv[0][1]], not kv[1], kv[0][0])):
        labels = hazard_cell_labels(schema, scene.hazard_predicates(schema), when)
        sk.shades.append(Shade(place, schema, known, _hazard_colour(scene, schema), labels[0 if known else 1]))
    for place, schema in sorted(scene.mistaken_places(until), key=lambda ps: (order.get(ps[1], len(order)), ps[0])):
        what = "/".join(sorted(scene.hazard_predicates(schema))) or "source"
        sk.shades.append(Shade(place, schema, True, _hazard_colour(scene, schema),
                               f"{what}: believed source of {schema} {when}, not so in the true world", True))
    sk.notes += [unplaced_note(h, facts, known, when) for h, facts, known in scene.unplaced(until)]


def _mission_plan(scene: Scene, mission: int) -> int | None:
    """The event index of the first plan the agent followed in ``mission``."""
    found = scene.first("plan", mission=mission, purpose="mission")
    return found[0] if found else None


def fig3a(scene: Scene) -> Sketch:
    m1 = scene.mission_event(1)
    sk = Sketch(f"Fig. 3a  Mission 1, the planned path: {m1['name']}", scene.grid)
    plan = _mission_plan(scene, 1)
    sources(sk, scene, plan if plan is not None else scene.first("mission", number=1)[0] + 1, "at the start")
    if plan is not None:
        sk.path(scene.planned(plan), "#1f77b4", f"planned path ({' '.join(scene.events[plan]['visible'])})")
    sk.mark(scene.position(m1["start"]), "S")
    sk.mark(scene.goal_point(1), "G1", marker="*", size=14)
    return sk


def strike(sk: Sketch, st: SceneStrike, label: str, colour: str, times: int = 1) -> None:
    """A hazard on the map: a mark where it struck, named (and how many times it struck
    there), and an arrow if it moved the agent."""
    name = st.hazard or "an unexplained change"
    if st.landed is not None:
        sk.slips.append(Slip(st.at, st.landed, f"thrown off by {name}"))
    sk.mark(st.at, f"{label} {name}" + (f" x{times}" if times > 1 else ""), colour=colour, marker="X", size=11)


def _way_back(sk: Sketch, scene: Scene, st: SceneStrike, label: str, colour: str, shift=(0.0, 0.0)) -> None:
    """The way the agent went from where the hazard of ``st`` left it."""
    mission = scene.events[st.index]["mission"]
    strategy = recovery_strategy(scene, st.index)
    after = [st.landed or st.at] + scene.executed(mission, after=st.index)
    words = STRATEGY_WORDS.get(strategy or "", "replanned")
    sk.path(after, STRATEGY_COLOURS.get(strategy or "", colour), f"{label} {words} ({strategy or 'replan'})",
            width=2.3, z=4, shift=(shift[0] + 0.06, shift[1] - 0.06))  # beside the way there, not on it


def _followed(scene: Scene, index: int) -> list:
    """The mission's path up to where the hazard of event ``index`` struck (not where it led)."""
    st = scene.strike(index)
    pts = scene.executed(scene.events[index]["mission"], until=index)[:-1]
    return pts + [st.at] if st else pts


def _strikes(scene: Scene, mission: int, after: int = -1) -> list[tuple[SceneStrike, int]]:
    """The mission's hazards on the map after event ``after``, one per distinct strike
    (hazard, place, landing), with how many times it struck."""
    seen: dict[tuple, list[SceneStrike]] = {}
    for i, e in enumerate(scene.events):
        if i > after and e["type"] == "hazard" and e["mission"] == mission:
            st = scene.strike(i)
            if st is not None:
                seen.setdefault((st.hazard, st.at, st.landed), []).append(st)
    return [(sts[0], len(sts)) for sts in seen.values()]


def fig3b(scene: Scene) -> Sketch | None:
    found = scene.first("hazard")
    if found is None:
        return None
    index, hz = found
    sk = Sketch(fig3b_title(hz, _schemas(scene)), scene.grid)
    sources(sk, scene, index + 1, "after (1)")
    sk.path(_followed(scene, index), "#555555", "followed plan", width=2, shift=(-0.06, 0.06))
    strikes = _strikes(scene, hz["mission"], after=index - 1)
    for k, (st, n) in enumerate(strikes, start=1):  # the same mission's, on the way drawn
        strike(sk, st, f"({k})", "black", n)
    first = scene.strike(index)
    if first is not None:
        _way_back(sk, scene, first, "(1)", "black")
    sk.mark(scene.goal_point(hz["mission"]), f"G{hz['mission']}", marker="*", size=14)
    return sk


def fig4(scene: Scene) -> Sketch | None:
    m2 = scene.first("mission", number=2)
    if m2 is None:
        return None
    sk = Sketch(f"Fig. 4  Mission 2: {m2[1]['name']}", scene.grid)
    sources(sk, scene, m2[0], "by mission 2")
    up, down = (0.0, 0.07), (0.0, -0.07)  # paths that share places drawn a little apart
    plan = _mission_plan(scene, 2)
    if plan is not None:
        sk.path(scene.planned(plan), "#555555", "plan (avoiding what was known)", width=1.6, style=":", shift=up)
    hazards = [i for i, e in enumerate(scene.events) if e["type"] == "hazard" and e["mission"] == 2]
    sk.path(_followed(scene, hazards[0]) if hazards else scene.executed(2), "#555555", "followed plan",
            width=2, shift=up)
    if hazards:
        for k, (st, n) in enumerate(_strikes(scene, 2)):
            strike(sk, st, f"(4{'' if k == 0 else chr(ord('a') + k)})", "#d62728", n)
        first = scene.strike(hazards[0])
        if first is not None:
            _way_back(sk, scene, first, "(4)", "#d62728", shift=up)
    if scene.mission_event(3) is not None:
        sk.path(scene.executed(3), "#1f77b4", f"(5) mission 3: {scene.mission_event(3)['name']}",
                width=2.4, z=5, shift=down)
    sk.mark(scene.position(m2[1]["start"]), "S2")
    sk.mark(scene.goal_point(2), "G2", marker="*", size=14)
    return sk


def scene_of(events: Events, scenario: Scenario):
    """The static world the figures draw on: the run's domain and problem when the trace
    names them, the scenario's otherwise; and the problem's places (None without them)."""
    authored, problem = scenario.authored, scenario.problem
    run = events[0] if events and events[0]["type"] == "run" else {}
    if run.get("domain") and run.get("problem") and Path(run["problem"]).is_file():
        from ..authoring.declarations import read_authored
        from ..pddl.reader import read_problem

        authored = read_authored(run["domain"])
        problem = read_problem(run["problem"], authored.domain)
    grid = find_grid(problem, authored.domain)
    return (Scene(events, authored, problem, scenario.world_facts, grid) if grid else None), authored, problem


def sketches(scene: Scene) -> dict[str, Sketch | None]:
    """The map figures of a run, by file name (None: nothing to draw)."""
    return {"fig3a-planned-path.png": fig3a(scene), "fig3b-hazard-mode.png": fig3b(scene),
            "fig4-second-sequence.png": fig4(scene)}


def draw_figures(events: Events, scenario: Scenario, out_dir: str | Path) -> list[Path]:
    """Draw the run's figures into ``out_dir`` from its trace; return the files written."""
    d = Path(out_dir)
    d.mkdir(parents=True, exist_ok=True)
    scene, authored, problem = scene_of(events, scenario)
    files: list[Path] = []
    if scene is not None and scene.mission_event(1) is not None:
        files += [render(sk, d / name) for name, sk in sketches(scene).items() if sk is not None]
    files.append(draw_timeline(events, authored, problem, d / "timeline.png"))
    return files
