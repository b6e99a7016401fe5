"""The agent designs an experiment compares, by name.

- ``plan-once``: executes its first plan and fails the mission on the first deviation:
  the fragile baseline.
- ``visible-only``: replans on every deviation with the actions visible at the start,
  never unlocks more (FF-Replan's way: determinise, plan, replan when knocked off).
- ``all-visible``: no partition: every visible and hidden action is visible from the
  start, and its support cost is carried at every step.
- ``antifragile``: the paper's agent with the scenario's own <W, D, M> and recovery
  strategy.
- ``antifragile-memory``: the antifragile agent with a knowledge store carried from episode
  to episode: the episode of the k-th seed starts from what the episodes of the seeds
  before it (in the experiment's order) learned, on the same world.
- ``antifragile-learning``: the antifragile agent told none of the declared hazards (the
  world keeps them): it learns hazard schemas from the deviations it observes and plans
  around them (``afplan run --hazards learn``, docs/learning.md).
- ``antifragile-trained``: ``antifragile-learning`` that starts from what training taught:
  the hazard schemas (and classes) the experiment's ``[training]`` episodes learned under
  deliberate hazards on other worlds (``experiments.training``, docs/training.md).
- ``fleet-<N>``: N antifragile agents (processes) on the world, sharing one store, each
  beginning with a different mission (``experiments.fleet``); N from 1 to 64.
- ``antifragile-<when>-<duration>-<mode>``: the paper's agent with <W, D, M> set for every
  hazard (when ``now`` | ``later``, duration ``current`` | ``all``, mode ``robust`` |
  ``resilient``) and the scenario's strategy; ``antifragile-<when>-<duration>-<mode>-<strategy>``
  also sets the recovery strategy (``rejoin`` | ``leave-first`` | ``direct``), e.g.
  ``antifragile-later-current-resilient-direct``.

``DESIGNS`` maps every name to its one-line description, ``parse_design`` turns a name
into the ``DesignSpec`` jobs carry, ``run_options`` into the options ``run_game`` takes.
"""

from __future__ import annotations

import difflib

from ..agent.design import Design
from ..agent.episode import options_for
from ..agent.manager import RunOptions
from ..authoring.policy import Duration, Mode, Recommendation, Strategy, Timing
from ..authoring.scenario import Scenario
from .spec import DesignSpec

_BASE = {
    "plan-once": (Design.PLAN_ONCE, "executes its first plan and fails the mission on the first "
                                    "deviation: the fragile baseline"),
    "visible-only": (Design.VISIBLE_ONLY, "replans on deviation with the visible actions only and never "
                                          "unlocks more: FF-Replan's way"),
    "all-visible": (Design.ALL_VISIBLE, "no partition: every action visible from the start, its support "
                                        "cost carried every step"),
    "antifragile": (Design.ANTIFRAGILE, "the antifragile agent with the scenario's <W, D, M> and recovery "
                                        "strategy"),
    "antifragile-memory": (Design.ANTIFRAGILE, "the antifragile agent remembering: each episode starts from "
                                               "what the episodes of the earlier seeds learned on its world"),
    "antifragile-learning": (Design.ANTIFRAGILE, "the antifragile agent told no hazard: it learns hazard schemas "
                                                 "from the deviations it observes and plans around them"),
    "antifragile-trained": (Design.ANTIFRAGILE, "the learning agent after training: it starts from the hazard "
                                                "schemas the experiment's [training] learned under deliberate "
                                                "hazards on other worlds"),
}
FLEET_MAX = 64
FLEET_DOC = (f"N antifragile agents (1 to {FLEET_MAX}) sharing one knowledge store, each beginning with "
             "another mission (fleet-2, fleet-8, ...)")

_WHEN = {Timing.NOW: "improves at once", Timing.LATER: "resets and improves between missions"}
_DURATION = {Duration.CURRENT: "keeps what it unlocked for the current goal only",
             Duration.ALL: "keeps what it unlocked for good"}
