#!/usr/bin/env python3
"""Deep resilience on the FOND benchmarks, beside the FOND planners' recorded results.

    .venv/bin/python bench/fond.py [--timeout 60] [--memory-mb 2048] [--only tireworld] [--no-deep-alone]

For every instance of ../shared/benchmarks/fond (beam-walk, blocksworld-ipc08, doors,
faults-ipc08, tireworld, triangle-tireworld; faults pairs dNN with pNN) it runs
``afplan classify DOMAIN PROBLEM --depth inf --json`` in its own process under the time
and memory limits, and records the strong-cyclic verdict, the states explored, the wall
time and the peak memory (the child's own ru_maxrss).  Then, in another process under
the same limits, the deep analysis alone (``analysis.deep.analyze_depth`` from the
problem's start with the command's state limit, the policy document included, timed
inside the process: no one-step analysis, no Python start): where the command's time
goes.  Beside them: what cfond-asp's benchexec records say of the instance (status 1 for
some planner: a strong-cyclic policy exists; every planner false: expected unsolvable)
and PRP's and PAL's recorded times.  Their machine is not this one: the time ratios
(afplan / PRP, afplan / PAL, docs/fond.md) compare orders of magnitude.

Writes bench/results/fond.json (after each instance, marked partial until the end).
"""

from __future__ import annotations

import csv
import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

from toolkit.cli import Benchmark, run
from toolkit.paths import ROOT, SHARED, afplan_command
from toolkit.results import earlier

FOND = SHARED / "benchmarks" / "fond"
RECORDS = FOND / "_results" / "cfond-asp" / "cfond_benchexec_stats.csv"
DOMAINS = ("beam-walk", "blocksworld-ipc08", "doors", "faults-ipc08", "tireworld", "triangle-tireworld")


def options(parser) -> None:
    parser.add_argument("--timeout", type=float, default=60.0, help="seconds per instance (default 60)")
    parser.add_argument("--memory-mb", type=int, default=2048, help="address-space limit per instance (MiB)")
    parser.add_argument("--only", action="append", help="a domain family (repeatable)")
    parser.add_argument("--no-deep-alone", action="store_true", help="skip timing the deep analysis alone")


def instances(only: set[str] | None) -> list[tuple[str, str, Path, Path]]:
    """(domain family, instance number, domain file, problem file) of every shared instance."""
    out = []
    for family in DOMAINS:
        if only and family not in only:
            continue
        folder = FOND / family
        for problem in sorted(folder.glob("p[0-9]*.pddl")):
            number = problem.stem[1:]
            domain = folder / "domain.pddl"
            if not domain.is_file():
                domain = folder / f"d{number}.pddl"
            out.append((family, number, domain, problem))
    return out


def records() -> dict[tuple[str, str], dict[str, dict]]:
    """cfond-asp's benchexec rows by (domain, instance), then by solver."""
    out: dict[tuple[str, str], dict[str, dict]] = {}
    with RECORDS.open() as f:
        for row in csv.DictReader(f):
            out.setdefault((row["domain"], row["instance"]), {})[row["solver"]] = row
    return out


def expected(rows: dict[str, dict]) -> bool | None:
    """Strong-cyclic per the records: True if some planner found a policy, False if every
    planner answered (solved False with a definite status), None when none decided."""
    if any(r["status"] == "1" for r in rows.values()):
        return True
    if rows and all(r["status"] == "0" for r in rows.values()):
        return False
    return None


# Runs the analysis and prints its peak memory (its own ru_maxrss, KiB) as the last line of stderr.
_WRAPPER = ("import resource, subprocess, sys; r = subprocess.run(sys.argv[1:]); "
            "print('peak-kib', resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss, file=sys.stderr); "
            "sys.exit(r.returncode)")


def classify(domain: Path, problem: Path, timeout: float, memory_mb: int) -> dict:
    """One analysis in its own process: the JSON it printed, wall time, peak memory."""
    def limit() -> None:
        cap = memory_mb * 1024 * 1024
        resource.setrlimit(resource.RLIMIT_AS, (cap, cap))

    cmd = [sys.executable, "-c", _WRAPPER, *afplan_command(), "classify", str(domain), str(problem), "--depth",
           "inf", "--json"]
    start = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=limit,
                         start_new_session=True)
    try:
        out, err = p.communicate(timeout=timeout)
        timed_out = False
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, 9)
        out, err = p.communicate()
        timed_out = True
    seconds = time.perf_counter() - start
    rec: dict = {"seconds": round(seconds, 3), "exit": p.returncode, "timed_out": timed_out}
    lines = err.strip().splitlines()
    if lines and lines[-1].startswith("peak-kib "):
        rec["peak_mib"] = round(int(lines.pop().split()[1]) / 1024, 1)
    if not timed_out and p.returncode in (0, 1, 3):  # 3: a verdict left open, the report says which
        try:
            rec["report"] = json.loads(out)
        except ValueError:
            rec["error"] = (lines or ["no JSON on stdout"])[-1][:300]
    elif not timed_out:
        rec["error"] = (lines or ["(no message)"])[-1][:300]
    return rec


