"""The designer's policy for hazards: the paper's <W, D, M> and the recovery strategies.

The Analyzer recommends a triple <W, D, M> for each hazard: when to improve,
for how long, and in which mode to handle it.  Scenarios declare the default
and per-hazard overrides, so the policy lives with what authors write.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass


class Timing(enum.Enum):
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
    when: Timing = Timing.NOW
    duration: Duration = Duration.ALL
    mode: Mode = Mode.RESILIENT

    def __str__(self) -> str:
        return f"<{self.when.value}, {self.duration.value}, {self.mode.value}>"


class Strategy(enum.Enum):
    """How to recover after a hazard (the paper's red, yellow and direct paths)."""

    REJOIN = "rejoin"  # back to a known state on the earlier plan (red)
    LEAVE_FIRST = "leave-first"  # out of the hazard's area first, then rejoin (yellow)
    DIRECT = "direct"  # straight to the goal, abandoning the plan
