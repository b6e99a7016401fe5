"""A store's facts as JSON, and back: what ``afplan knowledge export`` writes and ``import`` reads.

The file is one object::

    {"format": "afplan-knowledge", "version": 1,
     "facts": [{"id": 1, "domain": "robot", "world": "seed-7", "kind": "source",
                "key": "(oil c1_1)", "body": {"atom": "(oil c1_1)"}, "mission": 0,
                "agent": "a1", "run": "r1", "learned_at": "2026-05-02T10:11:12.000000Z"}, ...]}

``version`` is the store's schema version (a newer one is refused); every column of a
fact is there, its body as a JSON object.  Importing keeps agent, run, mission and
learned_at and gives new ids (an ``id`` in the file is read and dropped); a fact the store
knows already is skipped.  ``read_export`` checks the whole file before a single fact is
imported: a file with one bad fact imports nothing.

``hazards_text`` is the other export (``afplan knowledge export --hazards``): the learned
hazard schemas (``learned`` facts), the latest of each name, as a block of ``;@ (:hazard
...)`` declarations to paste into the domain file.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from ..agent.memory import KINDS, Fact, Recalled
from ..errors import InputError, Loc, read_input_bytes
from .base import FORMAT, SCHEMA_VERSION, utc_iso

_TEXT = ("domain", "world", "kind", "key", "agent", "run", "learned_at")


def fact_json(r: Recalled) -> dict[str, Any]:
    f = r.fact
    return {"id": r.id, "domain": r.domain, "world": f.world, "kind": f.kind, "key": f.key, "body": f.body,
            "mission": f.mission, "agent": r.agent, "run": r.run, "learned_at": r.learned_at}


def export_text(facts: list[Recalled]) -> str:
    """The export file: one fact a line, so that a diff of two exports reads."""
    head = json.dumps({"format": FORMAT, "version": SCHEMA_VERSION})[:-1]
    if not facts:
        return head + ', "facts": []}\n'
    lines = ",\n".join("  " + json.dumps(fact_json(r), sort_keys=False, ensure_ascii=False) for r in facts)
    return f'{head}, "facts": [\n{lines}\n]}}\n'


def hazards_text(facts: list[Recalled], where: str) -> str:
    """The ``learned`` facts among ``facts`` as ``;@ (:hazard ...)`` declarations, the latest
    learned of each name, each after a comment saying its bound and whence it came.  InputError
    when there is none, or when they are of several domains (one domain file takes them)."""
    learned = sorted((r for r in facts if r.fact.kind == "learned" and _declaration(r)),
                     key=lambda r: (r.learned_at, r.id))
    if not learned:
        raise InputError(f"no learned hazards (run afplan run --hazards learn --knowledge {where})", Loc(where))
    domains = sorted({r.domain for r in learned})
    if len(domains) > 1:
        raise InputError(f"learned hazards of {len(domains)} domains ({', '.join(domains)}): "
                         "say which with --domain", Loc(where))
    latest: dict[str, Recalled] = {}
    for r in learned:
        latest.pop(_name(r), None)
        latest[_name(r)] = r  # of one name, the latest learned
    out = [f"; hazards learned by afplan agents (afplan run --hazards learn), kept in {where}:",
           f"; {len(latest)} of domain {domains[0]}, the latest learned of each name.  Paste them into",
           "; the domain file, whose own hazards they then are (afplan check reads them)."]
    for r in sorted(latest.values(), key=lambda r: _name(r)):
        b = r.fact.body
        strikes = b.get("strikes")
        out.append(f"; {_name(r)}: {b.get('bound')} bound"
                   + (f", learned from {strikes} strike{'s' * (strikes != 1)}" if isinstance(strikes, int) else "")
                   + f" (agent {r.agent}, run {r.run}, {r.learned_at[:19].replace('T', ' ')} UTC)")
        out.append(_declaration(r))
    return "\n".join(out) + "\n"


def _declaration(r: Recalled) -> str:
    """A learned fact's declaration, '' when it is not ``;@`` lines only (pasted, nothing else
    may reach the PDDL)."""
    text = r.fact.body.get("declaration")
    if not isinstance(text, str) or not text.strip():
        return ""
    lines = text.strip("\n").splitlines()
    return "\n".join(lines) if all(line.startswith(";@") for line in lines) else ""


def _name(r: Recalled) -> str:
    return str(r.fact.body.get("name", r.fact.key))


def read_export(path: str | Path) -> list[Recalled]:
    """The facts of an export file; InputError (``FILE:line:col: message`` for bad JSON,
    ``FILE: facts[i]: message`` for a bad fact) for anything but a whole good file."""
    where = str(path)
    raw = read_input_bytes(path, "", "a knowledge export (JSON)")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as e:
        raise InputError(f"not UTF-8 text (byte {e.start})", Loc(where)) from None
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as e:
        raise InputError(f"not JSON: {e.msg}", Loc(where, e.lineno, e.colno)) from None
    return facts_of_export(doc, where)


def facts_of_export(doc: Any, where: str) -> list[Recalled]:
    loc = Loc(where)
    if not isinstance(doc, dict):
        raise InputError(f"not a knowledge export: a JSON {_kind(doc)}, expected an object with "
                         f'"format": "{FORMAT}"', loc)
    if doc.get("format") != FORMAT:
        raise InputError(f'not a knowledge export: "format" is {doc.get("format")!r}, expected "{FORMAT}"', loc)
    version = doc.get("version")
    if not isinstance(version, int) or isinstance(version, bool) or version < 1:
        raise InputError(f'bad knowledge export: "version" is {version!r}, expected a number from 1', loc)
    if version > SCHEMA_VERSION:
        raise InputError(f"knowledge export version {version} is newer than this afplan reads "
                         f"({SCHEMA_VERSION}): upgrade afplan", loc)
    facts = doc.get("facts")
    if not isinstance(facts, list):
        raise InputError(f'bad knowledge export: "facts" is {_kind(facts)}, expected a list', loc)
    return [_fact(i, x, loc) for i, x in enumerate(facts)]


def _kind(x: Any) -> str:
    return {dict: "an object", list: "a list", str: "a string", bool: "true or false", type(None): "missing or null",
            int: "a number", float: "a number"}.get(type(x), type(x).__name__)


def _fact(i: int, x: Any, loc: Loc) -> Recalled:
    def bad(message: str) -> InputError:
        return InputError(f"facts[{i}]: {message}", loc)

    if not isinstance(x, dict):
        raise bad(f"{_kind(x)}, expected an object")
    for name in _TEXT:
        if not isinstance(x.get(name), str):
            raise bad(f'"{name}" is {_kind(x.get(name))}, expected a string')
    if x["kind"] not in KINDS:
        raise bad(f'"kind" is {x["kind"]!r}, expected one of {", ".join(KINDS)}')
    if not isinstance(x.get("body"), dict):
        raise bad(f'"body" is {_kind(x.get("body"))}, expected an object')
    mission = x.get("mission", 0)
    if not isinstance(mission, int) or isinstance(mission, bool) or mission < 0:
        raise bad(f'"mission" is {mission!r}, expected a number from 0')
    id_ = x.get("id", 0)
    if not isinstance(id_, int) or isinstance(id_, bool):
        raise bad(f'"id" is {id_!r}, expected a number')
    try:
        learned_at = utc_iso(x["learned_at"])
    except ValueError:
        raise bad(f'"learned_at" is {x["learned_at"]!r}, expected an ISO 8601 time') from None
    unknown = sorted(set(x) - {"id", "body", "mission", *_TEXT})
    if unknown:
        raise bad(f"unknown field{'s' * (len(unknown) > 1)} {', '.join(unknown)}")
    return Recalled(id_, x["domain"], Fact(x["kind"], x["key"], x["body"], x["world"], mission), x["agent"], x["run"],
                    learned_at)
