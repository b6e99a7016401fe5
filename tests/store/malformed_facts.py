"""A corpus of malformed knowledge exports: every field of every fact kind given the wrong
type, out of range, too deep, too large, in bad Unicode; and the facts themselves, for
writing straight into a store (``ROWS``: what a careless or hostile fleet mate could write).

``GOOD`` is one well-formed fact of each kind, of the robot's warehouse; each case of
``CASES`` is ``(name, text)``: an export file holding ``GOOD`` with one thing wrong.
"""

from __future__ import annotations

import copy
import json

DECLARATION = (";@ (:hazard oil-slip-2\n;@   :parameters (?from ?to - cell ?d - dir)\n"
               ";@   :triggers ((move ?from ?to ?d))\n;@   :source (and (at ?from) (oil ?from))\n"
               ";@   :effect (and (not (at ?from)) (at ?to))\n;@   :class slippery)\n")
_CLASS = {"name": "slippery", "recommendation": {"duration": "all", "mode": "robust", "when": "now"},
          "schemas": ["oil-slip"], "visibility": ["visible-small-move"]}


def _fact(kind: str, key: str, body: dict, world: str = "warehouse") -> dict:
    return {"id": 1, "domain": "robot", "world": world, "kind": kind, "key": key, "body": body, "mission": 1,
            "agent": "agent-1", "run": "run-1", "learned_at": "2026-05-02T10:11:12.000000Z"}


GOOD = {
    "source": _fact("source", "(oil c1_1)", {"atom": "(oil c1_1)"}),
    "hazard": _fact("hazard", "run-1/agent-1/1:1:0", {
        "action": "(move c1_1 c2_1 east)", "actual": ["(at c1_1)"], "expected": ["(at c2_1)"],
        "hazard": "oil-slip", "hazard_class": "slippery", "mission": 1, "source_facts": ["(oil c1_1)"],
        "step": 1}),
    "avoid": _fact("avoid", "oil-slip", {"schema": "oil-slip"}, ""),
    "class": _fact("class", json.dumps(_CLASS, sort_keys=True), _CLASS, ""),
    "escalation": _fact("escalation", "slippery:robust", {"class": "slippery", "response": "robust"}),
    "unlocked": _fact("unlocked", "visible-small-move", {"predicate": "visible-small-move"}),
    "learned": _fact("learned", "sha256:0123456789abcdef", {
        "bound": "sound", "class": "slippery", "declaration": DECLARATION, "name": "oil-slip-2", "strikes": 1}, ""),
}


def export(*facts: dict) -> str:
    return json.dumps({"format": "afplan-knowledge", "version": 1, "facts": list(facts)})


def _with(kind: str, path: str, value) -> dict:
    """GOOD[kind] with ``path`` (``body.step``, ``mission``) set to ``value`` (``DROP``: removed)."""
    f = copy.deepcopy(GOOD[kind])
    *outer, last = path.split(".")
    target = f
    for p in outer:
        target = target[p]
    if value is DROP:
        del target[last]
    else:
        target[last] = value
    return f


DROP = object()
_DEEP = {"a": 1}
for _ in range(200):
    _DEEP = {"a": _DEEP}

