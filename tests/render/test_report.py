"""``afplan report``: a batch's results as tables and plots.

The results directories here are synthetic (``write_results``: episodes as ``afplan
batch`` records them, with designs that behave as the real ones do -- the fragile
baseline failing once a hazard strikes, the antifragile agent meeting fewer hazards as
it learns); the numbers of the CSVs are checked against values computed here by hand
(a world's value averaged here, its interval scipy's bootstrap called directly on those
values), the plots for being real images of a sensible size, bad inputs for exit 2 at a
location.  test_report_batch.py reports on a small real batch.
"""

from __future__ import annotations

import csv
import json
import math
import os
import random
import statistics
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from antifragile_pddl.errors import InputError
from antifragile_pddl.experiments.statistics import SEED
from antifragile_pddl.render import batch_report as rp
from antifragile_pddl.render import comparison as cp

from conftest import afplan

PNG = b"\x89PNG\r\n\x1a\n"
PLOTS = ["learning-curve.png", "planning-time.png", "support-cost.png"]
FILES = ["paired.csv", "performance-profile.png", "summary.csv", *PLOTS]
DESIGNS = ["plan-once", "visible-only", "all-visible", "antifragile", "antifragile-now-all-robust-rejoin"]


# ---------------------------------------------------------------- synthetic results


def _mission(rng: random.Random, design: str, number: int, met_before: int) -> dict:
    """One mission as a batch records it; hazards strike from mission 1, and an agent that
    learns (antifragile) meets fewer of them once it has met some."""
    learns = design.startswith("antifragile")
    p_hazard = 0.7 if not (learns and met_before) else 0.25
    hazards = int(rng.random() < p_hazard) + int(rng.random() < 0.1)
    if design == "plan-once":
        achieved = hazards == 0
    elif design == "visible-only":
        achieved = hazards == 0 or rng.random() < 0.5
    else:
        achieved = rng.random() < (0.8 if design == "all-visible" else 0.75 + 0.05 * min(met_before, 3))
    steps = rng.randint(10, 24)
    visible = {"all-visible": 4, "plan-once": 2, "visible-only": 2}.get(design, 2 + min(met_before, 2))
    replans = 0 if design == "plan-once" else hazards + int(rng.random() < 0.3)
    return {"number": number, "name": f"mission {number}", "achieved": achieved,
            "cost": float(steps * rng.choice([2, 3, 4])) if achieved else float(steps), "optimum": 20.0 + number,
            "steps": steps, "hazards": hazards, "replans": replans,
            "planning_s": round(0.004 * (1 + replans) * (3 if design == "all-visible" else 1) * rng.uniform(0.5, 1.5), 5),
            "empowering": int(learns and hazards > 0), "unlocked": 2 if learns and hazards and not met_before else 0,
            "support_cost": visible * steps, "attempts": 1}


def episode(family: str, world: int, design: str, seed: int, missions: int = 4, status: str = "ok") -> dict:
    rng = random.Random(f"{family}/{world}/{design}/{seed}")
    out, met = [], 0
    for k in range(1, missions + 1):
        m = _mission(rng, design, k, met)
        met += m["hazards"]
        out.append(m)
    failed = status == "failed"
    return {"id": f"{family}/{world}/{design}/{seed}", "family": family, "world": world, "design": design,
            "scenario": "problems/robot/scenario.toml" if family == "case-study" else f"{family}#{world}",
            "seed": seed, "status": status, "error": "PlannerFailure: planner crashed" if failed else None,
            "elapsed_s": round(rng.uniform(0.2, 1.5), 3), "worker": f"local-{seed % 2}",
            "missions": [] if failed else out}


def write_results(d: Path, *, families=(("case-study", 1), ("grid-8x8", 3)), designs=DESIGNS,
                  seeds=range(5), failed=(), torn: bool = False, shuffle: bool = True) -> list[dict]:
    """A results directory as ``afplan batch`` writes it; returns the records (torn aside)."""
    d.mkdir(parents=True, exist_ok=True)
    records = [episode(f, w, des, s, status="failed" if (f, w, des, s) in failed else "ok")
               for f, worlds in families for w in range(worlds) for des in designs for s in seeds]
    if shuffle:  # workers finish in any order
        random.Random(0).shuffle(records)
    text = "".join(json.dumps(r) + "\n" for r in records)
    if torn:
        text += json.dumps(episode("case-study", 0, designs[0], 99))[:57]  # killed while writing it
    (d / "episodes.jsonl").write_text(text)
    (d / "experiment.toml").write_text('name = "synthetic"\nseeds = [0, 1, 2, 3, 4]\n')
    (d / "meta.json").write_text(json.dumps({"afplan": "test", "start": "2026-01-01T00:00:00"}))
    return records


