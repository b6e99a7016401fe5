#!/usr/bin/env python3
"""Learned hazard models against the number of hazard observations (docs/learning.md).

    .venv/bin/python bench/learning.py [--runs 3] [--only robot,warehouse]

For each family -- the robot case study (domains/robot), the warehouse (domains/warehouse),
generated robot worlds (experiments.worlds.generate: oil, ice and sand) and three FOND
benchmarks (their non-intended outcomes are the hazards) -- and each run (a walk seed; for
the generated worlds, a world seed), a random walk of the real environment is observed
until 50 strikes (at most 6000 steps).  After the 1st, 2nd, 5th, 10th, 20th and 50th
strike the model learned so far (every quiet step before it included) is measured against
the true hazards (experiments/learning_quality.py), for both bounds: syntactic precision
and recall of sources and effects, and in 300 situations of another walk, agreement and
strike precision and recall.  Means over the runs that reached that many strikes.

Prints a table; writes bench/results/learning.json (with --only, the other families are
kept as their last run left them).  The ratio it reports is of the learner to the truth:
precision and recall, on the same walks.  bench/macq_observer.py compares macq's OBSERVER on the
same transitions (a benchmark extra in its own venv, never a runtime dependency).
"""

from __future__ import annotations

import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from statistics import mean

from toolkit.cli import Benchmark, run
from toolkit.paths import ROBOT_DOMAIN as ROBOT
from toolkit.paths import ROOT, SHARED
from toolkit.results import earlier

from antifragile_pddl.agent.game import load
from antifragile_pddl.experiments.learning_quality import learn, quality, true_hazards, walk
from antifragile_pddl.experiments.spec import WorldParams
from antifragile_pddl.experiments.worlds import generate
from antifragile_pddl.pddl.semantics import Semantics

FOND = SHARED / "benchmarks" / "fond"
COUNTS = (1, 2, 5, 10, 20, 50)
STEPS, SITUATIONS = 6000, 300
FOND_FAMILIES = (("triangle-tireworld", "p03.pddl"), ("blocksworld-ipc08", "p03.pddl"), ("beam-walk", "p03.pddl"))
WORLD = WorldParams(width=6, height=6, oil=2, ice=1, sand=1)
FIELDS = ("source_precision", "source_recall", "effect_precision", "effect_recall",
          "agreement", "strike_precision", "strike_recall")


def families(runs: int, worlds_dir: Path) -> dict[str, list]:
    """family -> [(scenario, walk seed)] for each run."""
    out = {"robot": [(load(str(ROBOT), None), s) for s in range(1, runs + 1)],
           "warehouse": [(load(str(ROOT / "domains" / "warehouse" / "domain.pddl"), None), s)
                         for s in range(1, runs + 1)],
           "worlds": [(load(str(ROBOT), str(generate(WORLD, s, ROBOT, worlds_dir))), s) for s in range(1, runs + 1)]}
    if FOND.is_dir():
        for family, problem in FOND_FAMILIES:
            scenario = load(str(FOND / family / "domain.pddl"), None, problem=str(FOND / family / problem))
            out[family] = [(scenario, s) for s in range(1, runs + 1)]
    else:
        print(f"bench/learning.py: the FOND benchmarks are absent ({FOND}): their rows are skipped", file=sys.stderr)
    return out


@dataclass(frozen=True)
class Observed:
    """What one run observes (shared with bench/macq_observer.py): the walk's labelled steps,
    the situations sampled from another walk, the semantics, the true hazards, and ``ends[k - 1]``,
    the number of steps up to and including the k-th strike."""

    labelled: list
    situations: list
    semantics: Semantics
    truth: tuple
    ends: list[int]


def observed(scenario, seed: int) -> Observed:
    labelled = walk(scenario, seed, STEPS, strikes=max(COUNTS))
    situations = [(x.before, x.step) for x in walk(scenario, seed + 1000, SITUATIONS)]
    return Observed(labelled, situations, Semantics(scenario.authored.domain, scenario.problem),
                    true_hazards(scenario), [i + 1 for i, x in enumerate(labelled) if x.strike is not None])


def measure(scenario, seed: int, seen: Observed | None = None) -> dict[int, dict[str, dict]]:
    """strike count -> bound -> overall scores, for one run."""
    o = seen or observed(scenario, seed)
    labelled, situations, sem, truth, ends = o.labelled, o.situations, o.semantics, o.truth, o.ends
    out, model, fed = {}, None, 0
    for k in COUNTS:
        if k > len(ends):
            break
        model = learn(scenario, labelled[fed:ends[k - 1]], model)
        fed = ends[k - 1]
        part = labelled[:fed]
        out[k] = {}
        for bound in ("sound", "complete"):
            q = quality(model, part, truth, situations, sem, bound)
            out[k][bound] = {**{f: getattr(q.overall, f) for f in FIELDS}, "seen": q.seen, "declared": q.declared,
                             "schemas": len(model.learned(bound))}
    return out


