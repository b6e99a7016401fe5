"""Every batch episode can be replayed: its record's ``replay`` is an ``afplan run`` that plays
the same game -- the trace ``afplan batch --traces`` wrote for it, but for the keys ending in
``_s`` -- on the local process pool and on Dask; traces survive a kill and a resume."""

from __future__ import annotations

import json
import os
import shlex
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from batch_support import env  # noqa: F401  (a fixture)
from batch_support import CASE_STUDY, DOMAIN, FAULTS, ROOT, batch, batch_command, records, start_batch, wait_for
from conftest import read_trace, without_timings
from leftovers import assert_nothing_left

SEEDS = (1, 2)
DESIGNS = ("antifragile", "visible-only")
WORLD = "grid-5x5"
# Keys of a trace event that may differ between an episode and its replay, besides the
# timings (keys ending in _s).  None: the batch reads its files by the absolute paths its
# replay commands name (a generated world too: DIR/worlds/ made absolute), so the run
# event's scenario, domain and problem are the same strings; the seed, design and options
# are the command's.
MAY_DIFFER: tuple[str, ...] = ()


def experiment(path: Path, designs=DESIGNS, world: bool = True, seeds=SEEDS) -> Path:
    """The case study and (with ``world``) one generated 5x5 robot world x ``designs`` x ``seeds``."""
    lines = ['name = "replay"', f"seeds = {list(seeds)}", f"designs = {json.dumps(list(designs))}", "",
             "[[scenario]]", 'name = "case-study"', f'file = "{CASE_STUDY}"', ""]
    if world:
        lines += ["[[scenario]]", f'name = "{WORLD}"', f'domain = "{DOMAIN}"', "count = 1", "world_seed = 7",
                  "[scenario.world]", "width = 5", "height = 5", "missions = 3", ""]
    path.write_text("\n".join(lines))
    return path


def comparable(events: list[dict]) -> list[dict]:
    return [{k: v for k, v in without_timings(e).items() if k not in MAY_DIFFER} for e in events]


def replay(record: dict, trace: Path, env: dict, cwd: Path = ROOT) -> subprocess.CompletedProcess:
    """The record's replay command with ``--trace``, as a user types it (``afplan`` run as
    this interpreter's module, in ``cwd``)."""
    argv = shlex.split(record["replay"])
    assert argv[:2] == ["afplan", "run"], record["replay"]
    return subprocess.run([sys.executable, "-m", "antifragile_pddl.cli.main", *argv[1:], "--trace", str(trace)],
                          cwd=cwd, env=env, capture_output=True, text=True, timeout=300)


def assert_replays(out: Path, tmp: Path, env: dict) -> list[dict]:
    """Each record's replay, run from the repo root, plays the game of its batch trace; the records."""
    rs = records(out)
    assert rs and all(r["status"] == "ok" for r in rs), [r["error"] for r in rs]
    for i, r in enumerate(rs):
        assert r["replay_note"] is None and r["traces"] == [f"traces/{r['id'].replace('/', '__')}.jsonl"]
        mine = tmp / f"replay-{i}.jsonl"
        run = replay(r, mine, env)
        achieved = all(m["achieved"] for m in r["missions"])
        assert run.returncode == (0 if achieved else 1), run.stderr
        batch_trace = read_trace(out / r["traces"][0])
        assert batch_trace[0]["type"] == "run" and batch_trace[-1]["type"] == "end"
        assert comparable(read_trace(mine)) == comparable(batch_trace), r["id"]
    return rs


def test_every_episode_replays_as_its_afplan_run(tmp_path, env, isolated):
    """A batch started elsewhere into a relative DIR: its replays run from the repo root."""
    exp = experiment(tmp_path / "replay.toml")
    out = tmp_path / "out"
    run = subprocess.run(batch_command(exp.name, "-o", "out", "--traces", "--workers", 2), cwd=tmp_path, env=env,
                         capture_output=True, text=True, timeout=300, start_new_session=True)
    assert run.returncode == 0, run.stderr
    rs = assert_replays(out, tmp_path, env)
    assert len(rs) == 2 * len(DESIGNS) * len(SEEDS)
    world = [r for r in rs if r["family"] == WORLD]
    assert world and all(f" --scenario {out / 'worlds' / WORLD / 'world-7.toml'} " in r["replay"] for r in world)
    assert all(" --design visible-only" in r["replay"] for r in rs if r["design"] == "visible-only")
    assert sorted(p.name for p in (out / "traces").iterdir()) == sorted(Path(r["traces"][0]).name for r in rs)
    assert_nothing_left(*isolated, ours=False)


def test_the_options_a_design_sets_are_in_its_replay(tmp_path, env, isolated):
    """<W, D, M> and the strategy, and --hazards learn: the same games too."""
    designs = ("antifragile-later-current-resilient-direct", "antifragile-learning")
    out = tmp_path / "out"
    run = batch(env, experiment(tmp_path / "options.toml", designs, world=False, seeds=(1,)), "-o", out,
                "--traces", "--workers", 2, timeout=300)
    assert run.returncode == 0, run.stderr
    rs = {r["design"]: r for r in assert_replays(out, tmp_path, env)}
    assert rs[designs[0]]["replay"].endswith("--design antifragile-later-current-resilient-direct")
    assert rs[designs[1]]["replay"].endswith("--design antifragile-learning")
    assert_nothing_left(*isolated, ours=False)


