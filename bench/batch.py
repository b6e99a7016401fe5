#!/usr/bin/env python3
"""Batch throughput (not a timed test): episodes per second of ``afplan batch``.

- N case-study episodes (the antifragile design, seeds 1..N) with ``--workers 1``, with
  ``--workers 2`` and on a local Dask cluster (a ``dask scheduler`` and two single-threaded
  ``dask worker`` processes started here), the same experiment each time; the target is
  1000 case-study episodes in under 60 s with 2 workers;
- ``experiments/antifragility.toml`` with 2 workers (``--full``; about 6 minutes);
- where the time goes: the episodes' own wall time (``elapsed_s``) and planner time
  (``planning_s``) against the batch's wall time.

Peak memory is the largest resident set of any one process of the run (``ru_maxrss`` of
the children); the load average before and after each run says whether other work shared
the machine.  Reports the ratio 1 worker / 2 workers.  Prints a table, writes
``bench/results/batch.json`` (or ``--out PATH``).

    .venv/bin/python bench/batch.py [--episodes 1000] [--full] [--no-dask]
"""

from __future__ import annotations

import json
import os
import platform
import resource
import shutil
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from toolkit.cli import Benchmark, run
from toolkit.paths import ROOT, afplan_command

BIN = Path(sys.executable).parent  # dask's scheduler and worker commands, beside this Python
TARGET_S = 60.0  # 1000 case-study episodes, 2 workers


def options(parser) -> None:
    parser.add_argument("--episodes", type=int, default=1000)
    parser.add_argument("--full", action="store_true", help="also experiments/antifragility.toml, 2 workers")
    parser.add_argument("--no-dask", action="store_true", help="skip the local Dask cluster")


def experiment(episodes: int, path: Path) -> Path:
    path.write_text(f'''name = "bench: the case study, {episodes} seeds"
seeds = {{ from = 1, count = {episodes} }}
designs = ["antifragile"]

[[scenario]]
name = "case-study"
file = "{ROOT / 'problems/robot/scenario.toml'}"
''')
    return path


def batch(exp: Path, out: Path, *args: str) -> dict:
    shutil.rmtree(out, ignore_errors=True)
    load = os.getloadavg()[0]  # other work on the machine shows here (a shared machine)
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run([*afplan_command(), "batch", str(exp), "-o", str(out), *args],
                          capture_output=True, text=True, cwd=ROOT)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise SystemExit(f"afplan batch {' '.join(args)} failed ({done.returncode}):\n{done.stderr[-3000:]}")
    records = [json.loads(ln) for ln in (out / "episodes.jsonl").read_text().splitlines() if ln.strip()]
    ok = sum(r["status"] == "ok" for r in records)
    episode_s = [r["elapsed_s"] for r in records]
    planning = [sum(m.get("planning_s", 0.0) for m in r["missions"]) for r in records]
    return {
        "args": list(args), "episodes": len(records), "ok": ok, "wall_s": round(wall, 2),
        "episodes_per_s": round(len(records) / wall, 2),
        "cpu_s": round((after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime), 2),
        "episode_median_s": round(statistics.median(episode_s), 4),
        "episode_sum_s": round(sum(episode_s), 2), "planning_sum_s": round(sum(planning), 2),
        "peak_rss_mb": round(after.ru_maxrss / 1024, 1),
        "cpu_per_episode_ms": round(((after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime))
                                    * 1000 / max(1, len(records)), 1),
        "load_before": round(load, 2), "load_after": round(os.getloadavg()[0], 2),
    }


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def with_dask(exp: Path, out: Path, workers: int = 2) -> dict:
    port = free_port()
    work = Path(tempfile.mkdtemp(prefix="afplan-bench-dask-"))
    procs = [subprocess.Popen([str(BIN / "dask"), "scheduler", "--host", "127.0.0.1", "--port", str(port),
                               "--no-dashboard"], cwd=work, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL, start_new_session=True)]
    try:
        time.sleep(2.0)
        for _ in range(workers):
            procs.append(subprocess.Popen([str(BIN / "dask"), "worker", f"tcp://127.0.0.1:{port}", "--nthreads", "1",
                                           "--nworkers", "1", "--no-dashboard"], cwd=work,
                                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                          start_new_session=True))
        time.sleep(3.0)
        return batch(exp, out, "--scheduler", f"tcp://127.0.0.1:{port}")
    finally:
        for p in reversed(procs):
            try:
                os.killpg(p.pid, 15)
            except ProcessLookupError:
                pass
        for p in procs:
            p.wait(timeout=30)
        shutil.rmtree(work, ignore_errors=True)


def measure_all(run) -> None:
    args = run.args
    tmp = Path(tempfile.mkdtemp(prefix="afplan-bench-batch-"))
    try:
        exp = experiment(args.episodes, tmp / "bench.toml")
        rows = {"1 worker": batch(exp, tmp / "w1", "--workers", "1"),
                "2 workers": batch(exp, tmp / "w2", "--workers", "2")}
        if not args.no_dask:
            rows["dask, 2 workers"] = with_dask(exp, tmp / "dask")
        if args.full:
            rows["antifragility.toml, 2 workers"] = batch(ROOT / "experiments/antifragility.toml", tmp / "full",
                                                         "--workers", "2")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    two = rows["2 workers"]
    per_1000 = two["wall_s"] * 1000 / max(1, two["episodes"])
    run.result.update(cpus=os.cpu_count(), python=platform.python_version(), rows=rows,
                      per_1000_two_workers_s=round(per_1000, 1), target_s=TARGET_S,
                      verdict="PASS" if per_1000 < TARGET_S else "MISS",
                      one_over_two_workers=round(rows["1 worker"]["wall_s"] / two["wall_s"], 2))


def report(r: dict) -> None:
    print(f"afplan batch throughput on {r['cpus']} cores, {r['machine']['cpu_model']}, Python {r['python']}")
    print(f"{'run':<32} {'episodes':>8} {'wall s':>8} {'ep/s':>7} {'CPU s':>8} {'CPU ms/ep':>9} "
          f"{'median ep s':>11} {'planning s':>10} {'peak MiB':>8} {'load':>9}")
    for name, x in r["rows"].items():
        print(f"{name:<32} {x['episodes']:>8} {x['wall_s']:>8} {x['episodes_per_s']:>7} {x['cpu_s']:>8} "
              f"{x['cpu_per_episode_ms']:>9} {x['episode_median_s']:>11} {x['planning_sum_s']:>10} "
              f"{x['peak_rss_mb']:>8} {x['load_before']:>4}-{x['load_after']:<4}")
    print(f"1000 case-study episodes with 2 workers: {r['per_1000_two_workers_s']:.1f} s (target < "
          f"{r['target_s']:.0f} s): {r['verdict']}; 1 worker / 2 workers: {r['one_over_two_workers']:.2f}x")


BENCHMARK = Benchmark("batch", __doc__, measure_all, report, options, quick={"episodes": 20})

if __name__ == "__main__":
    sys.exit(run(BENCHMARK, __file__))
