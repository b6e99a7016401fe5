"""``afplan classify``: what it says and where it writes (hazards_known, timeouts, the after line, --graph)."""

from __future__ import annotations

import json
from pathlib import Path

from conftest import ROOT, afplan
from test_classify_cli import WAREHOUSE, trap

GAIN = ROOT / "tests/domains/opportunistic_gain"


def robot_grid(tmp_path: Path, size: int = 14) -> list[str]:
    """The robot domain on an open ``size`` x ``size`` grid with a band of known oil."""
    from antifragile_pddl.authoring.declarations import read_authored
    from antifragile_pddl.pddl import model as m
    from antifragile_pddl.pddl.writer import write_problem
    from antifragile_pddl.authoring import robot_grid as rg

    rows = [" ".join("o" if y == size // 2 and 0 < x < size - 1 else "." for x in range(size))
            for y in range(size)]
    grid = rg.GridMap.parse("\n".join(rows))
    authored = read_authored(ROOT / "domains/robot/domain.pddl")
    prob = rg.problem("big", grid, (0, 0), "north", m.Atom("at", (rg.cell(size - 1, size - 1),)),
                      known_surfaces=True)
    path = tmp_path / "big.pddl"
    path.write_text(write_problem(prob, authored.domain))
    return ["domains/robot/domain.pddl", "--problem", str(path)]


def test_hazards_known_reports_what_was_asked_with_a_problem():
    for hazards in ("known", "all"):
        proc = afplan("classify", *WAREHOUSE, "--no-plan", "--json", "--hazards", hazards)
        assert proc.returncode == 0, proc.stderr
        assert json.loads(proc.stdout)["hazards_known"] == hazards
        text = afplan("classify", *WAREHOUSE, "--no-plan", "--hazards", hazards).stdout
        assert f"hazards {hazards})" in text.splitlines()[0]


def test_a_planner_timeout_is_exit_3_and_says_so(tmp_path):
    args = robot_grid(tmp_path)
    proc = afplan("classify", *args, "--unlock", "planner", "--timeout", "0.01", "--json")
    assert proc.returncode == 3, (proc.stdout, proc.stderr)
    assert "timeout" in proc.stderr
    assert "no plan even with every hidden action" not in proc.stdout + proc.stderr
    assert not proc.stdout.strip()  # no verdict was printed


def test_the_after_line_does_not_claim_an_unlock_set_when_none_was_found(tmp_path):
    args = trap(tmp_path, "(road home mid) (road mid goal) (hole mid pit) (low home mid)")
    proc = afplan("classify", *args, "--no-plan")
    assert proc.returncode == 1
    after = [ln for ln in proc.stdout.splitlines() if ln.startswith(("after unlocking", "no unlock set"))]
    assert after == ["no unlock set found; with every unlockable hidden action (crawl): "
                     "fragile, not robust, not resilient"]
    assert "after unlocking" not in proc.stdout
    out = json.loads(afplan("classify", *args, "--no-plan", "--json").stdout)
    assert out["after_unlock_found"] is False and out["after_unlock_set"] == ["crawl"]
    # where a set was found, the line names it
    found = afplan("classify", *WAREHOUSE, "--no-plan").stdout
    assert "after unlocking push-through: not fragile, not robust, resilient" in found


def test_graph_export_reads_back_in_networkx(tmp_path):
    import networkx as nx

    path = tmp_path / "out" / "graph.graphml"
    proc = afplan("classify", str(GAIN / "domain.pddl"), "--scenario", str(GAIN / "scenario.toml"),
                  "--no-plan", "--json", "--graph", str(path))
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    g = nx.read_graphml(path, force_multigraph=True)
    assert g.is_directed()
    assert g.number_of_nodes() == out["states"] == 5
    kinds = [d["kind"] for _, _, d in g.edges(data=True)]
    assert kinds.count("action") == out["edges"] and kinds.count("hazard") == out["hazards"] == 1
    labels = {d["label"] for _, _, d in g.edges(data=True)}
    assert {"(move start ledge)", "(move ledge goal)", "(climb pit goal)", "crumble(ledge pit)"} <= labels
    nodes = {d["label"]: d for _, d in g.nodes(data=True)}
    start = nodes["(at start) (visible-move)"]
    assert start["start"] is True and start["goal"] is False and start["hazard_source"] is False
    assert nodes["(at ledge) (visible-move)"]["hazard_source"] is True
    assert {lab for lab, d in nodes.items() if d["goal"]} == {lab for lab in nodes if "(at goal)" in lab}
    hazard = next((u, v) for u, v, d in g.edges(data=True) if d["kind"] == "hazard")
    assert nodes["(at pit) (visible-climb) (visible-move)"] == g.nodes[hazard[1]]


def test_an_unwritable_graph_path_is_bad_input_before_any_work(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    proc = afplan("classify", *WAREHOUSE, "--no-plan", "--graph", str(blocker / "g.graphml"))
    assert proc.returncode == 2
    assert "--graph" in proc.stderr and "visible actions:" not in proc.stdout
    proc = afplan("classify", *WAREHOUSE, "--no-plan", "--graph", str(tmp_path))
    assert proc.returncode == 2 and "directory" in proc.stderr
