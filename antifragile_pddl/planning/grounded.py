"""Ground once, search many times: replanning on a task translated once.

``GroundedTask.translate`` runs Fast Downward's translator once on an
envelope task (``authoring/envelope.py``: every operator and fact any replan
of a game may need), or reads its output back from the translation cache
(``translations.py``: a second run of the same files starts warm).  A ``Query`` then changes only what a replan changes --
the initial state, the goal, the enabled action schemas, whether hidden steps
pay their penalty, the hazard sources to avoid -- and is searched in process
(``search.py``) while the task is small, or by Fast Downward's search binary on
the stored translation rewritten for the query (no translator, no PDDL).

A query the translation cannot express is answered None and the caller makes
a fresh call: a goal that is not a conjunction of literals, an initial state
holding a fact the translator folded away or found unreachable, a static fact
that differs from the envelope's.  Plans are returned unvalidated, like every
planner's; ``solve.checked`` validates them against the query's own task.
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
import time
from dataclasses import dataclass, replace

from ..pddl import model as m
from ..pddl.writer import write_domain, write_problem
from . import fast_downward, processes, translations
from .plans import Plan, Step
from .results import PlanResult, PlanStatus, SearchConfig, search_config
from .sas import Operator, Rule, SasTask, Variable, operators_text, read_sas, value_atom, write_sas
from .search import Guard, Literal, StepGuard, Successors, uniform_cost
from .task import PlanningTask
from .translations import TranslationCache

BLIND = search_config("astar(blind())")
IN_PROCESS_BUDGET = 20_000  # states expanded in process before the search binary takes over
IN_PROCESS_MAX_OPERATORS = 25_000  # larger translations go to the search binary at once


@dataclass(frozen=True)
class Avoid:
    """A hazard to avoid: ground partial states (literals) where it may strike."""

    schemas: frozenset[str]  # the action schemas it strikes on (not to be taken in a source)
    at_goal: bool  # it strikes in the goal state too (not to end in a source)
    sources: tuple[tuple[tuple[m.Atom, bool], ...], ...]


@dataclass(frozen=True)
class AvoidSteps:
    """A hazard bound to its trigger's arguments: each ground trigger step, with the ground
    partial states (literals) where taking it may strike."""

    steps: tuple[tuple[tuple[str, tuple[str, ...]], tuple[tuple[tuple[m.Atom, bool], ...], ...]], ...]


@dataclass(frozen=True)
class Query:
    init: frozenset[m.Atom]
    goal: m.Formula
    schemas: frozenset[str]  # the action schemas enabled
    penalise_hidden: bool  # hidden steps cost the envelope's penalty more
    avoid: tuple[Avoid, ...] = ()
    avoid_steps: tuple[AvoidSteps, ...] = ()  # searched in process only


class GroundedTask:
    def __init__(self, envelope: PlanningTask, sas: SasTask, seconds: float, cached: bool = False):
        self.envelope, self.sas, self.seconds = envelope, sas, seconds
        self.cached = cached  # read from a translation cache, not translated now
        self.positive: dict[m.Atom, tuple[int, int]] = {}
        self.negative: dict[m.Atom, tuple[int, int]] = {}
        self.default: list[int | None] = []
        for var, v in enumerate(sas.variables):
            default = None
            for val, name in enumerate(v.values):
                named = value_atom(name)
                if named is None or not named[1]:
                    default = val
                if named is not None:
                    (self.positive if named[1] else self.negative)[named[0]] = (var, val)
            self.default.append(default)
        self.relevant = frozenset(
            x.predicate for a in envelope.domain.actions
            for x in (*m.atoms_of(a.precondition), *m.atoms_of(a.effect)))
        self.constant = frozenset(a for a in envelope.problem.init if self._folded(a))
        self.schema_of = {i: o.schema for i, o in enumerate(sas.operators)}
        self._groups: dict[tuple[int, int], list[int]] = {}
        for k, group in enumerate(sas.mutexes):
            for fact in group:
                self._groups.setdefault(fact, []).append(k)
        self.axioms = bool(sas.rules)
        self._successors: dict[frozenset[str], Successors] = {}
        self._guards: dict[Avoid | AvoidSteps, Guard | StepGuard] = {}
        self._ops_of: dict[tuple[str, tuple[str, ...]], set[int]] | None = None
        self._operator_texts: dict[tuple, str] = {}
        self._enabled_of: dict[tuple, tuple[list[tuple[int, Operator]], dict[int, int]]] = {}
        self.conditional = any(e.conditions for o in sas.operators for e in o.effects)

    def _folded(self, a: m.Atom) -> bool:
        return a not in self.positive and a.predicate in self.relevant

    # ------------------------------------------------------------ translate once

    @classmethod
    def translate(cls, envelope: PlanningTask, timeout: float | None = None,
                  cache: TranslationCache | translations.User | None = translations.USER) -> "GroundedTask":
        """Translate ``envelope`` with Fast Downward's translator (a PlannerFailure if it fails).

        ``cache``: where translations are kept on disk (``translations.py``): the user's
        cache by default (``AFPLAN_CACHE``; none with ``AFPLAN_NO_CACHE``), None for none.  A
        translation found there is the translator's own output, read back: the same task.
        Within a process, the games that share a translation share the memo that keeps it
        (the agent's ``GameMemo``)."""
        start = time.perf_counter()
        kept = translations.user_cache() if isinstance(cache, translations.User) else cache
        texts = write_domain(envelope.domain), write_problem(envelope.problem, envelope.domain)
        key = "" if kept is None else kept.key(*texts, TRANSLATE_OPTIONS)
        sas = None if kept is None else kept.load(key)
        cached = sas is not None
        if sas is None:
            text = _translator(*texts, timeout)
            sas = read_sas(text)
            if kept is not None:
                kept.store(key, text)
        return cls(envelope, sas, time.perf_counter() - start, cached)

    # ------------------------------------------------------------ one query

    def state(self, init: frozenset[m.Atom]) -> tuple[int, ...] | None:
        """The translated state of ``init``, or None when the translation cannot hold it
        (a fact it folded away or found unreachable, a static fact the envelope had not)."""
        values = list(self.default)
        folded = set()
        for a in init:
            fact = self.positive.get(a)
            if fact is None:
                if a.predicate in self.relevant:
                    folded.add(a)
                continue
            var, val = fact
            if values[var] is not None and values[var] != self.default[var] and values[var] != val:
                return None  # two facts of one mutex group
            values[var] = val
        if folded != self.constant:
            return None
        # A variable none of whose atoms holds, though the translator found one always does
        # (the agent does not know its fine position): -1, a value no condition matches.
        return tuple(-1 if v is None else v for v in values)

    def literals(self, atoms: tuple[tuple[m.Atom, bool], ...], init: frozenset[m.Atom]) -> tuple[Literal, ...] | None:
        """Literals over the translated variables; None when a constant literal is false."""
        out = []
        for atom, holds in atoms:
            if not holds and atom in self.negative:  # a true/false variable: its other value
                var, val = self.negative[atom]
                out.append((var, val, True))
            elif atom in self.positive:
                var, val = self.positive[atom]
                out.append((var, val, holds))
            elif (atom in init) is not holds:
                return None
        return tuple(dict.fromkeys(out))

    def consistent(self, goal: tuple[Literal, ...]) -> bool:
        """Can a state satisfy ``goal``? Not if it gives a variable two values, or holds two
        facts of one of the translator's mutex groups."""
        values: dict[int, int] = {}
        for var, val, holds in goal:
            if holds and values.setdefault(var, val) != val:
                return False
        if any(not holds and values.get(var) == val for var, val, holds in goal):
            return False
        seen: set[int] = set()
        for fact in values.items():
            groups = self._groups.get(fact, ())
            if seen.intersection(groups):
                return False
            seen.update(groups)
        return True

    def solve(self, q: Query, config: SearchConfig, timeout: float | None = None,
              memory_mb: int | None = None) -> PlanResult | None:
        start = time.perf_counter()
        init = self.state(q.init)
        goal_atoms = _conjunction(q.goal)
        if init is None or goal_atoms is None:
            return None
        goal = self.literals(goal_atoms, q.init)
        if goal is None or not self.consistent(goal):
            return PlanResult(PlanStatus.UNSOLVABLE, None, "grounded (in process)", time.perf_counter() - start,
                              route="grounded")
        guards = tuple(self._guard(a, q.init) for a in q.avoid)
        if not goal and not any(g.at_goal for g in guards):  # the goal holds wherever the agent is
            return PlanResult(PlanStatus.SOLVED, Plan(()), "grounded (in process)", time.perf_counter() - start,
                              route="grounded")
        enabled, costs = self._enabled(q)
        deadline = processes.deadline_after(timeout)
        if not self.axioms and len(enabled) <= IN_PROCESS_MAX_OPERATORS:
            succ = self._successors.get(q.schemas)
            if succ is None:
                succ = self._successors.setdefault(q.schemas, Successors(enabled, len(self.sas.variables)))
            found = uniform_cost(init, goal, succ, costs, self.schema_of, guards,
                                 IN_PROCESS_BUDGET, deadline, tuple(self._step_guard(a, q.init) for a in q.avoid_steps))
            if not found.exhausted_budget:
                seconds = time.perf_counter() - start
                if found.operators is None:
                    return PlanResult(PlanStatus.UNSOLVABLE, None, "grounded (in process)", seconds,
                                      route="grounded")
                return PlanResult(PlanStatus.SOLVED, self._plan(found.operators), "grounded (in process)",
                                  seconds, route="grounded")
            if deadline is not None and time.monotonic() > deadline:
                return PlanResult(PlanStatus.TIMEOUT, None, "grounded (in process)",
                                  time.perf_counter() - start, reason="planner timeout", route="grounded")
        if any(not holds for _, _, holds in goal) or -1 in init or q.avoid_steps:
            # a negative goal on a multi-valued variable, or an unknown value: not SAS; a
            # guard on ground steps the search binary's task does not say: a fresh call
            return None
        if config.name == "optimal" and (guards or self.conditional):
            config = BLIND  # LM-cut takes neither axioms nor conditional effects: as exact, and no refusal
        text = self._text(q, init, goal, enabled, costs, guards)
        result = search_binary(text, config, processes.remaining(deadline), memory_mb)
        return replace(result, planner_s=time.perf_counter() - start, route="grounded")

    def _enabled(self, q: Query) -> tuple[list[tuple[int, Operator]], dict[int, int]]:
        """The operators a query enables and their costs, kept per enabled set and penalty."""
        key = (q.schemas, q.penalise_hidden)
        if key not in self._enabled_of:
            enabled = [(i, o) for i, o in enumerate(self.sas.operators) if self.schema_of[i] in q.schemas]
            self._enabled_of[key] = (enabled, {i: self._cost(o, q) for i, o in enabled})
        return self._enabled_of[key]

    def _text(self, q: Query, init, goal, enabled, costs, guards) -> str:
        """The search binary's task for a query: ``rewritten``, written; the operator section
        (hundreds of thousands of lines on a large grid) kept per enabled set, penalty and guards."""
        key = (q.schemas, q.penalise_hidden, tuple(g.schemas for g in guards))
        head = self.rewritten(init, goal, [], costs, guards)
        ops = self._operator_texts.get(key)
        if ops is None:
            ops = operators_text(self._guarded(enabled, costs, guards))
            while len(self._operator_texts) >= 8:
                del self._operator_texts[next(iter(self._operator_texts))]
            self._operator_texts[key] = ops
        return write_sas(head, ops)

    def _guarded(self, enabled: list[tuple[int, Operator]], costs: dict[int, int],
                 guards: tuple[Guard, ...]) -> list[Operator]:
        """The enabled operators at their query costs, each requiring the derived "in a source"
        variable of every guard that names its schema false (guard k is variable n + k)."""
        first = len(self.sas.variables)
        return [replace(o, prevail=o.prevail + tuple((first + k, 1) for k, g in enumerate(guards)
                                                     if o.schema in g.schemas), cost=costs[i])
                for i, o in enabled]

    def _cost(self, o: Operator, q: Query) -> int:
        hidden = o.schema in self.envelope.hidden_actions
        return o.cost - (self.envelope.penalty if hidden and not q.penalise_hidden else 0)

    def _guard(self, a: Avoid, init: frozenset[m.Atom]) -> Guard:
        """The guard of a hazard to avoid (the same for every query when all its atoms are
        in the translation: kept)."""
        if a in self._guards:
            return self._guards[a]
        parts = (self.literals(s, init) for s in a.sources)
        guard = Guard(a.schemas, a.at_goal, tuple(p for p in parts if p is not None))
        if all(x in self.positive or x in self.negative for s in a.sources for x, _ in s):
            self._guards[a] = guard
        return guard

    def _step_guard(self, a: AvoidSteps, init: frozenset[m.Atom]) -> StepGuard:
        """The in-process guard of a hazard bound to its trigger's arguments (kept, as ``_guard``)."""
        if a in self._guards:
            return self._guards[a]
        if self._ops_of is None:
            self._ops_of = {}
            for i, o in enumerate(self.sas.operators):
                self._ops_of.setdefault((o.schema, o.args), set()).add(i)
        entries = []
        for step, sources in a.steps:
            ops = frozenset(self._ops_of.get(step, ()))
            if not ops:
                continue  # never applicable: the translator dropped it
            for s in sources:
                lits = self.literals(s, init)
                if lits is not None:
                    entries.append((lits, ops))
        guard = StepGuard(tuple(entries))
        if all(x in self.positive or x in self.negative for _, ss in a.steps for s in ss for x, _ in s):
            self._guards[a] = guard
        return guard

    def _plan(self, operators: tuple[int, ...]) -> Plan:
        ops = self.sas.operators
        return Plan(tuple(Step(ops[i].schema, ops[i].args) for i in operators))

    # ------------------------------------------------------------ the search binary's task

    def rewritten(self, init: tuple[int, ...], goal: tuple[Literal, ...], enabled: list[tuple[int, Operator]],
                  costs: dict[int, int], guards: tuple[Guard, ...]) -> SasTask:
        """The stored translation with the query's initial state, goal, operators and costs;
        each guard becomes a derived variable ("in a source of this hazard") and the
        preconditions and goal it requires false."""
        sas = self.sas
        variables, rules, init_l = list(sas.variables), list(sas.rules), list(init)
        goal_facts = [(v, x) for v, x, _ in goal]
        for k, g in enumerate(guards):
            var = len(sas.variables) + k
            variables.append(Variable(f"afplan-source{k}", 0, (f"Atom afplan-source{k}()",
                                                              f"NegatedAtom afplan-source{k}()")))
            init_l.append(1)
            for p in g.partial_states:
                for body in _expand(p, sas.variables):
                    rules.append(Rule(body, var, 1, 0))
            if g.at_goal:
                goal_facts.append((var, 1))
        return replace(sas, metric=True, variables=tuple(variables), init=tuple(init_l), goal=tuple(goal_facts),
                       operators=tuple(self._guarded(enabled, costs, guards)), rules=tuple(rules))


def _conjunction(goal: m.Formula) -> tuple[tuple[m.Atom, bool], ...] | None:
    parts = goal.parts if isinstance(goal, m.And) else (goal,)
    out = []
    for p in parts:
        if isinstance(p, m.Atom) and p.predicate != "=":
            out.append((p, True))
        elif isinstance(p, m.Not) and isinstance(p.arg, m.Atom) and p.arg.predicate != "=":
            out.append((p.arg, False))
        else:
            return None
    return tuple(out)


def _expand(partial: tuple[Literal, ...], variables: tuple[Variable, ...]):
    """Rule bodies (var = value facts) for a partial state: var != x becomes one body per other value."""
    bodies: list[tuple[tuple[int, int], ...]] = [()]
    for var, val, holds in partial:
        options = [val] if holds else [x for x in range(len(variables[var].values)) if x != val]
        bodies = [b + ((var, x),) for b in bodies for x in options]
    return bodies


TRANSLATE_OPTIONS = ("--keep-unimportant-variables",)  # the translator's options (part of a cache key)


def _translator(domain_text: str, problem_text: str, timeout: float | None) -> str:
    """Fast Downward's translator on the task's text: the SAS file it wrote."""
    from ..errors import PlannerFailure

    with processes.workdir("ground") as work:
        (work / "domain.pddl").write_text(domain_text)
        (work / "problem.pddl").write_text(problem_text)
        cmd = [sys.executable, str(fast_downward.driver_path()), "--translate", "domain.pddl", "problem.pddl",
               "--translate-options", *TRANSLATE_OPTIONS]
        done = processes.run(cmd, work, processes.deadline_after(timeout))
        if done.returncode != 0 or not (work / "output.sas").exists():
            what = "timeout" if done.returncode is None else f"exit code {done.returncode}"
            raise PlannerFailure(f"Fast Downward's translator failed on the envelope task ({what})")
        return (work / "output.sas").read_text()


# ---------------------------------------------------------------- Fast Downward's search component

def search_binary(task: SasTask | str, config: SearchConfig, timeout: float | None = None,
                  memory_mb: int | None = None) -> PlanResult:
    """Fast Downward's search binary on a translated task (or its text), in a process and
    directory of its own."""
    engine = f"fast-downward (search, {config.name})"
    with processes.workdir("search") as work:
        (work / "output.sas").write_text(task if isinstance(task, str) else write_sas(task))
        cmd = [str(fast_downward.downward_dir() / "builds" / "release" / "bin" / "downward"),
               *search_args(config), "--internal-plan-file", "sas_plan"]
        limit = None if memory_mb is None else memory_mb * 1024 * 1024
        done = processes.run(cmd, work, processes.deadline_after(timeout), stdin=work / "output.sas",
                            memory_bytes=limit)
        if done.returncode is None:
            return PlanResult(PlanStatus.TIMEOUT, None, engine, done.seconds, done.log, reason="planner timeout")
        status = fast_downward.status_of(done.returncode, done.log, memory_mb)
        plan = fast_downward.read_found_plan(work) if status is PlanStatus.SOLVED else None
    reason = "" if status is PlanStatus.SOLVED else fast_downward.failure(done.returncode, done.log)
    if status is PlanStatus.SOLVED and plan is None:
        status, reason = PlanStatus.ERROR, "Fast Downward reported a plan but wrote no plan file"
    return PlanResult(status, plan, engine, done.seconds, done.log, reason=reason)


def search_args(config: SearchConfig) -> list[str]:
    """The search binary's arguments for a configuration (the driver's aliases expanded)."""
    if config.args[0] != "--alias":
        return list(config.args)
    return list(_aliases()[config.args[1]])


_ALIASES: dict[str, list[str]] | None = None


def _aliases() -> dict[str, list[str]]:
    global _ALIASES
    if _ALIASES is None:
        driver = fast_downward.downward_dir() / "driver"  # the driver's own table, without its CLI
        spec = importlib.util.spec_from_file_location("afplan_fd_driver", driver / "__init__.py",
                                                      submodule_search_locations=[str(driver)])
        assert spec is not None and spec.loader is not None
        package = importlib.util.module_from_spec(spec)
        sys.modules["afplan_fd_driver"] = package
        spec.loader.exec_module(package)
        _ALIASES = importlib.import_module("afplan_fd_driver.aliases").ALIASES
    return _ALIASES
