"""The readers table (many bits read: numpy) gives the bits the loop over every bit gives."""

from __future__ import annotations

import random

from test_deep import fond_system
from antifragile_pddl.analysis.relevance import Relevance


def test_the_readers_table_agrees_with_the_loop(benchmarks):
    system = fond_system(benchmarks, "triangle-tireworld", "p08.pddl")  # 300-odd spares: the table
    task, ms = system.ground, system.missions[0]
    rel = Relevance(task, system.visible_only().actions, ms.hazards, task.condition(ms.goal))
    table, rng = rel._wide, random.Random(7)
    assert table is not None
    lives = [rng.getrandbits(rel._all_steps.bit_length()) & rel._all_steps for _ in range(200)]
    lives += [0, rel._all_steps]
    fast = [rel._reads_of(live) for live in lives]
    rel._wide = None
    assert fast == [rel._reads_of(live) for live in lives]
    assert len(set(fast)) > 100  # the sets differ: the test compares something
