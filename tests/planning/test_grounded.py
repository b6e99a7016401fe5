"""Ground once, search many times: a replan on the task grounded once is as good as a
fresh call.

For random reachable states (random walks over the applicable ground actions, by
afplan's own interpreter, independent of Fast Downward's translator) and random goals
(a few fluent atoms of another walk's state, sometimes an atom no walk may reach,
sometimes a negated atom), ``GroundedTask.solve`` with the optimal configuration must
answer what a fresh call answers -- ``compile_task`` for the query, then Fast Downward's
driver with ``astar(lmcut())``, or ``astar(blind())`` when LM-cut refuses the task: the
same status (solved or unsolvable), the same optimal cost of the plan's own, the same
number of hidden steps when they pay the penalty.  Every grounded plan must be valid
for the fresh task (``solve.checked``).

1. the classical benchmarks, read as all-visible domains;
2. the robot case study (VISIBLE and COSTS queries, hazards avoided) and generated
   robot grids;
3. the search binary's route (the in-process search switched off), on the same kinds
   of query, an avoided hazard included;
4. the SAS reader and writer on real translations.

The fresh calls of a batch run two at a time (two cores) while the grounded answers are
computed here.  Fast Downward is real everywhere, nothing is mocked.  The tests at the
end hold the goal shapes the grounded route once got wrong (a fact twice, two values of
one variable, a negated true/false fact, only constants, a mutex group violated).
"""

from __future__ import annotations

import random
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from functools import cache

import pytest
from hypothesis import given, settings, strategies as st

from antifragile_pddl.agent.game import load
from antifragile_pddl.authoring.compiler import ActionSet, CompiledTask, compile_task
from antifragile_pddl.authoring.declarations import AuthoredDomain, HazardSchema, Partition, read_authored
from antifragile_pddl.authoring.envelope import PSEUDO, envelope
from antifragile_pddl.pddl import model as m
from antifragile_pddl.pddl.reader import read_problem
from antifragile_pddl.pddl.semantics import Semantics
from antifragile_pddl.pddl.writer import write_domain, write_problem
from antifragile_pddl.planning import fast_downward, grounded
from antifragile_pddl.planning.grounded import Avoid, AvoidSteps, GroundedTask, Query
from antifragile_pddl.planning.results import PlanResult, PlanStatus, search_config
from antifragile_pddl.planning.sas import read_sas, write_sas
from antifragile_pddl.planning.search import Guard
from antifragile_pddl.planning.solve import PlanRequest, Route, checked, plan
from antifragile_pddl.authoring import robot_grid
from conftest import ROOT, require_benchmarks

OPTIMAL = search_config("optimal")
BLIND = "astar(blind())"
TIMEOUT = 30.0  # seconds for one call, fresh or grounded; the queries below take well under one
ROBOT = ROOT / "domains" / "robot" / "domain.pddl"
BATCH = 4  # replans per example: their fresh calls run two at a time

# The smallest instance of every classical benchmark domain.  Every domain is read by
# afplan's reader and translated by Fast Downward's translator: none is refused.  The
# larger instances are skipped: the random queries of the smallest ones already reach
# every code path, and the file must stay within its time budget.  termes-opt18-strips
# p01 takes about 8 s for the fresh optimal call on its own goal (towers of blocks), but
# the random goals here (a few facts a short walk reaches) take 0.2 s; it is kept as the
# one benchmark whose in-process search runs out of budget by itself, so that the search
# binary takes over without being told to.
CLASSICAL = (
    ("blocks", "probBLOCKS-4-0.pddl"),
    ("blocks-strips-typed", "instance-1.pddl"),
    ("elevators-opt08-strips", "p01.pddl"),  # action costs
    ("grid", "prob01.pddl"),
    ("gripper", "prob01.pddl"),
    ("logistics00", "probLOGISTICS-4-0.pddl"),
    ("termes-opt18-strips", "p01.pddl"),  # negative preconditions
    ("visitall-opt11-strips", "problem02-full.pddl"),
)


# ---------------------------------------------------------------- a world to walk in

def _key(a: m.Atom) -> tuple:
    return (a.predicate, a.args)


