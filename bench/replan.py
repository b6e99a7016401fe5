#!/usr/bin/env python3
"""Replanning after a hazard: "ground once, search many times" against fresh planner calls.

Not a timed test.  On the case study and on grids of the experiments' world generator (the
replan of toolkit/hazard_case.py: the robot slid off its plan, known oil avoided, robust,
optimal), the median wall and CPU seconds of the process tree of ``--reps`` repetitions
interleaved rep by rep after a warm-up of each:

  (a) afplan's fast path: ``Planner.plan`` (route auto) on a Planner that has paid the
      one-time grounding, its stored answers dropped before each rep so that it searches;
  (b) a fresh unified-planning + Fast Downward call (route up) on regenerated PDDL;
  (c) a fresh Fast Downward driver call (route driver);
      (b) and (c) as the product runs them with the optimal configuration ("shipped": LM-cut
      refuses the axioms of "not in a hazard source", so the Planner calls again with
      astar(blind())) and as one call with astar(blind()) ("1 call", the stricter baseline
      the targets are judged against);
  (d) Fast Downward's search binary alone on the replan's task translated once beforehand;
  and a contingency lookup: the same query asked again of the same Planner (route cache).

Reports the ratios (c)/(a), (b)/(a) and (d)/(a), on wall and on CPU time, and peak memory of
one untimed run of each (toolkit/proc.py); the targets: (c)/(a) >= 20 and (b)/(a) >= 40 on
the case study, (c)/(a) >= 5 at 40x40, (a) no slower than (d), a lookup under 1 ms.

    .venv/bin/python bench/replan.py                       # every size, 5 reps
    .venv/bin/python bench/replan.py --sizes case,5x6 --reps 3
    .venv/bin/python bench/replan.py --skip-up-above 100   # no fresh unified-planning call past 10x10
"""

from __future__ import annotations

import cProfile
import io
import os
import pstats
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from toolkit import internals
from toolkit.cli import Benchmark, recorded, run
from toolkit.hazard_case import CASE, build_case, new_planner, planned_info, replan
from toolkit.machine import described
from toolkit.paths import ROOT
from toolkit.proc import measure, memory_of
from toolkit.report import fmt, markdown, mib
from toolkit.stats import interleaved, medians, ratio

SIZES = [CASE, "5x6", "10x10", "20x20", "40x40"]
BLIND = "astar(blind())"


def options(parser) -> None:
    parser.add_argument("--reps", type=int, default=5)
    parser.add_argument("--sizes", default=",".join(SIZES), help=f"comma-separated, of {','.join(SIZES)} or WxH")
    parser.add_argument("--skip-up-above", type=int, default=400,
                        help="no fresh unified-planning call (b) on grids of more cells (default 400: 40x40 "
                             "would take minutes a call and gigabytes)")
    parser.add_argument("--seed", type=int, default=1, help="the grids' world seed")


class SearchAlone:
    """(d): the replan's fresh task translated once, then only the search binary, timed."""

    def __init__(self, case: dict, work: Path):
        from antifragile_pddl.authoring.compiler import ActionSet, compile_task
        from antifragile_pddl.planning import fast_downward
        from antifragile_pddl.planning.grounded import search_args
        from antifragile_pddl.planning.results import search_config
        from antifragile_pddl.pddl.writer import write_domain, write_problem

        k = case["knowledge"]
        task = compile_task(k.authored, k.problem, ActionSet.VISIBLE, visible=k.visible, init=case["state"],
                            goal=case["goal"], avoid=k.hazards_to_avoid())
        self.work = work
        work.mkdir(parents=True, exist_ok=True)
        (work / "domain.pddl").write_text(write_domain(task.domain))
        (work / "problem.pddl").write_text(write_problem(task.problem, task.domain))
        start = time.perf_counter()
        done = subprocess.run([sys.executable, str(fast_downward.driver_path()), "--translate", "domain.pddl",
                               "problem.pddl"], cwd=work, capture_output=True, text=True)
        self.translate_s = time.perf_counter() - start
        assert done.returncode == 0 and (work / "output.sas").exists(), done.stdout[-2000:]
        self.sas_bytes = (work / "output.sas").stat().st_size
        self.binary = str(fast_downward.downward_dir() / "builds" / "release" / "bin" / "downward")
        self.config, self.refused = None, []
        for name in ("optimal", BLIND):  # the product's order: LM-cut, then blind A* if refused
            self.args = search_args(search_config(name))
            code, _, _, _ = self.once()
            if code == 0:
                self.config = name
                break
            self.refused.append(f"{name}: exit {code}")
        assert self.config is not None, self.refused
        self.cost = next((int(ln.split()[3]) for ln in reversed((work / "sas_plan").read_text().splitlines())
                          if ln.startswith("; cost = ")), None)

    def command(self) -> list[str]:
        return [self.binary, *self.args, "--internal-plan-file", "sas_plan"]

    def once(self) -> tuple[int, float, float, str]:
        """(exit code, wall s, CPU s, log) of one search."""
        with open(self.work / "output.sas", "rb") as src, tempfile.TemporaryFile("w+") as log:
            start = time.perf_counter()
            proc = subprocess.Popen(self.command(), cwd=self.work, stdin=src, stdout=log, stderr=subprocess.STDOUT)
            _, status, usage = os.wait4(proc.pid, 0)
            wall = time.perf_counter() - start
            log.seek(0)
            return os.waitstatus_to_exitcode(status), wall, usage.ru_utime + usage.ru_stime, log.read()

    def timed(self) -> tuple[float, float, None]:
        code, wall, cpu, log = self.once()
        assert code == 0, log[-2000:]
        return wall, cpu, None

    def peak_kib(self) -> int | None:
        if not Path("/usr/bin/time").exists():
            return None
        with open(self.work / "output.sas", "rb") as src:
            done = subprocess.run(["/usr/bin/time", "-f", "%M", *self.command()], cwd=self.work, stdin=src,
                                  capture_output=True, text=True)
        return int(done.stderr.strip().splitlines()[-1])


