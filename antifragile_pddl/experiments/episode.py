"""One episode of a batch: a job played to the end, and its record (a line of episodes.jsonl).

``run_episode`` never raises for what goes wrong inside the episode (a scenario refused on
load, a planner failure, a bug): the record says ``failed`` and why, and the batch goes on.
Only KeyboardInterrupt and SystemExit (a worker told to stop) pass.

The same job gives the same record, but for the keys ending in ``_s`` (times), ``worker``
(where it ran) and, in ``replay`` and ``replay_note``, the results directory's path: that
is what lets 1 worker, N workers and a Dask cluster be compared, and a resumed batch be
checked against an uninterrupted one.  A record says
which command replays it (``replay.py``); the episode is played as that ``afplan run``
plays it: the same loaded scenario, options, PlanRequest and seed (``run_game``).

With ``traces``, the episode's traces -- the JSON Lines ``afplan run --trace`` writes, one
per game recorded, one per agent of a fleet -- travel back in the record under
``TRACE_TEXTS`` (name in the results directory -> text), which the results' writer takes
out and writes beside ``episodes.jsonl`` (``results_dir.Results.append``): a worker on another
machine needs no access to the results directory.
"""

from __future__ import annotations

import contextlib
import os
import socket
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable

from .experiment_store import private_store
from .optimum import Optima, with_optima
from .replay import replay_fields, worlds_dir
from .results_dir import TRACE_TEXTS, trace_name
from .scenario_cache import ScenarioCache
from .spec import Job

if TYPE_CHECKING:
    from ..agent.planner import GameMemos

# A process plays one episode at a time: a Dask worker started with several threads would
# otherwise run episodes side by side in one interpreter, and the caches its episodes share
# (EpisodeCaches) and unified-planning are not meant for threads.
_ONE_AT_A_TIME = threading.Lock()

OK, FAILED = "ok", "failed"
Lines = dict[str, list[str]]  # an episode's traces as they are emitted, by suffix ("", ".agent-1", ...)


def worker_name() -> str:
    """Where an episode runs: ``host:pid``."""
    return f"{socket.gethostname()}:{os.getpid()}"


def record_of(job: Job, out_dir: str | Path, status: str = OK, error: str | None = None,
              scenario: str | None = None, missions: list[dict] | None = None, elapsed_s: float | None = None,
              worker: str | None = None, optima: Optima | None = None) -> dict[str, Any]:
    """The record of ``job`` played into ``out_dir``, every key present (a failure found
    outside the episode -- its worker died -- is recorded with the same keys).  Each
    mission's hazard-free optimum (``optimum.with_optima``; ``optima``: what the process
    keeps between its episodes) replaces the start and goal ``mission_metrics`` kept."""
    named = job.source.file or job.source.problem
    if scenario is None and named is not None:
        scenario = str(named)
    missions = with_optima(job, lambda: _scenario_file(job, Path(out_dir)), missions or [], optima)  # optimum.py
    return {"id": job.id, "family": job.family, "world": job.world, "design": job.design.name,
            "scenario": scenario, "seed": job.seed, **axes_fields(job), "status": status, "error": error,
            "missions": missions, "elapsed_s": elapsed_s, "worker": worker,
            **replay_fields(job, out_dir), "traces": []}


def axes_fields(job: Job) -> dict[str, Any]:
    """Where the episode stands on the experiment's axes besides family, world, design and
    seed: its mission ``order``, ``mission_order`` (the missions as written, numbered from 1,
    in the order played) and ``sweep`` (the scenario keys its point overrides, {} for none)."""
    return {"order": job.order, "mission_order": [i + 1 for i in job.mission_order], "sweep": dict(job.sweep)}


def with_mission_index(missions: list[dict], job: Job) -> list[dict]:
    """Each mission's ``mission_index``: its number as written, where ``number`` is its
    position in the game (the same for missions played as written)."""
    for m in missions:
        n = m.get("number")
        if isinstance(n, int) and 1 <= n <= len(job.mission_order):
            m["mission_index"] = job.mission_order[n - 1] + 1
    return missions


def _game_memos() -> GameMemos:
    from ..agent.planner import GameMemos  # the agent's modules load with the first episode, not the runner

    return GameMemos()


@dataclass
class EpisodeCaches:
    """What a process that plays many episodes (a batch worker) keeps between them, created
    by it and passed to each: the scenarios it read and the game memos.  Pure values only,
    never what a game learned: an episode plays the same for what the process played before."""

    scenarios: ScenarioCache = field(default_factory=ScenarioCache)
    memos: GameMemos = field(default_factory=_game_memos)
    optima: Optima = field(default_factory=Optima)  # the missions' hazard-free optima (optimum.py)


def run_episode(job: Job, out_dir: str, traces: bool = False, caches: EpisodeCaches | None = None) -> dict[str, Any]:
    """Play ``job`` (its scenario, generated under ``out_dir/worlds`` for a generated world)
    and return its record; with ``traces``, its traces in it (``TRACE_TEXTS``).  ``caches``:
    what the process keeps between its episodes (None: this episode's own)."""
    caches = EpisodeCaches() if caches is None else caches
    with _ONE_AT_A_TIME:
        start = time.perf_counter()
        out = Path(out_dir)
        lines: Lines | None = {} if traces else None
        scenario, missions, error = None, [], None
        try:
            path = _scenario_file(job, out)
            scenario = _shown(job, path, out)
            missions, error = _play(job, path, out, lines, caches)
            missions = with_mission_index(missions, job)
        except Exception as e:  # anything inside the episode is its failure, not the batch's
            error = error_text(e)
        record = record_of(job, out, OK if error is None else FAILED, error, scenario, missions,
                           round(time.perf_counter() - start, 3), worker_name(), caches.optima)
        if lines is not None:  # what was traced, up to where the game stopped or raised
            texts = {trace_name(job.id, suffix): "".join(kept) for suffix, kept in lines.items()}
            record["traces"] = sorted(texts)
            record[TRACE_TEXTS] = texts
        return record


