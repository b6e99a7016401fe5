"""``afplan report`` on the designs of issue 12: antifragile-memory and fleet-N.

The results here are written by hand (episodes as ``afplan batch`` records them, with the
per-mission ``surprises``, ``recalled``, ``recalled_from_others``, ``episode`` and, for a
fleet, ``agent``); the expected numbers are worked out in the comments beside them (each
world's value by hand, its interval scipy's bootstrap on those values).  An older batch's
records (none of the new keys, no optimum) still report, their unknowns unknown.
"""

from __future__ import annotations

import csv
import json
import math
import shutil
import statistics
from pathlib import Path

import pytest

from antifragile_pddl.errors import InputError
from antifragile_pddl.render import batch_report as rp

from conftest import afplan
from test_report import clopper_pearson, percentile

PNG = b"\x89PNG\r\n\x1a\n"
PLOTS = ["learning-curve.png", "planning-time.png", "support-cost.png"]
FILES = ["paired.csv", "performance-profile.png", "summary.csv", *PLOTS]
FIGURE = "memory-and-fleet.png"

# Per family, world, design and seed: the missions as "T1" (achieved, 1 surprise) or "F0"
# (not achieved, none); a fleet's agents apart with "|" (agent-1 first).
GRID = {
    (0, "antifragile"): {1: "T1 T0", 2: "F1 T0", 3: "T0 T0"},
    (0, "antifragile-memory"): {1: "T1 T1", 2: "T0 T1", 3: "T0 T0"},
    (0, "fleet-2"): {1: "T1 T0 | T0 F0", 2: "T1 T0 | T1 T0", 3: "T0 T0 | T0 T0"},
    (1, "antifragile"): {1: "T2 T0", 2: "T1 T1", 3: "T1 F0"},
    (1, "antifragile-memory"): {1: "F2 T1", 2: "T1 T0", 3: "T0 T0"},
    (1, "fleet-2"): {1: "T1 T1 | T0 T0", 2: "T2 T0 | F0 T0", 3: "T1 T0 | T0 T0"},
}
CASE = {  # one world: no interval over worlds
    (0, "antifragile"): {1: "T1", 2: "T1", 3: "T1"},
    (0, "antifragile-memory"): {1: "T1", 2: "T0", 3: "T0"},
    (0, "fleet-2"): {1: "T1 | T0", 2: "T1 | T0", 3: "T0 | T0"},
}


def _missions(text: str, design: str, seed: int) -> list[dict]:
    out = []
    for i, agent in enumerate(text.split("|"), 1):
        for number, m in enumerate(agent.split(), 1):
            mission = {"number": number, "name": f"mission {number}", "achieved": m[0] == "T", "cost": 10.0,
                       "steps": 5, "hazards": int(m[1:]) + 1, "replans": 0, "planning_s": 0.01, "empowering": 0,
                       "unlocked": 0, "support_cost": 20, "attempts": 1, "surprises": int(m[1:]),
                       "recalled": 3 * (number - 1), "recalled_from_others": i - 1}
            if design == "antifragile-memory":
                mission["episode"] = seed  # seeds 1, 2, 3: the chain's episodes 1, 2, 3
            if design.startswith("fleet-"):
                mission |= {"agent": f"agent-{i}", "episode": 1}
            out.append(mission)
    return out


def _records(families: dict[str, dict]) -> list[dict]:
    return [{"id": f"{family}/{world}/{design}/{seed}", "family": family, "world": world, "design": design,
             "scenario": "s.toml", "seed": seed, "status": "ok", "error": None, "elapsed_s": 1.0,
             "missions": _missions(text, design, seed)}
            for family, table in families.items() for (world, design), seeds in table.items()
            for seed, text in seeds.items()]


def _write(d: Path, records: list[dict], name: str = "hand") -> Path:
    d.mkdir(parents=True, exist_ok=True)
    (d / "episodes.jsonl").write_text("".join(json.dumps(r) + "\n" for r in records))
    (d / "experiment.toml").write_text(f'name = "{name}"\n')
    return d


