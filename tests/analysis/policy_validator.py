"""An independent validator of the policies ``afplan classify --depth --policy`` writes.

Its own code path, as ``oracle.py`` is for the one-step verdicts: it reads the policy
document (the JSON of docs/analysis.md, "Deep resilience") and replays every outcome
of every policy state with the lifted interpreter (``pddl/semantics.py``) on atom
sets, reading the authored domain's rules itself -- an action applies only while its
visibility predicate holds, an empowering action also sets the visibility predicates
of the actions it makes visible, a triggered hazard strikes instead of its trigger
(in the state before it), an unrestricted one after the step (in the state it led
to) -- with the hazard schemas' own groundings (``HazardSchema.consequences``, the
hazard rule's one home).  Nothing of the analysis (grounding, integer encoding,
successor generator, outcome graph) is used.

``validate`` raises ``PolicyError`` naming the first thing wrong:

- the document's format, version, kind, domain or problem;
- the initial states are not the start and the consequences of the unrestricted
  hazards there;
- a state's ``goal`` flag is wrong; a non-goal state has no action (not closed);
- an action is not applicable, or is not in the action set (an empowering action
  among the visible ones);
- the outcomes listed are not exactly the step's outcomes, or name no listed state;
- strong-cyclic: some state cannot reach a goal state inside the policy graph;
  strong: the policy graph has a cycle.
"""

from __future__ import annotations

import json
from collections import deque
from pathlib import Path
from typing import Any

from antifragile_pddl.authoring.declarations import AuthoredDomain, Partition, read_authored
from antifragile_pddl.pddl import model as m
from antifragile_pddl.pddl.reader import read_problem
from antifragile_pddl.pddl.semantics import Semantics

State = frozenset  # of m.Atom


class PolicyError(AssertionError):
    pass


def validate_files(policy: str | Path, domain: str | Path, problem: str | Path) -> dict[str, Any]:
    """Validate the policy file against the domain and problem files; return the document."""
    doc = json.loads(Path(policy).read_text())
    authored = read_authored(domain)
    validate(doc, authored, read_problem(problem, authored.domain))
    return doc


def validate(doc: dict[str, Any], authored: AuthoredDomain, problem: m.Problem, *,
             goal: m.Formula | None = None, start: frozenset[m.Atom] | None = None,
             hazards: frozenset[str] | None = None) -> None:
    """Raise PolicyError unless ``doc`` is a policy of its kind for the mission (``start``,
    ``goal``; default: the problem's, with the visible actions visible) facing ``hazards``
    (default: every declared hazard)."""
    _check(doc.get("format") == "afplan-policy" and doc.get("version") == 1, "not an afplan-policy document, version 1")
    _check(doc["kind"] in ("strong", "strong-cyclic"), f"unknown kind {doc['kind']!r}")
    _check(doc["domain"] == authored.domain.name and doc["problem"] == problem.name,
           "the policy is for another domain or problem")
    world = _World(authored, problem, goal, hazards, start)
    if hazards is None:
        _check(set(doc["hazards"]) == {h.name for h in authored.hazards}, "the hazards are not the declared ones")
    states = {s["id"]: s for s in doc["states"]}
    full = {i: world.full(s["atoms"]) for i, s in states.items()}
    _check(len(set(full.values())) == len(full), "two ids name one state")
    want = {world.start} | set(world.after_step(world.start))
    if doc.get("partial"):
        _check(doc["size"] == sum(1 for s in states.values() if s["action"] is not None), "wrong size")
        return _validate_partial(doc, world, states, full, want)
    _check({full[i] for i in doc["initial"]} == want, "the initial states are not the start and the consequences "
                                                      "of the hazards at it")
    for i, s in states.items():
        _check_state(world, s, full, doc["actions"])
    if doc["kind"] == "strong-cyclic":
        _check_goal_reachable(states)
    else:
        _check_acyclic(states)
    _check(doc["size"] == sum(1 for s in states.values() if s["action"] is not None), "wrong size")


