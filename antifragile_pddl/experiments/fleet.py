"""A fleet: N antifragile agents, each its own process and world, sharing one knowledge store.

Every agent plays the scenario's world in an Environment of its own (seed ``seed + 7919 i``
for agent i, counted from 0), and begins with a different mission: agent i plays the
missions rotated by i (mission i + 1 first), as robots of one warehouse take different
jobs.  What one agent learns -- where the oil is, the hazard class, the capabilities that
handle it -- goes into the store as it learns it, and the others recall it before their
next mission, so that they plan around a hazard they have not met yet.

The agents move in rounds: mission r of every agent is round r, and a fact a fleet mate
learned in round r is recalled from round r + 1 on (``agent.memory.Session``).  Before round
r + 1 each agent waits until every other has finished round r (or has died), so that the
same seed gives the same fleet, however the processes are scheduled.  The fleet's agents
share one run name; facts from earlier runs (of this fleet or any other agent) are
recalled from the first round.

``run_fleet`` is what ``afplan fleet`` and the batch design ``fleet-<N>`` call.  Agents are
fresh interpreters (``children.py``, as the batch's local workers), each on its end of a pipe to the fleet.
"""

from __future__ import annotations

import contextlib
import multiprocessing.connection
import subprocess
import sys
import tempfile
import uuid
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Callable

from ..planning import processes
from .children import become_child, exit_reason, reap, receive, spawn, wait_or_kill

AGENT_SEED_STRIDE = 7919


@dataclass(frozen=True)
class FleetSpec:
    domain: str
    agents: int
    store: str  # an SQLite file or a postgresql:// URL
    run: str  # the fleet's run name, shared by its agents
    scenario: str | None = None  # a scenario file (default: the domain's)
    problem: str | None = None  # or a problem file's one-mission scenario
    seed: int | None = None  # default: the scenario's
    design: str = "antifragile"  # an antifragile design's name (agent.designs)
    trace_dir: str | None = None  # agent-<i>.jsonl per agent
    config: str = "optimal"
    world: str | None = None  # the world's name in the store (default: the problem's name)
    rotate: bool = True


@dataclass(frozen=True)
class AgentResult:
    agent: str
    index: int
    seed: int | None
    missions: tuple[dict, ...]  # experiments.metrics.mission_metrics, in the order played
    stopped: str | None = None  # the game stopped (a planner failure), or the process died
    recalled: int = 0
    recalled_from_others: int = 0
    written: int = 0
    unfit: int = 0
    trace: str | None = None

    @property
    def achieved(self) -> int:
        return sum(bool(m["achieved"]) for m in self.missions)


def agent_name(i: int) -> str:
    return f"agent-{i + 1}"


def agent_seed(seed: int, i: int) -> int:
    return seed + AGENT_SEED_STRIDE * i


def rotated(scenario, i: int):
    """The scenario with its missions rotated by ``i`` (mission i + 1 first)."""
    missions = scenario.missions
    if not missions or not i % len(missions):
        return scenario
    j = i % len(missions)
    return replace(scenario, missions=missions[j:] + missions[:j])


def prepare(spec: FleetSpec):
    """The scenario and the store, checked in this process before any agent starts (bad
    input is reported once, with its location, and no agent is left running)."""
    from ..agent.game import load
    from ..store import open_store

    scenario = load(spec.domain, spec.scenario, problem=spec.problem)
    if spec.agents < 1:
        raise ValueError("a fleet has at least one agent")
    open_store(spec.store).close()
    return scenario


