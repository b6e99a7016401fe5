"""The malformed corpus in tests/malformed/: every file gets its ``file:line:col: message``
(tests/malformed/EXPECTED.txt), exit 2, no traceback, and nothing written, from
``afplan compile``, ``afplan plan`` and ``afplan check`` alike.

The whole corpus runs through the command in-process (click's runner, exceptions not
caught, so a traceback fails the test); one file of each kind also runs as a real
process, which is what a user sees.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from antifragile_pddl.cli.main import main
from conftest import ROOT

CORPUS = ROOT / "tests" / "malformed"
GOOD_DOMAIN, GOOD_PROBLEM = "good-domain.pddl", "good-problem.pddl"


LOCATED = re.compile(r"^([^:\s]+\.pddl):(\d+):(\d+): (.+)$")


def _expected() -> dict[str, str]:
    out = {}
    for line in (CORPUS / "EXPECTED.txt").read_text().splitlines():
        if line.strip() and not line.startswith("#"):
            match = LOCATED.match(line)
            assert match, f"EXPECTED.txt: not 'file:line:col: message': {line}"
            out[match.group(1)] = line
    return out


EXPECTED = _expected()


def _files(name: str) -> tuple[str, str]:
    return (GOOD_DOMAIN, name) if name.startswith("problem-") else (name, GOOD_PROBLEM)


def _start(*args: str, cwd: Path = CORPUS) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "antifragile_pddl.cli.main", *args], cwd=cwd,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def test_the_corpus_is_complete():
    files = {p.name for p in CORPUS.glob("*.pddl")} - {GOOD_DOMAIN, GOOD_PROBLEM}
    assert files == set(EXPECTED), "every malformed file has exactly one expected message"
    kinds = {name.split("-", 1)[0] for name in files}
    assert kinds == {"domain", "problem", "decl"} and len(files) >= 20


def test_the_good_files_are_good():
    done = subprocess.run([sys.executable, "-m", "antifragile_pddl.cli.main", "check", "--strict",
                           GOOD_DOMAIN, GOOD_PROBLEM], cwd=CORPUS, capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr


def _commands(domain: str, problem: str, tmp_path: Path) -> dict[str, list[str]]:
    return {"compile": ["compile", domain, problem, "-o", str(tmp_path / "compiled")],
            "plan": ["plan", domain, problem, "--plan-file", str(tmp_path / "plan.txt")],
            "check": ["check", domain, problem]}


def _check_answer(name: str, command: str, code: int, out: str, err: str) -> None:
    file, line, col, message = LOCATED.match(EXPECTED[name]).groups()
    assert code == 2, f"{command}: {err}"
    assert "Traceback" not in err and "internal error" not in err, f"{command}: {err}"
    if command == "check":  # findings are diagnostics: stderr, as FILE:LINE:COL: SEVERITY: MESSAGE
        assert f"{file}:{line}:{col}: error: {message}" in err.splitlines(), err
        assert out == ""
    else:
        assert err.splitlines()[0] == EXPECTED[name], f"{command}: {err}"
        assert out == ""


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_a_malformed_file_is_named_with_line_and_column(name, tmp_path, monkeypatch):
    monkeypatch.chdir(CORPUS)
    runner = CliRunner()
    for command, args in _commands(*_files(name), tmp_path).items():
        result = runner.invoke(main, args, catch_exceptions=False)
        _check_answer(name, command, result.exit_code, result.stdout, result.stderr)
    assert not (tmp_path / "compiled").exists() and not (tmp_path / "plan.txt").exists()


@pytest.mark.parametrize("name", ["domain-unknown-predicate.pddl", "problem-unknown-object.pddl",
                                  "decl-two-partitions.pddl"])
def test_a_real_process_says_the_same(name, tmp_path):
    runs = {c: _start(*args) for c, args in _commands(*_files(name), tmp_path).items()}
    for command, proc in runs.items():
        out, err = proc.communicate(timeout=120)
        _check_answer(name, command, proc.returncode, out, err)
    assert not (tmp_path / "compiled").exists() and not (tmp_path / "plan.txt").exists()


def test_missing_and_unreadable_inputs(tmp_path):
    missing = _start("compile", "no-such-domain.pddl", GOOD_PROBLEM, "-o", str(tmp_path / "o"))
    folder = _start("plan", ".", GOOD_PROBLEM)
    _, err = missing.communicate(timeout=60)
    assert missing.returncode == 2 and err.startswith("no-such-domain.pddl: no such file"), err
    _, err = folder.communicate(timeout=60)
    assert folder.returncode == 2 and "Traceback" not in err, err
    assert not (tmp_path / "o").exists()
