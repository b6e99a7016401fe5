"""Deep resilience: k successive hazards, and strong-cyclic and strong policies.

**The nondeterministic state graph** of a mission (``outcome_graph.py``: its steps and
their outcome sets, one hazard per step, the initial states) is what every verdict
below is computed on.

**k-resilience.**  R_0 is the states with a route to a goal state -- a plan: steps
along the actions' own successors (CoR of the one-step analysis); R_k the states with a
route all of whose steps (s_i, a_i) have every hazard outcome in R_{k-1}: every state
a plan reaches through up to k hazards keeps a route.  A mission is *k-resilient* when
each of its starts is in R_k and each consequence of a hazard at a start is in R_{k-1}
(R_{-1} is every state).  R_0 contains R_1 contains ...; once R_k = R_{k-1} every later
R is the same, the limit R_inf.  Depth 0 is "a plan exists"; depth 1 is exactly "not
fragile" in the one-step analysis (some plan all of whose counting hazards leave a plan).

**Strong-cyclic** (the goal reached under fairness): the greatest fixpoint
X = mu Y. G + {s : some step (s, a) has all its outcomes in X and one in Y}.  **Strong**
(acyclic): the least fixpoint S_0 = G, S_{i+1} = S_i + {s : some step (s, a) has all its
outcomes in S_i}.  Each comes with a policy (state -> step) that makes progress: the step
by which the fixpoint's backward search reached the state first (``Policy``).

R_inf is contained in the strong-cyclic states (a step of an R_inf route progresses
through its own successor, and all its outcomes stay in R_inf), and equals the states
with a strong-cyclic policy whose progress follows the actions' own successors.  It is
smaller where progress needs a hazard to strike: FOND tireworld's ``changetire`` lists
its empty outcome first, so with that outcome as the intended one the tire is changed
only by a "hazard", and the car is strong-cyclic but not 1-resilient.

**Merged states.**  The analysis explores the graph of *relevant parts* (``relevance.py``):
a state with the atoms no step from it can ever read cleared, so that triangle-tireworld's
states do not multiply with the spares left behind on one-way roads.  That graph is an
exact quotient (a bisimulation): every verdict above is the same on it.  Its policy acts
on a state through its relevant part; the policy reported lists the states themselves
(``listed_policy``), when they are at most ``LISTED``: the fixpoint's policy when it
reaches at most ``FIRST_LISTED`` states, else one chosen to reach few (``_compact``).

**Past the state limit** the states found but not expanded (the frontier) are unknown.
Every fixpoint above grows with the steps available, so each verdict is computed twice:
with the frontier as dead ends (a "yes" is then proven) and as goal states (a "no" is
then proven); when they differ the verdict is None.  A policy is given only when proven.
"""

from __future__ import annotations

from array import array
from collections import deque
from dataclasses import dataclass, field, replace
from typing import Callable, Iterable, Sequence

from .graph import Progress
from .limits import DEFAULT_STATE_LIMIT
from .outcome_graph import OutcomeBuilder, OutcomeGraph, explore_outcomes, initial_of
from .policy_search import ASKED, SearchedPolicy, SearchedVerdicts, searched_verdicts
from .system import ActionChoice, System

Say = Callable[[str], None]


# ---------------------------------------------------------------- fixpoints


def _backward(g: OutcomeGraph, goal: bytearray, allowed: bytearray | None,
              own_only: bool) -> tuple[bytearray, list[int]]:
    """States with a route to a goal state through ``allowed`` steps (None: all), each
    step followed along its own successor (``own_only``) or any outcome; and the step
    by which each was reached first (-1 at goal states)."""
    n = len(g)
    offsets, into = g.reverse_own if own_only else g.reverse_all
    src = g.step_source
    mark = bytearray(goal)
    toward = [-1] * n
    queue = deque(i for i in range(n) if goal[i])
    while queue:
        v = queue.popleft()
        for r in range(offsets[v], offsets[v + 1]):
            k = into[r]
            u = src[k]
            if mark[u] or (allowed is not None and not allowed[k]):
                continue
            mark[u] = 1
            toward[u] = k
            queue.append(u)
    return mark, toward


