"""Compile an authored domain and a problem into a plain PDDL task for one action set.

Action sets:

- ``visible``: what the Planner sees, Act_v.  Only actions whose visibility
  predicate holds are kept, each gated by it; empowering actions are left out;
  predicates no kept action (nor the goal) mentions are projected away, so the
  state space shrinks with the visible set.
- ``costs``: visible and hidden actions behind their visibility predicates,
  empowering actions setting them, and action costs that make every hidden step
  cost ``penalty`` more: a cost-optimal plan has the fewest hidden steps, then
  the lowest cost (exact while a plan's own cost stays below the penalty).
- ``all``: every action usable, no visibility predicates (the declarations stripped).
- ``all-outcomes``: the visible actions and every declared hazard's outcome as an action
  the planner may choose (``outcome_actions``: the all-outcomes determinisation of
  FF-Replan, Yoon, Fern and Givan 2007): a plan is optimistic, counting on the hazards
  that help.

Hazards to avoid (robust planning) are compiled in as preconditions: an action
that triggers a hazard may not be taken where the hazard would strike on it, and
an unrestricted hazard's source may not be visited at all (nor be the goal state);
the guards are the hazard model's (``hazards.forbidding``, ``hazards.avoiding_goal``).

``(either a b)`` types stay in the compiled model (afplan's semantics reads them);
the writer takes them out of the text planners get (``pddl/either.py``).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, replace
from functools import lru_cache

from ..pddl import model as m
from .declarations import AuthoredDomain, Partition
from .hazards import HazardSchema
from .hazards import avoiding_goal, forbidding
from .requirements import requirements

HIDDEN_PENALTY = 100_000
TOTAL_COST = m.FunctionTerm("total-cost")


class ActionSet(enum.Enum):
    VISIBLE = "visible"
    COSTS = "costs"
    ALL = "all"
    ALL_OUTCOMES = "all-outcomes"


# In an all-outcomes task, an unrestricted hazard's outcome may only follow a step of the
# agent's (it strikes after a step, not instead of one): the agent's actions set this, every
# outcome clears it.
AFTER_STEP = m.Atom("afplan-after-step")


@dataclass(frozen=True)
class CompiledTask:
    """A plain PDDL task and what the compilation put in it."""

    domain: m.Domain
    problem: m.Problem
    action_set: ActionSet
    visible: frozenset[str]  # visibility predicates true in the initial state
    hidden_actions: frozenset[str]  # the hidden actions the task contains
    penalty: int  # extra cost of a hidden step (costs action set), else 0
    unit_cost: bool  # True when the task's own actions all cost 1


def compile_task(
    authored: AuthoredDomain,
    problem: m.Problem,
    action_set: ActionSet = ActionSet.VISIBLE,
    *,
    visible: frozenset[str] | None = None,
    init: frozenset[m.Atom] | tuple[m.Atom, ...] | None = None,
    goal: m.Formula | None = None,
    avoid: tuple[HazardSchema, ...] = (),
    penalty: int = HIDDEN_PENALTY,
    project: bool = True,
) -> CompiledTask:
    """Compile ``problem`` over ``authored`` for ``action_set``.

    ``visible`` is the set of true visibility predicates (default: those of the
    visible actions, or the visibility atoms of ``init`` when that is given);
    ``init`` replaces the problem's initial atoms; ``goal`` replaces its goal and may
    mention visibility predicates (internal goals).
    """
    domain = authored.domain
    atoms, visible = _initial_state(authored, problem, init, visible)
    own_costs = _has_costs(domain)
    actions = _actions(authored, action_set, visible, avoid, penalty, own_costs)
    if action_set is ActionSet.ALL_OUTCOMES:
        actions, domain = _with_outcomes(authored, actions)
    goal = avoiding_goal(problem.goal if goal is None else goal, avoid)
    gated = _gated(authored, action_set, actions, goal)
    predicates = _predicates(domain, action_set, actions, goal, gated, project)
    pred_names = {p.name for p in predicates}
    init_atoms = [a for a in atoms if a.predicate in pred_names] + [m.Atom(v) for v in gated if v in visible]
    functions, numeric, metric = domain.functions, problem.numeric_init, problem.metric
    if action_set is ActionSet.COSTS:
        actions, functions, numeric, metric = _with_costs(authored, actions, functions, numeric, penalty,
                                                          own_costs)
    out_domain = replace(domain, predicates=tuple(predicates), functions=functions, actions=tuple(actions))
    out_problem = replace(problem, domain=domain.name, init=tuple(init_atoms), numeric_init=numeric,
                          goal=goal, metric=metric, requirements=())
    out_domain = replace(out_domain, requirements=requirements(out_domain, domain.requirements))
    out_domain, out_problem = _declared_constants(out_domain, out_problem)
    roles = {r.action: r for r in authored.roles}
    kept = {a.name for a in actions}
    hidden = frozenset(a for a in kept if a in roles and roles[a].partition is Partition.HIDDEN)
    return CompiledTask(out_domain, out_problem, action_set, frozenset(v for v in gated if v in visible),
                        hidden, penalty if action_set is ActionSet.COSTS else 0, not own_costs)


def _declared_constants(domain: m.Domain, problem: m.Problem) -> tuple[m.Domain, m.Problem]:
    """The objects the actions name that the domain does not declare (a domain naming its
    problem's objects; first-responders' ``hurt``, which nobody declares) written as the
    domain's constants: Fast Downward's translator and unified-planning refuse a domain's
    action naming anything else ("Undefined object")."""
    declared = {c.name for c in domain.constants}
    used = {arg for a in domain.actions for atom in (*m.atoms_of(a.precondition), *m.atoms_of(a.effect))
            for arg in atom.args if not arg.startswith("?")}
    moved = tuple(o for o in problem.objects if o.name in used and o.name not in declared)
    if not moved:
        return domain, problem
    names = {o.name for o in moved}
    return (replace(domain, constants=domain.constants + moved),
            replace(problem, objects=tuple(o for o in problem.objects if o.name not in names)))


def _initial_state(authored: AuthoredDomain, problem: m.Problem, init, visible):
    """The initial atoms without visibility predicates, and the true visibility predicates."""
    if init is None:
        atoms: tuple[m.Atom, ...] = problem.init
    else:
        atoms = tuple(sorted(init, key=_atom_key)) if isinstance(init, frozenset) else tuple(init)
    world, held = authored.split_visibility(atoms)
    if visible is None:
        visible = held if init is not None else authored.initially_visible()
    return tuple(a for a in atoms if a in world), visible


def _actions(authored: AuthoredDomain, action_set: ActionSet, visible: frozenset[str],
             avoid: tuple[HazardSchema, ...], penalty: int, own_costs: bool) -> list[m.Action]:
    """The actions of the task: gated, empowering, unit-costed as ``action_set`` says."""
    roles = {r.action: r for r in authored.roles}
    actions: list[m.Action] = []
    for a in authored.domain.actions:
        r = roles[a.name]
        pre, eff = a.precondition, a.effect
        if action_set is ActionSet.ALL:
            actions.append(forbidding(a, avoid))
            continue
        if r.partition is Partition.EMPOWERING:
            if action_set in _VISIBLE_ONLY:
                continue
            adds = tuple(m.Add(m.Atom(v)) for v in authored.made_visible_by(a.name))
            eff = m.combine_effects(eff, *adds)
        else:
            if action_set in _VISIBLE_ONLY and r.visibility not in visible:
                continue
            pre = m.conjoin(m.Atom(r.visibility), pre)
        if action_set is ActionSet.COSTS and not own_costs:
            step_cost = 1 + (penalty if r.partition is Partition.HIDDEN else 0)
            eff = m.combine_effects(eff, m.Increase(TOTAL_COST, step_cost))
        actions.append(forbidding(replace(a, precondition=pre, effect=eff), avoid))
    return actions


def _gated(authored: AuthoredDomain, action_set: ActionSet, actions: list[m.Action],
           goal: m.Formula) -> list[str]:
    """The visibility predicates the task declares: of its gated actions, and of the goal."""
    if action_set is ActionSet.ALL:
        return []
    kept = {a.name for a in actions}
    gated = [r.visibility for r in authored.roles if r.visibility and r.action in kept]
    gated += [x.predicate for x in m.atoms_of(goal) if authored.is_visibility(x.predicate)]
    if action_set is ActionSet.ALL_OUTCOMES:  # a hazard's source may read one
        gated += [x.predicate for a in actions for x in m.atoms_of(a.precondition)
                  if authored.is_visibility(x.predicate)]
    return list(dict.fromkeys(gated))


def _predicates(domain: m.Domain, action_set: ActionSet, actions: list[m.Action], goal: m.Formula,
                gated: list[str], project: bool) -> list[m.PredicateDecl]:
    """The domain's predicates and the visibility ones; for ``visible``, only those used."""
    predicates = list(domain.predicates) + [m.PredicateDecl(v) for v in gated]
    if project and action_set in _VISIBLE_ONLY:
        used = {x.predicate for a in actions for x in (*m.atoms_of(a.precondition), *m.atoms_of(a.effect))}
        used |= {x.predicate for x in m.atoms_of(goal)}
        predicates = [p for p in predicates if p.name in used]
    return predicates


