"""Moved to ``antifragile_pddl.authoring.robot_grid`` (problem generation belongs below the
agent, where batch experiments generate worlds); this name stays until the last importers
have moved."""

from ..authoring.robot_grid import *  # noqa: F401,F403
from ..authoring.robot_grid import DELTA, DIRS, OFFSETS, SURFACES, GridMap, cell, coords, problem  # noqa: F401
