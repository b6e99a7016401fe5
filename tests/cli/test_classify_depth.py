"""``afplan classify --depth``: the real command's deep verdicts, policy file, graphs and errors."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import networkx as nx
import pytest

from conftest import ROOT, afplan

sys.path.insert(0, str(ROOT / "tests" / "analysis"))
from policy_validator import PolicyError, validate_files  # noqa: E402  (the validator lives with the analysis tests)

WAREHOUSE = ["domains/warehouse/domain.pddl", "problems/warehouse/p01.pddl", "--no-plan"]
DEEP_KEYS = {"depth", "k_resilient", "strong_cyclic", "strong", "policy_kind", "policy_size", "deep"}


def classify_json(*args: str):
    proc = afplan("classify", *args, "--json")
    return proc, (json.loads(proc.stdout) if proc.stdout.strip() else None)


def triangle(benchmarks: Path, problem: str = "p01.pddl") -> list[str]:
    d = benchmarks / "fond" / "triangle-tireworld"
    return [str(d / "domain.pddl"), str(d / problem), "--no-plan"]


def test_the_json_gains_the_deep_verdicts_only_with_depth():
    proc, out = classify_json(*WAREHOUSE, "--depth", "inf")
    assert proc.returncode == 0, proc.stderr
    assert DEEP_KEYS <= set(out)
    assert (out["depth"], out["k_resilient"], out["strong_cyclic"], out["strong"]) == ("inf", False, False, False)
    assert out["policy_kind"] is None and out["policy_size"] is None
    assert out["deep"]["missions"][0]["decided_by"] == "policy search"
    proc, out = classify_json(*WAREHOUSE, "--depth", "inf", "--no-search")  # the state graph's levels
    assert out["deep"]["missions"][0]["levels"][0] is False  # no visible plan at all
    assert out["deep"]["missions"][0]["decided_by"] == "state graph"
    proc, out = classify_json(*WAREHOUSE)
    assert proc.returncode == 0 and not DEEP_KEYS & set(out)


def test_a_fond_instance_end_to_end(benchmarks, tmp_path):
    """triangle-tireworld p01: a strong policy, found by policy search on merged states (a
    partial-state policy); the file passes the independent validator and the GraphML and the
    PNG are written."""
    policy, graph, png = tmp_path / "policy.json", tmp_path / "policy.graphml", tmp_path / "policy.png"
    args = triangle(benchmarks)
    proc, out = classify_json(*args, "--depth", "2", "--policy", str(policy), "--graph", str(graph))
    assert proc.returncode in (0, 1), proc.stderr  # 1: the one-step analysis finds it pathological
    assert (out["depth"], out["k_resilient"], out["strong_cyclic"], out["strong"]) == (2, True, True, True)
    doc = validate_files(policy, args[0], args[1])
    assert (out["policy_kind"], out["policy_size"]) == ("strong", doc["size"]) == ("strong", 10)
    assert doc["partial"] is True
    g = nx.read_graphml(graph, force_multigraph=True)
    assert len(g) == len(doc["states"]) and g.number_of_edges() == sum(len(s["outcomes"]) for s in doc["states"])
    assert sum(1 for _, d in g.nodes(data=True) if d["initial"]) == len(doc["initial"])
    proc = afplan("classify", *args, "--depth", "inf", "--graph", str(png))
    assert proc.returncode in (0, 1), proc.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "strong policy: yes" in proc.stdout and "strong policy over 10 states" in proc.stdout


def test_a_corrupted_policy_file_is_rejected(benchmarks, tmp_path):
    policy = tmp_path / "policy.json"
    args = triangle(benchmarks)
    assert afplan("classify", *args, "--depth", "inf", "--policy", str(policy)).returncode in (0, 1)
    doc = json.loads(policy.read_text())
    acting = next(s for s in doc["states"] if len(s["outcomes"]) > 1)
    acting["outcomes"] = acting["outcomes"][:1]
    acting["causes"] = acting["causes"][:1]
    policy.write_text(json.dumps(doc))
    with pytest.raises(PolicyError):
        validate_files(policy, args[0], args[1])


def test_text_says_it_in_words(benchmarks):
    d = benchmarks / "fond" / "tireworld"
    proc = afplan("classify", str(d / "domain.pddl"), str(d / "p03.pddl"), "--no-plan", "--depth", "1")
    assert proc.returncode in (0, 1), proc.stderr
    assert ("1-resilient (every state a plan reaches through up to 1 hazard keeps a plan): no; "
            "strong-cyclic policy: yes; strong policy: no") in proc.stdout
    assert "k-resilient for k = 0 .. 0, not for k >= 1; strong-cyclic policy over 5 states" in proc.stdout
    proc = afplan("classify", str(d / "domain.pddl"), str(d / "p03.pddl"), "--no-plan", "--depth", "inf",
                  "--intended", "changetire=2")
    assert "(k-resilient for every k): yes" in proc.stdout


def test_the_state_limit_leaves_deep_verdicts_null(benchmarks):
    proc, out = classify_json(*triangle(benchmarks, "p02.pddl"), "--depth", "inf", "--state-limit", "10")
    assert proc.returncode == 3
    assert out["strong_cyclic"] is None and out["deep"]["complete"] is False
    assert out["k_resilient"] in (None, True) and out["policy_size"] is None


def test_a_policy_too_large_for_a_png_is_refused_after_the_report(benchmarks, tmp_path):
    png = tmp_path / "big.png"
    d = benchmarks / "fond" / "beam-walk"
    proc = afplan("classify", str(d / "domain.pddl"), str(d / "p06.pddl"), "--no-plan", "--depth", "inf",
                  "--graph", str(png))
    assert proc.returncode == 2 and "too many for a PNG" in proc.stderr and "Traceback" not in proc.stderr
    assert "strong-cyclic policy over 255 states" in proc.stdout and not png.exists()


@pytest.mark.parametrize("args, message", [
    (["--depth", "-1"], "Invalid value for '--depth': -1 is below 0"),
    (["--depth", "two"], "Invalid value for '--depth': 'two' is neither an integer"),
    (["--policy", "out/p.json"], "--policy needs --depth"),
    (["--graph", "out/g.png"], "--graph FILE.png draws the policy graph: give --depth"),
    (["--problem", "problems/warehouse/p01.pddl"], "give the problem once"),
])
def test_bad_options_exit_2_with_a_message(args, message):
    proc = afplan("classify", *WAREHOUSE, *args)
    assert proc.returncode == 2, (proc.stdout, proc.stderr)
    assert message in proc.stderr and "Traceback" not in proc.stderr


def test_an_unwritable_policy_file_is_refused_before_any_work(tmp_path):
    (tmp_path / "file").write_text("")
    proc = afplan("classify", *WAREHOUSE, "--depth", "0", "--policy", str(tmp_path / "file" / "p.json"))
    assert proc.returncode == 2 and "--policy: cannot write" in proc.stderr and not proc.stdout


def test_ask_strong_cyclic_answers_that_alone_by_policy_search(benchmarks, tmp_path):
    """What a FOND planner answers: no one-step analysis, no state graph; the policy validates."""
    d = benchmarks / "fond" / "blocksworld-ipc08"
    policy = tmp_path / "policy.json"
    proc, out = classify_json(str(d / "domain.pddl"), str(d / "p01.pddl"), "--ask", "strong-cyclic",
                              "--policy", str(policy))
    assert proc.returncode == 0, proc.stderr
    assert out["asked"] == ["strong-cyclic"] and "visible" not in out and out["strong_cyclic"] is True
    m = out["deep"]["missions"][0]
    assert m["decided_by"] == "policy search" and m["states"] is None and 0 < m["searched_states"] < 1000
    doc = validate_files(policy, d / "domain.pddl", d / "p01.pddl")
    assert doc["kind"] == out["policy_kind"] and doc["size"] == out["policy_size"]
    proc = afplan("classify", str(d / "domain.pddl"), str(d / "p01.pddl"), "--ask", "strong-cyclic")
    assert proc.stdout.startswith("deep resilience (visible actions, depth inf): strong-cyclic policy: yes\n")
    assert "decided by policy search from the start" in proc.stdout and "visible actions:" not in proc.stdout


def test_ask_leaves_open_only_what_it_asked_and_says_which(benchmarks):
    proc, out = classify_json(*triangle(benchmarks, "p03.pddl")[:2], "--ask", "strong-cyclic", "--state-limit", "5")
    assert proc.returncode == 3 and out["strong_cyclic"] is None
    assert "undecided within the state limit: strong-cyclic (try a larger --state-limit)" in proc.stderr
    proc, out = classify_json(*WAREHOUSE, "--ask", "system")
    assert proc.returncode == 0 and not DEEP_KEYS & set(out) and "visible" in out


@pytest.mark.parametrize("args, message", [
    (["--ask", "strong", "--plan", "plan.txt"], "--plan classifies a plan with the one-step analysis: add --ask system"),
    (["--ask", "cyclic"], "Invalid value for '--ask'"),
])
def test_bad_questions_exit_2_with_a_message(args, message):
    proc = afplan("classify", *WAREHOUSE[:2], *args)
    assert proc.returncode == 2, (proc.stdout, proc.stderr)
    assert message in proc.stderr and "Traceback" not in proc.stderr
