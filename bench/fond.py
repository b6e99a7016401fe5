#!/usr/bin/env python3
"""Deep resilience on the FOND benchmarks, beside the FOND planners' recorded results.

    .venv/bin/python bench/fond.py [--timeout 60] [--memory-mb 2048] [--only tireworld] [--no-deep-alone]
        [--no-command]

For every instance of ../shared/benchmarks/fond (beam-walk, blocksworld-ipc08, doors,
faults-ipc08, tireworld, triangle-tireworld; faults pairs dNN with pNN) it runs, each in
its own process under the time and memory limits:

- ``afplan classify DOMAIN PROBLEM --ask strong-cyclic --json``: the question a FOND
  planner answers, decided by policy search from the start (the whole command: Python's
  start, reading and grounding included).  Its wall time against the best of PRP's and
  PAL's recorded CPU seconds is the issue's ratio (target: within 3x);
- ``afplan classify DOMAIN PROBLEM --depth inf --no-plan --json`` (not with
  ``--no-command``): every deep question and the one-step analysis, as before;
- the enumerating analysis alone (``analysis.deep.analyze_depth`` with ``search=False``
  from the problem's start with the command's state limit, the policy document included,
  timed inside the process: no one-step analysis, no Python start): the oracle the
  search's verdict is compared with.

It records the strong-cyclic verdicts, the states explored or generated, the wall and CPU
time and the peak memory (the child's own ru_maxrss).  The processes run with a bytecode
cache, as an installed afplan has (``toolkit.workers.installed_env``; a warm-up run fills it).  Beside them: what cfond-asp's benchexec records say of the instance (status 1 for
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
import shutil
import sys
import tempfile
import time
from pathlib import Path

from toolkit import fond_families as fam
from toolkit.cli import Benchmark, parse, run
from toolkit.paths import RESULTS, ROOT, SHARED, afplan_command
from toolkit.results import earlier
from toolkit.workers import installed_env

FOND = SHARED / "benchmarks" / "fond"
RECORDS = FOND / "_results" / "cfond-asp" / "cfond_benchexec_stats.csv"
DOMAINS = ("beam-walk", "blocksworld-ipc08", "doors", "faults-ipc08", "tireworld", "triangle-tireworld")


def options(parser) -> None:
    parser.add_argument("--timeout", type=float, default=60.0, help="seconds per instance (default 60)")
    parser.add_argument("--memory-mb", type=int, default=2048, help="address-space limit per instance (MiB)")
    parser.add_argument("--only", action="append", help="a domain family (repeatable)")
    parser.add_argument("--no-deep-alone", action="store_true", help="skip timing the deep analysis alone")
    parser.add_argument("--no-command", action="store_true", help="skip the whole --depth inf command")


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


# Runs the analysis and prints its peak memory (its own ru_maxrss, KiB) and its CPU seconds
# as the last line of stderr.
_WRAPPER = ("import resource, subprocess, sys; r = subprocess.run(sys.argv[1:]); "
            "u = resource.getrusage(resource.RUSAGE_CHILDREN); "
            "print('peak-kib', u.ru_maxrss, 'cpu-s', u.ru_utime + u.ru_stime, file=sys.stderr); "
            "sys.exit(r.returncode)")


def limited(cmd: list[str], timeout: float, memory_mb: int) -> tuple[dict, str, list[str]]:
    """``cmd`` in its own process (session) under ``timeout`` seconds and ``memory_mb`` MiB
    of address space: {seconds (wall), exit, timed_out, peak_mib}, its stdout, its stderr's lines."""
    def limit() -> None:
        cap = memory_mb * 1024 * 1024
        resource.setrlimit(resource.RLIMIT_AS, (cap, cap))

    start = time.perf_counter()
    p = subprocess.Popen([sys.executable, "-c", _WRAPPER, *cmd], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True, preexec_fn=limit, start_new_session=True, cwd=ROOT, env=installed_env())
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
        fields = lines.pop().split()
        rec["peak_mib"] = round(int(fields[1]) / 1024, 1)
        rec["cpu_s"] = round(float(fields[3]), 3)
    return rec, out, lines


