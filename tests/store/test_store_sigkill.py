"""A writer killed with SIGKILL in the middle of writing leaves the SQLite store consistent:
``PRAGMA integrity_check`` ok, every row whole (its body parses and matches the checksum
written in it), every fact the writer had seen committed still there, and the store opens
and takes facts again.  Repeated, with two writers at once, bodies up to 100 KB (a write
of many pages), killed at random moments."""

from __future__ import annotations

import hashlib
import json
import random
import signal
import sqlite3
import subprocess
import sys
import threading
import time
from pathlib import Path

from antifragile_pddl.agent.memory import Fact
from antifragile_pddl.store import open_store

HERE = Path(__file__).resolve().parent
ROUNDS = 5


def _writer(path: Path, seed: int) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, str(HERE / "store_writer.py"), str(path), str(seed)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _check(path: Path) -> list[tuple]:
    """The rows, after checking the file with SQLite itself (not through the store)."""
    conn = sqlite3.connect(path)
    try:
        assert conn.execute("PRAGMA integrity_check").fetchall() == [("ok",)]
        rows = conn.execute("SELECT id, domain, world, kind, key, body, agent, run, learned_at FROM facts "
                            "WHERE domain = 'kill'").fetchall()
    finally:
        conn.close()
    for id_, domain, world, kind, key, body, agent, run, learned_at in rows:
        b = json.loads(body)
        assert hashlib.sha256(b["data"].encode()).hexdigest() == b["sha256"], f"fact {id_} ({key}) half-written"
        seed, n = map(int, key.split(":"))
        assert (domain, world, kind, agent, run, b["n"]) == ("kill", f"world-{seed % 3}", "hazard", f"agent-{seed}",
                                                            "scribble", n)
        assert learned_at.endswith("Z")
    return rows


def test_sigkill_mid_write_leaves_the_store_consistent(tmp_path):
    path = tmp_path / "knowledge.db"
    rng = random.Random(7)
    committed: set[str] = set()
    for round_ in range(ROUNDS):
        writers = [_writer(path, 100 * round_ + i) for i in range(2)]
        lines: list[list[str]] = [[] for _ in writers]
        readers = [threading.Thread(target=lambda w=w, got=got: got.extend(w.stdout), daemon=True)
                   for w, got in zip(writers, lines)]
        for t in readers:
            t.start()
        end = time.monotonic() + 60
        while not all(lines) and time.monotonic() < end and all(w.poll() is None for w in writers):
            time.sleep(0.01)  # until each has committed a fact (a loaded machine starts them slowly)
        assert all(lines), "the writers wrote nothing: " + "".join(w.stderr.read() for w in writers if w.poll())[-2000:]
        time.sleep(rng.uniform(0.1, 1.0))  # then, somewhere in the middle of a write
        for w in writers:
            w.send_signal(signal.SIGKILL)
        for w, t in zip(writers, readers):
            w.wait(timeout=30)
            t.join(timeout=30)
            assert w.returncode == -signal.SIGKILL, w.stderr.read()[-2000:]
            w.stdout.close()
            w.stderr.close()
        committed |= {json.loads(line)["key"] for got in lines for line in got if line.endswith("}\n")}
        rows = _check(path)
        keys = [r[4] for r in rows]
        assert len(keys) == len(set(keys))
        assert committed <= set(keys), "a fact the writer saw committed is gone"
        with open_store(str(path), create=False) as store:  # it opens again, and takes facts
            assert store.learn("after", "check", "check", Fact("source", f"(after {round_})", {}, "w"))
            assert len(store.facts(domain="kill")) == len(rows)
    assert len(committed) > 20 * ROUNDS  # the writers did write before they were killed
