"""Agent designs: the paper's antifragile agent and the baselines it is compared with.

What flows between the MAPE-K components lives with the component that makes it
(Observation in monitor, Assessment in analyzer, Planned in planner, Execution in
executor); the <W, D, M> policy is the author's, in ``authoring.policy``.
"""

from __future__ import annotations

import enum


class Design(enum.Enum):
    """Agent designs: the paper's antifragile agent and the baselines it is compared with."""

    ANTIFRAGILE = "antifragile"
    PLAN_ONCE = "plan-once"  # executes its first plan and fails on a deviation: the fragile baseline
    VISIBLE_ONLY = "visible-only"  # replans on deviation with the visible actions, never improves
    ALL_VISIBLE = "all-visible"  # every action visible from the start (no hiding, no support cost saved)
