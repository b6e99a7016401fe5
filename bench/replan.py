#!/usr/bin/env python3
"""Benchmark of replanning: "ground once, search many times" against fresh planner calls.

Not a timed test.  Every row is measured in this one run, as the median of ``--reps``
repetitions interleaved rep by rep (after one untimed warm-up of each variant), so drift on a
shared machine hits the variants alike.  Times are wall seconds and the CPU seconds of the
process tree (this process, the children it waited for, and the living descendants such as
unified-planning's fork server, read from /proc): the machine is shared, and CPU time is
what load does not inflate.

Rows:

1. Replan latency after a hazard, on the case study (problems/robot, the robot slid off its
   plan by the oil on c1_1: at c1_0, facing east, off-centre at n; the oil the camera saw
   known, the slippery class avoided, every action visible after empowering, robust mode,
   optimal config) and on seeded robot grids 5x6 .. 40x40 (15 % blocked, connected, start
   at the south-west corner, goal the north-east corner, the robot slid sideways off the
   middle of a shortest path onto the edge of a neighbouring cell, 5 % of the free cells oily):
   (a) afplan's fast path, ``Planner.plan`` with Route.AUTO on a Planner that has paid the
       one-time grounding (its stored answers cleared before each rep, so it searches);
   (b) a fresh unified-planning + Fast Downward call (Route.UP) on regenerated PDDL;
   (c) a fresh Fast Downward driver call (Route.DRIVER);
       (b) and (c) twice: as the product runs them with the optimal config ("shipped": LM-cut
       refuses the axioms of "not in a hazard source", so the Planner calls again with
       astar(blind())), and as one call with astar(blind()) ("1 call"); the targets are judged
       against the single call, the stricter baseline;
   (d) Fast Downward's search component alone on the same replan's task, translated once
       outside the timing: the ``downward`` binary reading that output.sas, with the config
       the fresh call ends up with.
2. A contingency lookup: the same query asked again of the same Planner (route "cache").
3. One case-study episode (run_game, Route.AUTO vs Route.UP), each in a fresh process:
   the first episode of the process and later ones; then episodes per second, a loop in one
   process vs a multiprocessing Pool of 2 (both after a warm-up episode).
4. ``afplan --help`` vs ``python -c pass`` (bench/foundation.py's measurement).
5. One-time grounding of the envelope task: Fast Downward's translator (GroundedTask.translate,
   its memo cleared) vs unified-planning's FastDownwardReachabilityGrounder on the same
   envelope PDDL (a fresh process per rep: import, parse and grounding reported apart).
6. The crossover: the same grounded query searched in process vs by the search binary
   (``grounded.IN_PROCESS_MAX_OPERATORS`` and ``IN_PROCESS_BUDGET`` patched), for the robust
   replan (guards: the binary runs astar(blind())) and for the plain one (no hazards: the
   binary runs astar(lmcut())).

Peak memory, one extra untimed run of each variant: for in-process work, tracemalloc's peak
(Python allocations of the call) and the process's peak RSS during the call (VmHWM after
resetting it through /proc/self/clear_refs); for child processes, the largest VmHWM of any
descendant, sampled from /proc every 2 ms (a child exec'd from a large parent would
inherit that parent's RSS in its ru_maxrss, VmHWM does not); for the search binary alone,
GNU time's maximum resident set size.

    .venv/bin/python bench/replan.py                       # everything (about half an hour)
    .venv/bin/python bench/replan.py --sizes case,5x6 --reps 3
    .venv/bin/python bench/replan.py --skip-up-above 100   # no fresh unified-planning call past 10x10

Prints a table, writes ``bench/results/replan.json``.
"""

from __future__ import annotations

import argparse
import cProfile
import io
import json
import os
import platform
import pstats
import random
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import threading
import time
import tracemalloc
from collections import deque
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
RESULTS = ROOT / "bench" / "results"
DOMAIN = ROOT / "domains" / "robot" / "domain.pddl"
CASE = "case"
SIZES = [CASE, "5x6", "10x10", "20x20", "40x40"]
BLIND = "astar(blind())"
MARK = "@@RESULT "
SNAPSHOT_ENV = "AFPLAN_BENCH_SNAPSHOT"  # set when running on a snapshot of a commit (--snapshot)
CLK = os.sysconf("SC_CLK_TCK")



# ---------------------------------------------------------------- processes: CPU and memory

