"""``afplan plan``: plan for an authored task with any installed planner."""

from __future__ import annotations

import click

from ..analysis.guarantee import plan_in_mode
from ..authoring.compiler import ActionSet
from ..authoring.policy import Mode
from ..errors import ExitCode
from ..planning.solve import FAST_DOWNWARD, PlanRequest, Route
from ..planning.results import COST_CONFIG, DEFAULT_CONFIG, PlanStatus
from .common import allow_domain_mismatch_option, atomic_write, check_output_file, emit_json, load, note

HIDDEN_MODES = {"forbid": ActionSet.VISIBLE, "allow": ActionSet.COSTS, "minimize": ActionSet.COSTS}


@click.command("plan")
@click.argument("domain", type=click.Path(dir_okay=False))
@click.argument("problem", type=click.Path(dir_okay=False))
@click.option("--planner", default=FAST_DOWNWARD, show_default=True,
              help="Any installed unified-planning engine, by name.")
@click.option("--config", default=None,
              help=f"Fast Downward configuration: lama-first, optimal, greedy-cost, ff, or a search "
                   f"string such as 'astar(blind())' [default: {DEFAULT_CONFIG}; {COST_CONFIG} "
                   "with --hidden minimize].")
@click.option("--hidden", type=click.Choice(list(HIDDEN_MODES)), default="forbid", show_default=True,
              help="forbid: visible actions only; allow: hidden actions too, after their empowering "
                   "actions; minimize: the fewest hidden steps, then the lowest cost.")
@click.option("--mode", type=click.Choice(["none", "robust", "resilient"]), default="none", show_default=True,
              help="Against the declared hazards, on the problem's facts: none: hazards are ignored "
                   "(the plan may pass their sources); robust: the plan passes no hazard source; "
                   "resilient: every hazard on its path leaves a plan to the goal.")
@click.option("--plan-file", type=click.Path(dir_okay=False), help="Also write the plan here (IPC format).")
@click.option("--timeout", type=click.FloatRange(min=0, min_open=True), help="Seconds before the planner is stopped.")
@click.option("--route", type=click.Choice([r.value for r in Route]), default="auto", show_default=True,
              help="up: through unified-planning's model; driver: Fast Downward's driver on the "
                   "PDDL files; auto: up for small tasks, driver for large ones.")
@click.option("--json", "as_json", is_flag=True, help="The result as JSON on stdout.")
@allow_domain_mismatch_option
def command(domain, problem, planner, config, hidden, mode, plan_file, timeout, route, as_json,
            allow_domain_mismatch) -> None:
    """Plan, validate the plan, and print it in IPC format.

    Exit 0 with a plan, 1 when there is none, 3 when the planner failed
    (timeout, crash, unsupported task).

    Example:

    \b
        afplan plan domains/warehouse/domain.pddl problems/warehouse/p01.pddl --hidden minimize
    """
    check_output_file(plan_file, "--plan-file")
    authored, prob = load(domain, problem, allow_domain_mismatch)
    assert prob is not None
    if config is None:
        config = COST_CONFIG if hidden == "minimize" else DEFAULT_CONFIG
    guaranteed = plan_in_mode(authored, prob, HIDDEN_MODES[hidden], None if mode == "none" else Mode(mode),
                              PlanRequest(planner, config, Route(route), timeout))
    result = guaranteed.result
    if guaranteed.note:
        note(guaranteed.note)
    solved = result.status is PlanStatus.SOLVED and result.plan is not None
    if as_json:
        emit_json(_as_json(guaranteed, hidden, solved))
    if solved:
        _deliver(guaranteed, plan_file, as_json)
        return
    if result.status in (PlanStatus.UNSOLVABLE, PlanStatus.NOT_FOUND):
        what = "no plan with visible actions" if hidden == "forbid" else "no plan"
        what += f" ({mode})" if mode != "none" else ""
        proof = "proven" if result.status is PlanStatus.UNSOLVABLE else "the search found none"
        note(f"{what} ({proof}; {result.engine}, {result.planner_s:.2f} s)")
        raise SystemExit(int(ExitCode.NOT_ACHIEVED))
    timed_out = result.status is PlanStatus.TIMEOUT
    detail = "" if timed_out else result.reason or (result.log.strip().splitlines() or [""])[-1]
    limit = f" after {timeout:g} s" if timed_out and timeout else ""
    note(f"planner {result.status.value}{limit} ({result.engine})" + (f": {detail}" if detail else ""))
    raise SystemExit(int(ExitCode.PLANNER_FAILURE))


def _as_json(guaranteed, hidden: str, solved: bool) -> dict:
    result = guaranteed.result
    return {
        "status": result.status.value, "engine": result.engine, "hidden": hidden,
        "plan": [str(s) for s in result.plan.steps] if solved else None,
        "cost": result.plan.cost if solved else None,
        "unit_cost": result.plan.unit_cost if solved else None,
        "hidden_steps": result.hidden_steps if solved else None,
        "mode": guaranteed.mode.value if solved and guaranteed.mode else None,
        "valid": solved, "planner_s": round(result.planner_s, 4),
        "reason": result.reason or None,
    }


def _deliver(guaranteed, plan_file: str | None, as_json: bool) -> None:
    """The plan in IPC format: to the plan file, or on stdout unless JSON was asked for."""
    result = guaranteed.result
    text = result.plan.to_ipc()
    if plan_file:
        atomic_write(plan_file, text, "--plan-file")
    if not as_json and not plan_file:
        click.echo(text, nl=False)
    note(f"plan found by {result.engine} in {result.planner_s:.2f} s: {len(result.plan)} steps, "
         f"cost {result.plan.cost}, {result.hidden_steps} hidden"
         + (f", {guaranteed.mode.value}" if guaranteed.mode else "") + "; valid for the compiled task"
         + (f"; written to {plan_file}" if plan_file else ""))
