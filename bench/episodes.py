#!/usr/bin/env python3
"""Case-study episodes (``run_game``): the default route, its translation cache cold and warm,
against ``--route up``, and episodes per second in one process against a pool of two.

Not a timed test.  Each rep starts fresh processes (toolkit/workers.py), interleaved: one
plays ``--auto-episodes`` episodes with the default route (auto: ground once, search many
times) and an empty translation cache (``cold``: the first episode runs Fast Downward's
translator and keeps its output, planning/translations.py); one the same with the cache the
cold process left (``warm``: what a second ``afplan run`` of the same files does); one
``--up-episodes`` with every plan a fresh unified-planning call.  The first episode of a
process pays the imports (those the scenario's loading does not) and the translation, or
its reading back; the later ones what a process keeps between the games it plays (one
``GameMemos``, as a batch worker's).  Each process reports whether its first episode
translated (its cache entry written) or read the entry back.  Then, in one more process
warmed by an episode, ``--episodes`` episodes a rep in a loop and on a multiprocessing Pool
of 2, interleaved; every process with a bytecode cache, as an installed afplan has
(``toolkit.workers.installed_env``, a warm-up process fills it).  Wall and CPU seconds of
the process tree; reports the ratios up / auto
(first episode cold and warm, later episodes; the target: warm >= 100x) and pool / loop,
and the aim of under 0.25 s of CPU an episode.  ``--profile``: the warm first episode once
more, under cProfile, its top functions.

    .venv/bin/python bench/episodes.py [--reps 5] [--episodes 20] [--profile]
"""

from __future__ import annotations

import multiprocessing
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

from toolkit.cli import Benchmark, run
from toolkit.machine import described
from toolkit.paths import ROBOT_DOMAIN
from toolkit.proc import measure, status_kib
from toolkit.report import markdown
from toolkit.stats import summary
from toolkit.workers import run_worker

MODES = ("cold", "warm", "up")  # the default route with an empty and a filled translation cache; --route up
ROUTE = {"cold": "auto", "warm": "auto", "up": "up"}
NAMES = {"cold": "default route (auto), cold cache", "warm": "default route (auto), warm cache",
         "up": "--route up"}
CACHE_ENV, NO_CACHE_ENV = "AFPLAN_CACHE", "AFPLAN_NO_CACHE"  # planning/translations.py


def options(parser) -> None:
    parser.add_argument("--reps", type=int, default=5)
    parser.add_argument("--auto-episodes", type=int, default=4, help="episodes of a process, default route")
    parser.add_argument("--up-episodes", type=int, default=2, help="episodes of a process, --route up (0: none)")
    parser.add_argument("--episodes", type=int, default=20, help="episodes per rep for the episodes/s row")
    parser.add_argument("--profile", action="store_true", help="profile a warm first episode (cProfile)")


def scenario():
    from antifragile_pddl.agent.game import load

    return load(str(ROBOT_DOMAIN), None)


def episode(sc, route: str, seed=None, memos=None):
    from antifragile_pddl.agent import designs
    from antifragile_pddl.agent.game import options_for, run_game
    from antifragile_pddl.planning.solve import PlanRequest, Route

    return run_game(sc, options_for(sc, designs.ANTIFRAGILE), PlanRequest(config="optimal", route=Route(route)),
                    seed=seed, memos=memos)


def _entries(folder: Path) -> set:
    """The cache's entries as (name, inode, mtime): a translation kept replaces one."""
    found = set()
    for p in folder.rglob("*.sas"):
        st = p.stat()
        found.add((p.name, st.st_ino, st.st_mtime_ns))
    return found


def _use_cache(folder: str) -> Path | None:
    """This process's translation cache: ``folder`` (``-``: none)."""
    if folder == "-":
        os.environ[NO_CACHE_ENV] = "1"
        return None
    os.environ.pop(NO_CACHE_ENV, None)
    os.environ[CACHE_ENV] = folder
    return Path(folder)


