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


def read_sas(text: str) -> SasTask:
    """The task a SAS file holds (an InternalError if it is not one).  Equal facts and effect
    lines are read once and shared (the case study's 3,224 effects are 130 distinct ones):
    three times faster than reading each, and the task is immutable."""
    try:
        return _read(iter(text.splitlines()).__next__)
    except StopIteration:
        raise InternalError("the translated task ends early") from None
    except (ValueError, IndexError) as e:  # a count or a value that is not a number, a line too short
        raise InternalError(f"translated task: {e}") from None


def _read(line) -> SasTask:
    facts: dict[str, Fact] = {}
    effects_of: dict[str, SasEffect] = {}

    def expect(word: str) -> None:
        got = line()
        if got != word:
            raise InternalError(f"translated task: expected {word!r}, read {got!r}")

    def fact(text: str) -> Fact:
        f = facts.get(text)
        if f is None:
            var, val = text.split()
            f = facts[text] = (int(var), int(val))
        return f

    def some_facts() -> tuple[Fact, ...]:
        return tuple(fact(line()) for _ in range(int(line())))

    def effect(text: str) -> SasEffect:
        e = effects_of.get(text)
        if e is None:
            xs = [int(x) for x in text.split()]
            n = xs[0]
            var, pre, post = xs[1 + 2 * n:]
            e = effects_of[text] = SasEffect(tuple(zip(xs[1:1 + 2 * n:2], xs[2:2 + 2 * n:2])), var, pre, post)
        return e

    expect("begin_version")
    if line() != "3":
        raise InternalError("translated task: only SAS format version 3 is read")
    expect("end_version")
    expect("begin_metric")
    metric = line() == "1"
    expect("end_metric")
    variables = []
    for _ in range(int(line())):
        expect("begin_variable")
        name, layer = line(), int(line())
        values = tuple(line() for _ in range(int(line())))
        expect("end_variable")
        variables.append(Variable(name, layer, values))
    mutexes = []
    for _ in range(int(line())):
        expect("begin_mutex_group")
        mutexes.append(some_facts())
        expect("end_mutex_group")
    expect("begin_state")
    init = tuple(int(line()) for _ in variables)
    expect("end_state")
    expect("begin_goal")
    goal = some_facts()
    expect("end_goal")
    operators = []
    for _ in range(int(line())):
        expect("begin_operator")
        name = line().strip()
        prevail = some_facts()
        effects = tuple(effect(line()) for _ in range(int(line())))
        cost = int(line())
        expect("end_operator")
        operators.append(Operator(name, prevail, effects, cost))
    rules = []
    for _ in range(int(line())):
        expect("begin_rule")
        conds = some_facts()
        var, old, new = (int(x) for x in line().split())
        expect("end_rule")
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