def classify(domain: Path, problem: Path, timeout: float, memory_mb: int, extra: tuple[str, ...] = ("--depth", "inf")
             ) -> dict:
    """One analysis in its own process: the JSON it printed, wall time, peak memory."""
    rec, out, lines = limited([*afplan_command(), "classify", str(domain), str(problem), *extra, "--json"], timeout,
                              memory_mb)
    timed_out = rec["timed_out"]
    if not timed_out and rec["exit"] in (0, 1, 3):  # 3: a verdict left open, the report says which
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
from antifragile_pddl.analysis.limits import DEFAULT_STATE_LIMIT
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
                  DEFAULT_STATE_LIMIT, search=False)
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


def searched_states(rec: dict) -> int | None:
    """The states the policy searches generated (every mission's)."""
    rep = rec.get("report")
    deep = rep.get("deep") if isinstance(rep, dict) else None
    return sum(m.get("searched_states") or 0 for m in deep.get("missions", [])) if isinstance(deep, dict) else None


def instance_row(family: str, number: str, domain: Path, problem: Path, recs: dict, args) -> dict:
    record = recs.get((family, number), {})
    exp = expected(record)
    prp, pal = _float(record.get("PRP", {}).get("cputime")), _float(record.get("PAL", {}).get("cputime"))
    best = min((t for t, who in ((prp, "PRP"), (pal, "PAL"))  # the planners that answered, yes or no
                if t is not None and record[who].get("status") in ("0", "1")), default=None)
    search = classify(domain, problem, args.timeout, args.memory_mb, ("--ask", "strong-cyclic"))
    got = verdict(search)
    row = {"domain": family, "instance": number, "strong_cyclic": got, "expected": exp,
           "agrees": None if got is None or exp is None else got == exp,
           "search": {**{k: v for k, v in search.items() if k != "report"}, "generated": searched_states(search)},
           "prp_s": prp, "pal_s": pal, "best_s": best,
           "ratio": round(search["seconds"] / best, 2) if best and not search["timed_out"] else None,
           "cpu_ratio": round(search["cpu_s"] / best, 2) if best and search.get("cpu_s") else None,
           "prp_solved": record.get("PRP", {}).get("solved"), "pal_solved": record.get("PAL", {}).get("solved")}
    if not args.no_command:
        rec = classify(domain, problem, args.timeout, args.memory_mb, ("--depth", "inf", "--no-plan"))
        row["command"] = {**{k: v for k, v in rec.items() if k != "report"}, "strong_cyclic": verdict(rec),
                          "states": states(rec)}
    if not args.no_deep_alone:
        row["deep_alone"] = alone = deep_alone(domain, problem, args.timeout, args.memory_mb)
        oracle = alone.get("strong_cyclic")
        row["oracle_agrees"] = None if got is None or oracle is None else got == oracle
    return row


def measure_all(run) -> None:
    args = run.args
    if not FOND.is_dir():
        raise SystemExit(f"bench/fond.py: the FOND benchmarks are absent ({FOND})")
    recs = records()
    kept = [r for r in earlier(run.out).get("instances", []) if args.only and r["domain"] not in args.only]
    first = instances(None)[0]  # a warm-up run, not recorded: it fills the bytecode cache (installed_env)
    classify(first[2], first[3], args.timeout, args.memory_mb, ("--ask", "strong-cyclic"))
    run.result.update(timeout_s=args.timeout, memory_mb=args.memory_mb, machine_arch=os.uname().machine,
                      cores=os.cpu_count(), instances=[])
    print(f"{'instance':28} {'afplan':>7} {'records':>7} {'agree':>5} {'oracle':>6} {'s':>6} {'cpu s':>6} "
          f"{'gen':>6} {'MiB':>6} {'PRP s':>6} {'PAL s':>6} {'ratio':>6} {'cmd s':>6} {'enum s':>6}")
    rows = []
    for family, number, domain, problem in instances(set(args.only) if args.only else None):
        row = instance_row(family, number, domain, problem, recs, args)
        rows.append(row)
        run.result["instances"] = in_order(kept + rows)  # with --only, the other families' rows of the last run
        run.checkpoint()
        alone = row.get("deep_alone", {}).get("seconds")
        se, cmd = row["search"], row.get("command", {})
        print(f"{family + ' ' + number:28} {_yn(row['strong_cyclic']):>7} {_yn(row['expected']):>7} "
              f"{_yn(row['agrees']):>5} {_yn(row.get('oracle_agrees')):>6} {se['seconds']:6.2f} "
              f"{_num(se.get('cpu_s')):>6} {str(se['generated'] or '-'):>6} {str(se.get('peak_mib', '-')):>6} "
              f"{_num(row['prp_s']):>6} {_num(row['pal_s']):>6} {_num(row['ratio']):>6} "
              f"{_num(cmd.get('seconds')):>6} {_num(alone):>6}"
              + ("  TIMEOUT" if se["timed_out"] else "") + (f"  {se['error']}" if "error" in se else ""), flush=True)
    run.result["measured"] = len(rows)


