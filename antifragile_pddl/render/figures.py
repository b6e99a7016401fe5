"""Figures of a run, drawn from its trace alone (PNG, matplotlib's Agg backend).

``draw_figures(events, scenario, out_dir)`` writes, for any domain:

- ``timeline.png`` always: missions on a time axis of steps with hazards,
  replans, escalations and unlocks, the executed cost of each mission, and the
  visible set over time (``timeline.py``).

and, when the problem has a grid (``layout.find_grid``), the paper's figures:

- ``fig3a-planned-path.png``: the first mission's plan as it was planned;
- ``fig3b-hazard-mode.png`` (when a hazard struck): the followed path, the
  hazard point (1), where the hazard threw the agent, and the way the agent
  actually took from there, coloured by its recovery strategy.  Only the way
  taken is drawn: the figures never re-run missions to show the others;
- ``fig4-second-sequence.png`` (with two missions or more): the second mission's
  plan, the hazard cells known by then and those still unknown, what happened on
  the way (4), and the third mission's path if there is one (5).

Hazard names and classes are the domain's (from the trace and the declarations);
hazard cells are the problem's and scenario's [world] facts that make a hazard's
source (``Scene.hazard_cells``).  The goal marker is where the goal puts the
agent, so a failed mission's marker stays at its goal.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from .canvas import HAZARD_COLOURS, Canvas
from .layout import find_grid
from .scene import Events, Scene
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
    """Legend labels for a hazard's source cells: (known ``when``, unknown ``when``)."""
    what = "/".join(sorted(preds)) or "source"
    return (f"{what}: source of {schema} (known {when})", f"{what}: source of {schema} (unknown {when})")


def recovery_strategy(scene: Scene, after: int) -> str | None:
    """The strategy of the first recovery plan after event ``after``."""
    for e in scene.events[after:]:
        if e["type"] == "plan" and e["purpose"].startswith("recovery:"):
            return e["purpose"].split(":", 1)[1]
        if e["type"] in ("goal_achieved", "mission_failed", "mission"):
            return None
    return None


def _hazard_colour(scene: Scene, schema: str) -> str:
    names = [h.name for h in scene.authored.hazards]
    return HAZARD_COLOURS[names.index(schema) % len(HAZARD_COLOURS)] if schema in names else "#7f7f7f"


def _shade_hazards(c: Canvas, scene: Scene, schemas: list[str], known_extra: set[str] | None = None) -> None:
    """Each hazard's source cells: solid where known, faint and edged in red where not yet."""
    when = "at the start" if known_extra is None else "by now"
    known_extra = known_extra or set()
    for schema in dict.fromkeys(schemas):
        known, unknown = scene.hazard_cells(schema)
        labels = hazard_cell_labels(schema, scene.hazard_predicates(schema), when)
        colour = _hazard_colour(scene, schema)
        c.cells(known | (unknown & known_extra), colour, labels[0])
        c.cells(unknown - known_extra, colour, labels[1], alpha=0.3, edge="#d62728")


def _schemas(scene: Scene) -> list[str]:
    return [h.name for h in scene.authored.hazards]


def _mission_plan(scene: Scene, mission: int) -> int | None:
    """The event index of the first plan the agent followed in ``mission``."""
    found = scene.first("plan", mission=mission, purpose="mission")
    return found[0] if found else None


def _goal(c: Canvas, scene: Scene, mission: int, label: str) -> None:
    goal = scene.goal_point(mission)
    if goal is not None:
        c.mark(goal, label, marker="*", size=14)


def fig3a(scene: Scene, out: Path) -> Path:
    m1 = scene.mission_event(1)
    c = Canvas(scene.grid, f"Fig. 3a  Mission 1, the planned path: {m1['name']}")
    _shade_hazards(c, scene, _schemas(scene))
    plan = _mission_plan(scene, 1)
    start = scene.position(m1["start"])
    if plan is not None:
        c.path(scene.planned(plan), "#1f77b4", f"planned path ({' '.join(scene.events[plan]['visible'])})")
    if start is not None:
        c.mark(start, "S")
    _goal(c, scene, 1, "G1")
    return c.save(out)


def _slip(c: Canvas, scene: Scene, index: int, label: str, colour: str):
    """The hazard of event ``index``: where it struck (marked ``label``) and where it led."""
    hz = scene.events[index]
    source, landed = scene.position(hz["source"] or hz["expected"]), scene.position(hz["actual"])
    if source is not None and landed is not None:
        c.slip(source, landed, f"thrown off by {hz.get('hazard') or 'the hazard'}")
        c.mark(source, label, colour=colour, marker="X", size=11)
    return landed


def _hazard_mode(c: Canvas, scene: Scene, index: int, label: str, colour: str, shift=(0.0, 0.0)) -> None:
    """The slip of the hazard at event ``index`` and the way the agent went from there."""
    hz = scene.events[index]
    landed = _slip(c, scene, index, label, colour)
    strategy = recovery_strategy(scene, index)
    after = ([landed] if landed else []) + scene.executed(hz["mission"], after=index)
    words = STRATEGY_WORDS.get(strategy or "", "replanned")
    c.path(after, STRATEGY_COLOURS.get(strategy or "", colour), f"{label.split()[0]} {words} ({strategy or 'replan'})",
           width=2.3, z=4, shift=(shift[0] + 0.06, shift[1] - 0.06))  # beside the slip, not on it


