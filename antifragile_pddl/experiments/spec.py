"""What an experiment file declares: scenarios x seeds x agent designs, and the episodes
(jobs) that cross product makes.

The reader (``read_experiment``) lives in ``experiment_file.py``; these values are what
every other part of a batch (worlds, designs, the runner, the results) passes around.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from ..agent.designs import Design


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
class ScenarioSource:
    """Scenarios of one family: a scenario file, a problem file, or ``count`` generated worlds."""

    name: str  # the family, as results and reports name it
    domain: Path
    file: Path | None = None  # a scenario TOML (e.g. problems/robot/scenario.toml)
    problem: Path | None = None  # a problem file: its one-mission scenario (a FOND benchmark, say)
    world: WorldParams | None = None  # else: generated worlds
    count: int = 1  # generated worlds: world seeds world_seed, world_seed + 1, ...
    world_seed: int = 0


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

    def family(self, name: str) -> ScenarioSource:
        return next(s for s in self.scenarios if s.name == name)


@dataclass(frozen=True)
class Job:
    """One episode: a scenario (a file, or a generated world), a design, a seed."""

    id: str  # "<family>/<world index>/<design>/<seed>": stable across runs, the key of resume
    family: str
    world: int  # index of the world in its family (0 for a scenario file)
    design: Design
    seed: int
    source: ScenarioSource
    chain: tuple[int, ...] = ()  # antifragile-memory: the seeds played before this one, in order
    knowledge: str | None = None  # memory and fleet designs: the experiment's store


def jobs(experiment: Experiment) -> list[Job]:
    """Every episode of the experiment, in a fixed order (families, worlds, designs, seeds)."""
    out = []
    trained_on = experiment.training.scenario if experiment.training is not None else None
    for source in experiment.scenarios:
        if source.name == trained_on:
            continue  # played only to train (``training.py``)
        worlds = source.count if source.world is not None else 1
        for w in range(worlds):
            for d in experiment.designs:
                for i, seed in enumerate(experiment.seeds):
                    chain = experiment.seeds[:i] if d.memory else ()
                    store = experiment.knowledge if d.memory or d.fleet else None
                    out.append(Job(f"{source.name}/{w}/{d.name}/{seed}", source.name, w, d, seed, source, chain,
                                   store))
    return out
