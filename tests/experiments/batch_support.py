"""What the batch tests share: a tiny experiment on the case study, running ``afplan batch``
in a process group of its own, reading a results directory, the reference records.

Not a conftest.py: a second module named ``conftest`` would take the place of
tests/conftest.py for every later ``from conftest import ...`` of the suite.  The test
files import the fixtures from here (``env``, ``reference``)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

SUPPORT = Path(__file__).resolve().parent / "support"
sys.path.insert(0, str(SUPPORT))
import afplan_test_hooks  # noqa: E402  (its FAULTS; the hooks themselves act in the processes tests start)

ROOT = Path(__file__).resolve().parents[2]
CASE_STUDY = ROOT / "problems" / "robot" / "scenario.toml"
DOMAIN = ROOT / "domains" / "robot" / "domain.pddl"
DESIGNS = ("antifragile", "plan-once")
FAULTS = afplan_test_hooks.FAULTS


def experiment_text(seeds, designs=DESIGNS, families=(("case-study", CASE_STUDY),), name="tiny") -> str:
    """An experiment file: ``families`` (name, scenario file) x ``designs`` x ``seeds``."""
    lines = [f'name = "{name}"', f"seeds = {list(seeds)}", f"designs = {json.dumps(list(designs))}", ""]
    for family, file in families:
        lines += ["[[scenario]]", f'name = "{family}"', f'domain = "{DOMAIN}"', f'file = "{file}"', ""]
    return "\n".join(lines)


def write_experiment(path: Path, *args, **kw) -> Path:
    path.write_text(experiment_text(*args, **kw))
    return path


def job_ids(seeds, designs=DESIGNS, family="case-study") -> list[str]:
    return [f"{family}/0/{d}/{s}" for d in designs for s in seeds]


@pytest.fixture
def env(isolated) -> dict[str, str]:
    """The environment of the processes a test starts: its marker, its temporary root, the hooks."""
    mark, root = isolated
    path = os.pathsep.join(p for p in (str(SUPPORT), os.environ.get("PYTHONPATH")) if p)
    return {**os.environ, "TMPDIR": str(root), "PYTHONPATH": path}


def batch_command(*args: str) -> list[str]:
    return [sys.executable, "-m", "antifragile_pddl.cli.main", "batch", *map(str, args)]


def batch(env, *args, timeout: float = 120) -> subprocess.CompletedProcess:
    """``afplan batch ARGS`` to its end, in a process group of its own."""
    return subprocess.run(batch_command(*args), cwd=ROOT, env=env, capture_output=True, text=True,
                          timeout=timeout, start_new_session=True)


def start_batch(env, *args) -> subprocess.Popen:
    return subprocess.Popen(batch_command(*args), cwd=ROOT, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)


def records(out: Path) -> list[dict]:
    """The records of ``out``; each line must be a whole record."""
    lines = (out / "episodes.jsonl").read_text().splitlines(keepends=True)
    assert all(line.endswith("\n") for line in lines), "a torn line"
    return [json.loads(line) for line in lines]


# The replay command and note name files of the results directory by its absolute path (a
# generated world's scenario, a knowledge snapshot): records of two directories differ
# there.  test_batch_replay checks them.
IN_DIR = ("replay", "replay_note")


def comparable(record: dict) -> dict:
    """A record without what may differ between runs: times (keys ending in _s), the worker,
    and what names the results directory (``IN_DIR``)."""
    def strip(value):
        if isinstance(value, dict):
            return {k: strip(v) for k, v in value.items() if not k.endswith("_s") and k not in ("worker", *IN_DIR)}
        if isinstance(value, list):
            return [strip(v) for v in value]
        return value

    return strip(record)


def by_id(rs: list[dict]) -> dict[str, dict]:
    ids = [r["id"] for r in rs]
    assert len(ids) == len(set(ids)), "an episode recorded twice"
    return {r["id"]: comparable(r) for r in rs}


def wait_for(predicate, timeout: float, what: str, every: float = 0.01):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        value = predicate()
        if value:
            return value
        time.sleep(every)
    raise AssertionError(f"timed out waiting for {what}")


def snapshot(d: Path) -> dict[str, bytes]:
    return {str(p.relative_to(d)): p.read_bytes() for p in sorted(d.rglob("*")) if p.is_file()}


_REFERENCE: dict[str, dict] = {}


@pytest.fixture(scope="session")
def reference(tmp_path_factory) -> dict[str, dict]:
    """Every case-study episode the tests run (designs x seeds 1..8), played in this process
    one after the other through ``run_episode``: what any batch must record (once a session,
    however many test files import the fixture)."""
    from antifragile_pddl.experiments.experiment_file import read_experiment
    from antifragile_pddl.experiments.episode import run_episode
    from antifragile_pddl.experiments.spec import jobs

    if not _REFERENCE:
        d = tmp_path_factory.mktemp("reference")
        exp = read_experiment(write_experiment(d / "experiment.toml", range(1, 9)))
        _REFERENCE.update({j.id: comparable(run_episode(j, str(d / "out"))) for j in jobs(exp)})
    return _REFERENCE
