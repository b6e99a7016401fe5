"""Outputs are checked before any work, and a trace has one writer.

Every output option (plan --plan-file, run --trace and --figures, compile -o) that
cannot be written ends in exit 2 naming the option and the path, before any
planning; missing parent directories are created only when the output is
written, and a run that fails on its input leaves no file and no directory.  Two
runs given the same trace: the second is refused (exit 2), the first's file stays
valid JSON Lines; a killed run keeps every line it wrote.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import ROOT, afplan

WAREHOUSE = ("domains/warehouse/domain.pddl", "problems/warehouse/p01.pddl")
ROBOT = "domains/robot/domain.pddl"
UNREACHABLE = ROOT / "tests/scenarios/bad/unreachable-waypoint.toml"
FAST = ("--route", "driver", "--config", "lama-first")


def blocked(tmp_path: Path) -> Path:
    """A place no output can go: under a regular file."""
    f = tmp_path / "a-file"
    f.write_text("not a directory\n")
    return f / "sub"


def assert_refused(r: subprocess.CompletedProcess, option: str, path: Path) -> None:
    assert r.returncode == 2, r.stdout + r.stderr
    assert r.stderr.startswith(f"{path}: {option}: cannot write"), r.stderr
    assert "Traceback" not in r.stderr


def assert_json_lines(path: Path) -> list[dict]:
    text = path.read_text()
    assert text.endswith("\n") and "\n\n" not in text, repr(text[-200:])
    return [json.loads(line) for line in text.splitlines()]


# ---------------------------------------------------------------- checked before any work


def test_plan_file_that_cannot_be_written_is_refused_before_planning(tmp_path):
    target = blocked(tmp_path) / "p.plan"
    r = afplan("plan", *WAREHOUSE, "--hidden", "allow", "--plan-file", str(target))
    assert_refused(r, "--plan-file", target)
    assert "plan found" not in r.stderr and "no plan" not in r.stderr


def test_plan_file_in_missing_directories_creates_them(tmp_path):
    target = tmp_path / "new" / "deeper" / "p.plan"
    r = afplan("plan", *WAREHOUSE, "--hidden", "allow", "--plan-file", str(target))
    assert r.returncode == 0, r.stderr
    assert target.read_text().rstrip().splitlines()[-1].startswith("; cost = ")


def test_no_plan_leaves_no_directory(tmp_path):
    target = tmp_path / "new" / "p.plan"
    r = afplan("plan", *WAREHOUSE, "--plan-file", str(target))  # visible only: no plan
    assert r.returncode == 1, r.stderr
    assert not (tmp_path / "new").exists()


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only directories")
def test_plan_file_in_a_read_only_directory_is_refused(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        r = afplan("plan", *WAREHOUSE, "--plan-file", str(ro / "x" / "p.plan"))
        assert r.returncode == 2 and f"directory '{ro}' is not writable" in r.stderr, r.stderr
    finally:
        ro.chmod(0o755)


def test_compile_output_that_cannot_be_written_is_refused(tmp_path):
    target = blocked(tmp_path) / "out"
    r = afplan("compile", *WAREHOUSE, "-o", str(target))
    assert_refused(r, "-o/--output", target)


def test_compile_output_in_missing_directories(tmp_path):
    r = afplan("compile", *WAREHOUSE, "-o", str(tmp_path / "a" / "b"))
    assert r.returncode == 0, r.stderr
    assert sorted(p.name for p in (tmp_path / "a" / "b").iterdir()) == ["domain.pddl", "problem.pddl"]


def test_trace_that_cannot_be_written_is_refused_before_the_run(tmp_path):
    target = blocked(tmp_path) / "trace.jsonl"
    r = afplan("run", ROBOT, *FAST, "--trace", str(target))
    assert_refused(r, "--trace", target)
    assert r.stdout == ""  # the run never began


def test_figures_that_cannot_be_written_are_refused_before_the_run(tmp_path):
    target = blocked(tmp_path) / "figures"
    trace = tmp_path / "t" / "trace.jsonl"
    r = afplan("run", ROBOT, *FAST, "--trace", str(trace), "--figures", str(target))
    assert_refused(r, "--figures", target)
    assert r.stdout == "" and not (tmp_path / "t").exists()


def test_a_run_failing_on_input_leaves_no_trace_and_no_directory(tmp_path):
    # the waypoint check runs the planner after the trace is held: the hold is undone
    trace = tmp_path / "out" / "deep" / "trace.jsonl"
    r = afplan("run", ROBOT, *FAST, "--scenario", str(UNREACHABLE), "--trace", str(trace))
    assert r.returncode == 2, r.stderr
    assert "cannot be reached" in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "out").exists()


def test_a_run_failing_on_input_keeps_an_earlier_trace(tmp_path):
    trace = tmp_path / "trace.jsonl"
    trace.write_text('{"type": "run"}\n')
    r = afplan("run", ROBOT, *FAST, "--scenario", str(UNREACHABLE), "--trace", str(trace))
    assert r.returncode == 2, r.stderr
    assert trace.read_text() == '{"type": "run"}\n'


def test_trace_in_missing_directories_is_written(tmp_path):
    trace = tmp_path / "a" / "b" / "trace.jsonl"
    r = afplan("run", "domains/warehouse/domain.pddl", *FAST, "--trace", str(trace))
    assert r.returncode in (0, 1), r.stderr
    events = assert_json_lines(trace)
    assert events[0]["type"] == "run" and events[-1]["type"] == "end"


# ---------------------------------------------------------------- one writer per trace

HOLDER = """
import sys
from antifragile_pddl.agent.trace import Trace, hold
with hold(sys.argv[1]) as lock:
    t = Trace(lock)
    t.emit("run", seed=1)
    t.emit("mission", number=1)
    print("ready", flush=True)
    sys.stdin.readline()
    t.emit("end", exit=0)
    t.close()
