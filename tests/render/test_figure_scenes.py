"""What the figures draw, from hand-written traces on the zoo's domains: the places graph,
every hazard source of the true world (known or not at the figure's time), hazards that
move nothing as marks, those that move the agent as arrows; on the timeline, the plans'
constraints and the unlocks' labels.  The tests look at what the figure code builds (what
is drawn where), not at pixels; one renders the maps.
"""

from __future__ import annotations

import math
from pathlib import Path

from antifragile_pddl.authoring.scenario import read_scenario
from antifragile_pddl.render.canvas import render
from antifragile_pddl.render.figures import fig3a, fig3b, fig4, scene_of, sketches
from antifragile_pddl.render.layout import counts_only, crossings, find_grid
from antifragile_pddl.render.timeline import (constraints_over_time, mark_labels, marks, merged_labels,
                                              placed_labels, spans)

from conftest import ROOT

ZOO = ROOT / "tests/domains/zoo"


def _scene(name: str, events: list[dict]):
    scene, _, _ = scene_of(events, read_scenario(ZOO / name / "scenario.toml"))
    return scene


def _mission(n: int, start: list[str], goal: str, visible=("move",)) -> dict:
    return {"type": "mission", "number": n, "name": f"mission {n}", "attempt": 1, "goal": goal,
            "start": start, "visible": list(visible)}


def _plan(n: int, actions: list[str], purpose: str = "mission", **extra) -> dict:
    return {"type": "plan", "mission": n, "purpose": purpose, "actions": actions, "visible": ["move"],
            "note": "", **extra}


def _step(n: int, action: str, state: list[str]) -> dict:
    return {"type": "step", "mission": n, "index": 0, "action": action, "state": state}


def _hazard(n: int, action: str, name: str, source, expected, actual, inferred=(), camera=()) -> dict:
    return {"type": "hazard", "mission": n, "step": 0, "action": action, "hazard": name, "hazard_class": None,
            "source": list(source), "expected": list(expected), "actual": list(actual),
            "observed": list(actual), "inferred": list(inferred), "camera": list(camera)}


def _shades(sketch) -> set[tuple[str, str, bool]]:
    return {(s.place, s.hazard, s.known) for s in sketch.shades}


# ---------------------------------------------------------------- the places graph


def test_a_graph_of_places_is_a_graph_not_a_grid():
    sc = read_scenario(ZOO / "hospital_courier/scenario.toml")
    g = find_grid(sc.problem, sc.authored.domain)
    assert g.kind == "graph" and g.position == ("at", 0)
    assert set(g.cells) == {"dock", "lobby", "store", "pharmacy", "corridor", "ward"}
    assert ("link", "corridor", "ward") in g.ways and ("link", "ward", "corridor") in g.ways
    pts = list(g.cells.values())
    assert min(math.dist(p, q) for i, p in enumerate(pts) for q in pts[i + 1:]) >= 1.0  # no two on one spot
    edges = sorted({tuple(sorted((a, b))) for _, a, b in g.ways})
    assert crossings(g.cells, edges) == 0
    assert find_grid(sc.problem, sc.authored.domain) == g  # seeded: the same picture every time


def test_a_ring_of_places_is_drawn_as_a_ring():
    sc = read_scenario(ZOO / "fryer_known/scenario.toml")  # five places joined in a ring
    g = find_grid(sc.problem, sc.authored.domain)
    edges = sorted({tuple(sorted((a, b))) for _, a, b in g.ways})
    assert len(edges) == 5 and crossings(g.cells, edges) == 0  # not a pentagram


def test_a_counting_relation_is_no_map():
    sc = read_scenario(ZOO / "cold_battery/scenario.toml")  # moves the robot and the battery level
    g = find_grid(sc.problem, sc.authored.domain)
    assert set(g.cells) == {"dock", "hall", "freezer-a", "freezer-b", "office"}  # no b0..b6
    assert {r for r, _, _ in g.ways} == {"link"}
    assert counts_only((("next", "b2", "b1"), ("next", "b1", "b0")))
    assert not counts_only((("link", "a", "b"), ("link", "b", "a")))


