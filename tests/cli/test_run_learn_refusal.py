"""``afplan run --hazards learn`` refuses a world with no hazards to learn from (it would play a
hazard-free game and learn nothing): exit 2, located at the domain file, nothing written."""

from __future__ import annotations

from conftest import ROOT, afplan

LAMP = "tests/cli/conditional/domain.pddl"  # plain PDDL: no ;@ (:hazard ...)
REFUSED = f"{LAMP}:1:1: declares no hazards: --hazards learn has nothing to learn from\n"


def test_learning_in_a_world_without_hazards_is_refused(tmp_path):
    trace = tmp_path / "out" / "trace.jsonl"
    for world in (["--problem", "tests/cli/conditional/problem.pddl"],
                  ["--scenario", "tests/cli/conditional/scenario.toml"]):
        done = afplan("run", LAMP, *world, "--hazards", "learn", "--trace", str(trace), cwd=ROOT)
        assert (done.returncode, done.stdout, done.stderr) == (2, "", REFUSED)
        assert not trace.exists() and not trace.parent.exists()


def test_the_same_world_plays_with_its_declared_hazards():
    done = afplan("run", LAMP, "--scenario", "tests/cli/conditional/scenario.toml", cwd=ROOT)
    assert done.returncode == 0, done.stderr
    assert "1/1 missions achieved" in done.stdout