@dataclass
class World:
    """An authored domain and a problem, the interpreter over them, the envelope's translation."""

    authored: AuthoredDomain
    problem: m.Problem
    sem: Semantics = field(init=False)
    grounded: GroundedTask = field(init=False)

    def __post_init__(self):
        self.sem = Semantics(self.authored.domain, self.problem)
        self.grounded = GroundedTask.translate(envelope(self.authored, self.problem))

    @property
    def fluents(self) -> frozenset[str]:
        return self.authored.fluent_predicates

    @property
    def start(self) -> frozenset[m.Atom]:
        return frozenset(self.problem.init)

    def applicable(self, state: frozenset[m.Atom]) -> list[tuple[str, tuple[str, ...]]]:
        count: dict[str, int] = {}
        for a in state:
            count[a.predicate] = count.get(a.predicate, 0) + 1
        out = set()
        for act in self.authored.domain.actions:
            # The same precondition, its rarest atoms first: the interpreter joins them in order.
            parts = m.conjuncts(act.precondition)
            atoms = sorted((p for p in parts if isinstance(p, m.Atom) and p.predicate != "="),
                           key=lambda p: count.get(p.predicate, 0))
            body = m.And(tuple(atoms) + tuple(p for p in parts if p not in atoms))
            for b in self.sem.satisfying(act.parameters, body, state):
                out.add((act.name, tuple(b[p.name] for p in act.parameters)))
        return sorted(out)  # the interpreter's order follows the state's hashing

    def walk(self, rng: random.Random, state: frozenset[m.Atom], steps: int) -> frozenset[m.Atom]:
        for _ in range(steps):
            options = self.applicable(state)
            if not options:
                break
            name, args = rng.choice(options)
            state = self.sem.apply(name, args, state).state
        return state

    def random_atom(self, rng: random.Random) -> m.Atom:
        """A ground atom of a fluent predicate, reachable or not."""
        preds = sorted((p for p in self.authored.domain.predicates if p.name in self.fluents),
                       key=lambda p: p.name)
        p = rng.choice(preds)
        return m.Atom(p.name, tuple(rng.choice(self.sem.objects_of.get(x.type, [])) for x in p.parameters))

    def random_goal(self, rng: random.Random, state: frozenset[m.Atom], negative: bool = True) -> m.Formula:
        """A few fluent atoms of a state a walk from ``state`` (or from the start) reaches,
        mostly atoms false in ``state``; sometimes an atom no walk may reach; sometimes
        (``negative``) an atom of ``state`` negated."""
        target = self.walk(rng, state if rng.random() < 0.7 else self.start, rng.randint(1, 10))
        fluent = sorted((a for a in target if a.predicate in self.fluents), key=_key)
        changed = [a for a in fluent if a not in state]
        pool = changed if changed and rng.random() < 0.8 else fluent
        parts: list[m.Formula] = rng.sample(pool, min(len(pool), rng.randint(1, 3)))
        if rng.random() < 0.2:
            parts.append(self.random_atom(rng))
        if negative and rng.random() < 0.25:
            gone = sorted((a for a in state if a.predicate in self.fluents and a not in target), key=_key)
            parts.append(m.Not(rng.choice(gone) if gone else self.random_atom(rng)))
        return m.conjoin(*parts)



@cache
def benchmark_world(domain: str, instance: str) -> World:
    folder = require_benchmarks() / "classical" / domain
    authored = read_authored(folder / "domain.pddl")
    return World(authored, read_problem(folder / instance, authored.domain))


@cache
def robot_world() -> World:
    scenario = load(str(ROBOT), None)
    return World(scenario.authored, scenario.problem)


@cache
def grid_world(size: int, seed: int) -> World:
    """A ``size`` x ``size`` robot grid with ``size`` blocked cells, the robot on a free one."""
    rng = random.Random(seed)
    cells = [(x, y) for y in range(size) for x in range(size)]
    blocked = frozenset(rng.sample(cells, size))
    grid = robot_grid.GridMap(size, size, blocked, {s: frozenset() for s in robot_grid.SURFACES})
    free = [c for c in cells if c not in blocked]
    start, end = rng.sample(free, 2)
    goal = m.Atom("at", (robot_grid.cell(*end),))
    problem = robot_grid.problem(f"grid{size}", grid, start, rng.choice(robot_grid.DIRS), goal)
    return World(read_authored(ROBOT), problem)


