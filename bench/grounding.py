#!/usr/bin/env python3
"""The one-time grounding of the envelope task: Fast Downward's translator against
unified-planning's FastDownwardReachabilityGrounder.

Not a timed test.  ``afplan run`` grounds each game once: the envelope task
(authoring/envelope.py) goes through the translator (``GroundedTask.translate``, the
process's memo emptied before each rep).  On the case study and grids of the experiments'
world generator (toolkit/hazard_case.py): the envelope's build, the translator's wall and
CPU seconds and its peak memory, and unified-planning's grounder on the same envelope PDDL,
each rep in a fresh process (its import, parse and grounding reported apart).  Medians of
``--reps`` after a warm-up; reports the ratio UP's parse + ground / the translator.

    .venv/bin/python bench/grounding.py [--sizes case,5x6,10x10,20x20,40x40] [--reps 5] [--skip-up-above 100]
"""

from __future__ import annotations

import statistics
import sys
import tempfile
import time
from pathlib import Path

from toolkit import internals
from toolkit.cli import Benchmark, recorded, run
from toolkit.hazard_case import CASE, build_case
from toolkit.machine import described
from toolkit.proc import measure, memory_of, status_kib
from toolkit.report import fmt, markdown, mib
from toolkit.stats import ratio
from toolkit.workers import run_worker

SIZES = [CASE, "5x6", "10x10", "20x20", "40x40"]


def options(parser) -> None:
    parser.add_argument("--reps", type=int, default=5)
    parser.add_argument("--sizes", default=",".join(SIZES), help=f"comma-separated, of {','.join(SIZES)} or WxH")
    parser.add_argument("--skip-up-above", type=int, default=100,
                        help="no unified-planning grounder past this many cells (default 100: at 20x20 it takes "
                             "minutes a run)")
    parser.add_argument("--up-timeout", type=float, default=900, help="seconds for one UP grounder process")
    parser.add_argument("--seed", type=int, default=1, help="the grids' world seed")


def up_ground(name: str, seed: str) -> dict:
    """Worker: unified-planning's FastDownwardReachabilityGrounder on the envelope PDDL."""
    import warnings

    from antifragile_pddl.authoring.envelope import envelope
    from antifragile_pddl.pddl.writer import write_domain, write_problem

    case = build_case(name, int(seed))
    env = envelope(case["authored"], case["problem"])
    with tempfile.TemporaryDirectory(prefix="afplan-bench-upground-") as tmp:
        d = Path(tmp)
        (d / "domain.pddl").write_text(write_domain(env.domain))
        (d / "problem.pddl").write_text(write_problem(env.problem, env.domain))
        t0 = time.perf_counter()
        import unified_planning.shortcuts as up
        import up_fast_downward  # noqa: F401 - its engines, timed with the import
        from unified_planning.engines import CompilationKind
        from unified_planning.io import PDDLReader

        t1 = time.perf_counter()
        environment = up.get_environment()
        environment.credits_stream = None
        # The envelope names a predicate and an action both "afplan-done": unified-planning
        # refuses that unless told to allow it.
        environment.error_used_name = False
        warnings.simplefilter("ignore")
        problem = PDDLReader(environment).parse_problem(str(d / "domain.pddl"), str(d / "problem.pddl"))
        t2 = time.perf_counter()
        with up.Compiler(name="fast-downward-reachability-grounder",
                         compilation_kind=CompilationKind.GROUNDING) as compiler:
            result = compiler.compile(problem, CompilationKind.GROUNDING)
        t3 = time.perf_counter()
    return {"import_s": t1 - t0, "parse_s": t2 - t1, "ground_s": t3 - t2, "total_s": t3 - t1,
            "actions": len(result.problem.actions), "vmhwm_kib": status_kib("self", "VmHWM")}


def translated(env):
    from antifragile_pddl.planning.grounded import GroundedTask

    return GroundedTask.translate(env, cache=None)  # the translator itself, never a cache's copy