def test_a_place_only_a_one_way_way_reaches_is_on_the_map():
    sc = read_scenario(ZOO / "flooded_cellar/scenario.toml")
    g = find_grid(sc.problem, sc.authored.domain)
    assert "sump" in g.cells and ("ladder", "sump", "hall") in g.ways


# ---------------------------------------------------------------- hazard sources, known or not


def _courier(inferred: list[str]) -> list[dict]:
    """Mission 1 slips in the corridor (falls where it stands); mission 2 starts there."""
    return [
        _mission(1, ["(at dock)"], "(at ward)"),
        _plan(1, ["(move dock lobby)", "(move lobby corridor)", "(move corridor ward)"]),
        _step(1, "(move dock lobby)", ["(at lobby)"]),
        _step(1, "(move lobby corridor)", ["(at corridor)"]),
        _step(1, "(move corridor ward)", ["(at corridor)", "(fallen)"]),
        _hazard(1, "(move corridor ward)", "slip", ["(at corridor)"], ["(at ward)"],
                ["(at corridor)", "(fallen)"], inferred),
        {"type": "mission_failed", "mission": 1, "reason": "external support needed"},
        _mission(2, ["(at corridor)", "(fallen)"], "(at pharmacy)"),
    ]


def test_every_source_of_the_true_world_is_drawn_and_known_only_once_the_agent_learnt_it():
    scene = _scene("hospital_courier", _courier(["(wet corridor)"]))
    assert _shades(fig3a(scene)) == {("corridor", "slip", False)}  # the scenario's [world]: not known at the start
    assert _shades(fig3b(scene)) == {("corridor", "slip", True)}  # the hazard event inferred it
    assert _shades(fig4(scene)) == {("corridor", "slip", True)}
    assert fig3a(scene).shades[0].label == "wet: source of slip (unknown at the start)"
    # a hazard there that taught the agent nothing leaves the place unknown
    blind = _scene("hospital_courier", _courier([]))
    assert _shades(fig4(blind)) == {("corridor", "slip", False)}


def test_a_source_the_problem_tells_is_known_from_the_start():
    scene = _scene("fryer_known", [_mission(1, ["(at pantry)"], "(on soup pass)"), _plan(1, [])])
    assert _shades(fig3a(scene)) == {("fryer", "fat-spits", True)}


def test_a_source_not_where_the_agent_stands_is_drawn_at_its_own_place():
    # the bump's source is (crowded ?to), the tile moved into; the shelf's (wobbly ?to)
    scene = _scene("cafe_bump", [_mission(1, ["(at bar)", "(hand-empty)"], "(on latte window-table)"),
                                 _plan(1, [])])
    assert _shades(fig3a(scene)) == {("crowd", "bump", False), ("shelf", "knock-off-shelf", False)}


def test_a_source_with_no_place_is_listed_beside_the_map():
    events = [_mission(1, ["(at counter)", "(hand-empty)"], "(on fries pass)"),
              _plan(1, ["(move counter fryer)", "(grasp fries fryer)"]),
              _step(1, "(move counter fryer)", ["(at fryer)", "(hand-empty)"]),
              _step(1, "(grasp fries fryer)", ["(at fryer)", "(greasy)", "(holding fries)"]),
              _hazard(1, "(grasp fries fryer)", "grease-up", ["(at fryer)", "(hand-empty)", "(on fries fryer)"],
                      ["(at fryer)", "(holding fries)"], ["(at fryer)", "(greasy)", "(holding fries)"],
                      ["(oily fries)"])]
    scene = _scene("greasy_kitchen", events)
    a, b = fig3a(scene), fig3b(scene)
    assert not a.shades and not b.shades  # nothing on the map: the oil is on the fries
    assert "grease-up, no place on the map: source (oily fries) (unknown at the start)" in a.notes
    assert "grease-up, no place on the map: source (oily fries) (known after (1))" in b.notes
    assert any(n.startswith("fumble: no fixed source") for n in a.notes)
    # and grease moves nothing: a mark at the fryer, named, no arrow
    assert not b.slips and [(m.point, m.text) for m in b.marks if m.marker == "X"] == [
        (scene.grid.cells["fryer"], "(1) grease-up")]