def _allowed(g: OutcomeGraph, inside: bytearray, hazards_only: bool) -> bytearray:
    """The steps all of whose outcomes (hazard outcomes only, when asked) lie ``inside``."""
    flags = bytearray(map(inside.__getitem__, g.outcome_target))  # per outcome: inside
    if hazards_only:
        for k in range(g.n_steps):
            flags[g.outcome_offsets[k]] = 1  # the action's own successor does not count
    out = bytearray(b"\x01") * g.n_steps
    step = g.outcome_step
    j = flags.find(0)
    while j >= 0:  # only the outcomes outside are visited
        out[step[j]] = 0
        j = flags.find(0, j + 1)
    return out


@dataclass(frozen=True)
class Levels:
    """R_0, R_1, ... as far as computed; ``stable``: the last one is the limit R_inf."""

    sets: tuple[bytearray, ...]
    stable: bool

    def at(self, k: int) -> bytearray | None:
        """R_k (None for k = -1: every state); past the computed ones only when stable."""
        if k < 0:
            return None
        if k < len(self.sets):
            return self.sets[k]
        if not self.stable:
            raise ValueError(f"R_{k} was not computed")
        return self.sets[-1]

    @property
    def limit(self) -> bytearray:
        if not self.stable:
            raise ValueError("the limit R_inf was not reached")
        return self.sets[-1]


def resilience_levels(g: OutcomeGraph, goal: bytearray, depth: int | None) -> Levels:
    """R_0 .. R_depth (None: up to the limit), stopping early once R_k = R_{k-1}."""
    sets: list[bytearray] = []
    allowed = None
    while True:
        r, _ = _backward(g, goal, allowed, own_only=True)
        if sets and r == sets[-1]:
            return Levels(tuple(sets), True)
        sets.append(r)
        if depth is not None and len(sets) > depth:
            return Levels(tuple(sets), False)
        allowed = _allowed(g, r, hazards_only=True)


def resilient_routes(g: OutcomeGraph, goal: bytearray) -> list[int]:
    """For each state of R_inf the step of a route to the goal inside it (-1 at goal states
    and outside): a step whose hazard outcomes all stay in R_inf and whose own successor
    is one step nearer the goal (so following the steps by own successors is a plan, and
    every hazard on the way leaves another such route).  Among such steps the one of the
    lowest ground action, so that the route from a state depends on the states reachable
    from it, not on where the graph was explored from.  Sound past the state limit: the
    frontier has no route."""
    inside = resilience_levels(g, goal, None).limit
    allowed = _allowed(g, inside, hazards_only=True)
    reached, toward = _backward(g, goal, allowed, own_only=True)
    dist = [-1] * len(g)
    for u in range(len(g)):  # distances along the first-found steps: the BFS layers
        chain = []
        while dist[u] < 0 and reached[u]:
            if goal[u]:
                dist[u] = 0
                break
            chain.append(u)
            u = g.outcome_target[g.outcome_offsets[toward[u]]]
        for v in reversed(chain):
            dist[v] = dist[g.outcome_target[g.outcome_offsets[toward[v]]]] + 1
    best = [-1] * len(g)
    for u in range(len(g)):
        if dist[u] > 0:
            best[u] = min((k for k in g.steps(u) if allowed[k]
                           and dist[g.outcome_target[g.outcome_offsets[k]]] == dist[u] - 1),
                          key=lambda k: g.step_action[k])
    return best


def strong_cyclic(g: OutcomeGraph, goal: bytearray) -> tuple[bytearray, list[int]]:
    """The states with a strong-cyclic policy (the greatest fixpoint) and its progress step.

    X starts as every state; each round keeps the states with a route to the goal through
    steps all of whose outcomes are in X, and drops the steps with an outcome it removed."""
    inside = bytearray(b"\x01") * len(g)
    alive = bytearray(b"\x01") * g.n_steps
    offsets, into = g.reverse_all
    while True:
        found, toward = _backward(g, goal, alive, own_only=False)
        if found == inside:
            return found, toward
        for v in range(len(g)):
            if inside[v] and not found[v]:
                for r in range(offsets[v], offsets[v + 1]):
                    alive[into[r]] = 0
        inside = found