# ---------------------------------------------------------------- a replan, both ways

@dataclass(frozen=True)
class Replan:
    """One query and the fresh task it stands for."""

    query: Query
    task: CompiledTask


def visible_replan(world: World, state: frozenset[m.Atom], goal: m.Formula, visible: frozenset[str],
                   avoid=()) -> Replan:
    """Plan with the visible actions (``visible``: the true visibility predicates), avoiding
    the sources of the hazards ``avoid``, as the agent's robust plan does."""
    a = world.authored
    schemas = frozenset(r.action for r in a.roles if r.partition is not Partition.EMPOWERING
                        and r.visibility in visible)
    avoided = tuple(Avoid(frozenset(x.name for x in a.domain.actions if h.counts_at(x.name)), h.counts_at(None),
                          h.ground_sources(world.sem, state, a.fluent_predicates)) for h in avoid)
    init = state | {m.Atom(v) for v in visible}
    task = compile_task(a, world.problem, ActionSet.VISIBLE, visible=visible, init=state, goal=goal, avoid=avoid)
    return Replan(Query(init, goal, schemas, False, avoided), task)


def costs_replan(world: World, state: frozenset[m.Atom], goal: m.Formula, visible: frozenset[str]) -> Replan:
    """Plan with every action, hidden steps penalised, the empowering actions available."""
    a = world.authored
    init = state | {m.Atom(v) for v in visible}
    task = compile_task(a, world.problem, ActionSet.COSTS, visible=visible, init=state, goal=goal)
    return Replan(Query(init, goal, frozenset(x.name for x in a.domain.actions), True), task)


def fresh(task: CompiledTask) -> PlanResult:
    result = plan(task, PlanRequest(config="optimal", route=Route.DRIVER, timeout=TIMEOUT))
    if result.status is PlanStatus.UNSUPPORTED:  # LM-cut refuses axioms ("not in a hazard source")
        result = plan(task, PlanRequest(config=BLIND, route=Route.DRIVER, timeout=TIMEOUT))
    return result


def grounded_answer(world: World, r: Replan, timeout: float = TIMEOUT) -> PlanResult | None:
    """The grounded route's answer, its plan validated against the fresh task."""
    result = world.grounded.solve(r.query, OPTIMAL, timeout=timeout)
    if result is not None and result.status is PlanStatus.UNSUPPORTED:
        result = world.grounded.solve(r.query, search_config(BLIND), timeout=timeout)
    if result is not None and result.status is PlanStatus.SOLVED:
        result = checked(r.task, result)
    return result


def describe(world: World, r: Replan) -> str:
    """The query, its static facts left out."""
    q = r.query
    shown = world.fluents | set(world.authored.visibility_predicates) | {"oil"}
    return (f"goal {q.goal}, schemas {sorted(q.schemas)}, penalise_hidden {q.penalise_hidden}, "
            f"sources to avoid {[len(x.sources) for x in q.avoid]}, "
            f"init {sorted(str(a) for a in q.init if a.predicate in shown)}")


def outcome(result: PlanResult | None, penalised: bool) -> tuple | None:
    """What must agree: the status, the plan's own cost and, when hidden steps pay the
    penalty, their number (without it, a small turn and a turn are equally good)."""
    if result is None:
        return None
    if result.status is PlanStatus.SOLVED:
        return ("solved", result.plan.cost, result.hidden_steps if penalised else None)
    return (result.status.value,)


@dataclass(frozen=True)
class Answered:
    replan: Replan
    grounded: PlanResult | None
    fresh: PlanResult