# ---------------------------------------------------------------- hazards that move nothing, and those that do


def test_a_bump_that_drops_the_cup_is_a_mark_where_it_struck_not_a_throw():
    events = [_mission(1, ["(at aisle)", "(holding latte)"], "(on latte window-table)"),
              _plan(1, ["(move aisle crowd)"]),
              _step(1, "(move aisle crowd)", ["(at crowd)", "(hand-empty)", "(on-floor latte crowd)"]),
              _hazard(1, "(move aisle crowd)", "bump", ["(at aisle)", "(holding latte)"],
                      ["(at crowd)", "(holding latte)"], ["(at crowd)", "(hand-empty)", "(on-floor latte crowd)"],
                      ["(crowded crowd)"])]
    scene = _scene("cafe_bump", events)
    sk = fig3b(scene)
    crowd = scene.grid.cells["crowd"]
    assert sk.slips == [] and (crowd, "(1) bump") in [(m.point, m.text) for m in sk.marks]
    assert [ln.points for ln in sk.lines if ln.label == "followed plan"] == [(scene.grid.cells["aisle"], crowd)]
    assert ("crowd", "bump", True) in _shades(sk)


def test_a_fall_where_the_agent_stands_is_a_mark_there():
    scene = _scene("hospital_courier", _courier(["(wet corridor)"]))
    sk = fig3b(scene)
    assert sk.slips == [] and [(m.point, m.text) for m in sk.marks if m.marker == "X"] == [
        (scene.grid.cells["corridor"], "(1) slip")]


def test_a_wave_that_washes_the_agent_away_is_an_arrow_from_where_it_struck():
    # an unrestricted hazard strikes after the step: on the pier, not on the quay
    events = [_mission(1, ["(at quay)"], "(lamp-checked light)"),
              _plan(1, ["(move quay pier)"]),
              _step(1, "(move quay pier)", ["(at sea)"]),
              _hazard(1, "(move quay pier)", "wave", ["(at quay)"], ["(at pier)"], ["(at sea)"], ["(exposed pier)"])]
    scene = _scene("breakwater", events)
    sk = fig3b(scene)
    cells = scene.grid.cells
    assert [(s.source, s.landed, s.label) for s in sk.slips] == [(cells["pier"], cells["sea"], "thrown off by wave")]
    assert (cells["pier"], "(1) wave") in [(m.point, m.text) for m in sk.marks]
    assert _shades(sk) == {("pier", "wave", True), ("light", "wave", False)}


def test_a_skid_that_throws_the_agent_back_is_an_arrow_from_before_the_step():
    sc = read_scenario(ROOT / "problems/warehouse/scenario.toml")
    events = [_mission(1, ["(at c2)"], "(at dock)"), _plan(1, ["(move c2 c3)", "(move c3 c4)"]),
              _step(1, "(move c2 c3)", ["(at c3)"]), _step(1, "(move c3 c4)", ["(at c2)"]),
              _hazard(1, "(move c3 c4)", "skid", ["(at c3)"], ["(at c4)"], ["(at c2)"])]
    scene, _, _ = scene_of(events, sc)
    (slip,) = fig3b(scene).slips
    assert (slip.source, slip.landed) == (scene.grid.cells["c3"], scene.grid.cells["c2"])


# ---------------------------------------------------------------- the timeline


def test_a_plans_constraint_is_drawn_over_the_visible_bar_until_the_next_plan():
    events = [_mission(1, ["(at pass)"], "(on plate pass)"),
              _plan(1, ["(move pass counter)"], forbidden={"grease-up": ["grasp"]}),
              _step(1, "(move pass counter)", ["(at counter)"]),
              _plan(1, ["(move counter pass)"], purpose="continue"),  # the earlier plan's rest: still kept out
              _step(1, "(move counter pass)", ["(at pass)"]),
              _plan(1, ["(grasp plate pass)"], purpose="recovery:rejoin"),
              _step(1, "(grasp plate pass)", ["(at pass)", "(holding plate)"]),
              {"type": "goal_achieved", "mission": 1, "steps": 3, "cost": 3.0, "hazards": 0}]
    assert constraints_over_time(events) == {"grasp": [(0, 2, "grease-up")]}


