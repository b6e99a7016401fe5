"""What the designs that act by a policy know, and the policy each solves a mission for.

``PolicySolver`` (design ``policy``): the agent's visible actions and the hazards it is
told of (declared), their sources as its belief has them -- the problem's initial state
and what it has observed; world facts it was not told are unknown to it.  A mission's
policy is the deep analysis's (``analysis/mission_policy.py``): strong, else
strong-cyclic, else k-resilient for the largest k proven, on the outcome graph from its
belief.  After a step it takes, of the step's outcomes, the first that looks like what
it observes (its sensors: the Monitor's patterns, and its visibility); none does, and it
is off the policy, with the Monitor's picture as its belief.

``MdpSolver`` (design ``mdp-optimal``): the model and the true world -- the declared
actions, every one visible, the hazards active in the mission with the environment's
probabilities, the scenario's world facts -- and it observes the whole state after each
step (an MDP is fully observed).  A mission's policy is greedy by the expected cost to the
goal (``analysis/mdp.py``), solved when the mission starts.

Each grounds the task from the state it solves from (as ``routes.ResilientRoutes`` does),
so a belief that lost track of a packed atom (where in the cell the robot is) is a task of
its own.  ``solve`` answers a ``Solved`` or a ``Stop``: no policy (the mission fails) or,
past the state limit, ``DoesNotFit`` (the game stops: nothing is guessed).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from typing import Callable

from ..analysis import mdp as mdp_
from ..analysis.ground import GroundTask
from ..analysis.mission_policy import MissionPolicy, mission_policy
from ..analysis.outcome_graph import OutcomeBuilder
from ..analysis.system import System, from_problem
from ..authoring.declarations import AuthoredDomain, Partition
from ..authoring.scenario import Scenario
from ..environment.world import World
from ..pddl import model as m
from ..pddl.semantics import State
from ..planning.plans import Step
from .knowledge import Knowledge
from .monitor import Observation, covered

STATE_LIMIT = 200_000  # states of one mission's graph or MDP
PATH_LIMIT = 1_000  # steps of the path a plan event shows


class DoesNotFit(str):
    """Why a design that acts by a policy cannot play: the state space is past its limit."""


@dataclass(frozen=True)
class Stop:
    reason: str
    halt: bool = False  # the game stops (DoesNotFit) rather than the mission failing


Outcome = tuple[int, int, float | None]  # (encoded state, ground hazard or -1, probability when known)


@dataclass(frozen=True)
class Solved:
    """A mission's policy as the game acts by it, on the task grounded for it."""

    task: GroundTask
    authored: AuthoredDomain
    act: Callable[[int], int | None]  # encoded state -> ground action (None: a goal state, or off the policy)
    outcomes: Callable[[int, int], list[Outcome]]  # (state, ground action) -> its outcomes, own effect first
    costs: mdp_.StepCosts
    fields: dict = field(default_factory=dict)  # the plan event's mode, engine, note, details, times
    relevant: Callable[[int], int] = field(default=lambda s: s, repr=False)  # the part ``outcomes`` name

    def encode(self, belief: State, visible: frozenset[str]) -> int | None:
        """The agent's state in this task (None: not a state of it, a packed atom missing)."""
        try:
            return self.task.encode(belief | {m.Atom(v) for v in visible})
        except ValueError:
            return None

    def world(self, s: int) -> tuple[frozenset[m.Atom], frozenset[str]]:
        """An encoded state's world atoms (static facts included) and its visibility."""
        return self.authored.split_visibility(self.task.full_state(s))

    def step(self, a: int) -> Step:
        ga = self.task.actions[a]
        return Step(ga.schema, ga.args)

    def hazard_name(self, h: int) -> str | None:
        return None if h < 0 else self.task.hazards[h].schema

    def path(self, s: int) -> tuple[list[Step], float]:
        """The steps the policy takes from ``s`` when each step has its likeliest outcome (its
        own effect, for a policy without probabilities), to a goal, a repeat or PATH_LIMIT;
        and what they cost."""
        steps, cost, seen = [], 0.0, {s}
        while len(steps) < PATH_LIMIT:
            a = self.act(s)
            if a is None:
                break
            outs = self.outcomes(s, a)
            u = max(outs, key=lambda o: o[2] or 0.0)[0] if outs[0][2] is not None else outs[0][0]
            steps.append(self.step(a))
            cost += self.costs.action(a, s)
            if u in seen:
                break
            seen.add(u)
            s = u
        return steps, cost