def strong(g: OutcomeGraph, goal: bytearray) -> tuple[bytearray, list[int]]:
    """The states with a strong (acyclic) policy (the least fixpoint) and its step: one
    whose outcomes all entered the fixpoint earlier."""
    off = g.outcome_offsets
    missing = array("i", (off[k + 1] - off[k] for k in range(g.n_steps)))
    offsets, into = g.reverse_all
    src = g.step_source
    mark = bytearray(goal)
    toward = [-1] * len(g)
    queue = deque(i for i in range(len(g)) if goal[i])
    while queue:
        v = queue.popleft()
        for r in range(offsets[v], offsets[v + 1]):
            k = into[r]
            missing[k] -= 1
            u = src[k]
            if missing[k] == 0 and not mark[u]:
                mark[u] = 1
                toward[u] = k
                queue.append(u)
    return mark, toward


# ---------------------------------------------------------------- policies


@dataclass(frozen=True)
class Policy:
    """A policy of one mission: the step it takes in each state it can reach from the
    initial states (goal states end it).  ``kind`` is "strong" or "strong-cyclic"."""

    kind: str
    graph: OutcomeGraph = field(repr=False)
    initial: tuple[int, ...]
    step: dict[int, int]  # state id -> step index of the graph

    @property
    def size(self) -> int:
        """The states where the policy acts."""
        return len(self.step)

    def states(self) -> list[int]:
        """Every state the policy reaches (goal states included), in the order found."""
        seen = dict.fromkeys(self.initial)
        queue = deque(seen)
        while queue:
            u = queue.popleft()
            k = self.step.get(u)
            if k is None:
                continue
            for j in self.graph.outcomes(k):
                t = self.graph.outcome_target[j]
                if t not in seen:
                    seen[t] = None
                    queue.append(t)
        return list(seen)


def initial_states(g: OutcomeGraph) -> list[int]:
    """The encoded initial states (the starts and the consequences of the hazards at them),
    the states themselves, not their relevant parts."""
    if not g.merged:
        return [g.states[i] for i in g.initial]
    rel = g.relevance
    return initial_of(g.task, rel.actions, rel.hazards, rel.goal, g.origins)


LISTED = 20_000  # a policy reaching more states than this is not listed state by state
FIRST_LISTED = 1_000  # past this the fixpoint's own policy gives way to one that merges more


def listed_policy(policy: Policy, cap: int = LISTED) -> Policy | None:
    """A policy of a merged graph on the states themselves: each state takes the step of its
    relevant part, from the start states given (the policy of the quotient is one of the
    original graph, ``relevance.py``).  None when it reaches more than ``cap`` states."""
    g = policy.graph
    if not g.merged:
        return policy
    rel = g.relevance
    b = OutcomeBuilder(g.task, rel.actions, rel.hazards, rel.goal)
    starts = tuple(dict.fromkeys(b.id(s) for s in g.origins))
    arrivals = tuple(tuple(dict.fromkeys(b.id(t) for _, t in b.after(b.states[c]))) for c in starts)
    step: dict[int, int] = {}
    i = 0
    while i < len(b.states):
        if len(b.states) > cap:
            return None
        if not b.goal[i]:
            k = policy.step[g.ids[rel.project(b.states[i])]]
            step[i] = len(b.s_act)
            b.expand(i, only=g.step_action[k])
            assert len(b.s_act) == step[i] + 1, "a state and its relevant part have the same steps"
        else:
            b.expand(i)
        i += 1
    h = b.graph(starts, arrivals, i, True, g.origins)
    return Policy(policy.kind, h, h.initial, step)


