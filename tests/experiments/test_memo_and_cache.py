"""What a batch process keeps between episodes: scenarios read once while their files are
unchanged, and the game memos bounded."""

from __future__ import annotations

import shutil
from pathlib import Path

from antifragile_pddl.agent.planner import GAMES_KEPT, GameMemo, game_memo
from antifragile_pddl.experiments.episode import _scenario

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
    first = _scenario(str(domain), str(scenario))
    assert _scenario(str(domain), str(scenario)) is first  # unchanged: the same object
    scenario.write_text(scenario.read_text().replace("seed = 1", "seed = 7"))
    second = _scenario(str(domain), str(scenario))
    assert second is not first and second.seed == 7
    problem = domain.parent / "p01.pddl"
    problem.write_text(problem.read_text() + "\n; touched\n")
    assert _scenario(str(domain), str(scenario)) is not second  # the problem file counts too


def test_memo_tables_and_the_games_kept_are_bounded(tmp_path):
    table: dict = {}
    for i in range(GameMemo.ENTRIES_KEPT + 10):
        GameMemo.keep(table, i, i)
    assert len(table) == GameMemo.ENTRIES_KEPT and 0 not in table and GameMemo.ENTRIES_KEPT + 9 in table
    scenarios = []
    for i in range(GAMES_KEPT + 1):
        domain, scenario = copy_warehouse(tmp_path / f"w{i}")
        scenario.write_text(scenario.read_text().replace("seed = 1", f"seed = {i}"))
        problem = domain.parent / "p01.pddl"
        problem.write_text(problem.read_text().replace("(problem ", f"(problem w{i}-", 1))
        scenarios.append(_scenario(str(domain), str(scenario)))
    first = game_memo(scenarios[0].authored, scenarios[0].problem)
    assert game_memo(scenarios[0].authored, scenarios[0].problem) is first
    for sc in scenarios[1:]:
        game_memo(sc.authored, sc.problem)
    assert game_memo(scenarios[0].authored, scenarios[0].problem) is not first  # the oldest was dropped
