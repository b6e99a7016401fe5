"""What a batch process keeps between episodes (``EpisodeCaches``): scenarios read once while
their files are unchanged, and the game memos bounded."""

from __future__ import annotations

import shutil
from pathlib import Path

from antifragile_pddl.agent.planner import GameMemo, GameMemos
from antifragile_pddl.experiments.scenario_cache import ScenarioCache

ROOT = Path(__file__).resolve().parents[2]


def copy_warehouse(tmp_path: Path) -> tuple[Path, Path]:
    d = tmp_path / "warehouse"
    d.mkdir(parents=True)
    shutil.copy(ROOT / "domains" / "warehouse" / "domain.pddl", d / "domain.pddl")
    shutil.copy(ROOT / "problems" / "warehouse" / "p01.pddl", d / "p01.pddl")
    text = (ROOT / "problems" / "warehouse" / "scenario.toml").read_text()
    (d / "scenario.toml").write_text(text.replace('domain = "../../domains/warehouse/domain.pddl"',
                                                  'domain = "domain.pddl"'))
    return d / "domain.pddl", d / "scenario.toml"


def test_a_scenario_is_read_again_only_when_a_file_it_read_changed(tmp_path):
    domain, scenario = copy_warehouse(tmp_path)
    cache = ScenarioCache()
    first = cache.load(str(domain), str(scenario))
    assert cache.load(str(domain), str(scenario)) is first  # unchanged: the same object
    assert ScenarioCache().load(str(domain), str(scenario)) is not first  # another cache reads its own
    scenario.write_text(scenario.read_text().replace("seed = 1", "seed = 7"))
    second = cache.load(str(domain), str(scenario))
    assert second is not first and second.seed == 7
    problem = domain.parent / "p01.pddl"
    problem.write_text(problem.read_text() + "\n; touched\n")
    assert cache.load(str(domain), str(scenario)) is not second  # the problem file counts too


def test_memo_tables_and_the_games_kept_are_bounded(tmp_path):
    table: dict = {}
    for i in range(GameMemo.ENTRIES_KEPT + 10):
        GameMemo.keep(table, i, i)
    assert len(table) == GameMemo.ENTRIES_KEPT and 0 not in table and GameMemo.ENTRIES_KEPT + 9 in table
    scenarios, cache = [], ScenarioCache()
    for i in range(GameMemos.GAMES_KEPT + 1):
        domain, scenario = copy_warehouse(tmp_path / f"w{i}")
        scenario.write_text(scenario.read_text().replace("seed = 1", f"seed = {i}"))
        problem = domain.parent / "p01.pddl"
        problem.write_text(problem.read_text().replace("(problem ", f"(problem w{i}-", 1))
        scenarios.append(cache.load(str(domain), str(scenario)))
    memos = GameMemos()
    first = memos.of(scenarios[0].authored, scenarios[0].problem)
    assert memos.of(scenarios[0].authored, scenarios[0].problem) is first
    assert GameMemos().of(scenarios[0].authored, scenarios[0].problem) is not first  # a player's own
    for sc in scenarios[1:]:
        memos.of(sc.authored, sc.problem)
    assert memos.of(scenarios[0].authored, scenarios[0].problem) is not first  # the oldest was dropped
