"""Knowledge (K of MAPE-K): everything the agent knows, as one immutable value.

It holds the action partition and which visibility predicates are true, the
agent's belief of the current state (fluents it observes or predicts, and the
static facts it has learned, such as where oil is), the history of hazards as
(expected, actual) pairs with step, action and mission, the internal goals
(visibility predicates worth achieving), the learned hazard classes, the hazards
it plans around, how far it has escalated against each class, and the
capabilities it holds only for now (hidden here by domain knowledge, or to be
switched off when the goal is achieved).  Components get it passed in and return
a new one; nothing is shared or mutated, so the Manager's concurrent task can
read a snapshot safely.  ``to_json``/``from_json`` save and load it.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field, replace
from typing import Any

from ..authoring.declarations import AuthoredDomain, Partition
from ..authoring.hazards import HazardSchema
from ..authoring.policy import Duration, Mode, Recommendation, Timing
from ..pddl import model as m
from ..pddl.semantics import State
from ..planning.plans import Step
from .trace import atom_of


class Response(enum.IntEnum):
    """How hard the agent pushes back against a hazard class met again at a known source."""

    RECOMMENDED = 0  # as the recommendation says (resilient plans may cross the source)
    ROBUST = 1  # only plans that avoid its known sources
    UNLOCK = 2  # make the minimal set of hidden actions visible and avoid it with them


@dataclass(frozen=True)
class HazardRecord:
    """One hazard as the Monitor saw it: expected state e, actual state c."""

    expected: State
    actual: State
    step: int  # 0-based index of the plan step whose outcome was not the expected one
    action: Step | None
    mission: int
    hazard: str | None = None  # the hazard schema the Analyzer identified
    hazard_class: str | None = None
    source_facts: frozenset[m.Atom] = frozenset()  # the world facts of its source (e.g. the oil)
    origin: str | None = field(default=None, compare=False)  # "agent@run" when recalled from a memory
    cost: tuple[float, float] | None = None  # (expected, executed): the step cost more than expected


@dataclass(frozen=True)
class LearnedClass:
    """A hazard class the agent has handled: how, and with which capabilities."""

    name: str
    schemas: frozenset[str]  # the hazard schemas it covers (seen and generalised)
    recommendation: Recommendation
    visibility: frozenset[str]  # Pred_v(h): the visibility predicates that handle it


@dataclass(frozen=True)
class Knowledge:
    authored: AuthoredDomain
    problem: m.Problem  # objects and the facts the agent was given
    belief: State  # the agent's view of the current state
    visible: frozenset[str]  # visibility predicates that hold: Act_v
    history: tuple[HazardRecord, ...] = ()
    internal_goals: frozenset[str] = frozenset()
    classes: tuple[LearnedClass, ...] = ()
    avoid: frozenset[str] = frozenset()  # hazard schemas met (or of a met class): triggers forbidden where they strike
    escalation: tuple[tuple[str, Response], ...] = ()  # per hazard class
    switch_off: frozenset[str] = frozenset()  # D = Current: visibility to drop at the goal
    missions_seen: tuple[tuple[State, m.Formula], ...] = field(default=(), compare=False)
    # --hazards learn: what the agent has observed of hazards nobody declared (a value:
    # ``learner.HazardModel``), and which bound each learned schema in ``authored`` is of
    hazard_model: Any = None
    hazard_bounds: tuple[tuple[str, str], ...] = ()
    # learned schemas recalled from a memory (``learned`` facts), each with its bound: the
    # agent's hazards from the start, in ``authored`` before those it learns in this run
    prior_hazards: tuple[tuple[HazardSchema, str], ...] = ()
    # hazards known not to strike in this mission (a clairvoyant agent is told the scenario's
    # activation schedule): nothing to plan around yet
    dormant: frozenset[str] = frozenset()

    @classmethod
    def initial(cls, authored: AuthoredDomain, problem: m.Problem, belief: State,
                visible: frozenset[str] | None = None) -> "Knowledge":
        return cls(authored, problem, belief,
                   authored.initially_visible() if visible is None else visible)

    # ---------------------------------------------------------------- queries

    def visible_actions(self) -> tuple[str, ...]:
        return tuple(r.action for r in self.authored.roles
                     if r.partition is not Partition.EMPOWERING and r.visibility in self.visible)

    def hazards_to_avoid(self) -> tuple[HazardSchema, ...]:
        """The known hazards: every one the agent is told of or has learned (where each
        strikes is a matter of its belief: ``HazardSchema.ground_sources``), but those it
        knows to be dormant in this mission."""
        if self.dormant:
            return tuple(h for h in self.authored.hazards if h.name not in self.dormant)
        return self.authored.hazards

    def met_hazards(self) -> tuple[HazardSchema, ...]:
        """The hazards the agent has met (or of a class it met): their triggers are not used
        where they strike (domain knowledge: MOVE and TURN cannot be used in the oil)."""
        return tuple(h for h in self.authored.hazards if h.name in self.avoid)

    def is_chance(self, h: HazardSchema) -> bool:
        """Is ``h`` a chance outcome of its trigger the domain declares (a FOND action's other
        outcome: the step may work next time)?  A learned schema's probability is only the
        share of its strikes so far: the agent treats it as any hazard it met."""
        return h.is_chance_outcome and h.name not in dict(self.hazard_bounds)

    def learned_class(self, schema: str) -> LearnedClass | None:
        for c in self.classes:
            if schema in c.schemas:
                return c
        return None

    def response(self, hazard_class: str) -> Response:
        return dict(self.escalation).get(hazard_class, Response.RECOMMENDED)

    # ---------------------------------------------------------------- updates

    def with_belief(self, belief: State) -> "Knowledge":
        return replace(self, belief=belief)

    def learn_facts(self, facts: frozenset[m.Atom]) -> "Knowledge":
        return replace(self, belief=self.belief | facts)

    def with_visibility(self, predicate: str, on: bool) -> "Knowledge":
        vis = self.visible | {predicate} if on else self.visible - {predicate}
        return replace(self, visible=frozenset(vis))

    def record(self, hazard: HazardRecord) -> "Knowledge":
        return replace(self, history=self.history + (hazard,))

    def with_internal_goals(self, goals: frozenset[str]) -> "Knowledge":
        return replace(self, internal_goals=frozenset(goals))

    def plan_around(self, schema: str) -> "Knowledge":
        return replace(self, avoid=self.avoid | {schema})

    def learn_class(self, learned: LearnedClass) -> "Knowledge":
        others = tuple(c for c in self.classes if c.name != learned.name)
        return replace(self, classes=others + (learned,), avoid=self.avoid | learned.schemas)

    def escalate(self, hazard_class: str, response: Response) -> "Knowledge":
        others = tuple(e for e in self.escalation if e[0] != hazard_class)
        return replace(self, escalation=others + ((hazard_class, response),))

    def with_hazard_model(self, model: Any) -> "Knowledge":
        return replace(self, hazard_model=model)

    def with_dormant(self, hazards: frozenset[str]) -> "Knowledge":
        return replace(self, dormant=frozenset(hazards))

    def with_switch_off(self, preds: frozenset[str]) -> "Knowledge":
        return replace(self, switch_off=frozenset(preds))

    def with_learned_hazards(self, model: Any, hazards: tuple[HazardSchema, ...],
                             bounds: tuple[tuple[str, str], ...]) -> "Knowledge":
        """The hazard model refined, and the agent's hazards the prior schemas (recalled) and
        the schemas it learned, each of these renamed (``NAME-2`` ...) where a prior has its name."""
        priors = tuple(h for h, _ in self.prior_hazards)
        taken = {h.name for h in priors}
        clash, taken = taken & {h.name for h in hazards}, taken | {h.name for h in hazards}
        names = {}
        for h in hazards:
            if h.name in clash:
                n = 2
                while f"{h.name}-{n}" in taken:
                    n += 1
                names[h.name] = f"{h.name}-{n}"
                taken.add(names[h.name])
        hazards = tuple(replace(h, name=names[h.name]) if h.name in names else h for h in hazards)
        bounds = tuple((h.name, b) for h, b in self.prior_hazards) + tuple((names.get(n, n), b) for n, b in bounds)
        return replace(self, hazard_model=model, authored=replace(self.authored, hazards=priors + hazards),
                       hazard_bounds=bounds)

    def with_prior_hazards(self, priors: tuple[tuple[HazardSchema, str], ...]) -> "Knowledge":
        """``priors`` (schema, bound) the recalled learned schemas, in place of the earlier ones;
        those learned in this run kept beside them."""
        old = {h.name for h, _ in self.prior_hazards}
        local = tuple(h for h in self.authored.hazards if h.name not in old)
        bounds = tuple(b for b in self.hazard_bounds if b[0] not in old)
        return replace(self, prior_hazards=tuple(priors)).with_learned_hazards(self.hazard_model, local, bounds)

    def saw_mission(self, start: State, goal: m.Formula) -> "Knowledge":
        return replace(self, missions_seen=self.missions_seen + ((start, goal),))

    # ---------------------------------------------------------------- saving

    def to_json(self) -> dict[str, Any]:
        """What the agent learned, as plain JSON (the domain and problem are not included)."""
        from ..pddl.writer import write_formula

        return {
            "belief": _atoms(self.belief), "visible": sorted(self.visible),
            "history": [hazard_record_json(r) for r in self.history],
            "internal_goals": sorted(self.internal_goals),
            "classes": [{"name": c.name, "schemas": sorted(c.schemas), "visibility": sorted(c.visibility),
                         "recommendation": recommendation_json(c.recommendation)} for c in self.classes],
            "avoid": sorted(self.avoid),
            "escalation": [[c, r.name.lower()] for c, r in self.escalation],
            "switch_off": sorted(self.switch_off),
            "missions_seen": [[_atoms(s), write_formula(g)] for s, g in self.missions_seen],
        }

    @classmethod
    def from_json(cls, authored: AuthoredDomain, problem: m.Problem, data: dict[str, Any]) -> "Knowledge":
        """The inverse of ``to_json`` for the same domain and problem."""
        from ..pddl.reader import Scope, formula
        from ..pddl.sexpr import Source, parse

        def goal(text: str) -> m.Formula:
            src = Source("<knowledge>", text)
            names = {o.name for o in problem.objects} | {c.name for c in authored.domain.constants}
            return formula(Scope.of_problem(src, authored.domain, names), parse(src)[0])

        return cls(
            authored, problem, _state(data["belief"]), frozenset(data["visible"]),
            tuple(hazard_record_of(r) for r in data["history"]), frozenset(data["internal_goals"]),
            tuple(LearnedClass(c["name"], frozenset(c["schemas"]), recommendation_of(c["recommendation"]),
                               frozenset(c["visibility"])) for c in data["classes"]),
            frozenset(data["avoid"]),
            tuple((c, Response[r.upper()]) for c, r in data["escalation"]),
            frozenset(data["switch_off"]),
            tuple((_state(s), goal(g)) for s, g in data["missions_seen"]))


def _atoms(state) -> list[str]:
    return sorted(str(a) for a in state)


def _state(texts: list[str]) -> State:
    return State(atom_of(t) for t in texts)


def recommendation_json(r: Recommendation) -> dict[str, str]:
    return {"when": r.when.value, "duration": r.duration.value, "mode": r.mode.value}


def recommendation_of(d: dict[str, str]) -> Recommendation:
    return Recommendation(Timing(d["when"]), Duration(d["duration"]), Mode(d["mode"]))


def hazard_record_json(r: HazardRecord) -> dict[str, Any]:
    return {"expected": _atoms(r.expected), "actual": _atoms(r.actual), "step": r.step,
            "action": str(r.action) if r.action else None, "mission": r.mission, "hazard": r.hazard,
            "hazard_class": r.hazard_class, "source_facts": _atoms(r.source_facts),
            **({"cost": list(r.cost)} if r.cost is not None else {})}


def hazard_record_of(d: dict[str, Any]) -> HazardRecord:
    action = None
    if d["action"]:
        a = atom_of(d["action"])  # a step is written as an atom is
        action = Step(a.predicate, a.args)
    return HazardRecord(_state(d["expected"]), _state(d["actual"]), d["step"], action, d["mission"],
                        d["hazard"], d["hazard_class"], frozenset(_state(d["source_facts"])),
                        cost=tuple(d["cost"]) if d.get("cost") is not None else None)

