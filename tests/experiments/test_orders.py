"""Mission orders: permutations, the same in every process for a seed; the Latin square
balanced; an experiment's order axis crossed with designs and seeds; a reordered episode
is the game its replay plays, from the variant scenario the batch wrote."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections import Counter
from pathlib import Path

import pytest
from batch_support import env  # noqa: F401  (a fixture)
from batch_support import DOMAIN, batch
from test_batch_replay import assert_replays

from antifragile_pddl.experiments.experiment_file import read_experiment
from antifragile_pddl.experiments.orders import latin_row, mission_order
from antifragile_pddl.experiments.spec import jobs

ROOT = Path(__file__).resolve().parents[2]


def test_each_order_is_a_permutation_and_shuffled_changes_with_the_seed():
    for order in ("as-written", "reversed", "shuffled", "latin"):
        for n in (1, 2, 5):
            assert sorted(mission_order(order, n, 3, 1, 4, 2)) == list(range(n))
    assert mission_order("reversed", 4, 1, 0, 1, 0) == (3, 2, 1, 0)
    shuffles = {mission_order("shuffled", 6, seed, 0, 1, 0) for seed in range(12)}
    assert len(shuffles) > 6  # not one order in disguise
    assert mission_order("shuffled", 6, 5, 0, 1, 0) != mission_order("shuffled", 6, 5, 0, 1, 1)  # the world counts


def test_the_same_seed_gives_the_same_order_in_every_process():
    """Under other hash seeds, in fresh interpreters: the order is drawn from the seed alone."""
    here = [mission_order("shuffled", 7, s, 0, 1, w) for s in range(6) for w in range(2)]
    code = ("import json; from antifragile_pddl.experiments.orders import mission_order; "
            "print(json.dumps([mission_order('shuffled', 7, s, 0, 1, w) for s in range(6) for w in range(2)]))")
    for hash_seed in ("0", "12345"):
        out = subprocess.run([sys.executable, "-c", code], env={**os.environ, "PYTHONHASHSEED": hash_seed},
                             capture_output=True, text=True, check=True, timeout=60)
        assert [tuple(o) for o in json.loads(out.stdout)] == here


@pytest.mark.parametrize("n", [2, 3, 4, 5, 6])
def test_latin_orders_put_each_mission_at_each_position_equally_often(n):
    rows = [mission_order("latin", n, 100 + i, i, n, 0) for i in range(n)]  # n seeds on one world
    for p in range(n):
        assert sorted(r[p] for r in rows) == list(range(n)), (n, p)
    if n % 2 == 0:  # Williams: each mission follows each other one exactly once
        follows = Counter((r[p], r[p + 1]) for r in rows for p in range(n - 1))
        assert len(follows) == n * (n - 1) and set(follows.values()) == {1}
    # fewer seeds than missions: the rows go on from world to world
    seeds, worlds = 2, n  # worlds x seeds a multiple of n
    spread = [mission_order("latin", n, s, i, seeds, w) for w in range(worlds) for i, s in enumerate((7, 9))]
    for p in range(n):
        counts = Counter(r[p] for r in spread)
        assert set(counts.values()) == {seeds * worlds // n}, (n, p, counts)
    assert latin_row(n, 0)[:2] == ((0, 1) if n > 1 else (0,))


def test_an_order_axis_is_crossed_with_designs_and_seeds_and_a_family_may_name_its_own(tmp_path):
    path = tmp_path / "orders.toml"
    path.write_text(f"""
seeds = [1, 2]
designs = ["plan-once", "antifragile"]
order = ["as-written", "latin"]
[[scenario]]
name = "grid"
domain = "{DOMAIN}"
world = {{ width = 4, height = 4, missions = 3 }}
[[scenario]]
name = "reversed-grid"
domain = "{DOMAIN}"
order = "reversed"
world = {{ width = 4, height = 4, missions = 3 }}
""")
    e = read_experiment(path)
    assert [s.orders for s in e.scenarios] == [("as-written", "latin"), ("reversed",)]
    js = jobs(e)
    assert len(js) == 2 * 2 * 2 + 2 * 2
    ids = [j.id for j in js]
    assert ids[:4] == ["grid/0/plan-once/1", "grid/0/plan-once/2", "grid/0/antifragile/1", "grid/0/antifragile/2"]
    assert ids[4] == "grid/0/plan-once/1/order=latin" and ids[-1] == "reversed-grid/0/antifragile/2/order=reversed"
    latin = {j.seed: j.mission_order for j in js if j.order == "latin" and j.design.name == "antifragile"}
    assert latin == {1: latin_row(3, 0), 2: latin_row(3, 1)}
    assert all(j.mission_order == (2, 1, 0) for j in js if j.family == "reversed-grid")


def test_a_reordered_episode_replays_as_its_afplan_run(tmp_path, env, isolated):
    """Missions played reversed and shuffled on a generated world: the records say in which
    order, each mission's index as written, and the replay plays the variant the batch wrote."""
    exp = tmp_path / "reordered.toml"
    exp.write_text(f"""
seeds = [1, 2]
designs = ["antifragile"]
order = ["reversed", "shuffled"]
[[scenario]]
name = "grid-5x5"
domain = "{DOMAIN}"
world_seed = 7
world = {{ width = 5, height = 5, missions = 3 }}
""")
    out = tmp_path / "out"
    run = batch(env, exp, "-o", out, "--traces", "--workers", 2, timeout=300)
    assert run.returncode == 0, run.stderr
    rs = assert_replays(out, tmp_path, env)
    assert sorted(r["id"] for r in rs) == sorted(f"grid-5x5/0/antifragile/{s}/order={o}" for s in (1, 2)
                                                 for o in ("reversed", "shuffled"))
    written = (out / "worlds/grid-5x5/world-7.toml").read_text()
    names = [line.split('"')[1] for line in written.splitlines() if line.startswith("name = \"mission")]
    for r in rs:
        order = [i + 1 for i in mission_order(r["order"], 3, r["seed"], 0, 1, 0)]
        assert r["mission_order"] == order and r["sweep"] == {}
        assert [m["mission_index"] for m in r["missions"]] == order
        assert [m["number"] for m in r["missions"]] == [1, 2, 3]
        assert [m["name"] for m in r["missions"]] == [names[i - 1] for i in order]
        assert f" --scenario {out / r['scenario']} " in r["replay"]
    assert {r["scenario"] for r in rs if r["order"] == "reversed"} == {"worlds/grid-5x5/world-7.reversed.toml"}
