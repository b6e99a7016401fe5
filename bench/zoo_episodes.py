#!/usr/bin/env python3
"""Episodes on users' domains, cold and warm: what a batch pays an episode on the zoo.

Not a timed test.  For every zoo scenario (tests/domains/zoo/*/scenario*.toml), the case
study (problems/robot/scenario.toml) and the reference kitchen of issue 23 (kitchen_combo's
robot on a graph of 12 places with 4 cups, generated into a temporary folder:
``kitchen``; with ``--chance``, also the same kitchen whose customers and wet floor are
chance outcomes, ``:probability 0.5``, so that the agent follows resilient routes), a
fresh process plays one cold episode (seed 1: the translation, the grounding, every first
search) and then ``--warm`` warm ones (seeds 2, 3, ...), all through the batch runner's
API -- ``experiments/episode.run_episode`` with one ``EpisodeCaches``, as a batch worker
plays its jobs -- with the antifragile design.  A warm episode is a later episode of the
same scenario in the same process (bench/episodes.py's "later"): the one-time costs paid.

Wall and CPU seconds of the process tree (the machine is shared: CPU is what load does not
inflate).  Reports per scenario the cold episode, the median warm one and its ratio to the
case study's warm median of the same run; the target: a warm episode under 0.5 s (CPU) on
every zoo domain.  ``--profile`` plays as many warm episodes more under cProfile (apart from
the timed ones: it slows what it measures) and prints where their time goes (the functions
of the most cumulative time) for each scenario that misses the target.

    .venv/bin/python bench/zoo_episodes.py                       # every scenario, 5 warm episodes
    .venv/bin/python bench/zoo_episodes.py --only kitchen,two_surfaces --warm 3 --profile
    .venv/bin/python bench/zoo_episodes.py --chance              # + the chance kitchen (minutes)
"""

from __future__ import annotations

import statistics
import sys
import tempfile
import time
from pathlib import Path

from toolkit.cli import Benchmark, run
from toolkit.machine import described
from toolkit.paths import ROOT
from toolkit.proc import measure
from toolkit.report import markdown
from toolkit.workers import run_worker

ZOO = ROOT / "tests" / "domains" / "zoo"
CASE_STUDY = "case-study"
KITCHEN, CHANCE_KITCHEN = "kitchen-12x4", "kitchen-12x4-chance"
TARGET_S = 0.5


def options(parser) -> None:
    parser.add_argument("--warm", type=int, default=5, help="warm episodes per scenario (after one cold)")
    parser.add_argument("--only", help="comma-separated parts of scenario names (e.g. kitchen,two_surfaces)")
    parser.add_argument("--chance", action="store_true",
                        help=f"also {CHANCE_KITCHEN} (resilient routes at the 200,000-state limit: minutes an episode)")
    parser.add_argument("--profile", action="store_true", help="profile the warm episodes of a scenario that misses")
    parser.add_argument("--timeout", type=float, default=1800, help="seconds per scenario's process")


def scenarios(chance: bool) -> dict[str, tuple[str, str]]:
    """name -> (scenario file, domain file): the zoo's, the case study, the reference kitchens
    (``{KITCHEN}`` written on first use)."""
    out = {f"{p.parent.name}/{p.stem}": (str(p), str(p.parent / "domain.pddl"))
           for p in sorted(ZOO.glob("*/scenario*.toml"))}
    out[CASE_STUDY] = (str(ROOT / "problems" / "robot" / "scenario.toml"),
                       str(ROOT / "domains" / "robot" / "domain.pddl"))
    out[KITCHEN] = ("", "")
    if chance:
        out[CHANCE_KITCHEN] = ("", "")
    return out


# ------------------------------------------------------------------ the reference kitchen

TILES = ("fryer", "counter", "sink", "prep", "aisle", "pantry", "hall", "dining", "table1", "table2", "bar", "patio")
LINKS = (("fryer", "counter"), ("counter", "sink"), ("sink", "prep"), ("counter", "aisle"), ("aisle", "pantry"),
         ("aisle", "hall"), ("hall", "dining"), ("dining", "table1"), ("dining", "table2"), ("table2", "bar"),
         ("bar", "patio"))
CUPS = {"cup1": "counter", "cup2": "sink", "cup3": "pantry", "cup4": "prep"}
MISSIONS = (("cup1 to table1", "(on cup1 table1)"), ("cup2 to table2", "(on cup2 table2)"),
            ("cup3 to the bar", "(on cup3 bar)"), ("cup4 to the patio", "(on cup4 patio)"),
            ("back to the sink", "(at sink)"))