def assert_as_good_as_fresh(world: World, replans: list[Replan]) -> list[Answered]:
    """Every replan's grounded answer equals its fresh one."""
    with ThreadPoolExecutor(max_workers=2) as pool:
        pending = [pool.submit(fresh, r.task) for r in replans]
        answers = [grounded_answer(world, r) for r in replans]
        done = [Answered(r, g, f.result()) for r, g, f in zip(replans, answers, pending)]
    for x in done:
        r, g, f = x.replan, x.grounded, x.fresh
        assert f.status in (PlanStatus.SOLVED, PlanStatus.UNSOLVABLE), (f.status, f.reason, describe(world, r))
        if g is None:
            # Only a negated goal atom may be inexpressible, once the search binary takes
            # over (grounded.py: "a negative goal on a multi-valued variable").
            assert any(isinstance(p, m.Not) for p in m.conjuncts(r.query.goal)), \
                f"the grounded task cannot express {describe(world, r)}"
            continue
        # An invalid plan is an ERROR here: checked() validated every grounded plan.
        assert g.status in (PlanStatus.SOLVED, PlanStatus.UNSOLVABLE), (g.status, g.reason, describe(world, r))
        penalised = r.query.penalise_hidden
        assert outcome(g, penalised) == outcome(f, penalised), describe(world, r)
    return done


# ---------------------------------------------------------------- 1. the classical benchmarks

def benchmark_replans(world: World, rng: random.Random, n: int, negative: bool = True) -> list[Replan]:
    visible = world.authored.initially_visible()  # a plain domain: every action visible
    out = []
    for _ in range(n):
        state = world.walk(rng, world.start, rng.randint(0, 12))
        out.append(visible_replan(world, state, world.random_goal(rng, state, negative), visible))
    return out


@pytest.mark.parametrize("domain,instance", CLASSICAL, ids=[d for d, _ in CLASSICAL])
@settings(max_examples=3, deadline=None, derandomize=True)
@given(seed=st.integers(0, 2 ** 32 - 1))
def test_benchmark_replans_cost_what_fresh_calls_cost(domain, instance, seed):
    world = benchmark_world(domain, instance)
    assert_as_good_as_fresh(world, benchmark_replans(world, random.Random(seed), BATCH))


# ---------------------------------------------------------------- 2. the robot case study

def robot_replans(world: World, rng: random.Random, n: int, negative: bool = True) -> list[Replan]:
    """``n`` replans from random states, alternately VISIBLE ones (the visible actions, with or
    without the small ones) and COSTS ones (every action, hidden steps penalised)."""
    a = world.authored
    out = []
    for k in range(n):
        state = world.walk(rng, world.start, rng.randint(0, 15))
        goal = world.random_goal(rng, state, negative)
        visible = a.initially_visible() if rng.random() < 0.6 else frozenset(a.visibility_predicates)
        make = visible_replan if k % 2 == 0 else costs_replan
        out.append(make(world, state, goal, visible))
    return out


@settings(max_examples=4, deadline=None, derandomize=True)
@given(seed=st.integers(0, 2 ** 32 - 1))
def test_robot_replans_cost_what_fresh_calls_cost(seed):
    world = robot_world()
    assert_as_good_as_fresh(world, robot_replans(world, random.Random(seed), BATCH))


@pytest.mark.parametrize("size,grid_seed", [(6, 1), (8, 2)], ids=["6x6", "8x8"])
@settings(max_examples=2, deadline=None, derandomize=True)
@given(seed=st.integers(0, 2 ** 32 - 1))
def test_robot_grid_replans_cost_what_fresh_calls_cost(size, grid_seed, seed):
    world = grid_world(size, grid_seed)
    assert_as_good_as_fresh(world, robot_replans(world, random.Random(seed), BATCH))


def oil_replan(world: World, rng: random.Random) -> Replan:
    """A robust replan: the visible actions, avoiding the oil-slip hazard, with oil on four
    free cells of a random state (the envelope's problem knows of no oil)."""
    h = world.authored.hazard("oil-slip")
    state = world.walk(rng, world.start, rng.randint(0, 10))
    free = sorted(a.args[0] for a in state if a.predicate == "free")
    state |= {m.Atom("oil", (c,)) for c in rng.sample(free, 4)}
    goal = world.random_goal(rng, state, negative=False)
    visible = world.authored.initially_visible() if rng.random() < 0.5 else frozenset(
        world.authored.visibility_predicates)
    r = visible_replan(world, state, goal, visible, avoid=(h,))
    assert r.query.avoid[0].sources, "oil on the grid, and no hazard source?"
    return r