def averaged(results: list[dict]) -> list[dict]:
    rows = []
    for k in COUNTS:
        reached = [r[k] for r in results if k in r]
        if not reached:
            continue
        for bound in ("sound", "complete"):
            row = {"k": k, "bound": bound, "runs": len(reached)}
            for f in (*FIELDS, "seen", "declared", "schemas"):
                values = [r[bound][f] for r in reached if r[bound][f] is not None]
                row[f] = round(mean(values), 3) if values else None
            rows.append(row)
    return rows


def table(rows_by_family: dict[str, list[dict]]) -> str:
    def f(v):
        return "  -  " if v is None else f"{v:5.2f}"

    head = (f"{'family':<19} {'k':>3} {'runs':>4} | {'eff P':>5} {'eff R':>5} | sound: {'src P':>5} {'src R':>5} "
            f"{'agree':>5} {'hitP':>5} {'hitR':>5} | complete: {'src P':>5} {'src R':>5} {'agree':>5} "
            f"{'hitP':>5} {'hitR':>5} | seen")
    lines = [head, "-" * len(head)]
    for family, rows in rows_by_family.items():
        for s, c in zip(rows[::2], rows[1::2]):
            lines.append(f"{family:<19} {s['k']:>3} {s['runs']:>4} | {f(s['effect_precision'])} "
                         f"{f(s['effect_recall'])} |        {f(s['source_precision'])} {f(s['source_recall'])} "
                         f"{f(s['agreement'])} {f(s['strike_precision'])} {f(s['strike_recall'])} |           "
                         f"{f(c['source_precision'])} {f(c['source_recall'])} {f(c['agreement'])} "
                         f"{f(c['strike_precision'])} {f(c['strike_recall'])} | {s['seen']:.1f}/{s['declared']:.0f}")
    return "\n".join(lines)


def settings(runs: int) -> dict:
    """What a run of this benchmark (or of bench/macq_observer.py) was measured with."""
    return {"counts": COUNTS, "runs": runs, "steps": STEPS, "situations": SITUATIONS, "world": WORLD.__dict__}


def measured(runs: int, only: str, rows_of) -> dict:
    """{family: {"rows", "elapsed_s"}} for the families ``only`` names (comma-separated; all
    when empty): ``rows_of(runs)`` of each family's (scenario, seed) runs, timed on stderr."""
    out = {}
    wanted = set(filter(None, only.split(",")))
    with tempfile.TemporaryDirectory() as tmp:
        for family, chosen in families(runs, Path(tmp)).items():
            if wanted and family not in wanted:
                continue
            t = time.perf_counter()
            out[family] = {"rows": rows_of(chosen), "elapsed_s": round(time.perf_counter() - t, 1)}
            print(f"{family}: {time.perf_counter() - t:.1f} s", file=sys.stderr, flush=True)
    return out


def options(parser) -> None:
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--only", default="", help="comma-separated families (robot, warehouse, worlds, "
                                                   + ", ".join(f for f, _ in FOND_FAMILIES) + ")")


def measure_families(run, rows_of) -> None:
    """run.result's settings and families (``measured``); with --only, the other families as
    the last run at run.out left them."""
    args = run.args
    start = time.perf_counter()
    families = measured(args.runs, args.only, rows_of)
    kept = earlier(run.out).get("families", {}) if args.only else {}
    run.result.update(settings=settings(args.runs), families={**kept, **families},
                      elapsed_s=round(time.perf_counter() - start, 1))


def measure_all(run) -> None:
    measure_families(run, lambda runs: averaged([measure(scenario, seed) for scenario, seed in runs]))


def report(out: dict) -> None:
    print(table({k: v["rows"] for k, v in out["families"].items()}))
    print(f"\nk: hazard observations (strikes); eff/src P R: syntactic precision and recall; agree: semantic "
          f"agreement, hitP/hitR: strike precision/recall in {SITUATIONS} sampled situations; seen: true hazards "
          f"seen to strike / active. {out['elapsed_s']:.0f} s")


BENCHMARK = Benchmark("learning", __doc__, measure_all, report, options, quick={"runs": 1, "only": "robot"})

if __name__ == "__main__":
    sys.exit(run(BENCHMARK, __file__))