def _t(values: list[float]) -> tuple[float, float, float]:
    """The mean and the report's interval (scipy's percentile bootstrap) of these values."""
    return (statistics.mean(values), *percentile(values))


def _assert_png(path: Path, min_size=(700, 600), max_size=(3000, 2600)) -> tuple[int, int]:
    import matplotlib.image

    data = path.read_bytes()
    assert data[:8] == PNG and len(data) > 20_000, path
    height, width = matplotlib.image.imread(path).shape[:2]
    assert min_size[0] <= width <= max_size[0] and min_size[1] <= height <= max_size[1], (path, width, height)
    return width, height


@pytest.fixture(scope="module")
def reported(tmp_path_factory):
    d = _write(tmp_path_factory.mktemp("batch"), _records({"grid": GRID, "case-study": CASE}))
    out = tmp_path_factory.mktemp("report") / "out"
    done = afplan("report", str(d), "-o", str(out))
    assert done.returncode == 0, done.stderr
    with open(out / "summary.csv", newline="") as f:
        rows = {(r["family"], r["design"]): r for r in csv.DictReader(f)}
    return d, out, rows, done


# ---------------------------------------------------------------- reading


def test_the_new_keys_are_read_and_agent_defaults_to_agent_1(tmp_path):
    records = _records({"grid": GRID})
    del records[0]["missions"][0]["surprises"]  # an older record's mission: unknown, not 0
    results = rp.read_results(_write(tmp_path, records))
    ms = results.missions
    first = ms[ms["id"] == records[0]["id"]].iloc[0]
    assert math.isnan(first["surprises"]) and math.isnan(first["episode"]) and first["agent"] == "agent-1"
    fleet = ms[(ms["design"] == "fleet-2") & (ms["id"] == "grid/0/fleet-2/1")]
    assert list(fleet["agent"]) == ["agent-1", "agent-1", "agent-2", "agent-2"]
    assert list(fleet["recalled_from_others"]) == [0.0, 0.0, 1.0, 1.0]
    assert list(fleet["recalled"]) == [0.0, 3.0, 0.0, 3.0] and set(fleet["episode"]) == {1.0}
    memory = ms[ms["design"] == "antifragile-memory"].groupby("seed")["episode"].unique()
    assert {s: list(e) for s, e in memory.items()} == {1: [1.0], 2: [2.0], 3: [3.0]}
    assert ms["agent"][ms["design"] != "fleet-2"].eq("agent-1").all()


def test_an_agent_that_is_not_a_name_is_located(tmp_path):
    [record] = _records({"grid": {(0, "fleet-2"): {1: "T1 | T0"}}})
    record["missions"][1]["agent"] = 2
    _write(tmp_path, [record])
    with pytest.raises(InputError, match=r"missions\[1\]\.agent must be a non-empty string or null, got 2") as e:
        rp.read_results(tmp_path)
    text = (tmp_path / "episodes.jsonl").read_text()
    assert e.value.loc.line == 1 and e.value.loc.col == text.index('"agent": 2') + 1


# ---------------------------------------------------------------- the table