def _scenario_file(job: Job, out: Path) -> Path:
    from .variants import scenario_of

    return scenario_of(job, worlds_dir(out))


def _tracer(lines: Lines | None) -> Callable[[dict], None] | None:
    """A ``run_game`` listener keeping the game's trace in ``lines[""]``: each event the line
    ``Trace.emit`` writes into an ``afplan run --trace`` file (``event_line``), when it is
    emitted (no file: a worker killed mid-game leaves nothing behind)."""
    from ..agent.trace import event_line

    if lines is None:
        return None
    kept = lines.setdefault("", [])
    return lambda event: kept.append(event_line(event))


def _shown(job: Job, path: Path, out: Path) -> str:
    """The scenario as the record names it: relative to the results directory when it was
    generated there (a generated world, a variant), else the file as the experiment names it."""
    for p, o in ((path, out), (path.absolute(), out.absolute())):
        try:
            return p.relative_to(o).as_posix()
        except ValueError:
            pass
    named = job.source.file or job.source.problem
    return str(named if named is not None else path)


def _play(job: Job, path: Path, out: Path, lines: Lines | None,
          caches: EpisodeCaches) -> tuple[list[dict], str | None]:
    """The missions' metrics, and the error when the game stopped (a planner failure); the
    recorded game's trace into ``lines`` when given."""
    from ..agent.game import options_for, run_game
    from .metrics import mission_metrics

    if job.design.fleet:
        return _play_fleet(job, path, out, lines)
    scenario = caches.scenarios.load(str(job.source.domain), str(path), job.source.problem is not None)
    options, request = options_for(scenario, job.design), plan_request()
    if job.design.trained:  # one game, from what the experiment's training taught
        from .trained import snapshot_path

        with private_store(None, out, start=snapshot_path(out)) as store:
            result = run_game(scenario, options, request, seed=job.seed, listener=_tracer(lines),
                              memory=_session(store, scenario, job, 1), memos=caches.memos)
        missions = mission_metrics(result.trace.events, scenario)
        return missions, None if result.stopped is None else f"the game stopped: {result.stopped}"
    if not job.design.memory:
        play = _q_game() if job.design.mechanisms.acts_by == "q-learning" else run_game
        result = play(scenario, options, request, seed=job.seed, listener=_tracer(lines), memos=caches.memos)
        missions = mission_metrics(result.trace.events, scenario)
        return missions, None if result.stopped is None else f"the game stopped: {result.stopped}"
    with private_store(job.knowledge, out) as store:
        for episode, seed in enumerate((*job.chain, job.seed), 1):
            session = _session(store, scenario, job, episode)
            last = episode == len(job.chain) + 1  # the game the record is of
            result = run_game(scenario, options, request, seed=seed, listener=_tracer(lines) if last else None,
                              memory=session, memos=caches.memos)
            if result.stopped is not None:
                return [], f"episode {episode} of the chain (seed {seed}) stopped: {result.stopped}"
    missions = mission_metrics(result.trace.events, scenario)
    for m in missions:
        m["episode"] = len(job.chain) + 1
    return missions, None


def _q_game():
    """The learner baseline's game (it needs the gym extra: the one design that imports Gymnasium)."""
    from ..gym.qlearning import run_q_game

    return run_q_game


def plan_request():
    """What ``afplan run`` plans with when given no planner option (``--planner fast-downward
    --config optimal --route auto``, no ``--timeout``): an episode is the game its replay
    command plays."""
    from ..planning.solve import PlanRequest

    return PlanRequest(config="optimal")


def _session(store, scenario, job: Job, episode: int):
    from ..agent.memory import Session

    return Session(store, scenario.authored.domain.name, scenario.problem.name, "agent-1", f"{job.id}#{episode}")


def _play_fleet(job: Job, path: Path, out: Path, lines: Lines | None) -> tuple[list[dict], str | None]:
    """N agent processes on the job's world, sharing a store of their own (each agent's
    trace, ``afplan fleet --trace-dir``'s agent-<i>.jsonl, into ``lines`` when given)."""
    from .fleet import FleetSpec, run_fleet

    src = job.source
    held = tempfile.TemporaryDirectory(prefix="afplan-traces-") if lines is not None else contextlib.nullcontext()
    with private_store(job.knowledge, out) as store, held as trace_dir:
        spec = FleetSpec(str(src.domain), job.design.fleet, store.where, job.id,
                         scenario=None if src.problem is not None else str(path),
                         problem=str(path) if src.problem is not None else None, seed=job.seed,
                         trace_dir=trace_dir)
        results = run_fleet(spec)
        for f in sorted(Path(trace_dir).glob("*.jsonl")) if trace_dir is not None else ():
            lines[f".{f.stem}"] = [f.read_text(encoding="utf-8")]
    missions = [m | {"episode": 1} for r in results for m in r.missions]
    stopped = [f"{r.agent}: {r.stopped}" for r in results if r.stopped]
    return missions, ("the fleet stopped: " + "; ".join(stopped)) if stopped else None


def error_text(e: BaseException) -> str:
    """An exception as a record says it: the afplan message (with its file:line:col), else
    the exception's type and message."""
    from ..errors import AfplanError

    if isinstance(e, AfplanError):
        return str(e)
    return f"{type(e).__name__}: {e}"