_VISIBLE_ONLY = (ActionSet.VISIBLE, ActionSet.ALL_OUTCOMES)


@dataclass(frozen=True)
class OutcomeAction:
    """A declared hazard's outcome as an action of the all-outcomes determinisation.

    A triggered hazard's strikes instead of ``trigger``: the trigger's precondition and the
    hazard's source, the hazard's effect and the trigger's cost (the environment charges
    the step it struck instead of).  An unrestricted hazard's (``trigger`` None) follows a
    step of the agent's: its source, its effect.  The action's parameters are the hazard's,
    then the trigger's it does not bind; ``trigger_terms`` are the trigger step's
    arguments in their terms."""

    action: m.Action
    hazard: str
    trigger: str | None = None
    trigger_terms: tuple[str, ...] = ()

    def trigger_step(self, args: tuple[str, ...]) -> tuple[str, tuple[str, ...]] | None:
        """The agent's step that ``(action args)`` stands for (None: none, it follows one)."""
        if self.trigger is None:
            return None
        value = {p.name: a for p, a in zip(self.action.parameters, args)}
        return self.trigger, tuple(value.get(t, t) for t in self.trigger_terms)


@lru_cache(maxsize=8)
def outcome_actions(authored: AuthoredDomain) -> tuple[OutcomeAction, ...]:
    """Every declared hazard's outcomes as actions, one per trigger (one for an unrestricted
    hazard), named apart from the domain's actions: ``<hazard>-instead-of-<trigger>``,
    ``<hazard>-after-a-step``."""
    taken = {a.name for a in authored.domain.actions}
    out = []
    for h in authored.hazards:
        for trigger in h.triggers if h.triggers is not None else (None,):
            name = _fresh(f"{h.name}-instead-of-{trigger}" if trigger else f"{h.name}-after-a-step", taken)
            taken.add(name)
            h = replace(h, effect=_world_effect(authored, h.effect))
            if trigger is None:
                out.append(OutcomeAction(m.Action(name, h.parameters, h.source, h.effect), h.name))
            else:
                out.append(_instead_of(h, authored.domain.action(trigger), name))
    return tuple(out)


