"""Read PDDL domains and problems into the model, rejecting bad input with its location.

The reader accepts what real benchmark files contain and the IPC rules allow:
keywords in any case, missing ``:requirements``, requirements used but not
declared (the linter reports those), untyped and typed files, ``(either a b)``
types of parameters and variables (predicates, functions, actions, quantifiers,
hazards: an object of type t matches when t is a subtype of a or of b).  What it
cannot represent faithfully it refuses by name (``:derived``, durative actions,
``either`` for an object, a constant or a type's parent) instead of misreading it.

The text itself is checked in ``sexpr``: UTF-8, ASCII names, at most
``sexpr.MAX_DEPTH`` levels of parentheses; within that depth the recursive
readers below (and every later stage) stay far from Python's recursion limit.

A problem must be for the domain it is read with: ``(:domain X)`` naming
another domain is refused there (Fast Downward refuses such a pair), unless
the caller allows it (``--allow-domain-mismatch``); the written problem then
names the domain it is written for.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from ..errors import InputError
from . import model as m
from .sexpr import Node, SList, Source, Sym, parse

REQUIREMENTS = frozenset(
    ":strips :typing :negative-preconditions :disjunctive-preconditions :equality "
    ":existential-preconditions :universal-preconditions :quantified-preconditions "
    ":conditional-effects :adl :action-costs :numeric-fluents :fluents :object-fluents "
    ":non-deterministic :probabilistic-effects :rewards :derived-predicates "
    ":durative-actions :timed-initial-literals :preferences :constraints".split()
)


def _name(source: Source, node: Node, what: str) -> str:
    if not isinstance(node, Sym):
        raise source.error(node, f"expected {what}, found a list")
    return node.lower()


def _expect_list(source: Source, node: Node, what: str) -> SList:
    if not isinstance(node, SList):
        raise source.error(node, f"expected {what}, found '{node}'")
    return node


def typed_list(source: Source, items: list[Node], variables: bool) -> tuple[m.Typed, ...]:
    """Parse ``a b - t c`` (or ``?a ?b - t``) into typed names; untyped names are objects.

    Variables may have ``(either a b)`` types; names (objects, constants, types) may not.
    """
    out: list[m.Typed] = []
    pending: list[Sym] = []
    i = 0
    while i < len(items):
        it = items[i]
        if isinstance(it, Sym) and it == "-":
            if not pending:
                raise source.error(it, "'-' must follow the names it types")
            if i + 1 >= len(items):
                raise source.error(it, "'-' is not followed by a type")
            type_ = _type(source, items[i + 1], variables)
            out.extend(m.Typed(p.lower(), type_, source.loc(p)) for p in pending)
            pending = []
            i += 2
            continue
        _check_typed_name(source, it, variables)
        pending.append(it)
        i += 1
    out.extend(m.Typed(p.lower(), "object", source.loc(p)) for p in pending)
    return tuple(out)


def _check_typed_name(source: Source, it: Node, variables: bool) -> None:
    if isinstance(it, SList):
        raise source.error(it, "expected a name in a typed list, found a list")
    if variables and not it.startswith("?"):
        raise source.error(it, f"expected a variable (starting with '?'), found '{it}'")
    if not variables and it.startswith("?"):
        raise source.error(it, f"expected a name, found the variable '{it}'")


def _type(source: Source, t: Node, either_allowed: bool) -> str:
    """The type after '-': a name, or (for variables) ``(either NAME ...)``."""
    if isinstance(t, Sym):
        return t.lower()
    head = t[0].lower() if t and isinstance(t[0], Sym) else ""
    if head != "either":
        raise source.error(t, "expected a type name after '-'")
    if not either_allowed:
        raise source.error(t, "an 'either' type is for parameters and variables only "
                           "(an object, a constant or a type has one type)")
    if len(t) < 2:
        raise source.error(t, "'(either)' names no type")
    members: list[str] = []
    for x in t[1:]:
        if not isinstance(x, Sym):
            raise source.error(x, "expected a type name in '(either ...)'")
        if x.lower() not in members:
            members.append(x.lower())
    return members[0] if len(members) == 1 else m.either_type(members)


def check_type(p: m.Typed, type_names: set[str]) -> None:
    """A declared type (every member of an either type declared)."""
    for t in p.alternatives:
        if t not in type_names:
            raise InputError(f"unknown type '{t}'", p.loc)


@dataclass
class Scope:
    """What a formula may refer to: predicates with arities, names, variables in scope."""

    source: Source
    predicates: dict[str, int]
    names: set[str]  # constants (domain) or constants and objects (problem)
    functions: dict[str, int] = field(default_factory=dict)
    variables: frozenset[str] = frozenset()
    what_names: str = "constant"

    @classmethod
    def of_problem(cls, source: Source, domain: m.Domain, names: set[str]) -> "Scope":
        """What a problem's formulas may refer to: the domain's predicates and functions,
        and ``names``, its objects and the domain's constants."""
        return cls(source, {p.name: p.arity for p in domain.predicates}, names,
                   {f.name: len(f.parameters) for f in domain.functions}, what_names="object")

    def nested(self, params: tuple[m.Typed, ...]) -> "Scope":
        return Scope(self.source, self.predicates, self.names, self.functions,
                     self.variables | {p.name for p in params}, self.what_names)

    def term(self, node: Node) -> str:
        t = _name(self.source, node, "a term")
        if t.startswith("?"):
            if t not in self.variables:
                known = " ".join(sorted(self.variables)) or "none"
                raise self.source.error(node, f"undeclared variable '{t}' (in scope: {known})")
        elif t not in self.names and self.what_names != "constant":
            # A domain may name objects its problems declare (first-responders does);
            # parse_problem checks those names once the objects are known.
            raise self.source.error(node, f"unknown {self.what_names} '{t}'")
        return t

    def atom(self, node: SList) -> m.Atom:
        if not node:
            raise self.source.error(node, "empty list where an atom was expected")
        pred = _name(self.source, node[0], "a predicate name")
        args = tuple(self.term(a) for a in node[1:])
        if pred == "=":
            if len(args) != 2:
                raise self.source.error(node, f"'=' takes 2 arguments, given {len(args)}")
        elif pred not in self.predicates:
            raise self.source.error(node[0], f"unknown predicate '{pred}'")
        elif self.predicates[pred] != len(args):
            n = self.predicates[pred]
            raise self.source.error(
                node, f"predicate '{pred}' takes {n} argument{'s' * (n != 1)}, given {len(args)}")
        return m.Atom(pred, args, self.source.loc(node))

    def function_term(self, node: Node) -> m.FunctionTerm:
        lst = _expect_list(self.source, node, "a function term such as (total-cost)")
        if not lst:
            raise self.source.error(node, "empty list where a function term was expected")
        name = _name(self.source, lst[0], "a function name")
        if name not in self.functions:
            raise self.source.error(lst[0], f"unknown function '{name}' (declare it in :functions)")
        args = tuple(self.term(a) for a in lst[1:])
        if self.functions[name] != len(args):
            raise self.source.error(
                lst, f"function '{name}' takes {self.functions[name]} arguments, given {len(args)}")
        return m.FunctionTerm(name, args, self.source.loc(lst))