def _system(authored: AuthoredDomain, problem: m.Problem, state: State, goal: m.Formula,
            visible: frozenset[str], hazards: frozenset[str]) -> System:
    world, _ = authored.split_visibility(state)
    p = replace(problem, init=tuple(sorted(world, key=str)), goal=goal)
    system = replace(from_problem(authored, p, "(the agent's state)"), initial_visibility=visible)
    return replace(system, missions=(replace(system.missions[0], hazards=hazards),))


class PolicySolver:
    """The design ``policy``: its visible actions, the declared hazards, its belief."""

    route, engine = "policy", "deep analysis"

    def __init__(self, authored: AuthoredDomain, problem: m.Problem, limit: int | None = None):
        self.authored, self.problem = authored, problem
        self.limit = STATE_LIMIT if limit is None else limit
        self.hazards = frozenset(h.name for h in authored.hazards)

    def solve(self, k: Knowledge, goal: m.Formula, name: str, where: str) -> Solved | Stop:
        """The policy from the agent's belief (``where`` says where that is, for the reason
        given when there is none)."""
        clock = time.perf_counter()
        system = _system(self.authored, self.problem, k.belief, goal, k.visible, self.hazards)
        task, actions = system.ground, system.visible_only().actions
        cond = task.condition(goal)
        start = task.encode(k.belief | {m.Atom(v) for v in k.visible})
        found = mission_policy(task, actions, start, self.hazards, cond, name, self.limit)
        if not isinstance(found, MissionPolicy):
            reason = (f"no policy {where}: {found.reason} ({plural(found.states, 'state')} explored, visible "
                      "actions, declared hazards)")
            return Stop(DoesNotFit(f"does not fit: {reason}") if not found.fits else reason, halt=not found.fits)
        builder = OutcomeBuilder(task, actions, self.hazards, cond)

        def outcomes(s: int, a: int) -> list[Outcome]:
            return [(u, h, None) for b, outs in builder.steps(s) if b == a for u, h in outs.items()]

        details = {"kind": found.kind, "k": found.k, "states": found.states, "size": found.size,
                   "complete": found.complete, "state_limit": self.limit}
        note = (f"{found.label} over {found.size} of {found.states} states (visible actions, declared hazards, "
                "its belief)")
        return Solved(task, self.authored, found.action, outcomes,
                      mdp_.StepCosts(task, self.authored.domain, self.problem),
                      {"mode": found.label, "engine": self.engine, "note": note, "policy": details,
                       "planner_s": time.perf_counter() - clock})

    def after(self, solved: Solved, s: int, a: int, k: Knowledge, seen: Observation | None,
              env: World) -> tuple[State, int | None]:
        """The belief after step ``a`` from ``s`` and the ground hazard it takes to have struck
        (-1: none; None: nothing it knows explains what it sees, it is off the policy)."""
        if seen is None:
            return k.belief, -1
        for u, h, _ in solved.outcomes(s, a):
            world, vis = solved.world(u)
            if vis == k.visible and covered(world, seen.patterns) == seen.atoms:
                return world, h
        return seen.actual, None


