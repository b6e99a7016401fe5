"""The promise between the analysis and the agent, as a property over generated domains.

Hypothesis draws small domains of the project's own, each a graph of places a robot drives
along, with one or more hazards of the shapes users write (README, "Authoring a domain"):

- ``slip``: positional, triggered by ``move`` where a place is wet, throwing the robot back;
- ``sink``: a trigger bound to its arguments, ``((move ?a ?b))`` into a soft place: stuck;
- ``flood``: unrestricted (no triggers), washing the robot from a flooded place into a pit;
- ``dust``: clears ``(sensor-ok)``, which ``move`` reads;
- ``drain``: a resource drain, the battery flat after a move out of a cold place;
- ``grease``: a state that then holds everywhere, ``(greasy)``, under which a ``pick`` fumbles;
- ``bump``: an object dropped, the carried parcel knocked to the floor in a crowded place;
- ``windfall``: an opportunistic gain, a hazard whose effect makes ``creep`` visible.

Each has its remedies as visible, hidden and empowering actions, drawn too, and the
hazard's place is told by the problem or kept in the world the agent does not know.  For
each domain ``afplan classify`` (the real command) and the antifragile agent (real games,
the real Fast Downward) must agree (docs/analysis.md, "The analysis and the agent"):

1. a mission the agent does not achieve ends asking for external support, and from the true
   state there no plan with the agent's obtainable actions reaches the goal (after
   max_hazards: none avoids the hazard sources);
2. pathological -> the agent asks for external support;
3. an obtainable unlock set makes it robust, every hazard source told, hazards striking with
   probability 1 -> every mission achieved.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

from hypothesis import HealthCheck, given, settings, strategies as st

from antifragile_pddl.agent import designs
from antifragile_pddl.agent.game import load, options_for, run_game
from antifragile_pddl.planning.solve import PlanRequest

from conftest import afplan
from test_zoo import _failures, _way_on

SHAPES = ("slip", "sink", "flood", "dust", "drain", "grease", "bump", "windfall")
REQUEST = PlanRequest(config="optimal")


@dataclass(frozen=True)
class World:
    places: int
    shortcuts: tuple[tuple[int, int], ...]
    shapes: tuple[str, ...]
    where: tuple[int, ...]  # per shape, the place of its source (never the start)
    told: tuple[bool, ...]  # per shape: its source facts in the problem, or only in the world
    remedy: tuple[str, ...]  # per shape: its remedy "visible", "hidden" (an empowering action makes it visible) or "none"
    creep: bool  # a hidden careful move that no slip, sink, drain or bump strikes on
    probability: float = 1.0  # [environment] hazard_probability
    seed: int = 1


@st.composite
def worlds(draw) -> World:
    n = draw(st.integers(4, 6))
    shortcuts = tuple(sorted(draw(st.sets(st.tuples(st.integers(0, n - 1), st.integers(0, n - 1))
                                          .filter(lambda e: abs(e[0] - e[1]) > 1), max_size=1))))
    shapes = tuple(sorted(draw(st.sets(st.sampled_from(SHAPES), min_size=1, max_size=2))))
    k = len(shapes)
    where = tuple(draw(st.lists(st.integers(1, n - 2), min_size=k, max_size=k)))  # on the way, not the goal
    told = tuple(draw(st.lists(st.booleans(), min_size=k, max_size=k)))
    remedy = tuple(draw(st.lists(st.sampled_from(("visible", "hidden", "none")), min_size=k, max_size=k)))
    return World(n, shortcuts, shapes, where, told, remedy, draw(st.booleans()),
                 draw(st.sampled_from((1.0, 1.0, 0.5))), draw(st.integers(1, 5)))


def _roads(w: World) -> list[tuple[int, int]]:
    chain = [(i, i + 1) for i in range(w.places - 1)]
    return sorted({*chain, *((b, a) for a, b in chain), *w.shortcuts, *((b, a) for a, b in w.shortcuts)})


def write(w: World, folder) -> tuple[str, str]:
    """The generated domain, problem and scenario in ``folder``: (domain, scenario) paths."""
    has = set(w.shapes)
    carry = bool(has & {"grease", "bump"})
    hidden, empowering, visible = [], [], ["move"]
    if carry:
        visible += ["pick", "drop"]
    remedies = {"slip": "stand", "sink": "dig", "flood": "climb", "dust": "recalibrate", "drain": "recharge",
                "grease": "wipe", "bump": None, "windfall": None}
    for shape, how in zip(w.shapes, w.remedy):
        r = remedies[shape]
        if r is None or how == "none":
            continue
        if how == "hidden":
            hidden.append(r)
            empowering.append(f"(prepare-{r} :makes-visible ({r}))")
        else:
            visible.append(r)
    if w.creep or "windfall" in has:
        hidden.append("creep")
        empowering.append("(prepare-creep :makes-visible (creep))")
    decl = [f";@ (:visible {' '.join(dict.fromkeys(visible))})"]
    if hidden:
        decl.append(f";@ (:hidden {' '.join(dict.fromkeys(hidden))})")
    if empowering:
        decl.append(f";@ (:empowering {' '.join(dict.fromkeys(empowering))})")
    decl += [line for shape in w.shapes for line in _hazard(shape)]
    move_pre = ["(at ?a)", "(road ?a ?b)", "(not (stuck))", "(not (fallen))"]
    if "dust" in has:
        move_pre.append("(sensor-ok)")
    if "drain" in has:
        move_pre.append("(charged)")
    every = {
        "move": _action("move", "?a ?b - place", " ".join(move_pre), "(not (at ?a)) (at ?b)"),
        "creep": _action("creep", "?a ?b - place", "(at ?a) (road ?a ?b) (not (stuck)) (not (fallen))",
                         "(not (at ?a)) (at ?b)"),
        "stand": _action("stand", "", "(fallen)", "(not (fallen))"),
        "dig": _action("dig", "", "(stuck)", "(not (stuck))"),
        "climb": _action("climb", "?p ?q - place", "(at ?p) (pit ?p) (ladder ?p ?q)", "(not (at ?p)) (at ?q)"),
        "recalibrate": _action("recalibrate", "", "(not (sensor-ok))", "(sensor-ok)"),
        "recharge": _action("recharge", "", "(not (charged))", "(charged)"),
        "wipe": _action("wipe", "", "(greasy)", "(not (greasy))"),
        "pick": _action("pick", "?p - place", "(at ?p) (parcel-at ?p) (hand-empty)",
                        "(not (parcel-at ?p)) (not (hand-empty)) (holding)"),
        "drop": _action("drop", "?p - place", "(at ?p) (holding)", "(not (holding)) (hand-empty) (parcel-at ?p)"),
    }
    actions = [every[a] for a in dict.fromkeys((*visible, *hidden))]  # an action no declaration names is visible
    actions += [_action(f"prepare-{r}", "", "(and)", f"(ready-{r})") for r in dict.fromkeys(hidden)]
    domain = "\n".join(decl) + f"""
