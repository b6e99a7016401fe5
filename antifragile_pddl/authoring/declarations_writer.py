"""An authored domain as text: its ``;@`` declarations and the plain PDDL.

``read_authored`` reads the text back as the same domain (``afplan compile`` on a
FOND file writes its determinisation so, an ordinary afplan domain one can read,
correct and use as authored input).
"""

from __future__ import annotations

from ..pddl.writer import write_domain, write_effect, write_formula, write_typed
from .declarations import ActionRole, AuthoredDomain, Partition, visibility_name
from .hazards import HazardSchema


def write_authored(authored: AuthoredDomain, header: str = "") -> str:
    lines = [f"; {line}".rstrip() for line in header.splitlines()]
    for part in Partition:
        roles = [_role(r) for r in authored.roles if r.partition is part]
        if roles:
            lines.append(f";@ (:{part.value} {' '.join(roles)})")
    for h in authored.hazards:
        lines += _hazard(h)
    return "\n".join(lines) + ("\n\n" if lines else "") + write_domain(authored.domain)


def write_hazards(hazards, header: str = "") -> str:
    """Hazard schemas as ``;@ (:hazard ...)`` lines, a ``;`` comment header first: what
    ``read_hazards`` (or ``read_authored``, pasted into the domain file) reads back."""
    lines = [f"; {line}".rstrip() for line in header.splitlines()]
    for h in hazards:
        lines += _hazard(h)
    return "\n".join(lines) + ("\n" if lines else "")


def _role(r: ActionRole) -> str:
    extra = []
    if r.makes_visible:
        extra.append(f":makes-visible ({' '.join(r.makes_visible)})")
    if r.support_cost != 1:
        extra.append(f":cost {r.support_cost}")
    if r.visibility and r.visibility != visibility_name(r.action):
        extra.append(f":visibility {r.visibility}")
    return f"({r.action} {' '.join(extra)})" if extra else r.action


def _hazard(h: HazardSchema) -> list[str]:
    out = [f";@ (:hazard {h.name}"]
    if h.parameters:
        out.append(f";@   :parameters ({write_typed(h.parameters, True)})")
    if h.triggers is not None:
        bound = dict(h.trigger_args)
        out.append(";@   :triggers (" + " ".join(f"({' '.join((t,) + bound[t])})" if t in bound else t
                                                for t in h.triggers) + ")")
    out.append(f";@   :source {write_formula(h.source)}")
    out.append(f";@   :effect {write_effect(h.effect)}")
    if h.hazard_class:
        out.append(f";@   :class {h.hazard_class}")
    if h.probability is not None:
        out.append(f";@   :probability {h.probability!r}")
    out[-1] += ")"
    return out