# The deep analysis alone: read the instance, then time analyze_depth and the policy document.
_DEEP_ALONE = """
import json, sys, time
from antifragile_pddl.analysis.analyze import DEFAULT_STATE_LIMIT
from antifragile_pddl.analysis.deep import analyze_depth
from antifragile_pddl.analysis.policy_document import policy_document, searched_document
from antifragile_pddl.analysis.system import from_problem
from antifragile_pddl.authoring.declarations import read_authored
from antifragile_pddl.pddl.reader import read_problem
authored = read_authored(sys.argv[1])
system = from_problem(authored, read_problem(sys.argv[2], authored.domain), sys.argv[2])
choice = system.visible_only()
t = time.perf_counter()
r = analyze_depth(system, None, [[system.start_state(ms, choice)] for ms in system.missions], choice,
                  DEFAULT_STATE_LIMIT)
m = r.missions[0]
doc = (policy_document(system, system.missions[0], choice, m.policy) if m.policy else
       searched_document(system, system.missions[0], choice, m.searched) if m.searched else None)
print(json.dumps({"seconds": round(time.perf_counter() - t, 3), "strong_cyclic": r.strong_cyclic,
                  "states": len(m.graph), "listed": doc["size"] if doc else None}))
"""


def deep_alone(domain: Path, problem: Path, timeout: float, memory_mb: int) -> dict:
    """The deep analysis alone in its own process: its time (inside), verdict, states."""
    def limit() -> None:
        cap = memory_mb * 1024 * 1024
        resource.setrlimit(resource.RLIMIT_AS, (cap, cap))

    try:
        p = subprocess.run([sys.executable, "-c", _DEEP_ALONE, str(domain), str(problem)], capture_output=True,
                           text=True, timeout=timeout, preexec_fn=limit, cwd=ROOT)
    except subprocess.TimeoutExpired:
        return {"timed_out": True}
    if p.returncode != 0:
        return {"error": (p.stderr.strip().splitlines() or ["(no message)"])[-1][:300]}
    return json.loads(p.stdout)


def verdict(rec: dict) -> bool | None:
    rep = rec.get("report")
    return rep.get("strong_cyclic") if isinstance(rep, dict) else None


def states(rec: dict) -> int | None:
    """The states of the nondeterministic state graphs explored (every mission's)."""
    rep = rec.get("report")
    deep = rep.get("deep") if isinstance(rep, dict) else None
    if not isinstance(deep, dict):
        return None
    return sum(m.get("states") or 0 for m in deep.get("missions", []))


def instance_row(family: str, number: str, domain: Path, problem: Path, recs: dict, args) -> dict:
    rec = classify(domain, problem, args.timeout, args.memory_mb)
    record = recs.get((family, number), {})
    exp, got = expected(record), verdict(rec)
    row = {"domain": family, "instance": number, "strong_cyclic": got, "expected": exp,
           "agrees": None if got is None or exp is None else got == exp, "states": states(rec),
           **{k: v for k, v in rec.items() if k != "report"},
           "prp_s": _float(record.get("PRP", {}).get("cputime")),
           "pal_s": _float(record.get("PAL", {}).get("cputime")),
           "prp_solved": record.get("PRP", {}).get("solved"), "pal_solved": record.get("PAL", {}).get("solved")}
    if not args.no_deep_alone:
        row["deep_alone"] = deep_alone(domain, problem, args.timeout, args.memory_mb)
    return row


def measure_all(run) -> None:
    args = run.args
    if not FOND.is_dir():
        raise SystemExit(f"bench/fond.py: the FOND benchmarks are absent ({FOND})")
    recs = records()
    kept = [r for r in earlier(run.out).get("instances", []) if args.only and r["domain"] not in args.only]
    run.result.update(timeout_s=args.timeout, memory_mb=args.memory_mb, machine_arch=os.uname().machine,
                      cores=os.cpu_count(), instances=[])
    print(f"{'instance':28} {'afplan':>7} {'records':>7} {'agree':>5} {'s':>7} {'deep s':>7} {'states':>8} "
          f"{'MiB':>6} {'PRP s':>7} {'PAL s':>7}")
    rows = []
    for family, number, domain, problem in instances(set(args.only) if args.only else None):
        row = instance_row(family, number, domain, problem, recs, args)
        rows.append(row)
        run.result["instances"] = in_order(kept + rows)  # with --only, the other families' rows of the last run
        run.checkpoint()
        alone = row.get("deep_alone", {}).get("seconds")
        print(f"{family + ' ' + number:28} {_yn(row['strong_cyclic']):>7} {_yn(row['expected']):>7} "
              f"{_yn(row['agrees']):>5} {row['seconds']:7.2f} {_num(alone):>7} {str(row['states'] or '-'):>8} "
              f"{str(row.get('peak_mib', '-')):>6} {_num(row['prp_s']):>7} {_num(row['pal_s']):>7}"
              + ("  TIMEOUT" if row["timed_out"] else "") + (f"  {row['error']}" if "error" in row else ""), flush=True)
    run.result["measured"] = len(rows)


def in_order(rows: list[dict]) -> list[dict]:
    order = {f: i for i, f in enumerate(DOMAINS)}
    return sorted(rows, key=lambda r: (order.get(r["domain"], 99), r["instance"]))


def report(r: dict) -> None:
    rows = r["instances"]
    decided = [x for x in rows if x["agrees"] is not None]
    print(f"\n{len(decided)} of {len(rows)} decided and compared; {sum(x['agrees'] for x in decided)} agree; "
          f"{sum(x['timed_out'] for x in rows)} timed out (limit {r['timeout_s']:.0f} s, {r['memory_mb']} MiB); "
          f"{r['measured']} measured in this run")


def _float(x) -> float | None:
    try:
        return float(x)
    except (TypeError, ValueError):
        return None


def _yn(v) -> str:
    return "-" if v is None else ("yes" if v else "no")


def _num(v) -> str:
    return "-" if v is None else f"{v:.2f}"


BENCHMARK = Benchmark("fond", __doc__, measure_all, report, options,
                      quick={"only": ["doors"], "timeout": 20, "no_deep_alone": True})

if __name__ == "__main__":
    sys.exit(run(BENCHMARK, __file__))