def kitchen(folder: Path, chance: bool = False) -> tuple[str, str]:
    """The reference kitchen of issue 23 (12 places, 4 cups) written into ``folder``:
    kitchen_combo's domain (grease, customers bumping a carried cup, a wet tile) on a larger
    graph; with ``chance`` the customers and the wet floor strike as chance outcomes
    (``:probability 0.5``, known to the agent: FOND).  (scenario file, domain file)."""
    folder.mkdir(parents=True, exist_ok=True)
    domain = (ZOO / "kitchen_combo" / "domain.pddl").read_text()
    if chance:
        for effect, end in (("(hand-empty) (on-floor ?i ?to))", ":class dropped)"), ("(fallen)", ":class slippery)")):
            said = f"{effect}\n;@   {end}"
            assert domain.count(said) == 1, said
            domain = domain.replace(said, f"{said[:-1]} :probability 0.5)")
    links = " ".join(f"(link {a} {b}) (link {b} {a})" for a, b in LINKS)
    cups = " ".join(f"(on {c} {t})" for c, t in CUPS.items())
    problem = f"""; The reference kitchen of issue 23 (bench/zoo_episodes.py): 12 places, 4 cups.
;   fryer - counter - aisle - hall - dining - table1
;             |         |              |
;            sink     pantry         table2
;             |                        |
;            prep                     bar - patio
(define (problem lunch-rush-12x4)
  (:domain kitchen-robot)
  (:objects {' '.join(TILES)} - tile {' '.join(CUPS)} - item)
  (:init (at counter) (hand-empty) (sink sink) {links} {cups} (= (total-cost) 0))
  (:goal {MISSIONS[0][1]})
  (:metric minimize (total-cost)))
"""
    missions = "".join(f'\n[[mission]]\nname = "{name}"\ngoal = "{goal}"\n' + ('start = "counter"\n' if not i else "")
                       for i, (name, goal) in enumerate(MISSIONS))
    scenario = f"""# The reference kitchen of issue 23 (bench/zoo_episodes.py): each mission serves a cup;
# the aisle is wet, the dining room crowded, cup2 oily (the agent knows none of it).
problem = "problem.pddl"
domain = "domain.pddl"
seed = 1

[[waypoint]]
name = "counter"
state = ["(at counter)"]
{missions}
[world]
facts = ["(oily cup2)", "(wet aisle)", "(crowded dining)"]

[environment]
hazard_probability = 0.5
"""
    (folder / "domain.pddl").write_text(domain)
    (folder / "problem.pddl").write_text(problem)
    (folder / "scenario.toml").write_text(scenario)
    return str(folder / "scenario.toml"), str(folder / "domain.pddl")


# ------------------------------------------------------------------ one scenario, one process

def jobs(scenario: str, domain: str, seeds: list[int], work: Path) -> list:
    """The batch's jobs for ``seeds`` of the scenario, design antifragile, read from an
    experiment file as ``afplan batch`` reads one."""
    from antifragile_pddl.experiments.experiment_file import read_experiment
    from antifragile_pddl.experiments.spec import jobs as jobs_of

    text = (f'name = "zoo episodes"\nseeds = {seeds}\ndesigns = ["antifragile"]\n\n[[scenario]]\n'
            f'name = "s"\nfile = "{scenario}"\ndomain = "{domain}"\n')
    (work / "experiment.toml").write_text(text)
    return jobs_of(read_experiment(work / "experiment.toml"))


def episodes(name: str, scenario: str, domain: str, warm: str, profile: str) -> dict:
    """Worker: one cold and ``warm`` warm episodes of one scenario in this fresh process."""
    import cProfile
    import io
    import pstats

    t0 = time.perf_counter()
    from antifragile_pddl.experiments.episode import EpisodeCaches, run_episode

    import_s = time.perf_counter() - t0
    with tempfile.TemporaryDirectory(prefix="afplan-zoo-") as tmp:
        work = Path(tmp)
        if name in (KITCHEN, CHANCE_KITCHEN):
            scenario, domain = kitchen(work / "kitchen", chance=name == CHANCE_KITCHEN)
        caches = EpisodeCaches()  # what a batch worker keeps between its episodes
        n = int(warm)
        played = jobs(scenario, domain, list(range(1, 2 * n + 2 if profile == "1" else n + 2)), work)
        runs = []
        for job in played[:n + 1]:
            wall, cpu, record = measure(lambda: run_episode(job, str(work / "out"), caches=caches))
            runs.append({"seed": job.seed, "wall": wall, "cpu": cpu, "status": record["status"],
                         "error": record["error"], "missions": len(record["missions"]),
                         "achieved": sum(bool(m.get("achieved")) for m in record["missions"])})
        out = {"name": name, "import_s": import_s, "cold": runs[0], "warm": runs[1:]}
        if played[n + 1:]:  # profiled apart (cProfile slows what it measures): as many warm episodes more
            profiler = cProfile.Profile()
            for job in played[n + 1:]:
                profiler.runcall(run_episode, job, str(work / "out"), caches=caches)
            text = io.StringIO()
            pstats.Stats(profiler, stream=text).sort_stats("cumulative").print_stats(30)
            out["profile"] = f"seeds {played[n + 1].seed}..{played[-1].seed}\n" + text.getvalue()
    return out