PARTIAL_REPLAY = 20_000  # states of the full outcome graph a partial-state policy is replayed on


def _validate_partial(doc: dict[str, Any], world: "_World", states: dict[int, dict[str, Any]],
                      full: dict[int, State], want: set[State]) -> None:
    """A partial-state policy: each entry's atoms (and the static ones) a part of a state; a
    state takes the action of the entry with the most atoms among those it contains.  Replayed
    on the states themselves from the initial ones (up to PARTIAL_REPLAY states): every state
    reached is a goal state or matched by an entry whose action applies, every outcome matched
    by one of the entry's listed outcomes (or a goal state), and the policy of its kind on
    the states themselves (a goal reachable from each; no cycle for a strong one)."""
    def match(state: State) -> int | None:
        found = [i for i, part in full.items() if part <= state]
        if not found:
            return None
        best = max(len(full[i]) for i in found)
        top = [i for i in found if len(full[i]) == best]
        _check(len(top) == 1, f"entries {top} both match a state: the policy is ambiguous")
        return top[0]

    ids: dict[State, int] = {}
    graph: dict[int, dict[str, Any]] = {}
    queue = deque()
    for s in sorted(want, key=lambda st: sorted(map(str, st))):
        e = match(s)
        _check(e is not None and e in doc["initial"], "an initial state matches no initial entry")
        ids[s] = len(ids)
        queue.append(s)
    while queue and len(ids) <= PARTIAL_REPLAY:
        s = queue.popleft()
        is_goal = world.sem.holds(world.goal, s, {})
        graph[ids[s]] = {"goal": is_goal, "outcomes": []}
        if is_goal:
            continue
        e = match(s)
        _check(e is not None, "a state the policy reaches matches no entry (the policy is not closed)")
        entry = states[e]
        _check(not entry["goal"] and entry["action"] is not None, f"entry {e}: a goal entry matches a non-goal state")
        name, *args = entry["action"].strip("()").split()
        _check(world.applicable(name, tuple(args), s), f"entry {e}: {entry['action']} is not applicable in a state it matches")
        if doc["actions"] == "visible actions":
            _check(world.roles[name].partition is not Partition.EMPOWERING, f"entry {e}: {entry['action']} is empowering")
        for t in sorted(world.outcomes(name, tuple(args), s), key=lambda st: sorted(map(str, st))):
            if not world.sem.holds(world.goal, t, {}):
                _check(match(t) in entry["outcomes"], f"entry {e}: an outcome of {entry['action']} matches "
                                                      f"no listed outcome")
            if t not in ids:
                ids[t] = len(ids)
                queue.append(t)
            graph[ids[s]]["outcomes"].append(ids[t])
    if queue:  # past the replay limit: the entries' own graph only
        graph = {i: {"goal": s["goal"], "outcomes": s["outcomes"]} for i, s in states.items()}
    for i in list(graph):
        graph[i]["outcomes"] = [t for t in graph[i]["outcomes"] if t in graph]
    if doc["kind"] == "strong-cyclic":
        _check_goal_reachable(graph)
    else:
        _check_acyclic(graph)


def _check(ok: bool, message: str) -> None:
    if not ok:
        raise PolicyError(message)


def _check_state(world: "_World", s: dict[str, Any], full: dict[int, State], actions: str) -> None:
    state = full[s["id"]]
    is_goal = world.sem.holds(world.goal, state, {})
    _check(s["goal"] == is_goal, f"state {s['id']}: goal is {is_goal}, not {s['goal']}")
    if is_goal:
        _check(s["action"] is None and not s["outcomes"], f"state {s['id']}: the policy acts in a goal state")
        return
    _check(s["action"] is not None, f"state {s['id']}: not a goal state and no action (the policy is not closed)")
    name, *args = s["action"].strip("()").split()
    _check(world.applicable(name, tuple(args), state), f"state {s['id']}: {s['action']} is not applicable")
    if actions == "visible actions":
        _check(world.roles[name].partition is not Partition.EMPOWERING,
               f"state {s['id']}: {s['action']} is empowering, not in the visible actions")
    _check(all(t in full for t in s["outcomes"]), f"state {s['id']}: an outcome names no state of the policy")
    listed = {full[t] for t in s["outcomes"]}
    _check(listed == world.outcomes(name, tuple(args), state),
           f"state {s['id']}: the outcomes listed are not those of {s['action']}")


