"""The brute-force oracle: the definitions read literally, on tiny explicit systems.

Nothing here reasons about graphs: plans are enumerated as action sequences and
every verdict is the definition's quantifier over them.  Plans are infinitely
many (they may revisit states), so the enumeration is cut at a length bound,
which is exact by two small lemmas (n = number of states):

- cutting the loop between two visits of one state leaves a plan whose
  (state, next action) pairs are a subset of the original's, so its counting
  hazards are too: if a robust, or a non-fragile, plan exists, one of at most
  n - 1 steps does, and a plan exists at all iff one of at most n - 1 steps does;
- a non-resilient plan has a fatal hazard at some state s with some next step;
  shortening the walk to s and the walk from the step on gives one of at most
  2n - 1 steps.

So enumerating every plan of at most 2n - 1 steps answers every question.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Edge:
    source: int
    action: str  # the action schema's name (what triggers refer to)
    target: int


@dataclass(frozen=True)
class Hazard:
    name: str
    source: int
    consequence: int
    triggers: frozenset[str] | None  # None: unrestricted


@dataclass(frozen=True)
class ExplicitSystem:
    n: int
    edges: tuple[Edge, ...]  # each edge is one ground action
    hazards: tuple[Hazard, ...]


@dataclass(frozen=True)
class Verdicts:
    fragile: bool
    robust: bool
    resilient: bool


def plans(system: ExplicitSystem, start: int, goal: frozenset[int], max_len: int) -> list[tuple[int, ...]]:
    """Every plan (a tuple of edge indices) of at most ``max_len`` steps from ``start`` to the goal."""
    out = []
    by_source: dict[int, list[int]] = {}
    for k, e in enumerate(system.edges):
        by_source.setdefault(e.source, []).append(k)

    def rec(state: int, seq: tuple[int, ...]) -> None:
        if state in goal:
            out.append(seq)
        if len(seq) == max_len:
            return
        for k in by_source.get(state, ()):
            rec(system.edges[k].target, seq + (k,))

    rec(start, ())
    return out


def has_plan(system: ExplicitSystem, start: int, goal: frozenset[int]) -> bool:
    return bool(plans(system, start, goal, max(system.n - 1, 0)))


def counting_hazards(system: ExplicitSystem, start: int, plan: tuple[int, ...],
                     active: frozenset[str]) -> list[tuple[int, Hazard]]:
    """(position, hazard) for every hazard counting on the plan's path, per SPEC section 1."""
    path = [start] + [system.edges[k].target for k in plan]
    out = []
    for i, s in enumerate(path):
        nxt = system.edges[plan[i]].action if i < len(plan) else None
        for h in system.hazards:
            if h.name in active and h.source == s and (
                    h.triggers is None or (nxt is not None and nxt in h.triggers)):
                out.append((i, h))
    return out


def classify_plan(system: ExplicitSystem, start: int, plan: tuple[int, ...], goal: frozenset[int],
                  active: frozenset[str]) -> Verdicts:
    counted = counting_hazards(system, start, plan, active)
    fragile = any(not has_plan(system, h.consequence, goal) for _, h in counted)
    robust = not counted
    resilient = all(has_plan(system, h.consequence, goal) for _, h in counted)
    return Verdicts(fragile, robust, resilient)


def classify_start(system: ExplicitSystem, start: int, goal: frozenset[int],
                   active: frozenset[str]) -> Verdicts:
    """The system-level verdicts of the one mission (start, goal)."""
    every = [classify_plan(system, start, p, goal, active)
             for p in plans(system, start, goal, 2 * system.n - 1)]
    return Verdicts(fragile=all(v.fragile for v in every),
                    robust=any(v.robust for v in every),
                    resilient=bool(every) and all(v.resilient for v in every))


def ends(system: ExplicitSystem, starts: frozenset[int], goal: frozenset[int],
         active: frozenset[str]) -> frozenset[int]:
    """Goal states the system can be in when the mission is achieved: executions that follow
    plans (each step the first of some plan) and suffer the hazards that count on them."""
    out = set()

    def moves(u: int) -> list[int]:
        if not has_plan(system, u, goal):
            return []
        steps = [e for e in system.edges if e.source == u and has_plan(system, e.target, goal)]
        names = {e.action for e in steps}
        nxt = [e.target for e in steps]
        nxt += [h.consequence for h in system.hazards if h.name in active and h.source == u
                and (h.triggers is None or h.triggers & names)]
        return nxt

    def rec(u: int, depth: int) -> None:
        if u in goal and has_plan(system, u, goal):
            out.add(u)
        if depth == system.n:
            return
        for v in moves(u):
            rec(v, depth + 1)

    for c in starts:
        rec(c, 0)
    return frozenset(out)


# ---------------------------------------------------------------- obtainable unlock sets


def walk_ends(system: ExplicitSystem, start: int) -> frozenset[int]:
    """Every state some action sequence from ``start`` ends in (a state reached at all is reached
    in at most n - 1 steps); hazards are not the agent's to cause, so only edges count."""
    every = frozenset(range(system.n))
    return frozenset(_end(system, start, p) for p in plans(system, start, every, max(system.n - 1, 0)))


def _end(system: ExplicitSystem, start: int, plan: tuple[int, ...]) -> int:
    return system.edges[plan[-1]].target if plan else start


def mission_verdicts(system: ExplicitSystem, starts: frozenset[int], goal: frozenset[int],
                     active: frozenset[str]) -> Verdicts:
    """A mission's verdicts over all of its starts (fragile if some start is, robust and resilient
    if every start is)."""
    per = [classify_start(system, c, goal, active) for c in starts]
    return Verdicts(any(v.fragile for v in per), all(v.robust for v in per), all(v.resilient for v in per))


def needs(visible: ExplicitSystem, starts: frozenset[int], goal: frozenset[int], active: frozenset[str],
          target: str) -> bool:
    """Is an unlock set for ``target`` ("robust" or "resilient") needed on the mission?  With the
    visible actions alone, it cannot start, or lacks the target verdict, or is not resilient."""
    v = mission_verdicts(visible, starts, goal, active)
    return not (starts and getattr(v, target) and v.resilient)


def obtainable(obtaining: ExplicitSystem, unlocked: ExplicitSystem, visible_u: frozenset[int],
               missions: list[tuple[frozenset[int], frozenset[int]]], needed: list[bool]) -> bool:
    """The definition, literally: for every mission (starts, goal) that needs U and each start c,
    an action sequence of ``obtaining`` (the visible-only actions, U's empowering actions, U once
    visible) from c ends in a state s where every action of U is visible (``visible_u``), and a
    plan for (s, goal) exists with the visible actions and U (``unlocked``)."""
    return all(any(s in visible_u and has_plan(unlocked, s, goal) for s in walk_ends(obtaining, c))
               for (starts, goal), need in zip(missions, needed) if need for c in starts)
