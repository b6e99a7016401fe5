"""The authoring linter behind ``afplan check``: every finding, not just the first."""

from __future__ import annotations

from pathlib import Path

from ..errors import InputError, Loc
from ..pddl.reader import parse_problem
from ..pddl.sexpr import Source
from .declarations import AuthoredDomain, Finding, Severity, parse_authored
from .requirements import requirements_used

# Flags planners take for granted; the IPC files that omit them are the rule.
_IMPLICIT = {":strips"}
_COVERS = {
    ":adl": {":typing", ":negative-preconditions", ":disjunctive-preconditions", ":equality",
             ":existential-preconditions", ":universal-preconditions", ":conditional-effects"},
    ":quantified-preconditions": {":existential-preconditions", ":universal-preconditions"},
    ":numeric-fluents": {":action-costs"},
    ":fluents": {":action-costs"},
}


def lint(domain_path: str | Path, problem_path: str | Path | None = None,
         allow_domain_mismatch: bool = False) -> tuple[AuthoredDomain | None, list[Finding]]:
    """Read an authored domain (and a problem) and report every finding.

    A problem for another domain is an error (at its ``(:domain X)``), or with
    ``allow_domain_mismatch`` a warning there.
    """
    try:
        authored = parse_authored(Source.from_path(domain_path))
    except InputError as e:
        return None, [Finding(e.loc, Severity.ERROR, e.message)]
    findings = list(authored.findings)
    findings += _requirements(authored)
    if problem_path is not None:
        findings += _problem(authored, problem_path, allow_domain_mismatch)
    findings.sort(key=lambda f: (f.loc.file if f.loc else "", f.loc.line if f.loc else 0,
                                 f.loc.col if f.loc else 0))
    return authored, findings


def _problem(authored: AuthoredDomain, problem_path: str | Path, allow_domain_mismatch: bool) -> list[Finding]:
    try:
        problem = parse_problem(Source.from_path(problem_path), authored.domain, allow_domain_mismatch)
    except InputError as e:
        return [Finding(e.loc, Severity.ERROR, e.message)]
    if problem.domain and problem.domain != authored.domain.name:
        return [Finding(problem.domain_loc or Loc(str(problem_path), 1, 1), Severity.WARNING,
                        f"the problem is for domain '{problem.domain}', the domain file defines "
                        f"'{authored.domain.name}' (read anyway: --allow-domain-mismatch)")]
    return []


def _requirements(authored: AuthoredDomain) -> list[Finding]:
    declared = set(authored.domain.requirements)
    for flag, covered in _COVERS.items():
        if flag in declared:
            declared |= covered
    out = []
    for flag, loc in requirements_used(authored.domain).items():
        if flag not in declared and flag not in _IMPLICIT:
            out.append(Finding(loc, Severity.WARNING,
                               f"uses {flag[1:].replace('-', ' ')} but does not declare '{flag}' "
                               "in :requirements"))
    return out
