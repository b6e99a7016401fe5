"""What a result was measured on: the machine, the Python, the product's commit."""

from __future__ import annotations

import os
import platform
import subprocess
from pathlib import Path

from .paths import ROOT

SNAPSHOT_ENV = "AFPLAN_BENCH_SNAPSHOT"  # set when a benchmark runs on a snapshot of a commit (--snapshot)


def commit() -> tuple[str | None, bool | None]:
    """git HEAD (short) and whether the product (antifragile_pddl) has uncommitted changes;
    on a snapshot, the snapshot's commit, unchanged."""
    snapshot = os.environ.get(SNAPSHOT_ENV)
    if snapshot:
        return snapshot, False
    try:
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
                              text=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--", "antifragile_pddl"], cwd=ROOT,
                               capture_output=True, text=True).stdout.strip()
    except OSError:
        return None, None
    return head or None, bool(dirty)


def machine() -> dict:
    import antifragile_pddl
    from antifragile_pddl.experiments.results_dir import cpu_model

    head, dirty = commit()
    return {"cpus": os.cpu_count(), "cpus_usable": len(os.sched_getaffinity(0)), "cpu_model": cpu_model(),
            "python": platform.python_version(), "platform": platform.platform(),
            "git_head": head, "product_uncommitted_changes": dirty, "snapshot": bool(os.environ.get(SNAPSHOT_ENV)),
            "product_path": str(Path(antifragile_pddl.__file__).parent),
            "PYTHONDONTWRITEBYTECODE": os.environ.get("PYTHONDONTWRITEBYTECODE")}


def described(m: dict) -> str:
    """One line for a report's head."""
    where = (f"commit {m['git_head']} (a snapshot of it)" if m.get("snapshot") else
             f"git {m['git_head']}{' + uncommitted product changes' if m.get('product_uncommitted_changes') else ''}")
    return (f"{m['cpus']} cores ({m['cpus_usable']} usable), {m['cpu_model']}, Python {m['python']}, "
            f"{m['platform']}; {where}")