"""


def holder(trace: Path) -> subprocess.Popen:
    p = subprocess.Popen([sys.executable, "-c", HOLDER, str(trace)], cwd=ROOT, text=True,
                         stdin=subprocess.PIPE, stdout=subprocess.PIPE)
    assert p.stdout.readline() == "ready\n"
    return p


def test_a_trace_in_use_is_refused_and_left_alone(tmp_path):
    trace = tmp_path / "trace.jsonl"
    first = holder(trace)
    try:
        r = afplan("run", ROBOT, *FAST, "--trace", str(trace))
        assert r.returncode == 2, r.stdout + r.stderr
        assert r.stderr.strip() == f"trace {trace} is in use by another afplan run"
        assert r.stdout == ""
    finally:
        first.communicate("go\n", timeout=30)
    assert first.returncode == 0
    assert [e["type"] for e in assert_json_lines(trace)] == ["run", "mission", "end"]


def test_a_killed_run_keeps_what_it_wrote_and_frees_the_trace(tmp_path):
    trace = tmp_path / "trace.jsonl"
    first = holder(trace)
    first.send_signal(signal.SIGKILL)
    first.wait(timeout=30)
    assert [e["type"] for e in assert_json_lines(trace)] == ["run", "mission"]
    second = holder(trace)  # the lock died with the process
    second.communicate("go\n", timeout=30)
    assert [e["type"] for e in assert_json_lines(trace)] == ["run", "mission", "end"]


def test_two_runs_on_one_trace_the_second_is_refused(tmp_path):
    trace = tmp_path / "trace.jsonl"
    cmd = [sys.executable, "-m", "antifragile_pddl.cli.main", "run", ROBOT, *FAST, "--trace", str(trace)]
    first = subprocess.Popen(cmd, cwd=ROOT, text=True, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 60
        while not trace.exists() and first.poll() is None and time.monotonic() < deadline:
            time.sleep(0.02)
        assert trace.exists(), "the first run never took the trace"
        second = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=600)
    finally:
        out, err = first.communicate(timeout=600)
    assert second.returncode == 2, second.stdout + second.stderr
    assert second.stderr.strip() == f"trace {trace} is in use by another afplan run"
    assert first.returncode != 2, err
    events = assert_json_lines(trace)
    assert events[0]["type"] == "run" and events[-1]["type"] in ("end", "stopped")


@pytest.mark.skipif(not Path("/proc/self").is_dir(), reason="needs Linux's /proc")
@pytest.mark.parametrize("command", ["plan", "run", "compile"])
def test_outputs_on_a_file_system_that_takes_no_files_are_refused_before_any_work(command, tmp_path):
    """Permission bits say nothing to root; /proc refuses new files to everyone."""
    target = "/proc/afplan-nowhere"
    args = {"plan": ["plan", *WAREHOUSE, "--plan-file", f"{target}/plan.txt"],
            "run": ["run", ROBOT, *FAST, "--figures", target],
            "compile": ["compile", *WAREHOUSE, "-o", target]}[command]
    r = afplan(*args)
    assert r.returncode == 2 and "cannot write" in r.stderr and "Traceback" not in r.stderr, r.stderr
    assert r.stdout == ""  # nothing ran


def test_an_output_that_is_a_pipe_is_written_to_not_replaced(tmp_path):
    """`-o /dev/null` once turned /dev/null into a regular file (the rename of a whole-or-
    nothing write); a pipe shows the same without touching the machine's devices."""
    import threading

    fifo = tmp_path / "out.fifo"
    os.mkfifo(fifo)
    got: list[str] = []
    reader = threading.Thread(target=lambda: got.append(fifo.read_text()))
    reader.start()
    r = afplan("plan", *WAREHOUSE, "--hidden", "allow", "--plan-file", str(fifo))
    if not got:
        with open(fifo, "w"):  # nothing opened the pipe: let the reader go
            pass
    reader.join(timeout=60)
    assert r.returncode == 0, r.stderr
    assert fifo.is_fifo() and got and got[0].startswith("(")
