"""``afplan train``: a short real run (exit codes, journal, --resume), and every bad schedule
refused with exit 2, its location and nothing written."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from click.testing import CliRunner

from antifragile_pddl.cli.main import main
from conftest import ROOT, afplan

BAD = sorted((ROOT / "tests/authoring/bad_schedules").glob("*.toml"))
DOMAIN = "domains/robot/domain.pddl"
AISLE = ["--scenario", "tests/experiments/training/aisle.toml",
         "--schedule", "tests/experiments/training/aisle-spills.toml", "--hazards", "declared"]


@pytest.mark.parametrize("fixture", BAD, ids=lambda p: p.stem)
def test_every_bad_schedule_exits_2_with_its_location_and_writes_nothing(fixture, tmp_path, monkeypatch):
    monkeypatch.chdir(ROOT)
    expect = re.match(r"# expect: (\d+:\d+): (.*)", fixture.read_text().splitlines()[0])
    journal = tmp_path / "out" / "journal.jsonl"
    result = CliRunner().invoke(main, ["train", DOMAIN, "--schedule", str(fixture), "--journal", str(journal)])
    assert result.exit_code == 2, result.output
    assert f"{fixture}:{expect[1]}: {expect[2]}" in result.stderr
    assert "Traceback" not in result.output
    assert list(tmp_path.iterdir()) == []


def test_a_short_training_run_its_journal_and_resume(tmp_path):
    journal = tmp_path / "train" / "journal.jsonl"
    run = afplan("train", DOMAIN, *AISLE, "--episodes", "1", "--journal", str(journal), "--json")
    assert run.returncode == 1, run.stderr  # the planted oil costs more than the tolerance allows
    out = json.loads(run.stdout)
    assert out["exit"] == 1 and out["episodes"] == 1 and out["deviated"] == 1 and out["held"] == 0
    assert "afplan: episode 1/1 (seed 0): before 1/1 cost 8" in run.stderr and "deviated" in run.stderr
    (line,) = journal.read_text().splitlines()
    record = json.loads(line)
    assert {"experiment", "episode", "seed", "status", "steady_states", "deviated", "injected", "hazards",
            "elapsed_s"} <= set(record)
    again = afplan("train", DOMAIN, *AISLE, "--episodes", "1", "--journal", str(journal))
    assert again.returncode == 2 and "pass --resume" in again.stderr
    resumed = afplan("train", DOMAIN, *AISLE, "--episodes", "1", "--journal", str(journal), "--resume")
    assert resumed.returncode == 1 and "afplan: episode" not in resumed.stderr  # nothing left to play
    assert "steady state held in 0 of 1 episodes" in resumed.stdout
    assert journal.read_text().splitlines() == [line]
    other = afplan("train", DOMAIN, *AISLE, "--seed", "4", "--journal", str(journal), "--resume")
    assert other.returncode == 2 and f"{journal}:1:1: the journal belongs to another training" in other.stderr


def test_help_has_an_example():
    result = CliRunner().invoke(main, ["train", "--help"])
    assert result.exit_code == 0 and "afplan train domains/robot/domain.pddl" in result.output
