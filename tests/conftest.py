"""Fixtures every test file shares: paths, the shared benchmarks, running the CLI."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SHARED = Path(os.environ.get("AFPLAN_SHARED", ROOT.parent / "shared"))
BENCHMARKS = SHARED / "benchmarks"


def require_benchmarks() -> Path:
    """The shared benchmark folder, or skip the test saying why."""
    if not BENCHMARKS.is_dir():
        pytest.skip(f"shared benchmarks not found at {BENCHMARKS} (set AFPLAN_SHARED to ../shared)")
    return BENCHMARKS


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