def in_order(rows: list[dict]) -> list[dict]:
    order = {f: i for i, f in enumerate(DOMAINS)}
    return sorted(rows, key=lambda r: (order.get(r["domain"], 99), r["instance"]))


def report(r: dict) -> None:
    import statistics

    rows = r["instances"]
    decided = [x for x in rows if x["agrees"] is not None]
    oracle = [x for x in rows if x.get("oracle_agrees") is not None]
    print(f"\n{len(decided)} of {len(rows)} decided by --ask strong-cyclic and compared with the records; "
          f"{sum(x['agrees'] for x in decided)} agree; {sum(x['oracle_agrees'] for x in oracle)} of {len(oracle)} "
          f"agree with the enumerating analysis; {sum(x.get('search', {}).get('timed_out', False) for x in rows)} timed out "
          f"(limit {r['timeout_s']:.0f} s, {r['memory_mb']} MiB); {r['measured']} measured in this run")
    ratios = [x["ratio"] for x in rows if x.get("ratio") is not None]
    cpu = [x["cpu_ratio"] for x in rows if x.get("cpu_ratio") is not None]
    if ratios:
        print(f"wall time / best of PRP and PAL (recorded CPU s): median {statistics.median(ratios):.2f}x, "
              f"max {max(ratios):.2f}x, within 3x: {sum(q <= 3 for q in ratios)} of {len(ratios)}; "
              f"CPU time / best: median {statistics.median(cpu):.2f}x, within 3x: {sum(q <= 3 for q in cpu)} "
              f"of {len(cpu)}")


def _float(x) -> float | None:
    try:
        return float(x)
    except (TypeError, ValueError):
        return None


def _yn(v) -> str:
    return "-" if v is None else ("yes" if v else "no")


def _num(v) -> str:
    return "-" if v is None else f"{v:.2f}"


# ---------------------------------------------------------------- scale families (--families)

FAMILIES_DOC = """Scale families: larger instances of the shared FOND domains, generated, each decided twice.

    .venv/bin/python bench/fond.py --families [--max-size N] [--only FAMILY] [--series NAME]
        [--sizes FAMILY=N,N,..] [--modes search,enumerate,command] [--timeout 60] [--memory-mb 2048] [--fresh]
    .venv/bin/python bench/fond.py --self-check      # the generators write PDDL afplan reads, right verdicts
    .venv/bin/python bench/fond.py --table           # the Markdown table of bench/results/fond-families.json

The families (bench/toolkit/fond_families.py: blocksworld-ipc08 with n blocks, tireworld
on random road graphs with a spare everywhere or a stranding chain, the standard triangle
of size n, beam-walk and doors longer) are written into a temporary directory, reading
each domain from ../shared/benchmarks/fond.  Each instance, by growing size, in its own
process under the time and address-space limits, in each mode:

- ``search``: the strong-cyclic question alone, by policy search from the start
  (``afplan classify D P --ask strong-cyclic --json`` where afplan has ``--ask``; before
  that, ``analysis.policy_search.search_policy`` from the start in a worker);
- ``enumerate``: the enumerating analysis alone (``outcome_graph.explore_outcomes`` of
  the merged nondeterministic state graph up to the 300,000-state limit, then
  ``deep.analyze_mission``: no policy search past the limit), in a worker;
- ``command`` (not by default): ``afplan classify D P --depth inf --json --no-plan``, the
  one-step analysis, the enumeration and its search past the limit.

Recorded: wall seconds (the process, Python's start and the reading included) and its CPU
seconds (the machine is shared: load inflates the wall time, and the limit is on it), peak
MiB (the child's ru_maxrss), the verdict against the ground truth, the states explored (the
graph's) or generated (the search's), the policy's states.  Once a mode fails on a series
(time, memory, no verdict) its larger sizes are skipped; a series stops when every mode
has failed.  Beside: the cfond-asp records' PRP and PAL CPU seconds where the generated
instance is one of theirs (the standard triangle-tireworld 01-40, beam-walk 01-11, doors
01-15; no generated blocksworld or tireworld instance is).

Writes bench/results/fond-families.json after each instance.  A run on the same product
(the same commit, not measured on uncommitted changes: --snapshot, or a clean tree) with
the same limits keeps the instances already measured the same way (the search through
--ask or not), unless --fresh: an interrupted run goes on where it stopped.
"""