(define (domain gen)
  (:requirements :strips :typing :negative-preconditions)
  (:types place)
  (:predicates (at ?p - place) (road ?a ?b - place) (wet ?p - place) (back ?p ?q - place)
               (soft ?p - place) (stuck) (fallen) (flooded ?p - place) (pit ?p - place)
               (ladder ?p ?q - place) (drains ?p ?q - place) (dusty ?p - place) (sensor-ok)
               (cold ?p - place) (charged) (oily ?p - place) (greasy) (crowded ?p - place)
               (parcel-at ?p - place) (holding) (hand-empty) (lucky ?p - place)
               {' '.join(f'(ready-{r})' for r in dict.fromkeys(hidden))})
{chr(10).join(actions)})
"""
    told, world, pit = _facts(w)
    n = w.places
    objects = " ".join(f"p{i}" for i in range(n)) + (" pit" if pit else "")
    roads = " ".join(f"(road p{a} p{b})" for a, b in _roads(w))
    init = f"(at p0) {roads} (sensor-ok) (charged) (hand-empty) {' '.join(told)}"
    if carry:
        init += " (parcel-at p0)"
    goal = f"(and (at p{n - 1}) (holding))" if carry else f"(at p{n - 1})"
    problem = f"(define (problem gen-1) (:domain gen) (:objects {objects} - place) (:init {init}) (:goal {goal}))\n"
    facts = ", ".join(f'"{f}"' for f in world)
    scenario = f"""problem = "problem.pddl"
domain = "domain.pddl"
seed = 1

[[mission]]
name = "across"
goal = "{goal}"
start = ["(at p0)"]

[world]
facts = [{facts}]

