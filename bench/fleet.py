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

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

from antifragile_pddl.experiments.fleet import FleetSpec, run_fleet  # noqa: E402
from antifragile_pddl.store import open_store  # noqa: E402

DOMAIN = str(ROOT / "domains/robot/domain.pddl")


def one(store: str, n: int, run: str) -> dict:
    start = time.perf_counter()
    results = run_fleet(FleetSpec(DOMAIN, n, store, run, seed=1))
    wall = time.perf_counter() - start
    missions = sum(len(r.missions) for r in results)
    with open_store(store) as s:
        facts = s.summary().total
    return {"agents": n, "wall_s": round(wall, 2), "agent_missions": missions,
            "missions_per_s": round(missions / wall, 3), "facts": facts,
            "achieved": sum(r.achieved for r in results), "stopped": sum(bool(r.stopped) for r in results),
            "recalled_from_others": sum(r.recalled_from_others for r in results)}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--agents", default="1,2,4,8")
    ap.add_argument("--backends", default="sqlite,postgresql")
    args = ap.parse_args()
    sizes = [int(x) for x in args.agents.split(",")]
    out: dict = {"cores": os.cpu_count(), "load_start": os.getloadavg()[0], "backends": {}}
    for backend in args.backends.split(","):
        rows = []
        with tempfile.TemporaryDirectory(prefix="afplan-bench-fleet-") as d:
            if backend == "sqlite":
                stores = (str(Path(d) / f"fleet-{n}.sqlite") for n in sizes)
                rows = [one(s, n, f"bench-{n}") for s, n in zip(stores, sizes)]
            else:
                from store.pg_server import Unavailable, postgres_server

                try:
                    with postgres_server() as server:  # durable (fsync on), as SQLite is
                        rows = [one(server.create_database(f"afplan_fleet_{n}"), n, f"bench-{n}") for n in sizes]
                except Unavailable as e:
                    print(f"postgresql: skipped: {e}")
                    out["backends"][backend] = {"skipped": str(e)}
                    continue
        base = rows[0]["missions_per_s"] if rows else None
        for r in rows:
            r["throughput_vs_1"] = round(r["missions_per_s"] / base, 2) if base else None
        out["backends"][backend] = rows
        print(f"\n{backend}: agents  wall s  agent-missions/s  x vs 1 agent  facts  achieved")
        for r in rows:
            print(f"{'':>9}{r['agents']:>6} {r['wall_s']:>7} {r['missions_per_s']:>17} {r['throughput_vs_1']:>13} "
                  f"{r['facts']:>6} {r['achieved']:>4}/{r['agent_missions']}")
    out["load_end"] = os.getloadavg()[0]
    path = ROOT / "bench" / "results" / "fleet.json"
    path.write_text(json.dumps(out, indent=1) + "\n")
    print(f"\nwrote {path.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