MODES = ("search", "enumerate", "command")
STATE_LIMIT = 300_000  # the enumerating analysis's (analysis.limits.DEFAULT_STATE_LIMIT)


def families_options(parser) -> None:
    parser.add_argument("--families", action="store_true", help="measure the scale families (this benchmark)")
    parser.add_argument("--self-check", action="store_true",
                        help="check the generators on small sizes (PDDL afplan reads, the right verdicts) and stop")
    parser.add_argument("--table", action="store_true", help="print the Markdown table of the results and stop")
    parser.add_argument("--timeout", type=float, default=60.0, help="seconds per run (default 60)")
    parser.add_argument("--memory-mb", type=int, default=2048, help="address-space limit per run (MiB)")
    parser.add_argument("--only", action="append", choices=fam.FAMILIES, help="a family (repeatable)")
    parser.add_argument("--series", action="append", help="a series (random, reverse, spares, stranded, standard; "
                                                          "or FAMILY/SERIES), repeatable")
    parser.add_argument("--max-size", type=int, help="no size above this (each family's own size: blocks, places, "
                                                     "triangle n, beam-walk k, doors k)")
    parser.add_argument("--sizes", action="append", metavar="FAMILY=N,N,..", help="a family's sizes (repeatable)")
    parser.add_argument("--modes", default="search,enumerate", help=f"comma-separated, of {', '.join(MODES)}")
    parser.add_argument("--fresh", action="store_true", help="measure every instance again")
    parser.add_argument("--keep-files", type=Path, help="write the instances here (default a temporary directory)")


def _sizes(given: list[str] | None) -> dict[str, tuple[int, ...]]:
    out = {}
    for item in given or ():
        name, _, values = item.partition("=")
        if name not in fam.FAMILIES or not values:
            raise SystemExit(f"bench/fond.py: --sizes FAMILY=N,N,.. with FAMILY one of {', '.join(fam.FAMILIES)}")
        out[name] = tuple(int(v) for v in values.split(","))
    return out


def _modes(given: str) -> list[str]:
    modes = [m.strip() for m in given.split(",") if m.strip()]
    if not modes or set(modes) - set(MODES):
        raise SystemExit(f"bench/fond.py: --modes takes some of {', '.join(MODES)}")
    return modes


def ask_available() -> bool:
    """Whether this afplan's classify has --ask (the policy search alone)."""
    p = subprocess.run([*afplan_command(), "classify", "--help"], capture_output=True, text=True, cwd=ROOT)
    return "--ask" in p.stdout


def _worker_run(name: str, domain: Path, problem: Path, timeout: float, memory_mb: int) -> dict:
    """One of this script's workers on an instance, in its own limited process."""
    from toolkit.workers import MARK

    rec, out, lines = limited([sys.executable, str(Path(__file__).resolve()), "--families", "--worker", name,
                               str(domain), str(problem)], timeout, memory_mb)
    for line in reversed(out.splitlines()):
        if line.startswith(MARK):
            rec.update(json.loads(line[len(MARK):]))
            return rec
    if not rec["timed_out"]:
        rec["error"] = _error(lines)
    return rec


def _error(lines: list[str]) -> str:
    if any("MemoryError" in line for line in lines[-5:]):
        return "out of memory"
    return (lines or ["(no message)"])[-1][:300]


