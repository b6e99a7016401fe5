"""Analyzer (A of MAPE-K): what the hazard was, which hazards to handle, and how.

Identification matches the Monitor's observation -- the state before, the
action, the state expected and the atoms observed -- against the declared
hazard schemas: a schema explains the deviation when it counts for that action
(``HazardSchema.counts_at``), its source can hold in the state before, and its
consequence agrees with what the Monitor observed (and, after a cost violation, its
effect's ``(increase (total-cost) N)`` is what the step cost more than expected).
The source may need world facts the agent cannot sense (oil under the robot, a gusty cell): predicates
that only hazard sources mention and of which the problem gives no atom.
Unless the camera shows them, the Analyzer
assumes any of them may hold and prefers the explanation that needs the fewest
such assumptions; what the explanation needs is then learned as a known hazard
source.  The consequence also refines the belief (the robot's fine position,
which it cannot see yet, is where the slide left it).

Generalisation: schemas with the same class (shared surface property, such as
``slippery``) and the same effect (consequence pattern) are one class; a
hazard of a class the agent has handled before is handled as that class was,
without fresh analysis.  The recommendation <W, D, M> comes from the scenario
(default and per-hazard overrides) -- the designer's policy the paper leaves
open -- and is escalated when a hazard strikes again at a source the agent
already knew: resilient, then robust, then unlocking hidden actions.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from ..authoring.declarations import AuthoredDomain
from ..authoring.hazards import HazardSchema, Strikes
from ..authoring.policy import Mode, Recommendation
from ..pddl import model as m
from ..pddl.semantics import Semantics, State
from .knowledge import Knowledge, LearnedClass, Response
from .monitor import Observation


@dataclass(frozen=True)
class Identified:
    """A hazard schema grounding that explains what the Monitor saw."""

    schema: str
    binding: tuple[tuple[str, str], ...]
    consequence: State
    source_facts: frozenset[m.Atom] = frozenset()  # the world facts of its source
    inferred: frozenset[m.Atom] = frozenset()  # those of them neither known nor seen: assumed


@dataclass(frozen=True)
class Assessment:
    """The Analyzer's one answer for one observation."""

    identified: Identified | None
    hazard_class: str | None
    handle: tuple[str, ...]  # H': the hazard schemas to handle (the identified one and its class)
    recommendation: Recommendation  # <W, D, M>, with M escalated to robust when the hazard recurs
    fresh: bool  # False when a learned class is reused without fresh analysis
    learned: LearnedClass | None
    belief: State  # the belief after the hazard
    recurring: bool = False  # struck again at a source the agent already knew
    response: Response = Response.RECOMMENDED

    @property
    def schema(self) -> str | None:
        return self.identified.schema if self.identified else None