def run_fleet(spec: FleetSpec, on_event: Callable[[dict], None] | None = None) -> list[AgentResult]:
    """Play the fleet to its end; one result per agent, in agent order.  ``on_event`` hears
    ``{"type": "round", "round": r, "waiting": n}`` and ``{"type": "agent_done", ...}``."""
    scenario = prepare(spec)
    rounds = len(scenario.missions)
    seed = spec.seed if spec.seed is not None else scenario.seed
    agents: list[_Agent] = []
    results: dict[int, AgentResult] = {}
    try:
        for i in range(spec.agents):
            agents.append(_start(spec, i, agent_seed(seed, i)))
        waiting: dict[int, int] = {}
        while len(results) < len(agents):
            live = [a for a in agents if a.index not in results]
            ready = multiprocessing.connection.wait([a.conn for a in live], 1.0)
            for a in live:
                if a.conn not in ready:
                    continue
                msg = receive(a)
                if msg is None:  # it died
                    code = reap(a)
                    results[a.index] = AgentResult(agent_name(a.index), a.index, a.seed, (),
                                                   f"the agent's process died ({exit_reason(code)})")
                    waiting.pop(a.index, None)
                elif msg[0] == "at":
                    waiting[a.index] = msg[1]
                else:
                    results[a.index] = msg[1]
                    waiting.pop(a.index, None)
                    reap(a)
                    if on_event:
                        r = msg[1]
                        on_event({"type": "agent_done", "agent": r.agent, "achieved": r.achieved,
                                  "missions": len(r.missions), "stopped": r.stopped})
            live = [a for a in agents if a.index not in results]
            if live and all(a.index in waiting for a in live):
                r = max(waiting.values())
                if on_event:
                    on_event({"type": "round", "round": r, "rounds": rounds, "agents": len(live)})
                for a in live:
                    with contextlib.suppress(OSError):
                        a.conn.send(("go", waiting.pop(a.index)))
    finally:
        _stop(agents)
    return [results[i] for i in range(len(agents))]


# -- an agent's process --------------------------------------------------------------------

@dataclass
class _Agent:
    index: int
    seed: int
    process: subprocess.Popen
    conn: multiprocessing.connection.Connection
    planners: Path  # where its planners' directories are, swept once it is gone


def _start(spec: FleetSpec, i: int, seed: int) -> _Agent:
    planners = Path(tempfile.gettempdir()) / f"{processes.TEMP_PREFIX}agent-{uuid.uuid4().hex[:12]}"
    process, conn = spawn("from antifragile_pddl.experiments.fleet import agent_main; agent_main()",
                          environ={processes.PLANNER_ROOT: str(planners)})
    conn.send((asdict(spec), i, seed))
    return _Agent(i, seed, process, conn, planners)


def agent_main() -> None:
    """An agent process (``sys.argv``: its pipe's fd, the fleet's pid): plays its game."""
    fd, parent = int(sys.argv[1]), int(sys.argv[2])
    become_child(parent)
    conn = multiprocessing.connection.Connection(fd)
    try:
        fields, i, seed = conn.recv()
        conn.send(("result", play_agent(FleetSpec(**fields), i, seed, _barrier(conn))))
    except (EOFError, OSError, KeyboardInterrupt, SystemExit, BrokenPipeError):
        return


def _barrier(conn) -> Callable[[int], None]:
    def wait(mission: int) -> None:
        if mission <= 1:
            return
        conn.send(("at", mission))
        msg = conn.recv()
        if msg != ("go", mission):
            raise SystemExit(f"fleet barrier: expected go {mission}, got {msg!r}")
    return wait


def play_agent(spec: FleetSpec, i: int, seed: int, before_mission: Callable[[int], None] | None = None,
               trace_path: str | None = None) -> AgentResult:
    """Agent ``i`` of the fleet: its rotated scenario, its seed, the shared store."""
    from ..agent.game import load, options_for, run_game
    from ..agent.memory import Session
    from ..planning.solve import PlanRequest
    from ..store import open_store
    from ..agent.designs import design
    from .metrics import mission_metrics

    scenario = rotated(load(spec.domain, spec.scenario, problem=spec.problem), i if spec.rotate else 0)
    name = agent_name(i)
    if trace_path is None and spec.trace_dir:
        trace_path = str(Path(spec.trace_dir) / f"{name}.jsonl")
    with open_store(spec.store) as store:
        session = Session(store, scenario.authored.domain.name, spec.world or scenario.problem.name, name,
                          spec.run, before_mission)
        result = run_game(scenario, options_for(scenario, design(spec.design)), PlanRequest(config=spec.config),
                          seed=seed, trace_path=trace_path, memory=session)
    missions = mission_metrics(result.trace.events, scenario)
    for m in missions:
        m["agent"] = name
    return AgentResult(name, i, seed, tuple(missions), result.stopped,
                       session.recalled, sum(m["recalled_from_others"] for m in missions), session.written,
                       session.unfit, trace_path)


def _stop(agents: list[_Agent]) -> None:
    """Every agent gone: the live ones terminated (they unwind), stragglers killed."""
    for a in agents:
        if a.process.poll() is None:
            with contextlib.suppress(OSError):
                a.process.terminate()
    wait_or_kill(agents)
    for a in agents:  # what the planners of an agent killed (SIGKILL) could not remove
        processes.sweep(a.planners)
