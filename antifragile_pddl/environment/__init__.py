"""The environment of the game: the true world, the missions it issues, the hazards it fires.

It knows what the agent does not (every oil spill: the scenario's world facts).
It applies the agent's actions to the true world; when the agent executes an
action that triggers an active hazard whose source holds, the hazard strikes
instead (the consequence is the state overridden by the hazard's effect), and
hazards without triggers may strike after any step.  Which hazard strikes,
among those that can, is drawn from a random generator seeded by the
scenario: the same seed gives the same game.

Visibility predicates are the agent's, not the world's: a hazard effect that
sets one is reported to the agent as an opportunistic gain.

With an injection schedule (``authoring/schedule.py``, docs/training.md) it also
strikes on purpose: before the declared hazards' draw, each entry may plant its
hazard's source in its blast radius and strike there (``Strike.injected``), with a
generator of its own, so that a game without a schedule is unchanged.
"""

from __future__ import annotations

import random
from dataclasses import dataclass
from itertools import product

from ..authoring.declarations import AuthoredDomain
from ..authoring.hazards import HazardSchema, Strikes
from ..pddl import model as m
from ..pddl.semantics import Semantics, State
from ..planning.plans import Step
from ..authoring.scenario import Scenario, Waypoint, override
from ..authoring.schedule import Schedule


@dataclass(frozen=True)
class Strike:
    """A hazard that struck: where (source), what it left (consequence), and why."""

    hazard: str
    binding: tuple[tuple[str, str], ...]
    source: State
    consequence: State
    visibility: tuple[tuple[str, bool], ...] = ()  # visibility predicates it set or cleared
    trigger: Step | None = None
    cost: float = 0.0  # what its effect adds to the step's cost: (increase (total-cost) N)
    injected: bool = False  # struck on purpose, by an injection schedule (authoring/schedule.py)


