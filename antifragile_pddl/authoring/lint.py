"""The authoring linter behind ``afplan check``: every finding, not just the first."""

from __future__ import annotations

from pathlib import Path

from ..errors import InputError, Loc
from ..pddl import model as m
from ..pddl.reader import parse_problem
from ..pddl.sexpr import Source
from .declarations import AuthoredDomain, Finding, Partition, Severity, parse_authored
from .observation import observable_predicates, unlocking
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
         allow_domain_mismatch: bool = False,
         scenario_path: str | Path | None = None) -> tuple[AuthoredDomain | None, list[Finding]]:
    """Read an authored domain (and a problem, and a scenario) and report every finding.

    A problem for another domain is an error (at its ``(:domain X)``), or with
    ``allow_domain_mismatch`` a warning there.  The scenario, when given, is read
    too, and its camera is the one the observation warnings count on (none without).
    """
    try:
        authored = parse_authored(Source.from_path(domain_path))
    except InputError as e:
        return None, [Finding(e.loc, Severity.ERROR, e.message)]
    findings = list(authored.findings)
    findings += _requirements(authored)
    findings += _clashing_effects(authored)
    if problem_path is not None:
        findings += _problem(authored, problem_path, allow_domain_mismatch)
    camera: tuple[str, ...] | None = None
    if scenario_path is not None and not authored.errors():
        camera, found = _scenario(domain_path, scenario_path, allow_domain_mismatch)
        findings += found
    findings += unnoticed_hazards(authored, camera)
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


def _scenario(domain_path: str | Path, scenario_path: str | Path,
              allow_domain_mismatch: bool) -> tuple[tuple[str, ...] | None, list[Finding]]:
    """The scenario's camera, or its first error (the scenario reader stops at it)."""
    from .scenario import read_scenario  # it reads the domain again: only when asked for

    try:
        scenario = read_scenario(scenario_path, domain_path, allow_domain_mismatch)
    except InputError as e:
        return None, [Finding(e.loc, Severity.ERROR, e.message)]
    used = Path(scenario.authored.source.name).resolve() if scenario.authored.source else None
    if used is not None and used != Path(domain_path).resolve():
        return None, [Finding(Loc(str(scenario_path), 1, 1), Severity.ERROR,
                              f"the scenario is for domain {used}, not this one")]
    return scenario.environment.camera, []


def unnoticed_hazards(authored: AuthoredDomain, camera: tuple[str, ...] | None) -> list[Finding]:
    """A warning, at the hazard's declaration, for each predicate a hazard sets or clears that
    the agent neither senses with its visible actions nor sees with the ``camera`` (None: no
    scenario given, no camera) -- the observation model of ``observation.py``, by predicate.
    The Monitor never senses that change (the agent may still believe it, when it identifies
    the strike by what it does sense).  Visibility predicates are the agent's own: exempt."""
    sensed = observable_predicates(authored, authored.actions_in(Partition.VISIBLE)) | set(camera or ())
    own = set(authored.visibility_predicates)
    out = []
    for h in authored.hazards:
        changed: dict[str, set[str]] = {}
        for lit in m.literals(h.effect):
            if lit.atom.predicate not in own and lit.atom.predicate not in sensed:
                changed.setdefault(lit.atom.predicate, set()).add("sets" if isinstance(lit, m.Add) else "clears")
        for pred, verbs in changed.items():
            verb = " and ".join(v for v in ("sets", "clears") if v in verbs)
            out.append(Finding(h.loc, Severity.WARNING, f"hazard '{h.name}' {verb} '{pred}', which no visible "
                               f"action mentions and no camera sees{_assumed(camera)}: {_when(authored, pred)}"))
    return out


def _assumed(camera: tuple[str, ...] | None) -> str:
    return " (no scenario given: no camera assumed)" if camera is None else ""


def _when(authored: AuthoredDomain, pred: str) -> str:
    hidden = unlocking(authored, pred)
    if hidden:
        return f"the agent will not sense it until it unlocks {' or '.join(repr(a) for a in hidden)}"
    return "the agent will never sense it (at best it infers it from a later deviation it explains)"


def _clashing_effects(authored: AuthoredDomain) -> list[Finding]:
    """A warning for each atom an effect both adds and deletes (as written): the add wins
    (``Semantics.apply_effect`` deletes first, then adds, as PDDL 2.1 says), so the delete
    does nothing."""
    out = []
    for where, effect in [*((a.loc, a.effect) for a in authored.domain.actions),
                          *((h.loc, h.effect) for h in authored.hazards)]:
        for atom in sorted(_clashes(effect), key=str):
            out.append(Finding(where, Severity.WARNING, f"effect adds and deletes {atom}: in PDDL the add wins"))
    return out


def _clashes(effect: m.Effect, adds: frozenset = frozenset(), dels: frozenset = frozenset()) -> set[m.Atom]:
    """The atoms added and deleted together: through ``and``, ``when`` and ``forall``, and within
    each outcome of a ``oneof`` or ``probabilistic`` effect (two outcomes never happen together)."""
    added, deleted, choices = set(adds), set(dels), []
    stack = [effect]
    while stack:
        e = stack.pop()
        if isinstance(e, m.Add):
            added.add(e.atom)
        elif isinstance(e, m.Delete):
            deleted.add(e.atom)
        elif isinstance(e, m.AndEffect):
            stack.extend(e.parts)
        elif isinstance(e, (m.When, m.ForallEffect)):
            stack.append(e.effect)
        elif isinstance(e, m.OneOf):
            choices.append(e.outcomes)
        elif isinstance(e, m.Probabilistic):
            choices.append(tuple(o for _, o in e.outcomes))
    out = added & deleted
    for outcomes in choices:
        for o in outcomes:
            out |= _clashes(o, frozenset(added), frozenset(deleted))
    return out
