"""The shape of a benchmark and the run that measures, saves and reports it.

Every benchmark takes ``--quick`` (a smoke run of under a minute on a quiet machine, its
option values in ``Benchmark.quick``; its results go to the system's temporary directory,
so that a smoke run never replaces a measurement), ``--results-dir DIR`` (where
``<name>.json`` goes: bench/results by default), ``--out PATH`` (the file itself) and
``--snapshot [COMMIT]`` (measure a commit's product, HEAD's by default, on a copy of it,
for a tree others are editing meanwhile).  ``--worker NAME ARGS`` runs one of the
benchmark's ``workers`` in this (fresh) process and prints its result for ``run_worker``.
A benchmark runs without the user's translation cache (``AFPLAN_NO_CACHE``).
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from .machine import SNAPSHOT_ENV, machine
from .paths import RESULTS, shown
from .results import save
from .snapshot import on_snapshot, without
from .workers import emit

QUICK_DIR = Path(tempfile.gettempdir()) / "afplan-bench-quick"


@dataclass
class Run:
    """One run of a benchmark: its options, where it saves, the result it fills in."""

    args: argparse.Namespace
    out: Path
    result: dict

    def checkpoint(self) -> None:
        """Save what is measured so far, marked partial."""
        save(self.result, self.out, partial=True)


@dataclass(frozen=True)
class Benchmark:
    name: str  # its results' name: bench/results/<name>.json, its key in bench/results.json
    doc: str  # the module's docstring: what it measures and the ratio it reports
    measure: Callable[[Run], None]  # fills run.result
    report: Callable[[dict], None]  # prints the result's tables
    options: Callable[[argparse.ArgumentParser], None] = lambda parser: None
    quick: dict = field(default_factory=dict)  # option values of a smoke run (--quick)
    workers: dict[str, Callable[..., dict]] = field(default_factory=dict)  # --worker NAME ARGS -> result


def recorded(case: str, fn: Callable[[], dict]) -> dict:
    """``fn()``'s row for ``case``, or the error that stopped it (its traceback printed): one
    case failing does not stop the others."""
    try:
        return fn()
    except Exception as e:  # noqa: BLE001 - recorded in the results, the rest measured
        traceback.print_exc()
        return {"case": case, "error": f"{type(e).__name__}: {e}"}


def parse(bench: Benchmark, script: str, argv: list[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog=f"bench/{Path(script).name}", description=bench.doc.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    bench.options(parser)
    quick = " ".join(f"--{k.replace('_', '-')} {v}" for k, v in bench.quick.items())
    parser.add_argument("--quick", action="store_true",
                        help=f"a smoke run ({quick or 'as it is'}), its results in {QUICK_DIR}")
    parser.add_argument("--results-dir", type=Path, help=f"where {bench.name}.json goes (default {shown(RESULTS)})")
    parser.add_argument("--out", type=Path, help="the results' file itself")
    parser.add_argument("--snapshot", nargs="?", const="HEAD", metavar="COMMIT",
                        help="measure a commit's product (default HEAD) on a copy of it, not the working tree")
    parser.add_argument("--worker", nargs="+", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.quick:  # the smoke run's values, where the command line gives none
        parser.set_defaults(**bench.quick)
        args = parser.parse_args(argv)
    return args


def run(bench: Benchmark, script: str, argv: list[str] | None = None) -> int:
    """``script`` (the benchmark's file) run with ``argv``: measure, save, report."""
    argv = sys.argv[1:] if argv is None else argv
    # No benchmark reads or fills the user's translation cache (planning/translations.py): what
    # it measures does not depend on what an earlier run left there.  One that measures the
    # cache (episodes.py) gives its processes a cache of their own.
    os.environ.setdefault("AFPLAN_NO_CACHE", "1")
    args = parse(bench, script, argv)
    if args.worker:
        name, *rest = args.worker
        emit(bench.workers[name](*rest))
        return 0
    folder = args.results_dir or (QUICK_DIR if args.quick else RESULTS)
    out = Path(args.out or folder / f"{bench.name}.json").resolve()
    if args.snapshot and not os.environ.get(SNAPSHOT_ENV):
        return on_snapshot(Path(script), args.snapshot, without(argv, "--snapshot", args.snapshot), out)
    started = time.time()
    current = Run(args, out, {"generated": time.strftime("%Y-%m-%dT%H:%M:%S"), "machine": machine(),
                              "command": " ".join([sys.executable, script, *argv]), "quick": args.quick,
                              "load_average_before": os.getloadavg()})
    bench.measure(current)
    current.result.update(load_average_after=os.getloadavg(), wall_total_s=time.time() - started)
    save(current.result, out, partial=False)
    bench.report(current.result)
    print(f"\nresults: {shown(out)}; {current.result['wall_total_s']:.0f} s")
    return 0