# ------------------------------------------------------------------ the run

def measure_all(run) -> None:
    args, out = run.args, run.result
    wanted = [w for w in (args.only or "").split(",") if w]
    named = scenarios(args.chance)
    chosen = [n for n in named if not wanted or any(w in n for w in wanted)]
    if CASE_STUDY not in chosen:
        chosen.append(CASE_STUDY)  # the ratio's yardstick, in the same run
    out.update(warm_episodes=args.warm, scenarios={})
    for name in chosen:
        scenario, domain = named[name]
        r = run_worker(__file__, ["episodes", name, scenario, domain, str(args.warm), "1" if args.profile else "0"],
                       timeout=args.timeout)
        out["scenarios"][name] = r
        if "error" in r:
            print(f"   {name}: {r['error'][:300]}", flush=True)
        else:
            print(f"   {name}: cold {r['cold']['wall']:.3f}s/{r['cold']['cpu']:.3f}cpu, warm "
                  + " ".join(f"{x['wall']:.3f}s/{x['cpu']:.3f}cpu" for x in r["warm"]), flush=True)
        run.checkpoint()
    rows = {}
    for name, r in out["scenarios"].items():
        if "error" in r or not r["warm"]:
            continue
        rows[name] = {"cold_wall": r["cold"]["wall"], "cold_cpu": r["cold"]["cpu"],
                      "warm_wall": statistics.median(x["wall"] for x in r["warm"]),
                      "warm_cpu": statistics.median(x["cpu"] for x in r["warm"]),
                      "ok": all(x["status"] == "ok" for x in [r["cold"], *r["warm"]]),
                      "achieved": f"{sum(x['achieved'] for x in r['warm'])}/{sum(x['missions'] for x in r['warm'])}"}
    base = rows.get(CASE_STUDY, {}).get("warm_cpu")
    for row in rows.values():
        row["over_case_study"] = row["warm_cpu"] / base if base else None
        row["met"] = row["warm_cpu"] < TARGET_S
    out["rows"] = rows
    zoo = [n for n in rows if n not in (CASE_STUDY, KITCHEN, CHANCE_KITCHEN)]
    out["zoo_all_met"] = all(rows[n]["met"] for n in zoo) if zoo else None
    out["zoo_worst"] = max(zoo, key=lambda n: rows[n]["warm_cpu"]) if zoo else None


def report(r: dict) -> None:
    print(f"\nafplan zoo episodes -- {described(r['machine'])}; one process a scenario: a cold episode "
          f"(seed 1), then {r['warm_episodes']} warm ones (seeds 2..), through experiments/episode.run_episode\n")
    rows = [[name, f"{x['cold_wall']:.3f}", f"{x['cold_cpu']:.3f}", f"{x['warm_wall']:.3f}", f"{x['warm_cpu']:.3f}",
             "-" if x["over_case_study"] is None else f"{x['over_case_study']:.1f}x", x["achieved"],
             "PASS" if x["met"] else "MISS"] for name, x in r["rows"].items()]
    print(markdown(["scenario", "cold wall (s)", "cold CPU (s)", "warm wall (s, median)", "warm CPU (s, median)",
                    "warm CPU / case study's", "missions achieved (warm)", f"warm CPU < {TARGET_S} s"], rows))
    failed = [n for n, s in r["scenarios"].items() if "error" in s]
    if failed:
        print(f"\nno result: {', '.join(failed)}")
    if r.get("zoo_worst"):
        worst = r["rows"][r["zoo_worst"]]
        print(f"\nevery zoo domain's warm episode under {TARGET_S} s of CPU: {r['zoo_all_met']} "
              f"(slowest: {r['zoo_worst']}, {worst['warm_cpu']:.3f} s)")
    for name, s in r["scenarios"].items():
        if "profile" in s and name in r["rows"] and not r["rows"][name]["met"]:
            print(f"\nwhere the warm episodes of {name} spend their time:\n{s['profile']}")


BENCHMARK = Benchmark("zoo_episodes", __doc__, measure_all, report, options,
                      quick={"warm": 1, "only": "two_surfaces,kitchen_combo"},
                      workers={"episodes": episodes})

if __name__ == "__main__":
    sys.exit(run(BENCHMARK, __file__))