def episodes(route: str, n: str, cache: str = "-") -> dict:
    """Worker: ``n`` episodes in this fresh process (one GameMemos); the first pays the
    one-time costs.  ``cache``: the translation cache's folder (``-``: none)."""
    from antifragile_pddl.agent.planner import GameMemos

    folder = _use_cache(cache)
    t0 = time.perf_counter()
    sc = scenario()
    load_s = time.perf_counter() - t0
    memos = GameMemos()
    runs = []
    for _ in range(int(n)):
        before = set() if folder is None else _entries(folder)
        wall, cpu, r = measure(lambda: episode(sc, route, memos=memos))
        routes: dict[str, int] = {}
        for e in r.trace.events:
            if e.get("type") == "plan":
                routes[e.get("route", "")] = routes.get(e.get("route", ""), 0) + 1
        runs.append({"wall": wall, "cpu": cpu, "achieved": r.all_achieved, "stopped": r.stopped,
                     "plan_routes": routes, "elapsed_s": r.elapsed_s,
                     "cache_written": None if folder is None else _entries(folder) != before})
    return {"load_s": load_s, "runs": runs, "vmhwm_kib": status_kib("self", "VmHWM")}


def profile(cache: str, top: str) -> dict:
    """Worker: a warm first episode under cProfile (the cache at ``cache`` filled): the
    ``top`` functions by their own time and by cumulative time."""
    import cProfile
    import pstats

    _use_cache(cache)
    sc = scenario()
    prof = cProfile.Profile()
    wall, cpu, r = measure(lambda: prof.runcall(episode, sc, "auto"))
    stats = pstats.Stats(prof).stats  # type: ignore[attr-defined]
    rows = [{"function": f"{Path(f).name}:{line}({name})", "calls": nc, "own_s": tt, "cumulative_s": ct}
            for (f, line, name), (cc, nc, tt, ct, _) in stats.items()]
    pick = lambda key: sorted(rows, key=lambda x: -x[key])[:int(top)]  # noqa: E731
    return {"wall": wall, "cpu": cpu, "achieved": r.all_achieved, "own": pick("own_s"),
            "cumulative": pick("cumulative_s")}


class Warm:
    """A process's case study, warmed by one episode (its grounding paid, kept in its memos)."""

    scenario = None
    memos = None

    @classmethod
    def init(cls) -> None:
        from antifragile_pddl.agent.planner import GameMemos

        cls.scenario, cls.memos = scenario(), GameMemos()
        episode(cls.scenario, "auto", 0, cls.memos)

    @classmethod
    def achieved(cls, seed: int) -> bool:
        return episode(cls.scenario, "auto", seed, cls.memos).all_achieved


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
    counts = {"cold": args.auto_episodes, "warm": args.auto_episodes, "up": args.up_episodes}
    workers: dict[str, list] = {mode: [] for mode in MODES}
    with tempfile.TemporaryDirectory(prefix="afplan-bench-episodes-") as tmp:
        # a warm-up process, not recorded: it fills the bytecode cache an installed afplan has
        run_worker(__file__, ["episodes", "auto", "1", str(Path(tmp) / "warm-up")], installed=True)
        for rep in range(args.reps):
            cache = Path(tmp) / f"cache-{rep}"  # empty for the cold process, what it kept for the warm one
            for mode in (m for m in MODES if counts[m]):
                where = "-" if mode == "up" else str(cache)
                r = run_worker(__file__, ["episodes", ROUTE[mode], str(counts[mode]), where], installed=True)
                workers[mode].append(r)
                print(f"   episode {mode} rep {rep + 1}/{args.reps}: " + (r["error"][:300] if "error" in r else " ".join(
                    f"{x['wall']:.3f}s/{x['cpu']:.3f}cpu" for x in r["runs"])), flush=True)
            if args.profile and rep == args.reps - 1:
                out["profile"] = run_worker(__file__, ["profile", str(cache), "15"], installed=True)
            shutil.rmtree(cache, ignore_errors=True)
    out.update(reps=args.reps, auto_episodes_per_process=counts["cold"], up_episodes_per_process=counts["up"],
               workers=workers)
    ok = {mode: [w for w in ws if "error" not in w] for mode, ws in workers.items()}
    for mode, ws in ok.items():
        for which, runs in (("first", [w["runs"][:1] for w in ws]), ("later", [w["runs"][1:] for w in ws])):
            for kind in ("wall", "cpu"):
                xs = [x[kind] for rs in runs for x in rs]
                if xs:
                    out[f"{mode}_{which}_{kind}"] = summary(xs)
    # the cold first episodes translated and kept it, the warm ones read it back, the later ones neither
    out["cache_as_expected"] = all(
        [x["cache_written"] for x in w["runs"]] == [mode == "cold"] + [False] * (len(w["runs"]) - 1)
        for mode in ("cold", "warm") for w in ok[mode])
    out["all_achieved"] = all(x["achieved"] for ws in ok.values() for w in ws for x in w["runs"])
    out["plan_routes"] = {mode: [w["runs"][-1]["plan_routes"] for w in ws][:1] for mode, ws in ok.items()}
    run.checkpoint()
    out["rate"] = run_worker(__file__, ["rate", str(args.episodes), str(args.reps)])
    if "error" not in out["rate"]:
        out["single_eps"], out["pool2_eps"] = summary(out["rate"]["single_eps"]), summary(out["rate"]["pool2_eps"])
        out["pool2_over_single"] = out["pool2_eps"]["median"] / out["single_eps"]["median"]
    out["verdicts"] = verdicts(out)


