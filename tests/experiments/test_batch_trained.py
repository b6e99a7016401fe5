"""The ``antifragile-trained`` design: an experiment's ``[training]`` played before the batch
(``afplan train``'s episodes, a control and an injected game each, into one store), then
evaluation episodes on an unseen world that start from the training's snapshot; on real
worker processes, the real planner and real SQLite files."""

from __future__ import annotations

import json
from pathlib import Path

from batch_support import env  # noqa: F401  (fixture)
from batch_support import batch, by_id, comparable, records

from conftest import ROOT

DOMAIN = ROOT / "domains/robot/domain.pddl"
WIDE = {"learned", "class", "avoid"}  # the domain-wide kinds: what carries over to another world


def _experiment(d: Path) -> Path:
    (d / "spills.toml").write_text('[[inject]]\nhazard = "oil-slip"\nprobability = 1.0\nmin_gap = 3\n')
    world = "[scenario.world]\nwidth = 4\nheight = 4\nblocked = 0.1\nmissions = 2\n"
    path = d / "trained.toml"
    path.write_text(
        'seeds = [1]\ndesigns = ["antifragile-learning", "antifragile-trained"]\n\n'
        '[training]\nscenario = "train-on"\nschedule = "spills.toml"\n\n'
        f'[[scenario]]\nname = "train-on"\ndomain = "{DOMAIN}"\nworld_seed = 3\n{world}oil = 0\n\n'
        f'[[scenario]]\nname = "unseen"\ndomain = "{DOMAIN}"\nworld_seed = 11\n{world}oil = 1\n')
    return path


def _facts(out: Path) -> list[dict]:
    data = json.loads((out / "training/knowledge.json").read_text())
    facts = data["facts"] if isinstance(data, dict) else data
    return sorted(({k: v for k, v in f.items() if k not in ("id", "learned_at")} for f in facts),
                  key=lambda f: json.dumps(f, sort_keys=True))


def test_trained_episodes_start_from_what_the_training_taught(tmp_path, env):
    experiment = _experiment(tmp_path)
    one = batch(env, experiment, "-o", tmp_path / "a", "--workers", "1", timeout=240)
    assert one.returncode == 0, one.stderr
    assert "training: world 1/1, episode 1/1" in one.stderr
    journal = [json.loads(x) for x in (tmp_path / "a/training/journal-0.jsonl").read_text().splitlines()]
    assert len(journal) == 1 and journal[0]["status"] == "completed" and journal[0]["injected"] > 0
    facts = _facts(tmp_path / "a")
    wide = [f for f in facts if f["kind"] in WIDE]
    assert any(f["kind"] == "learned" for f in facts), "training learned no hazard schema"
    got = by_id(records(tmp_path / "a"))
    assert set(got) == {"unseen/0/antifragile-learning/1", "unseen/0/antifragile-trained/1"}  # not train-on
    trained, learning = got["unseen/0/antifragile-trained/1"], got["unseen/0/antifragile-learning/1"]
    assert trained["missions"][0]["recalled"] == len(wide) > 0  # the world-specific facts stay behind
    assert learning["missions"][0]["recalled"] == 0

    # A resume plays neither the training nor an episode again.
    snapshot = (tmp_path / "a/training/knowledge.json").read_bytes()
    again = batch(env, experiment, "-o", tmp_path / "a", "--resume", timeout=120)
    assert again.returncode == 0, again.stderr
    assert "training:" not in again.stderr
    assert (tmp_path / "a/training/knowledge.json").read_bytes() == snapshot

    # Same experiment, same training and same records (two workers this time).
    two = batch(env, experiment, "-o", tmp_path / "b", "--workers", "2", timeout=240)
    assert two.returncode == 0, two.stderr
    assert _facts(tmp_path / "b") == facts
    assert {k: comparable(v) for k, v in by_id(records(tmp_path / "b")).items()} == \
        {k: comparable(v) for k, v in got.items()}