class Analyzer:
    def __init__(self, authored: AuthoredDomain, semantics: Semantics,
                 recommendations: dict[str, Recommendation], default: Recommendation,
                 camera: tuple[str, ...] = (), told: tuple[m.Atom, ...] = ()):
        self.authored = authored
        self.semantics = semantics
        self.recommendations = recommendations
        self.default = default
        self.unsensed = _unsensed_predicates(authored) - {a.predicate for a in told}
        self.assumable = self.unsensed - set(camera)  # the camera shows the others
        self._assumed = {h.name: self._assumable_atoms(h) for h in authored.hazards}  # fixed per game
        fluent = authored.fluent_predicates
        self._source_fluents = frozenset(a.predicate for h in authored.hazards for a in m.atoms_of(h.source)
                                         if a.predicate in fluent)

    # ---------------------------------------------------------------- one observation

    def assess(self, knowledge: Knowledge, observation: Observation, fluents: set[str]) -> Assessment:
        """Identify the hazard, refine the belief, generalise it, recommend <W, D, M>."""
        known = State(a for a in knowledge.belief if a.predicate not in fluents) | observation.camera
        identified = self.identify(observation, known)
        if identified is None:
            return Assessment(None, None, (), self.default, True, None, observation.actual | observation.camera)
        belief = State(a for a in identified.consequence if a.predicate in fluents) | \
            State(a for a in known if a.predicate not in fluents) | identified.source_facts
        schema = self.authored.hazard(identified.schema)
        learned = knowledge.learned_class(schema.name)
        hazard_class = learned.name if learned else (schema.hazard_class or schema.name)
        handle = tuple(sorted(learned.schemas)) if learned else self.same_class(schema)
        recurring = schema.name in knowledge.avoid and identified.source_facts <= knowledge.belief
        response = knowledge.response(hazard_class)
        if recurring and not knowledge.is_chance(schema):  # a chance outcome (FOND) recurs by nature: no escalation
            response = Response(min(response + 1, Response.UNLOCK))
        rec = self.recommend(knowledge, schema.name)
        if response >= Response.ROBUST:
            rec = replace(rec, mode=Mode.ROBUST)
        return Assessment(identified, hazard_class, handle, rec, learned is None, learned, belief,
                          recurring, response)

    def identify(self, observation: Observation, known: State) -> Identified | None:
        """The hazard that explains the observation, if a declared schema does; ``known``
        holds the static facts the agent knows besides the observation's (what the camera saw).

        A hazard with triggers strikes instead of the action, in the state before
        it; one without strikes after the step, in the state the step led to.  When no
        explanation assumes only unsensed world facts, a second look also assumes the
        state's own atoms the agent does not sense (a greasy gripper it cannot feel: a
        hazard may have set it unnoticed); what that explanation assumed is believed after.
        """
        found = self._identified(observation, known, frozenset())
        if not found:
            found = self._identified(observation, known, self._unsensed_fluents(observation))
        found.sort(key=lambda i: (len(i.inferred), i.schema, i.binding))
        return found[0] if found else None

    def _identified(self, observation: Observation, known: State, unseen: State) -> list[Identified]:
        step = observation.action
        found = []
        for h in self.authored.hazards:
            if h.strikes is Strikes.AFTER:
                found += self._explanations(h, observation.expected | known, observation, None, (), unseen)
            elif step is not None:
                found += self._explanations(h, observation.before | known, observation, step.action, step.args,
                                            unseen)
        return found

    def _unsensed_fluents(self, observation: Observation) -> State:
        """The atoms of the fluent predicates hazard sources mention that the Monitor does not
        sense: the agent cannot tell whether they hold (visibility predicates aside: the
        agent's own)."""
        out = set()
        for name in sorted(self._source_fluents):
            decl = self.authored.domain.predicate(name)
            for b in self.semantics.bindings(decl.parameters):
                atom = m.Atom(name, tuple(b[p.name] for p in decl.parameters))
                if not observation.covers(atom):
                    out.add(atom)
        return State(out)

    def _explanations(self, h: HazardSchema, state: State, observation: Observation, action: str | None,
                      args: tuple[str, ...], unseen: State = frozenset()) -> list[Identified]:
        assumed = self._assumed[h.name] - state
        unseen = unseen - state
        out = []
        for b in h.groundings(self.semantics, state | assumed | unseen, action, args):
            used = frozenset(a.ground(b) for a in m.atoms_of(h.source) if a.ground(b) in unseen)
            outcome = self.semantics.apply_effect(h.effect, state | used, b)
            t = outcome.state
            if State(a for a in t if observation.covers(a)) != observation.atoms:
                continue
            if observation.cost is not None and not _explains_cost(outcome.cost, observation.cost):
                continue
            facts = frozenset(a.ground(b) for a in m.atoms_of(h.source)
                              if a.predicate in self.unsensed)
            out.append(Identified(h.name, tuple(sorted(b.items())), t - assumed, facts | used,
                                  (facts & assumed) | used))
        return out

    def _assumable_atoms(self, h: HazardSchema) -> State:
        preds = {a.predicate for a in m.atoms_of(h.source)} & self.assumable
        out = set()
        for name in preds:
            decl = self.authored.domain.predicate(name)
            for b in self.semantics.bindings(decl.parameters):
                out.add(m.Atom(name, tuple(b[p.name] for p in decl.parameters)))
        return State(out)

    # ---------------------------------------------------------------- classes and policy

    def same_class(self, schema: HazardSchema) -> tuple[str, ...]:
        """The schemas generalising ``schema``: same class, same consequence pattern."""
        if schema.hazard_class is None:
            return (schema.name,)
        return tuple(h.name for h in self.authored.hazards
                     if h.hazard_class == schema.hazard_class and _pattern(h) == _pattern(schema))

    def recommend(self, knowledge: Knowledge, schema: str | None) -> Recommendation:
        """<W, D, M> for a hazard: its learned class's, else the scenario's for it, else the default."""
        learned = knowledge.learned_class(schema) if schema else None
        if learned is not None:
            return learned.recommendation
        return self.recommendations.get(schema, self.default) if schema else self.default


def _explains_cost(added: float, cost: tuple[float, float]) -> bool:
    """Does a hazard effect that adds ``added`` explain a step that cost ``executed``, not
    ``expected``?  The step's own cost is paid whichever effect takes place."""
    expected, executed = cost
    return abs(expected + added - executed) <= 1e-6 * max(1.0, abs(executed))


def _unsensed_predicates(authored: AuthoredDomain) -> set[str]:
    """Predicates only hazard sources mention: world facts no action senses (oil, gusts).

    Those the problem gives atoms of are known to the agent (closed world) and are
    taken off by the caller."""
    in_actions = {a.predicate for act in authored.domain.actions
                  for a in (*m.atoms_of(act.precondition), *m.atoms_of(act.effect))}
    changed = {p for h in authored.hazards for p in h.changed_predicates}
    in_sources = {a.predicate for h in authored.hazards for a in m.atoms_of(h.source)}
    return in_sources - in_actions - changed - set(authored.visibility_predicates)


def _pattern(h: HazardSchema) -> tuple:
    """A hazard's consequence pattern: its effect with parameters named by position."""
    names = {p.name: f"?{i}" for i, p in enumerate(h.parameters)}

    def rename(e: m.Effect) -> str:
        text = repr(e)
        for old, new in sorted(names.items(), key=lambda kv: -len(kv[0])):
            text = text.replace(f"'{old}'", f"'{new}'")
        return text

    return (tuple(p.type for p in h.parameters), rename(h.effect), h.triggers)