def _cli_run(domain: Path, problem: Path, extra: tuple[str, ...], args, via: str) -> dict:
    rec = classify(domain, problem, args.timeout, args.memory_mb, extra)
    rep = rec.pop("report", None)
    rec["via"] = via
    if isinstance(rep, dict):
        deep = rep.get("deep") if isinstance(rep.get("deep"), dict) else {}
        missions = deep.get("missions") or []
        m = missions[0] if missions else {}
        rec["strong_cyclic"] = rep.get("strong_cyclic", m.get("strong_cyclic"))
        rec["states"] = states({"report": rep}) if any(x.get("states") is not None for x in missions) else None
        rec["complete"] = deep.get("complete")
        rec["policy_size"] = rep.get("policy_size")
        rec["mission"] = {k: v for k, v in m.items() if isinstance(v, (bool, int, float, type(None)))}
        for key in ("touched", "generated", "searched_states"):
            if isinstance(m.get(key), int):
                rec["touched"] = m[key]
    elif "error" in rec and "MemoryError" in rec["error"]:
        rec["error"] = "out of memory"
    return rec


def run_mode(mode: str, domain: Path, problem: Path, args, ask: bool) -> dict:
    if mode == "search" and ask:
        return _cli_run(domain, problem, ("--ask", "strong-cyclic"), args, "afplan classify --ask strong-cyclic")
    if mode == "command":
        return _cli_run(domain, problem, ("--depth", "inf", "--no-plan"), args, "afplan classify --depth inf")
    rec = _worker_run(mode, domain, problem, args.timeout, args.memory_mb)
    rec.setdefault("via", _via(mode, ask))  # a run cut short says how it was run too
    return rec


def decided(rec: dict | None) -> bool:
    return bool(rec) and not rec.get("timed_out") and "error" not in rec and "skipped" not in rec \
        and rec.get("strong_cyclic") is not None


def _via(mode: str, ask: bool) -> str:
    return {"search": "afplan classify --ask strong-cyclic" if ask else "search_policy",
            "enumerate": "explore_outcomes + analyze_mission",
            "command": "afplan classify --depth inf"}[mode]


# The workers (run as ``fond.py --families --worker NAME DOMAIN PROBLEM``): the product's
# internals, timed inside; their names may change with the product (then update here).

def _read(domain: str, problem: str):
    from antifragile_pddl.analysis.system import from_problem
    from antifragile_pddl.authoring.declarations import read_authored
    from antifragile_pddl.pddl.reader import read_problem

    authored = read_authored(domain)
    system = from_problem(authored, read_problem(problem, authored.domain), problem)
    choice = system.visible_only()
    ms = system.missions[0]
    task = system.ground
    return system, choice, ms, task, task.condition(ms.goal), system.start_state(ms, choice)


def worker_enumerate(domain: str, problem: str) -> dict:
    """The enumerating analysis alone: the merged state graph up to the limit, its verdicts."""
    from antifragile_pddl.analysis.deep import analyze_mission
    from antifragile_pddl.analysis.outcome_graph import explore_outcomes

    t = time.perf_counter()
    system, choice, ms, task, goal, start = _read(domain, problem)
    read_s = time.perf_counter() - t
    t = time.perf_counter()
    g = explore_outcomes(task, choice.actions, [start], ms.hazards, goal, STATE_LIMIT, merge=True)
    m = analyze_mission(ms.name, g, None)
    return {"read_s": round(read_s, 3), "inner_s": round(time.perf_counter() - t, 3), "strong_cyclic": m.strong_cyclic,
            "strong": m.strong, "states": len(g), "complete": g.complete,
            "policy_size": m.policy.size if m.policy else None, "via": _via("enumerate", False)}


def worker_search(domain: str, problem: str) -> dict:
    """The policy search from the start alone (until afplan classify has --ask)."""
    import inspect

    from antifragile_pddl.analysis.outcome_graph import OutcomeBuilder
    from antifragile_pddl.analysis.policy_search import search_policy

    t = time.perf_counter()
    system, choice, ms, task, goal, start = _read(domain, problem)
    read_s = time.perf_counter() - t
    t = time.perf_counter()
    b = OutcomeBuilder(task, choice.actions, ms.hazards, goal)
    starts = list(dict.fromkeys([start, *(s for _, s in b.after(start))]))
    merge = "merge" in inspect.signature(search_policy).parameters
    found = search_policy(task, choice.actions, starts, ms.hazards, goal, STATE_LIMIT, **({"merge": True} if merge else {}))
    return {"read_s": round(read_s, 3), "inner_s": round(time.perf_counter() - t, 3),
            "strong_cyclic": found.strong_cyclic, "touched": found.touched,
            "policy_size": len(found.policy) if found.policy else None,
            "via": _via("search", False) + ("(merge=True)" if merge else "")}