def _followed(scene: Scene, index: int) -> list:
    """The mission's path up to where the hazard of event ``index`` struck (not where it led)."""
    hz = scene.events[index]
    source = scene.position(hz["source"] or [])
    pts = scene.executed(hz["mission"], until=index)[:-1]
    return pts + [source] if source else pts


def _later_hazards(scene: Scene, index: int) -> tuple[list[tuple[int, int]], int]:
    """The mission's hazards after event ``index``, one per distinct slip (first event, how many),
    and how many repeated the slip of ``index`` itself."""
    mission, first = scene.events[index]["mission"], scene.events[index]
    slips: dict[tuple, list[int]] = {}
    for i, e in enumerate(scene.events):
        if i > index and e["type"] == "hazard" and e["mission"] == mission:
            slips.setdefault((tuple(e["source"] or []), tuple(e["actual"])), []).append(i)
    again = slips.pop((tuple(first["source"] or []), tuple(first["actual"])), [])
    return [(ii[0], len(ii)) for ii in slips.values()], len(again)


def fig3b(scene: Scene, out: Path) -> Path | None:
    found = scene.first("hazard")
    if found is None:
        return None
    index, hz = found
    c = Canvas(scene.grid, fig3b_title(hz, _schemas(scene)))
    _shade_hazards(c, scene, [hz["hazard"]] if hz.get("hazard") else _schemas(scene))
    c.path(_followed(scene, index), "#555555", "followed plan", width=2, shift=(-0.06, 0.06))
    later, again = _later_hazards(scene, index)
    _hazard_mode(c, scene, index, "(1)" + (f" x{again + 1}" if again else ""), "black")
    for k, (i, n) in enumerate(later, start=2):  # the same mission's, on the way drawn
        _slip(c, scene, i, f"({k})" + (f" x{n}" if n > 1 else ""), "black")
    _goal(c, scene, hz["mission"], f"G{hz['mission']}")
    return c.save(out)


def _known_before(scene: Scene, index: int) -> set[str]:
    """Cells the agent had learnt of before event ``index``: where hazards struck and the camera saw."""
    known = set()
    for e in scene.events[:index]:
        if e["type"] == "hazard":
            known |= {a.split()[1].rstrip(")") for a in e.get("camera", []) if len(a.split()) == 2}
            cell = scene.cell_of(e["source"] or [])
            known |= {cell} if cell else set()
    return known


def fig4(scene: Scene, out: Path) -> Path | None:
    m2 = scene.first("mission", number=2)
    if m2 is None:
        return None
    c = Canvas(scene.grid, f"Fig. 4  Mission 2: {m2[1]['name']}")
    _shade_hazards(c, scene, _schemas(scene), known_extra=_known_before(scene, m2[0]))
    up, down = (0.0, 0.07), (0.0, -0.07)  # paths that share cells drawn a little apart
    plan = _mission_plan(scene, 2)
    if plan is not None:
        c.path(scene.planned(plan), "#555555", "plan (avoiding what was known)", width=1.6, style=":", shift=up)
    hazards = [i for i, e in enumerate(scene.events) if e["type"] == "hazard" and e["mission"] == 2]
    followed = _followed(scene, hazards[0]) if hazards else scene.executed(2)
    c.path(followed, "#555555", "followed plan", width=2, shift=up)
    if hazards:
        _hazard_mode(c, scene, hazards[0], "(4)", "#d62728", shift=up)
    if scene.mission_event(3) is not None:
        c.path(scene.executed(3), "#1f77b4", f"(5) mission 3: {scene.mission_event(3)['name']}",
               width=2.4, z=5, shift=down)
    start = scene.position(m2[1]["start"])
    if start is not None:
        c.mark(start, "S2")
    _goal(c, scene, 2, "G2")
    return c.save(out)


def scene_of(events: Events, scenario: Scenario):
    """The static world the figures draw on: the run's domain and problem when the trace
    names them, the scenario's otherwise; and the problem's grid (None without one)."""
    authored, problem = scenario.authored, scenario.problem
    run = events[0] if events and events[0]["type"] == "run" else {}
    if run.get("domain") and run.get("problem") and Path(run["problem"]).is_file():
        from ..authoring.declarations import read_authored
        from ..pddl.reader import read_problem

        authored = read_authored(run["domain"])
        problem = read_problem(run["problem"], authored.domain)
    grid = find_grid(problem, authored.domain)
    return (Scene(events, authored, problem, scenario.world_facts, grid) if grid else None), authored, problem


def draw_figures(events: Events, scenario: Scenario, out_dir: str | Path) -> list[Path]:
    """Draw the run's figures into ``out_dir`` from its trace; return the files written."""
    d = Path(out_dir)
    d.mkdir(parents=True, exist_ok=True)
    scene, authored, problem = scene_of(events, scenario)
    files: list[Path | None] = []
    if scene is not None and scene.mission_event(1) is not None:
        files += [fig3a(scene, d / "fig3a-planned-path.png"), fig3b(scene, d / "fig3b-hazard-mode.png"),
                  fig4(scene, d / "fig4-second-sequence.png")]
    files.append(draw_timeline(events, authored, problem, d / "timeline.png"))
    return [f for f in files if f is not None]
