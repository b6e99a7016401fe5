"""Same scenario, same seed, same game -- under any hash seed, in any process (issue 20, item 6).

Python draws a new string hash seed for every process, so a tie broken by the iteration
order of a set (two routes of one cost, two groundings of a hazard) breaks one way in one
run and the other way in the next.  Each case is played with ``--seed 1`` in separate
processes under PYTHONHASHSEED 0 and 1 and with it unset (a fresh random seed each run, as
in a user's shell: three hash seeds); the traces, wall-clock keys
(``*_s``) aside, must be the same line for line.  The runs of every case go in parallel.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from concurrent.futures import Future, ThreadPoolExecutor
from functools import cache
from pathlib import Path

import pytest


from conftest import ROOT, read_trace, without_timings

HASH_SEEDS = ("0", "1", None)  # None: unset, a fresh random seed as in a user's shell
CASE_STUDY = ("robot", ("domains/robot/domain.pddl",))
LEARNING = ("robot --hazards learn", ("domains/robot/domain.pddl", "--hazards", "learn"))
# (drone left out: its game takes 15 s a run, and it has the gusty drone's shape)
TEST_DOMAINS = [(p.parent.name, (str(p.parent / "domain.pddl"), "--scenario", str(p)))
                for p in sorted((ROOT / "tests/domains").glob("*/scenario.toml")) if p.parent.name != "drone"]
ZOO = [(f"zoo/{p.parent.name}/{p.stem}", (str(p.parent / "domain.pddl"), "--scenario", str(p)))
       for p in sorted((ROOT / "tests/domains/zoo").glob("*/scenario*.toml"))]  # the user-written domains
CASES = dict([CASE_STUDY, LEARNING, *TEST_DOMAINS, *ZOO])
INPUT_ERROR = 2  # afplan's exit code for a scenario it refuses


def afplan_with_hash_seed(args: tuple[str, ...], hash_seed: str | None, timeout: float = 600):
    """``afplan`` as conftest's helper runs it, in a process of its own under ``hash_seed``."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONHASHSEED"}
    if hash_seed is not None:
        env["PYTHONHASHSEED"] = hash_seed
    return subprocess.run([sys.executable, "-m", "antifragile_pddl.cli.main", *args], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=timeout)


@cache
def _started(out: Path) -> dict[tuple[str, str | None], Future]:
    """Every case under every hash seed, started at once (the first test to ask waits least)."""
    pool = ThreadPoolExecutor(max_workers=max(2, os.cpu_count() or 2))
    runs = {}
    for name, args in CASES.items():
        for k, h in enumerate(HASH_SEEDS):
            trace = out / f"{name.replace(' ', '_').replace('/', '_')}-{k}.jsonl"
            runs[(name, h)] = pool.submit(_played, args, h, trace)
    pool.shutdown(wait=False)
    return runs


def _played(args: tuple[str, ...], hash_seed: str | None, trace: Path):
    r = afplan_with_hash_seed(("run", *args, "--seed", "1", "--trace", str(trace)), hash_seed)
    lines = [json.dumps(without_timings(e), sort_keys=True) for e in read_trace(trace)] if trace.exists() else []
    return r, lines


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    return _started(tmp_path_factory.mktemp("hash-seed"))


def _first_difference(a: list[str], b: list[str]) -> str:
    for i, (x, y) in enumerate(zip(a, b)):
        if x != y:
            return f"line {i + 1}:\n  {x}\n  {y}"
    return f"line {min(len(a), len(b)) + 1}: one trace ends there ({len(a)} and {len(b)} lines)"


@pytest.mark.parametrize("name", list(CASES))
def test_the_same_seed_plays_the_same_game_under_every_hash_seed(runs, name):
    played = {h: runs[(name, h)].result() for h in HASH_SEEDS}
    codes = {h: r.returncode for h, (r, _) in played.items()}
    if set(codes.values()) == {INPUT_ERROR}:
        pytest.skip(f"afplan run refuses {name}: {played['0'][0].stderr.strip()}")
    base, (first, lines) = "0", played["0"]
    assert first.returncode in (0, 1), first.stderr
    assert lines and json.loads(lines[-1])["type"] == "end"
    for h, (r, other) in played.items():
        seed = "unset" if h is None else h
        assert r.returncode == first.returncode, f"PYTHONHASHSEED={seed}: exit {r.returncode}\n{r.stderr}"
        assert other == lines, (f"{name}: PYTHONHASHSEED={base} and {seed} play different games, first at "
                                + _first_difference(lines, other))
