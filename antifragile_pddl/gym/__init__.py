"""Any domain and scenario as a Gymnasium environment (docs/gym.md).

Gymnasium is an optional extra (``pip install 'antifragile-pddl[gym]'``): this package is the
only part of afplan that imports it, and importing it without Gymnasium says how to get it.
Importing it registers the environments: ``gymnasium.make("afplan/robot-case-study-v0")``
(the paper's case study) and ``gymnasium.make("afplan/scenario-v0", domain=..., scenario=...)``
(any files; ``make_env`` is the same factory without the registry).
"""

from __future__ import annotations

try:
    import gymnasium
except ImportError as e:  # the one place afplan needs Gymnasium: say how to get it
    raise ImportError("antifragile_pddl.gym needs Gymnasium, an optional extra: "
                      "pip install 'antifragile-pddl[gym]' (gymnasium==1.3.0)") from e

from .env import AfplanEnv, case_study, make_env

CASE_STUDY_ID = "afplan/robot-case-study-v0"
SCENARIO_ID = "afplan/scenario-v0"

if CASE_STUDY_ID not in gymnasium.registry:  # a second import (a reload) registers nothing twice
    gymnasium.register(CASE_STUDY_ID, entry_point="antifragile_pddl.gym.env:case_study")
    gymnasium.register(SCENARIO_ID, entry_point="antifragile_pddl.gym.env:make_env")

__all__ = ["AfplanEnv", "CASE_STUDY_ID", "SCENARIO_ID", "case_study", "make_env"]
