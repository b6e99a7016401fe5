"""The learner baseline: tabular Q-learning through the Gymnasium environment (docs/gym.md).

An agent that knows no PDDL: it sees the observation vector and the action mask, and is
rewarded minus each step's executed cost and ``GOAL_BONUS`` at a goal.  Its state is the
mission's number with the observation (the Q-table is a dict: only the states met are
kept).  It trains for ``games`` whole games of the scenario on the world (every mission in
turn, each game seeded from the recorded game's seed, never with it), acting
epsilon-greedily among the masked actions, epsilon falling linearly from ``EPSILON_START``
to ``EPSILON_END`` over the training games; then the recorded game -- seeded with the
episode's seed, traced as ``afplan run`` traces a game -- is played with learning frozen:
greedy, no update.  A tie between equal values goes to the lowest action index, and every
draw comes from a generator seeded from the episode's seed: the same seed, the same game.
"""

from __future__ import annotations

import random
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..agent.game import RunResult
from ..agent.room import MissionOutcome, RunOptions, RunSummary
from ..agent.trace import Trace
from ..authoring.scenario import Scenario
from .env import AfplanEnv

ALPHA = 0.5  # learning rate
GAMMA = 0.95  # discount
EPSILON_START, EPSILON_END = 1.0, 0.05


@dataclass(frozen=True)
class Settings:
    games: int  # training games on the world before the recorded one
    alpha: float = ALPHA
    gamma: float = GAMMA
    epsilon_start: float = EPSILON_START
    epsilon_end: float = EPSILON_END

    def epsilon(self, game: int) -> float:
        """Epsilon in training game ``game`` (0-based): linear from start to end."""
        if self.games <= 1:
            return self.epsilon_end
        return self.epsilon_start + (self.epsilon_end - self.epsilon_start) * game / (self.games - 1)


class QTable:
    """Q(s, a), 0 for a pair never updated (an optimistic start: every reward is a cost)."""

    def __init__(self, settings: Settings, rng: random.Random):
        self.settings, self.rng = settings, rng
        self.values: dict[tuple, dict[int, float]] = {}

    def best(self, key: tuple, mask: np.ndarray) -> tuple[int, float]:
        """The masked action of the highest value (the lowest index of equals) and its value."""
        row = self.values.get(key, {})
        best, value = -1, float("-inf")
        for a in np.flatnonzero(mask).tolist():  # ascending: a tie keeps the lowest index
            q = row.get(a, 0.0)
            if q > value:
                best, value = a, q
        return best, value

    def act(self, key: tuple, mask: np.ndarray, epsilon: float) -> int:
        allowed = np.flatnonzero(mask).tolist()
        if epsilon > 0 and self.rng.random() < epsilon:
            return allowed[self.rng.randrange(len(allowed))]
        return self.best(key, mask)[0]

    def update(self, key: tuple, a: int, reward: float, after: tuple, mask: np.ndarray, terminated: bool) -> None:
        ahead = 0.0 if terminated or not mask.any() else self.best(after, mask)[1]
        row = self.values.setdefault(key, {})
        q = row.get(a, 0.0)
        row[a] = q + self.settings.alpha * (reward + self.settings.gamma * ahead - q)


def state_key(obs: np.ndarray, info: dict) -> tuple:
    return info["mission"], obs.tobytes()


def play(env: AfplanEnv, table: QTable, seed: int, epsilon: float = 0.0, learn: bool = False) -> list[MissionOutcome]:
    """One whole game from ``reset(seed=seed)``, every mission in turn; its outcomes."""
    outcomes = []
    obs, info = env.reset(seed=seed)
    while True:
        key, done = state_key(obs, info), False
        why = ""
        while not done:
            mask = info["action_mask"]
            a = table.act(key, mask, epsilon)
            obs, reward, terminated, truncated, info = env.step(a)
            after = state_key(obs, info)
            if learn:
                table.update(key, a, reward, after, info["action_mask"], terminated)
            key, done = after, terminated or truncated
            why = info.get("truncated_by", "")
        outcomes.append(MissionOutcome(info["mission"], info["mission_name"], terminated, 1, env.steps, env.cost,
                                       env.hazards, "" if terminated else why))
        if info["last_mission"]:
            return outcomes
        obs, info = env.reset()


def training_seeds(seed: int, games: int) -> list[int]:
    """The training games' seeds: drawn from the recorded game's seed (a string seed hashes
    the same in every process), so no training game is the recorded one but by chance."""
    rng = random.Random(f"q-learning/{seed}/train")
    return [rng.randrange(2**31) for _ in range(games)]


def train(env: AfplanEnv, settings: Settings, seed: int) -> QTable:
    """A Q-table after ``settings.games`` training games on ``env``'s world."""
    table = QTable(settings, random.Random(f"q-learning/{seed}/explore"))
    for g, s in enumerate(training_seeds(seed, settings.games)):
        play(env, table, s, settings.epsilon(g), learn=True)
    return table


def run_q_game(scenario: Scenario, options: RunOptions, request=None, seed: int | None = None,
               trace_path: str | Path | None = None, listener=None, memos=None, **_) -> RunResult:
    """``run_game`` for the ``q-learning`` designs: train on the world, then play the recorded
    game with learning frozen (``request`` and ``memos`` are not used: it never plans)."""
    start = time.perf_counter()
    seed = scenario.seed if seed is None else seed
    settings = Settings(options.mechanisms.q_games)
    env = AfplanEnv(scenario)
    table = train(env, settings, seed)
    trained_s = time.perf_counter() - start
    trace = Trace(trace_path, listener)
    env.trace = trace
    src = scenario.authored.source
    trace.emit("run", scenario=scenario.path, domain=src.name if src is not None else None,
               problem=scenario.problem.loc.file if scenario.problem.loc else None, seed=seed,
               design=options.design.name, strategy=options.strategy.value,
               recommendation=str(options.recommendation), training={"games": settings.games, "states": len(table.values),
                                                     "learning": "frozen"}, training_s=round(trained_s, 3))
    try:
        outcomes = play(env, table, seed)
    finally:
        env.trace = None
    visible = env.visible_actions()
    trace.emit("end", achieved=sum(o.achieved for o in outcomes), missions=len(outcomes), visible=list(visible),
               elapsed_s=time.perf_counter() - start)
    trace.close()
    summary = RunSummary(tuple(outcomes), visible)
    return RunResult(summary, None, trace, time.perf_counter() - start, tuple(env.world.strikes))
