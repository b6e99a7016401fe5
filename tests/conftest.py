"""Fixtures every test file shares: paths, the shared benchmarks, running the CLI."""

from __future__ import annotations

import atexit
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

from leftovers import isolated  # noqa: F401  (a fixture: a marker and temporary root for planner processes)

ROOT = Path(__file__).resolve().parent.parent

# Fast Downward's translations are not cached on disk in the suite (every test translates
# afresh, as before the cache: a warm cache would spare the translators some tests stop and
# kill), and never in the user's ~/.cache: the tests of the cache give it a folder of their
# own (tests/planning/test_translation_cache.py).  Set here, at import, so that every afplan
# process a test starts inherits it.
os.environ["AFPLAN_NO_CACHE"] = "1"
os.environ["AFPLAN_CACHE"] = str(Path(tempfile.gettempdir()) / f"af-test-cache-{os.getpid()}")
atexit.register(shutil.rmtree, os.environ["AFPLAN_CACHE"], ignore_errors=True)
SHARED = Path(os.environ.get("AFPLAN_SHARED", ROOT.parent / "shared"))
BENCHMARKS = SHARED / "benchmarks"


def require_benchmarks() -> Path:
    """The shared benchmark folder; without it the test is skipped, saying why (and fails in CI,
    which always has it, so that a missing folder is never mistaken for a pass)."""
    if not BENCHMARKS.is_dir():
        why = f"shared benchmarks not found at {BENCHMARKS} (set AFPLAN_SHARED to ../shared)"
        if os.environ.get("CI"):
            pytest.fail(why)
        pytest.skip(why)
    return BENCHMARKS


def pytest_report_header(config) -> str:
    found = "found" if BENCHMARKS.is_dir() else "MISSING: the benchmark tests will be skipped"
    return f"afplan: shared benchmarks at {BENCHMARKS}: {found}"


@pytest.fixture
def benchmarks() -> Path:
    return require_benchmarks()


def afplan(*args: str, cwd: Path = ROOT, timeout: float = 600) -> subprocess.CompletedProcess:
    """Run the real ``afplan`` command; returns the finished process (text output)."""
    return subprocess.run([sys.executable, "-m", "antifragile_pddl.cli.main", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=timeout)


@pytest.fixture
def run_afplan():
    return afplan


def read_trace(path: str | Path) -> list[dict]:
    """The events of a trace file (``afplan run --trace``), one JSON object a line."""
    return [json.loads(line) for line in Path(path).read_text().splitlines() if line.strip()]


def without_timings(event):
    """The event with every ``*_s`` key dropped (recursively): what two runs with the same
    seed must agree on."""
    if isinstance(event, dict):
        return {k: without_timings(v) for k, v in event.items() if not k.endswith("_s")}
    if isinstance(event, list):
        return [without_timings(v) for v in event]
    return event