def formula(scope: Scope, node: Node) -> m.Formula:
    src = scope.source
    lst = _expect_list(src, node, "a formula in parentheses")
    if not lst:
        return m.And((), src.loc(lst))
    head = lst[0].lower() if isinstance(lst[0], Sym) else ""
    loc = src.loc(lst)
    if head == "and":
        return m.And(tuple(formula(scope, p) for p in lst[1:]), loc)
    if head == "or":
        return m.Or(tuple(formula(scope, p) for p in lst[1:]), loc)
    if head == "not":
        if len(lst) != 2:
            raise src.error(lst, f"'not' takes one formula, given {len(lst) - 1}")
        return m.Not(formula(scope, lst[1]), loc)
    if head == "imply":
        if len(lst) != 3:
            raise src.error(lst, "'imply' takes two formulas")
        return m.Imply(formula(scope, lst[1]), formula(scope, lst[2]), loc)
    if head in ("exists", "forall"):
        if len(lst) != 3:
            raise src.error(lst, f"'{head}' takes a parameter list and a formula")
        params = typed_list(src, _expect_list(src, lst[1], "a parameter list"), variables=True)
        body = formula(scope.nested(params), lst[2])
        return (m.Exists if head == "exists" else m.Forall)(params, body, loc)
    if head in ("<", ">", "<=", ">=") or (head == "=" and any(isinstance(a, SList) for a in lst[1:])):
        raise src.error(lst, "numeric conditions are not supported by afplan")
    return scope.atom(lst)


