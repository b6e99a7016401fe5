"""``afplan run``: play a scenario with the MAPE-K agent and tell what happened."""

from __future__ import annotations

from pathlib import Path

import click

from ..authoring.policy import Duration, Mode, Strategy, Timing
from ..errors import ExitCode, InputError, Loc
from .common import (allow_domain_mismatch_option, cache_option, check_output_dir, check_output_file, config_option,
                     design_option, emit_json, hazards_option, hold_trace, intended_option, json_option,
                     knowledge_session, note, planner_option, problem_option, route_option, scenario_option,
                     seed_option, store_options, timeout_option, use_translation_cache)


def _enum(cls):
    return click.Choice([e.value for e in cls])


@click.command("run")
@click.argument("domain", type=click.Path(dir_okay=False))
@scenario_option("Scenario file (TOML). Default: problems/<domain folder>/scenario.toml.")
@problem_option("Play the one-mission scenario of this problem file instead (any domain, a FOND "
                "benchmark say: its other outcomes strike as hazards).")
@intended_option
@seed_option("Seed of the environment (default: the scenario's).")
@click.option("--trace", "trace_path", type=click.Path(dir_okay=False), help="Write the trace here (JSON Lines).")
@click.option("--figures", "figures_dir", type=click.Path(file_okay=False), help="Draw the figures (PNG) here.")
@json_option("A JSON summary on stdout instead of the account.")
@design_option("A design of the registry (afplan batch --help lists them all): antifragile, the paper's "
               "agent; plan-once: executes its first plan, fails on a deviation; visible-only: replans with "
               "the visible actions only; all-visible: every action visible from the start; "
               "visible-only-learning, all-visible-learning: learning hazard sources without unlocking; "
               "antifragile-<when>-<duration>-<mode>[-<strategy>].")
@hazards_option("declared: the agent is told the domain's ;@ hazards; learn: the world keeps them but "
                "the agent is told none and learns hazard schemas from the deviations it observes "
                "(docs/learning.md); each plan event of the trace says which bound it used. A world "
                "with no hazards to learn from is refused (exit 2).")
@click.option("--strategy", type=_enum(Strategy), help="Recovery after a hazard (default: the scenario's).")
@click.option("--when", type=_enum(Timing), help="Override W of every recommendation.")
@click.option("--duration", type=_enum(Duration), help="Override D of every recommendation.")
@click.option("--mode", type=_enum(Mode), help="Override M of every recommendation.")
@planner_option()
@config_option()
@route_option("auto: replan on the task grounded once (a fresh call where that cannot serve); "
              "up: a fresh unified-planning call per replan; driver: a fresh Fast Downward driver call.")
@timeout_option()
@cache_option()
@store_options("Start from what this knowledge store holds and write back what the agent learns: an "
               "SQLite file (created if missing) or a postgresql:// URL. With --hazards learn the "
               "learned hazard schemas are kept too, and a later run starts with them. "
               "See 'afplan knowledge'.")
@click.option("--environment", "environment", metavar="'CMD ARGS'",
              help="Play in this program's world instead of afplan's own simulator: it is started and spoken "
                   "to in JSON Lines over its stdin/stdout (docs/environments.md). A reply outside the protocol "
                   "exits 2, an environment that dies or stays silent exits 3; the trace is kept.")
@click.option("--environment-timeout", type=click.FloatRange(min=0, min_open=True), default=10.0, show_default=True,
              help="Seconds the environment has to answer each message.")