@settings(max_examples=2, deadline=None, derandomize=True)
@given(seed=st.integers(0, 2 ** 32 - 1))
def test_robot_replans_avoiding_a_hazard_cost_what_fresh_calls_cost(seed):
    world = robot_world()
    rng = random.Random(seed)
    assert_as_good_as_fresh(world, [oil_replan(world, rng) for _ in range(BATCH)])


def test_the_agents_planner_takes_the_grounded_route():
    """The agent's Planner answers a replan on the grounded task, as well as a fresh call."""
    from antifragile_pddl.agent.knowledge import Knowledge
    from antifragile_pddl.agent.planner import Planner

    world = robot_world()
    a, p = world.authored, world.problem
    planner = Planner.for_scenario(a, p, PlanRequest(config="optimal"))
    knowledge = Knowledge.initial(a, p, world.start, a.initially_visible())
    goal = m.Atom("at", ("c4_0",))
    planned = planner.plan(knowledge, world.start, goal, None)
    assert planned.route == "grounded" and planned.plan is not None
    r = visible_replan(world, world.start, goal, a.initially_visible())
    assert planned.plan.cost == fresh(r.task).plan.cost == 11


def drift_hazard() -> HazardSchema:
    """A hazard bound to its trigger's arguments, as the learner writes them: moving from a
    cell into an oiled one (not out of one, as oil-slip) leaves the robot where it was,
    turned round."""
    cell, d = "cell", "dir"
    return HazardSchema(
        "drift", (m.Typed("?from", cell), m.Typed("?to", cell), m.Typed("?d", d)),
        m.conjoin(m.Atom("at", ("?from",)), m.Atom("facing", ("?d",)), m.Atom("oil", ("?to",))),
        m.AndEffect((m.Delete(m.Atom("facing", ("?d",))),)),
        triggers=("move",), trigger_args=(("move", ("?from", "?to", "?d")),))


def test_a_hazard_bound_to_its_trigger_is_avoided_in_process_as_fresh_calls_do():
    """Its guard is on ground steps (``AvoidSteps``): moving into the oil is not taken where
    the fresh task's guard forbids it, and the detour costs what the fresh call's costs."""
    world = robot_world()
    a, h = world.authored, drift_hazard()
    state = world.start | {m.Atom("oil", ("c1_1",)), m.Atom("oil", ("c2_1",)), m.Atom("oil", ("c3_1",))}
    goal = m.Atom("at", ("c4_0",))
    visible = a.initially_visible()
    schemas = frozenset(r.action for r in a.roles if r.partition is not Partition.EMPOWERING
                        and r.visibility in visible)
    steps = h.ground_trigger_sources(world.sem, state, a.fluent_predicates)
    assert steps and all(step[0] == "move" for step, _ in steps)
    init = state | {m.Atom(v) for v in visible}
    task = compile_task(a, world.problem, ActionSet.VISIBLE, visible=visible, init=state, goal=goal, avoid=(h,))
    robust = Replan(Query(init, goal, schemas, False, (), (AvoidSteps(steps),)), task)
    plain = visible_replan(world, state, goal, visible)
    plain_x, robust_x = assert_as_good_as_fresh(world, [plain, robust])
    assert robust_x.grounded.route == "grounded" and robust_x.grounded.engine == "grounded (in process)"
    assert robust_x.fresh.plan.cost > plain_x.fresh.plan.cost  # the detour round the oil
    into_oil = {(s.action, s.args) for s in robust_x.grounded.plan.steps} & {step for step, _ in steps}
    assert not into_oil


# ---------------------------------------------------------------- 3. the search binary's route

