"""Start-up: ``afplan --help`` and ``afplan check`` never import unified-planning (over a
second), and an episode on the default route does not need it at all."""

from __future__ import annotations

import subprocess
import sys

import pytest

from conftest import ROOT

DOMAIN = "domains/robot/domain.pddl"


def _imports(*args: str) -> tuple[subprocess.CompletedProcess, list[str]]:
    done = subprocess.run([sys.executable, "-X", "importtime", "-m", "antifragile_pddl.cli.main", *args],
                          cwd=ROOT, capture_output=True, text=True, timeout=300)
    return done, [ln for ln in done.stderr.splitlines() if ln.startswith("import time:")]


@pytest.mark.parametrize("args", [["--help"], ["check", DOMAIN], ["run", DOMAIN, "--json"]],
                         ids=["help", "check", "run"])
def test_no_unified_planning_import(args):
    done, imported = _imports(*args)
    assert done.returncode == 0, done.stderr[-2000:]
    assert imported, "no -X importtime output"
    assert not any("unified_planning" in ln or "up_fast_downward" in ln for ln in imported)


def test_the_control_a_fresh_unified_planning_route_does_import_it():
    # The check above can fail: the same measure sees the import where it happens.
    done = subprocess.run([sys.executable, "-X", "importtime", "-c",
                           "import antifragile_pddl.planning.unified as u; u.environment()"],
                          cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert any("unified_planning" in ln for ln in done.stderr.splitlines() if ln.startswith("import time:"))
