"""The same seed gives the same episode, in any process: the case study played through the
Gymnasium environment by a seeded random learner in two processes under different
PYTHONHASHSEEDs (a tie broken by a set's hash order would differ between them)."""

from __future__ import annotations

import os
import subprocess
import sys

from conftest import ROOT

PLAY = """
import json, numpy as np
from antifragile_pddl.gym import case_study
env, rng = case_study(), np.random.default_rng(0)
obs, info = env.reset(seed=4)
for _ in range(700):
    a = int(rng.choice(np.flatnonzero(info["action_mask"])))
    obs, reward, terminated, truncated, info = env.step(a)
    print(json.dumps([env.action_text(a), reward, terminated, truncated, "".join(map(str, obs)), info["atoms"],
                      info["strike"], info["mission"]]))
    if terminated or truncated:
        obs, info = env.reset()
"""


def test_the_same_seed_gives_the_same_episode_under_any_hash_seed():
    runs = []
    for hash_seed in ("0", "1"):
        env = {**os.environ, "PYTHONHASHSEED": hash_seed}
        runs.append(subprocess.Popen([sys.executable, "-c", PLAY], cwd=ROOT, env=env, stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, text=True))
    (first, err1), (second, err2) = (p.communicate(timeout=120) for p in runs)
    assert runs[0].returncode == 0 and runs[1].returncode == 0, err1 + err2
    lines = first.splitlines()
    assert len(lines) == 700 and first == second
    assert sum('"hazard"' in line for line in lines) >= 3, "no hazard struck: nothing was drawn to compare"