BINARY_CASES = {
    "blocks": lambda rng: benchmark_replans(benchmark_world("blocks", "probBLOCKS-4-0.pddl"), rng, BATCH, False),
    "elevators": lambda rng: benchmark_replans(benchmark_world("elevators-opt08-strips", "p01.pddl"), rng,
                                               BATCH, False),
    "robot": lambda rng: robot_replans(robot_world(), rng, BATCH, False),
    "robot-6x6": lambda rng: robot_replans(grid_world(6, 1), rng, BATCH, False),
    "robot-oil": lambda rng: [oil_replan(robot_world(), rng) for _ in range(BATCH)],
}
BINARY_WORLDS = {
    "blocks": lambda: benchmark_world("blocks", "probBLOCKS-4-0.pddl"),
    "elevators": lambda: benchmark_world("elevators-opt08-strips", "p01.pddl"),
    "robot": robot_world,
    "robot-6x6": lambda: grid_world(6, 1),
    "robot-oil": robot_world,
}


@pytest.mark.parametrize("case", list(BINARY_CASES))
def test_the_search_binary_costs_what_fresh_calls_cost(case, monkeypatch):
    """Positive goals only (a negated one is not a plain SAS goal, and is answered None)."""
    world = BINARY_WORLDS[case]()
    rng = random.Random(f"search-binary-{case}")
    replans = list(BINARY_CASES[case](rng))
    monkeypatch.setattr(grounded, "IN_PROCESS_MAX_OPERATORS", 0)
    answered = assert_as_good_as_fresh(world, replans)
    solved = [x for x in answered if x.grounded.status is PlanStatus.SOLVED]
    assert solved, "no query of the batch was solved: nothing compared"
    assert all(x.grounded.engine.startswith("fast-downward (search") for x in solved if x.grounded.plan.steps)


def test_an_avoided_hazard_on_the_search_binary(monkeypatch):
    """A goal whose cheap way crosses the oil: the search binary's derived "in a source"
    variable must block it, as the fresh task's negated existentials do."""
    world = robot_world()
    h = world.authored.hazard("oil-slip")
    # Docked at c0_1 facing east: the cheap way to (4, 0), east along row 1, is oiled.
    state = world.start | {m.Atom("oil", ("c1_1",)), m.Atom("oil", ("c2_1",)), m.Atom("oil", ("c3_1",))}
    goal = m.Atom("at", ("c4_0",))
    plain = visible_replan(world, state, goal, world.authored.initially_visible())
    robust = visible_replan(world, state, goal, world.authored.initially_visible(), avoid=(h,))
    monkeypatch.setattr(grounded, "IN_PROCESS_MAX_OPERATORS", 0)
    plain_x, robust_x = assert_as_good_as_fresh(world, [plain, robust])
    assert robust_x.grounded.engine.startswith("fast-downward (search")
    assert robust_x.fresh.plan.cost > plain_x.fresh.plan.cost  # the detour round the oil


# ---------------------------------------------------------------- 4. the SAS format

