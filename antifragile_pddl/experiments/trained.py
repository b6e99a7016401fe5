"""What the ``antifragile-trained`` agents learn before their episodes: an experiment's
``[training]`` (docs/training.md).

``run_training`` plays, before the batch's episodes, ``episodes`` training episodes on each
world of the training family -- each ``afplan train``'s: a control game, then the game
with the schedule's deliberate hazards, both with ``--hazards learn`` -- one after another,
all learning into one SQLite store, ``DIR/training/knowledge.sqlite``.  World w's journal is
``DIR/training/journal-<w>.jsonl``; its generated worlds are under ``DIR/training/worlds``.
The store is then exported to ``DIR/training/knowledge.json``: every ``antifragile-trained``
episode starts from that snapshot, in a private store of its own (an episode never sees
what another learned), and recalls the learned hazard schemas and classes, which are
domain-wide: they carry over to worlds the trainee never saw.

Training is sequential and seeded (the same experiment, the same snapshot).  On
``--resume`` the journals say which episodes are done; a snapshot is kept once written.
"""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Callable

from ..authoring.schedule import read_scenario_schedule
from .spec import Experiment, ScenarioSource

TRAINING_DIR = "training"
SNAPSHOT = "knowledge.json"
TRAINEE = "trainee"


def snapshot_path(out_dir: str | Path) -> Path:
    return Path(out_dir) / TRAINING_DIR / SNAPSHOT


def _scenario(source: ScenarioSource, world: int, worlds_dir: Path):
    """World ``world`` of the family (generated under ``worlds_dir`` when it is generated)."""
    from ..agent.game import load
    from .worlds import scenario_path

    path, domain = str(scenario_path(source, world, worlds_dir)), str(source.domain)
    return load(domain, None, problem=path) if source.problem is not None else load(domain, path)


def check_schedule(source: ScenarioSource, schedule: Path) -> None:
    """The schedule read against the family's first world (an InputError when bad)."""
    with tempfile.TemporaryDirectory(prefix="afplan-training-") as d:
        read_scenario_schedule(schedule, _scenario(source, 0, Path(d)))


def run_training(exp: Experiment, out_dir: str | Path, note: Callable[[str], None] = lambda s: None) -> Path:
    """Train (or finish training, on a resume) and write the snapshot; its path."""
    from ..agent.game import options_for
    from ..agent.designs import ANTIFRAGILE
    from ..agent.memory import Session
    from ..errors import PlannerFailure
    from ..planning.solve import PlanRequest
    from ..store import open_store
    from ..store.exchange import export_text
    from .results_dir import write_atomically
    from .training import train

    t = exp.training
    snapshot = snapshot_path(out_dir)
    if snapshot.exists():
        return snapshot
    source = exp.family(t.scenario)
    base = Path(out_dir).absolute() / TRAINING_DIR  # the journals name their worlds: the same from any directory
    base.mkdir(parents=True, exist_ok=True)
    worlds = source.count if source.world is not None else 1
    with open_store(str(base / "knowledge.sqlite")) as store:
        for w in range(worlds):
            scenario = _scenario(source, w, base / "worlds")
            schedule = read_scenario_schedule(t.schedule, scenario)
            options = options_for(scenario, ANTIFRAGILE, hazards="learn")
            domain, world = scenario.authored.domain.name, scenario.problem.name

            def session(e: int, world=world, w=w) -> Session:
                return Session(store, domain, world, TRAINEE, f"training/{w}/{e}")

            def told(r: dict, w=w) -> None:
                after = r["steady_states"]["after"] or {}
                note(f"training: world {w + 1}/{worlds}, episode {r['episode']}/{t.episodes}: "
                     f"{r['injected']} injected, {len(r['hazards'])} hazards, "
                     f"{after.get('achieved', 0)}/{after.get('missions', 0)} missions, "
                     f"steady state {'held' if after.get('met') else 'deviated'}")

            records = train(scenario, schedule, t.episodes, t.seed, options, PlanRequest(config="optimal"),
                            session, base / f"journal-{w}.jsonl", told, resume=True)
            failed = [r for r in records if r["status"] != "completed"]
            if failed:
                raise PlannerFailure(f"training episode {failed[0]['episode']} on world {w + 1} failed: "
                                   f"{failed[0]['error']}")
        write_atomically(snapshot, export_text(store.facts()))
    return snapshot