def _compact(kind: str, g: OutcomeGraph, inside: bytearray, toward: list[int]) -> Policy | None:
    """Another policy of the states ``inside`` (the fixpoint of ``kind``, reached by the steps
    ``toward``), chosen to reach few states once unmerged: from the initial states, breadth
    first, each state takes, among its steps with every outcome inside and none farther from
    the goal than itself (the fixpoint's own step always among them), the one with the
    fewest outcomes the policy does not hold yet (the fixpoint's own step first, then the
    lowest ground action).  On triangle-tireworld that changes the tyre wherever there is a
    spare, flat or not, so the spares left behind are the same whatever happened: a few
    states per place.  None unless the result is a policy of its kind (a goal state
    reachable inside it from every state; no cycle for a strong one)."""
    off, tgt = g.outcome_offsets, g.outcome_target
    alive = _allowed(g, inside, hazards_only=False)
    rank = _distances(g, alive)
    step: dict[int, int] = {}
    seen = set(g.initial)
    queue = deque(g.initial)
    while queue:
        u = queue.popleft()
        if g.goal[u]:
            continue
        own = toward[u]
        best, best_key = own, None
        for k in g.steps(u):
            outs = tgt[off[k]:off[k + 1]]
            if k != own and not (alive[k] and all(rank[t] <= rank[u] for t in outs)):
                continue
            key = (sum(1 for t in set(outs) if t not in seen), k != own, g.step_action[k])
            if best_key is None or key < best_key:
                best, best_key = k, key
        step[u] = best
        for t in tgt[off[best]:off[best + 1]]:
            if t not in seen:
                seen.add(t)
                queue.append(t)
    found = Policy(kind, g, g.initial, step)
    return found if _is_policy(found) else None


def _distances(g: OutcomeGraph, allowed: bytearray) -> list[int]:
    """Steps to a goal state through ``allowed`` steps, each followed along any outcome (-1: none)."""
    offsets, into = g.reverse_all
    src = g.step_source
    dist = [-1] * len(g)
    queue = deque(i for i in range(len(g)) if g.goal[i])
    for i in queue:
        dist[i] = 0
    while queue:
        v = queue.popleft()
        for r in range(offsets[v], offsets[v + 1]):
            k = into[r]
            u = src[k]
            if dist[u] < 0 and allowed[k]:
                dist[u] = dist[v] + 1
                queue.append(u)
    return dist


def _is_policy(p: Policy) -> bool:
    """Every state reaches a goal state inside the policy; a strong one has no cycle."""
    g = p.graph
    states = p.states()
    into: dict[int, list[int]] = {u: [] for u in states}
    for u, k in p.step.items():
        for j in g.outcomes(k):
            into[g.outcome_target[j]].append(u)
    if p.kind == "strong":  # Kahn's order from the goal states: every state placed iff no cycle
        left = {u: len(set(g.outcome_target[j] for j in g.outcomes(k))) for u, k in p.step.items()}
        queue = deque(u for u in states if g.goal[u])
        placed = 0
        while queue:
            v = queue.popleft()
            placed += 1
            for u in set(into[v]):
                left[u] -= 1
                if left[u] == 0:
                    queue.append(u)
        return placed == len(states)
    reach = {u for u in states if g.goal[u]}
    queue = deque(reach)
    while queue:
        for u in into[queue.popleft()]:
            if u not in reach:
                reach.add(u)
                queue.append(u)
    return len(reach) == len(states)


def _policy(kind: str, g: OutcomeGraph, toward: list[int]) -> Policy:
    """The policy ``toward`` defines, on the states it reaches from the initial states."""
    step: dict[int, int] = {}
    queue = deque(g.initial)
    seen = set(queue)
    while queue:
        u = queue.popleft()
        if g.goal[u]:
            continue
        k = toward[u]
        if k < 0:
            raise AssertionError(f"state {u} is in the fixpoint but has no step")
        step[u] = k
        for j in g.outcomes(k):
            t = g.outcome_target[j]
            if t not in seen:
                seen.add(t)
                queue.append(t)
    return Policy(kind, g, g.initial, step)


# ---------------------------------------------------------------- one mission, one system


