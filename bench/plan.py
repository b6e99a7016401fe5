#!/usr/bin/env python3
"""``afplan plan`` against the stock Fast Downward driver on the same files: a 40x40 robot grid.

Not a timed test.  The grid is the experiments' world generator's (toolkit/grids.py, seed
1, no spills), its problem compiled once, outside the timing, to plain PDDL (the visible
actions: what ``afplan plan`` itself hands a planner); then ``afplan plan`` and the driver
(``fast-downward.py --alias lama-first``) on those two files, interleaved rep by rep after
a warm-up of each, both finding a plan of the same cost.  afplan takes the driver route on
a task this large, so it must not import unified-planning either: checked with ``-X
importtime``.  An in-process breakdown says where afplan's own time goes.  Median wall and
CPU seconds of the process tree; reports the ratio afplan / driver (target at most 1.5).

    .venv/bin/python bench/plan.py [--reps 9] [--size 40x40]
"""

from __future__ import annotations

import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from toolkit import grids
from toolkit.cli import Benchmark, run
from toolkit.machine import described
from toolkit.paths import ROBOT_DOMAIN, afplan_command
from toolkit.proc import timed
from toolkit.report import markdown
from toolkit.stats import interleaved, medians, summary

RATIO_TARGET = 1.5


def options(parser) -> None:
    parser.add_argument("--reps", type=int, default=9)
    parser.add_argument("--size", default="40x40", help="the grid, WxH")
    parser.add_argument("--seed", type=int, default=1, help="the grid's world seed")


def grid_files(work: Path, size: str, seed: int) -> tuple[Path, Path]:
    """The grid's problem compiled to plain PDDL: (domain, problem)."""
    from antifragile_pddl.authoring.compiler import ActionSet, compile_task
    from antifragile_pddl.authoring.declarations import read_authored
    from antifragile_pddl.pddl.writer import write_domain, write_problem

    task = compile_task(read_authored(ROBOT_DOMAIN), grids.problem(f"grid-{size}", grids.world(size, seed, oily=0)),
                        ActionSet.VISIBLE)
    domain, problem = work / "domain.pddl", work / "problem.pddl"
    domain.write_text(write_domain(task.domain))
    problem.write_text(write_problem(task.problem, task.domain))
    return domain, problem


def planned(name: str, cmd: list[str], work: Path):
    """A variant: ``cmd`` in a new directory; its plan file is the value."""
    def once():
        run_dir = Path(tempfile.mkdtemp(prefix=f"{name}-", dir=work))
        wall, cpu, code, out = timed(cmd, run_dir)
        assert code == 0, out[-3000:]
        return wall, cpu, run_dir / "sas_plan"

    return once


def cost(plan: Path) -> int:
    return int([ln for ln in plan.read_text().splitlines() if ln.startswith("; cost = ")][-1].split()[3])


def breakdown(domain: Path, problem: Path, plan_file: Path, reps: int = 5) -> dict:
    """afplan's own work on the task, median seconds of each stage (in this process, but the
    import of the command, which is timed in fresh ones)."""
    from antifragile_pddl.authoring.compiler import compile_task
    from antifragile_pddl.authoring.declarations import read_authored
    from antifragile_pddl.pddl.reader import read_problem
    from antifragile_pddl.pddl.writer import write_domain, write_problem
    from antifragile_pddl.planning.plans import read_plan
    from antifragile_pddl.planning.solve import PlanRequest, choose_route
    from antifragile_pddl.planning.validate import validate

    probe = "import time; t = time.perf_counter(); import antifragile_pddl.cli.main; print(time.perf_counter() - t)"
    imports = statistics.median(float(subprocess.run([sys.executable, "-c", probe], capture_output=True,
                                                     text=True, check=True).stdout) for _ in range(reps))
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
    return {**{name: statistics.median(s) for name, s in stages.items()}, "import afplan": imports}


def measure_all(run) -> None:
    from antifragile_pddl.planning.fast_downward import driver_path

    args = run.args
    with tempfile.TemporaryDirectory(prefix="afplan-bench-plan-") as tmp:
        work = Path(tmp)
        domain, problem = grid_files(work, args.size, args.seed)
        samples, plans = interleaved({
            "driver": planned("driver", [sys.executable, str(driver_path()), "--plan-file", "sas_plan", "--alias",
                                         "lama-first", str(domain), str(problem)], work),
            "afplan": planned("afplan", afplan_command() + ["plan", str(domain), str(problem), "--plan-file",
                                                            "sas_plan"], work)}, args.reps)
        costs = {name: cost(plan) for name, plan in plans.items()}
        assert costs["driver"] == costs["afplan"], costs
        trace = subprocess.run([sys.executable, "-X", "importtime", "-m", "antifragile_pddl.cli.main", "plan",
                                str(domain), str(problem), "--json"], cwd=work, capture_output=True, text=True)
        grid = {name: {kind: summary(v) for kind, v in s.items()} for name, s in samples.items()}
        grid.update(plan_cost=costs["afplan"], engine=json.loads(trace.stdout)["engine"],
                    imports_unified_planning=any("unified_planning" in ln for ln in trace.stderr.splitlines()),
                    problem_bytes=problem.stat().st_size, breakdown=breakdown(domain, problem, plans["afplan"]))
    for kind in ("wall", "cpu"):
        m = medians(samples, kind)
        grid[f"ratio_{kind}"] = m["afplan"] / m["driver"]
    run.result.update(reps=args.reps, size=args.size, seed=args.seed, afplan=afplan_command(), grid=grid,
                      target_ratio=RATIO_TARGET)


def report(r: dict) -> None:
    g, ok = r["grid"], lambda good: "PASS" if good else "MISS"
    print(f"\nafplan plan benchmark -- {described(r['machine'])}; medians of {r['reps']} interleaved runs\n")
    rows = [[f"{r['size']} {'FD driver, lama-first' if name == 'driver' else 'afplan plan'}, {kind} (s)",
             f"{g[name][kind]['median']:.3f}", f"{g[name][kind]['min']:.3f}", f"{g[name][kind]['max']:.3f}", ""]
            for name in ("driver", "afplan") for kind in ("wall", "cpu")]
    rows += [[f"{r['size']} ratio afplan / driver, {kind}", f"{g[f'ratio_{kind}']:.2f}", "", "",
              f"<= {r['target_ratio']}: {ok(g[f'ratio_{kind}'] <= r['target_ratio'])}"] for kind in ("wall", "cpu")]
    print(markdown(["measurement", "median", "min", "max", "target"], rows))
    print(f"\n{r['size']}: plan cost {g['plan_cost']} (both), engine '{g['engine']}', imports unified-planning: "
          f"{g['imports_unified_planning']}, problem {g['problem_bytes']} bytes")
    print("afplan's own work on the task, in process (median s): "
          + ", ".join(f"{k} {v:.3f}" for k, v in g["breakdown"].items()))


BENCHMARK = Benchmark("plan", __doc__, measure_all, report, options, quick={"reps": 1, "size": "12x12"})

if __name__ == "__main__":
    sys.exit(run(BENCHMARK, __file__))
