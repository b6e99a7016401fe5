"""A fleet of real agent processes sharing one real store (SQLite, and a PostgreSQL server
this test run starts): one agent's hazard protects the others, the same seed gives the
same fleet, and an agent killed mid-run does not stop the rest."""

from __future__ import annotations

import json
import threading
import time
from pathlib import Path

import psutil
import pytest
from click.testing import CliRunner

from antifragile_pddl.agent.game import load
from antifragile_pddl.cli.main import main
from antifragile_pddl.experiments.fleet import FleetSpec, agent_seed, play_agent, rotated, run_fleet

ROOT = Path(__file__).resolve().parents[2]
DOMAIN = str(ROOT / "domains/robot/domain.pddl")


def _outcomes(results) -> list[tuple]:
    return [(r.agent, r.seed, r.stopped, tuple((m["number"], m["name"], m["achieved"], m["steps"], m["cost"],
                                                m["hazards"], m["surprises"], m["recalled"]) for m in r.missions))
            for r in results]


@pytest.fixture(scope="module")
def fleet_of_three(tmp_path_factory):
    """Three agents, seed 1, on an SQLite store: the results and the traces' directory."""
    d = tmp_path_factory.mktemp("fleet")
    (d / "traces").mkdir()
    return run_fleet(FleetSpec(DOMAIN, 3, str(d / "a.sqlite"), "fleet-test", seed=1, trace_dir=str(d / "traces"))), d


def test_one_agents_hazard_protects_the_others(fleet_of_three, tmp_path):
    first, d = fleet_of_three
    assert all(r.stopped is None and r.achieved == 4 for r in first)

    # alone (no memory), each agent of the fleet would be surprised more often
    alone = [play_agent(FleetSpec(DOMAIN, 3, str(tmp_path / f"alone-{i}.sqlite"), f"alone-{i}", seed=1), i,
                        agent_seed(1, i)) for i in range(3)]
    surprises = lambda rs: [sum(m["surprises"] for m in r.missions) for r in rs]  # noqa: E731
    assert surprises(first)[0] == surprises(alone)[0]  # agent 1 meets everything first...
    assert sum(surprises(first)) < sum(surprises(alone))  # ...the others are spared some

    # the trace of agent 2 says which facts came from agent 1, from round 2 on, never before
    events = [json.loads(line) for line in (d / "traces" / "agent-2.jsonl").read_text().splitlines()]
    recalled = [e for e in events if e["type"] == "recalled"]
    assert recalled and all(e["mission"] >= 2 for e in recalled)
    assert any(f["agent"] == "agent-1" and f["other_agent"] for e in recalled for f in e["facts"])
    assert first[1].recalled_from_others > 0


def test_the_same_seed_gives_the_same_fleet(fleet_of_three, tmp_path):
    again = run_fleet(FleetSpec(DOMAIN, 3, str(tmp_path / "b.sqlite"), "fleet-test", seed=1))
    assert _outcomes(again) == _outcomes(fleet_of_three[0])


def test_agents_begin_with_different_missions():
    sc = load(DOMAIN, None)
    names = [m.name for m in sc.missions]
    assert [m.name for m in rotated(sc, 0).missions] == names
    assert [m.name for m in rotated(sc, 1).missions] == names[1:] + names[:1]
    assert [m.name for m in rotated(sc, 4).missions] == names


def test_an_agent_killed_mid_run_does_not_stop_the_fleet(tmp_path):
    spec = FleetSpec(DOMAIN, 2, str(tmp_path / "k.sqlite"), "fleet-kill", seed=1)
    out: list = []
    t = threading.Thread(target=lambda: out.append(run_fleet(spec)))
    t.start()
    me = psutil.Process()
    victim = None
    deadline = time.monotonic() + 60
    while victim is None and time.monotonic() < deadline:
        agents = [p for p in me.children() if "agent_main" in " ".join(p.cmdline())]
        if len(agents) == 2:
            victim = agents[1]
        time.sleep(0.05)
    assert victim is not None
    victim.kill()
    t.join(300)
    assert not t.is_alive()
    results = out[0]
    dead = [r for r in results if r.stopped]
    assert len(dead) == 1 and "killed by SIGKILL" in dead[0].stopped
    assert all(r.achieved == 4 for r in results if not r.stopped)
    assert not [p for p in me.children(recursive=True) if "agent_main" in " ".join(p.cmdline())]


def test_the_fleet_command(tmp_path):
    store = tmp_path / "fleet.sqlite"
    result = CliRunner().invoke(main, ["fleet", DOMAIN, "--agents", "2", "--knowledge", str(store), "--json",
                                       "--seed", "3"])
    assert result.exit_code == 0, result.output
    out = json.loads(result.stdout)
    assert [a["agent"] for a in out["agents"]] == ["agent-1", "agent-2"]
    assert all(a["achieved"] == 4 for a in out["agents"]) and out["agents"][1]["seed"] == agent_seed(3, 1)
    shown = CliRunner().invoke(main, ["knowledge", "show", str(store), "--json"])
    assert shown.exit_code == 0 and "agent-2" in shown.stdout


@pytest.mark.parametrize("args, message", [
    (["--design", "visible-only"], "learn nothing"),
    (["--design", "antifragile-bogus"], "unknown design"),
    (["--agents", "0"], "--agents"),
])
def test_the_fleet_command_refuses_bad_arguments(tmp_path, args, message):
    store = tmp_path / "fleet.sqlite"
    result = CliRunner().invoke(main, ["fleet", DOMAIN, "--knowledge", str(store), *args])
    assert result.exit_code == 2 and message in result.output and not store.exists()


def test_a_bad_store_stops_the_fleet_before_any_agent_starts(tmp_path):
    result = CliRunner().invoke(main, ["fleet", DOMAIN, "--knowledge", str(tmp_path)])  # a directory
    assert result.exit_code == 2 and str(tmp_path) in result.output and "Traceback" not in result.output
    assert not [p for p in psutil.Process().children() if "agent_main" in " ".join(p.cmdline())]


def test_a_fleet_shares_a_postgresql_store(fleet_of_three):
    from store.pg_server import FAST, Unavailable, postgres_server

    try:
        server_cm = postgres_server(FAST)
        server = server_cm.__enter__()
    except Unavailable as e:
        pytest.skip(str(e))
    try:
        on_pg = run_fleet(FleetSpec(DOMAIN, 3, server.create_database("afplan_fleet"), "fleet-test", seed=1))
        assert _outcomes(on_pg) == _outcomes(fleet_of_three[0])  # the same fleet as on SQLite
        assert on_pg[1].recalled_from_others > 0
    finally:
        server_cm.__exit__(None, None, None)