def _records_of(inst, recs: dict) -> dict:
    if inst.record is None:
        return {}
    rows = recs.get((inst.family, inst.record), {})
    return {"record": inst.record, "prp_s": _float(rows.get("PRP", {}).get("cputime")),
            "pal_s": _float(rows.get("PAL", {}).get("cputime")), "prp_solved": rows.get("PRP", {}).get("solved"),
            "pal_solved": rows.get("PAL", {}).get("solved")}


def measure_families(run) -> None:
    args = run.args
    if not FOND.is_dir():
        raise SystemExit(f"bench/fond.py: the FOND benchmarks are absent ({FOND})")
    modes = _modes(args.modes)
    ask = ask_available()
    recs = records()
    prev = earlier(run.out)
    # resumed only on the same product: the same limits and commit, not measured on uncommitted changes
    head, was = run.result["machine"].get("git_head"), prev.get("machine", {})
    same = ((prev.get("timeout_s"), prev.get("memory_mb")) == (args.timeout, args.memory_mb)
            and was.get("git_head") == head and was.get("product_uncommitted_changes") is False)
    rows = {r["key"]: r for r in prev.get("instances", [])} if same and not args.fresh else {}
    run.result.update(timeout_s=args.timeout, memory_mb=args.memory_mb, state_limit=STATE_LIMIT, modes=modes,
                      search_via=_via("search", ask), machine_arch=os.uname().machine, cores=os.cpu_count(),
                      instances=[])
    todo = fam.instances(args.only, _sizes(args.sizes), args.max_size, set(args.series) if args.series else None)
    if args.keep_files and args.keep_files.resolve().is_relative_to(ROOT):
        raise SystemExit("bench/fond.py: --keep-files outside the repository (the instances are generated)")
    folder = args.keep_files or Path(tempfile.mkdtemp(prefix="afplan-fond-families-"))
    failed: dict[tuple[str, str], int] = {}  # (family/series, mode) -> the size it failed at
    measured = 0
    print(f"{'instance':34} {'truth':>5}  " + "  ".join(f"{m:>28}" for m in modes) + f"  {'PRP s':>7} {'PAL s':>7}")
    try:
        for inst in todo:
            series = f"{inst.family}/{inst.series}"
            row = rows.get(inst.key) or {}
            row.update(key=inst.key, family=inst.family, series=inst.series, size=inst.size, name=inst.name,
                       truth=inst.truth, truth_reason=inst.reason, lower_bound=inst.lower_bound, facts=inst.facts,
                       **_records_of(inst, recs))
            problem, domain, fresh, kept = None, fam.domain_file(FOND, inst.family), False, False
            for mode in modes:
                rec = row.get(mode)
                if rec and "skipped" not in rec and rec.get("via", "").startswith(_via(mode, ask)):
                    kept = True  # from the last run
                elif (series, mode) in failed:
                    rec = {"skipped": f"failed at size {failed[(series, mode)]}"}
                else:
                    problem = problem or inst.write(folder)
                    rec, fresh = run_mode(mode, domain, problem, args, ask), True
                row[mode] = rec
                if "skipped" not in rec and not decided(rec):
                    failed.setdefault((series, mode), inst.size)
                if "skipped" not in rec and decided(rec):
                    row[mode]["agrees"] = None if inst.truth is None else rec["strong_cyclic"] == inst.truth
            measured += fresh
            rows[inst.key] = row
            run.result["instances"] = _family_order(rows.values())
            run.checkpoint()
            print(f"{inst.key:34} {_yn(inst.truth):>5}  " + "  ".join(f"{_cell(row[m]):>28}" for m in modes)
                  + f"  {_num(row.get('prp_s')):>7} {_num(row.get('pal_s')):>7}" + ("  (kept)" if kept else ""),
                  flush=True)
    finally:
        if args.keep_files is None:
            shutil.rmtree(folder, ignore_errors=True)
    run.result["measured"] = measured


def _family_order(rows) -> list[dict]:
    order = {f: i for i, f in enumerate(fam.FAMILIES)}
    return sorted(rows, key=lambda r: (order.get(r["family"], 99), fam.SERIES.get(r["family"], ()).index(r["series"])
                                       if r["series"] in fam.SERIES.get(r["family"], ()) else 99, r["size"]))


