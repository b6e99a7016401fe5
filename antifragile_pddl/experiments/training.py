"""Training with deliberate hazards, chaos-engineering style: episodes, steady state, journal.

Each episode plays the scenario twice with the same seed: the *control* game, without
injections (it may recall from the knowledge store but never writes to it), probes the
steady state before; the *injected* game, with the schedule's deliberate hazards (it
learns, and writes to the store when there is one), probes it after.  The episode
``deviated`` when the injected game misses the hypothesis (``SteadyState``).

The journal is JSON Lines, one record an episode, appended, flushed and synced to disk
as each episode ends: a run that is killed loses no finished episode, and ``resume``
plays only the episodes the journal does not hold yet.  The same seed gives the same
journal but for ``elapsed_s``.  docs/training.md documents every field.
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable

from ..errors import ExitCode, InputError, Loc

if TYPE_CHECKING:
    from ..agent.memory import Session
    from ..agent.planner import GameMemos
    from ..agent.room import RunOptions
    from ..authoring.scenario import Scenario
    from ..authoring.schedule import Schedule
    from ..planning.solve import PlanRequest

COMPLETED, FAILED = "completed", "failed"
# the keys a journal's records must agree on to be resumed
IDENTITY = ("experiment", "domain", "scenario", "base_seed", "hazards_mode")


class ReadOnly:
    """A Memory the control game recalls from and never writes to."""

    def __init__(self, memory):
        self._memory = memory

    def recall(self, *args, **kwargs):
        return self._memory.recall(*args, **kwargs)

    def learn(self, *args, **kwargs) -> bool:
        return False

    def __getattr__(self, name):
        return getattr(self._memory, name)


def identity(scenario: Scenario, schedule: Schedule, seed: int, options: RunOptions) -> dict[str, Any]:
    """What a journal belongs to: the schedule, the domain, the scenario, the seed, the hazards mode."""
    src = scenario.authored.source
    return {"experiment": schedule.path, "domain": os.path.normpath(src.name) if src is not None else None,
            "scenario": scenario.path, "base_seed": seed, "hazards_mode": options.hazards}


def read_journal(path: str | Path, expected: dict[str, Any]) -> list[dict]:
    """The records of a journal to resume (none when it does not exist).  A last line cut
    short (a run killed while writing it) is dropped from the file; a journal of another
    schedule, domain, scenario or seed is an InputError."""
    p = Path(path)
    if not p.exists():
        return []
    try:
        raw = p.read_bytes()
    except OSError as e:
        raise InputError(f"--journal: cannot read the journal: {e.strerror}", Loc(str(p))) from None
    if raw and not raw.endswith(b"\n"):  # a torn last line: that episode was not finished
        keep = raw.rfind(b"\n") + 1
        with open(p, "r+b") as f:
            f.truncate(keep)
        raw = raw[:keep]
    records = []
    for n, line in enumerate(raw.decode("utf-8", errors="replace").splitlines(), 1):
        if not line.strip():
            continue
        try:
            record = json.loads(line)
        except json.JSONDecodeError as e:
            raise InputError(f"not a training journal line (JSON Lines): {e.msg}", Loc(str(p), n, e.colno)) from None
        if not isinstance(record, dict) or "episode" not in record:
            raise InputError("not a training journal record (no 'episode')", Loc(str(p), n, 1))
        for k in IDENTITY:
            if record.get(k) != expected[k]:
                raise InputError(f"the journal belongs to another training: its {k} is {record.get(k)!r}, "
                                 f"not {expected[k]!r} (give another --journal, or remove this one)",
                                 Loc(str(p), n, 1))
        records.append(record)
    return records


def train(scenario: Scenario, schedule: Schedule, episodes: int, seed: int, options: RunOptions,
          request: PlanRequest, memory_factory: Callable[[int], Session | None] | None = None,
          journal_path: str | Path | None = None, progress: Callable[[dict], None] | None = None,
          resume: bool = False) -> list[dict]:
    """Play ``episodes`` episodes (episode e with seed ``seed + e - 1``); return every record,
    the journal's earlier ones included when resuming, by episode.

    ``memory_factory(e)``: episode e's Session on the knowledge store (None: no store);
    ``progress(record)``: told of each episode as it ends.  Its games share one ``GameMemos``."""
    from ..agent.planner import GameMemos

    memos = GameMemos()
    ident = identity(scenario, schedule, seed, options)
    done = read_journal(journal_path, ident) if (resume and journal_path) else []
    held = {r["episode"] for r in done}
    records = list(done)
    for episode in range(1, episodes + 1):
        if episode in held:
            continue
        session = memory_factory(episode) if memory_factory is not None else None
        record = ident | play_episode(scenario, schedule, episode, seed + episode - 1, options, request, session,
                                      memos)
        if journal_path is not None:
            append(journal_path, record)
        records.append(record)
        if progress is not None:
            progress(record)
    return sorted(records, key=lambda r: r["episode"])


def play_episode(scenario: Scenario, schedule: Schedule, episode: int, seed: int, options: RunOptions,
                 request: PlanRequest, session: Session | None = None,
                 memos: GameMemos | None = None) -> dict[str, Any]:
    """One episode: the control game, then the injected one; its record (without the identity).
    ``memos``: those of the games the trainer plays (None: the episode's own)."""
    from ..agent.game import run_game
    from ..agent.memory import Session

    start = time.perf_counter()
    control_memory = None if session is None else Session(ReadOnly(session.memory), session.domain,
                                                          session.world, session.agent, f"{session.run}-control")
    control = run_game(scenario, options, request, seed, memory=control_memory, memos=memos)
    before = _probe(control, schedule)
    after, injected_run, error = None, None, None
    if control.stopped is None:
        injected_run = run_game(scenario, options, request, seed, memory=session, schedule=schedule, memos=memos)
        after = _probe(injected_run, schedule, before["cost"])
        error = None if injected_run.stopped is None else f"the injected game stopped: {injected_run.stopped}"
    else:
        error = f"the control game stopped: {control.stopped}"
    strikes = list(injected_run.strikes) if injected_run is not None else []
    return {"episode": episode, "seed": seed, "status": COMPLETED if error is None else FAILED, "error": error,
            "steady_states": {"before": before, "after": after},
            "deviated": None if error is not None else not after["met"],
            "injected": sum(1 for s in strikes if s["injected"]), "hazards": strikes,
            "elapsed_s": round(time.perf_counter() - start, 3)}


def _probe(result, schedule: Schedule, control_cost: float | None = None) -> dict[str, Any]:
    """The steady state as one game shows it: missions achieved, executed cost, hypothesis met."""
    s = result.summary
    missions = len(s.missions) if s is not None else 0
    achieved = sum(o.achieved for o in s.missions) if s is not None else 0
    cost = float(sum(o.cost for o in s.missions)) if s is not None else 0.0
    met = s is not None and schedule.steady_state.met(achieved, missions, cost, control_cost)
    return {"achieved": achieved, "missions": missions, "cost": cost, "met": met}


def append(path: str | Path, record: dict) -> None:
    """One line at the end of the journal, on disk before this returns."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    with open(p, "a", encoding="utf-8") as f:
        f.write(json.dumps(record) + "\n")
        f.flush()
        os.fsync(f.fileno())


def exit_code(records: list[dict]) -> ExitCode:
    """PLANNER_FAILURE when an episode failed, else NOT_ACHIEVED when one deviated, else SUCCESS."""
    if any(r["status"] == FAILED for r in records):
        return ExitCode.PLANNER_FAILURE
    return ExitCode.NOT_ACHIEVED if any(r["deviated"] for r in records) else ExitCode.SUCCESS
