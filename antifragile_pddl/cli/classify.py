"""``afplan classify``: is a design fragile, robust or resilient, and which hidden actions fix it."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import click

from ..errors import ExitCode, InputError, Loc, PlannerFailure
from .common import (allow_domain_mismatch_option, atomic_write, check_output_file, emit_json, intended_option,
                     json_option, note, problem_option, scenario_option, timeout_option)


QUESTIONS = ("system", "k-resilient", "strong-cyclic", "strong")  # what --ask can ask


class Depth(click.ParamType):
    """``--depth``: an integer K >= 0, or ``inf`` (None)."""

    name = "K|inf"

    def convert(self, value, param, ctx):
        if value is None or isinstance(value, int):
            return value
        text = str(value).strip().lower()
        if text in ("inf", "infinity"):
            return "inf"
        try:
            k = int(text)
        except ValueError:
            self.fail(f"{value!r} is neither an integer K >= 0 nor 'inf'", param, ctx)
        if k < 0:
            self.fail(f"{k} is below 0: give an integer K >= 0 (successive hazards) or 'inf'", param, ctx)
        return k


@click.command("classify")
@click.argument("domain", type=click.Path(dir_okay=False))
@click.argument("problem_file", metavar="[PROBLEM]", required=False, type=click.Path(dir_okay=False))
@problem_option("One mission: the problem's init and goal (or give PROBLEM after DOMAIN).")
@scenario_option("The missions of a scenario file (TOML).")
@click.option("--plan", "plan_file", type=click.Path(dir_okay=False),
              help="Classify this IPC plan (for --mission); default: a fresh visible plan from Fast Downward.")
@click.option("--no-plan", is_flag=True, help="Classify no plan, only the system.")
@click.option("--mission", type=click.IntRange(min=1), default=1, show_default=True,
              help="The mission the plan (and --policy) is for.")
@click.option("--hazards", type=click.Choice(["known", "all"]), default="all", show_default=True,
              help="known: the agent's knowledge (the problem's init); all: the true world "
                   "(the scenario's world facts added).")
@click.option("--state-limit", type=click.IntRange(min=1), default=None,
              help="Stop exploring a state graph past this many states [default: 300000].")
@click.option("--unlock", type=click.Choice(["auto", "exact", "planner"]), default="auto", show_default=True,
              help="Minimal unlock sets: exact subset search, planner-based, or exact when small.")
@timeout_option("Seconds for each planner call.", default=60)
@json_option("The analysis as JSON on stdout.")
@click.option("--graph", "graph_file", type=click.Path(dir_okay=False),
              help="Write the explored visible-only state graph as GraphML (Gephi, yEd) to this file; "
                   "with --depth the policy graph (GraphML, or a PNG for a FILE.png).")
@click.option("--depth", type=Depth(), default=None,
              help="Deep resilience: K successive hazards (an integer >= 0) or 'inf'; also decides "
                   "strong-cyclic and strong policies.")
@click.option("--policy", "policy_file", type=click.Path(dir_okay=False),
              help="With --depth: write the policy (strong if one exists, else strong-cyclic) as JSON.")
@click.option("--ask", "ask", multiple=True, type=click.Choice(QUESTIONS),
              help="Answer only this question (repeatable): 'system' is the one-step classification "
                   "(fragile, robust, resilient, unlock sets, antifragile); 'k-resilient', 'strong-cyclic' "
                   "and 'strong' are deep verdicts (--depth, inf unless given), decided by policy search "
                   "from the start, the state graph explored only for what it leaves open.  "
                   "[default: system; with --depth every deep question too]")
@click.option("--no-search", is_flag=True,
              help="Deep verdicts from the whole state graph first (the enumerating analysis), "
                   "policy search only past the state limit.")
@intended_option
@allow_domain_mismatch_option
def command(domain, problem_file, problem, scenario, plan_file, no_plan, mission, hazards, state_limit, unlock,
            timeout, as_json, graph_file, depth, policy_file, ask, no_search, intended, allow_domain_mismatch) -> None:
    """Classify the system (and a plan) as fragile, robust or resilient; find minimal unlock sets.

    Exit 0 when decided and not pathological, 1 when the visible-only system is
    fragile and no set of hidden actions the agent can obtain helps (external
    support needed), 2 for bad input, 3 when the state limit and the planner
    leave a verdict open, or the planner times out or fails.  The code is the
    system's verdicts' only: the plan's classification (--plan, the fresh
    plan, or --no-plan) never changes it, and a fresh plan the planner could
    not give in time is noted, not an exit 3.

    With --depth K the report adds deep resilience: whether every state a plan
    reaches through up to K successive hazards keeps a plan (K = inf: any number),
    and whether a strong-cyclic (goal reached under fairness) and a strong (acyclic)
    policy exist; --policy and --graph write the policy.  A FOND domain (oneof) is
    read determinised: its other outcomes are hazards (--intended ACTION=K).

    --ask limits the work to the questions asked: '--ask strong-cyclic' is what
    a FOND planner answers (is there a strong-cyclic policy), by a policy search
    from the start that explores only what a candidate policy reaches.

    Example:

    \b
        afplan classify domains/warehouse/domain.pddl --problem problems/warehouse/p01.pddl
        afplan classify domains/warehouse/domain.pddl problems/warehouse/p01.pddl --no-plan --depth inf
        afplan classify domains/warehouse/domain.pddl problems/warehouse/p01.pddl --ask strong-cyclic
    """
    from ..analysis.analysis_report import to_json, to_text
    from ..analysis.limits import DEFAULT_STATE_LIMIT

    problem = _one_problem(problem_file, problem, scenario)
    if plan_file and no_plan:
        raise InputError("--plan and --no-plan exclude each other")
    system_asked, deep_asked, depth = _questions(ask, depth, plan_file)
    _check_deep_outputs(depth, policy_file, graph_file)
    system = _system(domain, problem, scenario, hazards, intended, allow_domain_mismatch)
    plan = _read_plan(plan_file)
    limit = state_limit or DEFAULT_STATE_LIMIT
    result = _analyze(system, plan, plan_file or "", mission - 1, not no_plan, limit, unlock,
                      timeout) if system_asked else None
    deep = _deep(system, result, depth, limit, mission, deep_asked, not no_search,
                 bool(policy_file or graph_file)) if depth is not None else None
    failed = _write_outputs(result, deep, graph_file, policy_file)
    if as_json:
        emit_json(to_json(result, deep.result if deep else None, deep.summary if deep else None, system))
    else:
        if result is not None:
            click.echo(to_text(result))
        if deep is not None:
            from ..analysis.deep import describe

            click.echo("\n".join(describe(deep.result)))
    if failed is not None:
        raise failed
    _exit(result, deep.result if deep else None)


def _questions(ask: tuple[str, ...], depth, plan_file: str | None) -> tuple[bool, frozenset[str], Any]:
    """Whether the one-step classification is asked, the deep questions asked, and the depth
    (inf when a deep question is asked without --depth)."""
    deep = frozenset(q for q in ask if q != "system")
    if not ask:
        deep = frozenset(QUESTIONS[1:]) if depth is not None else frozenset()
    if deep and depth is None:
        depth = "inf"
    system_asked = not ask or "system" in ask
    if plan_file and not system_asked:
        raise InputError("--plan classifies a plan with the one-step analysis: add --ask system")
    return system_asked, deep, depth


def _analyze(system, plan, plan_source: str, mission: int, fresh: bool, limit: int, unlock, timeout):
    """The analysis; a planner failure leaves no verdict (exit 3).  (The fresh plan's own
    failure is no part of the system's verdicts: the analysis reports the plan missing.)"""
    from ..analysis import analyze as an

    try:
        return an.analyze(system, plan=plan, plan_source=plan_source, plan_mission=mission,
                          fresh_plan=fresh and plan is None, state_limit=limit, unlock=an.UnlockChoice(unlock),
                          timeout=timeout,
                          progress=_progress(), say=_say())
    except PlannerFailure as e:  # a timeout is no answer about the design: never a verdict
        note(str(e))
        raise SystemExit(int(ExitCode.PLANNER_FAILURE)) from None


def _one_problem(positional: str | None, option: str | None, scenario: str | None) -> str | None:
    """The problem file, given after DOMAIN or with --problem (not both), unless a scenario is."""
    if positional and option:
        raise InputError("give the problem once: after DOMAIN or with --problem")
    problem = positional or option
    if (problem is None) == (scenario is None):
        raise InputError("give exactly one of --problem and --scenario (or the problem after DOMAIN)")
    return problem


def _check_deep_outputs(depth, policy_file: str | None, graph_file: str | None) -> None:
    """Before any work: --policy and a PNG --graph need --depth; every output file is writable."""
    if policy_file and depth is None:
        raise InputError("--policy needs --depth (the policy is the deep analysis's)")
    if graph_file and graph_file.lower().endswith(".png") and depth is None:
        raise InputError("--graph FILE.png draws the policy graph: give --depth (without it, "
                         "--graph writes the state graph as GraphML)", Loc(graph_file))
    check_output_file(graph_file, "--graph")
    check_output_file(policy_file, "--policy")


@dataclass(frozen=True)
class _Deep:
    """The deep analysis of a run, the kind and size of the chosen mission's policy (None: no
    policy) and its document (None: not asked for, or no policy, or too many states to list)."""

    result: Any  # analysis.deep.DeepResult (imported only when --depth is given)
    summary: dict | None
    document: dict | None
    mission_name: str


def _deep(system, result, depth, limit: int, mission: int, asked: frozenset[str], search: bool,
          want_document: bool) -> _Deep:
    from ..analysis.deep import analyze_depth
    from ..analysis.policy_document import policy_document, searched_document

    if not 1 <= mission <= len(system.missions):
        raise InputError(f"there is no mission {mission} (the system has {len(system.missions)})",
                         Loc(system.source))
    choice = system.visible_only()
    r = analyze_depth(system, None if depth == "inf" else depth, _deep_starts(system, result, choice),
                      choice, limit, _progress(), _say(), asked=asked, search=search)
    m = r.missions[mission - 1]
    ms = system.missions[mission - 1]
    summary = {"kind": m.policy.kind, "size": m.policy.size} if m.policy else \
        {"kind": m.searched.kind, "size": len(m.searched.policy)} if m.searched else None
    doc = None
    if want_document and m.policy:
        doc = policy_document(system, ms, choice, m.policy)
    elif want_document and m.searched:
        doc = searched_document(system, ms, choice, m.searched)
    return _Deep(r, summary, doc, m.name)


def _deep_starts(system, result, choice) -> list:
    """Each mission's start states: its own, or where the previous one ends as the one-step
    analysis found (None when it stopped at the state limit or was not asked)."""
    graph, found = (result.visible.graph, result.visible.result) if result is not None else (None, None)
    out = []
    for i, ms in enumerate(system.missions):
        if ms.start is not None:
            out.append([system.start_state(ms, choice)])
        elif found is not None:
            out.append([graph.states[j] for j in found.missions[i].starts])
        else:
            out.append(None)
    return out


def _write_outputs(result, deep: _Deep | None, graph_file: str | None, policy_file: str | None):
    """Write --graph and --policy; return the error of an output that could not be drawn."""
    import json

    if deep is not None and deep.document is None and (graph_file or policy_file):
        note(f"mission '{deep.mission_name}' has no strong or strong-cyclic policy: "
             f"{' and '.join(f for f in (graph_file, policy_file) if f)} not written")
        return None
    if policy_file:
        atomic_write(policy_file, json.dumps(deep.document, indent=1) + "\n", "--policy")
    if not graph_file:
        return None
    if deep is None:
        from ..analysis.export import analysis_graphml

        atomic_write(graph_file, analysis_graphml(result), "--graph")
    elif graph_file.lower().endswith(".png"):
        from ..render.policy_figure import draw_policy

        try:
            draw_policy(deep.document, graph_file)
        except InputError as e:
            return e
    else:
        from ..analysis.policy_document import policy_graphml

        atomic_write(graph_file, policy_graphml(deep.document), "--graph")
    return None


def _system(domain: str, problem: str | None, scenario: str | None, hazards: str, intended: tuple[str, ...],
            allow_domain_mismatch: bool):
    from ..analysis.system import HazardKnowledge, from_problem, from_scenario
    from ..authoring.declarations import read_authored
    from ..authoring.fond import parse_intended
    from ..authoring.scenario import read_scenario
    from ..pddl.reader import read_problem

    knowledge = HazardKnowledge(hazards)
    if scenario:
        return from_scenario(read_scenario(scenario, domain, allow_domain_mismatch), knowledge)
    authored = read_authored(domain, parse_intended(intended))
    prob = read_problem(problem, authored.domain, allow_domain_mismatch)
    return from_problem(authored, prob, problem, knowledge)


def _read_plan(plan_file: str | None):
    from ..planning.plans import read_plan

    return read_plan(plan_file) if plan_file else None


def _exit(result, deep=None) -> None:
    """The exit code of an analysis, from the system's verdicts only (never the plan's):
    1 pathological, 3 undecided (0 otherwise); without the one-step analysis (not asked),
    3 when a deep question asked is left open."""
    if result is None:
        if deep.undecided:
            note(f"undecided within the state limit: {', '.join(deep.undecided)} (try a larger --state-limit)")
            raise SystemExit(int(ExitCode.PLANNER_FAILURE))
        return
    if not result.visible.complete:
        note(result.notes[0] + "; the planner answered what the notes say")
    if result.pathological:
        raise SystemExit(int(ExitCode.NOT_ACHIEVED))
    if result.properties.fragile is None or (result.properties.fragile and result.antifragile is None):
        note("undecided within the state limit (see the notes): fragility is asked of every state a "
             "mission can start in; try a larger --state-limit, missions with explicit starts, or the deep "
             "questions alone (--ask strong-cyclic, --ask k-resilient: a policy search from the start)")
        raise SystemExit(int(ExitCode.PLANNER_FAILURE))
    if deep is not None and deep.undecided:
        note(f"deep resilience undecided within the state limit: {', '.join(deep.undecided)} "
             f"(try a larger --state-limit)")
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
