"""Which command replays a batch episode: the ``replay`` and ``replay_note`` of its record.

An episode of a one-game design is the game ``afplan run`` plays with the episode's domain,
scenario (or problem file), seed, design and the design's options: ``replay`` is that
command line (POSIX shell quoting), its files named by absolute path so that it replays
from any directory of the machine that ran the batch -- a generated world, or an episode
whose missions are reordered or whose scenario keys a sweep overrides, by the scenario file
the batch wrote under ``DIR/worlds/<family>/`` (``variants.py``).  Its trace (``--trace``) is the
episode's trace (``afplan batch --traces``) but for the keys ending in ``_s``.

A design whose episode is not one ``afplan run`` has ``replay`` null and a ``replay_note``
saying why and what comes closest: an ``antifragile-memory`` episode is the last game of a
chain on a private store, an ``antifragile-trained`` one starts from the training's
snapshot, a ``fleet-<N>`` one is ``afplan fleet`` on a new store.  ``replay_note`` is null
when ``replay`` is exact.
"""

from __future__ import annotations

import shlex
from pathlib import Path

from .spec import Job

PROGRAM = "afplan"


def replay_fields(job: Job, out_dir: str | Path) -> dict[str, str | None]:
    """``{"replay": ..., "replay_note": ...}`` for the record of ``job`` played into ``out_dir``."""
    d = job.design
    if d.fleet:
        return {"replay": None, "replay_note": _fleet_note(job, out_dir)}
    if d.memory:
        return {"replay": None, "replay_note": _memory_note(job, out_dir)}
    if d.trained:
        return {"replay": None, "replay_note": _trained_note(job, out_dir)}
    return {"replay": shlex.join(run_args(job, out_dir)), "replay_note": None}


def run_args(job: Job, out_dir: str | Path, seed: int | None = None) -> list[str]:
    """``afplan run`` with the episode's files, seed (or ``seed``) and design: every design one
    game plays is a name ``afplan run --design`` takes (the registry's); one that remembers,
    was trained or is a fleet is ``--design antifragile`` with what it learns told apart."""
    d = job.design
    seed = job.seed if seed is None else seed
    across = d.memory or d.trained or d.fleet
    args = [PROGRAM, "run", *_files(job, out_dir), "--seed", str(seed), "--design",
            "antifragile" if across else d.name]
    if across and d.learn:
        args += ["--hazards", "learn"]
    return args


def _files(job: Job, out_dir: str | Path) -> list[str]:
    """The domain and ``--scenario``/``--problem`` as the episode reads them (``episode.run_episode``)."""
    from .variants import scenario_of

    src = job.source
    where = scenario_of(job, worlds_dir(out_dir), write=False)
    return [str(Path(src.domain).absolute()), "--problem" if src.problem is not None else "--scenario",
            str(Path(where).absolute())]


def worlds_dir(out_dir: str | Path) -> Path:
    """Where a batch into ``out_dir`` writes its generated worlds: absolute, so that the
    episode's trace and its replay name the same files from any directory."""
    return Path(out_dir).absolute() / "worlds"


def _fleet_note(job: Job, out_dir: str | Path) -> str:
    files = _files(job, out_dir)
    fleet = shlex.join([PROGRAM, "fleet", files[0], "--agents", str(job.design.fleet), "--knowledge",
                        "NEW.sqlite", *files[1:], "--seed", str(job.seed), "--run", job.id])
    return (f"fleet episodes are played by afplan fleet, {job.design.fleet} agent processes on one store: "
            f"{_seeded(job, out_dir)}{fleet}, NEW.sqlite a store that does not exist yet; with --trace-dir D, "
            "D/agent-<i>.jsonl are the episode's traces but for the keys ending in _s")


def _memory_note(job: Job, out_dir: str | Path) -> str:
    seeds = (*job.chain, job.seed)
    return (f"an antifragile-memory episode is the last of a chain of games on one private store, seeds "
            f"{', '.join(map(str, seeds))} in turn, each starting from what the ones before learned; the "
            f"closest: {_seeded(job, out_dir)}" + "; then ".join(_with_store(job, out_dir, s) for s in seeds)
            + f", NEW.sqlite a store that does not exist yet: the same games but for the runs' names, which "
            f"afplan run draws afresh (run-<hex>) where the batch names game k {job.id}#k, and which the traces "
            "name (the run event's memory, the facts recalled)")


def _trained_note(job: Job, out_dir: str | Path) -> str:
    from .trained import snapshot_path

    start = shlex.join([PROGRAM, "knowledge", "import", "NEW.sqlite", str(snapshot_path(Path(out_dir).absolute()))])
    return (f"an antifragile-trained episode starts from what the experiment's [training] learned, in a private "
            f"store; the closest: {start}; then {_with_store(job, out_dir, job.seed)}, NEW.sqlite a store that "
            f"does not exist yet: the same game but for the run's name, which afplan run draws afresh (run-<hex>) "
            f"where the batch names it {job.id}#1, and which the trace's run event names")


def _seeded(job: Job, out_dir: str | Path) -> str:
    """The experiment's knowledge snapshot imported first, when the episode starts from it."""
    if job.knowledge is None:
        return ""
    from .experiment_store import SNAPSHOT

    snapshot = Path(out_dir).absolute() / SNAPSHOT
    return shlex.join([PROGRAM, "knowledge", "import", "NEW.sqlite", str(snapshot)]) + "; then "


def _with_store(job: Job, out_dir: str | Path, seed: int) -> str:
    """The ``afplan run`` of ``job`` with ``seed``, on the store NEW.sqlite."""
    return shlex.join([*run_args(job, out_dir, seed), "--knowledge", "NEW.sqlite"])
