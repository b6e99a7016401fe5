#!/usr/bin/env python3
"""Case-study episodes (``run_game``): the default route against ``--route up``, and episodes
per second in one process against a pool of two.

Not a timed test.  Each rep starts fresh processes (toolkit/workers.py): one plays
``--auto-episodes`` episodes with the default route (auto: ground once, search many
times), one ``--up-episodes`` with every plan a fresh unified-planning call; the first
episode of a process pays the imports and the translation, the later ones what a process
keeps between games.  Then, in one more process warmed by an episode, ``--episodes``
episodes a rep in a loop and on a multiprocessing Pool of 2, interleaved.  Wall and CPU
seconds of the process tree; reports the ratios up / auto (first and later episodes; the
target >= 100x) and pool / loop, and the aim of under 0.25 s of CPU an episode.

    .venv/bin/python bench/episodes.py [--reps 5] [--episodes 20]
"""

from __future__ import annotations

import multiprocessing
import sys
import time

from toolkit.cli import Benchmark, run
from toolkit.machine import described
from toolkit.paths import ROBOT_DOMAIN
from toolkit.proc import measure, status_kib
from toolkit.report import markdown
from toolkit.stats import summary
from toolkit.workers import run_worker

ROUTES = ("auto", "up")


def options(parser) -> None:
    parser.add_argument("--reps", type=int, default=5)
    parser.add_argument("--auto-episodes", type=int, default=4, help="episodes of a process, default route")
    parser.add_argument("--up-episodes", type=int, default=2, help="episodes of a process, --route up (0: none)")
    parser.add_argument("--episodes", type=int, default=20, help="episodes per rep for the episodes/s row")


def scenario():
    from antifragile_pddl.agent.game import load

    return load(str(ROBOT_DOMAIN), None)


def episode(sc, route: str, seed=None):
    from antifragile_pddl.agent import designs
    from antifragile_pddl.agent.game import options_for, run_game
    from antifragile_pddl.planning.solve import PlanRequest, Route

    return run_game(sc, options_for(sc, designs.ANTIFRAGILE), PlanRequest(config="optimal", route=Route(route)),
                    seed=seed)


def episodes(route: str, n: str) -> dict:
    """Worker: ``n`` episodes in this fresh process; the first pays the one-time costs."""
    t0 = time.perf_counter()
    sc = scenario()
    load_s = time.perf_counter() - t0
    runs = []
    for _ in range(int(n)):
        wall, cpu, r = measure(lambda: episode(sc, route))
        routes: dict[str, int] = {}
        for e in r.trace.events:
            if e.get("type") == "plan":
                routes[e.get("route", "")] = routes.get(e.get("route", ""), 0) + 1
        runs.append({"wall": wall, "cpu": cpu, "achieved": r.all_achieved, "stopped": r.stopped,
                     "plan_routes": routes, "elapsed_s": r.elapsed_s})
    return {"load_s": load_s, "runs": runs, "vmhwm_kib": status_kib("self", "VmHWM")}


class Warm:
    """A process's case study, warmed by one episode (its grounding paid)."""

    scenario = None

    @classmethod
    def init(cls) -> None:
        cls.scenario = scenario()
        episode(cls.scenario, "auto", 0)

    @classmethod
    def achieved(cls, seed: int) -> bool:
        return episode(cls.scenario, "auto", seed).all_achieved


def rate(n: str, reps: str) -> dict:
    """Worker: episodes per second, a loop in this process vs a Pool of 2, interleaved rep by rep."""
    n, reps = int(n), int(reps)
    Warm.init()  # this process warm too (the pool's children fork from it)
    pool = multiprocessing.get_context("fork").Pool(2, initializer=Warm.init)
    pool.map(Warm.achieved, [0, 0], chunksize=1)
    single, double, achieved = [], [], []
    try:
        for rep in range(reps):
            seeds = [1000 * rep + i for i in range(1, n + 1)]
            start = time.perf_counter()
            achieved += [Warm.achieved(s) for s in seeds]
            single.append(n / (time.perf_counter() - start))
            start = time.perf_counter()
            achieved += pool.map(Warm.achieved, seeds, chunksize=1)
            double.append(n / (time.perf_counter() - start))
    finally:
        pool.close()
        pool.join()
    return {"episodes_per_rep": n, "single_eps": single, "pool2_eps": double, "all_achieved": all(achieved)}


