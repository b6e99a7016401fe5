"""``afplan classify``: is a design fragile, robust or resilient, and which hidden actions fix it."""

from __future__ import annotations

import time

import click

from ..errors import ExitCode, InputError, PlannerFailure
from .common import allow_domain_mismatch_option, atomic_write, check_output_file, emit_json, note


@click.command("classify")
@click.argument("domain", type=click.Path(dir_okay=False))
@click.option("--problem", type=click.Path(dir_okay=False), help="One mission: the problem's init and goal.")
@click.option("--scenario", type=click.Path(dir_okay=False), help="The missions of a scenario file (TOML).")
@click.option("--plan", "plan_file", type=click.Path(dir_okay=False),
              help="Classify this IPC plan (for --mission); default: a fresh visible plan from Fast Downward.")
@click.option("--no-plan", is_flag=True, help="Classify no plan, only the system.")
@click.option("--mission", type=click.IntRange(min=1), default=1, show_default=True,
              help="The mission the plan is for.")
@click.option("--hazards", type=click.Choice(["known", "all"]), default="all", show_default=True,
              help="known: the agent's knowledge (the problem's init); all: the true world "
                   "(the scenario's world facts added).")
@click.option("--state-limit", type=click.IntRange(min=1), default=None,
              help="Stop exploring a state graph past this many states [default: 300000].")
@click.option("--unlock", type=click.Choice(["auto", "exact", "planner"]), default="auto", show_default=True,
              help="Minimal unlock sets: exact subset search, planner-based, or exact when small.")
@click.option("--timeout", type=click.FloatRange(min=0, min_open=True), default=60, show_default=True,
              help="Seconds for each planner call.")
@click.option("--json", "as_json", is_flag=True, help="The analysis as JSON on stdout.")
@click.option("--graph", "graph_file", type=click.Path(dir_okay=False),
              help="Write the explored visible-only state graph as GraphML (Gephi, yEd) to this file.")
@allow_domain_mismatch_option
def command(domain, problem, scenario, plan_file, no_plan, mission, hazards, state_limit, unlock, timeout,
            as_json, graph_file, allow_domain_mismatch) -> None:
    """Classify the system (and a plan) as fragile, robust or resilient; find minimal unlock sets.

    Exit 0 when decided and not pathological, 1 when the visible-only system is
    fragile and no set of hidden actions the agent can obtain helps (external
    support needed), 2 for bad input, 3 when the state limit and the planner
    leave a verdict open, or the planner times out or fails.

    Example:

    \b
        afplan classify domains/warehouse/domain.pddl --problem problems/warehouse/p01.pddl
    """
    from ..analysis import analyze as an
    from ..analysis.report import to_json, to_text

    if (problem is None) == (scenario is None):
        raise InputError("give exactly one of --problem and --scenario")
    if plan_file and no_plan:
        raise InputError("--plan and --no-plan exclude each other")
    if graph_file:
        check_output_file(graph_file, "--graph")
    system = _system(domain, problem, scenario, hazards, allow_domain_mismatch)
    plan = _read_plan(plan_file)
    try:
        result = an.analyze(system, plan=plan, plan_source=plan_file or "", plan_mission=mission - 1,
                            fresh_plan=not no_plan, state_limit=state_limit or an.DEFAULT_STATE_LIMIT,
                            unlock=an.UnlockChoice(unlock), timeout=timeout, progress=_progress(), say=_say())
    except PlannerFailure as e:  # a timeout is no answer about the design: never a verdict
        note(str(e))
        raise SystemExit(int(ExitCode.PLANNER_FAILURE)) from None
    if graph_file:
        from ..analysis.export import graphml

        atomic_write(graph_file, graphml(result), "--graph")
    if as_json:
        emit_json(to_json(result))
    else:
        click.echo(to_text(result))
    _exit(result)


def _system(domain: str, problem: str | None, scenario: str | None, hazards: str, allow_domain_mismatch: bool):
    from ..analysis.system import HazardKnowledge, from_problem, from_scenario
    from ..authoring.declarations import read_authored
    from ..authoring.scenario import read_scenario
    from ..pddl.reader import read_problem

    knowledge = HazardKnowledge(hazards)
    if scenario:
        return from_scenario(read_scenario(scenario, domain, allow_domain_mismatch), knowledge)
    authored = read_authored(domain)
    prob = read_problem(problem, authored.domain, allow_domain_mismatch)
    return from_problem(authored, prob, problem, knowledge)


def _read_plan(plan_file: str | None):
    from ..planning.plans import read_plan

    return read_plan(plan_file) if plan_file else None


def _exit(result) -> None:
    """The exit code of an analysis: 1 pathological, 3 undecided (0 otherwise)."""
    if not result.visible.complete:
        note(result.notes[0] + "; the planner answered what the notes say")
    if result.pathological:
        raise SystemExit(int(ExitCode.NOT_ACHIEVED))
    if result.properties.fragile is None or (result.properties.fragile and result.antifragile is None):
        note("undecided within the state limit (see the notes)")
        raise SystemExit(int(ExitCode.PLANNER_FAILURE))


def _progress():
    """Report a long exploration on stderr about every two seconds."""
    last = [time.monotonic()]

    def report(expanded: int, found: int) -> None:
        now = time.monotonic()
        if now - last[0] >= 2.0:
            last[0] = now
            note(f"explored {expanded} states, {found} found")

    return report


def _say():
    start = time.monotonic()

    def say(message: str) -> None:
        if time.monotonic() - start >= 1.0:
            note(message)

    return say
