"""How good a learned hazard model is, measured the way action-model learning is measured.

Observations come from the real ``Environment`` (``walk``): random applicable actions in the
true world, each step a ``Labelled`` observation that keeps the ``Strike`` the environment
reports (the truth: which hazard, under which binding), which the learner never sees.

**Syntactic** (per learned schema, against the true hazard whose strike it learned from):
the learned literals and the true ones are compared as sets of ground literals at that
strike, the learned parameters grounded by the objects they took there and the true ones by
the strike's binding: this matches parameters by the binding of the trigger.  Sources are
compared together with the trigger's precondition at that step (both hazards strike only
when the trigger is executed, where it is applicable; so a complete source ``(and)`` beside
a FOND outcome whose source is its action's precondition is exactly right); only literal
conjuncts count (``=`` and non-literal conjuncts of a true source are left out).  Effects
are compared as ground adds and deletes.  Precision = shared / learned, recall = shared /
true, summed over the hazard's learned schemas (micro-averaged), then over hazards.

**Semantic**: in sampled situations (a state and an applicable step, from a walk with
another seed), does the learned model strike (some grounding of a schema's source holds,
its trigger parameters bound to the step's arguments) where the true one does?  Reported
as agreement (the share of situations where both say the same), strike precision (of the
situations where the learned strikes, those where the true one does) and strike recall.
Per hazard: the situations whose step can trigger it, the true hazard against the learned
schemas that learned from it; overall: every situation, any true hazard against any
learned schema.  Hazards never seen to strike are left out of the per-hazard scores and
counted in ``seen``.
"""

from __future__ import annotations

import random
from dataclasses import asdict, dataclass, replace
from typing import Iterable, Sequence

from ..agent.learner import Bound, HazardModel, Learned, Transition
from ..authoring.declarations import Partition
from ..authoring.hazards import HazardSchema
from ..authoring.scenario import Scenario
from ..environment import Environment, Strike
from ..pddl import model as m
from ..pddl.semantics import Semantics, State
from ..planning.plans import Step

Situation = tuple[State, Step]


@dataclass(frozen=True)
class Labelled:
    """One step of a walk: what the agent saw, and the strike the environment reports."""

    before: State
    step: Step
    expected: State
    observed: State
    strike: Strike | None

    @property
    def transition(self) -> Transition:
        return Transition(self.before, self.step, self.expected, self.observed)


def applicable(semantics: Semantics, actions: Iterable[m.Action], state: State) -> list[Step]:
    """The ground applicable steps of ``actions`` in ``state``, sorted (hash order differs between processes)."""
    out = {Step(a.name, tuple(b[p.name] for p in a.parameters))
           for a in actions for b in semantics.satisfying(a.parameters, a.precondition, state)}
    return sorted(out, key=lambda s: (s.action, s.args))


def walk(scenario: Scenario, seed: int, steps: int, strikes: int | None = None, reset_every: int = 40,
         actions: Sequence[str] | None = None) -> list[Labelled]:
    """``steps`` random applicable steps (of the visible actions by default) in the real
    environment, every hazard the scenario activates active; the robot is put back at a
    random waypoint (the initial state, without waypoints) every ``reset_every`` steps, when
    it is stuck, and after half of the strikes.  Stops early after ``strikes`` strikes."""
    env = Environment(scenario, seed)
    env.mission_number = max((h.active_from for h in scenario.hazards), default=1)  # the last mission's hazards
    rng = random.Random(seed)
    names = set(actions or scenario.authored.actions_in(Partition.VISIBLE))
    chosen = [a for a in scenario.authored.domain.actions if a.name in names]
    waypoints = [w.name for w in scenario.waypoints]

    def reset():
        if waypoints:
            env.reset(rng.choice(waypoints))
        else:
            env.state = scenario.true_state()

    out: list[Labelled] = []
    seen = 0
    for k in range(1, steps + 1):
        options = applicable(env.semantics, chosen, env.state)
        if not options or k % reset_every == 0:
            reset()
            continue
        step = rng.choice(options)
        before = env.state
        expected = env.semantics.apply(step.action, step.args, before).state
        strike = env.execute(step)
        out.append(Labelled(before, step, expected, env.state, strike))
        if strike is not None:
            seen += 1
            if strikes is not None and seen >= strikes:
                break
            if rng.random() < 0.5:
                reset()
    return out


def true_hazards(scenario: Scenario) -> tuple[HazardSchema, ...]:
    """The hazards a walk meets: those the scenario activates (every declared one, if it names none)."""
    if not scenario.hazards:
        return scenario.authored.hazards
    names = {h.schema for h in scenario.hazards}
    return tuple(h for h in scenario.authored.hazards if h.name in names)


def learn(scenario: Scenario, labelled: Sequence[Labelled], model: HazardModel | None = None) -> HazardModel:
    """The model that observed ``labelled`` in order (observation i is ``labelled[i]``)."""
    model = model or HazardModel.empty(scenario.authored.domain, scenario.problem)
    for x in labelled:
        model = model.observe(x.transition) if x.strike is not None else model.observe_quiet(x.before, x.step)
    return model


