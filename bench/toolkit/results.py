"""A benchmark's results as JSON (bench/results/<name>.json), and their merge into one file.

A benchmark saves as it goes, marked partial, so that a run killed half-way leaves what it
measured; bench/run.py merges every file into bench/results.json, keyed by name, so the
results of benchmarks not run this time stay as their last run left them.
"""

from __future__ import annotations

import json
from pathlib import Path


def write(path: Path, value: dict) -> None:
    """Whole or not at all: a temporary file beside ``path``, renamed over it."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(json.dumps(value, indent=1, default=str) + "\n")
    tmp.replace(path)


def save(result: dict, path: Path, partial: bool) -> None:
    result["partial"] = partial
    write(path, result)


def earlier(path: Path) -> dict:
    """What the last run left in ``path`` ({} if nothing readable): for a run of some of a
    benchmark's parts (``--only``) to keep the others."""
    try:
        value = json.loads(path.read_text())
    except (OSError, ValueError):
        return {}
    return value if isinstance(value, dict) else {}


def merge(directory: Path, into: Path) -> list[str]:
    """``directory/<name>.json`` -> ``into`` {"<name>": ...}; an unreadable file is recorded as
    such rather than stopping the merge.  The names merged."""
    merged: dict = {}
    for path in sorted(directory.glob("*.json")):
        if path.resolve() == into.resolve():
            continue
        try:
            merged[path.stem] = json.loads(path.read_text())
        except (OSError, ValueError) as e:
            merged[path.stem] = {"error": f"cannot read {path.name}: {e}"}
    write(into, merged)
    return sorted(merged)