def _proc_children() -> dict[int, list[tuple[int, list[str]]]]:
    kids: dict[int, list[tuple[int, list[str]]]] = {}
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            with open(f"/proc/{d}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        kids.setdefault(int(fields[1]), []).append((int(d), fields))
    return kids


def descendants(root: int | None = None) -> list[tuple[int, list[str]]]:
    """(pid, /proc/pid/stat fields after the command) of every living descendant."""
    kids, out, stack = _proc_children(), [], [root or os.getpid()]
    while stack:
        for pid, fields in kids.get(stack.pop(), ()):
            out.append((pid, fields))
            stack.append(pid)
    return out


def _living_cpu() -> float:
    """utime + stime + cutime + cstime of the living descendants (stat fields 14-17)."""
    return sum(sum(int(x) for x in f[11:15]) for _, f in descendants()) / CLK


def _own_cpu() -> float:
    s, c = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return s.ru_utime + s.ru_stime + c.ru_utime + c.ru_stime


def measure(fn):
    """(wall s, CPU s of the process tree, value) of ``fn()``."""
    living = _living_cpu()
    own = _own_cpu()
    start = time.perf_counter()
    value = fn()
    wall = time.perf_counter() - start
    own = _own_cpu() - own
    return wall, own + _living_cpu() - living, value


def _status_kib(pid: int | str, key: str) -> int | None:
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith(key + ":"):
                    return int(line.split()[1])
    except OSError:
        return None
    return None


def reset_hwm() -> bool:
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
        return True
    except OSError:
        return False


class TreePeak:
    """Samples the process tree every ``interval`` s: the largest VmHWM of any descendant
    started since, and the largest sum of VmRSS over this process and those descendants."""

    def __init__(self, interval: float = 0.002):
        self.interval, self.child_hwm_kib, self.tree_rss_kib = interval, 0, 0
        self.children_seen: set[int] = set()
        self._before = {pid for pid, _ in descendants()}  # long-lived ones (a fork server) are not the call's
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _run(self) -> None:
        while not self._stop.is_set():
            total = _status_kib("self", "VmRSS") or 0
            for pid, _ in descendants():
                if pid in self._before:
                    continue
                self.children_seen.add(pid)
                self.child_hwm_kib = max(self.child_hwm_kib, _status_kib(pid, "VmHWM") or 0)
                total += _status_kib(pid, "VmRSS") or 0
            self.tree_rss_kib = max(self.tree_rss_kib, total)
            self._stop.wait(self.interval)

    def __enter__(self) -> "TreePeak":
        self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        self._thread.join()


def memory_of(fn, python_heap: bool = True) -> dict:
    """Peak memory of one untimed ``fn()`` (see the module docstring)."""
    out: dict = {"rss_before_kib": _status_kib("self", "VmRSS")}
    if python_heap:
        tracemalloc.start()
        try:
            fn()
            out["tracemalloc_peak_kib"] = tracemalloc.get_traced_memory()[1] // 1024
        finally:
            tracemalloc.stop()
    hwm_ok = reset_hwm()
    with TreePeak() as peak:
        fn()
    out["self_peak_rss_kib"] = _status_kib("self", "VmHWM") if hwm_ok else None
    out["largest_child_hwm_kib"] = peak.child_hwm_kib or None
    out["tree_peak_rss_kib"] = peak.tree_rss_kib
    out["children"] = len(peak.children_seen)
    return out


def stats(samples: list[float]) -> dict:
    return {"median": statistics.median(samples), "min": min(samples), "max": max(samples),
            "samples": samples}


def run_worker(args: list[str], timeout: float | None = None) -> dict:
    """This script in a fresh process (``--worker ...``); its result line, parsed."""
    cmd = [sys.executable, str(Path(__file__).resolve()), "--worker", *args]
    try:
        done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return {"error": f"timed out after {timeout} s"}
    for line in reversed(done.stdout.splitlines()):
        if line.startswith(MARK):
            return json.loads(line[len(MARK):])
    return {"error": f"exit {done.returncode}: {(done.stderr or done.stdout)[-1500:]}"}


def emit(result: dict) -> None:
    print(MARK + json.dumps(result), flush=True)


# ---------------------------------------------------------------- the replans

def robot_grid():
    """The robot grid generator: authoring/robot_grid.py (render/robot_grid.py re-exports it)."""
    try:
        from antifragile_pddl.authoring import robot_grid as rg
    except ImportError:
        from antifragile_pddl.render import robot_grid as rg
    return rg


def _bfs(start, free):
    rg = robot_grid()

    parent = {start: None}
    queue = deque([start])
    while queue:
        c = queue.popleft()
        for d, (dx, dy) in rg.DELTA.items():
            n = (c[0] + dx, c[1] + dy)
            if n in free and n not in parent:
                parent[n] = (c, d)
                queue.append(n)
    return parent


def make_grid(w: int, h: int, seed: int):
    """A seeded w x h map: 15 % blocked, every free cell connected, 5 % of the free cells oily."""
    rg = robot_grid()

    cells = [(x, y) for y in range(h) for x in range(w)]
    start, goal = (0, 0), (w - 1, h - 1)
    for attempt in range(10_000):
        rng = random.Random(f"replan-{w}x{h}-seed{seed}-try{attempt}")
        blocked = set(rng.sample([c for c in cells if c not in (start, goal)], round(0.15 * w * h)))
        free = set(cells) - blocked
        parent = _bfs(start, free)
        if len(parent) == len(free):
            break
    else:
        raise RuntimeError(f"no connected {w}x{h} grid")
    path = [goal]
    while parent[path[-1]] is not None:
        path.append(parent[path[-1]][0])
    path.reverse()
    inner = sorted(free - {start, goal})
    oil = set(rng.sample(inner, max(1, round(0.05 * len(inner)))))
    grid = rg.GridMap(w, h, frozenset(blocked), {s: frozenset() for s in rg.SURFACES})
    return grid, start, goal, path, parent, oil, attempt


def build_case(name: str, seed: int) -> dict:
    """The replan after a hazard: knowledge, displaced belief state, goal, mode."""
    from antifragile_pddl.agent.knowledge import Knowledge
    from antifragile_pddl.authoring.policy import Mode
    from antifragile_pddl.pddl import model as m
    rg = robot_grid()

    pos = {"at", "facing", "fine-pos"}
    if name == CASE:
        from antifragile_pddl.agent.episode import load

        scenario = load(str(DOMAIN), None)
        authored, problem = scenario.authored, scenario.problem
        # As in the case study's first mission: (move c1_1 c2_1 east) on the oil slid the
        # robot south into c1_0, on its north edge; the camera saw the spill A.
        seen = [m.Atom("oil", (c,)) for c in ("c1_0", "c1_1", "c2_0", "c2_1", "c3_0", "c3_1")]
        at, heading, offset, goal_cell = "c1_0", "east", "n", "c4_0"
        info = {"cells": 30, "displaced": "c1_1 -> c1_0 (slid south), facing east, fine-pos n",
                "goal": goal_cell, "known oil": len(seen)}
    else:
        from antifragile_pddl.authoring.declarations import read_authored

        w, h = (int(x) for x in name.split("x"))
        grid, start, goal, path, parent, oil, attempt = make_grid(w, h, seed)
        mid = path[len(path) // 2]
        heading = parent[path[len(path) // 2 + 1]][1]
        back = tuple(-x for x in rg.DELTA[heading])
        for d in rg.DIRS:  # slide at right angles to the heading, into a free neighbour
            n = (mid[0] + rg.DELTA[d][0], mid[1] + rg.DELTA[d][1])
            if d != heading and rg.DELTA[d] != back and grid.free(n):
                break
        else:
            raise RuntimeError(f"{name}: no free cell beside {mid}")
        oil.add(mid)
        authored = read_authored(DOMAIN)
        goal_cell = rg.cell(*goal)
        problem = rg.problem(f"replan-{name}", grid, start, "north", m.Atom("at", (goal_cell,)))
        seen = [m.Atom("oil", (rg.cell(*c),)) for c in sorted(oil)]
        at, offset = rg.cell(*n), {"north": "s", "south": "n", "east": "w", "west": "e"}[d]
        info = {"cells": w * h, "blocked": len(grid.blocked), "grid_attempt": attempt,
                "start": rg.cell(*start), "goal": goal_cell, "shortest_path_moves": len(path) - 1,
                "displaced": f"{rg.cell(*mid)} -> {at} (slid {d}), facing {heading}, fine-pos {offset}",
                "known oil": len(seen)}
    static = [a for a in problem.init if a.predicate not in pos]
    state = frozenset(static + seen + [m.Atom("at", (at,)), m.Atom("facing", (heading,)),
                                       m.Atom("fine-pos", (offset,)), m.Atom("fine-sensors-on")])
    knowledge = Knowledge.initial(authored, problem, state, frozenset(authored.visibility_predicates))
    for h in authored.hazards:  # the slippery class, as the agent learns it
        knowledge = knowledge.plan_around(h.name)
    return {"name": name, "authored": authored, "problem": problem, "knowledge": knowledge,
            "state": state, "goal": m.Atom("at", (goal_cell,)), "mode": Mode.ROBUST, "info": info}


def new_planner(case: dict, route, config: str = "optimal"):
    from antifragile_pddl.agent.planner import Planner
    from antifragile_pddl.planning.solve import PlanRequest

    return Planner.for_scenario(case["authored"], case["problem"], PlanRequest(config=config, route=route))


def replan(planner, case: dict):
    return planner.plan(case["knowledge"], case["state"], case["goal"], case["mode"])


def forget(planner) -> None:
    """Drop the Planner's stored answers, so the next query searches (the grounding stays)."""
    for name in ("_answers", "_asked"):  # per query, and per question asked
        answers = getattr(planner, name, None)
        if answers is not None:
            answers.clear()


def planned_info(p) -> dict:
    return {"engine": p.engine, "route": p.route, "guarantee": p.guarantee.value if p.guarantee else None,
            "plan_length": len(p.plan) if p.plan is not None else None,
            "cost": p.plan.cost if p.plan is not None else None, "planner_s": p.planner_s,
            "failure": p.failure}


def profile(fn, top: int = 30) -> list[str]:
    prof = cProfile.Profile()
    prof.enable()
    fn()
    prof.disable()
    out = io.StringIO()
    pstats.Stats(prof, stream=out).sort_stats("cumulative").print_stats(top)
    lines = [ln.rstrip() for ln in out.getvalue().splitlines() if ln.strip()]
    root = str(ROOT) + "/"
    return [ln.replace(root, "") for ln in lines]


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
            code, _, _, log = self.once()
            if code == 0:
                self.config = name
                break
            self.refused.append(f"{name}: exit {code}")
        assert self.config is not None, self.refused
        self.cost = _sas_plan_cost(work / "sas_plan")

    def command(self) -> list[str]:
        return [self.binary, *self.args, "--internal-plan-file", "sas_plan"]

    def once(self):
        with open(self.work / "output.sas", "rb") as src, tempfile.TemporaryFile("w+") as log:
            start = time.perf_counter()
            proc = subprocess.Popen(self.command(), cwd=self.work, stdin=src, stdout=log, stderr=subprocess.STDOUT)
            _, status, usage = os.wait4(proc.pid, 0)
            wall = time.perf_counter() - start
            log.seek(0)
            return os.waitstatus_to_exitcode(status), wall, usage.ru_utime + usage.ru_stime, log.read()

    def peak_kib(self) -> int | None:
        if not Path("/usr/bin/time").exists():
            return None
        with open(self.work / "output.sas", "rb") as src:
            done = subprocess.run(["/usr/bin/time", "-f", "%M", *self.command()], cwd=self.work, stdin=src,
                                  capture_output=True, text=True)
        return int(done.stderr.strip().splitlines()[-1])


def _sas_plan_cost(path: Path):
    for line in reversed(path.read_text().splitlines()):
        if line.startswith("; cost = "):
            return int(line.split()[3])
    return None


def bench_replan(case: dict, reps: int, do_up: bool, work: Path) -> dict:
    """Rows 1, 2 and 6 for one case."""
    from antifragile_pddl.planning import grounded
    from antifragile_pddl.planning.solve import Route

    name = case["name"]
    out: dict = {"case": name, **case["info"]}
    grounded._TRANSLATED.clear()

    # (a) cold: the first replan of a Planner in a fresh state pays the grounding
    auto = new_planner(case, Route.AUTO)
    wall, cpu, p = measure(lambda: replan(auto, case))
    gt = auto._grounding(case["knowledge"])
    out["a_first_replan"] = {"wall": wall, "cpu": cpu, **planned_info(p)}
    out["grounding_s_in_first_replan"] = gt.seconds if gt else None
    out["envelope_sas"] = ({"variables": len(gt.sas.variables), "operators": len(gt.sas.operators),
                            "axiom_rules": len(gt.sas.rules)} if gt else None)
    faults0 = len(getattr(auto, "faults", []))

    variants = {"a": lambda: (forget(auto), replan(auto, case))[1]}
    planners = {}
    fresh = [("c_shipped", Route.DRIVER, "optimal"), ("c_1call", Route.DRIVER, BLIND)]
    if do_up:
        fresh = [("b_shipped", Route.UP, "optimal"), ("b_1call", Route.UP, BLIND)] + fresh
    for key, route, config in fresh:
        planners[key] = new_planner(case, route, config)
        variants[key] = (lambda pl: lambda: replan(pl, case))(planners[key])
    alone = SearchAlone(case, work / name / "d")
    out["d_config"], out["d_refused"] = alone.config, alone.refused
    out["d_translate_once_s"], out["d_sas_bytes"], out["d_cost"] = alone.translate_s, alone.sas_bytes, alone.cost

    samples = {k: {"wall": [], "cpu": []} for k in [*variants, "d", "lookup"]}
    info, last = {}, {}
    for rep in range(reps + 1):  # rep 0: the warm-up of each variant
        for key, fn in variants.items():
            wall, cpu, p = measure(fn)
            info[key] = planned_info(p)
            last[key] = wall
            if rep:
                samples[key]["wall"].append(wall)
                samples[key]["cpu"].append(cpu)
        code, wall, cpu, log = alone.once()
        assert code == 0, log[-2000:]
        last["d"] = wall
        if rep:
            samples["d"]["wall"].append(wall)
            samples["d"]["cpu"].append(cpu)
        # 2. the same query again: the Planner's stored answer (median of 20 lookups, or of 3
        # when one takes more than 50 ms)
        looks = [measure(lambda: replan(auto, case))]
        looks += [measure(lambda: replan(auto, case)) for _ in range(19 if looks[0][0] < 0.05 else 2)]
        info["lookup"] = planned_info(looks[-1][2])
        last["lookup"] = statistics.median(x[0] for x in looks)
        if rep:
            samples["lookup"]["wall"].append(statistics.median(x[0] for x in looks))
            samples["lookup"]["cpu"].append(statistics.median(x[1] for x in looks))
        print(f"   {name} {'rep ' + str(rep) if rep else 'warm-up'}/{reps}: "
              + " ".join(f"{k}={v:.4f}" for k, v in last.items()), flush=True)
    out["faults_during_reps"] = list(getattr(auto, "faults", []))[faults0:]
    out["samples"] = samples
    out["median_wall"] = {k: statistics.median(v["wall"]) for k, v in samples.items()}
    out["median_cpu"] = {k: statistics.median(v["cpu"]) for k, v in samples.items()}
    out["planned"] = info
    costs = {k: v["cost"] for k, v in info.items() if k != "lookup"}
    out["same_cost"] = len(set(costs.values())) == 1
    out["costs"] = costs
    m = out["median_wall"]
    div = lambda x, y: x / y if x is not None and y else None  # noqa: E731
    out["ratios_wall"] = {f"{k}/a": div(m[k], m["a"]) for k in m if k not in ("a", "lookup")}
    mc = out["median_cpu"]
    out["ratios_cpu"] = {f"{k}/a": div(mc[k], mc["a"]) for k in mc if k not in ("a", "lookup")}

    # a new Planner in the same process (its grounding memoised): what a later episode's first replan pays
    wall, cpu, p = measure(lambda: replan(new_planner(case, Route.AUTO), case))
    out["a_new_planner_memoised_grounding"] = {"wall": wall, "cpu": cpu, **planned_info(p)}
    out["profile_new_planner"] = profile(lambda: replan(new_planner(case, Route.AUTO), case))

    # memory, one untimed run each
    mem = {"a": memory_of(variants["a"]), "lookup": memory_of(lambda: replan(auto, case))}
    for key in planners:
        mem[key] = memory_of(variants[key], python_heap=False)
    mem["d"] = {"gnu_time_max_rss_kib": alone.peak_kib()}
    out["memory"] = mem
    out["profile_a"] = profile(variants["a"])
    n_look = max(1, min(200, int(0.5 / max(out["median_wall"]["lookup"], 1e-6))))  # about half a second
    out["profile_lookup"] = [f"{n_look} lookups"] + profile(lambda: [replan(auto, case) for _ in range(n_look)])

    # 6. the crossover, on the grounded query itself
    out["crossover"] = crossover(auto, case, gt, reps) if gt else {"error": "no grounding"}
    return out


def crossover(planner, case: dict, gt, reps: int) -> dict:
    from antifragile_pddl.authoring.compiler import ActionSet
    from antifragile_pddl.planning import grounded
    from antifragile_pddl.planning.results import search_config

    k = case["knowledge"]
    queries = {"robust": (k.hazards_to_avoid(), BLIND), "plain": ((), "optimal")}
    saved = grounded.IN_PROCESS_MAX_OPERATORS, grounded.IN_PROCESS_BUDGET
    forced = {"binary": (0, saved[1]), "in_process": (10 ** 9, 10 ** 9)}
    out: dict = {"enabled_note": "search binary: the stored translation rewritten for the query, "
                                 "written as output.sas, Fast Downward's search binary on it"}
    try:
        for qname, (avoid, config) in queries.items():
            try:
                q = planner._query(k, case["state"], case["goal"], ActionSet.VISIBLE, avoid)
            except Exception as e:  # noqa: BLE001 - a private API of the product: say what broke
                out[qname] = {"error": f"Planner._query: {type(e).__name__}: {e}"}
                continue
            if q is None:
                out[qname] = {"error": "the grounded task cannot express this query"}
                continue
            cfg = search_config(config)
            res: dict = {"binary_config": config, "guards": len(q.avoid),
                         "enabled_operators": sum(1 for o in gt.sas.operators if o.schema in q.schemas)}
            samples = {f: [] for f in forced}
            for rep in range(reps + 1):
                for f, (max_ops, budget) in forced.items():
                    grounded.IN_PROCESS_MAX_OPERATORS, grounded.IN_PROCESS_BUDGET = max_ops, budget
                    wall, cpu, r = measure(lambda: gt.solve(q, cfg))
                    if r is None:
                        res[f"{f}_error"] = "solve answered None"
                        continue
                    res[f"{f}_engine"], res[f"{f}_status"] = r.engine, r.status.value
                    res[f"{f}_plan_length"] = len(r.plan.steps) if r.plan is not None else None
                    if rep:
                        samples[f].append(wall)
                    else:
                        res[f"{f}_first_s"] = wall  # in process: builds the successor generator once
            res["samples_wall"] = samples
            res["median_wall"] = {f: statistics.median(s) if s else None for f, s in samples.items()}
            b, i = res["median_wall"]["binary"], res["median_wall"]["in_process"]
            res["faster"] = None if b is None or i is None else ("in_process" if i < b else "binary")
            out[qname] = res
    finally:
        grounded.IN_PROCESS_MAX_OPERATORS, grounded.IN_PROCESS_BUDGET = saved
    out["default_in_process_max_operators"] = saved[0]
    out["default_in_process_budget"] = saved[1]
    return out


# ---------------------------------------------------------------- 5. one-time grounding

def bench_grounding(case: dict, reps: int, do_up: bool, seed: int, up_timeout: float) -> dict:
    from antifragile_pddl.authoring.envelope import envelope
    from antifragile_pddl.planning import grounded

    out: dict = {"case": case["name"], "cells": case["info"]["cells"]}
    samples = {"envelope_build": [], "fd_translate": [], "up_total": [], "up_parse": [], "up_ground": [],
               "up_import": []}
    up_runs = []
    for rep in range(reps + 1):
        wall, _, env = measure(lambda: envelope(case["authored"], case["problem"]))
        grounded._TRANSLATED.clear()
        wall_t, cpu_t, gt = measure(lambda: grounded.GroundedTask.translate(env))
        if rep:
            samples["envelope_build"].append(wall)
            samples["fd_translate"].append(wall_t)
            samples.setdefault("fd_translate_cpu", []).append(cpu_t)
        if do_up and rep:  # a fresh process each time: no warm-up to discard
            r = run_worker(["upground", case["name"], str(seed)], up_timeout)
            up_runs.append(r)
            if "error" not in r:
                for k in ("total", "parse", "ground", "import"):
                    samples[f"up_{k}"].append(r[f"{k}_s"])
        print(f"   grounding {case['name']} rep {rep}/{reps}: translate {wall_t:.3f}"
              + (f", UP {up_runs[-1].get('total_s', up_runs[-1].get('error'))}" if do_up and rep else ""),
              flush=True)
    out["fd_operators"], out["fd_variables"] = len(gt.sas.operators), len(gt.sas.variables)
    grounded._TRANSLATED.clear()
    out["fd_memory"] = memory_of(lambda: (grounded._TRANSLATED.clear(), grounded.GroundedTask.translate(env)),
                                 python_heap=False)
    out["samples"] = {k: v for k, v in samples.items() if v}
    out["median"] = {k: statistics.median(v) for k, v in samples.items() if v}
    out["up_runs"] = up_runs
    if not do_up:
        out["up_skipped"] = True
    elif up_runs and "error" not in up_runs[-1]:
        out["up_actions"] = up_runs[-1]["actions"]
        out["up_peak_rss_kib"] = max(r["vmhwm_kib"] for r in up_runs if "error" not in r)
    return out


def worker_upground(name: str, seed: int) -> None:
    """unified-planning's FastDownwardReachabilityGrounder on the envelope PDDL, in this process."""
    import warnings

    from antifragile_pddl.authoring.envelope import envelope
    from antifragile_pddl.pddl.writer import write_domain, write_problem

    case = build_case(name, seed)
    env = envelope(case["authored"], case["problem"])
    with tempfile.TemporaryDirectory(prefix="afplan-bench-upground-") as tmp:
        d = Path(tmp)
        (d / "domain.pddl").write_text(write_domain(env.domain))
        (d / "problem.pddl").write_text(write_problem(env.problem, env.domain))
        t0 = time.perf_counter()
        import unified_planning.shortcuts as up
        from unified_planning.engines import CompilationKind
        from unified_planning.io import PDDLReader
        import up_fast_downward  # noqa: F401 - its engines, timed with the import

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
    emit({"import_s": t1 - t0, "parse_s": t2 - t1, "ground_s": t3 - t2, "total_s": t3 - t1,
          "actions": len(result.problem.actions), "vmhwm_kib": _status_kib("self", "VmHWM")})


# ---------------------------------------------------------------- 3. episodes

def _scenario():
    from antifragile_pddl.agent.episode import load

    return load(str(DOMAIN), None)


def _episode(scenario, route_name: str, seed=None):
    from antifragile_pddl.agent.design import Design
    from antifragile_pddl.agent.episode import options_for, run_game
    from antifragile_pddl.planning.solve import PlanRequest, Route

    request = PlanRequest(config="optimal", route=Route(route_name))
    return run_game(scenario, options_for(scenario, Design.ANTIFRAGILE), request, seed=seed)


def worker_episodes(route_name: str, n: int) -> None:
    """``n`` episodes of the case study in this (fresh) process; the first pays the one-time costs."""
    t0 = time.perf_counter()
    scenario = _scenario()
    load_s = time.perf_counter() - t0
    runs = []
    for _ in range(n):
        wall, cpu, r = measure(lambda: _episode(scenario, route_name))
        routes: dict[str, int] = {}
        for e in r.trace.events:
            if e.get("type") == "plan":
                routes[e.get("route", "")] = routes.get(e.get("route", ""), 0) + 1
        runs.append({"wall": wall, "cpu": cpu, "achieved": r.all_achieved, "stopped": r.stopped,
                     "plan_routes": routes, "elapsed_s": r.elapsed_s})
    emit({"load_s": load_s, "runs": runs, "vmhwm_kib": _status_kib("self", "VmHWM")})


_POOL_SCENARIO = None


def _pool_init() -> None:
    global _POOL_SCENARIO
    _POOL_SCENARIO = _scenario()
    _episode(_POOL_SCENARIO, "auto", 0)  # warm: this process's grounding


def _pool_episode(seed: int) -> bool:
    return _episode(_POOL_SCENARIO, "auto", seed).all_achieved


def worker_rate(n: int, reps: int) -> None:
    """Episodes per second: a loop in this process vs a Pool of 2, interleaved rep by rep."""
    import multiprocessing

    _pool_init()  # this process warm too (the pool's children fork from it)
    pool = multiprocessing.get_context("fork").Pool(2, initializer=_pool_init)
    pool.map(_pool_episode, [0, 0], chunksize=1)
    single, double, achieved = [], [], []
    try:
        for rep in range(reps):
            seeds = [1000 * rep + i for i in range(1, n + 1)]
            start = time.perf_counter()
            achieved += [_pool_episode(s) for s in seeds]
            single.append(n / (time.perf_counter() - start))
            start = time.perf_counter()
            achieved += pool.map(_pool_episode, seeds, chunksize=1)
            double.append(n / (time.perf_counter() - start))
    finally:
        pool.close()
        pool.join()
    emit({"episodes_per_rep": n, "single_eps": single, "pool2_eps": double, "all_achieved": all(achieved)})


def bench_episodes(reps: int, n_rate: int) -> dict:
    auto_n, up_n = 4, 2
    runs = {"auto": [], "up": []}
    for rep in range(reps):
        for route, n in (("auto", auto_n), ("up", up_n)):
            r = run_worker(["episodes", route, str(n)])
            if "error" in r:
                runs[route].append(r)
                print(f"   episode {route} rep {rep + 1}: {r['error'][:300]}", flush=True)
                continue
            runs[route].append(r)
            print(f"   episode {route} rep {rep + 1}/{reps}: " + " ".join(
                f"{x['wall']:.3f}s/{x['cpu']:.3f}cpu" for x in r["runs"]), flush=True)

    def pick(route: str, which: str, kind: str) -> list[float]:
        out = []
        for r in runs[route]:
            if "error" in r:
                continue
            xs = r["runs"][:1] if which == "first" else r["runs"][1:]
            out += [x[kind] for x in xs]
        return out

    out: dict = {"auto_episodes_per_process": auto_n, "up_episodes_per_process": up_n, "workers": runs}
    for route in runs:
        for which in ("first", "later"):
            for kind in ("wall", "cpu"):
                xs = pick(route, which, kind)
                if xs:
                    out[f"{route}_{which}_{kind}"] = stats(xs)
    out["all_achieved"] = all(x["achieved"] for r in runs.values() for w in r if "error" not in w
                              for x in w["runs"])
    out["plan_routes"] = {route: [w["runs"][-1]["plan_routes"] for w in r if "error" not in w][:1]
                          for route, r in runs.items()}
    rate = run_worker(["rate", str(n_rate), str(reps)])
    out["rate"] = rate
    if "error" not in rate:
        out["single_eps"], out["pool2_eps"] = stats(rate["single_eps"]), stats(rate["pool2_eps"])
        out["pool2_over_single"] = out["pool2_eps"]["median"] / out["single_eps"]["median"]
        print(f"   episodes/s: single {out['single_eps']['median']:.2f}, pool of 2 {out['pool2_eps']['median']:.2f}",
              flush=True)
    else:
        print(f"   episodes/s: {rate['error'][:300]}", flush=True)
    return out


# ---------------------------------------------------------------- 4. afplan --help

def bench_help(reps: int) -> dict:
    sys.path.insert(0, str(HERE))
    try:
        import foundation
    finally:
        sys.path.pop(0)
    with tempfile.TemporaryDirectory(prefix="afplan-bench-help-") as tmp:
        return foundation.bench_help(reps, Path(tmp))


# ---------------------------------------------------------------- the report

def machine() -> dict:
    from antifragile_pddl.experiments.results import cpu_model

    model = cpu_model()
    import antifragile_pddl

    snapshot = os.environ.get(SNAPSHOT_ENV)
    if snapshot:
        commit, dirty = snapshot, False
    else:
        try:
            commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
                                    text=True).stdout.strip()
            dirty = bool(subprocess.run(["git", "status", "--porcelain", "--", "antifragile_pddl"], cwd=ROOT,
                                        capture_output=True, text=True).stdout.strip())
        except OSError:
            commit, dirty = None, None
    return {"cpus": os.cpu_count(), "cpus_usable": len(os.sched_getaffinity(0)), "cpu_model": model,
            "python": platform.python_version(), "platform": platform.platform(),
            "git_head": commit, "product_uncommitted_changes": dirty, "snapshot": bool(snapshot),
            "product_path": str(Path(antifragile_pddl.__file__).parent),
            "PYTHONDONTWRITEBYTECODE": os.environ.get("PYTHONDONTWRITEBYTECODE")}


def _f(x, spec: str = ".3f", scale: float = 1.0) -> str:
    return "-" if x is None else format(x * scale, spec)


def _kib(x) -> str:
    return "-" if not x else f"{x / 1024:.0f}"


def verdicts(r: dict) -> list[dict]:
    """Each target of the issue: what was measured, met or not, on wall time and on CPU time
    (the machine is shared: wall time carries the other load, CPU time much less)."""
    out: list[dict] = []

    def add(target, wall, met_wall, cpu=None, met_cpu=None):
        out.append({"target": target, "wall": wall, "met_wall": met_wall, "cpu": cpu, "met_cpu": met_cpu})

    rep = {x["case"]: x for x in r["replan"] if "error" not in x}
    case = rep.get(CASE)
    if case:
        q, qc = case["ratios_wall"], case["ratios_cpu"]
        for key, label, target in (("c_1call/a", "case: replan >= 20x faster than a fresh driver call", 20.0),
                                   ("b_1call/a", "case: replan >= 40x faster than a fresh UP call", 40.0)):
            v, vc = q.get(key), qc.get(key)
            shipped = q.get(key.replace("1call", "shipped"))
            add(label, "not measured" if v is None else f"{v:.1f}x (as shipped, 2 calls: {_f(shipped, '.1f')}x)",
                None if v is None else v >= target, None if vc is None else f"{vc:.1f}x",
                None if vc is None else vc >= target)
        m, mc = case["median_wall"], case["median_cpu"]
        add("case: replan no slower than the search component alone",
            f"a {m['a'] * 1e3:.1f} ms vs d {m['d'] * 1e3:.1f} ms", m["a"] <= m["d"],
            f"a {mc['a'] * 1e3:.1f} ms vs d {mc['d'] * 1e3:.1f} ms", mc["a"] <= mc["d"])
    big = rep.get("40x40")
    if big:
        v, vc = big["ratios_wall"].get("c_1call/a"), big["ratios_cpu"].get("c_1call/a")
        add("40x40: replan >= 5x faster than a fresh driver call",
            f"{_f(v, '.2f')}x (as shipped, 2 calls: {_f(big['ratios_wall'].get('c_shipped/a'), '.2f')}x)",
            None if v is None else v >= 5.0, f"{_f(vc, '.2f')}x", None if vc is None else vc >= 5.0)
    if rep:
        key = CASE if case else next(iter(rep))
        look, look_c = rep[key]["median_wall"]["lookup"], rep[key]["median_cpu"]["lookup"]
        worst = max(x["median_wall"]["lookup"] for x in rep.values())
        add("contingency lookup < 1 ms", f"{key} {look * 1e3:.3f} ms (largest of all cases {worst * 1e3:.3f} ms)",
            look < 0.001, f"{look_c * 1e3:.3f} ms", look_c < 0.001)
    ep = r.get("episodes") or {}
    for which in ("first", "later"):
        a, u = ep.get(f"auto_{which}_wall"), ep.get(f"up_{which}_wall")
        ac, uc = ep.get(f"auto_{which}_cpu"), ep.get(f"up_{which}_cpu")
        if a and u:
            ratio, ratio_c = u["median"] / a["median"], uc["median"] / ac["median"]
            add(f"episode >= 100x faster than --route up ({which} episode of a process)",
                f"{ratio:.0f}x ({a['median']:.3f} s vs {u['median']:.2f} s)", ratio >= 100,
                f"{ratio_c:.0f}x ({ac['median']:.3f} s vs {uc['median']:.2f} s)", ratio_c >= 100)
    for which in ("first", "later"):
        c = ep.get(f"auto_{which}_cpu")
        if c:
            add(f"episode < 0.25 s CPU, aim ({which} episode of a process)", "", None,
                f"{c['median']:.3f} s", c["median"] < 0.25)
    h = r.get("help")
    if h:
        med = h["afplan --help"]["median"]
        add("afplan --help < 0.3 s", f"{med:.3f} s (cached bytecode {h['afplan --help, bytecode cached']['median']:.3f} s;"
            f" python -c pass {h['python -c pass']['median']:.3f} s)", med < 0.3)
    return out


def report(r: dict) -> None:
    mc = r["machine"]
    print()
    print(f"afplan replanning benchmark -- {mc['cpus']} cores ({mc['cpus_usable']} usable), {mc['cpu_model']}, "
          f"Python {mc['python']}, {mc['platform']}")
    where = (f"product: commit {mc['git_head']} (a snapshot of it)" if mc.get("snapshot") else
             f"git {mc['git_head']}{' + uncommitted product changes' if mc['product_uncommitted_changes'] else ''}")
    print(f"{where}; "
          f"load {r['load_average_before'][0]:.2f} -> {r['load_average_after'][0]:.2f}; medians of {r['reps']} "
          f"interleaved reps after a warm-up; skip fresh UP above {r['skip_up_above']} cells, UP's grounder above "
          f"{r['skip_up_ground_above']}")
    print()
    print("1. Replan after a hazard (optimal config, robust, every action visible), wall; ratios of medians")
    print()
    print("| case | cells | grounding (s) | (a) fast path (ms) | engine of (a) | (b) fresh UP, shipped / 1 call (s) "
          "| (c) fresh driver, shipped / 1 call (s) | (d) search alone (ms) | (c)/(a) | (b)/(a) | (d)/(a) "
          "| (a) CPU (ms) | CPU ratios (c)/(a), (b)/(a), (d)/(a), 1 call | same cost |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for x in r["replan"]:
        if "error" in x:
            print(f"| {x['case']} | error: {x['error'][:200]} |")
            continue
        m, q, qc = x["median_wall"], x["ratios_wall"], x["ratios_cpu"]
        eng = x["planned"]["a"]["engine"]
        b = f"{_f(m.get('b_shipped'), '.2f')} / {_f(m.get('b_1call'), '.2f')}" if "b_1call" in m else "skipped"
        bq = (f"{_f(q.get('b_shipped/a'), '.0f')} / {_f(q.get('b_1call/a'), '.0f')}" if "b_1call/a" in q
              else "skipped")
        print(f"| {x['case']} | {x['cells']} | {_f(x['grounding_s_in_first_replan'], '.2f')} | "
              f"{_f(m['a'], '.1f', 1e3)} | {eng} | {b} | {_f(m['c_shipped'], '.2f')} / {_f(m['c_1call'], '.2f')} | "
              f"{_f(m['d'], '.1f', 1e3)} ({x['d_config']}) | {_f(q['c_shipped/a'], '.1f')} / {_f(q['c_1call/a'], '.1f')} | "
              f"{bq} | {_f(q['d/a'], '.2f')} | {_f(x['median_cpu']['a'], '.1f', 1e3)} | "
              f"{_f(qc.get('c_1call/a'), '.1f')}, {_f(qc.get('b_1call/a'), '.1f')}, {_f(qc.get('d/a'), '.2f')} | "
              f"{x['same_cost']} |")
    print()
    print("   ratios are shipped / 1 call.  (a) first replan incl. grounding; (a) of a new Planner whose grounding")
    print("   the process has memoised; faults the fast path recorded:")
    for x in r["replan"]:
        if "error" in x:
            continue
        f, n = x["a_first_replan"], x["a_new_planner_memoised_grounding"]
        faults = x["faults_during_reps"]
        print(f"   {x['case']} (load {x['load_average'][0][0]:.1f} -> {x['load_average'][1][0]:.1f}): first {f['wall']:.2f} s; new Planner {n['wall'] * 1e3:.1f} ms; "
              f"envelope SAS {x['envelope_sas']}; faults per rep: "
              f"{len(faults) // max(1, r['reps'] + 1)} {sorted(set(faults))[:2] if faults else ''}")
    print()
    print("2. Contingency lookup (the same query again, route 'cache')")
    print()
    print("| case | lookup (ms) | route | CPU (ms) | tracemalloc peak (KiB) |")
    print("|---|---|---|---|---|")
    for x in r["replan"]:
        if "error" in x:
            continue
        print(f"| {x['case']} | {x['median_wall']['lookup'] * 1e3:.3f} | {x['planned']['lookup']['route']} | "
              f"{x['median_cpu']['lookup'] * 1e3:.3f} | {x['memory']['lookup'].get('tracemalloc_peak_kib')} |")
    print()
    print("   peak memory of one replan, MiB: (a) tracemalloc peak / process peak RSS during the call; (b), (c) the")
    print("   largest descendant's VmHWM; (d) GNU time max RSS of the search binary")
    print()
    print("| case | (a) tracemalloc | (a) process RSS | (a) largest child | (b) UP 1 call | (c) driver 1 call | (d) search |")
    print("|---|---|---|---|---|---|---|")
    for x in r["replan"]:
        if "error" in x:
            continue
        mm = x["memory"]
        tm = mm['a'].get('tracemalloc_peak_kib')
        print(f"| {x['case']} | {'-' if tm is None else f'{tm / 1024:.2f}'} | {_kib(mm['a'].get('self_peak_rss_kib'))} | "
              f"{_kib(mm['a'].get('largest_child_hwm_kib'))} | "
              f"{_kib(mm.get('b_1call', {}).get('largest_child_hwm_kib')) if 'b_1call' in mm else 'skipped'} | "
              f"{_kib(mm['c_1call'].get('largest_child_hwm_kib'))} | {_kib(mm['d'].get('gnu_time_max_rss_kib'))} |")
    print()
    print("3. Case-study episode (run_game), each measured in a fresh process")
    print()
    ep = r.get("episodes") or {}
    print("| episode | wall (s) | CPU of the tree (s) |")
    print("|---|---|---|")
    for route in ("auto", "up"):
        for which in ("first", "later"):
            w, c = ep.get(f"{route}_{which}_wall"), ep.get(f"{route}_{which}_cpu")
            if w:
                label = "default route (auto)" if route == "auto" else "--route up"
                print(f"| {label}, {which} in its process | {w['median']:.3f} | {c['median']:.3f} |")
    if "single_eps" in ep:
        print(f"| episodes/s, one process | {ep['single_eps']['median']:.2f} | |")
        print(f"| episodes/s, Pool of 2 | {ep['pool2_eps']['median']:.2f} (x{ep['pool2_over_single']:.2f}) | |")
    print()
    h = r.get("help")
    if h:
        print("4. Start-up (bench/foundation.py's measurement)")
        print()
        print("| command | median (s) | min | max |")
        print("|---|---|---|---|")
        for k, v in h.items():
            print(f"| {k} | {v['median']:.3f} | {v['min']:.3f} | {v['max']:.3f} |")
        print()
    print("5. One-time grounding of the envelope (wall s)")
    print()
    print("| case | envelope build | FD translator (GroundedTask.translate) | its CPU | operators | translator peak RSS (MiB) "
          "| UP import | UP parse | UP grounder | UP parse+ground | UP actions | UP peak RSS (MiB) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for g in r["grounding"]:
        if "error" in g:
            print(f"| {g['case']} | error: {g['error'][:200]} |")
            continue
        md = g["median"]
        up = (f"{_f(md.get('up_import'), '.2f')} | {_f(md.get('up_parse'), '.2f')} | {_f(md.get('up_ground'), '.2f')} | "
              f"{_f(md.get('up_total'), '.2f')} | {g.get('up_actions', '-')} | {_kib(g.get('up_peak_rss_kib'))}"
              if not g.get("up_skipped") else "skipped | skipped | skipped | skipped | - | -")
        print(f"| {g['case']} | {md['envelope_build'] * 1e3:.1f} ms | {md['fd_translate']:.3f} | {md['fd_translate_cpu']:.3f} | "
              f"{g['fd_operators']} | {_kib(g['fd_memory'].get('largest_child_hwm_kib'))} | {up} |")
    print()
    print("6. Crossover: the same grounded query, in process vs the search binary (wall ms)")
    print()
    print("| case | query | enabled operators | in process | its first call | search binary | binary config | faster |")
    print("|---|---|---|---|---|---|---|---|")
    for x in r["replan"]:
        if "error" in x:
            continue
        for qname in ("robust", "plain"):
            c = x["crossover"].get(qname)
            if not c or "error" in c:
                print(f"| {x['case']} | {qname} | {c.get('error') if c else '-'} |")
                continue
            md = c["median_wall"]
            print(f"| {x['case']} | {qname} | {c['enabled_operators']} | {_f(md['in_process'], '.1f', 1e3)} | "
                  f"{_f(c.get('in_process_first_s'), '.1f', 1e3)} | {_f(md['binary'], '.1f', 1e3)} | {c['binary_config']} | "
                  f"{c['faster']} |")
    print()
    print("Targets")
    print()
    verdict = lambda met: "-" if met is None else ("PASS" if met else "MISS")  # noqa: E731
    print("| target | wall | | CPU of the process tree | |")
    print("|---|---|---|---|---|")
    for v in r["verdicts"]:
        print(f"| {v['target']} | {v['wall'] or '-'} | {verdict(v['met_wall'])} | {v['cpu'] or '-'} | "
              f"{verdict(v['met_cpu'])} |")
    print()
    print(f"results: {r['out']}; total {r['wall_total_s'] / 60:.1f} min")


def on_snapshot(argv: list[str], out: Path) -> int:
    """This script, as it is now, on a copy of git HEAD's product, with the same arguments."""
    import tarfile

    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True,
                            check=True).stdout.strip()
    tar = subprocess.run(["git", "archive", "--format=tar", commit, "--", "antifragile_pddl", "domains",
                          "problems", "bench"], cwd=ROOT, capture_output=True, check=True).stdout
    snap = Path(tempfile.mkdtemp(prefix=f"afplan-bench-snapshot-{commit}-"))
    try:
        with tarfile.open(fileobj=io.BytesIO(tar)) as t:
            t.extractall(snap)
        shutil.copy(Path(__file__).resolve(), snap / "bench" / "replan.py")
        env = {**os.environ, SNAPSHOT_ENV: commit,
               "PYTHONPATH": os.pathsep.join(x for x in (str(snap), os.environ.get("PYTHONPATH")) if x)}
        print(f"measuring commit {commit}, copied to {snap}", flush=True)
        kept, skip = [], False
        for a in argv:  # --out is given as the resolved path instead
            if not skip and not a.startswith("--out"):
                kept.append(a)
            skip = a == "--out" and not skip
        argv = kept
        return subprocess.call([sys.executable, str(snap / "bench" / "replan.py"), *argv, "--out", str(out)],
                               cwd=snap, env=env)
    finally:
        shutil.rmtree(snap, ignore_errors=True)


def save(result: dict, out: Path, partial: bool) -> None:
    """Write the results (also after each case, marked partial, so a killed run leaves what it measured)."""
    result["partial"] = partial
    result["out"] = str(out.resolve().relative_to(ROOT)) if out.resolve().is_relative_to(ROOT) else str(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(result, indent=1, default=str) + "\n")
    tmp.replace(out)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--reps", type=int, default=5)
    parser.add_argument("--sizes", default=",".join(SIZES), help=f"comma-separated, of {','.join(SIZES)}")
    parser.add_argument("--skip-up-above", type=int, default=400,
                        help="no fresh unified-planning call (b) on grids of more cells (default 400: 40x40 "
                             "would take minutes a call and gigabytes)")
    parser.add_argument("--skip-up-ground-above", type=int, default=100,
                        help="no unified-planning grounder (row 5) past this many cells (default 100: at 20x20 "
                             "it takes minutes a run)")
    parser.add_argument("--up-ground-timeout", type=float, default=900)
    parser.add_argument("--episodes", type=int, default=20, help="episodes per rep for the episodes/s row")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--no-episodes", action="store_true")
    parser.add_argument("--no-help", action="store_true")
    parser.add_argument("--out", default=str(RESULTS / "replan.json"))
    parser.add_argument("--snapshot", action="store_true",
                        help="measure git HEAD's product, not the working tree: run on a copy of the commit's "
                             "antifragile_pddl, domains, problems and bench (for a tree others edit meanwhile)")
    parser.add_argument("--worker", nargs="+", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.snapshot and not os.environ.get(SNAPSHOT_ENV):
        return on_snapshot([a for a in sys.argv[1:] if a != "--snapshot"], Path(args.out).resolve())
    if args.worker:
        kind, *rest = args.worker
        if kind == "upground":
            worker_upground(rest[0], int(rest[1]))
        elif kind == "episodes":
            worker_episodes(rest[0], int(rest[1]))
        elif kind == "rate":
            worker_rate(int(rest[0]), int(rest[1]))
        else:
            raise SystemExit(f"unknown worker {kind}")
        return 0
    sizes = [s.strip() for s in args.sizes.split(",") if s.strip()]
    unknown = [s for s in sizes if s != CASE and not all(p.isdigit() for p in s.split("x"))]
    if unknown:
        parser.error(f"unknown sizes: {unknown}")
    t_start = time.time()
    result: dict = {"generated": time.strftime("%Y-%m-%dT%H:%M:%S"), "machine": machine(),
                    "load_average_before": os.getloadavg(), "reps": args.reps, "sizes": sizes,
                    "skip_up_above": args.skip_up_above, "skip_up_ground_above": args.skip_up_ground_above,
                    "command": " ".join([sys.executable, *sys.argv]), "replan": [], "grounding": []}
    mc = result["machine"]
    print(f"machine: {mc['cpus']} cores, {mc['cpu_model']}, Python {mc['python']}", flush=True)
    with tempfile.TemporaryDirectory(prefix="afplan-bench-replan-") as tmp:
        work = Path(tmp)
        for name in sizes:
            case = build_case(name, args.seed)
            cells = case["info"]["cells"]
            print(f"== {name}: {case['info']}", flush=True)
            for section, fn in (
                    ("replan", lambda: bench_replan(case, args.reps, cells <= args.skip_up_above, work)),
                    ("grounding", lambda: bench_grounding(case, args.reps, cells <= args.skip_up_ground_above,
                                                          args.seed, args.up_ground_timeout))):
                load = os.getloadavg()
                try:
                    row = fn()
                except Exception as e:  # noqa: BLE001 - record it, measure the rest
                    import traceback

                    traceback.print_exc()
                    row = {"case": name, "error": f"{type(e).__name__}: {e}"}
                row["load_average"] = [load, os.getloadavg()]
                if section == "replan" and cells > args.skip_up_above and "error" not in row:
                    row["b_skipped"] = f"more than --skip-up-above {args.skip_up_above} cells"
                if section == "grounding" and cells > args.skip_up_ground_above and "error" not in row:
                    row["up_skipped_reason"] = f"more than --skip-up-ground-above {args.skip_up_ground_above} cells"
                result[section].append(row)
                save(result, Path(args.out), partial=True)
    if not args.no_episodes:
        print("== episodes", flush=True)
        load = os.getloadavg()
        result["episodes"] = bench_episodes(args.reps, args.episodes)
        result["episodes"]["load_average"] = [load, os.getloadavg()]
    if not args.no_help:
        print("== afplan --help", flush=True)
        result["help"] = bench_help(max(args.reps, 15))
    result["load_average_after"] = os.getloadavg()
    result["wall_total_s"] = time.time() - t_start
    result["verdicts"] = verdicts(result)
    save(result, Path(args.out), partial=False)
    report(result)
    return 0


if __name__ == "__main__":
    sys.exit(main())
