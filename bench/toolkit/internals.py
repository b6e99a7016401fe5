"""The product's private parts a measurement reaches into, kept in this one file.

A benchmark of the fast path must make a Planner search again (not answer from its
store), put a query to the stored translation itself, or plan without the step guards
to measure what they save.  (A new Planner translates again: the translations a player
keeps are in the ``GameMemos`` it passes, and a benchmark passes none.)  The
product has no public way to ask for these, as nothing but a benchmark needs them; a
rename in the product breaks this file only.
"""

from __future__ import annotations

import contextlib
import inspect

from antifragile_pddl.planning import grounded


def forget_answers(planner) -> None:
    """Drop the Planner's stored answers, so its next query searches (its grounding stays)."""
    for name in ("_answers", "_asked"):  # per query, and per question asked
        answers = getattr(planner, name, None)
        if answers is not None:
            answers.clear()


def grounding(planner, knowledge):
    """The Planner's grounded task (GroundedTask) for ``knowledge``, or None."""
    return planner._grounding(knowledge)


def query(planner, knowledge, state, goal, action_set, avoid):
    """The query the Planner would put to its grounded task (None if it cannot hold it)."""
    return planner._query(knowledge, state, goal, action_set, avoid)


def set_in_process_limits(max_operators: int, budget: int) -> tuple[int, int]:
    """Where the grounded search runs in process (else the search binary); the old limits."""
    old = grounded.IN_PROCESS_MAX_OPERATORS, grounded.IN_PROCESS_BUDGET
    grounded.IN_PROCESS_MAX_OPERATORS, grounded.IN_PROCESS_BUDGET = max_operators, budget
    return old


@contextlib.contextmanager
def learned_hazards_fresh():
    """Inside: the Planner grounds no learned hazard bound to its trigger (no step guards), so
    every plan avoiding one is a fresh planner call, as before the step guards were built."""
    from antifragile_pddl.agent.planner import Planner

    name = "_trigger_sources" if hasattr(Planner, "_trigger_sources") else "_grounded_sources"
    original = getattr(Planner, name, None)
    if original is None or (name == "_grounded_sources"
                            and list(inspect.signature(original).parameters)[1:2] != ["kind"]):
        raise RuntimeError("the Planner grounds trigger-bound hazards some new way: update bench/toolkit/internals.py")
    def fresh_trigger(self, kind, h, state):
        return None if kind == "trigger" else original(self, kind, h, state)

    setattr(Planner, name, (lambda self, h, state: None) if name == "_trigger_sources" else fresh_trigger)
    try:
        yield
    finally:
        setattr(Planner, name, original)
