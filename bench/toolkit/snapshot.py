"""A benchmark as it is now, on a copy of a commit's product (``--snapshot [COMMIT]``).

Several people edit the working tree at once; a measurement that takes half an hour
should measure one commit.  The copy holds the commit's antifragile_pddl, domains, problems and
tests/domains (the zoo) and the working tree's bench/ (the benchmark being run); PYTHONPATH puts the copy's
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


def without(argv: list[str], option: str, value: str | None = None) -> list[str]:
    """``argv`` less ``option``: ``option=X``, or ``option`` and the argument after it (only
    if that is ``value``, when ``value`` is given: an option whose value may be left out)."""
    out, i = [], 0
    while i < len(argv):
        a = argv[i]
        if a == option:
            i += 2 if i + 1 < len(argv) and (value is None or argv[i + 1] == value) else 1
            continue
        if not a.startswith(option + "="):
            out.append(a)
        i += 1
    return out


def on_snapshot(script: Path, commit: str, argv: list[str], out: Path) -> int:
    """``script`` with ``argv`` on a copy of ``commit``'s product; its exit code."""
    commit = subprocess.run(["git", "rev-parse", "--short", commit], cwd=ROOT, capture_output=True, text=True,
                            check=True).stdout.strip()
    tar = subprocess.run(["git", "archive", "--format=tar", commit, "--", "antifragile_pddl", "domains",
                          "problems", "tests/domains"], cwd=ROOT, capture_output=True, check=True).stdout
    snap = Path(tempfile.mkdtemp(prefix=f"afplan-bench-snapshot-{commit}-"))
    try:
        with tarfile.open(fileobj=io.BytesIO(tar)) as t:
            t.extractall(snap, filter="data")
        shutil.copytree(BENCH, snap / "bench", ignore=shutil.ignore_patterns("results", "results.json", ".venv*",
                                                                               "__pycache__"))
        env = {**os.environ, SNAPSHOT_ENV: commit, "AFPLAN_SHARED": str(SHARED),  # beside the tree, not the copy
               "PYTHONPATH": os.pathsep.join(x for x in (str(snap), os.environ.get("PYTHONPATH")) if x)}
        print(f"measuring commit {commit}, copied to {snap}", flush=True)
        argv = without(without(argv, "--out"), "--results-dir")  # the copy is told the resolved path
        cmd = [sys.executable, str(snap / "bench" / Path(script).name), *argv, "--out", str(out)]
        return subprocess.call(cmd, cwd=snap, env=env)
    finally:
        shutil.rmtree(snap, ignore_errors=True)
