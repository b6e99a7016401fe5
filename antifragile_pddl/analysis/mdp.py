"""The MDP of a mission: the expected total cost to its goal, by value iteration.

An agent that knows the model -- the declared actions and hazards, the true world, how
the environment draws its hazards -- faces a Markov decision process on the explicit
state space: the states reachable from the mission's start (``explore_mdp``), each step
(s, a) a distribution over outcomes with their executed costs.  ``solve`` computes the
least expected total cost to the goal (value iteration) and the greedy step of each
state; acting by it is the expected-cost optimum such an agent could reach.

**Outcomes and their probabilities** are the environment's (``environment/__init__.py``), on the
successors of the outcome graph (``outcome_graph.OutcomeBuilder``, the same hazard-trigger
convention): instead of the step, the triggered ground hazards striking on it whose
source holds are drawn -- in the environment's order (schema, then binding), those with
a ``:probability`` each take that share of one draw (a share past 1 is cut); with what
is left, the others strike with the scenario's ``hazard_probability``, one of them
chosen evenly.  If none struck, the action's own effect takes place and, in the state it
led to, the unrestricted hazards whose source holds are drawn the same way.  So at most
one hazard strikes per step, a triggered one replacing the action's effect.

**Costs.**  A step costs what the environment charges: the action's own total-cost plus
the cost of a hazard effect that struck; one a step, and nothing for a hazard, when the
problem has no metric (as the agent and the batch metrics count it).

**Dead ends.**  A state from which no sequence of outcomes reaches the goal costs
``DEAD_END_COST`` (a stated penalty, not infinity: the values stay finite where every
policy risks a dead end, and the optimum weighs a chance of stranding against cost).

**Value iteration**: V starts at 0 and every round sets, for each state that is neither
a goal nor a dead end, V(s) = min_a sum_o p(o) (cost(o) + V(o)) (all states at once, on
numpy arrays), until the largest change is at most ``TOLERANCE`` x (1 + the largest
value), at most ``MAX_ITERATIONS`` rounds.  The greedy step of a state is one of least
Q within that tolerance, the one with an outcome nearest the goal (so that a step of
cost 0 that goes round in a circle never wins a tie), then the lowest ground action.

**States merged by what can still be read** (``relevance.py``, as the outcome graph of the
deep analysis): two states that differ only in atoms no step from them can read have the
same applicable actions, the same hazards whose sources hold (so the same draw), the same
costs and successors that agree again -- the MDP on their relevant parts is an exact
quotient, with the same values.  On triangle-tireworld the spares left behind stop
multiplying states.  ``MDP.id_of`` finds a state's relevant part.

**The state limit.**  Exploration stops once more than ``limit`` states are known; the
MDP is then incomplete and ``solve`` refuses it: the caller says it does not fit.
"""

from __future__ import annotations

import time
from array import array
from collections import deque
from dataclasses import dataclass, field
from typing import Callable

from ..pddl import model as m
from ..pddl.semantics import Semantics, State
from .encoding import Condition
from .ground import GroundTask
from .outcome_graph import OutcomeBuilder

DEAD_END_COST = 10_000.0
STATE_LIMIT = 200_000
TOLERANCE = 1e-9
MAX_ITERATIONS = 100_000


@dataclass(frozen=True)
class Draw:
    """Which of the candidate ground hazards strikes, as the environment draws it."""

    task: GroundTask
    hazard_probability: float  # the scenario's, for hazards without a :probability

    def shares(self, candidates: list[int]) -> tuple[list[tuple[int, float]], float]:
        """(ground hazard, probability) for each candidate that can strike, and the
        probability that none does (``Environment._draw``)."""
        hz = self.task.hazards
        order = sorted(candidates, key=lambda h: (hz[h].schema, sorted(zip(
            (p.name for p in hz[h].declared.parameters), hz[h].args))))
        out, drawn = [], 0.0
        for h in order:
            p = hz[h].declared.probability
            if p is not None:
                share = min(drawn + p, 1.0) - min(drawn, 1.0)
                drawn += p
                if share > 0:
                    out.append((h, share))
        left = 1.0 - min(drawn, 1.0)
        plain = [h for h in order if hz[h].declared.probability is None]
        if plain and left > 0 and self.hazard_probability > 0:
            each = left * self.hazard_probability / len(plain)
            out += [(h, each) for h in plain]
            left -= left * self.hazard_probability
        return out, left


