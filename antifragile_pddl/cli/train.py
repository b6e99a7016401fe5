"""``afplan train``: episodes with deliberate hazards, the steady state probed before and after."""

from __future__ import annotations

from pathlib import Path

import click

from ..errors import ExitCode, InputError, Loc
from .common import (allow_domain_mismatch_option, cache_option, check_output_file, config_option, emit_json,
                     hazards_option, json_option, knowledge_session, note, problem_option, scenario_option,
                     seed_option, store_options, timeout_option, use_translation_cache)

DEFAULT_JOURNAL = "out/train/journal.jsonl"


@click.command("train")
@click.argument("domain", type=click.Path(dir_okay=False))
@click.option("--schedule", "schedule_path", required=True, type=click.Path(dir_okay=False),
              help="Injection schedule (TOML): [[inject]] tables and a [steady_state] (docs/training.md).")
@scenario_option("Scenario file (TOML). Default: problems/<domain folder>/scenario.toml.")
@problem_option("Play the one-mission scenario of this problem file instead.")
@click.option("--episodes", type=click.IntRange(min=1), default=3, show_default=True,
              help="Episodes to play; episode E plays with seed --seed + E - 1.")
@seed_option("Seed of the first episode.", default=0)
@hazards_option("declared: the agent is told the domain's ;@ hazards; learn: it learns them from "
                "what it observes (docs/learning.md).", default="learn")
@store_options("Knowledge store the injected games learn into, as with 'afplan run --knowledge' "
               "(the control games read it and never write to it).")
@click.option("--journal", "journal_path", type=click.Path(dir_okay=False), default=DEFAULT_JOURNAL,
              show_default=True, help="The journal (JSON Lines, one line an episode, appended as each ends).")
@click.option("--resume", is_flag=True,
              help="Continue the journal: play only the episodes it does not hold (it must be of the same "
                   "schedule, domain, scenario, seed and --hazards).")
@config_option()
@timeout_option()
@cache_option()
@json_option("A JSON summary on stdout.")
@allow_domain_mismatch_option
def command(domain, schedule_path, scenario, problem, episodes, seed, hazards, store, agent_name, world_name,
            journal_path, resume, config, timeout, no_cache, as_json, allow_domain_mismatch) -> None:
    """Train the antifragile agent with deliberate hazards; exit 0 when the steady state held.

    Each episode plays the scenario twice with the same seed: a control game without
    injections, then a game with the schedule's deliberate hazards.  The steady state
    (the schedule's [steady_state]: missions achieved, executed cost against the
    control's) is probed in both; an episode deviated when the injected game misses
    it.  The journal gets one line an episode, as each ends.

    Exit codes: 0 the steady state held in every episode, 1 it deviated in one,
    2 bad input, 3 planner failure.

    Run it again with --resume (and more --episodes) to go on where it stopped.

    Example:

    \b
        afplan train domains/robot/domain.pddl --schedule experiments/schedules/robot-spills.toml --hazards declared --episodes 1 --journal out/train/robot.jsonl
    """
    from ..agent.designs import ANTIFRAGILE
    from ..agent.game import load, options_for
    from ..agent.memory import Session
    from ..authoring.schedule import read_scenario_schedule
    from ..experiments.training import exit_code, train
    from ..planning.solve import PlanRequest, Route

    if problem and scenario:
        raise click.UsageError("give --scenario or --problem, not both")
    check_output_file(journal_path, "--journal")
    journal = Path(journal_path)
    if not resume and journal.exists() and journal.stat().st_size > 0:
        raise InputError("--journal: the journal exists: pass --resume to continue it, or give another "
                         "--journal", Loc(str(journal)))
    sc = load(domain, scenario, allow_domain_mismatch, problem)
    given = Path(domain).resolve()
    used = Path(sc.authored.source.name).resolve() if sc.authored.source else given
    if used != given:
        raise InputError(f"the scenario is for domain {used}, not this one", Loc(sc.path, 1, 1))
    schedule = read_scenario_schedule(schedule_path, sc)
    opts = options_for(sc, ANTIFRAGILE, hazards=hazards)
    request = PlanRequest("fast-downward", config, Route.AUTO, timeout)
    use_translation_cache(no_cache)

    def progress(r: dict) -> None:
        note(f"episode {r['episode']}/{episodes} (seed {r['seed']}): {_line(r)}")

    with knowledge_session(store, sc, opts, agent_name, world_name) as base:
        factory = None if base is None else (
            lambda e: Session(base.memory, base.domain, base.world, base.agent, f"{base.run}#{e}"))
        records = train(sc, schedule, episodes, seed, opts, request, factory, journal_path, progress, resume)
    code = exit_code(records)
    held = sum(1 for r in records if r["status"] == "completed" and not r["deviated"])
    if as_json:
        emit_json({"exit": int(code), "experiment": schedule.path, "journal": str(journal_path),
                   "episodes": len(records), "held": held,
                   "deviated": sum(1 for r in records if r["deviated"]),
                   "failed": sum(1 for r in records if r["status"] == "failed"),
                   "records": records})
    else:
        for r in records:
            click.echo(f"episode {r['episode']} (seed {r['seed']}): {_line(r)}")
        click.echo(f"steady state held in {held} of {len(records)} episodes; journal: {journal_path}")
    if code is not ExitCode.SUCCESS:
        raise SystemExit(int(code))


def _line(r: dict) -> str:
    before, after = r["steady_states"]["before"], r["steady_states"]["after"]
    text = f"before {before['achieved']}/{before['missions']} cost {before['cost']:g}"
    if after is not None:
        text += f", after {after['achieved']}/{after['missions']} cost {after['cost']:g}"
    text += f", {r['injected']} injected of {len(r['hazards'])} hazards"
    if r["status"] == "failed":
        return text + f": failed ({r['error']})"
    return text + (": deviated" if r["deviated"] else ": held")