def test_an_episode_plans_with_what_afplan_run_plans_with_by_default():
    """The planner options are in no trace (on the small robot worlds lama-first and optimal
    plans even give the same traces), so the traces cannot tell: the batch's request is
    afplan run's with none of --planner, --config, --route, --timeout given."""
    from antifragile_pddl.cli.run import command
    from antifragile_pddl.experiments.episode import plan_request
    from antifragile_pddl.planning.solve import PlanRequest, Route

    default = command.make_context("run", ["domain.pddl"]).params  # what a command line without them gets
    assert plan_request() == PlanRequest(default["planner"], default["config"], Route(default["route"]),
                                         default["timeout"])


def test_a_design_that_is_no_single_run_says_so(tmp_path):
    """The records of the designs afplan run cannot play say why, and what comes closest;
    a design's options are all in its command."""
    from antifragile_pddl.experiments.experiment_file import read_experiment
    from antifragile_pddl.experiments.replay import replay_fields
    from antifragile_pddl.experiments.spec import jobs

    designs = ("antifragile-later-current-resilient-direct", "antifragile-learning", "antifragile-memory", "fleet-2")
    exp = read_experiment(experiment(tmp_path / "designs.toml", designs, world=False))
    got = {(j.design.name, j.seed): replay_fields(j, tmp_path / "out") for j in jobs(exp)}
    policy = got["antifragile-later-current-resilient-direct", 2]["replay"]
    assert policy.endswith("--seed 2 --design antifragile-later-current-resilient-direct")
    assert got["antifragile-learning", 1]["replay"].endswith("--design antifragile-learning")
    memory = got["antifragile-memory", 2]
    assert memory["replay"] is None and "chain" in memory["replay_note"]
    assert "--seed 1 --design antifragile --knowledge NEW.sqlite; then" in memory["replay_note"]
    fleet = got["fleet-2", 1]
    assert fleet["replay"] is None and "afplan fleet" in fleet["replay_note"]
    assert "--agents 2 --knowledge NEW.sqlite" in fleet["replay_note"]
    assert "--run case-study/0/fleet-2/1" in fleet["replay_note"]


def test_traces_survive_a_kill_and_a_resume(tmp_path, env, isolated):
    """SIGKILL while the last episode plays; as if the kill had also come between a record
    and its trace's rename, and in the middle of another trace; the resume settles both and
    plays the rest: one whole trace per record, no temporary file."""
    exp = experiment(tmp_path / "kill.toml", world=False)
    out = tmp_path / "out"
    last = f"case-study/0/{DESIGNS[-1]}/{SEEDS[-1]}"
    held = {**env, FAULTS: json.dumps([{"id": last, "fault": "hold", "once": str(tmp_path / "held")}])}
    proc = start_batch(held, exp, "-o", out, "--traces", "--workers", 2)
    wait_for(lambda: (tmp_path / "held.pid").exists() and (out / "episodes.jsonl").exists()
             and len(records(out)) >= 3, 120, "three episodes recorded and the last one held")
    os.killpg(proc.pid, signal.SIGKILL)
    proc.communicate()
    before = records(out)
    assert len(before) == 3 and last not in {r["id"] for r in before}
    traces = out / "traces"
    renamed = out / before[0]["traces"][0]
    os.replace(renamed, traces / f".{renamed.name}.tmp")  # its record on disk, the rename not yet
    (traces / f".{last.replace('/', '__')}.jsonl.tmp").write_text('{"type": "run", "sce')  # cut mid-write

    run = batch(env, exp, "-o", out, "--traces", "--workers", 2, "--resume", timeout=300)
    assert run.returncode == 0, run.stderr
    rs = records(out)
    assert len(rs) == 4 and rs[:3] == before
    assert sorted(p.name for p in traces.iterdir()) == sorted(Path(r["traces"][0]).name for r in rs)
    for r in rs:
        events = read_trace(out / r["traces"][0])
        assert events[0]["type"] == "run" and events[-1]["type"] == "end" and events[0]["seed"] == r["seed"]
    assert_nothing_left(*isolated, ours=False)


def test_traces_travel_back_from_a_dask_cluster(tmp_path, env, isolated, monkeypatch):
    """On a LocalCluster whose workers run in directories of their own: the same traces,
    sent back with the records and written by the batch."""
    distributed = pytest.importorskip("distributed")
    import dask

    for k in ("TMPDIR", "PYTHONPATH"):  # the cluster's workers inherit this process's environment
        monkeypatch.setenv(k, env[k])
    with dask.config.set({"temporary-directory": str(tmp_path / "dask")}):
        cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                           local_directory=str(tmp_path / "dask"), host="127.0.0.1")
    try:
        exp = experiment(tmp_path / "dask.toml", designs=("antifragile",))
        out = tmp_path / "out"
        run = batch(env, exp, "-o", out, "--traces", "--scheduler", cluster.scheduler_address, timeout=300)
        assert run.returncode == 0, run.stderr
    finally:
        cluster.close()
    assert_replays(out, tmp_path, env)
    assert_nothing_left(*isolated)
