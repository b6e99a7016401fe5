"""Where things are: the repository, the results, the robot domain, the shared benchmarks."""

from __future__ import annotations

import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
BENCH = ROOT / "bench"
RESULTS = BENCH / "results"  # one <name>.json per benchmark
MERGED = BENCH / "results.json"  # every benchmark's, keyed by name
ROBOT_DOMAIN = ROOT / "domains" / "robot" / "domain.pddl"
SHARED = Path(os.environ.get("AFPLAN_SHARED", ROOT.parent / "shared"))


def shown(path: Path) -> str:
    """``path`` relative to the repository when it is inside it."""
    path = Path(path).resolve()
    return str(path.relative_to(ROOT)) if path.is_relative_to(ROOT) else str(path)


def afplan_command() -> list[str]:
    """afplan as a user runs it: the console script beside this Python, else the module."""
    script = Path(sys.executable).parent / "afplan"
    return [str(script)] if script.exists() else [sys.executable, "-m", "antifragile_pddl.cli.main"]