def _world_effect(authored: AuthoredDomain, effect: m.Effect) -> m.Effect:
    """``effect`` without its visibility literals: what a hazard makes visible is the agent's
    own, reported by the environment's strike (an opportunistic gain), not a fact of the world
    a plan over the visible actions could use."""
    parts = []
    for e in m.effect_parts(effect):
        if isinstance(e, (m.Add, m.Delete)) and authored.is_visibility(e.atom.predicate):
            continue
        if isinstance(e, (m.When, m.ForallEffect)):
            e = replace(e, effect=_world_effect(authored, e.effect))
        parts.append(e)
    return m.combine_effects(*parts)


def _instead_of(h: HazardSchema, trigger: m.Action, name: str) -> OutcomeAction:
    """The outcome of ``h`` striking instead of ``trigger``: a bound trigger's arguments are
    the hazard's terms; its other parameters are renamed apart from the hazard's."""
    terms = dict(h.trigger_args).get(trigger.name)
    own = {p.name for p in trigger.parameters}
    inner = {x for a in (*m.atoms_of(trigger.precondition), *m.atoms_of(trigger.effect)) for x in a.args} - own
    taken = {p.name for p in h.parameters} | inner  # a quantified variable of the trigger's is not captured
    mapping: dict[str, str] = {}
    extra: list[m.Typed] = []
    for i, p in enumerate(trigger.parameters):
        term = terms[i] if terms is not None and i < len(terms) else None
        if term is not None and (not term.startswith("?") or term in {q.name for q in h.parameters}):
            mapping[p.name] = term
            continue
        fresh = _fresh(p.name, taken)
        taken.add(fresh)
        mapping[p.name] = fresh
        extra.append(replace(p, name=fresh))
    cost = [_renamed(e, mapping) for e in m.effect_parts(trigger.effect) if isinstance(e, m.Increase)]
    pre = m.conjoin(_renamed(trigger.precondition, mapping), h.source)
    action = m.Action(name, h.parameters + tuple(extra), pre, _one_cost(m.combine_effects(h.effect, *cost)))
    return OutcomeAction(action, h.name, trigger.name, tuple(mapping[p.name] for p in trigger.parameters))


