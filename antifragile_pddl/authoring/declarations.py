"""The afplan declarations of an authored domain: action partitions and hazard schemas.

Declarations are S-expressions in comment lines that start with ``;@``, so the
authored file stays plain PDDL for every other tool::

    ;@ (:visible move turn)
    ;@ (:hidden small-move (small-turn :cost 3))
    ;@ (:empowering (enable-fine-sensors :makes-visible (small-move small-turn) :cost 2))
    ;@ (:hazard oil-slip
    ;@    :parameters (?c ?n - cell)
    ;@    :triggers (move turn)
    ;@    :source (and (robot-at ?c) (oil ?c) (slide ?c ?n))
    ;@    :effect (and (not (robot-at ?c)) (robot-at ?n))
    ;@    :class slippery)

An action no declaration names is visible, so a file without declarations is an
all-visible domain.  Every visible and hidden action ``a`` is gated by the
visibility predicate ``visible-a`` (or the one its ``:visibility`` names).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field, replace
from functools import cached_property
from pathlib import Path

from ..errors import InputError, Loc
from ..pddl import model as m
from ..pddl.reader import Scope, action_fields, check_parameters, effect, formula, parse_domain, typed_list
from ..pddl.sexpr import Node, SList, Source, Sym, parse_declarations
from .hazards import HazardSchema


class Partition(enum.Enum):
    VISIBLE = "visible"
    HIDDEN = "hidden"
    EMPOWERING = "empowering"


class Severity(enum.Enum):
    ERROR = "error"
    WARNING = "warning"


@dataclass(frozen=True)
class Finding:
    """One problem found in an authored file, as the linter reports it."""

    loc: Loc | None
    severity: Severity
    message: str

    def __str__(self) -> str:
        where = f"{self.loc}: " if self.loc else ""
        return f"{where}{self.severity.value}: {self.message}"


@dataclass(frozen=True)
class ActionRole:
    """The partition an action is in, with the cost of supporting it."""

    action: str
    partition: Partition
    support_cost: int = 1
    visibility: str | None = None  # the visibility predicate (visible and hidden actions)
    makes_visible: tuple[str, ...] = ()  # the actions an empowering action makes visible
    loc: Loc | None = field(default=None, compare=False)


@dataclass(frozen=True)
class AuthoredDomain:
    """A domain as its author wrote it: plain PDDL plus the afplan declarations."""

    domain: m.Domain
    roles: tuple[ActionRole, ...]  # one per action, in the domain's order
    hazards: tuple[HazardSchema, ...] = ()
    findings: tuple[Finding, ...] = ()
    source: Source | None = field(default=None, compare=False, repr=False)

    def role(self, action: str) -> ActionRole:
        for r in self.roles:
            if r.action == action:
                return r
        raise KeyError(action)

    def actions_in(self, partition: Partition) -> tuple[str, ...]:
        return tuple(r.action for r in self.roles if r.partition is partition)

    @property
    def visibility_predicates(self) -> tuple[str, ...]:
        """Every visibility predicate, in the order of first use."""
        return tuple(dict.fromkeys(r.visibility for r in self.roles if r.visibility))

    def made_visible_by(self, action: str) -> tuple[str, ...]:
        """The visibility predicates executing ``action`` sets: an empowering action's
        ``:makes-visible`` (empowering makes visible: its one home)."""
        role = self.role(action)
        if role.partition is not Partition.EMPOWERING:
            return ()
        return tuple(self.role(t).visibility for t in role.makes_visible)

    def split_visibility(self, state) -> tuple[frozenset[m.Atom], frozenset[str]]:
        """A state's world atoms, and the visibility predicates it holds (the agent's own)."""
        vis = self._visibility_set
        world = frozenset(a for a in state if a.predicate not in vis)
        return world, frozenset(a.predicate for a in state if a.predicate in vis)

    def is_visibility(self, predicate: str) -> bool:
        return predicate in self._visibility_set

    @cached_property
    def _visibility_set(self) -> frozenset[str]:
        return frozenset(self.visibility_predicates)

    def initially_visible(self) -> frozenset[str]:
        """The visibility predicates true at the start: those of the visible actions."""
        return frozenset(r.visibility for r in self.roles
                         if r.partition is Partition.VISIBLE and r.visibility)

    @property
    def fluent_predicates(self) -> frozenset[str]:
        """The predicates some action or hazard changes (visibility predicates aside): the
        rest are static facts of the world."""
        preds = {a.predicate for act in self.domain.actions for a in m.changed_atoms(act.effect)}
        preds |= {p for h in self.hazards for p in h.changed_predicates}
        return frozenset(preds - set(self.visibility_predicates))

    def hazard(self, name: str) -> HazardSchema:
        for h in self.hazards:
            if h.name == name:
                return h
        raise KeyError(name)

    def errors(self) -> list[Finding]:
        return [f for f in self.findings if f.severity is Severity.ERROR]


def read_authored(path: str | Path, intended: dict[str, int] | None = None) -> AuthoredDomain:
    """Read an authored domain; raise the first error (use ``lint`` to see them all).

    A FOND domain (``oneof``, ``probabilistic``) is read determinised: each such
    action's ``intended`` outcome (default the first) is its effect, the others are
    hazards bound to it (``fond.py``)."""
    authored = parse_authored(Source.from_path(path))
    errors = authored.errors()
    if errors:
        raise InputError(errors[0].message, errors[0].loc)
    return determinised(authored, intended)


def determinised(authored: AuthoredDomain, intended: dict[str, int] | None = None) -> AuthoredDomain:
    """``authored`` with each FOND action's ``intended`` outcome as its effect and its other
    outcomes as hazards bound to it (``fond.determinise``); a deterministic domain as it is."""
    from . import fond

    if not fond.is_nondeterministic(authored.domain) and not intended:
        return authored
    domain, outcomes = fond.determinise(authored.domain, intended)
    return replace(authored, domain=domain, hazards=authored.hazards + outcomes)


def parse_authored(src: Source) -> AuthoredDomain:
    domain = parse_domain(src)
    return _Declarations(src, domain).read()


def read_hazards(text: str, authored: AuthoredDomain, name: str = "<hazards>") -> tuple[HazardSchema, ...]:
    """The ``;@ (:hazard ...)`` declarations of ``text`` read as ``read_authored`` reads them in a
    domain file, against ``authored``'s domain and visibility predicates; InputError for the first
    one that does not parse or fit (an unknown predicate, type or trigger, a name declared twice,
    or one of ``authored``'s own hazards), or for a declaration that is not a hazard."""
    src = Source(name, text)
    reader = _Declarations(src, authored.domain)
    reader.hazards = list(authored.hazards)
    for node in parse_declarations(src):
        if not isinstance(node, SList) or not node or not isinstance(node[0], Sym) or node[0].lower() != ":hazard":
            raise src.error(node, "expected a hazard declaration '(:hazard NAME ...)'")
        reader.hazard(node, authored.roles)
    errors = [f for f in reader.findings if f.severity is Severity.ERROR]
    if errors:
        raise InputError(errors[0].message, errors[0].loc)
    return tuple(reader.hazards[len(authored.hazards):])


def visibility_name(action: str) -> str:
    return f"visible-{action}"


class _Declarations:
    """Reads the ``;@`` declarations of one file, collecting findings as it goes."""

    def __init__(self, src: Source, domain: m.Domain):
        self.src, self.domain = src, domain
        self.findings: list[Finding] = []
        self.entries: dict[str, tuple[Partition, SList | Sym, dict[str, Node]]] = {}
        self.hazards: list[HazardSchema] = []
        self.hazard_nodes: list[SList] = []

    def finding(self, node: Node | Loc | None, severity: Severity, message: str) -> None:
        loc = node if isinstance(node, Loc) or node is None else self.src.loc(node)
        self.findings.append(Finding(loc, severity, message))

    def read(self) -> AuthoredDomain:
        for node in parse_declarations(self.src):
            if not isinstance(node, SList) or not node or not isinstance(node[0], Sym):
                self.finding(node, Severity.ERROR, "expected a declaration such as '(:hidden ACTION ...)'")
                continue
            key = node[0].lower()
            if key in (":visible", ":hidden", ":empowering"):
                self.partition(Partition(key[1:]), node)
            elif key == ":hazard":
                self.hazard_nodes.append(node)
            else:
                self.finding(node[0], Severity.ERROR, f"unknown declaration '{key}' "
                             "(known: :visible :hidden :empowering :hazard)")
        roles = self.roles()
        self.check_visibility(roles)
        for node in self.hazard_nodes:
            self.hazard(node, roles)
        self.check_reachable_visibility(roles)
        return AuthoredDomain(self.domain, roles, tuple(self.hazards), tuple(self.findings), self.src)

    # ------------------------------------------------------------ partitions

    def partition(self, part: Partition, node: SList) -> None:
        names = {a.name for a in self.domain.actions}
        for entry in node[1:]:
            head = entry[0] if isinstance(entry, SList) and entry else entry
            if not isinstance(head, Sym):
                self.finding(entry, Severity.ERROR, "expected an action name or (ACTION :key value ...)")
                continue
            name = head.lower()
            if name not in names:
                self.finding(head, Severity.ERROR, f"unknown action '{name}' in ({node[0].lower()} ...)")
                continue
            options = self.options(entry, part) if isinstance(entry, SList) else {}
            if options is None:
                continue
            if name in self.entries:
                first_part, first, _ = self.entries[name]
                line = self.src.loc(first).line
                if first_part is part:
                    self.finding(head, Severity.WARNING,
                                 f"action '{name}' is declared {part.value} twice (first at line {line})")
                else:
                    self.finding(head, Severity.ERROR, f"action '{name}' is declared both "
                                 f"{first_part.value} (line {line}) and {part.value}")
                continue
            self.entries[name] = (part, head, options)

    def options(self, entry: SList, part: Partition) -> dict[str, Node] | None:
        allowed = {":cost"} | ({":makes-visible"} if part is Partition.EMPOWERING else {":visibility"})
        opts: dict[str, Node] = {}
        items = entry[1:]
        for i in range(0, len(items), 2):
            k = items[i]
            if not isinstance(k, Sym) or k.lower() not in allowed:
                self.finding(k, Severity.ERROR, f"unexpected '{k if isinstance(k, Sym) else '(...)'}' "
                             f"in a {part.value} entry (allowed: {' '.join(sorted(allowed))})")
                return None
            if i + 1 >= len(items):
                self.finding(k, Severity.ERROR, f"'{k.lower()}' has no value")
                return None
            opts[k.lower()] = items[i + 1]
        return opts

    def roles(self) -> tuple[ActionRole, ...]:
        roles = []
        for a in self.domain.actions:
            part, head, opts = self.entries.get(a.name, (Partition.VISIBLE, None, {}))
            cost = self.cost(opts.get(":cost"))
            loc = self.src.loc(head) if head is not None else a.loc
            if part is Partition.EMPOWERING:
                targets = self.targets(a.name, opts.get(":makes-visible"))
                roles.append(ActionRole(a.name, part, cost, None, targets, loc))
            else:
                vis = opts.get(":visibility")
                pred = vis.lower() if isinstance(vis, Sym) else visibility_name(a.name)
                if vis is None and head is None:
                    # An undeclared action gets a name of its own, so plain PDDL -- afplan's
                    # own compiled output among it -- reads as an all-visible domain.
                    pred = self.fresh(pred)
                if vis is not None and not isinstance(vis, Sym):
                    self.finding(vis, Severity.ERROR, "':visibility' takes a predicate name")
                roles.append(ActionRole(a.name, part, cost, pred, (), loc))
        return tuple(roles)

    def fresh(self, name: str) -> str:
        taken = {p.name for p in self.domain.predicates}
        k, candidate = 1, name
        while candidate in taken:
            k += 1
            candidate = f"{name}-{k}"
        return candidate

    def cost(self, node: Node | None) -> int:
        if node is None:
            return 1
        if isinstance(node, Sym) and node.isdigit():
            return int(node)
        self.finding(node, Severity.ERROR, "':cost' takes a non-negative integer")
        return 1

    def targets(self, empowering: str, node: Node | None) -> tuple[str, ...]:
        if node is None:
            return ()
        items = list(node) if isinstance(node, SList) else [node]
        names = {a.name for a in self.domain.actions}
        out = []
        for it in items:
            if not isinstance(it, Sym) or it.lower() not in names:
                self.finding(it, Severity.ERROR, f"'{empowering}' makes visible an unknown action '{it}'")
                continue
            kind, _, _ = self.entries.get(it.lower(), (Partition.VISIBLE, None, {}))
            if kind is Partition.EMPOWERING:
                self.finding(it, Severity.ERROR, f"'{it.lower()}' is empowering: only visible and "
                             "hidden actions have visibility predicates")
                continue
            out.append(it.lower())
        return tuple(out)

    def check_visibility(self, roles: tuple[ActionRole, ...]) -> None:
        declared = {p.name: p for p in self.domain.predicates}
        for r in roles:
            if r.visibility and r.visibility in declared:
                self.finding(r.loc, Severity.ERROR, f"visibility predicate '{r.visibility}' of action "
                             f"'{r.action}' clashes with a predicate the domain declares "
                             f"(line {declared[r.visibility].loc.line if declared[r.visibility].loc else '?'}); "
                             "name another with ':visibility'")
            if r.partition is Partition.EMPOWERING and not r.makes_visible:
                self.finding(r.loc, Severity.WARNING,
                             f"empowering action '{r.action}' makes nothing visible (add ':makes-visible')")

    def check_reachable_visibility(self, roles: tuple[ActionRole, ...]) -> None:
        by_action = {r.action: r for r in roles}
        gained = {by_action[t].visibility for r in roles for t in r.makes_visible}
        for h in self.hazards:
            gained |= {e.atom.predicate for e in _adds(h.effect)}
        for r in roles:
            if r.partition is Partition.HIDDEN and r.visibility not in gained:
                self.finding(r.loc, Severity.WARNING, f"hidden action '{r.action}' can never become "
                             f"visible: no empowering action or hazard sets '{r.visibility}'")

    # ------------------------------------------------------------ hazards

    def hazard(self, node: SList, roles: tuple[ActionRole, ...]) -> None:
        src = self.src
        try:
            name, fields = action_fields(src, node, (":parameters", ":triggers", ":source", ":effect", ":class",
                                                     ":probability"), "hazard")
            if any(h.name == name for h in self.hazards):
                raise src.error(node[1], f"hazard '{name}' is declared twice")
            for required in (":source", ":effect"):
                if required not in fields:
                    raise src.error(node, f"hazard '{name}' has no '{required}'")
            params: tuple[m.Typed, ...] = ()
            if ":parameters" in fields:
                plist = fields[":parameters"]
                if not isinstance(plist, SList):
                    raise src.error(plist, "expected a parameter list")
                params = typed_list(src, plist, variables=True)
                check_parameters(src, params, {"object"} | {t.name for t in self.domain.types})
            preds = {p.name: p.arity for p in self.domain.predicates}
            preds.update({v: 0 for v in (r.visibility for r in roles) if v})
            scope = Scope(src, preds, {c.name for c in self.domain.constants},
                          {f.name: len(f.parameters) for f in self.domain.functions}).nested(params)
            source = formula(scope, fields[":source"])
            eff = effect(scope, fields[":effect"])
            triggers, bound = self.triggers(fields.get(":triggers"), params)
            cls = fields.get(":class")
            if cls is not None and not isinstance(cls, Sym):
                raise src.error(cls, "':class' takes a name")
            self.hazards.append(HazardSchema(name, params, source, eff, triggers,
                                             cls.lower() if cls is not None else None, src.loc(node),
                                             bound, self.probability(fields.get(":probability"))))
        except InputError as e:
            self.finding(e.loc, Severity.ERROR, e.message)

    def triggers(self, node: Node | None, params: tuple[m.Typed, ...]
                 ) -> tuple[tuple[str, ...] | None, tuple[tuple[str, tuple[str, ...]], ...]]:
        """The trigger names, and the bound ones' argument terms: ``(move ?c ?n)``."""
        if node is None:
            return None, ()
        if not isinstance(node, SList):
            raise self.src.error(node, "':triggers' takes a list of action names")
        actions = {a.name: a for a in self.domain.actions}
        out, bound = [], []
        for it in node:
            head = it[0] if isinstance(it, SList) and len(it) else it
            if not isinstance(head, Sym) or head.lower() not in actions:
                raise self.src.error(head, f"unknown action '{head}' in ':triggers'")
            if head.lower() in out:
                raise self.src.error(head, f"action '{head}' is named twice in ':triggers'")
            out.append(head.lower())
            if isinstance(it, SList):
                bound.append((head.lower(), self.trigger_terms(it, actions[head.lower()], params)))
        return tuple(out), tuple(bound)

    def trigger_terms(self, node: SList, action: m.Action, params: tuple[m.Typed, ...]) -> tuple[str, ...]:
        names = {p.name for p in params}
        constants = {c.name for c in self.domain.constants}
        terms = node[1:]
        if len(terms) != len(action.parameters):
            raise self.src.error(node, f"trigger '{action.name}' takes {len(action.parameters)} "
                                       f"argument(s), not {len(terms)}")
        for t in terms:
            if not isinstance(t, Sym) or (t.lower() not in names and t.lower() not in constants):
                raise self.src.error(t, f"'{t}' in a trigger is neither a parameter of the hazard nor a constant")
        return tuple(t.lower() for t in terms)

    def probability(self, node: Node | None) -> float | None:
        if node is None:
            return None
        try:
            value = float(str(node)) if isinstance(node, Sym) else None
        except ValueError:
            value = None
        if value is None or not 0 < value <= 1:
            raise self.src.error(node, "':probability' takes a number in (0, 1]")
        return value


def _adds(e: m.Effect):
    for part in m.effect_parts(e):
        if isinstance(part, m.Add):
            yield part
        elif isinstance(part, (m.When, m.ForallEffect)):
            yield from _adds(part.effect)
        elif isinstance(part, m.OneOf):
            for o in part.outcomes:
                yield from _adds(o)