@pytest.fixture(scope="module")
def results_dir(tmp_path_factory) -> tuple[Path, list[dict]]:
    d = tmp_path_factory.mktemp("batch")
    return d, write_results(d, failed={("grid-8x8", 1, "visible-only", 2)}, torn=True)


@pytest.fixture(scope="module")
def reported(results_dir, tmp_path_factory):
    d, _ = results_dir
    out = tmp_path_factory.mktemp("report") / "out"
    done = afplan("report", str(d), "-o", str(out))
    assert done.returncode == 0, done.stderr
    with open(out / "summary.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    return out, rows, done


def _row(rows: list[dict], design: str, family: str) -> dict:
    [row] = [r for r in rows if r["design"] == design and r["family"] == family]
    return row


def percentile(values) -> tuple[float, float]:
    """scipy's percentile bootstrap of the mean, as the report's statistics are to call it."""
    v = np.asarray(values, dtype=float)
    if np.all(v == v[0]):
        return v[0], v[0]
    ci = stats.bootstrap((v,), np.mean, confidence_level=0.95, n_resamples=9999, method="percentile",
                         rng=np.random.default_rng(SEED)).confidence_interval
    return ci.low, ci.high


def clopper_pearson(k: int, n: int) -> tuple[float, float]:
    """In closed form, from the beta distribution."""
    return (0.0 if k == 0 else stats.beta.ppf(0.025, k, n - k + 1)), (1.0 if k == n else stats.beta.ppf(0.975, k + 1, n - k))


def units_of(records: list[dict], design: str, family: str) -> dict[int, list[dict]]:
    """The missions of each unit of a family: its worlds, or the seeds of a one-world family."""
    mine = [r for r in records if r["design"] == design and r["family"] == family and r["status"] == "ok"]
    worlds = {r["world"] for r in records if r["family"] == family}
    key = "world" if len(worlds) > 1 else "seed"
    out: dict[int, list[dict]] = {}
    for r in mine:
        out.setdefault(r[key], []).extend(r["missions"])
    return dict(sorted(out.items()))


def relative(m: dict) -> float:
    return m["cost"] / m["optimum"] if m["achieved"] else 10.0


# ---------------------------------------------------------------- the table


def test_one_row_per_design_and_family_with_the_documented_columns(reported):
    out, rows, _ = reported
    with open(out / "summary.csv", newline="") as f:
        assert next(csv.reader(f)) == rp.SUMMARY_COLUMNS
    assert [(r["family"], r["design"]) for r in rows] == [(f, d) for f in ("case-study", "grid-8x8") for d in DESIGNS]


@pytest.mark.parametrize("design, family", [("antifragile", "grid-8x8"), ("plan-once", "case-study"),
                                            ("visible-only", "grid-8x8")])
def test_the_rows_agree_with_a_computation_by_hand(results_dir, reported, design, family):
    _, records = results_dir
    _, rows, _ = reported
    row = _row(rows, design, family)
    mine = [r for r in records if r["design"] == design and r["family"] == family]
    ok = [r for r in mine if r["status"] == "ok"]
    assert int(row["episodes"]) == len(mine) and int(row["failed_episodes"]) == len(mine) - len(ok)
    assert int(row["missions"]) == sum(len(r["missions"]) for r in ok)
    units = units_of(records, design, family)
    rates = [statistics.mean(m["achieved"] for m in ms) for ms in units.values()]
    costs = [statistics.mean(m["cost"] for m in ms if m["achieved"]) for ms in units.values()
             if any(m["achieved"] for m in ms)]
    rel = [statistics.mean(relative(m) for m in ms) for ms in units.values()]
    for column, values in [("success_rate", rates), ("cost_achieved", costs), ("relative_cost", rel)]:
        low, high = percentile(values)
        assert float(row[column]) == pytest.approx(statistics.mean(values), rel=1e-5), column
        assert float(row[f"{column}_ci_low"]) == pytest.approx(low, rel=1e-5), column
        assert float(row[f"{column}_ci_high"]) == pytest.approx(high, rel=1e-5), column
    over = "3 worlds" if family == "grid-8x8" else "5 seeds of one world"
    assert row["interval"] == row["success_rate_interval"] == f"95% percentile bootstrap over {over}"
    all_ms = [m for r in ok for m in r["missions"]]
    for column, key in [("hazards_per_mission", "hazards"), ("replans_per_mission", "replans"),
                        ("empowering_per_mission", "empowering"), ("unlocked_per_mission", "unlocked")]:
        assert float(row[column]) == pytest.approx(sum(m[key] for m in all_ms) / len(all_ms), rel=1e-5)
    support = [statistics.mean(m["support_cost"] for m in ms) for ms in units.values()]
    assert float(row["support_cost_per_mission"]) == pytest.approx(statistics.mean(support), rel=1e-5)


def test_a_rate_interval_stays_within_0_and_1(reported):
    _, rows, _ = reported
    for r in rows:
        assert 0.0 <= float(r["success_rate_ci_low"]) <= float(r["success_rate"]) <= float(r["success_rate_ci_high"]) <= 1


def test_a_row_at_100_percent_prints_its_exact_interval(tmp_path):
    records = write_results(tmp_path, families=(("grid-8x8", 3),), designs=["plan-once", "antifragile"], seeds=[0, 1])
    for r in records:
        for m in r["missions"]:
            m["achieved"] = r["design"] == "antifragile"
    (tmp_path / "episodes.jsonl").write_text("".join(json.dumps(r) + "\n" for r in records))
    table = rp.summary(rp.read_results(tmp_path)).set_index("design")
    # 3 worlds x 4 missions, each achieved in both seeds (or in none): 12 trials
    for design, k in (("antifragile", 12), ("plan-once", 0)):
        row = table.loc[design]
        assert (row["success_rate_ci_low"], row["success_rate_ci_high"]) == pytest.approx(clopper_pearson(k, 12))
        assert row["success_rate_interval"] == "95% exact binomial over 12 missions"
        assert row["interval"] == "95% percentile bootstrap over 3 worlds"
    text = rp.summary_text(table.reset_index())
    assert "100% [74%, 100%]" in text and "0% [0%, 26%]" in text
    assert "success at 0% or 100%: 95% exact binomial over 12 missions" in text


def test_one_seed_gives_no_interval_and_says_so(tmp_path):
    write_results(tmp_path, seeds=[7], families=(("case-study", 1),), designs=["plan-once", "antifragile"])
    results = rp.read_results(tmp_path)
    table = rp.summary(results)
    assert list(table["interval"]) == ["none: one world, one seed"] * 2
    assert table["cost_achieved_ci_high"].isna().all() and table["relative_cost_ci_low"].isna().all()
    # a rate strictly between 0 and 1 has none either; at 0% or 100%, the exact interval over the missions
    for row in table.to_dict("records"):
        if 0 < row["success_rate"] < 1:
            assert math.isnan(row["success_rate_ci_low"]) and row["success_rate_interval"] == "none: one world, one seed"
        else:
            k = int(row["success_rate"] * 4)
            assert (row["success_rate_ci_low"], row["success_rate_ci_high"]) == pytest.approx(clopper_pearson(k, 4))
    assert rp.summary_text(table).startswith(
        "case-study (1 world, 1 seed): per design, means per mission\n  no interval: one world, one seed\n")
    (tmp_path / "curve.png").write_bytes(rp.learning_curve(results))
    _assert_png(tmp_path / "curve.png")


def test_metrics_a_batch_did_not_record_are_unknown_not_zero(tmp_path):
    records = write_results(tmp_path, families=(("case-study", 1),), designs=["antifragile"], seeds=[0, 1])
    for r in records:
        for m in r["missions"]:
            del m["planning_s"], m["replans"]
            m["support_cost"] = None
    (tmp_path / "episodes.jsonl").write_text("".join(json.dumps(r) + "\n" for r in records))
    results = rp.read_results(tmp_path)
    [row] = rp.summary(results).to_dict("records")
    assert all(math.isnan(row[c]) for c in ("planning_s_per_mission", "planning_s_ci_low", "replans_per_mission",
                                             "support_cost_per_mission"))
    assert row["success_rate"] > 0 and row["hazards_per_mission"] >= 0
    (tmp_path / "planning.png").write_bytes(rp.planning_time(results))  # panels that say "no data"
    _assert_png(tmp_path / "planning.png")


def test_the_paired_table_then_the_per_design_table_on_stdout_and_the_notes_on_stderr(reported):
    out, _, done = reported
    blocks = done.stdout.rstrip("\n").split("\n\n")
    assert len(blocks) == 4
    heads = ["case-study (1 world, 5 seeds)", "grid-8x8 (3 worlds, 5 seeds)"]
    for block, head, over in zip(blocks[:2], heads, ["5 seeds of one world", "3 worlds"]):
        lines = block.splitlines()
        assert lines[0] == (f"{head}: each design against antifragile, paired on the same world, seed and mission; "
                            "Δ = design − antifragile")
        assert lines[1] == f"  [95% percentile bootstrap over {over}]"
        assert lines[2] == "  relative cost: executed cost / hazard-free optimum, a mission not achieved at 10x"
        table = [ln for ln in lines if ln.startswith(("design", *DESIGNS))]
        assert table[0].split()[:4] == ["design", "pairs", "success", "Δ"]
        assert [ln.split()[0] for ln in table[1:]] == [d for d in DESIGNS if d != "antifragile"]
    assert "p: no test: one world" in blocks[0] and "p: Wilcoxon signed-rank over worlds" in blocks[1]
    for block, head, over in zip(blocks[2:], heads, ["5 seeds of one world", "3 worlds"]):
        lines = block.splitlines()
        assert lines[:2] == [f"{head}: per design, means per mission", f"  [95% percentile bootstrap over {over}]"]
        table = [ln for ln in lines if ln.startswith(("design", *DESIGNS))]
        assert table[0].split()[:5] == ["design", "episodes", "success", "relative", "cost"]
        assert [ln.split()[0] for ln in table[1:]] == DESIGNS
    assert "(1 failed)" in done.stdout and "%" in done.stdout
    assert "ignored a torn last line" in done.stderr
    assert "1 of 100 episodes failed" in done.stderr
    for name in FILES:
        assert f"wrote {out / name}" in done.stderr


def test_the_paired_differences_by_hand(results_dir, reported):
    out, _, _ = reported
    _, records = results_dir
    with open(out / "paired.csv", newline="") as f:
        rows = {(r["family"], r["design"]): r for r in csv.DictReader(f)}
    assert list(rows) == [(f, d) for f in ("case-study", "grid-8x8") for d in DESIGNS if d != "antifragile"]
    ok = {(r["family"], r["world"], r["design"], r["seed"]): r["missions"] for r in records if r["status"] == "ok"}
    for family, design in [("grid-8x8", "plan-once"), ("grid-8x8", "visible-only"), ("case-study", "all-visible")]:
        row = rows[(family, design)]
        assert row["reference"] == "antifragile"
        pairs = [(w, m, n) for (f, w, d, s), ms in ok.items() if f == family and d == design
                 and (f, w, "antifragile", s) in ok
                 for m, n in zip(ms, ok[(f, w, "antifragile", s)])]
        unit = [(w if family == "grid-8x8" else s) for (f, w, d, s), ms in ok.items() if f == family and d == design
                and (f, w, "antifragile", s) in ok for _ in ms]
        assert int(row["pairs"]) == len(pairs)
        for column, value, lower in [("success", lambda m: float(m["achieved"]), False),
                                     ("relative_cost", relative, True)]:
            diffs = [value(m) - value(n) for _, m, n in pairs]
            by_unit = [statistics.mean(d for d, u in zip(diffs, unit) if u == k) for k in sorted(set(unit))]
            low, high = percentile(by_unit)
            assert float(row[f"{column}_diff"]) == pytest.approx(statistics.mean(by_unit), rel=1e-5, abs=1e-9)
            assert float(row[f"{column}_diff_low"]) == pytest.approx(low, rel=1e-5, abs=1e-9)
            assert float(row[f"{column}_diff_high"]) == pytest.approx(high, rel=1e-5, abs=1e-9)
            better = sum((d < 0) if lower else (d > 0) for d in diffs) / len(diffs)
            assert float(row[f"{column}_better"]) == pytest.approx(better, rel=1e-5, abs=1e-9)
            assert float(row[f"{column}_tied"]) == pytest.approx(diffs.count(0.0) / len(diffs), rel=1e-5, abs=1e-9)
            if family == "grid-8x8":
                assert float(row[f"{column}_p"]) == pytest.approx(stats.wilcoxon(by_unit).pvalue, rel=1e-5)
            else:
                assert row[f"{column}_p"] == ""  # one world: no test
        both = [(m["cost"] - n["cost"], u) for (_, m, n), u in zip(pairs, unit) if m["achieved"] and n["achieved"]]
        assert int(row["both_achieved"]) == len(both)
        by_unit = [statistics.mean(d for d, u in both if u == k) for k in sorted({u for _, u in both})]
        assert float(row["cost_both_diff"]) == pytest.approx(statistics.mean(by_unit), rel=1e-5)


def test_another_reference_and_an_unknown_one(results_dir, tmp_path):
    d, _ = results_dir
    done = afplan("report", str(d), "-o", str(tmp_path / "out"), "--reference", "plan-once")
    assert done.returncode == 0, done.stderr
    with open(tmp_path / "out" / "paired.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert {r["reference"] for r in rows} == {"plan-once"} and "plan-once" not in {r["design"] for r in rows}
    assert "each design against plan-once" in done.stdout
    err = _fails(str(d), "-o", str(tmp_path / "other"), "--reference", "nope")
    assert err.startswith(f"{d / 'episodes.jsonl'}: --reference: no design 'nope' in these results (they have "
                          "plan-once, visible-only,")
    assert not (tmp_path / "other").exists()


def test_the_report_is_the_same_each_time(results_dir, reported, tmp_path):
    d, _ = results_dir
    out, _, first = reported
    done = afplan("report", str(d), "-o", str(tmp_path / "again"))
    assert done.stdout == first.stdout
    for name in ("summary.csv", "paired.csv"):
        assert (tmp_path / "again" / name).read_bytes() == (out / name).read_bytes()


def test_an_episode_recorded_twice_counts_once_as_first_recorded(tmp_path):
    # as a batch's --resume does: the first record of an id is the episode's
    records = write_results(tmp_path, families=(("case-study", 1),), designs=["antifragile"], seeds=[0, 1])
    again = dict(records[0], missions=[dict(m, achieved=not m["achieved"]) for m in records[0]["missions"]])
    with open(tmp_path / "episodes.jsonl", "a") as f:
        f.write(json.dumps(again) + "\n")
    results = rp.read_results(tmp_path)
    assert results.duplicates == 1 and len(results.episodes) == 2
    kept = results.missions[results.missions["id"] == again["id"]]["achieved"].tolist()
    assert kept == [m["achieved"] for m in records[0]["missions"]]


def test_failed_episodes_only(tmp_path):
    # every episode of a design failed: its row says so, with no rates (not a crash)
    write_results(tmp_path, families=(("case-study", 1),), designs=["antifragile", "plan-once"], seeds=[0, 1],
                  failed={("case-study", 0, "plan-once", 0), ("case-study", 0, "plan-once", 1)})
    table = rp.summary(rp.read_results(tmp_path))
    [row] = table[table["design"] == "plan-once"].to_dict("records")
    assert (row["episodes"], row["failed_episodes"], row["missions"]) == (2, 2, 0)
    assert math.isnan(row["success_rate"]) and row["interval"] == "none: no mission recorded"
    [line] = [ln for ln in rp.summary_text(table).splitlines() if ln.startswith("plan-once")]
    assert line.split() == ["plan-once", "2", "(2", "failed)", "-", "-", "-", "-", "-", "-"]


# ---------------------------------------------------------------- the plots


def _assert_png(path: Path, min_size=(600, 500), max_size=(3000, 2500)) -> tuple[int, int]:
    import matplotlib.image

    data = path.read_bytes()
    assert data[:8] == PNG and len(data) > 20_000, path
    height, width = matplotlib.image.imread(path).shape[:2]
    assert min_size[0] <= width <= max_size[0] and min_size[1] <= height <= max_size[1], (path, width, height)
    return width, height


def test_the_plots_are_images_of_a_sensible_size(reported):
    out, _, _ = reported
    assert sorted(p.name for p in out.iterdir()) == sorted(FILES)
    for name in [*PLOTS, cp.PROFILE]:
        _assert_png(out / name)


def test_one_design_has_no_paired_table(tmp_path):
    write_results(tmp_path / "batch", families=(("grid-8x8", 2),), designs=["antifragile"], seeds=[0, 1])
    done = afplan("report", str(tmp_path / "batch"), "-o", str(tmp_path / "out"))
    assert done.returncode == 0, done.stderr
    assert "one design: no paired table" in done.stderr and "paired on the same world" not in done.stdout
    assert not (tmp_path / "out" / "paired.csv").exists() and (tmp_path / "out" / cp.PROFILE).exists()


def test_a_design_has_one_colour_in_every_plot():
    styles = rp.design_styles(["antifragile-b", "antifragile", "plan-once", "antifragile-a"])
    assert list(styles) == ["plan-once", "antifragile", "antifragile-a", "antifragile-b"]
    assert styles["antifragile"][0] == rp.DESIGN_COLOURS["antifragile"]
    assert len({c for c, _ in styles.values()}) == len({m for _, m in styles.values()}) == 4
    assert rp.design_styles(["antifragile-a", "antifragile"]) == {d: styles[d] for d in ["antifragile", "antifragile-a"]}


def test_metrics_orders_of_magnitude_apart_go_on_a_log_scale(tmp_path):
    records = write_results(tmp_path, families=(("case-study", 1),), designs=["visible-only", "antifragile"],
                            seeds=[0, 1, 2])
    for r in records:
        for m in r["missions"]:
            m["planning_s"] *= 5000 if r["design"] == "antifragile" else 1
            m["support_cost"] = 0 if r["design"] == "visible-only" else m["support_cost"]  # a 0 among them
    (tmp_path / "episodes.jsonl").write_text("".join(json.dumps(r) + "\n" for r in records))
    results = rp.read_results(tmp_path)
    for name, draw in (("planning.png", rp.planning_time), ("support.png", rp.support_cost)):
        (tmp_path / name).write_bytes(draw(results))
        _assert_png(tmp_path / name)


def test_a_family_is_a_column_of_panels(reported, tmp_path):
    out, _, _ = reported  # two families
    write_results(tmp_path, families=(("case-study", 1),), designs=["plan-once", "antifragile"], seeds=[0, 1, 2])
    (tmp_path / "curve.png").write_bytes(rp.learning_curve(rp.read_results(tmp_path)))
    one, height = _assert_png(tmp_path / "curve.png")
    two, height2 = _assert_png(out / "learning-curve.png")
    assert two > one + 300 and abs(height - height2) < 60  # as high, but for a legend row


# ---------------------------------------------------------------- bad input


def _fails(*args: str) -> str:
    done = afplan("report", *args)
    assert done.returncode == 2, (done.returncode, done.stderr)
    assert "Traceback" not in done.stderr and done.stdout == ""
    return done.stderr


def test_a_missing_directory(tmp_path):
    assert _fails(str(tmp_path / "nope"), "-o", str(tmp_path / "out")).startswith(
        f"{tmp_path / 'nope'}: no such results directory")
    assert not (tmp_path / "out").exists()


def test_a_directory_without_episodes(tmp_path):
    (tmp_path / "r").mkdir()
    err = _fails(str(tmp_path / "r"), "-o", str(tmp_path / "out" / "deep"))
    assert err.startswith(f"{tmp_path / 'r' / 'episodes.jsonl'}: no episodes.jsonl")
    assert not (tmp_path / "out").exists()


def test_an_empty_record_file(tmp_path):
    (tmp_path / "episodes.jsonl").write_text("")
    assert "episodes.jsonl: no episode recorded" in _fails(str(tmp_path), "-o", str(tmp_path / "out"))


RECORD = '{"id": "a/0/x/1", "design": "x", "seed": 1, "status": "ok", "missions": '


@pytest.mark.parametrize("line, at, message", [
    ('{"id": "case-study/0/x/1", "design": "x", ', 43, "not an episode record: Expecting property name"),
    ("[1, 2]", 1, "not an episode record: expected a JSON object, got [1, 2]"),
    (RECORD.replace('"ok"', '"done"') + "[]}", '"status"', "'status' must be \"ok\" or \"failed\", got \"done\""),
    ('{"id": "a/0/x/1", "design": "x", "seed": 1, "status": "ok"}', 1, "no 'missions'"),
    (RECORD.replace("1,", '"1",') + "[]}", '"seed"', "'seed' must be an integer, got \"1\""),
    (RECORD + '{"number": 1}}', '"missions"', "'missions' must be a list, got {\"number\": 1}"),
    (RECORD + '[{"number": 0, "achieved": true}]}', '"number"', "missions[0].number must be a positive integer"),
    (RECORD + '[{"number": 1, "achieved": 1}]}', '"achieved"', "missions[0].achieved must be true or false, got 1"),
    (RECORD + '[{"number": 1, "achieved": true}, {"number": 2, "achieved": true, "cost": "12"}]}', '"cost"',
     "missions[1].cost must be a number or null, got \"12\""),
], ids=["torn-inside", "not-an-object", "status", "no-missions", "seed", "missions", "number", "achieved", "cost"])
def test_a_line_that_is_not_a_record_is_located(tmp_path, line, at, message):
    col = at if isinstance(at, int) else line.index(at) + 1  # the column of the offending key
    good = [json.dumps(episode("case-study", 0, "antifragile", s)) for s in range(3)]
    (tmp_path / "episodes.jsonl").write_text("\n".join([good[0], good[1], line, good[2]]) + "\n")
    err = _fails(str(tmp_path), "-o", str(tmp_path / "out"))
    assert err.startswith(f"{tmp_path / 'episodes.jsonl'}:3:{col}: "), err
    assert message in err and len(err.splitlines()) == 1
    assert not (tmp_path / "out").exists()


def test_a_bad_last_line_that_is_complete_is_an_error_not_a_torn_one(tmp_path):
    good = json.dumps(episode("case-study", 0, "antifragile", 0))
    (tmp_path / "episodes.jsonl").write_text(good + "\n" + good[:40] + "\n")  # it ends with a newline
    assert f"{tmp_path / 'episodes.jsonl'}:2:" in _fails(str(tmp_path), "-o", str(tmp_path / "out"))
    (tmp_path / "episodes.jsonl").write_text(good + "\n" + good[:40])  # it does not: torn, ignored
    assert rp.read_results(tmp_path).torn


def test_an_output_that_cannot_be_written(results_dir, tmp_path):
    d, _ = results_dir
    (tmp_path / "file").write_text("x")
    assert _fails(str(d), "-o", str(tmp_path / "file")).startswith(
        f"{tmp_path / 'file'}: -o: cannot write the directory: it is a file")
    assert _fails(str(d), "-o", str(tmp_path / "file" / "sub")).startswith(f"{tmp_path / 'file' / 'sub'}: -o: ")
    if os.geteuid() != 0:  # root writes anywhere: the probe cannot fail
        ro = tmp_path / "ro"
        ro.mkdir()
        ro.chmod(0o500)
        try:
            assert "-o: cannot write the directory" in _fails(str(d), "-o", str(ro / "out"))
        finally:
            ro.chmod(0o700)
    assert (tmp_path / "file").read_text() == "x"


def test_a_failure_midway_leaves_nothing_half_written(tmp_path, monkeypatch):
    from antifragile_pddl.cli import report as cli

    files = {name: f"the new {name}".encode() for name in ["summary.csv", *PLOTS]}
    out = tmp_path / "new" / "deep"
    calls = []

    def fail_on_the_third(directory, files):
        for name, data in files.items():
            calls.append(name)
            if len(calls) == 3:
                raise OSError(28, "No space left on device")
            (directory / name).write_bytes(data)

    monkeypatch.setattr(cli, "_write", fail_on_the_third)
    with pytest.raises(InputError, match="cannot write the report: No space left on device"):
        cli._publish(out, files)
    assert not (tmp_path / "new").exists()
    old = tmp_path / "old"
    old.mkdir()
    (old / "summary.csv").write_text("the earlier report")
    (old / "notes.txt").write_text("mine")
    calls.clear()
    with pytest.raises(InputError):
        cli._publish(old, files)
    assert sorted(p.name for p in old.iterdir()) == ["notes.txt", "summary.csv"]
    assert (old / "summary.csv").read_text() == "the earlier report"
    monkeypatch.undo()
    cli._publish(old, files)
    assert sorted(p.name for p in old.iterdir()) == sorted(["notes.txt", "summary.csv", *PLOTS])
    assert (old / "summary.csv").read_text() == "the new summary.csv" and (old / "notes.txt").read_text() == "mine"
    cli._publish(out, files)  # a new directory and its parents
    assert sorted(p.name for p in out.iterdir()) == sorted(["summary.csv", *PLOTS])