def determinised_domain(authored: AuthoredDomain) -> m.Domain:
    """The domain with every outcome action beside its own: the agent's model of an
    all-outcomes plan, step by step."""
    domain = authored.domain
    return replace(domain, actions=domain.actions + tuple(o.action for o in outcome_actions(authored)))


def _with_outcomes(authored: AuthoredDomain, actions: list[m.Action]) -> tuple[list[m.Action], m.Domain]:
    """The task's actions with the outcomes of the hazards their kept triggers (or any step)
    may meet, each gated as its trigger is; with an unrestricted hazard's, ``AFTER_STEP``
    declared, set by the agent's actions and cleared by every outcome."""
    kept = {a.name for a in actions}
    outcomes = [o for o in outcome_actions(authored) if o.trigger is None or o.trigger in kept]
    after = any(o.trigger is None for o in outcomes)
    out = [replace(a, effect=m.combine_effects(a.effect, m.Add(AFTER_STEP))) if after else a for a in actions]
    for o in outcomes:
        a = o.action
        if o.trigger is not None:
            gate = authored.role(o.trigger).visibility
            a = replace(a, precondition=m.conjoin(*((m.Atom(gate),) if gate else ()), a.precondition))
        elif after:
            a = replace(a, precondition=m.conjoin(AFTER_STEP, a.precondition))
        out.append(replace(a, effect=m.combine_effects(a.effect, m.Delete(AFTER_STEP))) if after else a)
    domain = authored.domain
    if after:
        domain = replace(domain, predicates=domain.predicates + (m.PredicateDecl(AFTER_STEP.predicate),))
    return out, domain


def _one_cost(effect: m.Effect) -> m.Effect:
    """``effect`` with its numeric total-cost increases summed into one (planners keep only one)."""
    parts = m.effect_parts(effect)
    costs = [e for e in parts if isinstance(e, m.Increase) and e.function == TOTAL_COST]
    if len(costs) < 2 or not all(isinstance(e.amount, (int, float)) for e in costs):
        return effect
    rest = [e for e in parts if e not in costs]
    return m.combine_effects(*rest, m.Increase(TOTAL_COST, sum(e.amount for e in costs)))