def effect(scope: Scope, node: Node) -> m.Effect:
    src = scope.source
    lst = _expect_list(src, node, "an effect in parentheses")
    if not lst:
        return m.AndEffect((), src.loc(lst))
    head = lst[0].lower() if isinstance(lst[0], Sym) else ""
    loc = src.loc(lst)
    if head == "and":
        return m.AndEffect(tuple(effect(scope, p) for p in lst[1:]), loc)
    if head == "not":
        if len(lst) != 2 or not isinstance(lst[1], SList):
            raise src.error(lst, "'not' in an effect takes one atom")
        return m.Delete(scope.atom(lst[1]), loc)
    if head == "when":
        if len(lst) != 3:
            raise src.error(lst, "'when' takes a condition and an effect")
        return m.When(formula(scope, lst[1]), effect(scope, lst[2]), loc)
    if head == "forall":
        if len(lst) != 3:
            raise src.error(lst, "'forall' takes a parameter list and an effect")
        params = typed_list(src, _expect_list(src, lst[1], "a parameter list"), variables=True)
        return m.ForallEffect(params, effect(scope.nested(params), lst[2]), loc)
    if head == "increase":
        if len(lst) != 3:
            raise src.error(lst, "'increase' takes a function and an amount")
        amount: m.Number | m.FunctionTerm
        if isinstance(lst[2], Sym):
            amount = _number(src, lst[2])
        else:
            amount = scope.function_term(lst[2])
        return m.Increase(scope.function_term(lst[1]), amount, loc)
    if head in ("decrease", "assign", "scale-up", "scale-down"):
        raise src.error(lst, f"numeric effect '{head}' is not supported by afplan (only increase)")
    if head == "oneof":
        return m.OneOf(tuple(effect(scope, p) for p in lst[1:]), loc)
    if head == "probabilistic":
        items = lst[1:]
        if len(items) % 2:
            raise src.error(lst, "'probabilistic' takes probability/effect pairs")
        pairs = tuple((_number(src, items[i]), effect(scope, items[i + 1]))
                      for i in range(0, len(items), 2))
        return m.Probabilistic(pairs, loc)
    return m.Add(scope.atom(lst), loc)


def _number(src: Source, node: Node) -> m.Number:
    if isinstance(node, Sym):
        try:
            return int(node)
        except ValueError:
            try:
                return float(node)
            except ValueError:
                pass
    raise src.error(node, f"expected a number, found '{node}'")


def _sections(src: Source, nodes: list[Node], kind: str) -> tuple[str, list[SList]]:
    """Check the ``(define (KIND NAME) ...)`` frame; return NAME and the sections."""
    if not nodes:
        raise src.error(0, f"empty file: expected '(define ({kind} NAME) ...)'")
    if len(nodes) > 1:
        raise src.error(nodes[1], "unexpected text after the closing parenthesis of 'define'")
    top = nodes[0]
    if not isinstance(top, SList) or not top or not isinstance(top[0], Sym) or top[0].lower() != "define":
        raise src.error(top, f"expected '(define ({kind} NAME) ...)'")
    if len(top) < 2 or not isinstance(top[1], SList) or len(top[1]) != 2 \
            or not isinstance(top[1][0], Sym) or top[1][0].lower() != kind:
        other = "problem" if kind == "domain" else "domain"
        hint = ""
        if len(top) > 1 and isinstance(top[1], SList) and top[1] and isinstance(top[1][0], Sym) \
                and top[1][0].lower() == other:
            hint = f" (this is a {other} file)"
        raise src.error(top[1] if len(top) > 1 else top, f"expected '({kind} NAME)'{hint}")
    name = _name(src, top[1][1], f"a {kind} name")
    sections = []
    for s in top[2:]:
        s = _expect_list(src, s, "a section such as (:predicates ...)")
        if not s or not isinstance(s[0], Sym) or not s[0].startswith(":"):
            raise src.error(s, "expected a section keyword such as ':predicates'")
        sections.append(s)
    return name, sections


def _requirements(src: Source, sec: SList) -> tuple[str, ...]:
    reqs = []
    for r in sec[1:]:
        r_name = _name(src, r, "a requirement")
        if r_name not in REQUIREMENTS:
            raise src.error(r, f"unknown requirement '{r_name}'")
        reqs.append(r_name)
    return tuple(reqs)


_DOMAIN_ORDER = (":requirements", ":types", ":constants", ":predicates", ":functions")


