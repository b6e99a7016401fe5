"""The batch designs that remember: ``antifragile-memory`` (knowledge carried from seed to
seed) and ``fleet-2`` (two agent processes sharing a store), on real worker processes and
real SQLite files; and an experiment's own knowledge store."""

from __future__ import annotations

from pathlib import Path

from batch_support import env  # noqa: F401  (fixture)
from batch_support import batch, by_id, comparable, records, write_experiment

from antifragile_pddl.store import open_store

DESIGNS = ("antifragile", "antifragile-memory", "fleet-2")
SEEDS = (1, 2)


def _surprises(record: dict) -> int:
    return sum(m["surprises"] for m in record["missions"])


def _with_store(path: Path, store: Path, designs=DESIGNS, seeds=SEEDS) -> Path:
    write_experiment(path, seeds, designs)
    path.write_text(f'knowledge = "{store}"\n' + path.read_text())
    return path


def test_memory_and_fleet_episodes(tmp_path, env):
    store = tmp_path / "experiment.sqlite"  # new: the episodes start from nothing and add to it
    one = batch(env, _with_store(tmp_path / "a.toml", store), "-o", tmp_path / "a", "--workers", "1", timeout=300)
    assert one.returncode == 0, one.stderr
    got = by_id(records(tmp_path / "a"))
    plain, first, second = (got[f"case-study/0/{d}/{s}"] for d, s in
                            (("antifragile", 2), ("antifragile-memory", 1), ("antifragile-memory", 2)))
    assert [m["episode"] for m in second["missions"]] == [2, 2, 2, 2]
    assert _surprises(first) == _surprises(plain) == 3  # nothing to remember yet
    assert _surprises(second) == 0 < _surprises(plain)  # the second episode knows the first one's hazards
    fleet = got["case-study/0/fleet-2/1"]
    assert sorted({m["agent"] for m in fleet["missions"]}) == ["agent-1", "agent-2"]
    assert len(fleet["missions"]) == 8 and all(m["achieved"] for m in fleet["missions"])
    assert sum(m["recalled_from_others"] for m in fleet["missions"]) > 0
    with open_store(str(store)) as s:
        kinds = {c.kind for c in s.summary().counts}
    assert {"source", "hazard", "class"} <= kinds  # what the episodes learned, added to the experiment's store

    # the same records on two workers and without the experiment's store (it started empty)
    write_experiment(tmp_path / "b.toml", SEEDS, DESIGNS)
    two = batch(env, tmp_path / "b.toml", "-o", tmp_path / "b", "--workers", "2", timeout=300)
    assert two.returncode == 0, two.stderr
    other = by_id(records(tmp_path / "b"))
    assert {k: comparable(v) for k, v in other.items()} == {k: comparable(v) for k, v in got.items()}

    # an experiment whose store already knows the case study: its first episode is spared
    known = batch(env, _with_store(tmp_path / "c.toml", store, ("antifragile-memory",), (1,)), "-o", tmp_path / "c",
                  timeout=300)
    assert known.returncode == 0, known.stderr
    assert _surprises(records(tmp_path / "c")[0]) == 0
    assert (tmp_path / "c" / "knowledge-start.json").is_file()