def test_surprises_and_the_surprise_free_rate_by_hand(reported):
    _, out, rows, _ = reported
    with open(out / "summary.csv", newline="") as f:
        assert next(csv.reader(f)) == rp.SUMMARY_COLUMNS
    # Per world, over its three seeds (missions, or a fleet's agent-missions):
    #   antifragile  surprises 2/6, 5/6       surprise-free (achieved, 0 surprises) 4/6, 1/6
    #   memory                 3/6, 4/6                                             3/6, 3/6
    #   fleet-2                3/12, 5/12 (12 agent-missions a world)               8/12, 7/12
    expected = {"antifragile": ([2 / 6, 5 / 6], [4 / 6, 1 / 6], 1, 12),
                "antifragile-memory": ([3 / 6, 4 / 6], [3 / 6, 3 / 6], 1, 12),
                "fleet-2": ([3 / 12, 5 / 12], [8 / 12, 7 / 12], 2, 24)}
    for design, (surprises, free, agents, missions) in expected.items():
        row = rows[("grid", design)]
        assert (int(row["agents"]), int(row["missions"])) == (agents, missions), design
        mean, low, high = _t(surprises)
        assert float(row["surprises_per_mission"]) == pytest.approx(mean, rel=1e-5)
        assert float(row["surprises_per_mission_ci_low"]) == pytest.approx(low, rel=1e-5, abs=1e-9)
        assert float(row["surprises_per_mission_ci_high"]) == pytest.approx(high, rel=1e-5)
        mean, low, high = _t(free)
        assert float(row["surprise_free_rate"]) == pytest.approx(mean, rel=1e-5)
        assert float(row["surprise_free_rate_ci_low"]) == pytest.approx(low, rel=1e-5, abs=1e-9)
        assert float(row["surprise_free_rate_ci_high"]) == pytest.approx(high, rel=1e-5)
        assert row["interval"] == "95% percentile bootstrap over 2 worlds"
    assert float(rows[("grid", "antifragile")]["surprises_per_mission"]) == pytest.approx(7 / 12, rel=1e-5)
    assert float(rows[("grid", "fleet-2")]["surprise_free_rate"]) == pytest.approx(0.625, rel=1e-5)
    # a fleet's success rate is per agent-mission too: 11/12 and 11/12 of its worlds
    assert float(rows[("grid", "fleet-2")]["success_rate"]) == pytest.approx(11 / 12, rel=1e-5)
    # hazards (surprises + 1 here) keep their meaning: a plain mean over the missions
    assert float(rows[("grid", "fleet-2")]["hazards_per_mission"]) == pytest.approx(1 + 8 / 24, rel=1e-5)
    assert float(rows[("case-study", "fleet-2")]["surprises_per_mission"]) == pytest.approx(1 / 3, rel=1e-5)
    assert rows[("case-study", "fleet-2")]["interval"] == "95% percentile bootstrap over 3 seeds of one world"


def test_the_table_on_stdout_has_the_surprises(reported):
    _, _, _, done = reported
    blocks = done.stdout.rstrip("\n").split("\n\n")
    assert len(blocks) == 4  # the paired table, then the per-design table
    assert [b.splitlines()[0] for b in blocks[2:]] == [
        f"{f}: per design, means per mission (per agent-mission for a fleet)"
        for f in ("case-study (1 world, 3 seeds)", "grid (2 worlds, 3 seeds)")]
    lines = blocks[3].splitlines()
    [head] = [ln for ln in lines if ln.startswith("design")]
    assert head.split() == ["design", "episodes", "success", "cost", "if", "achieved", "hazards", "surprises",
                            "planning", "s", "support"]  # no optimum recorded: no relative cost
    at = head.index("surprises")
    assert [(ln.split()[0], ln[at:].split()[0]) for ln in lines[lines.index(head) + 1:]] == [
        ("antifragile", "0.58"), ("antifragile-memory", "0.58"), ("fleet-2", "0.33")]


# ---------------------------------------------------------------- the figure's numbers


def test_the_memory_curve_is_over_worlds_by_hand(tmp_path):
    curve, reference = rp.memory_curve(rp.read_results(_write(tmp_path, _records({"grid": GRID,
                                                                                    "case-study": CASE}))))
    grid = curve[curve["family"] == "grid"].set_index("episode")
    assert list(grid.index) == [1, 2, 3]
    # episode 1: surprises per mission 2/2 (world 0) and 3/2 (world 1); success 2/2 and 1/2
    for episode, surprises, success in [(1, [1.0, 1.5], [1.0, 0.5]), (2, [0.5, 0.5], [1.0, 1.0]),
                                        (3, [0.0, 0.0], [1.0, 1.0])]:
        row = grid.loc[episode]
        assert (row["surprises"], row["surprises_low"], row["surprises_high"]) == pytest.approx(_t(surprises))
        if success == [1.0, 1.0]:  # 100%: the exact interval over 2 worlds x 2 missions
            assert (row["success_low"], row["success_high"]) == pytest.approx(clopper_pearson(4, 4))
            assert row["success_interval"] == "95% exact binomial over 4 missions"
        else:
            assert (row["success"], row["success_low"], row["success_high"]) == pytest.approx(_t(success))
        assert row["surprises_n"] == 2 and row["surprises_interval"] == "95% percentile bootstrap over 2 worlds"
    # no memory: a world's value is the mean of its seeds' (1/2, 1/2, 0 and 1, 1, 1/2)
    [ref] = reference[reference["family"] == "grid"].to_dict("records")
    assert (ref["surprises"], ref["surprises_low"], ref["surprises_high"]) == pytest.approx(_t([1 / 3, 5 / 6]))
    assert ref["success"] == pytest.approx(5 / 6) and ref["success_low"] == pytest.approx(5 / 6)
    one = curve[curve["family"] == "case-study"].set_index("episode")  # one world: no band
    assert list(one["surprises"]) == [1.0, 0.0, 0.0] and one["surprises_low"].isna().all()
    assert set(one["surprises_n"]) == {1}