@dataclass(frozen=True)
class MissionDepth:
    """The deep verdicts of one mission (None: left open by the state limit)."""

    name: str
    graph: OutcomeGraph | None  # None: the mission's starts are unknown
    levels: tuple[bool | None, ...]  # k-resilient for k = 0, 1, ..; with ``stable`` the last holds on
    stable: bool  # the levels reached the limit R_inf
    k_resilient: bool | None
    strong_cyclic: bool | None
    strong: bool | None
    policy: Policy | None  # the strong policy if one exists, else the strong-cyclic one
    searched: SearchedPolicy | None = None  # the policy a search from the start found (the graph's aside)
    merged_policy: Policy | None = None  # on a merged graph: the policy of its states (relevant parts)
    starts_known: bool = True  # False: the mission starts where the previous one ends, not known
    touched: int = 0  # states the policy searches generated


@dataclass(frozen=True)
class DeepResult:
    depth: int | None  # None: inf
    choice: ActionChoice
    missions: tuple[MissionDepth, ...]
    asked: frozenset[str] = ASKED  # the deep questions asked ("k-resilient", "strong-cyclic", "strong")

    @property
    def undecided(self) -> list[str]:
        """The questions asked that some mission leaves open."""
        return [q for q in ("k-resilient", "strong-cyclic", "strong")
                if q in self.asked and getattr(self, q.replace("-", "_")) is None]

    @property
    def k_resilient(self) -> bool | None:
        return all3(m.k_resilient for m in self.missions)

    @property
    def strong_cyclic(self) -> bool | None:
        return all3(m.strong_cyclic for m in self.missions)

    @property
    def strong(self) -> bool | None:
        return all3(m.strong for m in self.missions)

    @property
    def complete(self) -> bool:
        """Every mission's graph explored whole, or its questions decided by policy search."""
        return all(m.graph.complete if m.graph is not None else m.starts_known and m.touched > 0
                   for m in self.missions)


def all3(values: Iterable[bool | None]) -> bool | None:
    """Three-valued conjunction: False if any is False, else None if any is None."""
    values = list(values)
    if False in values:
        return False
    return None if None in values else True


def _decided(lower: bool, upper: bool) -> bool | None:
    """A verdict from its proven-yes and proven-no bounds."""
    return True if lower else (False if not upper else None)


def _k_holds(levels: Levels, k: int, g: OutcomeGraph) -> bool:
    """Every start in R_k and every consequence of a hazard at a start in R_{k-1}."""
    here, before = levels.at(k), levels.at(k - 1)
    return all(here[c] and all(before is None or before[t] for t in ts) for c, ts in zip(g.starts, g.arrivals))


def _level_verdicts(g: OutcomeGraph, bounds: list[bytearray], depth: int | None) -> tuple[
        tuple[bool | None, ...], bool]:
    """k-resilience for k = 0, 1, .. up to ``depth``, or (None) up to the first k from which
    it no longer changes; and whether that limit was reached."""
    computed = [resilience_levels(g, goal, depth) for goal in bounds]
    stable = all(lv.stable for lv in computed)
    # once stable, k = len(sets) has R_k = R_{k-1} = R_inf for both bounds: the limit's verdict
    last = max(len(lv.sets) for lv in computed) - (0 if stable else 1)
    if depth is not None:
        last = min(last, depth)
    return tuple(_decided(_k_holds(computed[0], k, g), _k_holds(computed[-1], k, g))
                 for k in range(last + 1)), stable


