#!/usr/bin/env python3
"""Start-up: ``afplan --help``, the console script as a user runs it, against ``python -c pass``.

Not a timed test.  Three commands interleaved rep by rep after a warm-up round (which also
warms the file cache): ``afplan --help`` in this environment; the same with a bytecode
cache, as a normal install has (this machine sets PYTHONDONTWRITEBYTECODE, so an editable
install recompiles afplan's modules at every start; the cached variant keeps its bytecode
under a private PYTHONPYCACHEPREFIX, nothing written into the repository); and
``python -c pass``.  Median wall seconds; reports the ratio afplan --help / python -c pass
and the target, afplan --help under 0.3 s.

    .venv/bin/python bench/startup.py [--reps 15]
"""

from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

from toolkit.cli import Benchmark, run
from toolkit.machine import described
from toolkit.paths import afplan_command
from toolkit.proc import timed
from toolkit.report import markdown
from toolkit.stats import interleaved, summary

TARGET_S = 0.3
HELP, CACHED, PASS = "afplan --help", "afplan --help, bytecode cached", "python -c pass"


def options(parser) -> None:
    parser.add_argument("--reps", type=int, default=15)


def command(cmd: list[str], work: Path, env: dict | None):
    def once():
        wall, cpu, code, out = timed(cmd, work, env)
        assert code == 0, out
        return wall, cpu, None

    return once


def bench_help(reps: int, work: Path) -> dict:
    cached = {**os.environ, "PYTHONPYCACHEPREFIX": str(work / "pycache")}
    cached.pop("PYTHONDONTWRITEBYTECODE", None)
    samples, _ = interleaved({HELP: command(afplan_command() + ["--help"], work, None),
                              CACHED: command(afplan_command() + ["--help"], work, cached),
                              PASS: command([sys.executable, "-c", "pass"], work, None)}, reps)
    return {name: summary(s["wall"]) for name, s in samples.items()}


def measure_all(run) -> None:
    with tempfile.TemporaryDirectory(prefix="afplan-bench-startup-") as tmp:
        help_ = bench_help(run.args.reps, Path(tmp))
    med = help_[HELP]["median"]
    run.result.update(reps=run.args.reps, afplan=afplan_command(), help=help_, target_s=TARGET_S,
                      help_over_python=med / help_[PASS]["median"], met=med < TARGET_S)


def report(r: dict) -> None:
    h = r["help"]
    print(f"\nafplan start-up benchmark -- {described(r['machine'])}; medians of {r['reps']} interleaved runs\n")
    print(markdown(["command", "median (s)", "min", "max"],
                   [[k, f"{v['median']:.3f}", f"{v['min']:.3f}", f"{v['max']:.3f}"] for k, v in h.items()]))
    print(f"\nafplan --help / python -c pass: {r['help_over_python']:.1f}x; afplan --help < {r['target_s']} s: "
          f"{'PASS' if r['met'] else 'MISS'}")


BENCHMARK = Benchmark("startup", __doc__, measure_all, report, options, quick={"reps": 3})

if __name__ == "__main__":
    sys.exit(run(BENCHMARK, __file__))
