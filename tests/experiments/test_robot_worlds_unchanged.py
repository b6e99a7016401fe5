"""The robot worlds are what they were: the same parameters and seed give the files written
before the world sampler (``world_sampler.py``) took over the graph drawing, byte for byte,
so that earlier experiments -- the README's figures among them -- play the same worlds.

The golden files in tests/experiments/golden/ were written by ``worlds.generate`` before
that change; regenerating them would hide the very change this test is for."""

from __future__ import annotations

from pathlib import Path

import pytest

from antifragile_pddl.experiments.spec import WorldParams
from antifragile_pddl.experiments.worlds import generate

ROOT = Path(__file__).resolve().parents[2]
GOLDEN = Path(__file__).resolve().parent / "golden"
ROBOT = ROOT / "domains/robot/domain.pddl"

CASES = {
    "robot-7x6": (WorldParams(width=7, height=6, blocked=0.2, oil=2, ice=1, sand=1, active_from=2, missions=4,
                              hazard_probability=0.75), 42),
    "robot-5x5": (WorldParams(width=5, height=5, missions=3), 8),  # tests/experiments/small.toml's second world
    "robot-6x6": (WorldParams(width=6, height=6, blocked=0.15, oil=2, ice=1, missions=5), 1000),  # antifragility.toml
    "robot-8x8": (WorldParams(width=8, height=8, blocked=0.2, oil=3, ice=1, sand=1, active_from=2, missions=5,
                              hazard_probability=0.5, max_hazards=6), 2003),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_a_robot_world_is_byte_identical_to_the_one_written_before(tmp_path, name):
    params, seed = CASES[name]
    written = generate(params, seed, ROBOT, tmp_path)
    for suffix in (".toml", ".pddl"):
        golden = GOLDEN / name / f"world-{seed}{suffix}"
        assert written.with_suffix(suffix).read_bytes() == golden.read_bytes(), (name, suffix)
