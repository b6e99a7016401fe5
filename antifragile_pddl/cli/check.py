"""``afplan check``: the authoring linter."""

from __future__ import annotations

import click

from ..errors import ExitCode
from .common import allow_domain_mismatch_option, emit_json, json_option, note, scenario_option


@click.command("check")
@click.argument("domain", type=click.Path(dir_okay=False))
@click.argument("problem", type=click.Path(dir_okay=False), required=False)
@scenario_option("Also check this scenario file (TOML); its camera is the one the warnings "
                 "about hazards the agent cannot notice count on (without it: no camera).")
@click.option("--strict", is_flag=True, help="Exit 1 when there are warnings.")
@json_option("Findings as a JSON list on stdout.")
@allow_domain_mismatch_option
def command(domain: str, problem: str | None, scenario: str | None, strict: bool, as_json: bool,
            allow_domain_mismatch: bool) -> None:
    """Lint an authored domain (and a problem): partitions, hazards, requirements.

    Each finding is printed on stderr as FILE:LINE:COL: SEVERITY: MESSAGE;
    with --json, the findings are data: a JSON list on stdout, nothing else
    there.  Exit 0 when clean (or only warnings), 1 for warnings with
    --strict, 2 for errors.

    Warnings include a hazard that changes a predicate the agent cannot
    observe (no visible action mentions it, no camera of the --scenario
    sees it), and an effect that adds and deletes the same atom.

    Example:

    \b
        afplan check domains/warehouse/domain.pddl problems/warehouse/p01.pddl
    """
    from ..authoring.declarations import Severity
    from ..authoring.lint import lint

    _, findings = lint(domain, problem, allow_domain_mismatch, scenario)
    errors = sum(f.severity is Severity.ERROR for f in findings)
    warnings = len(findings) - errors
    if as_json:
        emit_json([{"file": f.loc.file if f.loc else None, "line": f.loc.line if f.loc else None,
                    "col": f.loc.col if f.loc else None, "severity": f.severity.value,
                    "message": f.message} for f in findings])
    else:  # findings are diagnostics: stderr, like every other command's (stdout is for data)
        for f in findings:
            click.echo(str(f), err=True)
    note(f"{errors} error{'s' * (errors != 1)}, {warnings} warning{'s' * (warnings != 1)}")
    if errors:
        raise SystemExit(int(ExitCode.BAD_INPUT))
    if warnings and strict:
        raise SystemExit(int(ExitCode.NOT_ACHIEVED))