def _check_goal_reachable(states: dict[int, dict[str, Any]]) -> None:
    into: dict[int, set[int]] = {i: set() for i in states}
    for i, s in states.items():
        for t in s["outcomes"]:
            into[t].add(i)
    seen = {i for i, s in states.items() if s["goal"]}
    queue = deque(seen)
    while queue:
        for u in into[queue.popleft()]:
            if u not in seen:
                seen.add(u)
                queue.append(u)
    stuck = sorted(set(states) - seen)
    _check(not stuck, f"state {stuck[0] if stuck else ''}: no goal state is reachable inside the policy")


def _check_acyclic(states: dict[int, dict[str, Any]]) -> None:
    colour: dict[int, int] = {}  # 1 on the path, 2 done
    for root in states:
        if root in colour:
            continue
        stack = [(root, iter(states[root]["outcomes"]))]
        colour[root] = 1
        while stack:
            u, it = stack[-1]
            t = next(it, None)
            if t is None:
                colour[u] = 2
                stack.pop()
            elif colour.get(t) == 1:
                raise PolicyError(f"state {t}: on a cycle of a strong policy")
            elif t not in colour:
                colour[t] = 1
                stack.append((t, iter(states[t]["outcomes"])))


class _World:
    """The domain's rules on atom sets, read from the authored domain."""

    def __init__(self, authored: AuthoredDomain, problem: m.Problem, goal: m.Formula | None,
                 hazards: frozenset[str] | None, start: frozenset[m.Atom] | None):
        self.authored, self.sem = authored, Semantics(authored.domain, problem)
        self.roles = {r.action: r for r in authored.roles}
        self.goal = problem.goal if goal is None else goal
        self.hazards = [h for h in authored.hazards if hazards is None or h.name in hazards]
        if start is None:
            shown = {r.visibility for r in authored.roles if r.partition is Partition.VISIBLE and r.visibility}
            start = frozenset(problem.init) | {m.Atom(v) for v in shown}
        self.start = frozenset(start)
        # what no action or hazard changes (a visibility predicate nothing sets or clears
        # among it) holds as in the start in every state
        changed = {a.predicate for act in authored.domain.actions for a in m.atoms_of(act.effect)}
        changed |= {a.predicate for h in authored.hazards for a in m.atoms_of(h.effect)}
        changed |= {self.roles[t].visibility for r in authored.roles for t in r.makes_visible}
        self.static = frozenset(a for a in self.start if a.predicate not in changed)

    def full(self, atoms: list[str]) -> State:
        return State(m.Atom(p, tuple(args)) for p, *args in (a.strip("()").split() for a in atoms)) | self.static

    def applicable(self, name: str, args: tuple[str, ...], state: State) -> bool:
        role = self.roles.get(name)
        if role is None or (role.visibility and m.Atom(role.visibility) not in state):
            return False
        return self.sem.applicable(name, args, state)

    def apply(self, name: str, args: tuple[str, ...], state: State) -> State:
        after = self.sem.apply(name, args, state).state
        made = {m.Atom(self.roles[a].visibility) for a in self.roles[name].makes_visible}
        return after | made

    def after_step(self, state: State) -> list[State]:
        """The consequences of the unrestricted hazards whose source holds in ``state``."""
        return [t for h in self.hazards if h.triggers is None for t in h.consequences(self.sem, state)]

    def outcomes(self, name: str, args: tuple[str, ...], state: State) -> set[State]:
        own = self.apply(name, args, state)
        out = {own} | set(self.after_step(own))
        for h in self.hazards:
            if h.triggers is not None and name in h.triggers:
                out |= set(h.consequences(self.sem, state, name, args))
        return out