def _outcome(rec: dict | None) -> str:
    if not rec:
        return "-"
    if "skipped" in rec:
        return "skipped"
    if rec.get("timed_out"):
        return "timeout"
    if "error" in rec:
        return "out of memory" if rec["error"] == "out of memory" else "error"
    v = rec.get("strong_cyclic")
    word = "open" if v is None else _yn(v)
    return word + (" (wrong)" if rec.get("agrees") is False else "")


def _record(x: dict, planner: str) -> str:
    """A planner's recorded CPU seconds; "unsolved" beside them where it found no policy."""
    t = x.get(f"{planner}_s")
    if t is None:
        return "–"
    return f"{t:.2f}" + ("" if x.get(f"{planner}_solved") == "True" else " (unsolved)")


def _count(n: int | None) -> str:
    """A count with thousands separated; from 10^7 on, its order of magnitude."""
    if n is None:
        return "–"
    return f"{n:,}" if n < 10_000_000 else f"{n / 10 ** (len(str(n)) - 1):.1f}e{len(str(n)) - 1}"


def _seconds(rec: dict) -> str:
    """Wall seconds, and the CPU seconds beside them where the run ended by itself."""
    return f"{rec['seconds']:.1f}" + (f" ({rec['cpu_s']:.1f})" if rec.get("cpu_s") is not None else "")


def _explored(rec: dict) -> int | None:
    """The states a run generated: the search's (touched) where it searched, else the graph's."""
    return rec.get("touched") if rec.get("touched") is not None else rec.get("states")


def _cell(rec: dict | None) -> str:
    out = _outcome(rec)
    if rec and "skipped" not in rec:
        n = _explored(rec)
        out += f" {rec['seconds']:.1f}s {rec.get('peak_mib', '-')}M" + (f" {n}" if n is not None else "")
    return out


def family_table(r: dict) -> str:
    """The Markdown table of a families result (docs/fond.md, Scale families)."""
    from toolkit.report import markdown

    modes = r.get("modes", ["search", "enumerate"])
    head = ["instance", "size", "truth", "states at least"]
    for m in modes:
        name = {"search": "search", "enumerate": "enum.", "command": "command"}[m]
        head += [f"{name}", f"{name} s (CPU s)", f"{name} MiB", f"{name} states"]
    head += ["PRP s", "PAL s"]
    rows, idle = [], []
    for x in r["instances"]:
        if all("skipped" in (x.get(m) or {"skipped": ""}) for m in modes):
            idle.append(x)
            continue
        line = [f"{x['family']} {x['series']}", _size_label(x), _yn(x["truth"]), _count(x.get("lower_bound"))]
        for m in modes:
            rec = x.get(m) or {}
            skipped = not rec or "skipped" in rec
            n = _explored(rec)
            line += [_outcome(rec) if rec else "–", "–" if skipped else _seconds(rec),
                     "–" if skipped else str(rec.get("peak_mib", "–")), "–" if skipped else _count(n)]
        line += [_record(x, "prp"), _record(x, "pal")]
        rows.append(line)
    table = markdown(head, rows)
    if idle:
        table += ("\n\nNot run, every mode having failed at a smaller size of the series: "
                  + "; ".join(f"{x['family']} {x['series']} {_size_label(x)}" for x in idle) + ".")
    return table


def _size_label(x: dict) -> str:
    facts, n, family = x.get("facts") or {}, x["size"], x["family"]
    if family == "triangle-tireworld":
        label = f"n = {n}, {facts.get('places', '?')} places"
    elif family == "beam-walk":
        label = f"{facts.get('positions', 2 ** (n + 1)):,} positions"
    elif family == "doors":
        label = f"{facts.get('rooms', n + 2)} rooms"
    else:
        label = f"{n} {fam.SIZE_WORD.get(family, '')}".strip()
    return label + (f" (p{x['record']})" if x.get("record") else "")