def verdicts(ep: dict) -> list[dict]:
    out = []
    for mode, which in (("warm", "first"), ("cold", "first"), ("warm", "later")):
        a, u = ep.get(f"{mode}_{which}_wall"), ep.get(f"up_{which}_wall")
        ac, uc = ep.get(f"{mode}_{which}_cpu"), ep.get(f"up_{which}_cpu")
        what = f"{which} episode of a process" + (f", {mode} cache" if which == "first" else "")
        if a and u:
            r, rc = u["median"] / a["median"], uc["median"] / ac["median"]
            out.append({"target": f"episode >= 100x faster than --route up ({what})",
                        "wall": f"{r:.0f}x ({a['median']:.3f} s vs {u['median']:.2f} s)", "met_wall": r >= 100,
                        "cpu": f"{rc:.0f}x ({ac['median']:.3f} s vs {uc['median']:.2f} s)", "met_cpu": rc >= 100})
        if ac:
            out.append({"target": f"episode < 0.25 s CPU, aim ({what})", "wall": "",
                        "met_wall": None, "cpu": f"{ac['median']:.3f} s", "met_cpu": ac["median"] < 0.25})
    return out


def report(r: dict) -> None:
    print(f"\nafplan episode benchmark -- {described(r['machine'])}; each episode measured in a fresh process\n")
    rows = [[f"{NAMES[mode]}, {which} in its process", f"{r[f'{mode}_{which}_wall']['median']:.3f}",
             f"{r[f'{mode}_{which}_cpu']['median']:.3f}"]
            for mode in MODES for which in ("first", "later") if f"{mode}_{which}_wall" in r]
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
    print(f"\nall achieved: {r['all_achieved']}; the cold processes translated, the warm ones read the "
          f"translation back: {r.get('cache_as_expected')}")
    prof = r.get("profile")
    if prof and "error" not in prof:
        print(f"\nA warm first episode under cProfile ({prof['wall']:.3f} s wall, {prof['cpu']:.3f} s CPU "
              "with the profiler's overhead)\n")
        for key, title in (("own", "own time"), ("cumulative", "cumulative time")):
            print(markdown([f"function (by {title})", "calls", "own (s)", "cumulative (s)"],
                           [[x["function"], x["calls"], f"{x['own_s']:.3f}", f"{x['cumulative_s']:.3f}"]
                            for x in prof[key]]))
            print()


BENCHMARK = Benchmark("episodes", __doc__, measure_all, report, options,
                      quick={"reps": 1, "auto_episodes": 2, "up_episodes": 0, "episodes": 2},
                      workers={"episodes": episodes, "rate": rate, "profile": profile})

if __name__ == "__main__":
    sys.exit(run(BENCHMARK, __file__))
