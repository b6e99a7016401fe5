"""Eight processes writing one store at once for 10 seconds lose no fact and duplicate none,
on SQLite and on PostgreSQL (both sets of writers run in the same 10 seconds, to keep the run
short: 16 writers on the machine at once is the harder test anyway).

Each writer learns facts of its own as fast as it can, and a shared set of facts that every
writer learns too, racing the others for the same keys.  Afterwards the store must hold
exactly every fact a writer was told was new: its own ones all, each shared one once, and
``learn`` must have said True for each shared fact exactly once over all the writers.

``AFPLAN_STORE_SOAK_S`` sets the time (60 for a minute's soak; less for a quick look).
"""

from __future__ import annotations

import multiprocessing
import os
import time
from collections import Counter

import pytest

from antifragile_pddl.store import open_store

from . import store_writer

WRITERS = 8
SHARED = 400
SECONDS = float(os.environ.get("AFPLAN_STORE_SOAK_S", "10"))
REOPEN_S = min(15.0, SECONDS / 2)  # each writer also opens the store again while the others write


@pytest.fixture(scope="module")
def soaked(tmp_path_factory, request):
    """{backend: (spec, [each writer's report])}: all writers of both backends at once."""
    specs = {"sqlite": str(tmp_path_factory.mktemp("soak") / "knowledge.db")}  # not there yet: created at once
    try:
        specs["postgresql"] = request.getfixturevalue("pg_server").create_database("afplan_soak")
    except pytest.skip.Exception as e:
        specs["postgresql"] = e  # its test skips with the reason; SQLite's runs
    jobs = [(spec, w) for spec in specs.values() if isinstance(spec, str) for w in range(WRITERS)]
    ctx = multiprocessing.get_context("spawn")
    with ctx.Pool(len(jobs)) as pool:
        start_at = time.time() + 8.0  # time for every child to start and import
        pending = pool.starmap_async(store_writer.soak, [(spec, w, SECONDS, SHARED, start_at, REOPEN_S) for spec, w in jobs])
        reports = pending.get(timeout=SECONDS + 300)
    out = {}
    for backend, spec in specs.items():
        out[backend] = spec if not isinstance(spec, str) else (spec, [r for (s, _), r in zip(jobs, reports) if s == spec])
    return out


@pytest.mark.parametrize("backend", ["sqlite", "postgresql"])
def test_eight_writers_lose_nothing_and_duplicate_nothing(soaked, backend):
    got = soaked[backend]
    if isinstance(got, BaseException):
        pytest.skip(str(got))
    spec, reports = got
    assert len(reports) == WRITERS
    for r in reports:
        assert r["errors"] == [], f"writer {r['writer']}: {r['errors'][0][-3000:]}"
    with open_store(spec, create=False) as store:
        rows = store.facts()
    own = Counter(r.fact.key for r in rows if r.fact.kind == "hazard")
    shared = Counter(r.fact.key for r in rows if r.fact.kind != "hazard")
    # every fact a writer was told was new is there, once; nothing else is
    assert sum(own.values()) == sum(r["unique"] for r in reports)
    assert set(own) == {f"{r['writer']}:{n}" for r in reports for n in range(r["unique"])}
    assert max(own.values()) == 1
    assert shared == Counter(f.key for f in store_writer.shared_facts(SHARED))
    assert sum(r["shared_new"] for r in reports) == SHARED  # each shared fact new to exactly one writer
    assert len({r.id for r in rows}) == len(rows) == sum(own.values()) + SHARED
    # bodies, agents and worlds as written
    for r in rows:
        if r.fact.kind == "hazard":
            w, n = map(int, r.fact.key.split(":"))
            assert (r.fact.body, r.agent, r.fact.world, r.fact.mission) == ({"writer": w, "n": n}, f"agent-{w}",
                                                                             f"own-{w}", w)
    # it was a real race: every writer wrote a lot, read its own back, and reopened the store
    assert min(r["unique"] for r in reports) > 100 * SECONDS / 60
    assert all(r["recalls"] > 0 for r in reports)
    assert all(r["reopened"] > 0 for r in reports)
    print(f"{backend}: {len(rows)} facts from {WRITERS} writers in {SECONDS:.0f} s "
          f"({min(r['unique'] for r in reports)}..{max(r['unique'] for r in reports)} each)")


def test_eight_processes_create_one_new_store_at_once(tmp_path, request):
    """The first of them creates it, once; none is refused meanwhile (repeated: a race)."""
    specs = [str(tmp_path / f"new-{i}.db") for i in range(3)]
    try:
        server = request.getfixturevalue("pg_server")
        specs += [server.create_database(f"afplan_new_{i}") for i in range(3)]
    except pytest.skip.Exception:
        pass
    ctx = multiprocessing.get_context("spawn")
    with ctx.Pool(WRITERS) as pool:
        for spec in specs:
            start_at = time.time() + (4.0 if spec == specs[0] else 0.5)
            errors = pool.starmap_async(store_writer.open_at_once,
                                        [(spec, w, start_at) for w in range(WRITERS)]).get(timeout=120)
            assert [e for e in errors if e] == [], f"{spec}: {next(e for e in errors if e)}"
            with open_store(spec, create=False) as store:
                assert sorted(r.fact.key for r in store.facts()) == sorted(
                    ["everyone"] + [f"mine-{w}" for w in range(WRITERS)])
                assert store.summary().schema_version == 1
