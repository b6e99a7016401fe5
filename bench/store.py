#!/usr/bin/env python3
"""Knowledge store latency (not a timed test): one agent's reads and writes, SQLite and PostgreSQL.

For each backend, one process, one connection, every call timed alone:

- write: ``learn`` of a new fact, every one the store is filled with (its own transaction:
  BEGIN IMMEDIATE .. COMMIT on SQLite, an autocommitted INSERT .. ON CONFLICT DO NOTHING on
  PostgreSQL), while the store fills up
  to ``--worlds`` worlds of ``--facts`` facts each (plus the domain-wide ones);
- write, known: ``learn`` of a fact the store has already (answers False, writes nothing);
- read: ``recall`` of one world (its facts and the domain-wide ones), worlds drawn at random;
- open: ``open_store`` of the filled store (the SQLite file is checked read-only first:
  header, ``PRAGMA quick_check``, meta table; then opened read-write).

SQLite is a file in the system's temporary directory (WAL, synchronous=NORMAL: what the
store ships with); PostgreSQL a server started here the way the tests start theirs
(tests/store/pg_server.py, toolkit/postgres.py), with its default durability (fsync on, synchronous_commit on),
over its Unix socket.  Medians and 99th percentiles in milliseconds; the machine is shared,
so the load average before and after is recorded.  Reports the ratio PostgreSQL / SQLite
of each median, measured in the same run.  Prints a table and writes
``bench/results/store.json`` (or ``--out PATH``).

    .venv/bin/python bench/store.py [--worlds 50] [--facts 100] [--writes 2000] [--reads 1000] [--only sqlite]

(The fleet's throughput with 1, 2, 4 and 8 agents: bench/fleet.py.)
"""

from __future__ import annotations

import json
import os
import random
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from toolkit.cli import Benchmark, run
from toolkit.machine import described
from toolkit.postgres import pg_server
from toolkit.report import markdown
from toolkit.stats import latency_ms

from antifragile_pddl.agent.memory import DOMAIN_WIDE, Fact
from antifragile_pddl.store import open_store

DOMAIN = "robot"
WIDE = 20  # domain-wide facts (avoid, class) every recall returns too


def options(parser) -> None:
    parser.add_argument("--writes", type=int, default=2000, help="writes of known facts timed (every new one is)")
    parser.add_argument("--reads", type=int, default=1000, help="recalls timed")
    parser.add_argument("--worlds", type=int, default=50)
    parser.add_argument("--facts", type=int, default=100, help="facts per world")
    parser.add_argument("--opens", type=int, default=50, help="open_store calls timed")
    parser.add_argument("--only", choices=["sqlite", "postgresql"])


