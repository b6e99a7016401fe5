"""Fast Downward's translated task (the SAS+ file, format version 3): read and write it.

A variable's values are named by the translator: ``Atom at(c0_1)``,
``NegatedAtom fine-sensors-on()`` or ``<none of those>``.  An operator has
prevail conditions (var = value), effects (conditions, var, value before or
-1, value after) and a cost; a rule derives an axiom variable's value.
https://www.fast-downward.org/TranslatorOutputFormat
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import InternalError
from ..pddl import model as m

Fact = tuple[int, int]  # (variable, value)


@dataclass(frozen=True)
class Variable:
    name: str
    axiom_layer: int
    values: tuple[str, ...]


@dataclass(frozen=True)
class SasEffect:
    conditions: tuple[Fact, ...]
    var: int
    pre: int  # -1: any value
    post: int


@dataclass(frozen=True)
class Operator:
    name: str  # "move c0_0 c0_1 east"
    prevail: tuple[Fact, ...]
    effects: tuple[SasEffect, ...]
    cost: int

    @property
    def schema(self) -> str:
        return self.name.split(" ", 1)[0]

    @property
    def args(self) -> tuple[str, ...]:
        return tuple(self.name.split()[1:])

    @property
    def precondition(self) -> tuple[Fact, ...]:
        return self.prevail + tuple((e.var, e.pre) for e in self.effects if e.pre != -1)


@dataclass(frozen=True)
class Rule:
    conditions: tuple[Fact, ...]
    var: int
    old: int
    new: int


@dataclass(frozen=True)
class SasTask:
    metric: bool
    variables: tuple[Variable, ...]
    mutexes: tuple[tuple[Fact, ...], ...]
    init: tuple[int, ...]
    goal: tuple[Fact, ...]
    operators: tuple[Operator, ...]
    rules: tuple[Rule, ...]


def value_atom(value: str) -> tuple[m.Atom, bool] | None:
    """The atom a value names and whether it holds (``NegatedAtom``), or None (``<none of those>``)."""
    if value.startswith("Atom "):
        positive, text = True, value[5:]
    elif value.startswith("NegatedAtom "):
        positive, text = False, value[12:]
    else:
        return None
    name, _, rest = text.partition("(")
    args = tuple(a.strip() for a in rest.rstrip(")").split(",") if a.strip())
    return m.Atom(name, args), positive


class _Lines:
    def __init__(self, text: str):
        self.lines = text.splitlines()
        self.i = 0

    def next(self) -> str:
        if self.i >= len(self.lines):
            raise InternalError("the translated task ends early")
        line = self.lines[self.i]
        self.i += 1
        return line

    def ints(self) -> list[int]:
        return [int(x) for x in self.next().split()]

    def expect(self, word: str) -> None:
        line = self.next()
        if line != word:
            raise InternalError(f"translated task: expected {word!r} at line {self.i}, read {line!r}")


def read_sas(text: str) -> SasTask:
    r = _Lines(text)
    r.expect("begin_version")
    if r.next() != "3":
        raise InternalError("translated task: only SAS format version 3 is read")
    r.expect("end_version")
    r.expect("begin_metric")
    metric = r.next() == "1"
    r.expect("end_metric")
    variables = []
    for _ in range(int(r.next())):
        r.expect("begin_variable")
        name, layer = r.next(), int(r.next())
        values = tuple(r.next() for _ in range(int(r.next())))
        r.expect("end_variable")
        variables.append(Variable(name, layer, values))
    mutexes = []
    for _ in range(int(r.next())):
        r.expect("begin_mutex_group")
        mutexes.append(tuple(tuple(r.ints()) for _ in range(int(r.next()))))
        r.expect("end_mutex_group")
    r.expect("begin_state")
    init = tuple(int(r.next()) for _ in variables)
    r.expect("end_state")
    r.expect("begin_goal")
    goal = tuple(tuple(r.ints()) for _ in range(int(r.next())))
    r.expect("end_goal")
    operators = []
    for _ in range(int(r.next())):
        r.expect("begin_operator")
        name = r.next().strip()
        prevail = tuple(tuple(r.ints()) for _ in range(int(r.next())))
        effects = []
        for _ in range(int(r.next())):
            xs = r.ints()
            n = xs[0]
            conds = tuple((xs[1 + 2 * k], xs[2 + 2 * k]) for k in range(n))
            effects.append(SasEffect(conds, *xs[1 + 2 * n:]))
        cost = int(r.next())
        r.expect("end_operator")
        operators.append(Operator(name, prevail, tuple(effects), cost))
    rules = []
    for _ in range(int(r.next())):
        r.expect("begin_rule")
        conds = tuple(tuple(r.ints()) for _ in range(int(r.next())))
        var, old, new = r.ints()
        r.expect("end_rule")
        rules.append(Rule(conds, var, old, new))
    return SasTask(metric, tuple(variables), tuple(mutexes), init, goal, tuple(operators), tuple(rules))


def operators_text(operators) -> str:
    """The operator section of a translated task (its count, then each operator)."""
    out = [str(len(operators))]
    for o in operators:
        out += ["begin_operator", o.name, str(len(o.prevail)), *(f"{a} {b}" for a, b in o.prevail),
                str(len(o.effects))]
        for e in o.effects:
            conds = " ".join(f"{a} {b}" for a, b in e.conditions)
            out.append(" ".join(x for x in (str(len(e.conditions)), conds, str(e.var), str(e.pre), str(e.post)) if x))
        out += [str(o.cost), "end_operator"]
    return "\n".join(out)


def write_sas(task: SasTask, operators: str | None = None) -> str:
    """The task as Fast Downward reads it; ``operators``: its operator section, already written."""
    out = ["begin_version", "3", "end_version", "begin_metric", "1" if task.metric else "0", "end_metric",
           str(len(task.variables))]
    for v in task.variables:
        out += ["begin_variable", v.name, str(v.axiom_layer), str(len(v.values)), *v.values, "end_variable"]
    out.append(str(len(task.mutexes)))
    for group in task.mutexes:
        out += ["begin_mutex_group", str(len(group)), *(f"{a} {b}" for a, b in group), "end_mutex_group"]
    out += ["begin_state", *map(str, task.init), "end_state"]
    out += ["begin_goal", str(len(task.goal)), *(f"{a} {b}" for a, b in task.goal), "end_goal"]
    out.append(operators_text(task.operators) if operators is None else operators)
    out.append(str(len(task.rules)))
    for rule in task.rules:
        out += ["begin_rule", str(len(rule.conditions)), *(f"{a} {b}" for a, b in rule.conditions),
                f"{rule.var} {rule.old} {rule.new}", "end_rule"]
    return "\n".join(out) + "\n"
