"""``afplan batch`` on local worker processes: the same records with 1 and 2 workers, a kill
and --resume, refused directories, a worker killed mid-episode, an episode that fails, --limit;
nothing left behind by any of them."""

from __future__ import annotations

import io
import json
import os
import re
import signal
import time
from pathlib import Path

import pytest
from batch_support import env, reference  # noqa: F401  (fixtures)
from batch_support import (CASE_STUDY, FAULTS, batch, by_id, job_ids, records, snapshot, start_batch, wait_for,
                           write_experiment)
from leftovers import assert_nothing_left, cmdline, marked

from antifragile_pddl.errors import InputError
from antifragile_pddl.experiments import results_dir as results_module
from antifragile_pddl.experiments.runner import Progress

SEEDS = (1, 2, 3)
RATE = re.compile(r"afplan batch: (\d+) ok, (\d+) failed in ([\d.]+) s \(([\d.]+) episodes/s\)")


def _ok(run) -> re.Match:
    assert run.returncode == 0, run.stderr
    summary = RATE.search(run.stdout)
    assert summary, run.stdout
    return summary


def _gone(group: int, mark: str) -> None:
    """Every process of the killed batch's group gone (orphaned workers are reaped by init)."""
    def empty():
        try:
            os.killpg(group, 0)
        except ProcessLookupError:
            return not marked(mark)
        return False

    wait_for(empty, 10, "the killed batch's processes to go")


@pytest.mark.parametrize("workers", [1, 2])
def test_workers_give_the_reference_records(tmp_path, env, isolated, reference, workers):
    exp = write_experiment(tmp_path / "tiny.toml", SEEDS)
    out = tmp_path / "out"
    run = batch(env, exp, "-o", out, "--workers", workers)
    summary = _ok(run)
    assert summary.group(1, 2) == ("6", "0")
    print(f"\n{workers} worker(s): {summary.group(4)} episodes/s over {summary.group(3)} s, startup included")
    got = by_id(records(out))
    assert sorted(got) == sorted(job_ids(SEEDS))
    assert got == {k: reference[k] for k in got}
    assert all(r["status"] == "ok" for r in got.values())
    assert len({r["worker"] for r in records(out)}) == workers  # each worker played some
    assert (out / "experiment.toml").read_text() == exp.read_text()
    meta = json.loads((out / "meta.json").read_text())
    assert meta["afplan"] and "tqdm" in meta["dependencies"] and meta["machine"]["cores"] >= 1
    assert meta["start"] and meta["end"] and meta["runs"][-1]["workers"] == workers
    assert not any(p.name.startswith(".") for p in out.iterdir()), "a temporary file left in DIR"
    assert_nothing_left(*isolated, ours=False)


def test_sigkill_then_resume(tmp_path, env, isolated, reference):
    seeds = range(1, 9)
    exp = write_experiment(tmp_path / "kill.toml", seeds)
    out = tmp_path / "out"
    # The last episode holds its worker until the kill (once: the resume plays it), so the
    # kill always comes while the batch is unfinished, however fast the other episodes are.
    last = job_ids(seeds)[-1]
    held = {**env, FAULTS: json.dumps([{"id": last, "fault": "hold", "once": str(tmp_path / "held")}])}
    proc = start_batch(held, exp, "-o", out, "--workers", 2)

    def warm():  # both workers past their first episode (their translation done)
        try:
            rs = [json.loads(x) for x in (out / "episodes.jsonl").read_text().splitlines()]
        except (FileNotFoundError, ValueError):
            return False
        return len(rs) >= 4 and len({r["worker"] for r in rs}) == 2

    wait_for(warm, 60, "four episodes from both workers")
    os.killpg(proc.pid, signal.SIGKILL)
    proc.communicate()
    _gone(proc.pid, isolated[0])
    before = records(out)
    assert 4 <= len(before) < 16, "the kill came too late to interrupt anything"
    with open(out / "episodes.jsonl", "a") as f:  # as a kill in the middle of a write leaves it
        f.write('{"id": "case-study/0/plan-once/8", "fami')
    assert_nothing_left(*isolated, ours=False)

    again = batch(env, exp, "-o", out, "--workers", 2)
    assert again.returncode == 2 and "--resume" in again.stderr
    run = batch(env, exp, "-o", out, "--workers", 2, "--resume")
    summary = _ok(run)
    assert int(summary.group(1)) == 16 - len(before)
    got = by_id(records(out))  # no torn line, no id twice
    assert sorted(got) == sorted(job_ids(seeds))
    assert got == reference
    assert records(out)[:len(before)] == before  # what was recorded stays as it was
    meta = json.loads((out / "meta.json").read_text())
    assert [r["resume"] for r in meta["runs"]] == [False, True]
    assert meta["runs"][0]["end"] is None and meta["runs"][1]["end"]  # the killed run never ended
    assert_nothing_left(*isolated, ours=False)