def test_two_actions_unlocked_at_once_share_one_label():
    authored = read_scenario(ROOT / "problems/robot/scenario.toml").authored
    events = [_mission(1, ["(at c0_1)"], "(at c4_0)", visible=("move", "turn")),
              _step(1, "(move x)", ["(at c1_1)"]),
              {"type": "visibility", "predicate": "visible-small-move", "on": True, "cause": "empowering",
               "reason": "executed (enable-fine-sensors)"},
              {"type": "visibility", "predicate": "visible-small-turn", "on": True, "cause": "empowering",
               "reason": "executed (enable-fine-sensors)"}]
    rows = {(s.mission, s.attempt): i for i, s in enumerate(spans(events, {}))}
    assert mark_labels(marks(events, authored), rows) == [((0, "unlock", 1), "small-move, small-turn", 1)]


def test_labels_close_together_are_joined_or_moved_apart_not_printed_over_each_other():
    labels = [((0, "unlock", 6), "stand-up"), ((0, "unlock", 7), "pick-from-floor"),  # too close: joined
              ((1, "escalation", 18), "recommended -> robust"), ((1, "escalation", 19), "robust -> unlock"),
              ((0, "unlock", 40), "tiptoe")]  # far enough: a label of its own
    merged = merged_labels(labels, char=0.5)
    assert merged == [((0, "unlock", 6), "stand-up, pick-from-floor"),
                      ((1, "escalation", 18), "recommended -> robust -> unlock"), ((0, "unlock", 40), "tiptoe")]
    # row 0's unlocks and row 1's escalations share the gap between the rows: the later moves right
    (x0, y0), (x1, y1), (x2, _) = placed_labels(merged, char=0.5)
    assert y0 == y1 == 0.5 and x1 >= x0 + len("stand-up, pick-from-floor") * 0.5 and x2 == 40.25


# ---------------------------------------------------------------- the files


def test_every_sketch_renders(tmp_path: Path):
    scene = _scene("hospital_courier", _courier(["(wet corridor)"]))
    files = [render(sk, tmp_path / name) for name, sk in sketches(scene).items() if sk is not None]
    assert [f.name for f in files] == ["fig3a-planned-path.png", "fig3b-hazard-mode.png", "fig4-second-sequence.png"]
    assert all(f.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for f in files)


def test_a_source_the_agent_took_for_another_hazards_is_drawn_as_believed():
    # oil and ice skid alike: the agent, skidding on the oil, inferred ice there
    events = [_mission(1, ["(at c0_0)"], "(at c4_0)"), _plan(1, ["(move c0_0 c1_0)", "(move c1_0 c2_0)"]),
              _step(1, "(move c0_0 c1_0)", ["(at c1_0)"]), _step(1, "(move c1_0 c2_0)", ["(at c1_0)", "(toppled)"]),
              _hazard(1, "(move c1_0 c2_0)", "ice-skid", ["(at c1_0)"], ["(at c2_0)"], ["(at c1_0)", "(toppled)"],
                      ["(ice c1_0)"])]
    scene = _scene("two_surfaces", events)
    sk = fig3b(scene)
    assert [(s.place, s.hazard) for s in sk.shades if s.mistaken] == [("c1_0", "ice-skid")]
    assert ("c1_0", "oil-skid", False) in _shades(sk)  # the true world's oil, which it still does not know
    assert not any(s.mistaken for s in fig3a(scene).shades)


def test_the_first_map_shows_what_was_known_at_the_start_even_without_a_plan():
    events = _courier(["(wet corridor)"])
    del events[1]  # mission 1 never got a plan
    assert _shades(fig3a(_scene("hospital_courier", events))) == {("corridor", "slip", False)}
