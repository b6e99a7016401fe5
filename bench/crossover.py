#!/usr/bin/env python3
"""The crossover: one grounded query searched in process against Fast Downward's search binary.

Not a timed test.  The Planner's fast path searches small tasks in process and sends tasks
of more than ``grounded.IN_PROCESS_MAX_OPERATORS`` operators (or queries past
``IN_PROCESS_BUDGET`` expanded states) to the search binary on the stored translation
rewritten for the query.  On the replan of toolkit/hazard_case.py (the case study and grids
of the experiments' world generator), the same query put to the grounded task both ways,
those limits forced: for the robust replan (the hazards to avoid are guards; the binary
runs astar(blind())) and for the plain one (no hazards; the binary runs astar(lmcut())).
Medians of ``--reps`` interleaved reps after a warm-up (whose in-process time, building the
successor generator, is reported apart); reports the ratio binary / in process.

    .venv/bin/python bench/crossover.py [--sizes case,5x6,10x10,20x20,40x40] [--reps 5]
"""

from __future__ import annotations

import sys

from toolkit import internals
from toolkit.cli import Benchmark, recorded, run
from toolkit.hazard_case import CASE, build_case, new_planner, replan
from toolkit.machine import described
from toolkit.proc import measure
from toolkit.report import fmt, markdown
from toolkit.stats import interleaved, medians, ratio

SIZES = [CASE, "5x6", "10x10", "20x20", "40x40"]
ALL = 10 ** 9


def options(parser) -> None:
    parser.add_argument("--reps", type=int, default=5)
    parser.add_argument("--sizes", default=",".join(SIZES), help=f"comma-separated, of {','.join(SIZES)} or WxH")
    parser.add_argument("--seed", type=int, default=1, help="the grids' world seed")


def solved(gt, q, cfg, limits: tuple[int, int]):
    """One search of ``q``, the in-process limits set to ``limits`` for it."""
    saved = internals.set_in_process_limits(*limits)
    try:
        return measure(lambda: gt.solve(q, cfg))
    finally:
        internals.set_in_process_limits(*saved)


def query_row(gt, q, config: str, reps: int) -> dict:
    from antifragile_pddl.planning import grounded
    from antifragile_pddl.planning.results import search_config

    cfg = search_config(config)
    res: dict = {"binary_config": config, "guards": len(q.avoid),
                 "enabled_operators": sum(1 for o in gt.sas.operators if o.schema in q.schemas)}
    forced = {"binary": (0, grounded.IN_PROCESS_BUDGET), "in_process": (ALL, ALL)}  # (max operators, budget)
    variants = {f: (lambda lim: lambda: solved(gt, q, cfg, lim))(limits) for f, limits in forced.items()}
    first: dict = {}
    samples, last = interleaved(variants, reps, lambda rep, walls: first.update(walls) if rep == 0 else None)
    res["in_process_first_s"] = first["in_process"]  # the warm-up: builds the successor generator once
    for f, r in last.items():
        if r is None:
            res[f"{f}_error"] = "solve answered None"
            continue
        res[f"{f}_engine"], res[f"{f}_status"] = r.engine, r.status.value
        res[f"{f}_plan_length"] = len(r.plan.steps) if r.plan is not None else None
    res["samples_wall"] = {f: s["wall"] for f, s in samples.items()}
    res["median_wall"] = medians(samples, "wall")
    b, i = res["median_wall"].get("binary"), res["median_wall"].get("in_process")
    res["binary_over_in_process"] = ratio(b, i)
    res["faster"] = None if b is None or i is None else ("in_process" if i < b else "binary")
    return res


def crossover(case: dict, reps: int) -> dict:
    from antifragile_pddl.authoring.compiler import ActionSet
    from antifragile_pddl.planning import grounded
    from antifragile_pddl.planning.solve import Route

    planner = new_planner(case, Route.AUTO)
    replan(planner, case)  # pays the grounding
    k = case["knowledge"]
    gt = internals.grounding(planner, k)
    if gt is None:
        return {"case": case["name"], "error": "no grounding"}
    out: dict = {"case": case["name"], **case["info"], "operators": len(gt.sas.operators),
                 "default_in_process_max_operators": grounded.IN_PROCESS_MAX_OPERATORS,
                 "default_in_process_budget": grounded.IN_PROCESS_BUDGET}
    queries = {"robust": (k.hazards_to_avoid(), "astar(blind())"), "plain": ((), "optimal")}
    for qname, (avoid, config) in queries.items():
        q = internals.query(planner, k, case["state"], case["goal"], ActionSet.VISIBLE, avoid)
        out[qname] = (query_row(gt, q, config, reps) if q is not None else
                      {"error": "the grounded task cannot express this query"})
        print(f"   {case['name']} {qname}: {out[qname].get('median_wall', out[qname].get('error'))}", flush=True)
    return out


def measure_all(run) -> None:
    args = run.args
    sizes = [s.strip() for s in args.sizes.split(",") if s.strip()]
    run.result.update(reps=args.reps, sizes=sizes, seed=args.seed, crossover=[])
    for name in sizes:
        print(f"== {name}", flush=True)
        run.result["crossover"].append(recorded(name, lambda: crossover(build_case(name, args.seed), args.reps)))
        run.checkpoint()


def report(r: dict) -> None:
    print(f"\nafplan crossover benchmark -- {described(r['machine'])}; medians of {r['reps']} interleaved reps\n")
    rows = []
    for x in r["crossover"]:
        for qname in ("robust", "plain"):
            c = x.get(qname) or {"error": x.get("error", "-")}
            if "error" in c:
                rows.append([x["case"], qname, c["error"]] + [""] * 6)
                continue
            md = c["median_wall"]
            rows.append([x["case"], qname, c["enabled_operators"], fmt(md.get("in_process"), ".1f", 1e3),
                         fmt(c.get("in_process_first_s"), ".1f", 1e3), fmt(md.get("binary"), ".1f", 1e3),
                         c["binary_config"], fmt(c["binary_over_in_process"], ".2f"), c["faster"]])
    print(markdown(["case", "query", "enabled operators", "in process (ms)", "its first call (ms)",
                    "search binary (ms)", "binary config", "binary / in process", "faster"], rows))


BENCHMARK = Benchmark("crossover", __doc__, measure_all, report, options, quick={"reps": 1, "sizes": "case,5x6"})

if __name__ == "__main__":
    sys.exit(run(BENCHMARK, __file__))
