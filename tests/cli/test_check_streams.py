"""``afplan check`` keeps its streams apart: findings are diagnostics (stderr), --json is data (stdout)."""

from __future__ import annotations

import json

from conftest import afplan

BAD = "tests/malformed/decl-two-partitions.pddl"


def test_findings_go_to_stderr_and_nothing_to_stdout():
    r = afplan("check", BAD)
    assert r.returncode == 2
    assert r.stdout == ""
    findings = [line for line in r.stderr.splitlines() if ": error: " in line]
    assert findings and findings[0].startswith(f"{BAD}:")


def test_json_findings_are_the_only_thing_on_stdout():
    r = afplan("check", BAD, "--json")
    assert r.returncode == 2
    data = json.loads(r.stdout)  # the whole of stdout is one JSON document
    assert data and data[0]["severity"] == "error" and data[0]["file"].endswith("decl-two-partitions.pddl")
    assert "error" in r.stderr and "{" not in r.stderr  # the summary line only


def test_a_clean_domain_prints_its_summary_on_stderr():
    r = afplan("check", "domains/warehouse/domain.pddl", "problems/warehouse/p01.pddl")
    assert r.returncode == 0 and r.stdout == ""
    assert "0 errors, 0 warnings" in r.stderr