class MdpSolver:
    """The design ``mdp-optimal``: the model, the true world, the hazards' probabilities."""

    route, engine = "mdp", "value iteration"

    def __init__(self, scenario: Scenario, limit: int | None = None):
        self.scenario = scenario
        self.limit = STATE_LIMIT if limit is None else limit
        self.authored = scenario.authored
        self.hazard_probability = scenario.environment.hazard_probability
        self.last: tuple[mdp_.MDP, mdp_.Values] | None = None  # the last mission's, for measurements

    def solve(self, k: Knowledge, goal: m.Formula, name: str, where: str, env: World) -> Solved | Stop:
        clock = time.perf_counter()
        active = frozenset(h.name for h in env.active_hazards())
        system = _system(self.authored, self.scenario.problem, env.state, goal, k.visible, active)
        task = system.ground
        ground_s = time.perf_counter() - clock
        costs = mdp_.StepCosts(task, self.authored.domain, self.scenario.problem)
        start = task.encode(env.state | {m.Atom(v) for v in k.visible})
        model = mdp_.explore_mdp(task, system.everything().actions, active, task.condition(goal), start,
                                 mdp_.Draw(task, self.hazard_probability), costs, self.limit)
        if not model.complete:
            return Stop(DoesNotFit(f"does not fit: the MDP of mission '{name}' has more than {self.limit} "
                                   "states (its state limit): it is not solved, nothing is guessed"), halt=True)
        values = mdp_.solve(model)
        self.last = (model, values)
        if values.dead[0]:
            return Stop(f"no policy {where}: no sequence of outcomes reaches the goal (a dead end)")

        def act(s: int) -> int | None:
            i = model.id_of(s)
            return None if i is None or values.step[i] < 0 else model.step_action[values.step[i]]

        def outcomes(s: int, a: int) -> list[Outcome]:
            i = model.id_of(s)
            k_ = next(k_ for k_ in model.steps(i) if model.step_action[k_] == a)
            return [(model.states[model.target[j]], model.hazard[j], model.probability[j])
                    for j in model.outcomes(k_)]

        details = {"states": len(model), "steps": model.n_steps, "outcomes": model.n_outcomes,
                   "expected_cost": round(values.value[0], 9), "iterations": values.iterations,
                   "residual": values.residual, "converged": values.converged,
                   "dead_end_cost": values.dead_end_cost, "hazard_probability": self.hazard_probability,
                   "state_limit": self.limit}
        times = {"ground_s": round(ground_s, 4), "explore_s": round(model.explore_s, 4),
                 "solve_s": round(values.solve_s, 4)}
        note = (f"expected cost {values.value[0]:.6g} over {len(model)} states (value iteration, "
                f"{values.iterations} rounds)")
        return Solved(task, self.authored, act, outcomes, costs,
                      {"mode": "mdp-optimal", "engine": self.engine, "note": note, "policy": details,
                       "times": times, "planner_s": time.perf_counter() - clock},
                      model.project or (lambda s: s))

    @staticmethod
    def after(solved: Solved, s: int, a: int, k: Knowledge, env: World) -> tuple[State, int]:
        """The whole state after the step, and the ground hazard of the outcome it is (-1: the
        action's own effect)."""
        u = solved.encode(env.state, k.visible)
        found = [h for t, h, _ in solved.outcomes(s, a) if t == solved.relevant(u)]
        return env.state, found[0] if found else None


def plural(n: int, word: str) -> str:
    return f"{n} {word}{'s' * (n != 1)}"


def start_visibility(authored: AuthoredDomain, scenario: Scenario, every_action: bool) -> frozenset[str]:
    """The visibility a game starts with: every predicate with no partition, else the scenario's
    [agent] visible or the visible actions'."""
    if every_action:
        return frozenset(authored.visibility_predicates)
    return scenario.visible if scenario.visible is not None else authored.initially_visible()


def hidden_steps(authored: AuthoredDomain, steps: list[Step]) -> int:
    roles = {r.action: r for r in authored.roles}
    return sum(1 for s in steps if s.action in roles and roles[s.action].partition is Partition.HIDDEN)
