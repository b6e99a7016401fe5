"""What flows between the MAPE-K components: enums and frozen dataclasses.

The Analyzer's recommendation for a hazard is the paper's triple <W, D, M>:
when to improve, for how long, and in which mode to handle the hazard.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass


class When(enum.Enum):
    """W: improve at once, or gradually between later missions."""

    NOW = "now"
    LATER = "later"


class Duration(enum.Enum):
    """D: keep the new capabilities for the current goal only, or for good."""

    CURRENT = "current"
    ALL = "all"


class Mode(enum.Enum):
    """M: avoid the hazard sources (robust) or recover from the consequences (resilient)."""

    ROBUST = "robust"
    RESILIENT = "resilient"


@dataclass(frozen=True)
class Recommendation:
    when: When = When.NOW
    duration: Duration = Duration.ALL
    mode: Mode = Mode.RESILIENT

    def __str__(self) -> str:
        return f"<{self.when.value}, {self.duration.value}, {self.mode.value}>"


class Strategy(enum.Enum):
    """How to recover after a hazard (the paper's red, yellow and direct paths)."""

    REJOIN = "rejoin"  # back to a known state on the earlier plan (red)
    LEAVE_FIRST = "leave-first"  # out of the hazard's area first, then rejoin (yellow)
    DIRECT = "direct"  # straight to the goal, abandoning the plan


class Design(enum.Enum):
    """Agent designs: the paper's antifragile agent and the baselines it is compared with."""

    ANTIFRAGILE = "antifragile"
    VISIBLE_ONLY = "visible-only"  # replans on deviation with the visible actions, never improves
    ALL_VISIBLE = "all-visible"  # every action visible from the start (no hiding, no support cost saved)