def read_domain(path: str | Path) -> m.Domain:
    return parse_domain(Source.from_path(path))


def parse_domain(src: Source) -> m.Domain:
    name, sections = _sections(src, parse(src), "domain")
    parts = _DomainSections()
    for sec in sections:
        parts.add(src, sec)
    types = _complete_types(parts.types)
    type_names = {"object"} | {t.name for t in types}
    for p in [*parts.constants, *(q for pr in parts.predicates for q in pr.parameters),
              *(q for f in parts.functions for q in f.parameters)]:
        check_type(p, type_names)
    scope = Scope(src, {p.name: p.arity for p in parts.predicates}, {c.name for c in parts.constants},
                  {f.name: len(f.parameters) for f in parts.functions})
    actions: list[m.Action] = []
    for sec in parts.action_nodes:
        a = _action(src, sec, scope, type_names)
        if any(b.name == a.name for b in actions):
            raise src.error(sec[1], f"action '{a.name}' is defined twice")
        actions.append(a)
    return m.Domain(name, parts.requirements, tuple(types), parts.constants, tuple(parts.predicates),
                    tuple(parts.functions), tuple(actions), src.loc(0))


@dataclass
class _DomainSections:
    """The sections of a domain as read, before the actions are."""

    requirements: tuple[str, ...] = ()
    types: list[m.Typed] = field(default_factory=list)
    constants: tuple[m.Typed, ...] = ()
    predicates: list[m.PredicateDecl] = field(default_factory=list)
    functions: list[m.FunctionDecl] = field(default_factory=list)
    action_nodes: list[SList] = field(default_factory=list)
    seen: dict[str, SList] = field(default_factory=dict)

    def add(self, src: Source, sec: SList) -> None:
        key = sec[0].lower()
        if key in self.seen and key != ":action":
            raise src.error(sec, f"section '{key}' appears twice (first at line {src.loc(self.seen[key]).line})")
        self.seen[key] = sec
        if key == ":requirements":
            self.requirements = _requirements(src, sec)
        elif key == ":types":
            self.types = list(typed_list(src, sec[1:], variables=False))
        elif key == ":constants":
            self.constants = typed_list(src, sec[1:], variables=False)
        elif key == ":predicates":
            self.predicates = _predicates(src, sec[1:])
        elif key == ":functions":
            self.functions = _functions(src, sec[1:])
        elif key == ":action":
            self.action_nodes.append(sec)
        elif key in (":derived", ":durative-action", ":constraints"):
            raise src.error(sec, f"'{key}' is not supported by afplan")
        else:
            raise src.error(sec[0], f"unknown domain section '{key}'")


def _predicates(src: Source, items: list[Node]) -> list[m.PredicateDecl]:
    predicates: list[m.PredicateDecl] = []
    for p in items:
        p = _expect_list(src, p, "a predicate declaration such as (at ?x)")
        if not p:
            raise src.error(p, "empty predicate declaration")
        pname = _name(src, p[0], "a predicate name")
        if any(q.name == pname for q in predicates):
            raise src.error(p[0], f"predicate '{pname}' is declared twice")
        predicates.append(m.PredicateDecl(pname, typed_list(src, p[1:], True), src.loc(p)))
    return predicates


def _complete_types(types: list[m.Typed]) -> list[m.Typed]:
    """A parent used but not declared is taken as a type below object, as planners do."""
    out = list(types)
    names = {"object"} | {t.name for t in out}
    for t in out:
        if t.type not in names:
            out.append(m.Typed(t.type, "object", t.loc))
            names.add(t.type)
    return out


def _functions(src: Source, items: list[Node]) -> list[m.FunctionDecl]:
    out: list[m.FunctionDecl] = []
    pending: list[SList] = []
    i = 0
    while i < len(items):
        it = items[i]
        if isinstance(it, Sym) and it == "-":
            if i + 1 >= len(items) or not isinstance(items[i + 1], Sym):
                raise src.error(it, "'-' in :functions must be followed by a type such as 'number'")
            ftype = items[i + 1].lower()
            out.extend(_function_decl(src, f, ftype) for f in pending)
            pending = []
            i += 2
            continue
        pending.append(_expect_list(src, it, "a function declaration such as (total-cost)"))
        i += 1
    out.extend(_function_decl(src, f, "number") for f in pending)
    return out