def _renamed(node, mapping: dict[str, str]):
    """A formula, or a cost increase, with its free variables renamed by ``mapping``."""
    if isinstance(node, m.Atom):
        return replace(node, args=tuple(mapping.get(a, a) for a in node.args))
    if isinstance(node, m.FunctionTerm):
        return replace(node, args=tuple(mapping.get(a, a) for a in node.args))
    if isinstance(node, m.Increase):
        amount = node.amount if not isinstance(node.amount, m.FunctionTerm) else _renamed(node.amount, mapping)
        return replace(node, amount=amount)
    if isinstance(node, m.Not):
        return replace(node, arg=_renamed(node.arg, mapping))
    if isinstance(node, (m.And, m.Or)):
        return replace(node, parts=tuple(_renamed(p, mapping) for p in node.parts))
    if isinstance(node, m.Imply):
        return replace(node, antecedent=_renamed(node.antecedent, mapping),
                       consequent=_renamed(node.consequent, mapping))
    inner = {k: v for k, v in mapping.items() if k not in {p.name for p in node.parameters}}
    return replace(node, body=_renamed(node.body, inner))


def _with_costs(authored: AuthoredDomain, actions: list[m.Action], functions, numeric, penalty: int,
                own_costs: bool):
    """The ``costs`` task's actions, functions, numeric init and metric (minimise total-cost)."""
    if own_costs:
        hidden_names = {a.name for a in actions if authored.role(a.name).partition is Partition.HIDDEN}
        actions, functions, numeric = _penalise(actions, hidden_names, functions, numeric, penalty)
    if not any(f.name == "total-cost" for f in functions):
        functions = functions + (m.FunctionDecl("total-cost"),)
    if not any(t.name == "total-cost" for t, _ in numeric):
        numeric = numeric + ((TOTAL_COST, 0),)
    return actions, functions, numeric, m.Metric("minimize", TOTAL_COST)


def _penalise(actions: list[m.Action], hidden: set[str], functions: tuple[m.FunctionDecl, ...],
              numeric: tuple[tuple[m.FunctionTerm, m.Number], ...], penalty: int):
    """Add ``penalty`` to the cost of every hidden action of a domain with its own costs.

    A step's cost must stay a single ``increase`` (planners keep only one), so a
    cost given by a function such as ``(travel-slow ?f1 ?f2)`` becomes a new
    function whose every value is the old one plus the penalty.
    """
    names = {f.name for f in functions}
    new_functions: dict[str, str] = {}
    out = []
    for a in actions:
        if a.name not in hidden:
            out.append(a)
            continue
        parts, charged = [], False
        for e in m.effect_parts(a.effect):
            if isinstance(e, m.Increase) and e.function == TOTAL_COST and not charged:
                charged = True
                if isinstance(e.amount, m.FunctionTerm):
                    fname = new_functions.get(e.amount.name)
                    if fname is None:
                        fname = _fresh(f"{e.amount.name}-hidden", names)
                        names.add(fname)
                        new_functions[e.amount.name] = fname
                    e = replace(e, amount=replace(e.amount, name=fname))
                else:
                    e = replace(e, amount=e.amount + penalty)
            parts.append(e)
        if not charged:
            parts.append(m.Increase(TOTAL_COST, penalty))
        out.append(replace(a, effect=m.combine_effects(*parts)))
    by_name = {f.name: f for f in functions}
    functions = functions + tuple(replace(by_name[old], name=new) for old, new in new_functions.items())
    numeric = numeric + tuple((replace(t, name=new_functions[t.name]), v + penalty)
                              for t, v in numeric if t.name in new_functions)
    return out, functions, numeric


def _fresh(name: str, taken: set[str]) -> str:
    k, candidate = 1, name
    while candidate in taken:
        k += 1
        candidate = f"{name}-{k}"
    return candidate


def _atom_key(a: m.Atom) -> tuple:
    return (a.predicate, a.args)


def _has_costs(domain: m.Domain) -> bool:
    return any(isinstance(e, m.Increase) for a in domain.actions for e in _all_effects(a.effect))


def _all_effects(e: m.Effect):
    yield e
    if isinstance(e, m.AndEffect):
        for p in e.parts:
            yield from _all_effects(p)
    elif isinstance(e, (m.When, m.ForallEffect)):
        yield from _all_effects(e.effect)
