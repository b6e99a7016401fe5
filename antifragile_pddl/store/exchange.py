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
import json.decoder
import json.scanner
from pathlib import Path
from typing import Any

from ..agent.memory import Fact, Recalled
from ..errors import InputError, Loc, read_input_bytes
from .base import FORMAT, SCHEMA_VERSION
from .facts import KINDS, MAX_ID, FactError, check_fact, check_int, depth_of, kind_of, parse_int, shown

MAX_FILE = 64 << 20  # bytes of an export file, checked before it is read
MAX_FILE_DEPTH = 12  # nesting of its JSON (a fact's body nests from 3 deep), checked before it is parsed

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
    """The facts of an export file; InputError (``FILE:line:col: message``, the line and column
    of the fact at fault) for anything but a whole good file.  The limits hold before the file
    costs memory: its size before it is read, its nesting before it is parsed."""
    where = str(path)
    try:
        size = Path(path).stat().st_size
    except OSError:
        size = 0  # read_input_bytes says why it cannot be read
    if size > MAX_FILE:
        raise InputError(f"a knowledge export of {size} bytes: at most {MAX_FILE} read", Loc(where))
    raw = read_input_bytes(path, "", "a knowledge export (JSON)")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as e:
        raise InputError(f"not UTF-8 text (byte {e.start})", Loc(where)) from None
    if depth_of(text, MAX_FILE_DEPTH) > MAX_FILE_DEPTH:
        raise InputError(f"not a knowledge export: its JSON nests deeper than {MAX_FILE_DEPTH}", Loc(where))
    try:
        doc = json.loads(text, object_pairs_hook=_pairs, parse_constant=_constant, parse_int=parse_int)
    except json.JSONDecodeError as e:
        raise InputError(f"not JSON: {e.msg}", Loc(where, e.lineno, e.colno)) from None
    except (ValueError, RecursionError) as e:
        raise InputError(f"not a knowledge export: {e}", Loc(where)) from None
    try:
        return _facts_of(doc, where)
    except _BadFact as e:
        raise InputError(e.message, _fact_loc(text, where, e.index)) from None


def _pairs(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out = dict(pairs)
    if len(out) != len(pairs):
        seen: set[str] = set()
        twice = next(k for k, _ in pairs if k in seen or seen.add(k))
        raise ValueError(f"the field {json.dumps(twice)} is given twice in one object")
    return out


def _constant(name: str):
    raise ValueError(f"{name} is not a number a knowledge export holds")


def _fact_loc(text: str, where: str, index: int) -> Loc:
    """Where fact ``index`` of the export begins, read again by the pure-Python parser (the
    C one says nowhere where an object began); on a bad file only, so the cost is the error's."""
    starts: dict[int, int] = {}

    def parse_object(s_and_end, *args):
        obj, end = json.decoder.JSONObject(s_and_end, *args)
        starts[id(obj)] = s_and_end[1] - 1
        return obj, end

    decoder = json.JSONDecoder()
    decoder.parse_object = parse_object
    decoder.scan_once = json.scanner.py_make_scanner(decoder)
    try:
        doc = decoder.decode(text)
        offset = starts[id(doc["facts"][index])]
    except (ValueError, KeyError, IndexError, TypeError, RecursionError):
        return Loc(where)
    return Loc(where, text.count("\n", 0, offset) + 1, offset - text.rfind("\n", 0, offset))


class _BadFact(InputError):
    def __init__(self, message: str, index: int):
        super().__init__(message)
        self.index = index


def facts_of_export(doc: Any, where: str) -> list[Recalled]:
    """The facts of a parsed export; InputError for a bad one (``facts[i] (kind): field ...``)."""
    try:
        return _facts_of(doc, where)
    except _BadFact as e:
        raise InputError(e.message, Loc(where)) from None


def well_formed(r: Recalled) -> bool:
    """Whether ``afplan knowledge import`` would take ``r`` (what an export may hold)."""
    try:
        _fact(0, fact_json(r))
    except InputError:
        return False
    return True


def _facts_of(doc: Any, where: str) -> list[Recalled]:
    loc = Loc(where)
    if not isinstance(doc, dict):
        raise InputError(f"not a knowledge export: a JSON {kind_of(doc)}, expected an object with "
                         f'"format": "{FORMAT}"', loc)
    if doc.get("format") != FORMAT:
        raise InputError(f'not a knowledge export: "format" is {_shown(doc.get("format"))}, expected "{FORMAT}"', loc)
    version = doc.get("version")
    if not isinstance(version, int) or isinstance(version, bool) or version < 1:
        raise InputError(f'bad knowledge export: "version" is {_shown(version)}, expected a number from 1', loc)
    if version > SCHEMA_VERSION:
        raise InputError(f"knowledge export version {version} is newer than this afplan reads "
                         f"({SCHEMA_VERSION}): upgrade afplan", loc)
    facts = doc.get("facts")
    if not isinstance(facts, list):
        raise InputError(f'bad knowledge export: "facts" is {kind_of(facts)}, expected a list', loc)
    return [_fact(i, x) for i, x in enumerate(facts)]


def _shown(x: Any) -> str:
    return shown(x).encode("utf-8", "backslashreplace").decode()


def _fact(i: int, x: Any) -> Recalled:
    if not isinstance(x, dict):
        raise _BadFact(f"facts[{i}]: {kind_of(x)}, expected an object", i)
    what = f"facts[{i}]" + (f" ({x['kind']})" if x.get("kind") in KINDS else "")
    try:
        unknown = sorted(set(x) - {"id", *FIELDS})
        if unknown:
            raise FactError(unknown[0], "is not a field of a fact")
        missing = [name for name in FIELDS if name not in x and name != "mission"]
        if missing:
            raise FactError(missing[0], "is missing")
        check_int(x.get("id", 0), "id", 0, MAX_ID)
        mission = x.get("mission", 0)
        learned_at = check_fact(x["domain"], x["world"], x["kind"], x["key"], x["body"], mission, x["agent"],
                                x["run"], x["learned_at"], strict=True)
    except FactError as e:
        raise _BadFact(f"{what}: {_shown_field(e.field)} {e.message}", i) from None
    return Recalled(x.get("id", 0), x["domain"], Fact(x["kind"], x["key"], x["body"], x["world"], mission),
                    x["agent"], x["run"], learned_at)


def _shown_field(field: str) -> str:
    return json.dumps(field) if "." not in field and "[" not in field and " " not in field else field


FIELDS = ("domain", "world", "kind", "key", "body", "mission", "agent", "run", "learned_at")