def profile(fn, top: int = 30) -> list[str]:
    prof = cProfile.Profile()
    prof.enable()
    fn()
    prof.disable()
    out = io.StringIO()
    pstats.Stats(prof, stream=out).sort_stats("cumulative").print_stats(top)
    return [ln.rstrip().replace(str(ROOT) + "/", "") for ln in out.getvalue().splitlines() if ln.strip()]


def lookup(planner, case: dict):
    """The same query again: the median of 20 lookups (of 3 when one takes over 50 ms)."""
    looks = [measure(lambda: replan(planner, case))]
    looks += [measure(lambda: replan(planner, case)) for _ in range(19 if looks[0][0] < 0.05 else 2)]
    return statistics.median(x[0] for x in looks), statistics.median(x[1] for x in looks), looks[-1][2]


def fresh_planners(case: dict, do_up: bool) -> dict:
    from antifragile_pddl.planning.solve import Route

    fresh = [("c_shipped", Route.DRIVER, "optimal"), ("c_1call", Route.DRIVER, BLIND)]
    if do_up:
        fresh = [("b_shipped", Route.UP, "optimal"), ("b_1call", Route.UP, BLIND)] + fresh
    return {key: new_planner(case, route, config) for key, route, config in fresh}


def bench_case(case: dict, reps: int, do_up: bool, work: Path) -> dict:
    """Rows 1 and 2 for one case."""
    from antifragile_pddl.planning.solve import Route

    name = case["name"]
    out: dict = {"case": name, **case["info"]}
    auto = new_planner(case, Route.AUTO)  # its first replan pays the grounding
    wall, cpu, p = measure(lambda: replan(auto, case))
    gt = internals.grounding(auto, case["knowledge"])
    out["a_first_replan"] = {"wall": wall, "cpu": cpu, **planned_info(p)}
    out["grounding_s_in_first_replan"] = gt.seconds if gt else None
    out["envelope_sas"] = ({"variables": len(gt.sas.variables), "operators": len(gt.sas.operators),
                            "axiom_rules": len(gt.sas.rules)} if gt else None)
    faults0 = len(auto.faults)
    planners = fresh_planners(case, do_up)
    alone = SearchAlone(case, work / name / "d")
    out["d_config"], out["d_refused"] = alone.config, alone.refused
    out["d_translate_once_s"], out["d_sas_bytes"], out["d_cost"] = alone.translate_s, alone.sas_bytes, alone.cost
    variants = {"a": lambda: measure(lambda: (internals.forget_answers(auto), replan(auto, case))[1])}
    variants.update({k: (lambda pl: lambda: measure(lambda: replan(pl, case)))(pl) for k, pl in planners.items()})
    variants.update(d=alone.timed, lookup=lambda: lookup(auto, case))
    samples, last = interleaved(variants, reps, lambda rep, walls: print(
        f"   {name} {'rep ' + str(rep) if rep else 'warm-up'}/{reps}: "
        + " ".join(f"{k}={v:.4f}" for k, v in walls.items()), flush=True))
    out["faults_during_reps"] = auto.faults[faults0:]
    out["samples"], out["median_wall"], out["median_cpu"] = samples, medians(samples, "wall"), medians(samples, "cpu")
    out["planned"] = {k: planned_info(v) for k, v in last.items() if k != "d"}
    out["costs"] = {k: v["cost"] for k, v in out["planned"].items() if k != "lookup"}
    out["same_cost"] = len(set(out["costs"].values())) == 1
    for kind in ("wall", "cpu"):
        m = out[f"median_{kind}"]
        out[f"ratios_{kind}"] = {f"{k}/a": ratio(m[k], m["a"]) for k in m if k not in ("a", "lookup")}
    wall, cpu, p = measure(lambda: replan(new_planner(case, Route.AUTO), case))  # what a later game's first replan pays
    out["a_new_planner_memoised_grounding"] = {"wall": wall, "cpu": cpu, **planned_info(p)}
    out["profile_new_planner"] = profile(lambda: replan(new_planner(case, Route.AUTO), case))
    out["memory"] = {"a": memory_of(lambda: variants["a"]()), "lookup": memory_of(lambda: replan(auto, case)),
                     **{k: memory_of(variants[k], python_heap=False) for k in planners},
                     "d": {"gnu_time_max_rss_kib": alone.peak_kib()}}
    out["profile_a"] = profile(variants["a"])
    n_look = max(1, min(200, int(0.5 / max(out["median_wall"]["lookup"], 1e-6))))  # about half a second
    out["profile_lookup"] = [f"{n_look} lookups"] + profile(lambda: [replan(auto, case) for _ in range(n_look)])
    return out