class Environment:
    """One game: create it from a scenario, then let the agent play the missions."""

    def __init__(self, scenario: Scenario, seed: int | None = None, schedule: Schedule | None = None):
        self.scenario = scenario
        self.authored: AuthoredDomain = scenario.authored
        self.options = scenario.environment
        self.seed = scenario.seed if seed is None else seed
        self.rng = random.Random(self.seed)
        self.semantics = Semantics(self.authored.domain, scenario.problem)
        self.state: State = scenario.true_state()
        self.mission_number = 0
        # deliberate hazards: a generator of their own, so a game without a schedule is unchanged
        self.schedule = schedule
        self.inject_rng = random.Random(f"{self.seed}/inject")
        self.steps = 0  # steps executed in the game
        self.last_injected: dict[int, int] = {}  # schedule entry -> the step it last struck at
        self._planted_of: dict = {}  # schedule entry -> the atoms it may plant (``_planted``)
        self.strikes: list[dict] = []  # every strike of the game: mission, step, hazard, binding, injected
        self.last_strike: Strike | None = None  # the strike of the last step executed, if any
        # the executed cost of the last step: the action's own cost when it could be carried
        # out (whether its effect or a hazard's took place), plus any hazard effect's cost
        self.step_cost = 0.0

    # ---------------------------------------------------------------- missions

    def missions(self):
        """The missions in order; each starts where the last ended unless it names a start."""
        for i, mission in enumerate(self.scenario.missions, 1):
            self.mission_number = i
            if mission.start is not None:
                self.state = self.scenario.start_state(mission, self.state)
            yield i, mission

    def achieved(self, goal: m.Formula) -> bool:
        return self.semantics.holds(goal, self.state, {})

    def active_hazards(self) -> list[HazardSchema]:
        if not self.scenario.hazards:
            return list(self.authored.hazards)
        names = {h.schema for h in self.scenario.hazards if h.active_from <= self.mission_number}
        return [h for h in self.authored.hazards if h.name in names]

    # ---------------------------------------------------------------- acting

    def execute(self, step: Step) -> Strike | None:
        """Carry out one agent action in the true world; return the hazard that struck, if any."""
        self.steps += 1
        self.last_strike = None
        strike = self._inject(step) or self._strike(step)
        applied = self.semantics.applicable(step.action, step.args, self.state)
        done = self.semantics.apply(step.action, step.args, self.state) if applied else None
        own = done.cost if done is not None else 0.0
        if strike is not None:
            self.state = strike.consequence
            self.step_cost = own + strike.cost
            return strike
        if done is not None:
            self.state = done.state
        # An inapplicable action does nothing; the Monitor will see the world is not as expected.
        after = self._inject(None) or self._strike(None)  # a hazard without triggers may strike after any step
        if after is not None:
            self.state = after.consequence
        self.step_cost = own + (after.cost if after is not None else 0.0)
        return after

    def _strike(self, step: Step | None) -> Strike | None:
        candidates = []
        for h in self.active_hazards():
            # after a step the unrestricted hazards; instead of it, those it triggers
            if (h.strikes is Strikes.AFTER) != (step is None):
                continue
            found = self.semantics.satisfying(h.parameters, h.source, self.state) if step is None \
                else h.groundings(self.semantics, self.state, step.action, step.args)
            candidates += [(h, b) for b in found]
        # Sets iterate in hash order, which differs between processes: sort for the seed's sake.
        candidates.sort(key=lambda hb: (hb[0].name, sorted(hb[1].items())))
        chosen = self._draw(candidates)
        if chosen is None:
            return None
        h, b = chosen
        return self._struck(h, b, step, self.state)

    def _struck(self, h: HazardSchema, b: dict[str, str], step: Step | None, state: State,
                injected: bool = False, planted: frozenset[m.Atom] = frozenset()) -> Strike:
        """The strike of ``h`` under ``b`` in ``state``, logged in ``strikes``."""
        outcome = self.semantics.apply_effect(h.effect, state, b)
        world, held = self.authored.split_visibility(outcome.state)
        gained = sorted(held)
        lost = sorted({x.atom.predicate for x in m.literals(h.effect)
                       if isinstance(x, m.Delete) and self.authored.is_visibility(x.atom.predicate)})
        vis = tuple((p, True) for p in gained) + tuple((p, False) for p in lost if p not in gained)
        strike = Strike(h.name, tuple(sorted(b.items())), state, world, vis, step, cost=outcome.cost,
                        injected=injected)
        self.strikes.append({"mission": self.mission_number, "step": self.steps, "hazard": h.name,
                             "binding": dict(strike.binding), "injected": injected,
                             **({"planted": sorted(str(a) for a in planted)} if injected else {})})
        self.last_strike = strike
        return strike

    def _inject(self, step: Step | None) -> Strike | None:
        """A deliberate hazard, before the declared ones' draw (``step``: instead of it, for a
        triggered hazard; None: after the step, for an unrestricted one).  See docs/training.md."""
        if self.schedule is None:
            return None
        for i, entry in enumerate(self.schedule.injections):
            h = self.authored.hazard(entry.hazard)
            if (h.strikes is Strikes.AFTER) != (step is None) or not entry.in_mission(self.mission_number):
                continue
            if i in self.last_injected and self.steps - self.last_injected[i] <= entry.min_gap:
                continue
            planted = self._planted(entry)
            state = self.state | planted
            found = self.semantics.satisfying(h.parameters, h.source, state) if step is None \
                else h.groundings(self.semantics, state, step.action, step.args)
            kept = [b for b in found if self._in_radius(entry, h, b, state)]
            if not kept:
                continue
            if self.inject_rng.random() >= entry.probability:
                continue
            kept.sort(key=lambda b: sorted(b.items()))
            b = kept[self.inject_rng.randrange(len(kept))]
            own = frozenset(a for a in self._plant_atoms(entry, h, b) if a in planted and a not in self.state)
            self.last_injected[i] = self.steps
            return self._struck(h, b, step, self.state | own, injected=True, planted=own)
        return None

    def _planted(self, entry) -> frozenset[m.Atom]:
        """Every atom of ``entry``'s plant predicates over the objects of its blast radius
        (the same at every step: worked out once per entry)."""
        known = self._planted_of.get(entry)
        if known is None:
            known = self._planted_of[entry] = self._plant_pool(entry)
        return known

    def _plant_pool(self, entry) -> frozenset[m.Atom]:
        out = set()
        decls = {p.name: p for p in self.authored.domain.predicates}
        for name in entry.plant:
            pools = [[o for o in self.semantics.objects_of.get(t.type, [])
                      if (not entry.where or o in entry.where) and o not in entry.exceptions]
                     for t in decls[name].parameters]
            out |= {m.Atom(name, args) for args in product(*pools)}
        return frozenset(out)

    @staticmethod
    def _plant_atoms(entry, h: HazardSchema, b: dict[str, str]) -> set[m.Atom]:
        return {a.ground(b) for a in m.atoms_of(h.source) if a.predicate in entry.plant}

    def _in_radius(self, entry, h: HazardSchema, b: dict[str, str], state: State) -> bool:
        """The planted atoms ``b`` uses are all inside ``where`` and none is in ``except``;
        with none, its values meet ``where`` (when given) and avoid ``except``."""
        used = [a for a in self._plant_atoms(entry, h, b) if a in state]
        if used:
            objs = {x for a in used for x in a.args}
            return (not entry.where or objs <= entry.where) and not objs & entry.exceptions
        values = set(b.values())
        return (not entry.where or bool(values & entry.where)) and not values & entry.exceptions

    def _draw(self, candidates: list) -> tuple[HazardSchema, dict[str, str]] | None:
        """Which candidate strikes, if any.  Hazards with a ``probability`` (a FOND
        action's other outcomes) each have that share of one draw; the others
        strike with the scenario's hazard probability, one of them chosen evenly."""
        if not candidates:
            return None
        weighted = [c for c in candidates if c[0].probability is not None]
        if weighted:
            r = self.rng.random()
            for c in weighted:
                r -= c[0].probability
                if r < 0:
                    return c
            candidates = [c for c in candidates if c[0].probability is None]
            if not candidates:
                return None
        if self.rng.random() >= self.options.hazard_probability:
            return None
        return candidates[self.rng.randrange(len(candidates))]

    def reset(self, waypoint: str | None = None) -> Waypoint | None:
        """The reset action: the robot is taken to a waypoint (the scenario's reset one by default).

        Returns the waypoint, or None when the scenario has none and the problem's
        initial state stands in for it."""
        name = waypoint or self.scenario.reset or (self.scenario.waypoints[0].name
                                                   if self.scenario.waypoints else None)
        if name is None:
            self.state = override(self.state, tuple(self.scenario.problem.init))
            return None
        wp = self.scenario.waypoint(name)
        self.state = override(self.state, wp.facts)
        return wp

    # ---------------------------------------------------------------- sensing

    def camera(self, places: set[str]) -> frozenset[m.Atom]:
        """What the camera shows around ``places``: atoms of the camera predicates.

        It sees the places, their neighbours (by the ``camera_near`` relation) and,
        through neighbours, the whole of any patch it sees part of (a spill's extent).
        """
        if not self.options.camera:
            return frozenset()
        seen = {a for a in self.state if a.predicate in self.options.camera}
        covered = {x for a in seen for x in a.args}
        near: dict[str, set[str]] = {}
        if self.options.camera_near:
            for a in self.state:
                if a.predicate == self.options.camera_near and len(a.args) >= 2:
                    near.setdefault(a.args[0], set()).add(a.args[1])
        visible, frontier = set(places), list(places)
        while frontier:
            p = frontier.pop()
            for q in near.get(p, ()):
                if q not in visible:
                    visible.add(q)
                    if q in covered:  # part of a patch: look further along it
                        frontier.append(q)
        return frozenset(a for a in seen if any(x in visible for x in a.args))