[environment]
hazard_probability = {w.probability}
"""
    (folder / "domain.pddl").write_text(domain)
    (folder / "problem.pddl").write_text(problem)
    (folder / "scenario.toml").write_text(scenario)
    return str(folder / "domain.pddl"), str(folder / "scenario.toml")


def _action(name: str, params: str, pre: str, eff: str) -> str:
    return f"  (:action {name} :parameters ({params}) :precondition (and {pre}) :effect (and {eff}))"


def _hazard(shape: str) -> list[str]:
    return {
        "slip": [";@ (:hazard slip :parameters (?p - place) :triggers (move)",
                 ";@   :source (and (at ?p) (wet ?p) (not (fallen))) :effect (fallen) :class slippery)"],
        "sink": [";@ (:hazard sink :parameters (?a ?b - place) :triggers ((move ?a ?b))",
                 ";@   :source (and (at ?a) (road ?a ?b) (soft ?b))",
                 ";@   :effect (and (not (at ?a)) (at ?b) (stuck)) :class soft)"],
        "flood": [";@ (:hazard flood :parameters (?p ?q - place)",
                  ";@   :source (and (at ?p) (flooded ?p) (drains ?p ?q))",
                  ";@   :effect (and (not (at ?p)) (at ?q)) :class water)"],
        "dust": [";@ (:hazard dust :parameters (?p - place) :triggers (move)",
                 ";@   :source (and (at ?p) (dusty ?p) (sensor-ok)) :effect (not (sensor-ok)) :class dust)"],
        "drain": [";@ (:hazard drain :parameters (?a ?b - place) :triggers ((move ?a ?b))",
                  ";@   :source (and (at ?a) (road ?a ?b) (cold ?a) (charged))",
                  ";@   :effect (and (not (at ?a)) (at ?b) (not (charged))) :class drain)"],
        "grease": [";@ (:hazard smear :parameters (?p - place) :triggers (move)",
                   ";@   :source (and (at ?p) (oily ?p) (not (greasy))) :effect (greasy) :class grease)",
                   ";@ (:hazard fumble :parameters (?p - place) :triggers ((pick ?p))",
                   ";@   :source (and (at ?p) (parcel-at ?p) (greasy)) :effect (and) :class grease)"],
        "bump": [";@ (:hazard bump :parameters (?a ?b - place) :triggers ((move ?a ?b))",
                 ";@   :source (and (at ?a) (road ?a ?b) (crowded ?b) (holding))",
                 ";@   :effect (and (not (at ?a)) (at ?b) (not (holding)) (hand-empty) (parcel-at ?b)) :class bump)"],
        "windfall": [";@ (:hazard windfall :parameters (?p - place) :triggers (move)",
                     ";@   :source (and (at ?p) (lucky ?p)) :effect (visible-creep) :class gain)"],
    }[shape]


def _facts(w: World) -> tuple[list[str], list[str], bool]:
    """(the facts the problem tells, those only the world holds, whether a pit is needed)."""
    told, world, pit = [], [], False
    for shape, p, is_told in zip(w.shapes, w.where, w.told):
        facts = {"slip": [f"(wet p{p})"], "sink": [f"(soft p{p})"], "dust": [f"(dusty p{p})"],
                 "drain": [f"(cold p{p})"], "grease": [f"(oily p{p})"], "bump": [f"(crowded p{p})"],
                 "windfall": [f"(lucky p{p})"],
                 "flood": [f"(flooded p{p})", f"(drains p{p} pit)", "(pit pit)", f"(ladder pit p{p})"]}[shape]
        pit = pit or shape == "flood"
        (told if is_told else world).extend(facts[:1])
        told.extend(facts[1:])  # the pit and its ladder are the map's
    return told, world, pit


@settings(max_examples=30, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(w=worlds())
def test_the_agent_keeps_the_analysis_promise_on_generated_domains(w, tmp_path_factory):
    folder = tmp_path_factory.mktemp("gen")
    domain, scenario_file = write(w, folder)
    done = afplan("classify", domain, "--scenario", scenario_file, "--no-plan", "--json")
    if done.returncode == 2:  # a mission no action set reaches: the generator drew a broken map
        return
    assert done.returncode in (0, 1), done.stderr[-2000:]
    v = json.loads(done.stdout)
    sc = load(domain, scenario_file)
    run = run_game(sc, options_for(sc, designs.ANTIFRAGILE), REQUEST, seed=w.seed)
    assert run.stopped is None, run.stopped
    failures = _failures(run, sc)
    for failed, state, visible in failures:
        why = failed["reason"]
        assert "external support" in why, (w, why)
        assert not _way_on(sc, state, visible, sc.missions[0].goal, avoid="hazards in one mission" in why), \
            (w, why, sorted(map(str, state)))
    if v["pathological"] and w.probability == 1:
        assert failures, (w, "the analysis says pathological, and the agent achieved the mission")
    robust = v["visible"]["robust"] or (v["unlock"]["robust"] or {}).get("obtainable")
    if robust and all(w.told) and w.probability == 1:
        assert run.all_achieved, (w, [f["reason"] for f, _, _ in failures])