@allow_domain_mismatch_option
def command(domain, scenario, problem, intended, seed, trace_path, figures_dir, as_json, design, hazards, strategy,
            when, duration, mode, planner, config, route, timeout, no_cache, store, agent_name, world_name,
            allow_domain_mismatch, environment, environment_timeout) -> None:
    """Run the antifragile agent on a scenario; exit 0 when every mission is achieved.

    With no option, runs the paper's robot case study: the oil spill met on the
    first goal sequence, the second sequence that avoids known spills, crosses a
    known one with the small actions and handles a new one at once, and an ice
    patch handled as the same hazard class.

    With --knowledge, the antifragile agent remembers: a second run meets the
    oil spills the first one found as known hazards, and plans around them.

    The route auto translates each game's task with Fast Downward once and keeps
    the translation in a cache on disk (~/.cache/afplan/translations, or
    $XDG_CACHE_HOME/afplan; AFPLAN_CACHE=DIR moves it to DIR/translations): a
    second run of the same files starts warm, and plays exactly as the first.
    --no-cache skips it; delete the folder at any time.

    Examples:

    \b
        afplan run domains/robot/domain.pddl --trace out/robot/trace.jsonl
        afplan run domains/robot/domain.pddl --knowledge out/robot/knowledge.sqlite
    """
    from ..agent.game import load, options_for, run_game
    from ..planning.solve import PlanRequest, Route
    from ..render.account import lines

    from ..authoring.fond import parse_intended

    check_output_file(trace_path, "--trace")
    check_output_dir(figures_dir, "--figures")
    if problem and scenario:
        raise click.UsageError("give --scenario or --problem, not both")
    if environment is not None and design.mechanisms.acts_by == "q-learning":
        raise click.UsageError("--environment: the q-learning designs play afplan's own simulator, through the "
                               "Gymnasium environment")
    sc = load(domain, scenario, allow_domain_mismatch, problem, parse_intended(intended))
    given = Path(domain).resolve()
    used = Path(sc.authored.source.name).resolve() if sc.authored.source else given
    if used != given:
        raise InputError(f"the scenario is for domain {used}, not this one", Loc(sc.path, 1, 1))
    if hazards == "learn" and not sc.authored.hazards:
        # The world would play a hazard-free game: no deviation, so nothing to learn.  (A scenario
        # cannot switch every declared hazard off: its [[hazard]] entries name declared hazards,
        # active from one of its missions, and an empty list means all of them.)
        raise InputError("declares no hazards: --hazards learn has nothing to learn from", Loc(domain, 1, 1))
    trace = hold_trace(trace_path)  # exit 2 when another run holds it; removed again if nothing is written
    opts = options_for(sc, design, Strategy(strategy) if strategy else None,
                       Timing(when) if when else None, Duration(duration) if duration else None,
                       Mode(mode) if mode else None, hazards)
    request = PlanRequest(planner, config, Route(route), timeout)
    use_translation_cache(no_cache)
    listener = None if as_json else (lambda event: [click.echo(line) for line in lines(event)])
    with knowledge_session(store, sc, opts, agent_name, world_name) as memory:
        if opts.mechanisms.acts_by == "q-learning":  # the learner baseline plays through antifragile_pddl.gym
            from ..gym.qlearning import run_q_game

            result = run_q_game(sc, opts, request, seed, trace, listener)
        elif environment is not None:
            from ..environment.external import ExternalEnvironment

            with ExternalEnvironment(sc, environment, seed, environment_timeout) as world:
                result = run_game(sc, opts, request, seed, trace, listener, memory, environment=world)
        else:
            result = run_game(sc, opts, request, seed, trace, listener, memory)
    if figures_dir:
        _figures(sc, opts, request, seed, result, figures_dir)
    code = _exit_code(result)
    if as_json:
        s = result.summary
        emit_json({"exit": int(code), "seed": result.trace.events[0]["seed"],
                   "missions": [_outcome(o) for o in s.missions] if s else None,
                   "visible": list(s.visible) if s else None,
                   "hazards": len([e for e in result.trace.events if e["type"] == "hazard"]),
                   **({} if memory is None else {"memory": {
                       "store": getattr(memory.memory, "where", store), "agent": memory.agent, "run": memory.run, "world": memory.world,
                       "recalled": memory.recalled, "written": memory.written, "unfit": memory.unfit}}),
                   "elapsed_s": round(result.elapsed_s, 3)})
    if memory is not None and memory.unfit:
        note(f"--knowledge: {memory.unfit} recalled facts do not fit this domain and problem (edited since "
             "they were learned?) and were not used")
    if result.stopped is not None:
        note(result.trace.events[-1]["reason"])
    if code is not ExitCode.SUCCESS:
        raise SystemExit(int(code))


def _exit_code(result) -> ExitCode:
    """0 every mission achieved, 1 some not, 3 the planner failed (the run stopped)."""
    if result.stopped is not None:
        return ExitCode.PLANNER_FAILURE
    return ExitCode.SUCCESS if result.all_achieved else ExitCode.NOT_ACHIEVED


def _outcome(o) -> dict:
    return {k: v for k, v in o.__dict__.items()}

def _figures(sc, opts, request, seed, result, figures_dir) -> None:
    """Draw the figures from the run's trace (nothing is re-run); name each file on stderr."""
    from ..render.figures import draw_figures

    for f in draw_figures(result.trace.events, sc, figures_dir):
        note(f"wrote {f}")