# (name, kind, field, value): one fact of GOOD with one field wrong
FIELDS = [
    ("domain a number", "source", "domain", 7),
    ("domain empty", "source", "domain", ""),
    ("world a list", "source", "world", ["w"]),
    ("a world fact without a world", "source", "world", ""),
    ("a domain-wide fact with a world", "avoid", "world", "warehouse"),
    ("agent with NUL", "source", "agent", "a\x00b"),
    ("run a lone surrogate", "source", "run", "r\ud800"),
    ("key a lone surrogate", "source", "key", "(oil c1_1\udc80)"),
    ("key too large", "hazard", "key", "k" * 300_000),
    ("mission too large for SQLite", "source", "mission", 2 ** 70),
    ("mission negative", "source", "mission", -1),
    ("mission a float", "source", "mission", 1.5),
    ("id a string", "source", "id", "one"),
    ("learned_at far in the future", "source", "learned_at", "9999-12-31T23:59:59-12:00"),
    ("learned_at far in the past", "source", "learned_at", "0001-01-01T00:00:00+01:00"),
    ("learned_at not a time", "source", "learned_at", "yesterday"),
    ("source atom a number", "source", "body.atom", 5),
    ("source atom not an atom", "source", "body.atom", "oil c1_1 ))("),
    ("source atom other than its key", "source", "body.atom", "(oil c2_2)"),
    ("source body an extra field", "source", "body.extra", 1),
    ("hazard step a string", "hazard", "body.step", "x"),
    ("hazard hazard a number", "hazard", "body.hazard", 5),
    ("hazard step negative", "hazard", "body.step", -3),
    ("hazard expected a string", "hazard", "body.expected", "(at c2_1)"),
    ("hazard actual holding a number", "hazard", "body.actual", [1]),
    ("hazard action a list", "hazard", "body.action", ["move"]),
    ("hazard mission a bool", "hazard", "body.mission", True),
    ("hazard class a dict", "hazard", "body.hazard_class", {}),
    ("hazard source_facts missing", "hazard", "body.source_facts", DROP),
    ("hazard cost a string", "hazard", "body.cost", "cheap"),
    ("hazard too deep", "hazard", "body.extra", _DEEP),
    ("hazard too large", "hazard", "body.expected", ["(at c2_1)"] * 200_000),
    ("avoid schema a number", "avoid", "body.schema", 3),
    ("avoid schema with spaces", "avoid", "body.schema", "oil slip"),
    ("class name a number", "class", "body.name", 9),
    ("class schemas a string", "class", "body.schemas", "oil-slip"),
    ("class visibility holding null", "class", "body.visibility", [None]),
    ("class recommendation unknown timing", "class", "body.recommendation.when", "tomorrow"),
    ("class recommendation a list", "class", "body.recommendation", ["now"]),
    ("escalation an integer response", "escalation", "body.response", 2),
    ("escalation unknown response", "escalation", "body.response", "panic"),
    ("escalation class missing", "escalation", "body.class", DROP),
    ("unlocked predicate a list", "unlocked", "body.predicate", ["visible-small-move"]),
    ("unlocked predicate empty", "unlocked", "body.predicate", ""),
    ("learned declaration a number", "learned", "body.declaration", 42),
    ("learned declaration not a hazard", "learned", "body.declaration", ";@ (:class slippery)\n"),
    ("learned declaration PDDL outside ;@", "learned", "body.declaration", "(define (domain x))\n"),
    ("learned declaration unbalanced", "learned", "body.declaration", ";@ (:hazard oil-slip-2\n"),
    ("learned bound unknown", "learned", "body.bound", "maybe"),
    ("learned strikes a string", "learned", "body.strikes", "many"),
    ("learned strikes negative", "learned", "body.strikes", -1),
    ("learned name other than its declaration's", "learned", "body.name", "other"),
    ("learned key not a digest", "learned", "key", "oil-slip-2"),
]

# whole files: JSON that the field cases cannot write
RAW = [
    ("NaN in a body", export(GOOD["source"]).replace('"mission": 1', '"mission": NaN', 1)),
    ("Infinity in a cost", export(_with("hazard", "body.cost", [1, 2])).replace("[1, 2]", "[1, Infinity]")),
    ("a number of 5000 digits", export(GOOD["source"]).replace('"mission": 1', '"mission": ' + "9" * 5000, 1)),
    ("a lone surrogate escaped in a JSON key",
     export(GOOD["source"]).replace('"body": {"atom"', '"body": {"\\ud800": 1, "atom"', 1)),
    ("a field given twice", export(GOOD["source"]).replace('"mission": 1', '"mission": 1, "mission": 2', 1)),
    ("nested a million deep", '{"format": "afplan-knowledge", "version": 1, "facts": [' + "[" * 1_000_000 + "]" * 1_000_000 + "]}"),
]

CASES: list[tuple[str, str]] = ([(name, export(GOOD["avoid"], _with(kind, path, value)))
                                 for name, kind, path, value in FIELDS] + RAW)

# Facts as a fleet mate could write them straight into a store, bypassing import: (name, row),
# the row's columns (domain, world, kind, key, body, mission, agent, run, learned_at); the body
# as text, so that it may be no JSON at all.
_BAD_BODIES = [(name, _with(kind, path, value)) for name, kind, path, value in FIELDS
               if path.startswith("body.") and name not in ("hazard too large",)]


def rows() -> list[tuple[str, tuple]]:
    out = []
    for name, f in _BAD_BODIES:
        body = "[" * 5000 + "]" * 5000 if name == "hazard too deep" else json.dumps(f["body"])
        out.append((name, (f["domain"], f["world"], f["kind"], f["key"] + "#" + name, body, f["mission"],
                           f["agent"], f["run"], f["learned_at"])))
    src = GOOD["source"]
    out.append(("a body not JSON", ("robot", "warehouse", "source", "(oil c9_9)", "{not json", 1, "a", "r",
                                    src["learned_at"])))
    out.append(("learned_at not a time", ("robot", "warehouse", "source", "(oil c8_8)", '{"atom": "(oil c8_8)"}',
                                          1, "a", "r", "yesterday")))
    out.append(("learned_at far in the future", ("robot", "warehouse", "source", "(oil c7_7)",
                                                 '{"atom": "(oil c7_7)"}', 1, "a", "r", "9999-12-31T23:59:59-12:00")))
    out.append(("an unknown kind", ("robot", "warehouse", "rumour", "x", "{}", 1, "a", "r", src["learned_at"])))
    return out
