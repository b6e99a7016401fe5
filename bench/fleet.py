#!/usr/bin/env python3
"""The fleet's throughput with 1, 2, 4 and 8 agents sharing one store, on SQLite and on
PostgreSQL (a server this script starts, as the tests do: Debian's binaries).

    .venv/bin/python bench/fleet.py [--agents 1,2,4,8] [--backends sqlite,postgresql]

Each fleet plays the case study (4 missions per agent, agent i beginning with mission i)
on a fresh store.  Reported per fleet: wall time, agent-missions per second, the facts the
store holds at the end, and the ratio of throughput to the 1-agent fleet on the same
backend, measured in the same run.  Every agent is its own process: on this 2-core machine
more than 2 agents share the cores, so throughput saturates; the agents' start (imports and
the one-time translation, about 1 s each) is part of the wall time.
Writes bench/results/fleet.json.
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path

from toolkit.cli import Benchmark, run
from toolkit.paths import ROBOT_DOMAIN
from toolkit.postgres import pg_server

from antifragile_pddl.experiments.fleet import FleetSpec, run_fleet
from antifragile_pddl.store import open_store


def options(parser) -> None:
    parser.add_argument("--agents", default="1,2,4,8")
    parser.add_argument("--backends", default="sqlite,postgresql")


def one(store: str, n: int, run_name: str) -> dict:
    start = time.perf_counter()
    results = run_fleet(FleetSpec(str(ROBOT_DOMAIN), n, store, run_name, seed=1))
    wall = time.perf_counter() - start
    missions = sum(len(r.missions) for r in results)
    with open_store(store) as s:
        facts = s.summary().total
    return {"agents": n, "wall_s": round(wall, 2), "agent_missions": missions,
            "missions_per_s": round(missions / wall, 3), "facts": facts,
            "achieved": sum(r.achieved for r in results), "stopped": sum(bool(r.stopped) for r in results),
            "recalled_from_others": sum(r.recalled_from_others for r in results)}


def fleets(backend: str, sizes: list[int]) -> list[dict] | dict:
    """The fleets of each size on ``backend``, or {"skipped": why}."""
    if backend == "sqlite":
        with tempfile.TemporaryDirectory(prefix="afplan-bench-fleet-") as d:
            return [one(str(Path(d) / f"fleet-{n}.sqlite"), n, f"bench-{n}") for n in sizes]
    pg = pg_server()
    try:
        with pg.postgres_server() as server:  # durable (fsync on), as SQLite is
            return [one(server.create_database(f"afplan_fleet_{n}"), n, f"bench-{n}") for n in sizes]
    except pg.Unavailable as e:
        print(f"postgresql: skipped: {e}")
        return {"skipped": str(e)}


def measure_all(run) -> None:
    out = run.result
    sizes = [int(x) for x in run.args.agents.split(",")]
    out.update(cores=os.cpu_count(), load_start=os.getloadavg()[0], backends={})
    for backend in run.args.backends.split(","):
        rows = fleets(backend, sizes)
        if isinstance(rows, list) and rows:
            base = rows[0]["missions_per_s"]
            for r in rows:
                r["throughput_vs_1"] = round(r["missions_per_s"] / base, 2) if base else None
        out["backends"][backend] = rows
        run.checkpoint()
    out["load_end"] = os.getloadavg()[0]


def report(out: dict) -> None:
    for backend, rows in out["backends"].items():
        if not isinstance(rows, list):
            continue
        print(f"\n{backend}: agents  wall s  agent-missions/s  x vs 1 agent  facts  achieved")
        for r in rows:
            print(f"{'':>9}{r['agents']:>6} {r['wall_s']:>7} {r['missions_per_s']:>17} {r['throughput_vs_1']:>13} "
                  f"{r['facts']:>6} {r['achieved']:>4}/{r['agent_missions']}")


BENCHMARK = Benchmark("fleet", __doc__, measure_all, report, options, quick={"agents": "1,2"})

if __name__ == "__main__":
    sys.exit(run(BENCHMARK, __file__))