_MODE = {Mode.ROBUST: "avoids known hazard sources", Mode.RESILIENT: "recovers from their consequences"}
_STRATEGY = {Strategy.REJOIN: "rejoins the earlier plan", Strategy.LEAVE_FIRST: "leaves the hazard's area "
             "first, then rejoins", Strategy.DIRECT: "goes straight to the goal"}


def _policies() -> dict[str, tuple[Recommendation, Strategy | None, str]]:
    out = {}
    for w in Timing:
        for d in Duration:
            for mo in Mode:
                rec = Recommendation(w, d, mo)
                base = f"antifragile-{w.value}-{d.value}-{mo.value}"
                what = f"antifragile with {rec} for every hazard: {_WHEN[w]}, {_DURATION[d]}, {_MODE[mo]}"
                out[base] = (rec, None, f"{what}; the scenario's strategy")
                for s in Strategy:
                    out[f"{base}-{s.value}"] = (rec, s, f"{what}; after a hazard it {_STRATEGY[s]}")
    return out


_POLICIES = _policies()

DESIGNS: dict[str, str] = {name: doc for name, (_, doc) in _BASE.items()} | {
    name: doc for name, (_, _, doc) in _POLICIES.items()}
"""Every named design, with its one-line description (the order of ``design_names``)."""

FORMS = ("plan-once", "visible-only", "all-visible", "antifragile", "antifragile-memory", "antifragile-learning",
         "antifragile-trained",
         "fleet-<N>",
         "antifragile-<when>-<duration>-<mode>[-<strategy>]")
FORMS_HELP = ("when: now | later; duration: current | all; mode: robust | resilient; "
              "strategy: rejoin | leave-first | direct")


def design_names() -> list[str]:
    """Every design name, the four base designs first."""
    return list(DESIGNS)


def describe(name: str) -> str:
    """The one-line description of a design (a KeyError for an unknown name)."""
    n = _fleet_size(name)
    if n:
        return f"{n} antifragile agents sharing one knowledge store, each beginning with another mission"
    return DESIGNS[name]


def _fleet_size(name: str) -> int:
    """N of ``fleet-<N>`` (1 to FLEET_MAX), else 0."""
    head, _, n = str(name).partition("-")
    if head == "fleet" and n.isdigit() and n == str(int(n)) and 1 <= int(n) <= FLEET_MAX:
        return int(n)
    return 0


def parse_design(name: str) -> DesignSpec:
    """The design a name stands for; a ValueError naming the valid forms for anything else."""
    if name in _BASE:
        trained = name == "antifragile-trained"
        return DesignSpec(name, _BASE[name][0], memory=name == "antifragile-memory",
                          learn=name == "antifragile-learning" or trained, trained=trained)
    fleet = _fleet_size(name)
    if fleet:
        return DesignSpec(name, Design.ANTIFRAGILE, fleet=fleet)
    if name in _POLICIES:
        rec, strategy, _ = _POLICIES[name]
        return DesignSpec(name, Design.ANTIFRAGILE, strategy, rec)
    close = difflib.get_close_matches(str(name), DESIGNS, n=1)
    hint = f" (did you mean '{close[0]}'?)" if close else ""
    raise ValueError(f"unknown design {name!r}{hint}: the designs are {', '.join(FORMS)} ({FORMS_HELP})")


def run_options(spec: DesignSpec, scenario: Scenario) -> RunOptions:
    """The options ``run_game`` takes for this design on this scenario: the scenario's, with
    the design's <W, D, M> (for every hazard) and strategy where it sets them."""
    rec = spec.recommendation
    return options_for(scenario, spec.design, strategy=spec.strategy,
                       when=rec.when if rec else None, duration=rec.duration if rec else None,
                       mode=rec.mode if rec else None, hazards="learn" if spec.learn else "declared")