def _function_decl(src: Source, node: SList, ftype: str) -> m.FunctionDecl:
    if not node:
        raise src.error(node, "empty function declaration")
    return m.FunctionDecl(_name(src, node[0], "a function name"), typed_list(src, node[1:], True),
                          ftype, src.loc(node))


def action_fields(src: Source, sec: SList, allowed: tuple[str, ...], what: str) -> tuple[str, dict[str, Node]]:
    """Split ``(:action NAME :key value ...)`` into its name and keyed parts."""
    if len(sec) < 2:
        raise src.error(sec, f"{what} has no name")
    aname = _name(src, sec[1], f"the {what} name")
    fields: dict[str, Node] = {}
    i = 2
    while i < len(sec):
        k = sec[i]
        if not isinstance(k, Sym) or not k.startswith(":"):
            raise src.error(k, f"expected a keyword such as {allowed[0]} in {what} '{aname}'")
        key = k.lower()
        if key not in allowed:
            raise src.error(k, f"unknown keyword '{key}' in {what} '{aname}' (allowed: {' '.join(allowed)})")
        if key in fields:
            raise src.error(k, f"'{key}' given twice in {what} '{aname}'")
        if i + 1 >= len(sec):
            raise src.error(k, f"'{key}' has no value in {what} '{aname}'")
        fields[key] = sec[i + 1]
        i += 2
    return aname, fields


def _action(src: Source, sec: SList, scope: Scope, type_names: set[str]) -> m.Action:
    aname, fields = action_fields(src, sec, (":parameters", ":precondition", ":effect"), "action")
    params: tuple[m.Typed, ...] = ()
    if ":parameters" in fields:
        params = typed_list(src, _expect_list(src, fields[":parameters"], "a parameter list"), True)
        check_parameters(src, params, type_names)
    inner = scope.nested(params)
    pre = formula(inner, fields[":precondition"]) if ":precondition" in fields else m.TRUE
    eff = effect(inner, fields[":effect"]) if ":effect" in fields else m.NO_EFFECT
    return m.Action(aname, params, pre, eff, src.loc(sec))


def check_parameters(src: Source, params: tuple[m.Typed, ...], type_names: set[str]) -> None:
    seen: set[str] = set()
    for p in params:
        if p.name in seen:
            raise InputError(f"parameter '{p.name}' is declared twice", p.loc)
        seen.add(p.name)
        check_type(p, type_names)


def read_problem(path: str | Path, domain: m.Domain, allow_domain_mismatch: bool = False) -> m.Problem:
    """Read a problem for ``domain``; its ``(:domain X)`` must name it unless allowed otherwise."""
    return parse_problem(Source.from_path(path), domain, allow_domain_mismatch)


def parse_problem(src: Source, domain: m.Domain, allow_domain_mismatch: bool = False) -> m.Problem:
    nodes = parse(src)
    name, sections = _sections(src, nodes, "problem")
    parts = _ProblemSections()
    for sec in sections:
        parts.add(src, sec)
    if parts.goal is None:
        raise src.error(nodes[0], "the problem has no ':goal' section")
    dname, domain_loc = _problem_domain(src, parts.domain, domain, allow_domain_mismatch)
    names = _object_names(domain, parts.objects)
    implicit = _implicit_objects(domain, names)
    names |= {o.name for o in implicit}
    scope = Scope.of_problem(src, domain, names)
    init, numeric = _init(src, scope, parts.init)
    goal = formula(scope, parts.goal[1])
    metric = _metric(src, scope, parts.metric) if parts.metric is not None else None
    return m.Problem(name, dname, parts.requirements, parts.objects + implicit, init, numeric, goal, metric,
                     src.loc(0), domain_loc)


@dataclass
class _ProblemSections:
    """The sections of a problem as found, before they are read against the domain."""

    domain: SList | None = None
    requirements: tuple[str, ...] = ()
    objects: tuple[m.Typed, ...] = ()
    init: SList | None = None
    goal: SList | None = None
    metric: SList | None = None
    seen: dict[str, SList] = field(default_factory=dict)

    def add(self, src: Source, sec: SList) -> None:
        key = sec[0].lower()
        if key in self.seen:
            raise src.error(sec, f"section '{key}' appears twice")
        self.seen[key] = sec
        if key == ":domain":
            if len(sec) != 2:
                raise src.error(sec, "expected '(:domain NAME)'")
            self.domain = sec
        elif key == ":requirements":
            self.requirements = _requirements(src, sec)
        elif key == ":objects":
            self.objects = typed_list(src, sec[1:], variables=False)
        elif key == ":init":
            self.init = sec
        elif key == ":goal":
            if len(sec) != 2:
                raise src.error(sec, "expected '(:goal FORMULA)'")
            self.goal = sec
        elif key == ":metric":
            self.metric = sec
        else:
            raise src.error(sec[0], f"unknown problem section '{key}'")


