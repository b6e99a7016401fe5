#!/usr/bin/env python3
"""Benchmarks of the foundation (not timed tests):

- ``afplan --help`` latency, the console script as a user runs it (target < 0.3 s), next to
  ``python -c pass``;
- ``afplan plan`` on the 40x40 robot grid of ../shared/anchors/grid_anchor.py (its generator,
  seed 1) against the stock Fast Downward driver on the same files, both lama-first (target:
  afplan at most 1.5x the driver).  afplan takes the driver route there (10 M fluent
  groundings), so it also must not import unified-planning: checked with ``-X importtime``.

Runs are interleaved rep by rep, after one warm-up of each, so drift on a shared machine hits
both alike; medians are reported, wall seconds and the CPU seconds of the process tree (the
machine is shared: CPU time is what load does not inflate).  An in-process breakdown says
where afplan's own time goes.  Prints a table, writes ``bench/results/foundation.json``.

    .venv/bin/python bench/foundation.py [--reps 9]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SHARED = Path(os.environ.get("AFPLAN_SHARED", ROOT.parent / "shared"))
RESULTS = ROOT / "bench" / "results"
HELP_TARGET_S = 0.3
RATIO_TARGET = 1.5


def timed(cmd: list[str], cwd: Path, env: dict | None = None) -> tuple[float, float, int, str]:
    """Wall seconds, CPU seconds of the process and everything it waited for, exit code, output."""
    with tempfile.TemporaryFile("w+") as out:
        start = time.perf_counter()
        proc = subprocess.Popen(cmd, cwd=cwd, stdout=out, stderr=subprocess.STDOUT, env=env)
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - start
        out.seek(0)
        return wall, usage.ru_utime + usage.ru_stime, os.waitstatus_to_exitcode(status), out.read()


def afplan_command() -> list[str]:
    script = Path(sys.executable).parent / "afplan"
    return [str(script)] if script.exists() else [sys.executable, "-m", "antifragile_pddl.cli.main"]


def stats(samples: list[float]) -> dict:
    return {"median": statistics.median(samples), "min": min(samples), "max": max(samples),
            "samples": samples}


def bench_help(reps: int, work: Path) -> dict:
    """``afplan --help`` in this environment, and with a bytecode cache as a normal install has.

    This machine sets PYTHONDONTWRITEBYTECODE, so an editable install recompiles afplan's
    modules on every start; the cached variant keeps its bytecode under a private
    PYTHONPYCACHEPREFIX (nothing written into the repository), filled by the warm-up run.
    """
    cached = {**os.environ, "PYTHONPYCACHEPREFIX": str(work / "pycache")}
    cached.pop("PYTHONDONTWRITEBYTECODE", None)
    runs = {"afplan --help": (afplan_command() + ["--help"], None),
            "afplan --help, bytecode cached": (afplan_command() + ["--help"], cached),
            "python -c pass": ([sys.executable, "-c", "pass"], None)}
    wall: dict[str, list[float]] = {k: [] for k in runs}
    for rep in range(reps + 1):
        for name, (cmd, env) in runs.items():
            seconds, _, code, out = timed(cmd, work, env)
            assert code == 0, out
            if rep:  # the first round warms the file cache (and fills the bytecode cache)
                wall[name].append(seconds)
    return {name: stats(s) for name, s in wall.items()}


def grid_files(work: Path, size: int = 40, seed: int = 1) -> tuple[Path, Path]:
    sys.path.insert(0, str(SHARED / "anchors"))
    try:
        import grid_anchor as ga
    finally:
        sys.path.pop(0)
    g = ga.make_grid(size, size, seed)
    domain, problem = work / "domain.pddl", work / "problem.pddl"
    domain.write_text(ga.DOMAIN)
    problem.write_text(ga.problem_pddl(g, g["start"], "north"))
    return domain, problem


def _cost(plan_text: str) -> int:
    last = [ln for ln in plan_text.splitlines() if ln.startswith("; cost = ")][-1]
    return int(last.split()[3])


def bench_grid(reps: int, work: Path) -> dict:
    from antifragile_pddl.planning.fast_downward import driver_path

    domain, problem = grid_files(work)
    driver = [sys.executable, str(driver_path()), "--plan-file", "sas_plan", "--alias", "lama-first",
              str(domain), str(problem)]
    ours = afplan_command() + ["plan", str(domain), str(problem), "--plan-file", "sas_plan"]
    samples = {"driver": {"wall": [], "cpu": []}, "afplan": {"wall": [], "cpu": []}}
    costs, plans = {}, {}
    for rep in range(reps + 1):
        for name, cmd in (("driver", driver), ("afplan", ours)):
            run_dir = Path(tempfile.mkdtemp(prefix=f"{name}-", dir=work))
            wall, cpu, code, out = timed(cmd, run_dir)
            assert code == 0, out[-3000:]
            costs[name] = _cost((run_dir / "sas_plan").read_text())
            plans[name] = run_dir / "sas_plan"
            if rep:
                samples[name]["wall"].append(wall)
                samples[name]["cpu"].append(cpu)
    assert costs["driver"] == costs["afplan"], costs

    # The plan path must not import unified-planning for a task this large.
    trace = subprocess.run([sys.executable, "-X", "importtime", "-m", "antifragile_pddl.cli.main", "plan",
                            str(domain), str(problem), "--json"], cwd=work, capture_output=True, text=True)
    engine = json.loads(trace.stdout)["engine"]
    imports_up = any("unified_planning" in ln for ln in trace.stderr.splitlines())
    out = {name: {k: stats(v) for k, v in s.items()} for name, s in samples.items()}
    out.update(plan_cost=costs["afplan"], engine=engine, imports_unified_planning=imports_up,
               problem_bytes=problem.stat().st_size, breakdown=breakdown(domain, problem, plans["afplan"]))
    for kind in ("wall", "cpu"):
        out[f"ratio_{kind}"] = out["afplan"][kind]["median"] / out["driver"][kind]["median"]
    return out


def breakdown(domain: Path, problem: Path, plan_file: Path, reps: int = 5) -> dict:
    """afplan's own work on the task, median seconds of each stage (in this process, but the
    import of the command, which is timed in fresh ones)."""
    probe = "import time; t = time.perf_counter(); import antifragile_pddl.cli.main; print(time.perf_counter() - t)"
    imports = statistics.median(float(subprocess.run([sys.executable, "-c", probe], capture_output=True,
                                                     text=True, check=True).stdout) for _ in range(reps))
    from antifragile_pddl.authoring.compiler import compile_task
    from antifragile_pddl.authoring.declarations import read_authored
    from antifragile_pddl.planning.plans import read_plan
    from antifragile_pddl.planning.solve import choose_route, PlanRequest
    from antifragile_pddl.planning.validate import validate
    from antifragile_pddl.pddl.reader import read_problem
    from antifragile_pddl.pddl.writer import write_domain, write_problem
    stages: dict[str, list[float]] = {}

    def stage(name, f):
        t = time.perf_counter()
        value = f()
        stages.setdefault(name, []).append(time.perf_counter() - t)
        return value

    plan = read_plan(plan_file)
    for _ in range(reps):
        authored = stage("read domain", lambda: read_authored(domain))
        prob = stage("read problem", lambda: read_problem(problem, authored.domain))
        task = stage("compile", lambda: compile_task(authored, prob))
        stage("write PDDL", lambda: (write_domain(task.domain), write_problem(task.problem, task.domain)))
        stage("choose route", lambda: choose_route(task, PlanRequest()))
        v = stage("validate plan", lambda: validate(task.domain, task.problem, plan))
        assert v.valid, v.message
    out = {name: statistics.median(s) for name, s in stages.items()}
    out["import afplan"] = imports
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--reps", type=int, default=9)
    args = parser.parse_args()
    load_before = os.getloadavg()
    with tempfile.TemporaryDirectory(prefix="afplan-bench-") as tmp:
        work = Path(tmp)
        help_ = bench_help(max(args.reps, 15), work)
        grid = bench_grid(args.reps, work)
    result = {
        "generated": time.strftime("%Y-%m-%dT%H:%M:%S"), "python": platform.python_version(),
        "cpus": os.cpu_count(), "load_average_before": load_before, "load_average_after": os.getloadavg(),
        "PYTHONDONTWRITEBYTECODE": os.environ.get("PYTHONDONTWRITEBYTECODE"),
        "afplan": afplan_command(),
        "reps": args.reps, "help": help_, "grid_40x40": grid,
        "targets": {"help_s": HELP_TARGET_S, "ratio": RATIO_TARGET},
    }
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "foundation.json").write_text(json.dumps(result, indent=1) + "\n")
    report(result)
    return 0


def report(r: dict) -> None:
    h, g = r["help"], r["grid_40x40"]
    ok = lambda good: "met" if good else "MISSED"  # noqa: E731
    print(f"afplan foundation benchmark ({r['cpus']} cpus, load {r['load_average_before'][0]:.2f} "
          f"-> {r['load_average_after'][0]:.2f}; medians of {r['reps']} interleaved runs)")
    print()
    print(f"| measurement | median | min | max | target |")
    print(f"|---|---|---|---|---|")
    hm = h["afplan --help"]
    print(f"| afplan --help (s) | {hm['median']:.3f} | {hm['min']:.3f} | {hm['max']:.3f} | "
          f"< {r['targets']['help_s']} s: {ok(hm['median'] < r['targets']['help_s'])} |")
    cm = h["afplan --help, bytecode cached"]
    print(f"| afplan --help, bytecode cached (s) | {cm['median']:.3f} | {cm['min']:.3f} | {cm['max']:.3f} | |")
    pm = h["python -c pass"]
    print(f"| python -c pass (s) | {pm['median']:.3f} | {pm['min']:.3f} | {pm['max']:.3f} | |")
    for name in ("driver", "afplan"):
        for kind in ("wall", "cpu"):
            s = g[name][kind]
            label = "FD driver, lama-first" if name == "driver" else "afplan plan"
            print(f"| 40x40 {label}, {kind} (s) | {s['median']:.3f} | {s['min']:.3f} | {s['max']:.3f} | |")
    for kind in ("wall", "cpu"):
        ratio = g[f"ratio_{kind}"]
        print(f"| 40x40 ratio afplan / driver, {kind} | {ratio:.2f} | | | <= {r['targets']['ratio']}: "
              f"{ok(ratio <= r['targets']['ratio'])} |")
    print()
    print(f"40x40: plan cost {g['plan_cost']} (both), engine '{g['engine']}', "
          f"imports unified-planning: {g['imports_unified_planning']}, problem {g['problem_bytes']} bytes")
    print("afplan's own work on the 40x40 task, in-process (median s): "
          + ", ".join(f"{k} {v:.3f}" for k, v in g["breakdown"].items()))
    print(f"results: {(RESULTS / 'foundation.json').relative_to(ROOT)}")


if __name__ == "__main__":
    sys.exit(main())
