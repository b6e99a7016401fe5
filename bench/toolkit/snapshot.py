"""A benchmark as it is now, on a copy of git HEAD's product (``--snapshot``).

Several people edit the working tree at once; a measurement that takes half an hour
should measure one commit.  The copy holds HEAD's antifragile_pddl, domains and problems
and the working tree's bench/ (the benchmark being run); PYTHONPATH puts the copy's
product before the editable install.
"""

from __future__ import annotations

import io
import os
import shutil
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

from .machine import SNAPSHOT_ENV
from .paths import BENCH, ROOT, SHARED


def without_out(argv: list[str]) -> list[str]:
    """``argv`` less its ``--out PATH`` / ``--out=PATH`` (the snapshot is given the resolved path)."""
    kept, skip = [], False
    for a in argv:
        if skip:
            skip = False
        elif a == "--out":
            skip = True
        elif not a.startswith("--out="):
            kept.append(a)
    return kept


def on_snapshot(script: Path, argv: list[str], out: Path) -> int:
    """``script`` with ``argv`` on a copy of HEAD's product; its exit code."""
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True,
                            check=True).stdout.strip()
    tar = subprocess.run(["git", "archive", "--format=tar", commit, "--", "antifragile_pddl", "domains",
                          "problems"], cwd=ROOT, capture_output=True, check=True).stdout
    snap = Path(tempfile.mkdtemp(prefix=f"afplan-bench-snapshot-{commit}-"))
    try:
        with tarfile.open(fileobj=io.BytesIO(tar)) as t:
            t.extractall(snap, filter="data")
        shutil.copytree(BENCH, snap / "bench", ignore=shutil.ignore_patterns("results", "results.json", ".venv*",
                                                                               "__pycache__"))
        env = {**os.environ, SNAPSHOT_ENV: commit, "AFPLAN_SHARED": str(SHARED),  # beside the tree, not the copy
               "PYTHONPATH": os.pathsep.join(x for x in (str(snap), os.environ.get("PYTHONPATH")) if x)}
        print(f"measuring commit {commit}, copied to {snap}", flush=True)
        cmd = [sys.executable, str(snap / "bench" / Path(script).name), *without_out(argv), "--out", str(out)]
        return subprocess.call(cmd, cwd=snap, env=env)
    finally:
        shutil.rmtree(snap, ignore_errors=True)