class StepCosts:
    """The executed cost of ground actions and hazard effects, from the authored domain."""

    def __init__(self, task: GroundTask, domain: m.Domain, problem: m.Problem):
        self.task, self.unit = task, problem.metric is None
        self.semantics = Semantics(domain, problem)
        self._fixed: dict[tuple[str, int], float | None] = {}
        self._conditional: dict[int, bool] = {}  # by the schema's effect (the domain keeps it alive)

    def action(self, a: int, state: int) -> float:
        if self.unit:
            return 1.0
        ga = self.task.actions[a]
        schema = self.semantics.actions.get(ga.schema)
        if schema is None:
            return 0.0
        return self._cost(("a", a), schema.effect, dict(zip((p.name for p in schema.parameters), ga.args)), state)

    def hazard(self, h: int, state: int) -> float:
        if self.unit:
            return 0.0
        gh = self.task.hazards[h]
        return self._cost(("h", h), gh.declared.effect,
                          dict(zip((p.name for p in gh.declared.parameters), gh.args)), state)

    def _cost(self, key, effect: m.Effect, binding: dict[str, str], state: int) -> float:
        if key not in self._fixed:  # a cost under no condition is the same in every state
            conditional = self._conditional.get(id(effect))
            if conditional is None:
                conditional = self._conditional[id(effect)] = _conditional_cost(effect)
            self._fixed[key] = None if conditional else self.semantics.apply_effect(effect, State(), binding).cost
        fixed = self._fixed[key]
        if fixed is not None:
            return fixed
        return self.semantics.apply_effect(effect, State(self.task.full_state(state)), binding).cost


def _conditional_cost(e: m.Effect, under: bool = False) -> bool:
    """Does some (increase (total-cost) ..) of ``e`` sit under a condition?"""
    if isinstance(e, m.Increase):
        return under
    if isinstance(e, m.AndEffect):
        return any(_conditional_cost(p, under) for p in e.parts)
    if isinstance(e, m.When):
        return _conditional_cost(e.effect, True)
    if isinstance(e, m.ForallEffect):
        return _conditional_cost(e.effect, under)
    return False


@dataclass(frozen=True)
class MDP:
    """The explicit MDP of one mission, states numbered in the order found (the start is 0).

    Steps and outcomes in compressed rows, as in the outcome graph: the steps of state i are
    ``steps(i)``, the outcomes of step k ``outcomes(k)`` with ``target``, ``probability``,
    ``cost`` and ``hazard`` (-1: the action's own effect).  Goal states and states past the
    state limit have no steps."""

    task: GroundTask
    states: list[int]
    ids: dict[int, int] = field(repr=False)
    goal: bytearray = field(repr=False)
    step_offsets: array = field(repr=False)
    step_action: array = field(repr=False)
    outcome_offsets: array = field(repr=False)
    target: array = field(repr=False)
    probability: array = field(repr=False)
    cost: array = field(repr=False)
    hazard: array = field(repr=False)
    complete: bool
    explore_s: float = 0.0
    project: Callable[[int], int] | None = field(default=None, repr=False)  # a state's relevant part

    def id_of(self, state: int) -> int | None:
        """The id of an encoded state (through its relevant part), None when the MDP has none."""
        return self.ids.get(state if self.project is None else self.project(state))

    def __len__(self) -> int:
        return len(self.states)

    def steps(self, i: int) -> range:
        return range(self.step_offsets[i], self.step_offsets[i + 1])

    def outcomes(self, k: int) -> range:
        return range(self.outcome_offsets[k], self.outcome_offsets[k + 1])

    @property
    def n_steps(self) -> int:
        return len(self.step_action)

    @property
    def n_outcomes(self) -> int:
        return len(self.target)


def step_outcomes(b: OutcomeBuilder, draw: Draw, costs: StepCosts, s: int, a: int, t: int,
                  here: list[tuple[int, int]]) -> list[tuple[int, float, float, int]]:
    """(state, probability, cost, ground hazard or -1) of each outcome of ground action ``a``
    in ``s`` (``t`` its own successor, ``here`` the triggered hazards whose source holds in
    ``s``), the action's own effect first when it can happen."""
    struck = {h: u for h, u in here if b.strikes(h, a)}
    shares, none = draw.shares(list(struck))
    own = costs.action(a, s)
    out = [(struck[h], p, own + costs.hazard(h, s), h) for h, p in shares]
    if none > 0:
        if b.project is not None:
            t = b.project(t)
        after = dict(b.after(t))
        later, calm = draw.shares(list(after))
        out[:0] = [(t, none * calm, own, -1)] if calm > 0 else []
        out += [(after[h], none * p, own + costs.hazard(h, t), h) for h, p in later]
    return out


