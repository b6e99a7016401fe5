"""The command line documents itself: ``-h``/``--help`` and ``--version`` work, every
command's help has an ``Example:``, and every example runs (exit 0) as written.

Examples run as real processes in a scratch directory that links to the repository's
``domains/`` and ``problems/``, so what they write (``out/...``) lands there; they are
started together, as the slowest (``afplan run``) dominates.
"""

from __future__ import annotations

import shlex
import subprocess
import sys
from concurrent.futures import Future, ThreadPoolExecutor
from pathlib import Path

import pytest
from click.testing import CliRunner

from antifragile_pddl import __version__
from antifragile_pddl.cli.main import main
from conftest import ROOT

COMMANDS = sorted(main.commands)


def _help(*args: str) -> str:
    result = CliRunner().invoke(main, [*args, "--help"], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    return result.output


def examples(help_text: str) -> list[str]:
    """The ``afplan ...`` lines of the help's Example(s) section."""
    lines = help_text.splitlines()
    starts = [i for i, ln in enumerate(lines) if ln.strip() in ("Example:", "Examples:")]
    out = []
    for i in starts:
        for ln in lines[i + 1:]:
            if ln.strip().startswith("afplan "):
                out.append(ln.strip())
            elif ln.strip() and not ln.startswith(" "):  # the next section (Options:)
                break
    return out


def test_group_help_lists_every_command():
    short = CliRunner().invoke(main, ["-h"], catch_exceptions=False)
    assert short.exit_code == 0 and short.output == _help()
    for command in COMMANDS:
        assert f"  {command} " in short.output
    assert "Exit codes: 0 success" in short.output


def test_version():
    done = subprocess.run([sys.executable, "-m", "antifragile_pddl.cli.main", "--version"],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0 and done.stdout == f"afplan, version {__version__}\n"


def test_no_command_is_a_usage_error():
    result = CliRunner().invoke(main, ["no-such-command"])
    assert result.exit_code == 2 and "No such command" in result.output


@pytest.mark.parametrize("command", COMMANDS)
def test_every_command_has_help_and_an_example(command):
    text = _help(command)
    short = CliRunner().invoke(main, [command, "-h"], catch_exceptions=False)
    assert short.exit_code == 0 and short.output == text
    assert text.startswith(f"Usage: main {command} ") or text.startswith(f"Usage: afplan {command} ")
    found = examples(text)
    assert found, f"'afplan {command} --help' has no Example"
    assert all(e.startswith(f"afplan {command} ") for e in found)


def _run_example(line: str, work: Path) -> subprocess.CompletedProcess:
    args = shlex.split(line)[1:]
    return subprocess.run([sys.executable, "-m", "antifragile_pddl.cli.main", *args], cwd=work,
                          capture_output=True, text=True, timeout=600)


# Commands whose examples read what another command's example writes, after it.
AFTER = {"report": "batch", "knowledge": "run"}


@pytest.fixture(scope="module")
def example_runs(tmp_path_factory) -> dict[str, Future]:
    work = tmp_path_factory.mktemp("examples")
    for folder in ("domains", "problems", "experiments"):
        (work / folder).symlink_to(ROOT / folder)
    pool = ThreadPoolExecutor(max_workers=len(COMMANDS) * 2)
    futures: dict[str, Future] = {}

    def run_after(line: str, first: list[Future]) -> subprocess.CompletedProcess:
        for f in first:
            f.result()
        return _run_example(line, work)

    for c in sorted(COMMANDS, key=lambda c: c in AFTER):
        first = [futures[e] for e in examples(_help(AFTER[c]))] if c in AFTER else []
        for line in examples(_help(c)):
            futures[line] = pool.submit(run_after, line, first)
    yield futures
    pool.shutdown(wait=True)


@pytest.mark.parametrize("command", COMMANDS)
def test_every_example_runs_as_written(command, example_runs):
    for line in examples(_help(command)):
        done = example_runs[line].result()
        assert done.returncode == 0, f"{line}\n{done.stderr[-2000:]}"
        assert "Traceback" not in done.stderr