def test_a_memory_record_without_its_episode_is_placed_by_its_seed(tmp_path):
    records = _records({"case-study": {(0, "antifragile-memory"): {9: "T0", 5: "T2", 7: "T1"}}})
    for r in records:
        for m in r["missions"]:
            del m["episode"]
    curve, reference = rp.memory_curve(rp.read_results(_write(tmp_path, records)))
    assert list(zip(curve["episode"], curve["surprises"])) == [(1, 2.0), (2, 1.0), (3, 0.0)]
    assert reference.empty  # no antifragile design: no reference line


def test_the_fleet_curve_is_the_tables_numbers_against_agents(reported):
    d, _, rows, _ = reported
    curve = rp.fleet_curve(rp.read_results(d))
    grid = curve[curve["family"] == "grid"]
    assert list(zip(grid["design"], grid["agents"])) == [("antifragile", 1), ("fleet-2", 2)]
    for r in grid.to_dict("records"):
        row = rows[("grid", r["design"])]
        for mine, theirs in [("surprises", "surprises_per_mission"), ("surprises_low", "surprises_per_mission_ci_low"),
                             ("surprises_high", "surprises_per_mission_ci_high"),
                             ("surprise_free", "surprise_free_rate"), ("surprise_free_low", "surprise_free_rate_ci_low"),
                             ("surprise_free_high", "surprise_free_rate_ci_high")]:
            assert r[mine] == pytest.approx(float(row[theirs]), rel=1e-5, abs=1e-9), (r["design"], mine)


# ---------------------------------------------------------------- the figure


def test_the_figure_is_written_with_those_designs(reported):
    _, out, _, done = reported
    assert sorted(p.name for p in out.iterdir()) == sorted([*FILES, FIGURE])
    assert f"wrote {out / FIGURE}" in done.stderr
    width, height = _assert_png(out / FIGURE)
    assert width > height * 0.6  # two families: two columns of panels


@pytest.mark.parametrize("designs, rows", [(["antifragile", "antifragile-memory"], 2),
                                           (["antifragile-memory", "fleet-2"], 4),
                                           (["fleet-2"], 2),
                                           (["antifragile"], 0)])
def test_the_figure_has_the_rows_of_the_designs_present(tmp_path, designs, rows):
    table = {k: v for k, v in GRID.items() if k[1] in designs}
    results = rp.read_results(_write(tmp_path, _records({"grid": table})))
    assert rp.has_memory_or_fleet(results) == bool(rows)  # report_files writes the figure, or not
    if rows:
        (tmp_path / FIGURE).write_bytes(rp.memory_and_fleet(results))
        _, height = _assert_png(tmp_path / FIGURE, min_size=(500, 400))
        assert (rows - 0.5) * 290 < height < (rows + 1.5) * 290, height  # about 2.75 in (300 px) a row


# ---------------------------------------------------------------- older results


