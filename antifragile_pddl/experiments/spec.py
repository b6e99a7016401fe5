"""What an experiment file declares: scenarios x mission orders x sweep points x seeds x
agent designs, and the episodes (jobs) that cross product makes.

The reader (``read_experiment``) lives in ``experiment_file.py``; these values are what
every other part of a batch (worlds, designs, the runner, the results) passes around.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..agent.designs import Design
from .orders import AS_WRITTEN, mission_order

Objects = str | tuple[str, ...]  # a type (its objects, subtypes' too), or objects by name
SweepPoint = tuple[tuple[str, Any], ...]  # (scenario key, value), in the order the file gives them


@dataclass(frozen=True)
class WorldParams:
    """A seeded robot world (``worlds.generate``): the same parameters and seed, the same world."""

    width: int = 6
    height: int = 6
    blocked: float = 0.15  # fraction of cells blocked (shelves), the free cells kept connected
    oil: int = 2  # spills of each slippery surface, one to three cells each
    ice: int = 0
    sand: int = 0
    active_from: int = 1  # the mission from which the hazards strike
    missions: int = 4
    hazard_probability: float = 1.0  # the chance that a hazard whose source holds strikes
    max_hazards: int = 12  # [agent] max_hazards: strikes per mission attempt before the agent asks for help


@dataclass(frozen=True)
class Template:
    """A PDDL formula with at most one variable (``(at ?p)``) and the objects it ranges over
    (``world_sampler``): each use draws one of them; without a variable, the formula itself."""

    text: str
    over: Objects | None = None
    count: int = 1  # missions: how many goals this template gives


@dataclass(frozen=True)
class Placement:
    """``count`` facts ``(predicate o)`` on objects ``o`` of ``over``, drawn (``world_sampler``)."""

    predicate: str
    count: int
    over: Objects
    avoid: tuple[str, ...] = ("start", "goals")  # not on the objects the start or a goal names
    connected_by: str | None = None  # a relation (?a ?b ...): the objects of ``over`` left without
    # the fact stay connected along it (read both ways)
    known: bool = False  # in the problem's initial state (the agent knows it), else the true world's
    on_route: str | None = None  # a relation: objects on a shortest way along it between the
    # start and goal of a mission first (a hazard source nobody crosses measures nothing)


@dataclass(frozen=True)
class SampledWorld:
    """A seeded world of any domain (``world_sampler.generate``): the user's problem (its
    objects, static facts and initial state), facts placed on drawn objects, and missions
    with explicit starts; the same parameters and seed, the same world."""

    problem: Path
    missions: tuple[Template, ...]
    place: tuple[Placement, ...] = ()
    start: tuple[str, ...] | Template | None = None  # facts, a drawn template, or None: the
    # initial state's facts of the predicates the goals name
    chain: bool = True  # mission k > 1 starts where mission k-1's goal holds, else at ``start``
    active_from: int = 1
    hazard_probability: float = 1.0
    max_hazards: int = 12
    camera: tuple[str, ...] = ()
    camera_near: str | None = None

    @property
    def mission_count(self) -> int:
        return sum(t.count for t in self.missions)


@dataclass(frozen=True)
class ScenarioSource:
    """Scenarios of one family: a scenario file, a problem file, or ``count`` generated worlds
    (robot worlds, or sampled worlds of any domain)."""

    name: str  # the family, as results and reports name it
    domain: Path
    file: Path | None = None  # a scenario TOML (e.g. problems/robot/scenario.toml)
    problem: Path | None = None  # a problem file: its one-mission scenario (a FOND benchmark, say)
    world: WorldParams | SampledWorld | None = None  # else: generated worlds
    count: int = 1  # generated worlds: world seeds world_seed, world_seed + 1, ...
    world_seed: int = 0
    orders: tuple[str, ...] = (AS_WRITTEN,)  # the mission orders its episodes play (orders.py)
    missions: int = 1  # how many missions each of its scenarios has


@dataclass(frozen=True)
class Training:
    """``[training]``: what the ``antifragile-trained`` agents learn before their episodes --
    ``episodes`` training episodes on each world of the family ``scenario`` (played only to
    train), under the injection schedule ``schedule`` (``afplan train``, docs/training.md)."""

    scenario: str  # the [[scenario]] family trained on
    schedule: Path
    episodes: int = 1  # per world
    seed: int = 0  # episode e on world w: seed + e - 1 (its world's own seed besides)


@dataclass(frozen=True)
class Experiment:
    path: Path
    name: str
    scenarios: tuple[ScenarioSource, ...]
    seeds: tuple[int, ...]
    designs: tuple[Design, ...]
    text: str = field(default="", compare=False, repr=False)  # the file as read (copied into the results)
    knowledge: str | None = None  # a store the memory and fleet episodes start from and add to
    training: Training | None = None
    sweep: tuple[SweepPoint, ...] = ((),)  # scenario keys overridden, one point per episode

    def family(self, name: str) -> ScenarioSource:
        return next(s for s in self.scenarios if s.name == name)


@dataclass(frozen=True)
class Job:
    """One episode: a scenario (a file, or a generated world), a design, a seed; its missions
    in an order, and scenario keys overridden (``variants.py``)."""

    id: str  # "<family>/<world index>/<design>/<seed>[/order=<order>][/<key>=<value>,...]":
    # stable across runs, the key of resume
    family: str
    world: int  # index of the world in its family (0 for a scenario file)
    design: Design
    seed: int
    source: ScenarioSource
    chain: tuple[int, ...] = ()  # antifragile-memory: the seeds played before this one, in order
    knowledge: str | None = None  # memory and fleet designs: the experiment's store
    order: str = AS_WRITTEN
    mission_order: tuple[int, ...] = (0,)  # the missions' indexes as written (0-based), as played
    sweep: SweepPoint = ()

    @property
    def reordered(self) -> bool:
        return self.mission_order != tuple(range(len(self.mission_order)))


def jobs(experiment: Experiment) -> list[Job]:
    """Every episode of the experiment, in a fixed order (families, worlds, orders, sweep
    points, designs, seeds)."""
    out = []
    trained_on = experiment.training.scenario if experiment.training is not None else None
    seeds = experiment.seeds
    for source in experiment.scenarios:
        if source.name == trained_on:
            continue  # played only to train (``training.py``)
        worlds = source.count if source.world is not None else 1
        for w in range(worlds):
            for order in source.orders:
                for point in experiment.sweep:
                    for d in experiment.designs:
                        for i, seed in enumerate(seeds):
                            chain = seeds[:i] if d.memory else ()
                            store = experiment.knowledge if d.memory or d.fleet else None
                            missions = mission_order(order, source.missions, seed, i, len(seeds), w)
                            out.append(Job(job_id(source.name, w, d.name, seed, order, point), source.name, w, d,
                                           seed, source, chain, store, order, missions, point))
    return out


def job_id(family: str, world: int, design: str, seed: int, order: str = AS_WRITTEN, sweep: SweepPoint = ()) -> str:
    """``<family>/<world>/<design>/<seed>``, then ``/order=<order>`` unless the order is as
    written, then ``/<key>=<value>,...`` for a sweep point: an episode of an experiment with
    neither axis keeps the id it always had."""
    out = f"{family}/{world}/{design}/{seed}"
    if order != AS_WRITTEN:
        out += f"/order={order}"
    if sweep:
        out += "/" + ",".join(f"{k}={sweep_value(v)}" for k, v in sweep)
    return out


def sweep_value(v: Any) -> str:
    """A swept value as ids and file names write it (``0.5``, ``12``)."""
    return repr(v) if isinstance(v, float) else str(v)
