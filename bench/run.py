#!/usr/bin/env python3
"""``make bench``: every benchmark in bench/, one after another, each in its own process.

    .venv/bin/python bench/run.py                    # all of them
    .venv/bin/python bench/run.py plan startup       # only bench/plan.py and bench/startup.py
    .venv/bin/python bench/run.py --quick            # every one's smoke run, results in the temporary directory

Each benchmark prints its own tables and writes its results as <name>.json in the results
directory (bench/results; with --quick, toolkit.cli.QUICK_DIR; or --results-dir); this
one says which ran and how each ended, then merges every <name>.json there into one
results.json (bench/results.json for bench/results), keyed by name, so that the results of
benchmarks not run this time stay as their last run left them.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from pathlib import Path

from toolkit.cli import QUICK_DIR
from toolkit.paths import BENCH, MERGED, RESULTS, ROOT, shown
from toolkit.results import merge


def benchmarks() -> list[Path]:
    return sorted(p for p in BENCH.glob("*.py") if p.name != Path(__file__).name)


def main(argv: list[str]) -> int:
    have = [p.stem for p in benchmarks()]
    ap = argparse.ArgumentParser(prog="bench/run.py", description=__doc__.split("\n\n")[0])
    ap.add_argument("names", nargs="*", help=f"benchmarks to run (default all: {', '.join(have)})")
    ap.add_argument("--quick", action="store_true", help="each benchmark's smoke run (--quick)")
    ap.add_argument("--results-dir", type=Path, help="where the results go (default bench/results; "
                                                     f"with --quick {QUICK_DIR})")
    args = ap.parse_args(argv)
    unknown = sorted(set(args.names) - set(have))
    if unknown:
        ap.error(f"no such benchmark: {', '.join(unknown)} (have: {', '.join(have)})")
    folder = (args.results_dir or (QUICK_DIR if args.quick else RESULTS)).resolve()
    passed = ["--results-dir", str(folder)] + (["--quick"] if args.quick else [])
    ended = []
    for script in (p for p in benchmarks() if not args.names or p.stem in args.names):
        print(f"== bench/{script.name}", flush=True)
        start = time.perf_counter()
        code = subprocess.run([sys.executable, str(script), *passed], cwd=ROOT).returncode
        ended.append((script.name, code, time.perf_counter() - start))
        print(flush=True)
    for name, code, seconds in ended:
        print(f"bench/{name}: {'ok' if code == 0 else f'FAILED (exit {code})'} in {seconds:.0f} s")
    into = MERGED if folder == RESULTS.resolve() else folder / "results.json"
    print(f"merged {', '.join(merge(folder, into))} into {shown(into)}")
    return 0 if all(code == 0 for _, code, _ in ended) else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
