#!/usr/bin/env python3
"""``make bench``: every benchmark script in bench/, one after another, each in its own process.

    .venv/bin/python bench/run.py                 # all of them
    .venv/bin/python bench/run.py foundation      # only bench/foundation.py

Each script prints its own table and writes its results under bench/results/; this one
says which ran and how each ended, then merges every bench/results/*.json into one
bench/results.json, keyed by script name (the file's stem), so results of scripts not run
this time stay as their last run left them.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results"
MERGED = HERE / "results.json"


def merge() -> Path:
    """bench/results/<name>.json -> bench/results.json {"<name>": ...}; an unreadable file is
    recorded as such rather than stopping the merge."""
    merged: dict = {}
    for path in sorted(RESULTS.glob("*.json")):
        try:
            merged[path.stem] = json.loads(path.read_text())
        except (OSError, ValueError) as e:
            merged[path.stem] = {"error": f"cannot read {path.name}: {e}"}
    MERGED.write_text(json.dumps(merged, indent=1) + "\n")
    return MERGED


def main(names: list[str]) -> int:
    scripts = sorted(p for p in HERE.glob("*.py") if p.name != Path(__file__).name)
    if names:
        unknown = set(names) - {p.stem for p in scripts}
        if unknown:
            print(f"bench/run.py: no such benchmark: {', '.join(sorted(unknown))} "
                  f"(have: {', '.join(p.stem for p in scripts)})", file=sys.stderr)
            return 2
        scripts = [p for p in scripts if p.stem in names]
    ended = []
    for script in scripts:
        print(f"== bench/{script.name}", flush=True)
        start = time.perf_counter()
        code = subprocess.run([sys.executable, str(script)], cwd=HERE.parent).returncode
        ended.append((script.name, code, time.perf_counter() - start))
        print(flush=True)
    for name, code, seconds in ended:
        print(f"bench/{name}: {'ok' if code == 0 else f'FAILED (exit {code})'} in {seconds:.0f} s")
    merged = merge()
    print(f"merged {', '.join(sorted(json.loads(merged.read_text())))} into {merged.relative_to(HERE.parent)}")
    return 0 if all(code == 0 for _, code, _ in ended) else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