def explore_mdp(task: GroundTask, actions: frozenset[str], hazards: frozenset[str], goal: Condition,
                start: int, draw: Draw, costs: StepCosts, limit: int = STATE_LIMIT, merge: bool = True) -> MDP:
    """The MDP from ``start`` (an encoded state) over the ground actions of schemas
    ``actions`` and the ground hazards of schemas ``hazards``, on relevant parts with
    ``merge``; incomplete past ``limit``."""
    clock = time.perf_counter()
    b = OutcomeBuilder(task, actions, hazards, goal, merge)
    project = b.project
    start = start if project is None else project(start)
    states, ids, is_goal = [start], {start: 0}, bytearray([goal.holds(start)])
    s_off, s_act = array("i", [0]), array("i")
    o_off, tgt, prob, cost, hz = array("i", [0]), array("i"), array("d"), array("d"), array("i")
    i = 0
    while i < len(states) and len(states) <= limit:
        s = states[i]
        if not is_goal[i]:
            here = b.triggered(s)
            for a, t in b.succ(s):
                s_act.append(a)
                for u, p, c, h in step_outcomes(b, draw, costs, s, a, t, here):
                    if project is not None:
                        u = project(u)
                    j = ids.get(u)
                    if j is None:
                        j = ids[u] = len(states)
                        states.append(u)
                        is_goal.append(goal.holds(u))
                    tgt.append(j), prob.append(p), cost.append(c), hz.append(h)
                o_off.append(len(tgt))
        s_off.append(len(s_act))
        i += 1
    complete = i == len(states)
    for _ in range(i, len(states)):
        s_off.append(len(s_act))
    return MDP(task, states, ids, is_goal, s_off, s_act, o_off, tgt, prob, cost, hz, complete,
               time.perf_counter() - clock, project)


@dataclass(frozen=True)
class Values:
    """The solved MDP: each state's expected cost to the goal and its greedy step (-1 at goal
    states and dead ends), how many rounds value iteration took and its last change."""

    value: list[float]
    step: list[int]
    dead: bytearray
    iterations: int
    residual: float
    converged: bool
    solve_s: float
    dead_end_cost: float


def goal_distances(mdp: MDP) -> list[int]:
    """Steps to a goal state along outcomes of positive probability (-1: a dead end)."""
    n = len(mdp)
    into: list[list[int]] = [[] for _ in range(n)]
    for i in range(n):
        for k in mdp.steps(i):
            for j in mdp.outcomes(k):
                into[mdp.target[j]].append(i)
    dist = [0 if mdp.goal[i] else -1 for i in range(n)]
    queue = deque(i for i in range(n) if mdp.goal[i])
    while queue:
        v = queue.popleft()
        for u in into[v]:
            if dist[u] < 0:
                dist[u] = dist[v] + 1
                queue.append(u)
    return dist


def solve(mdp: MDP, dead_end_cost: float = DEAD_END_COST, tolerance: float = TOLERANCE,
          max_iterations: int = MAX_ITERATIONS) -> Values:
    """Value iteration on a complete MDP (see the module docstring)."""
    import numpy as np

    if not mdp.complete:
        raise ValueError("the MDP is incomplete (state limit): it is not solved")
    clock = time.perf_counter()
    dist = goal_distances(mdp)
    live = [i for i in range(len(mdp)) if dist[i] > 0]
    steps = [k for i in live for k in mdp.steps(i)]
    outs = [j for k in steps for j in mdp.outcomes(k)]
    s_start = np.cumsum([0] + [len(mdp.steps(i)) for i in live[:-1]], dtype=np.int64)
    o_start = np.cumsum([0] + [len(mdp.outcomes(k)) for k in steps[:-1]], dtype=np.int64)
    tgt = np.asarray(mdp.target, dtype=np.int64)[outs]
    p = np.asarray(mdp.probability, dtype=float)[outs]
    expected = np.add.reduceat(p * np.asarray(mdp.cost, dtype=float)[outs], o_start) if steps else np.zeros(0)
    value = np.zeros(len(mdp))
    value[[i for i in range(len(mdp)) if dist[i] < 0]] = dead_end_cost
    idx = np.asarray(live, dtype=np.int64)
    iterations, residual, q = 0, 0.0, expected
    while live and iterations < max_iterations:
        iterations += 1
        q = expected + np.add.reduceat(p * value[tgt], o_start)
        best = np.minimum.reduceat(q, s_start)
        residual = float(np.max(np.abs(best - value[idx])))
        value[idx] = best
        if residual <= tolerance * (1 + float(np.max(best))):
            break
    converged = not live or residual <= tolerance * (1 + float(np.max(value[idx])))
    step = _greedy(mdp, live, steps, q, value, dist, tolerance)
    dead = bytearray(d < 0 for d in dist)
    return Values(value.tolist(), step, dead, iterations, residual, converged, time.perf_counter() - clock,
                  dead_end_cost)


def _greedy(mdp: MDP, live: list[int], steps: list[int], q, value, dist: list[int], tolerance: float) -> list[int]:
    """The greedy step of each live state: least Q, ties by the outcome nearest the goal,
    then the lowest ground action (``steps`` and ``q`` run over the live states' steps)."""
    out = [-1] * len(mdp)
    pos = 0
    for i in live:
        n = len(mdp.steps(i))
        slack = tolerance * (1 + abs(float(value[i])))
        best_key = None
        for k, qk in zip(steps[pos:pos + n], q[pos:pos + n]):
            if qk > value[i] + slack:
                continue
            near = min(dist[mdp.target[j]] if dist[mdp.target[j]] >= 0 else len(mdp) for j in mdp.outcomes(k))
            key = (near, mdp.step_action[k])
            if best_key is None or key < best_key:
                out[i], best_key = k, key
        pos += n
    return out
