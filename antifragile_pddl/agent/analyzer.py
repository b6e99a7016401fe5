"""Analyzer (A of MAPE-K): what the hazard was, which hazards to handle, and how.

Identification matches the Monitor's (e, c) against the declared hazard
schemas: a schema explains the hazard when it could strike in the state before
the step (with the facts the camera shows, e.g. oil under the robot), its
triggers include the action taken, and its consequence agrees with what the
Monitor observed.  The consequence then refines the belief (the robot's fine
position, which it cannot see yet, is where the slide left it).

Generalisation: schemas with the same class (shared surface property, such as
``slippery``) and the same effect (consequence pattern) are one class; a
hazard of a class the agent has handled before is handled as that class was,
without fresh analysis.  The recommendation <W, D, M> comes from the scenario
(default and per-hazard overrides) -- the designer's policy the paper leaves open.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..authoring.declarations import AuthoredDomain, HazardSchema
from ..pddl import model as m
from ..pddl.semantics import Semantics, State
from ..planning.plan import Step
from .knowledge import Knowledge, LearnedClass
from ..authoring.policy import Recommendation
from .monitor import Observation


@dataclass(frozen=True)
class Identified:
    """A hazard schema grounding that explains what the Monitor saw."""

    schema: str
    binding: tuple[tuple[str, str], ...]
    consequence: State


@dataclass(frozen=True)
class Assessment:
    identified: Identified | None
    hazard_class: str | None
    handle: tuple[str, ...]  # H': the hazard schemas to handle (the identified one and its class)
    recommendation: Recommendation
    fresh: bool  # False when a learned class is reused without fresh analysis
    learned: LearnedClass | None


class Analyzer:
    def __init__(self, authored: AuthoredDomain, semantics: Semantics,
                 recommendations: dict[str, Recommendation], default: Recommendation):
        self.authored = authored
        self.semantics = semantics
        self.recommendations = recommendations
        self.default = default

    def identify(self, before: State, action: Step | None, observation: Observation,
                 after: State | None = None) -> Identified | None:
        """The hazard that explains the observation, if a declared schema does.

        A hazard with triggers strikes instead of the action, in the state ``before``
        it; one without strikes after the step, in the state the step led to (``after``).
        """
        found = []
        for h in self.authored.hazards:
            if h.strikes_after_steps:
                s = after
            elif h.counts_at(action.action if action else None):
                s = before
            else:
                continue
            if s is None:
                continue
            for b in self.semantics.satisfying(h.parameters, h.source, s):
                t = self.semantics.apply_effect(h.effect, s, b).state
                seen = State(a for a in t if observation.covers(a))
                if seen == observation.atoms:
                    found.append(Identified(h.name, tuple(sorted(b.items())), t))
        found.sort(key=lambda i: (i.schema, i.binding))
        return found[0] if found else None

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

    def analyse(self, knowledge: Knowledge, identified: Identified | None) -> Assessment:
        if identified is None:
            return Assessment(None, None, (), self.default, True, None)
        schema = self.authored.hazard(identified.schema)
        learned = knowledge.learned_class(schema.name)
        rec = self.recommend(knowledge, schema.name)
        if learned is not None:
            return Assessment(identified, learned.name, tuple(sorted(learned.schemas)), rec, False, learned)
        return Assessment(identified, schema.hazard_class, self.same_class(schema), rec, True, None)


def _pattern(h: HazardSchema) -> tuple:
    """A hazard's consequence pattern: its effect with parameters named by position."""
    names = {p.name: f"?{i}" for i, p in enumerate(h.parameters)}

    def rename(e: m.Effect) -> str:
        text = repr(e)
        for old, new in sorted(names.items(), key=lambda kv: -len(kv[0])):
            text = text.replace(f"'{old}'", f"'{new}'")
        return text

    return (tuple(p.type for p in h.parameters), rename(h.effect), h.triggers)
