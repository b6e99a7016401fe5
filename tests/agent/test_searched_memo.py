"""The game memo keeps the answers of the search on its translation that nothing but the query
decides (``GameMemo.searched``): a later game on the same memos asks no search again for the
same queries and plays the same game; with a timeout, nothing is kept."""

from __future__ import annotations

from antifragile_pddl.agent import designs
from antifragile_pddl.agent.game import load, options_for, run_game
from antifragile_pddl.agent.planner import GameMemos
from antifragile_pddl.planning.grounded import GroundedTask
from antifragile_pddl.planning.results import PlanStatus
from antifragile_pddl.planning.solve import PlanRequest

from conftest import ROOT, without_timings

ZOO = ROOT / "tests" / "domains" / "zoo" / "greasy_kitchen"


def play(memos: GameMemos, request: PlanRequest, seed: int = 1):
    sc = load(str(ZOO / "domain.pddl"), str(ZOO / "scenario.toml"))
    return run_game(sc, options_for(sc, designs.ANTIFRAGILE), request, seed=seed, memos=memos)


def searches(monkeypatch) -> list:
    asked = []
    solve = GroundedTask.solve

    def counted(self, q, *args, **kw):
        asked.append(q)
        return solve(self, q, *args, **kw)

    monkeypatch.setattr(GroundedTask, "solve", counted)
    return asked


def test_a_later_game_reads_the_searches_answers_and_plays_the_same(monkeypatch):
    memos, request = GameMemos(), PlanRequest(config="optimal")
    asked = searches(monkeypatch)
    first = play(memos, request)
    assert asked, "the game searched its translation"
    (memo,) = memos._memos.values()
    assert memo.searched and all(r.status in (PlanStatus.SOLVED, PlanStatus.UNSOLVABLE)
                                 for r in memo.searched.values())
    asked.clear()
    again = play(memos, request)
    assert asked == []  # every query answered before
    assert [without_timings(e) for e in again.trace.events] == [without_timings(e) for e in first.trace.events]
    alone = play(GameMemos(), request, seed=2)
    after = play(memos, request, seed=2)  # another seed after the first: the same game as alone
    assert [without_timings(e) for e in after.trace.events] == [without_timings(e) for e in alone.trace.events]


def test_with_a_timeout_no_answer_is_kept(monkeypatch):
    memos = GameMemos()
    play(memos, PlanRequest(config="optimal", timeout=120))
    (memo,) = memos._memos.values()
    assert memo.searched == {}