def analyze_mission(name: str, g: OutcomeGraph, depth: int | None) -> MissionDepth:
    """The deep verdicts of one mission on its outcome graph."""
    bounds = [g.goal] if g.complete else [g.goal, bytearray(x | y for x, y in zip(g.goal, g.frontier))]
    levels, stable = _level_verdicts(g, bounds, depth)
    k_res = levels[-1] if depth is None else levels[min(depth, len(levels) - 1)]
    policy = None
    verdicts = []
    for kind, fixpoint in (("strong", strong), ("strong-cyclic", strong_cyclic)):
        low, toward = fixpoint(g, bounds[0])
        high = fixpoint(g, bounds[-1])[0] if len(bounds) > 1 else low
        proven = all(low[i] for i in g.initial)
        verdicts.append(_decided(proven, all(high[i] for i in g.initial)))
        if proven and policy is None:
            policy, chosen = _policy(kind, g, toward), (kind, low, toward)
    if policy is None or not g.merged:
        return MissionDepth(name, g, levels, stable, k_res, verdicts[1], verdicts[0], policy)
    listed = listed_policy(policy, FIRST_LISTED)
    if listed is None:  # the fixpoint's own policy reaches too many states: one that merges them
        kind, inside, toward = chosen
        policy = _compact(kind, g, inside, toward) or policy
        listed = listed_policy(policy, LISTED)
    return MissionDepth(name, g, levels, stable, k_res, verdicts[1], verdicts[0], listed, merged_policy=policy)


def analyze_depth(system: System, depth: int | None, starts: Sequence[Sequence[int] | None],
                  choice: ActionChoice | None = None, limit: int | None = None,
                  progress: Progress | None = None, say: Say | None = None, merge: bool = True,
                  asked: frozenset[str] = ASKED, search: bool = True) -> DeepResult:
    """The deep verdicts ``asked`` of every mission under ``choice`` (default: the visible actions).

    ``starts`` gives each mission's start states (encoded); None for a mission whose
    starts are unknown (it starts where the previous one ends, and the one-step
    analysis could not tell where: its verdicts are None).  With ``search`` the policy
    searches from the start decide first (``policy_search.searched_verdicts``), and the
    state graph is explored only for what they leave open; without it the graph is
    explored first and searched from the start only past the state limit (the enumerating
    analysis, the oracle).  ``merge``: states merged by their relevant parts
    (``relevance.py``; the same verdicts, fewer states).
    """
    choice = choice or system.visible_only()
    task = system.ground
    budget = limit or DEFAULT_STATE_LIMIT
    out = []
    for ms, ss in zip(system.missions, starts):
        if ss is None:
            out.append(MissionDepth(ms.name, None, (), False, None, None, None, None, starts_known=False))
            continue
        goal = task.condition(ms.goal)
        initial = tuple(initial_of(task, choice.actions, ms.hazards, goal, ss))
        sv = None
        if search:
            if say is not None:
                say(f"searching for a policy of mission '{ms.name}' from its start")
            sv = searched_verdicts(task, choice.actions, initial, ms.hazards, goal, depth, asked, budget, merge)
            if not sv.open(asked):
                out.append(_from_search(ms.name, sv))
                continue
        if say is not None:
            say(f"exploring the nondeterministic state graph of mission '{ms.name}' ({choice.label})")
        g = explore_outcomes(task, choice.actions, ss, ms.hazards, goal, limit, progress, merge=merge)
        found = analyze_mission(ms.name, g, depth)
        if sv is None and found.strong_cyclic is None:  # the limit cut the graph: search from the start
            if say is not None:
                say(f"searching for a strong-cyclic policy of mission '{ms.name}' from its start")
            sv = searched_verdicts(task, choice.actions, initial, ms.hazards, goal, depth,
                                   frozenset({"strong-cyclic"}), budget, merge)
        out.append(_combined(found, sv) if sv is not None else found)
    return DeepResult(depth, choice, tuple(out), asked)


def _from_search(name: str, sv: SearchedVerdicts) -> MissionDepth:
    """A mission every question asked of which the policy searches decided."""
    levels = (True,) if sv.k_resilient else ()
    return MissionDepth(name, None, levels, bool(sv.k_resilient), sv.k_resilient, sv.strong_cyclic, sv.strong,
                        None, sv.policy, touched=sv.touched)


def _combined(found: MissionDepth, sv: SearchedVerdicts) -> MissionDepth:
    """The graph's verdicts, the searches' where the state limit left the graph's open."""
    def either(mine: bool | None, theirs: bool | None) -> bool | None:
        return theirs if mine is None else mine

    return replace(found, k_resilient=either(found.k_resilient, sv.k_resilient),
                   strong_cyclic=either(found.strong_cyclic, sv.strong_cyclic),
                   strong=either(found.strong, sv.strong),
                   searched=sv.policy if found.policy is None else None, touched=sv.touched)