def _problem_domain(src: Source, sec: SList | None, domain: m.Domain, allow_mismatch: bool):
    """The domain name the problem gives, and where; refused when it is not ``domain``'s."""
    if sec is None:
        return "", None
    dname = _name(src, sec[1], "a domain name")
    if dname != domain.name and not allow_mismatch:
        raise src.error(sec[1], f"the problem is for domain '{dname}', but the domain file defines "
                        f"'{domain.name}' (Fast Downward refuses the pair; --allow-domain-mismatch "
                        "reads it anyway)")
    return dname, src.loc(sec[1])


def _object_names(domain: m.Domain, objects: tuple[m.Typed, ...]) -> set[str]:
    """The names a problem may use: the domain's constants and its objects (each once)."""
    type_names = {"object"} | {t.name for t in domain.types}
    constants = {c.name for c in domain.constants}
    names = set(constants)
    for o in objects:
        check_type(o, type_names)
        if o.name in constants:
            raise InputError(f"object '{o.name}' is already a constant of domain '{domain.name}'", o.loc)
        if o.name in names:
            first = next(x for x in objects if x.name == o.name).loc
            raise InputError(f"object '{o.name}' is declared twice (first at {first.line}:{first.col})",
                             o.loc)
        names.add(o.name)
    return names


def _metric(src: Source, scope: Scope, node: SList) -> m.Metric:
    if len(node) != 3 or not isinstance(node[1], Sym) or node[1].lower() not in ("minimize", "maximize"):
        raise src.error(node, "expected '(:metric minimize (total-cost))'")
    return m.Metric(node[1].lower(), scope.function_term(node[2]), src.loc(node))


def _implicit_objects(domain: m.Domain, names: set[str]) -> tuple[m.Typed, ...]:
    """Names a domain's actions use as constants but nobody declares (FOND first-responders'
    ``hurt`` and ``healthy``): objects of the problem, of the type of the predicate argument
    where each first appears, as Fast Downward's translator takes them."""
    decl = {p.name: p for p in domain.predicates}
    found: dict[str, m.Typed] = {}
    for a in domain.actions:
        for atom in (*m.atoms_of(a.precondition), *m.atoms_of(a.effect)):
            for i, arg in enumerate(atom.args):
                if arg.startswith("?") or arg in names or arg in found:
                    continue
                p = decl.get(atom.predicate)
                found[arg] = m.Typed(arg, p.parameters[i].type if p and i < len(p.parameters) else "object",
                                     atom.loc)
    return tuple(found.values())


def _init(src: Source, scope: Scope, sec: SList | None):
    atoms: list[m.Atom] = []
    numeric: list[tuple[m.FunctionTerm, m.Number]] = []
    if sec is None:
        return (), ()
    preds, names = scope.predicates, scope.names
    for it in sec[1:]:
        if not isinstance(it, SList) or not it or not isinstance(it[0], Sym):
            raise src.error(it, "expected a ground atom such as (at a b) in ':init'")
        head = it[0].lower()
        if head == "=":
            if len(it) != 3 or not isinstance(it[1], SList):
                raise src.error(it, "expected '(= (function args) number)' in ':init'")
            numeric.append((scope.function_term(it[1]), _number(src, it[2])))
            continue
        if head == "not":
            continue  # closed world: a negative initial literal says nothing new
        args = tuple(a.lower() if isinstance(a, Sym) else a for a in it[1:])
        # The fast path: a declared predicate of the right arity over known objects.
        if preds.get(head) != len(args) or not all(isinstance(a, str) and a in names for a in args):
            for a in it[1:]:
                if isinstance(a, Sym) and a.startswith("?"):
                    raise src.error(a, f"expected an object in ':init', found the variable '{a}'")
            scope.atom(it)  # raises the precise error
            raise src.error(it, "expected a ground atom in ':init'")
        atoms.append(m.Atom(head, args))
    return tuple(atoms), tuple(numeric)
