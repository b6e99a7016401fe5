"""``AfplanEnv``: a scenario's game as a Gymnasium environment (docs/gym.md).

An episode is one mission.  ``reset(seed=s)`` starts a new game -- the world the scenario
describes, its hazards drawn by ``environment.Environment`` seeded with ``s``, as ``afplan
run --seed s`` plays it -- at its first mission; ``reset()`` without a seed goes on to the
next mission from where the last one ended (unless it names a start), and after the last
mission starts a new game seeded one more than the last (the first game: the scenario's seed).

A step is one ground action, carried out in the true world by the same ``Environment`` the
agent plays: a triggered hazard strikes instead of it, an unrestricted one after it, as in
``afplan run``.  The agent observes what its Monitor senses with its visible actions and
knows its visibility; an empowering action makes its hidden actions visible (and a hazard
may set or clear visibility), as the Executor has it (``agent/executor.py``).  An action
outside ``info["action_mask"]`` -- hidden, or not applicable in the world -- is not carried
out: the world stands still and the step costs ``invalid_cost``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces

from ..agent.policy_solvers import start_visibility
from ..agent.trace import Trace, atoms, formula_text
from ..authoring.declarations import Partition
from ..authoring.scenario import Scenario
from ..environment import Environment, Strike
from .spaces import GroundSpaces, atom_texts

GOAL_BONUS = 100.0  # the reward of reaching a mission's goal, on top of minus the step's cost
INVALID_COST = 1.0  # what an action outside the mask costs (it does nothing)
MAX_STEPS = 200  # steps of one mission before it is truncated


class AfplanEnv(gymnasium.Env):
    """One scenario as a Gymnasium environment (see the module docstring)."""

    metadata = {"render_modes": []}

    def __init__(self, scenario: Scenario, max_steps: int = MAX_STEPS, goal_bonus: float = GOAL_BONUS,
                 invalid_cost: float = INVALID_COST, trace: Trace | None = None):
        self.scenario = scenario
        self.max_steps, self.goal_bonus, self.invalid_cost = max_steps, goal_bonus, invalid_cost
        self.ground = GroundSpaces.of(scenario)
        self.observation_space = spaces.MultiBinary(self.ground.size)
        self.action_space = spaces.Discrete(len(self.ground.steps))
        self.trace = trace  # when given, the game's events as ``afplan run --trace`` writes them
        self.world: Environment | None = None
        self.game_seed: int | None = None
        self._missions = iter(())
        self.mission_number, self.mission = 0, None
        self.visible: frozenset[str] = frozenset()
        self.steps = self.hazards = 0
        self.cost = 0.0
        self._mask = np.zeros(len(self.ground.steps), dtype=np.int8)

    # ---------------------------------------------------------------- episodes

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        if seed is not None or self.world is None or not self._next_mission():
            self._new_game(seed)
        self.steps = self.hazards = 0
        self.cost = 0.0
        if self.trace is not None:
            self.trace.emit("mission", number=self.mission_number, name=self.mission.name, attempt=1,
                            goal=formula_text(self.mission.goal), start=self._fluents(),
                            visible=list(self.visible_actions()))
        return self._observation(), self._info(None)

    def _new_game(self, seed: int | None) -> None:
        if seed is None:
            seed = self.scenario.seed if self.game_seed is None else self.game_seed + 1
        self.game_seed = seed
        self.world = Environment(self.scenario, seed)
        self.visible = start_visibility(self.scenario.authored, self.scenario, False)
        self._missions = self.world.missions()
        if not self._next_mission():
            raise ValueError(f"{self.scenario.path}: the scenario has no mission")

    def _next_mission(self) -> bool:
        nxt = next(self._missions, None)
        if nxt is None:
            return False
        self.mission_number, self.mission = nxt
        return True

    @property
    def last_mission(self) -> bool:
        """Is the current mission the game's last (the next ``reset()`` starts a new game)?"""
        return self.mission_number == len(self.scenario.missions)

    # ---------------------------------------------------------------- steps

    def step(self, action):
        assert self.world is not None, "call reset() before step()"
        i = int(action)
        mask = self._mask
        strike, valid = None, bool(0 <= i < len(mask) and mask[i])
        if valid:
            step = self.ground.steps[i]
            strike = self.world.execute(step)
            cost = self.world.step_cost
            self._visibility_after(step, strike)
            self._traced_step(step, strike)
        else:
            cost = self.invalid_cost
        self.steps += 1
        self.cost += cost
        self.hazards += strike is not None
        terminated = self.world.achieved(self.mission.goal)
        reward = -cost + (self.goal_bonus if terminated else 0.0)
        info = self._info(strike, cost, valid)
        truncated, why = False, None
        if not terminated:
            why = self._truncation(info["action_mask"])
            truncated = why is not None
        if why is not None:
            info["truncated_by"] = why
        self._traced_end(terminated, why)
        return self._observation(), float(reward), bool(terminated), truncated, info

    def _truncation(self, mask: np.ndarray) -> str | None:
        """Why the mission stops short of its goal, if it does: as a game fails it."""
        if self.hazards > self.scenario.max_hazards:
            return (f"{self.hazards} hazards in one mission (max_hazards = {self.scenario.max_hazards}): "
                    "external support needed")
        if not mask.any():
            return "a dead end: no action the agent can use applies"
        if self.steps >= self.max_steps:
            return f"{self.max_steps} steps in one mission without reaching the goal"
        return None

    def _visibility_after(self, step, strike: Strike | None) -> None:
        """What an empowering step made visible, and what a hazard set or cleared (the
        Executor's rule: a triggered hazard that struck instead of the step unlocks nothing)."""
        changes = []
        if strike is None or strike.trigger is None:
            changes += [(p, True, "empowering", f"executed {step}")
                        for p in self.scenario.authored.made_visible_by(step.action)]
        if strike is not None:
            changes += [(p, on, "hazard", f"{strike.hazard} struck") for p, on in strike.visibility]
        for pred, on, cause, reason in changes:
            if (pred in self.visible) == on:
                continue
            self.visible = self.visible | {pred} if on else self.visible - {pred}
            if self.trace is not None:
                self.trace.emit("visibility", mission=self.mission_number, predicate=pred, on=on,
                                cause=cause, reason=reason, visible=list(self.visible_actions()))

    # ---------------------------------------------------------------- what the agent gets

    def visible_actions(self) -> tuple[str, ...]:
        roles = self.scenario.authored.roles
        return tuple(r.action for r in roles
                     if r.visibility in self.visible and r.partition is not Partition.EMPOWERING)

    def _observed(self):
        return self.ground.observed(self.world.state, self.visible_actions())

    def _observation(self) -> np.ndarray:
        return self.ground.vector(self._observed(), self.visible)

    def _info(self, strike: Strike | None, cost: float = 0.0, valid: bool = True) -> dict[str, Any]:
        self._mask = self.ground.mask(self.world.state, self.visible)  # the next step's too
        return {"atoms": atom_texts(self._observed()), "visible": sorted(self.visible),
                "action_mask": self._mask.copy(),
                "mission": self.mission_number, "mission_name": self.mission.name,
                "goal": formula_text(self.mission.goal), "game_seed": self.game_seed,
                "last_mission": self.last_mission, "cost": cost, "valid": valid,
                "strike": None if strike is None else {"hazard": strike.hazard, "binding": dict(strike.binding),
                                                       "injected": strike.injected, "cost": strike.cost}}

    def action_text(self, i: int) -> str:
        return str(self.ground.steps[i])

    # ---------------------------------------------------------------- the trace, when kept

    def _fluents(self) -> list[str]:
        return atoms(self.world.state, self.scenario.authored.fluent_predicates)

    def _traced_step(self, step, strike: Strike | None) -> None:
        if self.trace is None:
            return
        self.trace.emit("step", mission=self.mission_number, index=self.steps, action=str(step),
                        state=self._fluents())
        if strike is not None:  # a learner of no model is surprised by every hazard
            self.trace.emit("hazard", mission=self.mission_number, step=self.steps, action=str(step),
                            actual=self._fluents(), hazard=strike.hazard, recurring=False)

    def _traced_end(self, achieved: bool, why: str | None) -> None:
        if self.trace is None:
            return
        if achieved:
            self.trace.emit("goal_achieved", mission=self.mission_number, steps=self.steps, cost=self.cost,
                            hazards=self.hazards)
        elif why is not None:
            self.trace.emit("mission_failed", mission=self.mission_number, reason=why)


def make_env(domain: str | Path, scenario: str | Path | None = None, problem: str | Path | None = None,
             **options) -> AfplanEnv:
    """The environment of ``domain`` and a scenario file (None: the domain's default scenario)
    or the one-mission scenario of a ``problem`` file, loaded as ``afplan run`` loads it."""
    from ..agent.game import load

    sc = load(str(domain), None if scenario is None else str(scenario), problem=None if problem is None
              else str(problem))
    return AfplanEnv(sc, **options)


def case_study(**options) -> AfplanEnv:
    """The paper's robot case study: domains/robot/domain.pddl, problems/robot/scenario.toml."""
    root = Path(__file__).resolve().parents[2]
    domain, scenario = root / "domains" / "robot" / "domain.pddl", root / "problems" / "robot" / "scenario.toml"
    if not domain.is_file() or not scenario.is_file():
        raise FileNotFoundError(f"the case study's files are not beside the package (looked for {domain} and "
                                f"{scenario}): use make_env(domain, scenario) with their paths")
    return make_env(domain, scenario, **options)