def _old_mission(family: str, world: int, design: str, seed: int, number: int) -> dict:
    k = world * 7 + seed * 3 + number + (5 if design == "antifragile" else 0) + (2 if family == "grid" else 0)
    return {"number": number, "name": f"mission {number}", "achieved": design == "antifragile" or k % 3 != 0,
            "cost": float(10 + k % 5), "steps": 4 + k % 3, "hazards": k % 2, "replans": (k // 2) % 2,
            "planning_s": 0.001 * (1 + k % 4), "empowering": int(design == "antifragile" and k % 2),
            "unlocked": k % 2 * 2 if design == "antifragile" else 0, "support_cost": (4 + k % 3) * 3, "attempts": 1}


def _old_records() -> list[dict]:
    return [{"id": f"{family}/{world}/{design}/{seed}", "family": family, "world": world, "design": design,
             "scenario": "s.toml", "seed": seed, "status": "ok", "error": None, "elapsed_s": 0.5,
             "missions": [_old_mission(family, world, design, seed, n) for n in (1, 2)]}
            for family, worlds in (("case-study", 1), ("grid", 2)) for world in range(worlds)
            for design in ("visible-only", "antifragile") for seed in (1, 2, 3)]


def test_older_records_report_with_their_unknowns_unknown(tmp_path):
    results = rp.read_results(_write(tmp_path / "old", _old_records(), name="old"))
    table = rp.summary(results)
    text = rp.summary_text(table)
    assert "relative cost" not in text and "surprises" not in text  # no optimum, no surprises recorded
    assert not rp.has_memory_or_fleet(results)  # no memory-and-fleet.png (the next test writes the files)
    rows = {(r["family"], r["design"]): r for r in csv.DictReader(rp.summary_csv(table).splitlines())}
    for r in rows.values():
        assert r["agents"] == "1" and r["relative_cost"] == r["relative_cost_ci_low"] == ""
        assert all(r[c] == "" for c in ("surprises_per_mission", "surprises_per_mission_ci_low",
                                        "surprises_per_mission_ci_high", "surprise_free_rate",
                                        "surprise_free_rate_ci_low", "surprise_free_rate_ci_high"))
    # visible-only on the grid, world by world (k % 3 == 0 fails): world 0 3/6 (mission 1 of each seed), world 1 6/6
    worlds = [statistics.mean(_old_mission("grid", w, "visible-only", s, n)["achieved"] for s in (1, 2, 3)
                              for n in (1, 2)) for w in (0, 1)]
    assert worlds == [0.5, 1.0]
    row = rows[("grid", "visible-only")]
    assert [float(row[c]) for c in ("success_rate", "success_rate_ci_low", "success_rate_ci_high")] == \
        pytest.approx(_t(worlds))
    # antifragile achieves all: the exact interval over 2 worlds x 2 missions
    row = rows[("grid", "antifragile")]
    assert (float(row["success_rate_ci_low"]), float(row["success_rate_ci_high"])) == pytest.approx(
        clopper_pearson(4, 4))
    assert "100% [40%, 100%]" in text and "75% [" in text


def test_older_results_write_no_figure_and_remove_an_earlier_reports(reported, tmp_path):
    from click.testing import CliRunner

    from antifragile_pddl.cli.report import command

    _, earlier, _, _ = reported
    out = tmp_path / "report"
    shutil.copytree(earlier, out)  # a report of results with memory and fleets, the figure in it
    (out / "notes.txt").write_text("mine")
    old = _write(tmp_path / "old", _old_records(), name="old")
    done = CliRunner().invoke(command, [str(old), "-o", str(out)])  # the real command, in this process
    assert done.exit_code == 0, done.output
    assert done.stdout.endswith(rp.summary_text(rp.summary(rp.read_results(old))) + "\n")
    paired = done.stdout.split("\n\n")[0]  # no optimum: better/worse/tied on the success rate
    assert "each design against antifragile" in paired and "relative cost" not in paired
    assert "the design's success is higher/lower/the same" in paired
    assert sorted(p.name for p in out.iterdir()) == sorted(["notes.txt", *FILES])
    assert f"removed {out / FIGURE}: an earlier report's" in done.stderr
    assert f"wrote {out / FIGURE}" not in done.stderr and (out / "notes.txt").read_text() == "mine"