def test_ctrl_c_stops_cleanly_and_resume_continues(tmp_path, env, isolated, reference):
    seeds = range(1, 9)
    exp = write_experiment(tmp_path / "int.toml", seeds)
    out = tmp_path / "out"
    proc = start_batch(env, exp, "-o", out, "--workers", 2)
    wait_for(lambda: (out / "episodes.jsonl").exists() and len(records(out)) >= 3, 60, "three episodes")
    os.killpg(proc.pid, signal.SIGINT)  # what a terminal sends the foreground group
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130, err
    assert "interrupted" in err and "--resume" in err
    done = records(out)
    assert len(done) < 16
    assert json.loads((out / "meta.json").read_text())["runs"][-1]["interrupted"] is True
    assert_nothing_left(*isolated, ours=False)
    _ok(batch(env, exp, "-o", out, "--resume"))
    assert by_id(records(out)) == reference
    assert_nothing_left(*isolated, ours=False)


def test_refused_directories_are_left_untouched_and_limit(tmp_path, env, isolated):
    exp = write_experiment(tmp_path / "tiny.toml", SEEDS)
    out = tmp_path / "out"
    summary = _ok(batch(env, exp, "-o", out, "--limit", 2))
    assert summary.group(1, 2) == ("2", "0")
    assert sorted(r["id"] for r in records(out)) == sorted(job_ids(SEEDS)[:2])  # the first two, in jobs() order
    before = snapshot(out)

    other = write_experiment(tmp_path / "other.toml", (1, 2, 3, 4))
    run = batch(env, other, "-o", out, "--resume")
    assert run.returncode == 2
    assert f"{out / 'experiment.toml'}:1:1: " in run.stderr and "another experiment" in run.stderr
    assert snapshot(out) == before

    run = batch(env, exp, "-o", out)
    assert run.returncode == 2 and "already holds 2 episodes" in run.stderr and "--resume" in run.stderr
    assert snapshot(out) == before

    run = batch(env, exp, "-o", out, "--workers", 1, "--scheduler", "tcp://127.0.0.1:1")
    assert run.returncode == 2 and "exclude each other" in run.stderr
    bad = tmp_path / "bad.toml"
    bad.write_text(exp.read_text().replace('"plan-once"', '"plan-twice"'))
    fresh = tmp_path / "fresh"
    run = batch(env, bad, "-o", fresh)
    assert run.returncode == 2 and f"{bad}:" in run.stderr and not fresh.exists()
    assert snapshot(out) == before

    summary = _ok(batch(env, exp, "-o", out, "--resume", "--limit", 3, "--workers", 1))
    assert summary.group(1, 2) == ("1", "0")  # exactly the one of the first three not recorded
    assert sorted(r["id"] for r in records(out)) == sorted(job_ids(SEEDS)[:3])
    assert_nothing_left(*isolated, ours=False)


def test_a_worker_killed_mid_episode_is_retried_once(tmp_path, env, isolated, reference):
    """One episode's worker is SIGKILLed by the test while it plays it: played again, ok.
    Another kills its worker on every try: recorded failed after the retry, the batch goes on."""
    exp = write_experiment(tmp_path / "tiny.toml", SEEDS)
    out = tmp_path / "out"
    held, doomed = job_ids(SEEDS)[1], job_ids(SEEDS)[4]
    marker = tmp_path / "held"
    env = {**env, FAULTS: json.dumps([{"id": held, "fault": "hold", "once": str(marker)},
                                      {"id": doomed, "fault": "die", "once": None}])}
    proc = start_batch(env, exp, "-o", out, "--workers", 2)
    pid = int(wait_for(lambda: Path(f"{marker}.pid").exists() and Path(f"{marker}.pid").read_text(), 60,
                       "the held episode to start"))
    os.kill(pid, signal.SIGKILL)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 1, stderr  # the doomed episode failed
    assert f"{held}: its worker process died (killed by SIGKILL); trying it once more" in stderr
    got = by_id(records(out))
    assert sorted(got) == sorted(job_ids(SEEDS))
    assert got[held] == reference[held]
    failed = got.pop(doomed)
    assert failed["status"] == "failed" and failed["missions"] == []
    assert failed["error"] == "its worker process died (killed by SIGKILL), on each of 2 tries"
    assert got == {k: reference[k] for k in got}
    assert RATE.search(stdout).group(1, 2) == ("5", "1")
    assert_nothing_left(*isolated, ours=False)