def measure_all(run) -> None:
    args, result = run.args, run.result
    sizes = [s.strip() for s in args.sizes.split(",") if s.strip()]
    result.update(reps=args.reps, sizes=sizes, skip_up_above=args.skip_up_above, seed=args.seed, replan=[])
    with tempfile.TemporaryDirectory(prefix="afplan-bench-replan-") as tmp:
        for name in sizes:
            case = build_case(name, args.seed)
            print(f"== {name}: {case['info']}", flush=True)
            do_up = case["info"]["cells"] <= args.skip_up_above
            load = os.getloadavg()
            row = recorded(name, lambda: bench_case(case, args.reps, do_up, Path(tmp)))
            row["load_average"] = [load, os.getloadavg()]
            if not do_up and "error" not in row:
                row["b_skipped"] = f"more than --skip-up-above {args.skip_up_above} cells"
            result["replan"].append(row)
            run.checkpoint()
    result["verdicts"] = verdicts(result)


def verdicts(r: dict) -> list[dict]:
    """Each target: what was measured, met or not, on wall time and on CPU time."""
    out: list[dict] = []

    def add(target, wall, met_wall, cpu=None, met_cpu=None):
        out.append({"target": target, "wall": wall, "met_wall": met_wall, "cpu": cpu, "met_cpu": met_cpu})

    rows = {x["case"]: x for x in r["replan"] if "error" not in x}
    targets = ((CASE, "c_1call/a", "case: replan >= 20x faster than a fresh driver call", 20.0),
               (CASE, "b_1call/a", "case: replan >= 40x faster than a fresh UP call", 40.0),
               ("40x40", "c_1call/a", "40x40: replan >= 5x faster than a fresh driver call", 5.0))
    for case, key, label, target in targets:
        if case in rows:
            v, vc = rows[case]["ratios_wall"].get(key), rows[case]["ratios_cpu"].get(key)
            shipped = rows[case]["ratios_wall"].get(key.replace("1call", "shipped"))
            add(label, "not measured" if v is None else f"{v:.1f}x (as shipped, 2 calls: {fmt(shipped, '.1f')}x)",
                None if v is None else v >= target, None if vc is None else f"{vc:.1f}x",
                None if vc is None else vc >= target)
    if CASE in rows:
        m, mc = rows[CASE]["median_wall"], rows[CASE]["median_cpu"]
        add("case: replan no slower than the search component alone",
            f"a {m['a'] * 1e3:.1f} ms vs d {m['d'] * 1e3:.1f} ms", m["a"] <= m["d"],
            f"a {mc['a'] * 1e3:.1f} ms vs d {mc['d'] * 1e3:.1f} ms", mc["a"] <= mc["d"])
    if rows:
        key = CASE if CASE in rows else next(iter(rows))
        look, look_c = rows[key]["median_wall"]["lookup"], rows[key]["median_cpu"]["lookup"]
        worst = max(x["median_wall"]["lookup"] for x in rows.values())
        add("contingency lookup < 1 ms", f"{key} {look * 1e3:.3f} ms (largest of all cases {worst * 1e3:.3f} ms)",
            look < 0.001, f"{look_c * 1e3:.3f} ms", look_c < 0.001)
    return out


