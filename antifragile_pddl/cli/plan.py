"""``afplan plan``: plan for an authored task with any installed planner."""

from __future__ import annotations

from dataclasses import replace

import click

from ..analysis.guarantee import GuaranteedPlan, plan_in_mode
from ..authoring.compiler import ActionSet, compile_task
from ..authoring.policy import Mode
from ..errors import ExitCode
from ..pddl import model as m
from ..planning.solve import FAST_DOWNWARD, PlanRequest, Route
from ..planning.results import COST_CONFIG, DEFAULT_CONFIG, PlanStatus, search_config
from .common import (allow_domain_mismatch_option, atomic_write, check_output_file, config_option, emit_json,
                     json_option, load_task, note, planner_option, route_option, timeout_option)

HIDDEN_MODES = {"forbid": ActionSet.VISIBLE, "allow": ActionSet.COSTS, "minimize": ActionSet.COSTS}
# Exact like LM-cut, and Fast Downward's search takes conditional effects and axioms with it.
BLIND = "astar(blind())"


@click.command("plan")
@click.argument("domain", type=click.Path(dir_okay=False))
@click.argument("problem", type=click.Path(dir_okay=False))
@planner_option("Any installed unified-planning engine, by name.")
@config_option(f"Fast Downward configuration: lama-first, optimal, greedy-cost, ff, or a search "
               f"string such as 'astar(blind())' [default: {DEFAULT_CONFIG}; {COST_CONFIG} "
               "with --hidden minimize].", default=None)
@click.option("--hidden", type=click.Choice(list(HIDDEN_MODES)), default="forbid", show_default=True,
              help="forbid: visible actions only; allow: hidden actions too, after their empowering "
                   "actions; minimize: the fewest hidden steps, then the lowest cost.")
@click.option("--mode", type=click.Choice(["none", "robust", "resilient"]), default="none", show_default=True,
              help="Against the declared hazards, on the problem's facts: none: hazards are ignored "
                   "(the plan may pass their sources); robust: the plan passes no hazard source; "
                   "resilient: every hazard on its path leaves a plan to the goal.")
@click.option("--plan-file", type=click.Path(dir_okay=False), help="Also write the plan here (IPC format).")
@timeout_option("Seconds before the planner is stopped.")
@route_option("up: through unified-planning's model; driver: Fast Downward's driver on the "
              "PDDL files; auto: up for small tasks, driver for large ones.")
@json_option("The result as JSON on stdout.")
@allow_domain_mismatch_option
def command(domain, problem, planner, config, hidden, mode, plan_file, timeout, route, as_json,
            allow_domain_mismatch) -> None:
    """Plan, validate the plan, and print it in IPC format.

    Exit 0 with a plan, 1 when there is none, 3 when the planner failed
    (timeout, crash, unsupported task).  An optimal configuration that
    refuses the task's conditional effects or axioms (LM-cut takes neither;
    robust planning compiles "not in a hazard source" into axioms) falls
    back to astar(blind()), as exact, and says so.

    Example:

    \b
        afplan plan domains/warehouse/domain.pddl problems/warehouse/p01.pddl --hidden minimize
    """
    check_output_file(plan_file, "--plan-file")
    authored, prob = load_task(domain, problem, allow_domain_mismatch)
    assert prob is not None
    if config is None:
        config = COST_CONFIG if hidden == "minimize" else DEFAULT_CONFIG
    guaranteed = _plan(authored, prob, HIDDEN_MODES[hidden], None if mode == "none" else Mode(mode),
                       PlanRequest(planner, config, Route(route), timeout))
    result = guaranteed.result
    if guaranteed.note:
        note(guaranteed.note)
    if result.fallback:
        note(f"route auto: {result.fallback}")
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


def _plan(authored, problem, action_set: ActionSet, mode: Mode | None, request: PlanRequest) -> GuaranteedPlan:
    """``plan_in_mode``; when an optimal Fast Downward configuration refuses the task, again
    with blind A* (as exact), said on stderr."""
    guaranteed = plan_in_mode(authored, problem, action_set, mode, request)
    refused = guaranteed.result.status is PlanStatus.UNSUPPORTED and request.planner == FAST_DOWNWARD
    if not refused or not search_config(request.config).optimal or request.config == BLIND:
        return guaranteed
    tasks = [compile_task(authored, problem, action_set)]
    if mode is not None and authored.hazards:
        tasks.append(compile_task(authored, problem, action_set, avoid=authored.hazards))
    features = [f for f in ("conditional effects", "axioms") if any(f in _features(t.domain, t.problem) for t in tasks)]
    why = ", ".join(features) or guaranteed.result.reason or "unsupported"
    note(f"config '{request.config}' refuses the task's features ({why}): fell back to {BLIND}")
    return plan_in_mode(authored, problem, action_set, mode, replace(request, config=BLIND))


def _features(domain: m.Domain, problem: m.Problem) -> set[str]:
    """What of the task Fast Downward's LM-cut refuses: conditional effects, and the axioms its
    translator makes of a quantifier it cannot compile away (a negated existential, such as
    "not in a hazard source", or a universal one)."""
    out = set()
    if any(_conditional(a.effect) for a in domain.actions):
        out.add("conditional effects")
    if any(_quantified(f, False) for f in (problem.goal, *(a.precondition for a in domain.actions))):
        out.add("axioms")
    return out


def _conditional(e: m.Effect) -> bool:
    return any(isinstance(p, m.When) or (isinstance(p, m.ForallEffect) and _conditional(p.effect))
               for p in m.effect_parts(e))


def _quantified(f: m.Formula, negated: bool) -> bool:
    if isinstance(f, m.Not):
        return _quantified(f.arg, not negated)
    if isinstance(f, m.Exists):
        return negated or _quantified(f.body, negated)
    if isinstance(f, m.Forall):
        return not negated or _quantified(f.body, negated)
    if isinstance(f, (m.And, m.Or)):
        return any(_quantified(p, negated) for p in f.parts)
    if isinstance(f, m.Imply):
        return _quantified(f.antecedent, not negated) or _quantified(f.consequent, negated)
    return False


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
        "route": result.route or None, "fallback": result.fallback or None,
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
