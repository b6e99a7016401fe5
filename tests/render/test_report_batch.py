"""``afplan report`` on a small real batch (tests/experiments/small.toml: the case study and
two 5x5 worlds, visible-only and antifragile, two seeds): the records carry each mission's
hazard-free optimum, and the paired table's and the per-design table's numbers agree with
what is computed here from episodes.jsonl by hand (scipy's bootstrap on those values)."""

from __future__ import annotations

import csv
import json
import statistics

import pytest

from conftest import ROOT, afplan
from test_report import _assert_png, percentile

SMALL = ROOT / "tests" / "experiments" / "small.toml"


@pytest.fixture(scope="module")
def batch(tmp_path_factory):
    d = tmp_path_factory.mktemp("small") / "out"
    done = afplan("batch", str(SMALL), "-o", str(d), "--workers", "2")
    assert done.returncode == 0, done.stderr
    report = d / "report"
    done = afplan("report", str(d), "-o", str(report))
    assert done.returncode == 0, done.stderr
    records = [json.loads(line) for line in (d / "episodes.jsonl").read_text().splitlines()]
    return records, report, done


def _csv(path) -> dict[tuple[str, str], dict]:
    with open(path, newline="") as f:
        return {(r["family"], r["design"]): r for r in csv.DictReader(f)}


def test_every_mission_has_its_hazard_free_optimum(batch):
    records, _, _ = batch
    assert len(records) == 12 and all(r["status"] == "ok" for r in records)
    for r in records:
        for m in r["missions"]:
            assert isinstance(m["optimum"], float) and m["optimum"] > 0, (r["id"], m)
            assert "start" not in m and "goal" not in m  # what the optimum was computed from stays out
    [first] = [r for r in records if r["id"] == "case-study/0/antifragile/1"]
    assert first["missions"][0]["optimum"] == 11.0  # the dock to the east bay, coarse moves (test_statistics)
    # the same world and start give the same optimum, whichever design and seed played it
    starts = {}
    for r in records:
        starts.setdefault((r["family"], r["world"]), []).append(r["missions"][0]["optimum"])
    assert all(len(set(v)) == 1 for v in starts.values())


def _relative(m: dict) -> float:
    return m["cost"] / m["optimum"] if m["achieved"] else 10.0


def _by_unit(records, family: str, design: str, value) -> list[float]:
    key = "world" if family == "grid-5x5" else "seed"
    units: dict[int, list[float]] = {}
    for r in records:
        if r["family"] == family and r["design"] == design:
            units.setdefault(r[key], []).extend(value(m) for m in r["missions"])
    return [statistics.mean(v) for _, v in sorted(units.items())]


def test_the_per_design_table_by_hand(batch):
    records, report, _ = batch
    rows = _csv(report / "summary.csv")
    for family, design in [("grid-5x5", "visible-only"), ("grid-5x5", "antifragile"), ("case-study", "antifragile")]:
        row = rows[(family, design)]
        worlds = _by_unit(records, family, design, _relative)
        assert float(row["relative_cost"]) == pytest.approx(statistics.mean(worlds), rel=1e-5)
        low, high = percentile(worlds)
        assert (float(row["relative_cost_ci_low"]), float(row["relative_cost_ci_high"])) == pytest.approx(
            (low, high), rel=1e-5)
    assert rows[("grid-5x5", "antifragile")]["interval"] == "95% percentile bootstrap over 2 worlds"
    assert rows[("case-study", "antifragile")]["interval"] == "95% percentile bootstrap over 2 seeds of one world"
    # the case study: antifragile achieves its 4 missions in both seeds, visible-only none
    assert rows[("case-study", "antifragile")]["success_rate_interval"] == "95% exact binomial over 4 missions"
    assert float(rows[("case-study", "antifragile")]["success_rate_ci_low"]) == pytest.approx(0.025 ** (1 / 4))


def test_the_paired_table_by_hand(batch):
    records, report, done = batch
    row = _csv(report / "paired.csv")[("grid-5x5", "visible-only")]
    by = {(r["world"], r["seed"]): r["missions"] for r in records if r["family"] == "grid-5x5"
          and r["design"] == "visible-only"}
    ref = {(r["world"], r["seed"]): r["missions"] for r in records if r["family"] == "grid-5x5"
           and r["design"] == "antifragile"}
    for column, value in [("success", lambda m: float(m["achieved"])), ("relative_cost", _relative)]:
        worlds = []
        for w in (0, 1):
            diffs = [value(m) - value(n) for s in (1, 2) for m, n in zip(by[(w, s)], ref[(w, s)])]
            worlds.append(statistics.mean(diffs))
        assert float(row[f"{column}_diff"]) == pytest.approx(statistics.mean(worlds), rel=1e-5)
        assert (float(row[f"{column}_diff_low"]), float(row[f"{column}_diff_high"])) == pytest.approx(
            percentile(worlds), rel=1e-5)
    assert int(row["pairs"]) == 12 and row["interval"] == "95% percentile bootstrap over 2 worlds"
    both = [m["cost"] - n["cost"] for k in by for m, n in zip(by[k], ref[k]) if m["achieved"] and n["achieved"]]
    assert int(row["both_achieved"]) == len(both) > 0
    blocks = done.stdout.split("\n\n")
    assert blocks[0].startswith("case-study (1 world, 2 seeds): each design against antifragile, paired")
    assert "grid-5x5 (2 worlds, 2 seeds): each design against antifragile" in blocks[1]
    assert "per design, means per mission" in blocks[2]


def test_the_performance_profile_is_written(batch):
    _, report, done = batch
    assert f"wrote {report / 'performance-profile.png'}" in done.stderr
    width, height = _assert_png(report / "performance-profile.png")
    assert width > height  # a column per family, two rows