def fact(world: int, n: int) -> Fact:
    kind = ("source", "hazard", "unlocked", "escalation")[n % 4]
    body = {"atom": f"(oil c{world}_{n})", "mission": n // 10, "step": n % 10, "note": "x" * 80}
    return Fact(kind, f"(oil c{world}_{n})", body, f"seed-{world}", mission=n // 10)


def wide(n: int) -> Fact:
    if n % 2:
        return Fact("avoid", f"hazard-{n}", {"schema": f"hazard-{n}"}, DOMAIN_WIDE)
    body = {"name": f"class-{n}", "schemas": [f"hazard-{n}", f"hazard-{n + 1}"], "visibility": ["oil-visible"],
            "recommendation": {"kind": "avoid"}}
    return Fact("class", json.dumps(body, sort_keys=True), body, DOMAIN_WIDE)


def latencies(spec: str, args) -> dict:
    rng = random.Random(1)
    todo = [wide(n) for n in range(WIDE)] + [fact(w, n) for n in range(args.facts) for w in range(args.worlds)]
    load = os.getloadavg()[0]
    with open_store(spec) as s:
        for f in todo[:50]:  # warm-up: connection, statement caches, the first pages
            s.learn(DOMAIN, "agent-1", "bench", f)
        new, known, reads = [], [], []
        timed = todo[50:]
        for f in timed:
            t = time.perf_counter()
            assert s.learn(DOMAIN, "agent-1", "bench", f)
            new.append(time.perf_counter() - t)
        for f in rng.sample(todo, min(args.writes, len(todo))):
            t = time.perf_counter()
            assert not s.learn(DOMAIN, "agent-2", "bench", f)
            known.append(time.perf_counter() - t)
        sizes = set()
        for _ in range(args.reads):
            world = f"seed-{rng.randrange(args.worlds)}"
            t = time.perf_counter()
            got = s.recall(DOMAIN, world)
            reads.append(time.perf_counter() - t)
            sizes.add(len(got))
        total = s.summary().total
    opens = []
    for _ in range(args.opens):
        t = time.perf_counter()
        open_store(spec, create=False).close()
        opens.append(time.perf_counter() - t)
    size = Path(spec).stat().st_size if "://" not in spec else None
    return {"facts_in_store": total, "facts_per_recall": sorted(sizes), "store_bytes": size,
            "write_new": latency_ms(new), "write_known": latency_ms(known), "recall": latency_ms(reads),
            "open": latency_ms(opens),
            "load_before": round(load, 2), "load_after": round(os.getloadavg()[0], 2)}


def storage() -> dict:
    """What the store's speed depends on besides the machine: SQLite's version, the file system."""
    import sqlite3

    try:
        fs = subprocess.run(["df", "--output=fstype", tempfile.gettempdir()], capture_output=True,
                            text=True).stdout.split()[-1]
    except (OSError, IndexError):
        fs = None
    return {"sqlite": sqlite3.sqlite_version, "tmp_filesystem": fs}


def measure_all(run) -> None:
    args, out = run.args, run.result
    out["machine"].update(storage())
    out.update(params={"writes": args.writes, "reads": args.reads, "worlds": args.worlds,
                                          "facts_per_world": args.facts, "domain_wide": WIDE, "opens": args.opens},
               backends={})
    if args.only in (None, "sqlite"):
        with tempfile.TemporaryDirectory(prefix="afplan-bench-store-") as tmp:
            print("sqlite ...", flush=True)
            out["backends"]["sqlite"] = latencies(str(Path(tmp) / "knowledge.db"), args)
        run.checkpoint()
    if args.only in (None, "postgresql"):
        pg = pg_server()
        try:
            with pg.postgres_server() as server:
                print("postgresql ...", flush=True)
                import psycopg

                with psycopg.connect(server.url()) as c:
                    version = c.execute("SHOW server_version").fetchone()[0]
                out["backends"]["postgresql"] = {"server_version": version,
                                                 **latencies(server.create_database("afplan_bench"), args)}
        except pg.Unavailable as e:
            out["backends"]["postgresql"] = {"error": str(e)}
    both = [out["backends"].get(b, {}) for b in ("postgresql", "sqlite")]
    if all(b and "error" not in b for b in both):
        out["postgresql_over_sqlite"] = {op: round(both[0][op]["median_ms"] / max(both[1][op]["median_ms"], 1e-9), 1)
                                         for op in ("write_new", "write_known", "recall", "open")}


def report(out: dict) -> None:
    p, st = out["params"], out["machine"]
    print(f"\nafplan knowledge store latency -- {described(out['machine'])}, SQLite {st['sqlite']}, temporary files "
          f"on {st['tmp_filesystem']}")
    print(f"{p['worlds']} worlds x {p['facts_per_world']} facts + {WIDE} domain-wide; medians and p99 in ms\n")
    rows = []
    for name, r in out["backends"].items():
        if "error" in r:
            rows.append([name, r["error"]] + [""] * 10)
            continue
        w, k, rd, o = r["write_new"], r["write_known"], r["recall"], r["open"]
        rows.append([name, f"{w['median_ms']:.3f}", f"{w['p99_ms']:.3f}", f"{k['median_ms']:.3f}", f"{k['p99_ms']:.3f}",
                     f"{rd['median_ms']:.3f}", f"{rd['p99_ms']:.3f}", "/".join(map(str, r["facts_per_recall"])),
                     f"{o['median_ms']:.2f}", f"{o['p99_ms']:.2f}", f"{r['load_before']}/{r['load_after']}"])
    print(markdown(["backend", "write new: median", "p99", "write known: median", "p99", "recall a world: median",
                    "p99", "facts a recall", "open: median", "p99", "load before/after"], rows))
    if "postgresql_over_sqlite" in out:
        ratios = out["postgresql_over_sqlite"]
        print("\nPostgreSQL / SQLite, medians: " + ", ".join(f"{k} {v}x" for k, v in ratios.items()))


BENCHMARK = Benchmark("store", __doc__, measure_all, report, options,
                      quick={"worlds": 5, "facts": 20, "writes": 100, "reads": 100, "opens": 5})

if __name__ == "__main__":
    sys.exit(run(BENCHMARK, __file__))