def measure_all(run) -> None:
    args, out = run.args, run.result
    counts = {"auto": args.auto_episodes, "up": args.up_episodes}
    workers = {route: [] for route in ROUTES}
    for rep in range(args.reps):
        for route in (r for r in ROUTES if counts[r]):
            r = run_worker(__file__, ["episodes", route, str(counts[route])])
            workers[route].append(r)
            print(f"   episode {route} rep {rep + 1}/{args.reps}: " + (r["error"][:300] if "error" in r else " ".join(
                f"{x['wall']:.3f}s/{x['cpu']:.3f}cpu" for x in r["runs"])), flush=True)
    out.update(reps=args.reps, auto_episodes_per_process=counts["auto"], up_episodes_per_process=counts["up"],
               workers=workers)
    ok = {route: [w for w in ws if "error" not in w] for route, ws in workers.items()}
    for route, ws in ok.items():
        for which, runs in (("first", [w["runs"][:1] for w in ws]), ("later", [w["runs"][1:] for w in ws])):
            for kind in ("wall", "cpu"):
                xs = [x[kind] for rs in runs for x in rs]
                if xs:
                    out[f"{route}_{which}_{kind}"] = summary(xs)
    out["all_achieved"] = all(x["achieved"] for ws in ok.values() for w in ws for x in w["runs"])
    out["plan_routes"] = {route: [w["runs"][-1]["plan_routes"] for w in ws][:1] for route, ws in ok.items()}
    run.checkpoint()
    out["rate"] = run_worker(__file__, ["rate", str(args.episodes), str(args.reps)])
    if "error" not in out["rate"]:
        out["single_eps"], out["pool2_eps"] = summary(out["rate"]["single_eps"]), summary(out["rate"]["pool2_eps"])
        out["pool2_over_single"] = out["pool2_eps"]["median"] / out["single_eps"]["median"]
    out["verdicts"] = verdicts(out)


def verdicts(ep: dict) -> list[dict]:
    out = []
    for which in ("first", "later"):
        a, u = ep.get(f"auto_{which}_wall"), ep.get(f"up_{which}_wall")
        ac, uc = ep.get(f"auto_{which}_cpu"), ep.get(f"up_{which}_cpu")
        if a and u:
            r, rc = u["median"] / a["median"], uc["median"] / ac["median"]
            out.append({"target": f"episode >= 100x faster than --route up ({which} episode of a process)",
                        "wall": f"{r:.0f}x ({a['median']:.3f} s vs {u['median']:.2f} s)", "met_wall": r >= 100,
                        "cpu": f"{rc:.0f}x ({ac['median']:.3f} s vs {uc['median']:.2f} s)", "met_cpu": rc >= 100})
        if ac:
            out.append({"target": f"episode < 0.25 s CPU, aim ({which} episode of a process)", "wall": "",
                        "met_wall": None, "cpu": f"{ac['median']:.3f} s", "met_cpu": ac["median"] < 0.25})
    return out


def report(r: dict) -> None:
    print(f"\nafplan episode benchmark -- {described(r['machine'])}; each episode measured in a fresh process\n")
    rows = [[f"{'default route (auto)' if route == 'auto' else '--route up'}, {which} in its process",
             f"{r[f'{route}_{which}_wall']['median']:.3f}", f"{r[f'{route}_{which}_cpu']['median']:.3f}"]
            for route in ROUTES for which in ("first", "later") if f"{route}_{which}_wall" in r]
    if "single_eps" in r:
        rows += [["episodes/s, one process", f"{r['single_eps']['median']:.2f}", ""],
                 ["episodes/s, Pool of 2", f"{r['pool2_eps']['median']:.2f} (x{r['pool2_over_single']:.2f})", ""]]
    elif "error" in r["rate"]:
        rows.append(["episodes/s", f"error: {r['rate']['error'][:200]}", ""])
    print(markdown(["episode", "wall (s)", "CPU of the tree (s)"], rows))
    yes = lambda met: "-" if met is None else ("PASS" if met else "MISS")  # noqa: E731
    print("\nTargets\n")
    print(markdown(["target", "wall", "", "CPU of the process tree", ""],
                   [[v["target"], v["wall"] or "-", yes(v["met_wall"]), v["cpu"], yes(v["met_cpu"])]
                    for v in r["verdicts"]]))
    print(f"\nall achieved: {r['all_achieved']}")


BENCHMARK = Benchmark("episodes", __doc__, measure_all, report, options,
                      quick={"reps": 1, "auto_episodes": 2, "up_episodes": 0, "episodes": 2},
                      workers={"episodes": episodes, "rate": rate})

if __name__ == "__main__":
    sys.exit(run(BENCHMARK, __file__))
