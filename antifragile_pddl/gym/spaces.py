"""The fixed numbering a Gymnasium environment needs: ground atoms and ground actions.

A scenario is ground once (``analysis.ground``: the binding of each action's parameters
joined against the static facts, so the robot's moves are the moves between adjacent cells,
not all pairs), from the true state and every mission's start.  The observation's bits are
the fluent ground atoms in the grounder's order, then the visibility predicates (the
agent's own: it always knows which of its actions it can use); the actions are the ground
actions in the domain's order.  Both orders are the grounder's, which never follows a set's
hash order: the same files give the same numbering in every process.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..agent.monitor import Monitor
from ..analysis.ground import GroundTask, ground
from ..authoring.declarations import Partition
from ..authoring.scenario import Scenario
from ..pddl.semantics import Semantics, State
from ..planning.plans import Step


@dataclass(frozen=True)
class GroundSpaces:
    """The ground atoms and actions of one scenario, and what the agent can sense and use."""

    task: GroundTask
    visibility: tuple[str, ...]  # the visibility predicates: the observation's last bits
    steps: tuple[Step, ...]  # the ground actions, by index
    gate: tuple[str | None, ...]  # per action: its visibility predicate (None: empowering, always usable)
    monitor: Monitor
    semantics: Semantics

    @classmethod
    def of(cls, scenario: Scenario) -> "GroundSpaces":
        authored = scenario.authored
        true = scenario.true_state()
        starts = [true] + [scenario.start_state(x, true) for x in scenario.missions]
        task = ground(authored.domain, scenario.problem, authored.hazards, starts)
        roles = {r.action: r for r in authored.roles}
        gate = tuple(None if roles[a.schema].partition is Partition.EMPOWERING else roles[a.schema].visibility
                     for a in task.actions)
        semantics = Semantics(authored.domain, scenario.problem)
        monitor = Monitor(authored, semantics, frozenset(authored.fluent_predicates))
        return cls(task, authored.visibility_predicates, tuple(Step(a.schema, a.args) for a in task.actions),
                   gate, monitor, semantics)

    @property
    def size(self) -> int:
        """Bits of an observation."""
        return len(self.task.atoms) + len(self.visibility)

    def observed(self, world: State, visible_actions: tuple[str, ...]) -> State:
        """The fluent atoms the Monitor senses of ``world`` with ``visible_actions`` (the static
        facts it senses too never change: the observation leaves them out)."""
        index = self.task.index
        return State(a for a in self.monitor.observe(world, visible_actions).atoms
                     if (a.predicate, a.args) in index)

    def vector(self, observed: State, visible: frozenset[str]) -> np.ndarray:
        """The observation: a bit per fluent ground atom sensed to hold, then per visibility predicate."""
        out = np.zeros(self.size, dtype=np.int8)
        for a in observed:
            i = self.task.index.get((a.predicate, a.args))
            if i is not None:
                out[i] = 1
        base = len(self.task.atoms)
        for j, v in enumerate(self.visibility):
            out[base + j] = v in visible
        return out

    def mask(self, world: State, visible: frozenset[str]) -> np.ndarray:
        """1 for each ground action the agent can use (visible, or empowering) that is
        applicable in the world, else 0."""
        usable = [g is None or g in visible for g in self.gate]
        try:
            s = self.task.encode(world)
            holds = [u and a.pre.holds(s) for u, a in zip(usable, self.task.actions)]
        except ValueError:  # a packed field with no atom: ask the interpreter, slower but exact
            holds = [u and self.semantics.applicable(st.action, st.args, world) for u, st in zip(usable, self.steps)]
        return np.array(holds, dtype=np.int8)

    def index_of(self, step: Step) -> int:
        """The index of a ground action (a KeyError for one the scenario does not have)."""
        return self.task.action_index[(step.action, tuple(step.args))]


def atom_texts(state: State) -> list[str]:
    """A state as sorted atom strings, as a trace writes them."""
    return sorted(str(a) for a in state)
