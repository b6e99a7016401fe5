"""The agent designs an experiment names: the agent registry's (``agent/designs.py``).

``parse_design`` is the registry's lookup, ``run_options`` the options ``run_game`` takes
for a design on a scenario, and the help text of ``afplan batch`` lists ``REGISTRY.forms``.
"""

from __future__ import annotations

from ..agent.designs import REGISTRY, Design, design
from ..agent.episode import options_for
from ..agent.room import RunOptions
from ..authoring.scenario import Scenario

parse_design = design


def design_forms() -> list[tuple[str, str]]:
    """Every design name or family form, with its description (for --help and the docs)."""
    return REGISTRY.forms()


def run_options(spec: Design, scenario: Scenario) -> RunOptions:
    """The options ``run_game`` takes for this design on this scenario: the scenario's, with
    the design's <W, D, M> (for every hazard) and strategy where it sets them."""
    return options_for(scenario, spec)
