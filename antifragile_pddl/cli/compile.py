"""``afplan compile``: an authored domain and problem to plain PDDL."""

from __future__ import annotations

import click

from ..authoring.compiler import HIDDEN_PENALTY, ActionSet, compile_task
from ..authoring.declarations_writer import write_authored
from ..pddl.writer import write_domain, write_problem
from .common import allow_domain_mismatch_option, check_output_dir, intended_option, load_task, note, write_files


@click.command("compile")
@click.argument("domain", type=click.Path(dir_okay=False))
@click.argument("problem", type=click.Path(dir_okay=False))
@click.option("-o", "--output", "outdir", required=True, type=click.Path(file_okay=False),
              help="Directory for domain.pddl and problem.pddl.")
@click.option("--actions", "action_set", type=click.Choice([a.value for a in ActionSet]),
              default=ActionSet.VISIBLE.value, show_default=True,
              help="visible: the visible actions only; costs: visible and hidden actions with "
                   "empowering, hidden steps penalised; all: every action, no visibility predicates.")
@click.option("--penalty", type=click.IntRange(1), default=HIDDEN_PENALTY, show_default=True,
              help="Extra cost of a hidden step (--actions costs).")
@click.option("--no-project", is_flag=True,
              help="Keep predicates no visible action mentions (--actions visible).")
@intended_option
@allow_domain_mismatch_option
def command(domain: str, problem: str, outdir: str, action_set: str, penalty: int, no_project: bool,
            intended: tuple[str, ...], allow_domain_mismatch: bool) -> None:
    """Compile visibility predicates into plain PDDL any planner runs.

    Writes OUTPUT/domain.pddl and OUTPUT/problem.pddl.  For a FOND domain (oneof)
    also OUTPUT/determinised.pddl: the afplan domain it is read as, each
    non-deterministic action with its intended outcome and ;@ hazard declarations
    for the others.

    Example:

    \b
        afplan compile domains/warehouse/domain.pddl problems/warehouse/p01.pddl -o out/warehouse
    """
    check_output_dir(outdir, "-o/--output")
    authored, prob = load_task(domain, problem, allow_domain_mismatch, intended)
    assert prob is not None
    task = compile_task(authored, prob, ActionSet(action_set), penalty=penalty, project=not no_project)
    files = {"domain.pddl": write_domain(task.domain), "problem.pddl": write_problem(task.problem, task.domain)}
    if _is_fond(domain):
        files["determinised.pddl"] = write_authored(authored, f"{domain} determinised by afplan: each "
                                                    "non-deterministic action's other outcomes are hazards")
    write_files(outdir, files)
    note(f"wrote {outdir}/domain.pddl ({len(task.domain.actions)} actions, "
         f"{len(task.domain.predicates)} predicates) and {outdir}/problem.pddl "
         f"[{action_set} actions]" + (f"; {outdir}/determinised.pddl ({len(authored.hazards)} hazards)"
                                      if "determinised.pddl" in files else ""))


def _is_fond(domain: str) -> bool:
    from ..authoring.fond import is_nondeterministic
    from ..pddl.reader import parse_domain
    from ..pddl.sexpr import Source

    return is_nondeterministic(parse_domain(Source.from_path(domain)))
