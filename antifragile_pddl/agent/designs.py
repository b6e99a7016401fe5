"""Agent designs: one registry of named combinations of the agent's mechanisms.

A design is one declaration -- its name, what it is, and the mechanisms it switches on
-- registered here the way unified-planning's factory registers engines.  The agent reads
the mechanisms (``Mechanisms``), never a design's name; ``afplan run --design``,
``afplan batch --help``, the experiment-file reader and the docs list the designs from
``REGISTRY``.  Adding a design is one ``REGISTRY.register`` call and its test.

Three families are parametric: ``fleet-<N>`` (N agents sharing one knowledge store),
``q-learning-<N>`` (the learner baseline with a training budget of N games per world) and
``antifragile-<when>-<duration>-<mode>[-<strategy>]`` (the paper's agent with <W, D, M>
set for every hazard, and optionally the recovery strategy).
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass, replace
from typing import Callable, Iterator

from ..authoring.policy import Duration, Mode, Recommendation, Strategy, Timing

FLEET_MAX = 64


@dataclass(frozen=True)
class Mechanisms:
    """What a design switches on; each can be switched off alone."""

    replans: bool = True  # replans after a deviation (plan-once: fails the mission instead)
    partition: bool = True  # starts with the visible actions only (off: every action visible from the start)
    unlocking: bool = True  # makes hidden actions visible with empowering actions: Pred_v(h), <W, D>
    identifies: bool = True  # identifies hazards, learns their sources and classes, escalates
    robust: bool = True  # plans around known hazard sources: M, met hazards' triggers forbidden where they strike
    contingencies: bool = True  # plans the recoveries from known sources' consequences before executing
    routes: bool = True  # follows resilient routes where actions have chance outcomes (FOND)
    learns_schemas: bool = False  # told no hazard: learns hazard schemas from deviations (--hazards learn)
    clairvoyant: bool = False  # told the true world: the scenario's [world] facts, which hazards strike when
    determinises: bool = False  # plans on the all-outcomes determinisation: every declared hazard's outcome an action
    memory: bool = False  # experiments: knowledge carried from episode to episode, seed to seed
    trained: bool = False  # experiments: starts from what the experiment's [training] learned
    fleet: int = 0  # experiments: this many agents sharing one knowledge store (0: one agent, no fleet)
    # acts by a policy solved when a mission starts, not by plans (agent/policy_play.py):
    # "strong-cyclic" (the deep analysis's, else k-resilient) or "mdp" (value iteration); None: plans
    acts_by: str | None = None
    # acts_by "q-learning" (antifragile_pddl/gym/qlearning.py): training games on the world
    # before the recorded one, played through the Gymnasium environment
    q_games: int = 0

    @property
    def learns(self) -> bool:
        """Is there anything for a knowledge store to keep?"""
        return self.identifies or self.learns_schemas


@dataclass(frozen=True)
class Design:
    """A named agent design."""

    name: str
    description: str
    mechanisms: Mechanisms = Mechanisms()
    recommendation: Recommendation | None = None  # None: the scenario's <W, D, M>
    strategy: Strategy | None = None  # None: the scenario's recovery strategy

    def __str__(self) -> str:
        return self.name

    # what the experiments ask of a design's episodes
    @property
    def memory(self) -> bool:
        return self.mechanisms.memory

    @property
    def fleet(self) -> int:
        return self.mechanisms.fleet

    @property
    def learn(self) -> bool:
        return self.mechanisms.learns_schemas

    @property
    def trained(self) -> bool:
        return self.mechanisms.trained


# Nothing but the visible actions and replanning: the baselines' mechanisms.
_BARE = Mechanisms(unlocking=False, identifies=False, robust=False, contingencies=False, routes=False)
_LEARNING = Mechanisms(unlocking=False)  # identification, sources, classes, robust planning; no unlocking


class Registry:
    """Designs by name, in the order registered, and the parametric families after them."""

    def __init__(self):
        self._designs: dict[str, Design] = {}
        self._families: list[tuple[str, str, Callable[[str], Design | None]]] = []

    def register(self, design: Design) -> Design:
        if design.name in self._designs:
            raise ValueError(f"design {design.name!r} is registered twice")
        self._designs[design.name] = design
        return design

    def family(self, form: str, description: str, parse: Callable[[str], Design | None]) -> None:
        """A parametric family: ``parse`` turns a name of the form into its design, else None."""
        self._families.append((form, description, parse))

    def __iter__(self) -> Iterator[Design]:
        return iter(self._designs.values())

    def names(self) -> list[str]:
        return list(self._designs)

    def forms(self) -> list[tuple[str, str]]:
        """Every design's name, or a family's form, with its description."""
        return [(d.name, d.description) for d in self] + [(f, doc) for f, doc, _ in self._families]

    def get(self, name: str) -> Design:
        """The design ``name`` stands for; a ValueError naming the valid forms for anything else."""
        found = self._designs.get(str(name))
        for _, _, parse in self._families if found is None else ():
            found = parse(str(name))
            if found is not None:
                break
        if found is None:
            close = difflib.get_close_matches(str(name), self.names(), n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            forms = ", ".join([*self.names(), *(f for f, _, _ in self._families)])
            raise ValueError(f"unknown design {name!r}{hint}: the designs are {forms} ({POLICY_HELP})")
        return found


REGISTRY = Registry()
_add = REGISTRY.register

PLAN_ONCE = _add(Design("plan-once", "executes its first plan and fails the mission on the first deviation: "
                                     "the fragile baseline", replace(_BARE, replans=False), strategy=Strategy.DIRECT))
VISIBLE_ONLY = _add(Design("visible-only", "replans on deviation with the visible actions only, learns nothing "
                                           "and never unlocks more", _BARE, strategy=Strategy.DIRECT))
ALL_VISIBLE = _add(Design("all-visible", "no partition: every action visible from the start, its support cost "
                                         "carried every step; learns nothing", replace(_BARE, partition=False),
                          strategy=Strategy.DIRECT))
ANTIFRAGILE = _add(Design("antifragile", "the antifragile agent with the scenario's <W, D, M> and recovery "
                                         "strategy"))
_add(Design("visible-only-learning", "the antifragile agent without unlocking: it identifies hazards, learns "
                                     "their sources and plans around them with the visible actions only",
            _LEARNING))
_add(Design("all-visible-learning", "every action visible from the start, learning hazard sources and planning "
                                    "around them like the antifragile agent", replace(_LEARNING, partition=False)))
CLAIRVOYANT = _add(Design("clairvoyant", "told the true world (the scenario's world facts, which hazards strike "
                                         "when) with every action visible from the start: robust plans around "
                                         "every hazard source from mission 1, the bound on cost",
                          replace(_LEARNING, partition=False, clairvoyant=True),
                          recommendation=Recommendation(Timing.NOW, Duration.ALL, Mode.ROBUST)))
FF_REPLAN = _add(Design("ff-replan", "FF-Replan (Yoon, Fern and Givan 2007): plans on the all-outcomes "
                                     "determinisation of the declared hazards, counting on those that help, and "
                                     "replans with the visible actions whenever the state is not the one its plan "
                                     "predicted; identifies nothing, never unlocks",
                        replace(_BARE, determinises=True), strategy=Strategy.DIRECT))
POLICY = _add(Design("policy", "acts by the strong-cyclic policy the deep analysis finds on its visible actions "
                               "and the declared hazards (else the k-resilient one with the largest k), by "
                               "lookup; off the policy it solves again from its belief; no policy: the mission "
                               "fails", replace(_BARE, acts_by="strong-cyclic"), strategy=Strategy.DIRECT))
MDP_OPTIMAL = _add(Design("mdp-optimal", "knows the model, the true world and the hazards' probabilities, every "
                                         "action visible: acts greedily by value iteration's expected-cost "
                                         "optimum on the explicit state space (past its state limit: does not fit)",
                          replace(_BARE, partition=False, acts_by="mdp"), strategy=Strategy.DIRECT))
Q_GAMES = 200  # the q-learning design's training budget: games per world
Q_MAX = 100_000
Q_LEARNING = _add(Design("q-learning", f"tabular Q-learning, knowing no PDDL: trains for {Q_GAMES} games on the "
                                       "world through the Gymnasium environment (epsilon-greedy among the "
                                       "usable actions, empowering ones included), then plays the recorded "
                                       "game with learning frozen (needs the gym extra)",
                         replace(_BARE, acts_by="q-learning", q_games=Q_GAMES), strategy=Strategy.DIRECT))
_add(Design("antifragile-memory", "the antifragile agent remembering: each episode starts from what the "
                                  "episodes of the earlier seeds learned on its world", Mechanisms(memory=True)))
_add(Design("antifragile-learning", "the antifragile agent told no hazard: it learns hazard schemas from the "
                                    "deviations it observes and plans around them",
            Mechanisms(learns_schemas=True)))
_add(Design("antifragile-trained", "the learning agent after training: it starts from the hazard schemas the "
                                   "experiment's [training] learned under deliberate hazards on other worlds",
            Mechanisms(learns_schemas=True, trained=True)))


def fleet_size(name: str) -> int:
    """N of ``fleet-<N>`` (1 to FLEET_MAX), else 0."""
    head, _, n = str(name).partition("-")
    if head == "fleet" and n.isdigit() and n == str(int(n)) and 1 <= int(n) <= FLEET_MAX:
        return int(n)
    return 0


def _fleet(name: str) -> Design | None:
    n = fleet_size(name)
    if not n:
        return None
    return Design(name, f"{n} antifragile agents sharing one knowledge store, each beginning with another "
                        "mission", Mechanisms(fleet=n))


REGISTRY.family("fleet-<N>", f"N antifragile agents (1 to {FLEET_MAX}) sharing one knowledge store, each "
                             "beginning with another mission (fleet-2, fleet-8, ...)", _fleet)

def _q_learning(name: str) -> Design | None:
    head, _, n = str(name).rpartition("-")
    if head != "q-learning" or not n.isdigit() or n != str(int(n)) or not 1 <= int(n) <= Q_MAX:
        return None
    return Design(name, f"q-learning trained for {n} games per world, then frozen",
                  replace(Q_LEARNING.mechanisms, q_games=int(n)), strategy=Strategy.DIRECT)


REGISTRY.family("q-learning-<N>", f"q-learning with a training budget of N games per world (1 to {Q_MAX}): "
                                  "q-learning-20, q-learning-1000, ...", _q_learning)

_WHEN = {Timing.NOW: "improves at once", Timing.LATER: "resets and improves between missions"}
_DURATION = {Duration.CURRENT: "keeps what it unlocked for the current goal only",
             Duration.ALL: "keeps what it unlocked for good"}
_MODE = {Mode.ROBUST: "avoids known hazard sources", Mode.RESILIENT: "recovers from their consequences"}
_STRATEGY = {Strategy.REJOIN: "rejoins the earlier plan", Strategy.LEAVE_FIRST: "leaves the hazard's area "
             "first, then rejoins", Strategy.DIRECT: "goes straight to the goal"}
POLICY_HELP = ("when: now | later; duration: current | all; mode: robust | resilient; "
               "strategy: rejoin | leave-first | direct")


def _policy(name: str) -> Design | None:
    parts = str(name).split("-", 4)
    if len(parts) < 4 or parts[0] != "antifragile":
        return None
    try:
        rec = Recommendation(Timing(parts[1]), Duration(parts[2]), Mode(parts[3]))
        strategy = Strategy(parts[4]) if len(parts) == 5 else None
    except ValueError:
        return None
    what = (f"antifragile with {rec} for every hazard: {_WHEN[rec.when]}, {_DURATION[rec.duration]}, "
            f"{_MODE[rec.mode]}")
    tail = "the scenario's strategy" if strategy is None else f"after a hazard it {_STRATEGY[strategy]}"
    return Design(name, f"{what}; {tail}", recommendation=rec, strategy=strategy)


REGISTRY.family("antifragile-<when>-<duration>-<mode>[-<strategy>]",
                f"the antifragile agent with <W, D, M> set for every hazard ({POLICY_HELP})", _policy)


def design(name: str) -> Design:
    """The registered design ``name`` (``Registry.get``)."""
    return REGISTRY.get(name)