def test_an_episode_that_fails_is_recorded_and_the_batch_goes_on(tmp_path, env, isolated, reference):
    broken = tmp_path / "unreachable.toml"  # a waypoint on a shelf: refused once the game starts
    broken.write_text(CASE_STUDY.read_text()
                      .replace('problem = "warehouse.pddl"', f'problem = "{CASE_STUDY.parent / "warehouse.pddl"}"')
                      .replace('domain = "../../domains/robot/domain.pddl"',
                               f'domain = "{CASE_STUDY.parents[2] / "domains/robot/domain.pddl"}"')
                      .replace('state = ["(at c4_0)"', 'state = ["(at c1_2)"'))
    exp = write_experiment(tmp_path / "mixed.toml", (1, 2), families=(("case-study", CASE_STUDY),
                                                                     ("broken", broken)))
    out = tmp_path / "out"
    run = batch(env, exp, "-o", out, "--workers", 2)
    assert run.returncode == 1, run.stderr
    assert RATE.search(run.stdout).group(1, 2) == ("4", "4")
    got = by_id(records(out))
    for i in job_ids((1, 2), family="broken"):
        assert got[i]["status"] == "failed" and got[i]["missions"] == []
        assert "waypoint 'east bay' cannot be reached" in got[i]["error"] and f"{broken}:" in got[i]["error"]
    ok = {k: v for k, v in got.items() if k.startswith("case-study/")}
    assert len(ok) == 4 and ok == {k: reference[k] for k in ok}
    assert_nothing_left(*isolated, ours=False)


# -- the parts, in this process ---------------------------------------------------------------

def test_a_torn_last_line_is_left_out_and_cut_off(tmp_path):
    d = tmp_path / "out"
    d.mkdir()
    (d / "experiment.toml").write_text("x = 1\n")
    (d / "episodes.jsonl").write_text('{"id": "a", "status": "ok"}\n{"id": "b", "sta')
    assert [r["id"] for r in results_module.read_records(d / "episodes.jsonl").records] == ["a"]
    with results_module.open_results(d, "x = 1\n", resume=True) as r:
        assert r.recorded() == {"a"}
        r.append({"id": "b", "status": "ok"})
    assert (d / "episodes.jsonl").read_text() == '{"id": "a", "status": "ok"}\n{"id":"b","status":"ok"}\n'
    (d / "episodes.jsonl").write_text('{"id": "a"}\nnot a record\n{"id": "b"}\n')
    with pytest.raises(InputError) as e:
        results_module.read_records(d / "episodes.jsonl")
    assert str(e.value).startswith(f"{d / 'episodes.jsonl'}:2:1: ")


def test_a_second_batch_into_the_same_directory_is_refused(tmp_path):
    with results_module.open_results(tmp_path / "out", "x = 1\n", resume=False):
        with pytest.raises(InputError, match="another afplan batch is writing"):
            results_module.open_results(tmp_path / "out", "x = 1\n", resume=True)


def test_progress_a_bar_on_a_terminal_a_line_a_minute_elsewhere(monkeypatch):
    stream = io.StringIO()
    p = Progress(3, stream=stream, tty=False, every_s=60)
    p.update(False)
    assert stream.getvalue() == ""  # not a minute yet
    monkeypatch.setattr(p, "last", time.monotonic() - 61)
    p.update(True)
    assert re.fullmatch(r"afplan: 2/3 episodes, 1 failed, [\d.]+ episodes/s, ETA \d+:\d\d\n", stream.getvalue())
    p.close()
    tty = io.StringIO()
    bar = Progress(3, stream=tty, tty=True)
    bar.update(False)
    bar.update(True)
    bar.close()
    shown = tty.getvalue()
    assert "2/3" in shown and "1 failed" in shown and "episode/s" in shown or "s/episode" in shown


def test_a_batch_killed_alone_takes_its_workers_and_their_planners_with_it(tmp_path, env, isolated):
    """SIGKILL the batch process only, while a worker's planner (Fast Downward's translator)
    runs: the workers get their parent death signal, unwind, and stop their planners."""
    exp = write_experiment(tmp_path / "tiny.toml", SEEDS)
    proc = start_batch(env, exp, "-o", tmp_path / "out", "--workers", 2)

    def translating():
        return [p for p in marked(isolated[0]) if b"--translate" in cmdline(p)]

    wait_for(translating, 60, "a worker's translator to run")
    proc.kill()
    proc.communicate()
    wait_for(lambda: not marked(isolated[0]), 15, "the workers and their planners to go")
    assert_nothing_left(*isolated, ours=False)
