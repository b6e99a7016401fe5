"""``afplan fleet``: N antifragile agents, each its own process and world, sharing one knowledge store."""

from __future__ import annotations

import click

from ..errors import ExitCode
from .common import (cache_option, check_output_dir, design_option, emit_json, json_option, knowledge_option, note,
                     problem_option, scenario_option, seed_option, store_parents, use_translation_cache, world_option)


@click.command("fleet")
@click.argument("domain", type=click.Path(dir_okay=False))
@click.option("--agents", "n", type=click.IntRange(min=1, max=64), default=4, show_default=True,
              help="How many agents (processes).")
@knowledge_option("The store the agents share: an SQLite file (created if missing) or a postgresql:// URL.",
                  required=True)
@scenario_option("Scenario file (TOML). Default: problems/<domain folder>/scenario.toml.")
@problem_option("Play the one-mission scenario of this problem file instead.")
@seed_option("Seed of agent 1's environment (agent i: seed + 7919 (i - 1)); default: the scenario's.")
@design_option("An antifragile design (antifragile, antifragile-<when>-<duration>-<mode>[-<strategy>]).")
@click.option("--run", "run_name", metavar="NAME",
              help="The fleet's run name in the store (default: a fresh one).")
@world_option("The world's name in the store (default: the problem's name).")
@click.option("--no-rotate", is_flag=True, help="Every agent plays the missions in the scenario's order "
                                                 "(default: agent i begins with mission i).")
@click.option("--trace-dir", type=click.Path(file_okay=False), help="Write each agent's trace here (agent-<i>.jsonl).")
@json_option("A JSON summary on stdout instead of the table.")
@cache_option()
def command(domain, n, store, scenario, problem, seed, design, run_name, world_name, no_rotate, trace_dir,
            as_json, no_cache) -> None:
    """Run a fleet of antifragile agents on DOMAIN's scenario, sharing STORE; exit 0 when
    every agent achieves every mission, 1 when some mission failed, 3 when an agent stopped.

    Each agent plays the scenario's world in its own process and environment (its own
    seed) and begins with a different mission.  What one agent learns -- where a hazard
    is, its class, the capabilities that handle it -- the others recall before their next
    mission, and plan around a hazard they have not met.  The agents move in rounds
    (mission r of each), so the same seed gives the same fleet.  Each trace says which
    facts came from which agent ('memory: recalled ... from agent-2').

    Example:

    \b
        afplan fleet domains/robot/domain.pddl --agents 4 --knowledge out/fleet.sqlite
    """
    import uuid

    from ..experiments.fleet import FleetSpec, run_fleet

    if problem and scenario:
        raise click.UsageError("give --scenario or --problem, not both")
    if not design.mechanisms.learns:
        raise click.BadParameter(f"a fleet shares what its agents learn: {design.name} agents learn nothing",
                                 param_hint="--design")
    check_output_dir(trace_dir, "--trace-dir")
    store_parents(store)
    use_translation_cache(no_cache)  # before the agents start: they inherit it
    spec = FleetSpec(domain, n, store, run_name or f"fleet-{uuid.uuid4().hex[:12]}", scenario, problem, seed,
                     design.name, trace_dir, world=world_name, rotate=not no_rotate)

    def progress(e: dict) -> None:
        if as_json:
            return
        if e["type"] == "round":
            note(f"round {e['round']}/{e['rounds']}: {e['agents']} agents go on")
        elif e["type"] == "agent_done":
            note(f"{e['agent']}: {e['achieved']}/{e['missions']} missions achieved"
                 + (f" (stopped: {e['stopped']})" if e["stopped"] else ""))

    if trace_dir:
        from pathlib import Path

        Path(trace_dir).mkdir(parents=True, exist_ok=True)
    results = run_fleet(spec, progress)
    code = _exit_code(results)
    if as_json:
        emit_json({"exit": int(code), "run": spec.run, "agents": [_agent_json(r) for r in results]})
    else:
        for line in _table(results, spec):
            click.echo(line)
    if code is not ExitCode.SUCCESS:
        raise SystemExit(int(code))


def _exit_code(results) -> ExitCode:
    if any(r.stopped for r in results):
        return ExitCode.PLANNER_FAILURE
    return ExitCode.SUCCESS if all(r.achieved == len(r.missions) for r in results) else ExitCode.NOT_ACHIEVED


def _agent_json(r) -> dict:
    return {"agent": r.agent, "seed": r.seed, "achieved": r.achieved, "missions": list(r.missions),
            "hazards": sum(m["hazards"] for m in r.missions), "surprises": sum(m["surprises"] for m in r.missions),
            "recalled": r.recalled, "recalled_from_others": r.recalled_from_others, "written": r.written,
            "unfit": r.unfit, "stopped": r.stopped, "trace": r.trace}


def _table(results, spec) -> list[str]:
    out = [f"afplan fleet: {len(results)} agents sharing {_shown(spec.store)} (run {spec.run})",
           f"{'agent':<10} {'achieved':>9} {'hazards':>8} {'surprises':>10} {'cost':>8} "
           f"{'recalled':>9} {'from others':>12} {'written':>8}"]
    for r in results:
        hz = sum(m["hazards"] for m in r.missions)
        sp = sum(m["surprises"] for m in r.missions)
        cost = sum(m["cost"] for m in r.missions)
        out.append(f"{r.agent:<10} {f'{r.achieved}/{len(r.missions)}':>9} {hz:>8} {sp:>10} {cost:>8g} "
                   f"{r.recalled:>9} {r.recalled_from_others:>12} {r.written:>8}"
                   + (f"  stopped: {r.stopped}" if r.stopped else ""))
    return out


def _shown(store: str) -> str:
    from ..store.base import is_url

    if not is_url(store):
        return store
    from ..store.postgres import mask

    return mask(store)