def family_report(r: dict) -> None:
    rows = r["instances"]
    print()
    print(family_table(r))
    print()
    limit = r.get("state_limit", STATE_LIMIT)
    for m in r.get("modes", []):
        ran = [x for x in rows if x.get(m) and "skipped" not in x[m]]
        dec = [x for x in ran if decided(x[m])]
        wrong = [x["key"] for x in dec if x[m].get("agrees") is False]
        print(f"{m}: {len(dec)} of {len(ran)} run decided, {len(wrong)} disagree with the truth"
              + (f" ({', '.join(wrong)})" if wrong else ""))
        for series in dict.fromkeys(f"{x['family']}/{x['series']}" for x in rows):
            sizes = [x["size"] for x in dec if f"{x['family']}/{x['series']}" == series]
            stop = [x["size"] for x in ran if f"{x['family']}/{x['series']}" == series and not decided(x[m])]
            print(f"  {series}: decided up to size {max(sizes) if sizes else '-'}"
                  + (f", fails at {min(stop)}" if stop else ""))
    big = [x["key"] for x in rows if x.get("truth") and (x.get("lower_bound") or 0) >= 10 * limit
           and decided(x.get("search")) and x["search"]["seconds"] <= r["timeout_s"]]
    print(f"decided by search with at least 10 x {limit:,} states: {', '.join(big) or 'none'}")
    print(f"search via {r.get('search_via')}; {r.get('measured', 0)} instances measured in this run")


def self_check() -> int:
    """The generators on small sizes: the standard ones give the shared instances; every
    instance reads; the enumerating analysis's verdict is the ground truth; afplan classify
    reads one."""
    problems = fam.check_standard(FOND)
    for p in problems:
        print("FAIL", p)
    print(f"standard generators against the shared p01..p08: {'ok' if not problems else 'DIFFER'}")
    small = {"blocksworld-ipc08": (3, 4), "tireworld": (5, 6, 7, 8), "triangle-tireworld": (1, 2, 3),
             "beam-walk": (1, 2), "doors": (1, 2)}
    with tempfile.TemporaryDirectory(prefix="afplan-fond-families-check-") as tmp:
        for inst in fam.instances(sizes=small):
            path = inst.write(Path(tmp))
            got = worker_enumerate(str(fam.domain_file(FOND, inst.family)), str(path))
            ok = got["complete"] and got["strong_cyclic"] == inst.truth
            problems += [] if ok else [inst.key]
            print(f"{'ok  ' if ok else 'FAIL'} {inst.key:34} truth {_yn(inst.truth):>3}  enumerated "
                  f"{_yn(got['strong_cyclic']):>3} over {got['states']} states"
                  + ("" if not inst.lower_bound else f" (at least {inst.lower_bound})"), flush=True)
            if inst.lower_bound and got["states"] < inst.lower_bound:
                problems.append(f"{inst.key}: fewer states than the lower bound")
        inst = fam.generate("tireworld", "stranded", 8)
        path = inst.write(Path(tmp))
        rec = classify(fam.domain_file(FOND, inst.family), path, 60, 2048, ("--depth", "inf", "--no-plan"))
        ok = verdict(rec) is False
        problems += [] if ok else ["afplan classify on tireworld/stranded/8"]
        print(f"{'ok  ' if ok else 'FAIL'} afplan classify --depth inf on {inst.key}: strong-cyclic "
              f"{_yn(verdict(rec))} ({rec.get('error', 'exit ' + str(rec['exit']))})")
    print("self-check:", "ok" if not problems else f"{len(problems)} FAILED: {', '.join(problems)}")
    return 0 if not problems else 1


FAMILY_BENCHMARK = Benchmark("fond-families", FAMILIES_DOC, measure_families, family_report, families_options,
                             quick={"only": ["triangle-tireworld", "tireworld"], "max_size": 10, "timeout": 20},
                             workers={"enumerate": worker_enumerate, "search": worker_search})


def main(argv: list[str]) -> int:
    if "--families" not in argv and "--self-check" not in argv and not ("--table" in argv):
        return run(BENCHMARK, __file__, argv)
    args = parse(FAMILY_BENCHMARK, __file__, argv)
    if args.self_check:
        return self_check()
    if args.table:
        path = Path(args.out or (args.results_dir or RESULTS) / "fond-families.json")
        r = earlier(path)
        if not r.get("instances"):
            raise SystemExit(f"bench/fond.py: no families results in {path}")
        print(family_table(r))
        return 0
    return run(FAMILY_BENCHMARK, __file__, argv)


BENCHMARK = Benchmark("fond", __doc__, measure_all, report, options,
                      quick={"only": ["doors"], "timeout": 20, "no_deep_alone": True})

if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
