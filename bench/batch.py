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
the machine. Prints a table, writes ``bench/results/batch.json`` (or ``--json PATH``).

    .venv/bin/python bench/batch.py [--episodes 1000] [--full] [--no-dask] [--json PATH]
"""

from __future__ import annotations

import argparse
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

ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "bench" / "results"
BIN = Path(sys.executable).parent
TARGET_S = 60.0  # 1000 case-study episodes, 2 workers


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
    done = subprocess.run([str(BIN / "afplan"), "batch", str(exp), "-o", str(out), *args],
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
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    procs = [subprocess.Popen([str(BIN / "dask"), "scheduler", "--host", "127.0.0.1", "--port", str(port),
                               "--no-dashboard"], cwd=work, env=env, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL, start_new_session=True)]
    try:
        time.sleep(2.0)
        for _ in range(workers):
            procs.append(subprocess.Popen([str(BIN / "dask"), "worker", f"tcp://127.0.0.1:{port}", "--nthreads", "1",
                                           "--nworkers", "1", "--no-dashboard"], cwd=work, env=env,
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


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=1000)
    ap.add_argument("--full", action="store_true", help="also experiments/antifragility.toml, 2 workers")
    ap.add_argument("--no-dask", action="store_true", help="skip the local Dask cluster")
    ap.add_argument("--json", type=Path, default=RESULTS / "batch.json",
                    help="where the results go (default: bench/results/batch.json)")
    args = ap.parse_args()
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
    print(f"afplan batch throughput on {os.cpu_count()} cores, {platform.processor() or platform.machine()}, "
          f"Python {platform.python_version()}")
    print(f"{'run':<32} {'episodes':>8} {'wall s':>8} {'ep/s':>7} {'CPU s':>8} {'CPU ms/ep':>9} "
          f"{'median ep s':>11} {'planning s':>10} {'peak MiB':>8} {'load':>9}")
    for name, r in rows.items():
        print(f"{name:<32} {r['episodes']:>8} {r['wall_s']:>8} {r['episodes_per_s']:>7} {r['cpu_s']:>8} "
              f"{r['cpu_per_episode_ms']:>9} {r['episode_median_s']:>11} {r['planning_sum_s']:>10} "
              f"{r['peak_rss_mb']:>8} {r['load_before']:>4}-{r['load_after']:<4}")
    verdict = "PASS" if per_1000 < TARGET_S else "MISS"
    print(f"1000 case-study episodes with 2 workers: {per_1000:.1f} s (target < {TARGET_S:.0f} s): {verdict}; "
          f"2 workers / 1 worker: {rows['1 worker']['wall_s'] / two['wall_s']:.2f}x")
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(
        {"generated": time.strftime("%Y-%m-%dT%H:%M:%S"), "cpus": os.cpu_count(), "python": platform.python_version(),
         "rows": rows, "per_1000_two_workers_s": round(per_1000, 1), "target_s": TARGET_S, "verdict": verdict},
        indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
