"""What the agent keeps beyond one run: its Knowledge as facts, and the Memory that holds them.

A ``Fact`` is one piece of learned knowledge, immutable and self-describing, so that a
store can keep it as one row written in one transaction and a fleet can share it:

- ``source``: a world fact the agent has seen (``(oil c1_1)``): a known hazard source;
- ``hazard``: one (e, c) record of the history, as ``Knowledge.to_json`` writes it, e and c
  cut to their fluents (the static facts are the world's: its sources are ``source`` facts);
- ``avoid``: a hazard schema the agent plans around;
- ``class``: a learned hazard class (its schemas, recommendation, Pred_v(h));
- ``escalation``: a class and how hard the agent pushes back against it;
- ``unlocked``: a visibility predicate the agent made true for good (D = All).  Recalled, it
  is an internal goal: the world of a new run has not been empowered yet, so the agent
  achieves it with the empowering actions before its first mission, as it would between
  missions (W = Later);
- ``learned`` (``--hazards learn``): one hazard schema the agent learned and adopted, as its
  ``;@ (:hazard ...)`` declaration, with its bound and the number of strikes it was learned
  from; its key a digest of the declaration with the name left out (the same schema learned
  again under another name is learned once).  Recalled, it is a *prior*: read against the
  domain as a declared hazard is (``read_hazards``), one of the agent's hazards from the
  start (``Knowledge.prior_hazards``); of several with one name the latest learned wins.
  An agent told the domain's hazards leaves them alone.

Every fact belongs to a domain and a world.  The world of ``class``, ``avoid`` and
``learned`` facts is ``DOMAIN_WIDE`` (""): what a hazard class is and how to handle it holds
in every world of the domain, and so does a lifted schema; where the oil is holds in one
world only.  A fact's ``key`` is its identity inside (domain, world, kind): learning the
same fact twice is learning it once.

The Manager talks to a ``Memory`` (the store layer implements it): ``recall`` before a
mission, ``learn`` as it learns.  ``facts_of`` and ``with_facts`` are the two directions
between a Knowledge value and its facts; nothing else converts.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field, replace
from typing import Any, Protocol

from ..authoring.declarations import read_hazards
from ..authoring.hazards import HazardSchema
from ..authoring.declarations_writer import write_hazards
from ..errors import InputError
from ..pddl import model as m
from ..pddl.semantics import State
from .knowledge import (HazardRecord, Knowledge, LearnedClass, Response, hazard_record_json, hazard_record_of,
                        recommendation_json, recommendation_of)
from .trace import atom_of

KINDS = ("source", "hazard", "avoid", "class", "escalation", "unlocked", "learned")
DOMAIN_WIDE = ""  # the world of facts that hold in every world of their domain
_WIDE_KINDS = frozenset({"avoid", "class", "learned"})


@dataclass(frozen=True)
class Fact:
    kind: str
    key: str
    body: dict[str, Any] = field(compare=False, hash=False)
    world: str  # DOMAIN_WIDE for class, avoid and learned facts
    mission: int = 0  # the mission (a fleet's round) in which it was learned

    def body_json(self) -> str:
        return json.dumps(self.body, sort_keys=True, separators=(",", ":"))


@dataclass(frozen=True)
class Recalled:
    """A fact as a Memory gives it back: who learned it, in which run, and when."""

    id: int
    domain: str
    fact: Fact
    agent: str
    run: str
    learned_at: str  # ISO 8601, UTC


class Memory(Protocol):
    """Where facts go and come from (an SQLite file, a PostgreSQL database, a fleet's store)."""

    def recall(self, domain: str, world: str, after: int = 0) -> list[Recalled]:
        """Facts of ``domain`` for ``world`` (and the domain-wide ones), ids above ``after``, by id."""

    def learn(self, domain: str, agent: str, run: str, fact: Fact) -> bool:
        """Keep ``fact`` (one transaction); False when it was known already."""


def world_of(kind: str, world: str) -> str:
    return DOMAIN_WIDE if kind in _WIDE_KINDS else world


def facts_of(k: Knowledge, world: str, start_visible: frozenset[str], mission: int = 0) -> list[Fact]:
    """Every fact ``k`` holds that came from this run (recalled records are not repeated)."""
    told = k.problem.init
    fluents = set(k.authored.fluent_predicates)
    out: list[Fact] = []

    def add(kind: str, key: str, body: dict) -> None:
        out.append(Fact(kind, key, body, world_of(kind, world), mission))

    for a in sorted(k.belief, key=str):
        if a.predicate not in fluents and a not in told:
            add("source", str(a), {"atom": str(a)})
    own = [r for r in k.history if r.origin is None and r.hazard is not None]
    for n, r in enumerate(own):  # (e, c) as their fluents: the static facts are the world's, kept apart
        add("hazard", f"{r.mission}:{r.step}:{n}", hazard_record_json(replace(
            r, expected=State(a for a in r.expected if a.predicate in fluents),
            actual=State(a for a in r.actual if a.predicate in fluents))))
    for s in sorted(k.avoid):
        add("avoid", s, {"schema": s})
    for c in sorted(k.classes, key=lambda c: c.name):
        body = {"name": c.name, "schemas": sorted(c.schemas), "visibility": sorted(c.visibility),
                "recommendation": recommendation_json(c.recommendation)}
        add("class", json.dumps(body, sort_keys=True), body)
    for c, r in sorted(k.escalation):
        add("escalation", f"{c}:{r.name.lower()}", {"class": c, "response": r.name.lower()})
    for p in sorted((k.visible | k.internal_goals) - start_visible - k.switch_off):
        add("unlocked", p, {"predicate": p})
    for h, bound, strikes in _learned_here(k):
        add("learned", learned_key(h), {"name": h.name, "class": h.hazard_class, "bound": bound,
                                        "strikes": strikes, "declaration": write_hazards((h,))})
    return out


def learned_key(h: HazardSchema) -> str:
    """A ``learned`` fact's key: a digest of the schema's declaration, its name left out."""
    text = write_hazards((replace(h, name="_"),))
    return "sha256:" + hashlib.sha256(text.encode()).hexdigest()[:16]


def _learned_here(k: Knowledge) -> list[tuple[HazardSchema, str, int | None]]:
    """The schemas the agent learned in this run and adopted (``authored`` after the priors,
    in the model's order), each with its bound and the number of strikes it was learned from."""
    if k.hazard_model is None:
        return []
    local = k.authored.hazards[len(k.prior_hazards):]
    learned = k.hazard_model.learned("complete")
    bounds = dict(k.hazard_bounds)
    strikes = [len(x.members) for x in learned] if len(learned) == len(local) else [None] * len(local)
    return [(h, bounds.get(h.name, "complete"), n) for h, n in zip(local, strikes)]


def with_facts(k: Knowledge, recalled: list[Recalled]) -> tuple[Knowledge, list[Recalled]]:
    """``k`` with the recalled facts it can use; the ones that do not fit this domain and
    problem (an edited domain, an object no longer there) are returned apart."""
    learned = sorted((r for r in recalled if r.fact.kind == "learned"), key=lambda r: (r.learned_at, r.id))
    k, unfit = _with_priors(k, learned)
    recalled = [r for r in recalled if r.fact.kind != "learned"]
    authored = k.authored
    schemas = {h.name for h in authored.hazards}
    preds = {p.name for p in authored.domain.predicates}
    names = {o.name for o in k.problem.objects} | {c.name for c in authored.domain.constants}
    vis = set(authored.visibility_predicates)
    for r in recalled:
        f, b = r.fact, r.fact.body
        try:
            if f.kind == "source":
                a = atom_of(b["atom"])
                _fits(a, preds, names)
                k = k.learn_facts(frozenset({a}))
            elif f.kind == "hazard":
                rec = replace(hazard_record_of(b), origin=f"{r.agent}@{r.run}")
                if rec.hazard not in schemas:
                    raise ValueError(rec.hazard)
                for a in rec.source_facts:
                    _fits(a, preds, names)
                k = k.record(rec)
            elif f.kind == "avoid":
                if b["schema"] not in schemas:
                    raise ValueError(b["schema"])
                k = k.plan_around(b["schema"])
            elif f.kind == "class":
                k = _merge_class(k, LearnedClass(b["name"], frozenset(b["schemas"]),
                                                 recommendation_of(b["recommendation"]),
                                                 frozenset(b["visibility"])), schemas, vis)
            elif f.kind == "escalation":
                level = Response[b["response"].upper()]
                if level > k.response(b["class"]):
                    k = k.escalate(b["class"], level)
            elif f.kind == "unlocked":
                if b["predicate"] not in vis:
                    raise ValueError(b["predicate"])
                k = k.with_internal_goals(k.internal_goals | {b["predicate"]})
            else:
                raise ValueError(f.kind)
        except (KeyError, ValueError, TypeError):
            unfit.append(r)
    return k, unfit


def _with_priors(k: Knowledge, learned: list[Recalled]) -> tuple[Knowledge, list[Recalled]]:
    """``k`` with the ``learned`` facts as prior schemas, read against the domain with no
    hazards (the latest of a name wins); those that no longer parse or fit, apart."""
    if not learned or k.hazard_model is None:  # an agent told the domain's hazards plans with those
        return k, []
    base = replace(k.authored, hazards=())
    priors = dict((h.name, (h, b)) for h, b in k.prior_hazards)
    unfit = []
    for r in learned:
        b = r.fact.body
        try:
            if b["bound"] not in ("complete", "sound"):
                raise ValueError(b["bound"])
            (h,) = read_hazards(b["declaration"], base, f"<learned {r.fact.key}>")
        except (InputError, KeyError, ValueError, TypeError):
            unfit.append(r)
            continue
        priors[h.name] = (h, b["bound"])  # of one name, the latest learned
    return k.with_prior_hazards(tuple(priors.values())), unfit


def _fits(a: m.Atom, preds: set[str], names: set[str]) -> None:
    if a.predicate not in preds or any(x not in names for x in a.args):
        raise ValueError(str(a))


def _merge_class(k: Knowledge, c: LearnedClass, schemas: set[str], vis: set[str]) -> Knowledge:
    if not c.schemas <= schemas or not c.visibility <= vis:
        raise ValueError(c.name)
    old = next((x for x in k.classes if x.name == c.name), None)
    if old is not None:
        c = replace(c, schemas=old.schemas | c.schemas, visibility=old.visibility | c.visibility,
                    recommendation=old.recommendation)
    return k.learn_class(c)


__all__ = ["DOMAIN_WIDE", "KINDS", "Fact", "HazardRecord", "Memory", "Recalled", "Response", "facts_of",
           "learned_key", "with_facts", "world_of"]


class Session:
    """One agent's link to a Memory during one run: what it has recalled and written.

    ``recall`` before each mission merges the facts the agent does not hold yet into its
    Knowledge; ``remember`` writes each new fact of the Knowledge, one transaction each.
    In a fleet every agent's run carries the fleet's ``run`` name, and a fact another agent
    of the same fleet learned in mission (round) r is recalled from mission r + 1 on, never
    earlier: with the fleet's barrier between rounds (``before_mission``), every agent sees
    the same facts at the same round, however the processes are scheduled.
    """

    def __init__(self, memory: Memory, domain: str, world: str, agent: str, run: str,
                 before_mission=None):
        self.memory, self.domain, self.world, self.agent, self.run = memory, domain, world, agent, run
        self.before_mission = before_mission
        self._seen: set[int] = set()
        self._known: set[tuple[str, str, str]] = set()  # (kind, world, key) held or written
        self.recalled = 0
        self.written = 0
        self.unfit = 0

    def recall(self, k: Knowledge, mission: int) -> tuple[Knowledge, list[Recalled]]:
        """``k`` with the facts it may use at the start of ``mission``, and those facts."""
        if self.before_mission is not None:
            self.before_mission(mission)
        new = []
        for r in self.memory.recall(self.domain, self.world):
            if r.id in self._seen:
                continue
            if r.run == self.run and r.agent != self.agent and r.fact.mission >= mission:
                continue  # learned by a fleet mate this round: from the next round on
            self._seen.add(r.id)
            f = r.fact
            if f.kind == "learned" and k.hazard_model is None:
                continue  # an agent told the domain's hazards plans with those
            ident = (f.kind, f.world, self._key(f.kind, f.key, r.run, r.agent))
            if ident in self._known:
                continue  # its own, or one it learned itself while a fleet mate wrote it first
            self._known.add(ident)
            new.append(r)
        # In the order they were learned, not of the ids that concurrent writers drew.
        new.sort(key=lambda r: (0, r.id) if r.run != self.run else (1, r.fact.mission, r.agent, r.fact.kind, r.fact.key))
        k, unfit = with_facts(k, new)
        self.recalled += len(new) - len(unfit)
        self.unfit += len(unfit)
        return k, [r for r in new if r not in unfit]

    def remember(self, k: Knowledge, start_visible: frozenset[str], mission: int) -> list[Fact]:
        """Write every fact of ``k`` the memory does not hold yet; return those written."""
        out = []
        for f in facts_of(k, self.world, start_visible, mission):
            if f.kind == "hazard":
                f = replace(f, key=self._key(f.kind, f.key, self.run, self.agent))
            ident = (f.kind, f.world, f.key)
            if ident in self._known:
                continue
            self._known.add(ident)
            if self.memory.learn(self.domain, self.agent, self.run, f):
                out.append(f)
        self.written += len(out)
        return out

    @staticmethod
    def _key(kind: str, key: str, run: str, agent: str) -> str:
        if kind != "hazard" or key.startswith(f"{run}/"):
            return key
        return f"{run}/{agent}/{key}"
