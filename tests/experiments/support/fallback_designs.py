"""Test stand-in."""
from dataclasses import replace

from antifragile_pddl.agent.episode import options_for


def run_options(spec, scenario):
    opts = options_for(scenario, spec.design, spec.strategy)
    if spec.recommendation is not None:
        opts = replace(opts, recommendation=spec.recommendation, overrides={})
    return opts