def bench_grounding(case: dict, reps: int, do_up: bool, seed: int, up_timeout: float) -> dict:
    from antifragile_pddl.authoring.envelope import envelope

    out: dict = {"case": case["name"], "cells": case["info"]["cells"]}
    samples: dict[str, list[float]] = {k: [] for k in ("envelope_build", "fd_translate", "fd_translate_cpu",
                                                       "up_total", "up_parse", "up_ground", "up_import")}
    up_runs = []
    for rep in range(reps + 1):  # rep 0: the warm-up
        wall, _, env = measure(lambda: envelope(case["authored"], case["problem"]))
        wall_t, cpu_t, gt = measure(lambda: translated(env))
        if rep:
            samples["envelope_build"].append(wall)
            samples["fd_translate"].append(wall_t)
            samples["fd_translate_cpu"].append(cpu_t)
        if do_up and rep:  # a fresh process each time: no warm-up to discard
            r = run_worker(__file__, ["up_ground", case["name"], str(seed)], up_timeout)
            up_runs.append(r)
            for k in ("total", "parse", "ground", "import"):
                if "error" not in r:
                    samples[f"up_{k}"].append(r[f"{k}_s"])
        print(f"   grounding {case['name']} rep {rep}/{reps}: translate {wall_t:.3f}"
              + (f", UP {up_runs[-1].get('total_s', up_runs[-1].get('error'))}" if do_up and rep else ""), flush=True)
    out["fd_operators"], out["fd_variables"] = len(gt.sas.operators), len(gt.sas.variables)
    out["fd_memory"] = memory_of(lambda: translated(env), python_heap=False)
    out["samples"] = {k: v for k, v in samples.items() if v}
    out["median"] = {k: statistics.median(v) for k, v in samples.items() if v}
    out["up_over_fd"] = ratio(out["median"].get("up_total"), out["median"]["fd_translate"])
    out["up_runs"] = up_runs
    if not do_up:
        out["up_skipped"] = True
    elif up_runs and "error" not in up_runs[-1]:
        out["up_actions"] = up_runs[-1]["actions"]
        out["up_peak_rss_kib"] = max(r["vmhwm_kib"] for r in up_runs if "error" not in r)
    return out


def measure_all(run) -> None:
    args = run.args
    sizes = [s.strip() for s in args.sizes.split(",") if s.strip()]
    run.result.update(reps=args.reps, sizes=sizes, skip_up_above=args.skip_up_above, seed=args.seed, grounding=[])
    for name in sizes:
        case = build_case(name, args.seed)
        print(f"== {name}", flush=True)
        do_up = case["info"]["cells"] <= args.skip_up_above
        row = recorded(name, lambda: bench_grounding(case, args.reps, do_up, args.seed, args.up_timeout))
        if not do_up and "error" not in row:
            row["up_skipped_reason"] = f"more than --skip-up-above {args.skip_up_above} cells"
        run.result["grounding"].append(row)
        run.checkpoint()


def report(r: dict) -> None:
    print(f"\nafplan grounding benchmark -- {described(r['machine'])}; medians of {r['reps']} reps after a warm-up\n")
    rows = []
    for g in r["grounding"]:
        if "error" in g:
            rows.append([g["case"], f"error: {g['error'][:200]}"] + [""] * 11)
            continue
        md = g["median"]
        up = ([fmt(md.get(k), ".2f") for k in ("up_import", "up_parse", "up_ground", "up_total")]
              + [g.get("up_actions", "-"), mib(g.get("up_peak_rss_kib")), fmt(g["up_over_fd"], ".1f")]
              if not g.get("up_skipped") else ["skipped"] * 4 + ["-", "-", "-"])
        rows.append([g["case"], f"{md['envelope_build'] * 1e3:.1f} ms", f"{md['fd_translate']:.3f}",
                     f"{md['fd_translate_cpu']:.3f}", g["fd_operators"],
                     mib(g["fd_memory"].get("largest_child_hwm_kib")), *up])
    print(markdown(["case", "envelope build", "FD translator (s)", "its CPU (s)", "operators",
                    "translator peak RSS (MiB)", "UP import", "UP parse", "UP grounder", "UP parse+ground",
                    "UP actions", "UP peak RSS (MiB)", "UP / translator"], rows))


BENCHMARK = Benchmark("grounding", __doc__, measure_all, report, options, quick={"reps": 1, "sizes": "case"},
                      workers={"up_ground": up_ground})

if __name__ == "__main__":
    sys.exit(run(BENCHMARK, __file__))
