"""The game as a Gymnasium environment (antifragile_pddl/gym, docs/gym.md), on real scenarios:
Gymnasium's own checker, the spaces, the mask and unlocking, the reward, missions in turn,
and the product without Gymnasium installed."""

from __future__ import annotations

import subprocess
import sys

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from antifragile_pddl.gym import CASE_STUDY_ID, SCENARIO_ID, make_env
from antifragile_pddl.gym.env import GOAL_BONUS, INVALID_COST
from conftest import ROOT

CHAIN = ROOT / "tests/domains/chain"
DRONE = ROOT / "tests/domains/drone"


@pytest.fixture(scope="module")
def drone():
    return make_env(DRONE / "domain.pddl", DRONE / "scenario.toml")


@pytest.fixture(scope="module")
def chain():
    return make_env(CHAIN / "domain.pddl", CHAIN / "scenario.toml")


def test_the_registered_case_study_passes_gymnasiums_checker():
    env = gymnasium.make(CASE_STUDY_ID)
    check_env(env.unwrapped)
    obs, info = env.reset(seed=1)
    assert info["mission_name"].startswith("first goal sequence") and "(at c0_1)" in info["atoms"]
    assert info["visible"] == ["visible-move", "visible-turn"]
    env.close()


@pytest.mark.parametrize("folder", [CHAIN, DRONE], ids=lambda p: p.name)
def test_any_domain_and_scenario_passes_the_checker(folder):
    env = gymnasium.make(SCENARIO_ID, domain=str(folder / "domain.pddl"), scenario=str(folder / "scenario.toml"))
    check_env(env.unwrapped)


def usable(env, info) -> list[str]:
    return [env.action_text(i) for i in np.flatnonzero(info["action_mask"])]


def test_the_observation_is_what_the_monitor_senses_and_the_mask_what_the_agent_can_use(drone):
    obs, info = drone.reset(seed=1)
    assert obs.dtype == np.int8 and obs.shape == drone.observation_space.shape
    # a bit per atom it senses, then one per visibility predicate it holds
    assert int(obs.sum()) == len(info["atoms"]) + len(info["visible"])
    texts = usable(drone, info)
    assert "(deploy-stabiliser)" in texts and not any(t.startswith("(hover-climb") for t in texts)
    assert all(t.startswith(("(fly c0_0", "(deploy-stabiliser")) for t in texts)


def test_an_empowering_action_unlocks_the_hidden_ones(drone):
    obs, info = drone.reset(seed=1)
    before = set(info["visible"])
    deploy = usable(drone, info).index("(deploy-stabiliser)")
    obs2, reward, terminated, truncated, info = drone.step(int(np.flatnonzero(info["action_mask"])[deploy]))
    assert set(info["visible"]) - before == {"visible-hover-climb"} and info["valid"]
    assert reward == -info["cost"] and not terminated and not truncated
    # the sensors come with the action: what hover-climb mentions is sensed too
    assert obs2.sum() == len(info["atoms"]) + len(info["visible"]) > obs.sum() + 1
    assert any(t.startswith("(hover-climb c0_0") for t in usable(drone, info))


def test_an_action_outside_the_mask_does_nothing_and_costs(chain):
    obs, info = chain.reset(seed=1)
    hidden = next(i for i in range(chain.action_space.n) if not info["action_mask"][i])
    obs2, reward, terminated, truncated, info2 = chain.step(hidden)
    assert not info2["valid"] and reward == -INVALID_COST and info2["atoms"] == info["atoms"]
    assert (obs2 == obs).all() and not terminated


def walk_to_goal(env, info):
    """Walk on along the chain (the walk whose target is the next cell) until the mission ends."""
    total, strikes = 0.0, 0
    while True:
        walks = [i for i in np.flatnonzero(info["action_mask"]) if env.action_text(i).startswith("(walk")]
        i = max(walks, key=lambda i: env.action_text(i)) if walks else int(np.flatnonzero(info["action_mask"])[0])
        obs, reward, terminated, truncated, info = env.step(i)
        total += reward
        strikes += info["strike"] is not None
        if terminated or truncated:
            return info, total, strikes


def test_missions_follow_one_another_and_hazards_strike_as_seeded(chain):
    obs, info = chain.reset(seed=3)
    seen = []
    for n in (1, 2, 3):
        assert info["mission"] == n and info["game_seed"] == 3
        end, total, strikes = walk_to_goal(chain, info)
        assert total == pytest.approx(GOAL_BONUS - chain.cost)
        seen.append((chain.steps, strikes))
        assert end["last_mission"] == (n == 3)
        obs, info = chain.reset()
    assert info["mission"] == 1 and info["game_seed"] == 4  # a new game, seeded one more
    assert any(s for _, s in seen), "the slippery chain (probability 0.5) never struck in three missions"
    assert all(steps == 2 + 2 * s for steps, s in seen)  # each slip sends it home: two more walks
    obs, info = chain.reset(seed=3)
    again = []
    for n in (1, 2, 3):
        _, _, strikes = walk_to_goal(chain, info)
        again.append((chain.steps, strikes))
        obs, info = chain.reset()
    assert again == seen


def test_the_product_runs_without_gymnasium():
    code = ("import sys; sys.modules['gymnasium'] = None\n"
            "import antifragile_pddl.cli.main, antifragile_pddl.experiments.episode\n"
            "from antifragile_pddl.agent.designs import design\n"
            "assert design('q-learning').mechanisms.acts_by == 'q-learning'\n"
            "try:\n    import antifragile_pddl.gym\nexcept ImportError as e:\n    print(e)\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    assert "pip install 'antifragile-pddl[gym]'" in r.stdout