def replan_row(x: dict) -> list:
    m, q, qc = x["median_wall"], x["ratios_wall"], x["ratios_cpu"]
    b = f"{fmt(m.get('b_shipped'), '.2f')} / {fmt(m.get('b_1call'), '.2f')}" if "b_1call" in m else "skipped"
    bq = f"{fmt(q.get('b_shipped/a'), '.0f')} / {fmt(q.get('b_1call/a'), '.0f')}" if "b_1call/a" in q else "skipped"
    return [x["case"], x["cells"], fmt(x["grounding_s_in_first_replan"], ".2f"), fmt(m["a"], ".1f", 1e3),
            x["planned"]["a"]["engine"], b, f"{fmt(m['c_shipped'], '.2f')} / {fmt(m['c_1call'], '.2f')}",
            f"{fmt(m['d'], '.1f', 1e3)} ({x['d_config']})", f"{fmt(q['c_shipped/a'], '.1f')} / "
            f"{fmt(q['c_1call/a'], '.1f')}", bq, fmt(q["d/a"], ".2f"), fmt(x["median_cpu"]["a"], ".1f", 1e3),
            f"{fmt(qc.get('c_1call/a'), '.1f')}, {fmt(qc.get('b_1call/a'), '.1f')}, {fmt(qc.get('d/a'), '.2f')}",
            x["same_cost"]]


def report(r: dict) -> None:
    rows = [x for x in r["replan"] if "error" not in x]
    print(f"\nafplan replanning benchmark -- {described(r['machine'])}; load {r['load_average_before'][0]:.2f} -> "
          f"{r['load_average_after'][0]:.2f}; medians of {r['reps']} interleaved reps after a warm-up; "
          f"no fresh UP call above {r['skip_up_above']} cells\n")
    for x in r["replan"]:
        if "error" in x:
            print(f"{x['case']}: error: {x['error'][:300]}")
    print("1. Replan after a hazard (optimal config, robust, every action visible), wall; ratios of medians\n")
    print(markdown(["case", "cells", "grounding (s)", "(a) fast path (ms)", "engine of (a)",
                    "(b) fresh UP, shipped / 1 call (s)", "(c) fresh driver, shipped / 1 call (s)",
                    "(d) search alone (ms)", "(c)/(a)", "(b)/(a)", "(d)/(a)", "(a) CPU (ms)",
                    "CPU ratios (c)/(a), (b)/(a), (d)/(a), 1 call", "same cost"], [replan_row(x) for x in rows]))
    print("\n   ratios are shipped / 1 call.  (a) first replan incl. grounding; (a) of a new Planner whose grounding")
    print("   the process has memoised; faults the fast path recorded:")
    for x in rows:
        f, n, faults = x["a_first_replan"], x["a_new_planner_memoised_grounding"], x["faults_during_reps"]
        print(f"   {x['case']} (load {x['load_average'][0][0]:.1f} -> {x['load_average'][1][0]:.1f}): first "
              f"{f['wall']:.2f} s; new Planner {n['wall'] * 1e3:.1f} ms; envelope SAS {x['envelope_sas']}; "
              f"faults per rep: {len(faults) // max(1, r['reps'] + 1)} {sorted(set(faults))[:2] if faults else ''}")
    print("\n2. Contingency lookup (the same query again, route 'cache')\n")
    print(markdown(["case", "lookup (ms)", "route", "CPU (ms)", "tracemalloc peak (KiB)"],
                   [[x["case"], f"{x['median_wall']['lookup'] * 1e3:.3f}", x["planned"]["lookup"]["route"],
                     f"{x['median_cpu']['lookup'] * 1e3:.3f}", x["memory"]["lookup"].get("tracemalloc_peak_kib")]
                    for x in rows]))
    print("\n   peak memory of one replan, MiB: (a) tracemalloc peak / process peak RSS during the call; (b), (c) the")
    print("   largest descendant's VmHWM; (d) GNU time max RSS of the search binary\n")
    print(markdown(["case", "(a) tracemalloc", "(a) process RSS", "(a) largest child", "(b) UP 1 call",
                    "(c) driver 1 call", "(d) search"], [memory_row(x["case"], x["memory"]) for x in rows]))
    print("\nTargets\n")
    yes = lambda met: "-" if met is None else ("PASS" if met else "MISS")  # noqa: E731
    print(markdown(["target", "wall", "", "CPU of the process tree", ""],
                   [[v["target"], v["wall"] or "-", yes(v["met_wall"]), v["cpu"] or "-", yes(v["met_cpu"])]
                    for v in r["verdicts"]]))


def memory_row(case: str, mm: dict) -> list:
    tm = mm["a"].get("tracemalloc_peak_kib")
    return [case, "-" if tm is None else f"{tm / 1024:.2f}", mib(mm["a"].get("self_peak_rss_kib")),
            mib(mm["a"].get("largest_child_hwm_kib")),
            mib(mm["b_1call"].get("largest_child_hwm_kib")) if "b_1call" in mm else "skipped",
            mib(mm["c_1call"].get("largest_child_hwm_kib")), mib(mm["d"].get("gnu_time_max_rss_kib"))]


BENCHMARK = Benchmark("replan", __doc__, measure_all, report, options, quick={"reps": 1, "sizes": "case,5x6"})

if __name__ == "__main__":
    sys.exit(run(BENCHMARK, __file__))