@dataclass(frozen=True)
class Scores:
    strikes: int = 0  # strikes of the hazard observed (overall: of all)
    source_precision: float | None = None
    source_recall: float | None = None
    effect_precision: float | None = None
    effect_recall: float | None = None
    agreement: float | None = None
    strike_precision: float | None = None
    strike_recall: float | None = None
    situations: int = 0


@dataclass(frozen=True)
class Quality:
    bound: str
    hazards: tuple[tuple[str, Scores], ...]
    overall: Scores
    seen: int  # true hazards seen to strike
    declared: int  # true hazards

    def as_dict(self) -> dict:
        return {"bound": self.bound, "seen": self.seen, "declared": self.declared,
                "overall": asdict(self.overall), "hazards": {k: asdict(v) for k, v in self.hazards}}


def quality(model: HazardModel, labelled: Sequence[Labelled], truth: Sequence[HazardSchema],
            situations: Sequence[Situation], semantics: Semantics, bound: Bound = "complete") -> Quality:
    """The quality of ``model`` (which observed ``labelled`` in order) against ``truth``."""
    learned = model.learned(bound)
    pres = {a.name: a.precondition for a in model.domain.actions}
    counts: dict[str, list[int]] = {}  # hazard -> [shared, learned, true] for sources, then effects
    matched: dict[str, list[Learned]] = {}
    for x in learned:
        done = set()
        for i, grounding in x.members:
            strike = labelled[i].strike
            if strike is None or strike.hazard in done:
                continue
            done.add(strike.hazard)
            matched.setdefault(strike.hazard, []).append(x)
            true = next(h for h in truth if h.name == strike.hazard)
            step = labelled[i].step
            pre = _literals(pres.get(step.action, m.TRUE), _action_binding(model.domain, step))
            mine, theirs = dict(grounding), dict(strike.binding)
            c = counts.setdefault(strike.hazard, [0] * 6)
            _count(c, 0, _literals(x.schema.source, mine) | pre, _literals(true.source, theirs) | pre)
            _count(c, 3, _effect(x.schema.effect, mine), _effect(true.effect, theirs))
    strikes = {h.name: sum(1 for x in labelled if x.strike is not None and x.strike.hazard == h.name)
               for h in truth}
    per = []
    for h in truth:
        if h.name not in matched:
            continue
        mine = matched[h.name]
        cases = [(s, st) for s, st in situations if h.counts_at(st.action) or any(x.schema.counts_at(st.action)
                                                                                 for x in mine)]
        verdicts = [(strikes_at(h, semantics, s, st), any(strikes_at(x.schema, semantics, s, st) for x in mine))
                    for s, st in cases]
        per.append((h.name, _scores(strikes[h.name], counts[h.name], verdicts)))
    verdicts = [(any(strikes_at(h, semantics, s, st) for h in truth),
                 any(strikes_at(x.schema, semantics, s, st) for x in learned)) for s, st in situations]
    total = [sum(c[k] for c in counts.values()) for k in range(6)]
    return Quality(bound, tuple(per), _scores(sum(strikes.values()), total, verdicts), len(per), len(truth))


def strikes_at(h: HazardSchema, semantics: Semantics, state: State, step: Step) -> bool:
    """Can ``h`` strike when ``step`` is executed in ``state``?"""
    return h.can_strike(semantics, state, step.action, step.args)


def _scores(strikes: int, c: list[int], verdicts: list[tuple[bool, bool]]) -> Scores:
    both = sum(t and l for t, l in verdicts)
    return Scores(strikes, _ratio(c[0], c[1]), _ratio(c[0], c[2]), _ratio(c[3], c[4]), _ratio(c[3], c[5]),
                  _ratio(sum(t == l for t, l in verdicts), len(verdicts)),
                  _ratio(both, sum(l for _, l in verdicts)), _ratio(both, sum(t for t, _ in verdicts)),
                  len(verdicts))


def _ratio(a: int, b: int) -> float | None:
    return a / b if b else None


def _count(c: list[int], k: int, learned: set, true: set) -> None:
    c[k] += len(learned & true)
    c[k + 1] += len(learned)
    c[k + 2] += len(true)


def _action_binding(domain: m.Domain, step: Step) -> dict[str, str]:
    action = next((a for a in domain.actions if a.name == step.action), None)
    return {p.name: a for p, a in zip(action.parameters, step.args)} if action else {}


def _literals(f: m.Formula, b: dict[str, str]) -> set[tuple[bool, m.Atom]]:
    out = set()
    for c in m.conjuncts(f):
        pos, atom = (False, c.arg) if isinstance(c, m.Not) else (True, c)
        if isinstance(atom, m.Atom) and atom.predicate != "=":
            out.add((pos, atom.ground(b)))
    return out


def _effect(e: m.Effect, b: dict[str, str]) -> set[tuple[bool, m.Atom]]:
    ground = {(isinstance(x, m.Add), x.atom.ground(b)) for x in m.literals(e)}
    return {(pos, a) for pos, a in ground if not any(x.startswith("?") for x in a.args)}

