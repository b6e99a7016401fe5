"""FF-Replan's determinisation as the Planner's fast path sees it.

The all-outcomes task (``ActionSet.ALL_OUTCOMES``: the visible actions and every declared
hazard's outcome as an action, ``compiler.outcome_actions``) differs from one replan to the
next as the visible task does: in its initial state, its goal and which actions are
enabled.  So it is grounded once too, as the envelope of a view of the domain in which each
triggered hazard's outcome is an action of its own, in its trigger's partition and behind
its trigger's visibility predicate; a replan enables the visible actions and the outcomes
of their triggers.  An unrestricted hazard's outcome may only follow a step of the agent's
(a flag the replan's state never holds): no view holds it, and such a domain's replans are
fresh calls.
"""

from __future__ import annotations

from dataclasses import replace

from ..authoring.compiler import outcome_actions
from ..authoring.declarations import ActionRole, AuthoredDomain, Partition


def outcome_view(authored: AuthoredDomain) -> AuthoredDomain | None:
    """``authored`` with its triggered hazards' outcomes as actions of its own (an empowering
    trigger's left out: the agent never plans one on the all-outcomes task); None when a
    hazard strikes after a step rather than instead of one."""
    outcomes = outcome_actions(authored)
    if any(o.trigger is None for o in outcomes):
        return None
    kept = [(o, authored.role(o.trigger)) for o in outcomes
            if authored.role(o.trigger).partition is not Partition.EMPOWERING]
    roles = tuple(ActionRole(o.action.name, r.partition, r.support_cost, r.visibility) for o, r in kept)
    domain = replace(authored.domain, actions=authored.domain.actions + tuple(o.action for o, _ in kept))
    return replace(authored, domain=domain, roles=authored.roles + roles)


def outcome_triggers(authored: AuthoredDomain) -> dict[str, str]:
    """Each triggered hazard's outcome action, with its trigger: a replan enables those of its
    visible actions."""
    return {o.action.name: o.trigger for o in outcome_actions(authored) if o.trigger is not None}