# ---------------------------------------------------------------- words


def depth_label(depth: int | None) -> str:
    return "inf" if depth is None else str(depth)


def describe(r: DeepResult) -> list[str]:
    """The deep verdicts in plain words, one line each."""
    k = depth_label(r.depth)
    parts = []
    if "k-resilient" in r.asked:
        parts.append(_k_words(r.k_resilient, r.depth))
    if "strong-cyclic" in r.asked:
        parts.append(f"strong-cyclic policy: {_yes(r.strong_cyclic)}")
    if "strong" in r.asked:
        parts.append(f"strong policy: {_yes(r.strong)}")
    lines = [f"deep resilience ({r.choice.label}, depth {k}): {'; '.join(parts)}"]
    for m in r.missions:
        lines.append("  " + _mission_words(m, r.asked))
    return lines


def _yes(v: bool | None) -> str:
    return {True: "yes", False: "no", None: "unknown (state limit)"}[v]


def _k_words(v: bool | None, depth: int | None) -> str:
    if depth is None:
        what = "resilient to any number of successive hazards (k-resilient for every k)"
    elif depth == 0:
        what = "0-resilient (a plan exists)"
    else:
        what = (f"{depth}-resilient (every state a plan reaches through up to {depth} "
                f"hazard{'s' * (depth != 1)} keeps a plan)")
    return f"{what}: {_yes(v)}"


def _policy_words(m: MissionDepth) -> str:
    if m.policy:
        return f"{m.policy.kind} policy over {m.policy.size} state{'s' * (m.policy.size != 1)}"
    if m.merged_policy:
        return (f"{m.merged_policy.kind} policy over {m.merged_policy.size} merged states (more than "
                f"{LISTED} states once unmerged: not listed)")
    if m.searched:
        n = len(m.searched.policy)
        merged = " (merged by the atoms a step can still read)" if m.searched.project is not None else ""
        return f"{m.searched.kind} policy over {n} state{'s' * (n != 1)}{merged}, found by a search from the start"
    if m.strong_cyclic is None:
        return "no policy proven within the state limit"
    return "no strong or strong-cyclic policy"


def _mission_words(m: MissionDepth, asked: frozenset[str]) -> str:
    if not m.starts_known:
        return f"mission '{m.name}': its start states are unknown (the one-step analysis stopped at the state limit)"
    if m.graph is None:
        size = f"decided by policy search from the start, {m.touched} states generated"
        if m.k_resilient is None or "k-resilient" not in asked:
            return f"mission '{m.name}' ({size}): {_policy_words(m)}"
        how = "resilient to any number of successive hazards" if m.k_resilient else \
            "not resilient to any number of successive hazards"
        return f"mission '{m.name}' ({size}): {how}; {_policy_words(m)}"
    g = m.graph
    size = f"{len(g)} states, {g.n_steps} steps"
    if not g.complete:
        size += f", state limit reached after {g.expanded} expanded"
    if g.merged:
        size += ", states merged by the atoms a step can still read"
    return f"mission '{m.name}' ({size}): {_levels_words(m)}; {_policy_words(m)}"


def _levels_words(m: MissionDepth) -> str:
    """The levels in words (they hold for k = 0 .. some k, then no longer: R_k decreases)."""
    lv = m.levels
    held = sum(1 for v in lv if v)
    if held == len(lv):
        return "k-resilient for every k" if m.stable else f"k-resilient for k = 0 .. {held - 1}"
    if held == 0:
        return "no plan from the start" if lv[0] is False else "whether a plan exists is unknown (state limit)"
    if lv[held] is None:
        return f"k-resilient for k = 0 .. {held - 1}; for k = {held} unknown (state limit)"
    return f"k-resilient for k = 0 .. {held - 1}, not for k >= {held}"