def test_sas_round_trip_on_a_real_translation(tmp_path):
    """The translator's own file, read and written: the same task, and the same text but for
    the trailing space the translator writes after an operator name without arguments."""
    world = robot_world()
    e = envelope(world.authored, world.problem)
    (tmp_path / "domain.pddl").write_text(write_domain(e.domain))
    (tmp_path / "problem.pddl").write_text(write_problem(e.problem, e.domain))
    done = subprocess.run([sys.executable, str(fast_downward.driver_path()), "--translate", "domain.pddl",
                           "problem.pddl", "--translate-options", "--keep-unimportant-variables"],
                          cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stdout[-2000:]
    text = (tmp_path / "output.sas").read_text()
    task = read_sas(text)
    assert task == world.grounded.sas
    assert read_sas(write_sas(task)) == task
    assert [ln.rstrip() for ln in write_sas(task).splitlines()] == [ln.rstrip() for ln in text.splitlines()]
    assert any(o.schema.startswith(PSEUDO) for o in task.operators)


@pytest.mark.parametrize("domain,instance", [("elevators-opt08-strips", "p01.pddl"), ("grid", "prob01.pddl")])
def test_sas_round_trip_on_benchmark_translations(domain, instance):
    t = benchmark_world(domain, instance).grounded.sas
    assert read_sas(write_sas(t)) == t
    assert t.operators and t.variables


def test_sas_round_trip_on_a_rewritten_task():
    """A task rewritten for a query with a hazard to avoid: derived variables and rules."""
    world = robot_world()
    g = world.grounded
    r = oil_replan(world, random.Random(7))
    q = r.query
    init = g.state(q.init)
    goal = g.literals(tuple((a, True) for a in m.conjuncts(m.Atom("at", ("c4_0",)))), q.init)
    enabled = [(i, o) for i, o in enumerate(g.sas.operators) if o.schema in q.schemas]
    guards = tuple(Guard(x.schemas, x.at_goal, tuple(p for p in (g.literals(s, q.init) for s in x.sources)
                                                     if p is not None)) for x in q.avoid)
    task = g.rewritten(init, goal, enabled, {i: o.cost for i, o in enabled}, guards)
    assert task.rules and task.variables[-1].name.startswith("afplan-source")
    assert read_sas(write_sas(task)) == task


# ---------------------------------------------------------------- goal shapes once got wrong

def robot_goal_replan(goal: m.Formula) -> tuple[World, Replan]:
    """The case study from its start, the visible actions, ``goal``."""
    world = robot_world()
    return world, visible_replan(world, world.start, goal, world.authored.initially_visible())


AT = lambda c: m.Atom("at", (c,))  # noqa: E731
ODD_GOALS = {
    "one fact twice": m.And((AT("c4_0"), AT("c4_0"))),  # fresh: solved, cost 11
    "two values of one variable": m.And((AT("c0_0"), AT("c4_0"))),  # fresh: unsolvable
    "a negated binary fact": m.And((AT("c4_0"), m.Not(m.Atom("fine-sensors-on")))),  # fresh: solved, 11
    "only a static fact": m.Atom("free", ("c0_0",)),  # fresh: solved, cost 0 (the empty plan)
}


@pytest.mark.parametrize("name", list(ODD_GOALS))
def test_odd_goals_in_process(name):
    """The in-process search answers each of these goals as a fresh call does."""
    world, r = robot_goal_replan(ODD_GOALS[name])
    (x,) = assert_as_good_as_fresh(world, [r])
    assert x.grounded is not None and x.grounded.engine == "grounded (in process)"


ONCE_WRONG_ON_THE_BINARY = {
    "one fact twice": "a goal naming one fact twice reaches the search binary with the variable "
                      "twice in its goal section: 'Goal variables must be unique' (ERROR, fresh: solved)",
    "two values of one variable": "a goal with two values of one SAS variable reaches the search binary "
                                  "as such: 'Goal variables must be unique' (ERROR, fresh: unsolvable)",
    "a negated binary fact": "GroundedTask.literals maps (not (fine-sensors-on)) to 'var4 != Atom' "
                             "rather than 'var4 = NegatedAtom', so the search binary's route answers "
                             "None for a plain SAS goal (fresh: solved)",
    "only a static fact": "a goal whose every literal is a constant of the translation reaches the "
                          "search binary with an empty goal: 'Task has no goal condition!' (ERROR, "
                          "fresh: solved, the empty plan)",
}


@pytest.mark.parametrize("name", list(ONCE_WRONG_ON_THE_BINARY))
def test_odd_goals_on_the_search_binary(name, monkeypatch):
    world, r = robot_goal_replan(ODD_GOALS[name])
    monkeypatch.setattr(grounded, "IN_PROCESS_MAX_OPERATORS", 0)
    f = fresh(r.task)
    g = grounded_answer(world, r)
    assert outcome(g, False) == outcome(f, False), (outcome(g, False), g and g.reason)


def test_a_goal_violating_a_mutex_is_unsolvable_at_once():
    world = benchmark_world("grid", "prob01.pddl")
    goal = m.And((m.Atom("holding", ("key1",)), m.Atom("arm-empty")))
    r = visible_replan(world, world.start, goal, world.authored.initially_visible())
    assert fresh(r.task).status is PlanStatus.UNSOLVABLE
    g = grounded_answer(world, r, timeout=3.0)  # the default configuration: no monkeypatch
    assert g is not None and g.status is PlanStatus.UNSOLVABLE, g and g.status
