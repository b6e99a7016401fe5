"""What a well-formed fact is: one schema per kind, checked on the way in and on the way out.

A store is a trust boundary: a fleet mate, an import or another program may have written
anything into it.  ``check_fact`` is the one judge, applied by ``afplan knowledge import``
(every fact of the file before any is kept), by the stores when a fact is written
(``learn``, ``add``), and when facts are read back (``recall``, ``facts``): a row that fails
is *quarantined* -- kept in the store, never used, reported once with its id and reason
(``afplan knowledge show --quarantined`` lists them, ``forget --quarantined`` removes them).

The limits (``LIMITS``, stated in docs/knowledge.md) hold before anything costs memory: a row's
text is measured before it is parsed as JSON, and the JSON's nesting before the parser
recurses.
"""

from __future__ import annotations

import json
import math
import re
from datetime import datetime, timezone
from typing import Any

from ..authoring.policy import Duration, Mode, Timing
from ..errors import InputError
from ..pddl.sexpr import Source, SList, Sym, parse_declarations

KINDS = ("source", "hazard", "avoid", "class", "escalation", "unlocked", "learned")
WIDE_KINDS = frozenset({"avoid", "class", "learned"})  # world DOMAIN_WIDE ("")
MAX_NAME = 1024  # characters of a domain, world, agent, run or PDDL name
MAX_TEXT = 1 << 18  # characters of a key or of a string in a body
MAX_BODY = 1 << 20  # characters of a body's JSON
MAX_ITEMS = 10000  # items of a list in a body
MAX_DEPTH = 8  # nesting of a body's JSON (a class body nests 2 deep)
MAX_INT = 2 ** 31 - 1  # a mission or step: PostgreSQL's INTEGER
MAX_ID = 2 ** 63 - 1
EARLIEST, LATEST = datetime(2000, 1, 1, tzinfo=timezone.utc), datetime(2200, 1, 1, tzinfo=timezone.utc)
LIMITS = {"name": MAX_NAME, "text": MAX_TEXT, "body": MAX_BODY, "items": MAX_ITEMS, "depth": MAX_DEPTH,
          "mission": MAX_INT}

_NAME = re.compile(r"[^\s()\";]+")  # a PDDL name as the reader's tokeniser reads one
_ATOM = re.compile(r"\([^\s()\";]+(?: [^\s()\";]+)*\)")  # as str(Atom) writes a ground atom
_DIGEST = re.compile(r"sha256:[0-9a-f]{16}")
_HAZARD_KEY = re.compile(r"(?:.+/)?\d+:\d+:\d+", re.S)
_RESPONSES = ("recommended", "robust", "unlock")
_TIMING, _DURATION, _MODE = (tuple(x.value for x in e) for e in (Timing, Duration, Mode))
_CONTROL = re.compile(r"[\x00-\x08\x0b-\x1f\x7f]")


class FactError(ValueError):
    """A fact that is not well formed: ``field`` (``body.step``) and what is wrong with it."""

    def __init__(self, field: str, message: str):
        super().__init__(f"{field} {message}")
        self.field, self.message = field, message


def kind_of(x: Any) -> str:
    """How a message names a JSON value's type."""
    if isinstance(x, bool):
        return "true or false"
    return {dict: "an object", list: "a list", str: "a string", type(None): "null", int: "a number",
            float: "a number"}.get(type(x), type(x).__name__)


def shown(x: Any) -> str:
    """A value as a message quotes it: short, and printable whatever it holds."""
    text = repr(x) if not isinstance(x, (dict, list)) else kind_of(x)
    return text if len(text) <= 60 else text[:57] + "..."


def check_text(x: Any, field: str, limit: int = MAX_NAME, empty: bool = False, lines: bool = False) -> str:
    if not isinstance(x, str):
        raise FactError(field, f"is {kind_of(x)}, expected a string")
    if len(x) > limit:
        raise FactError(field, f"is {len(x)} characters long, at most {limit} allowed")
    if not x and not empty:
        raise FactError(field, "is empty")
    try:
        x.encode("utf-8")
    except UnicodeEncodeError as e:
        raise FactError(field, f"holds a lone surrogate (\\u{ord(x[e.start]):04x}), not Unicode text") from None
    bad = _CONTROL.search(x) if lines else re.search("\x00", x)
    if bad:
        raise FactError(field, f"holds the control character \\x{ord(bad.group()):02x}")
    return x


def check_int(x: Any, field: str, low: int = 0, high: int = MAX_INT, none: bool = False) -> int | None:
    if x is None and none:
        return None
    if not isinstance(x, int) or isinstance(x, bool):
        raise FactError(field, f"is {kind_of(x)} ({shown(x)}), expected a whole number from {low}")
    if not low <= x <= high:
        raise FactError(field, f"is {shown(x) if abs(x) < 10 ** 30 else 'a number that large'}, "
                               f"expected a whole number from {low} to {high}")
    return x


def check_name(x: Any, field: str, none: bool = False) -> str | None:
    if x is None and none:
        return None
    check_text(x, field)
    if not _NAME.fullmatch(x):
        raise FactError(field, f"is {shown(x)}, expected a PDDL name (no space, parenthesis, quote or ';')")
    return x


def check_atom(x: Any, field: str, none: bool = False) -> str | None:
    if x is None and none:
        return None
    check_text(x, field, MAX_TEXT)
    if not _ATOM.fullmatch(x):
        raise FactError(field, f"is {shown(x)}, expected a ground atom written '(predicate arg ...)'")
    return x


def check_list(x: Any, field: str, item) -> list:
    if not isinstance(x, list):
        raise FactError(field, f"is {kind_of(x)}, expected a list")
    if len(x) > MAX_ITEMS:
        raise FactError(field, f"has {len(x)} items, at most {MAX_ITEMS} allowed")
    for i, y in enumerate(x):
        item(y, f"{field}[{i}]")
    return x


def check_one_of(x: Any, field: str, allowed: tuple[str, ...]) -> str:
    if not isinstance(x, str) or x not in allowed:
        raise FactError(field, f"is {shown(x)}, expected one of {', '.join(allowed)}")
    return x


def check_time(x: Any, field: str = "learned_at") -> str:
    """``x`` as the stores write a time (UTC, fixed width), between ``EARLIEST`` and ``LATEST``."""
    check_text(x, field, 64)
    try:
        t = datetime.fromisoformat(x)
    except ValueError:
        raise FactError(field, f"is {shown(x)}, expected an ISO 8601 time") from None
    if t.tzinfo is None:
        t = t.replace(tzinfo=timezone.utc)
    try:
        t = t.astimezone(timezone.utc)
    except OverflowError:
        t = EARLIEST.replace(year=1) if t.year < 2000 else LATEST.replace(year=9999)
    if not EARLIEST <= t < LATEST:
        raise FactError(field, f"is {shown(x)}, expected a time from {EARLIEST.year} to {LATEST.year - 1}")
    return t.strftime("%Y-%m-%dT%H:%M:%S.%fZ")


def _number(x: Any, field: str) -> None:
    if not isinstance(x, (int, float)) or isinstance(x, bool) or not math.isfinite(x) or abs(x) > 1e15:
        raise FactError(field, f"is {shown(x)}, expected a finite number")


def _cost(x: Any, field: str) -> None:
    if x is not None and len(check_list(x, field, _number)) != 2:
        raise FactError(field, f"has {len(x)} numbers, expected 2 (expected, executed)")


def _recommendation(r: Any, field: str) -> None:
    if not isinstance(r, dict):
        raise FactError(field, f"is {kind_of(r)}, expected an object")
    for name, allowed in (("when", _TIMING), ("duration", _DURATION), ("mode", _MODE)):
        check_one_of(r.get(name), f"{field}.{name}", allowed)
    if set(r) - {"when", "duration", "mode"}:
        raise FactError(f"{field}.{sorted(set(r) - {'when', 'duration', 'mode'})[0]}", "is not a field of a recommendation")


def _declaration(text: Any, field: str) -> None:
    """``;@`` lines holding one ``(:hazard NAME ...)``, read by the reader of domain files (its
    fit is judged against the domain at recall)."""
    check_text(text, field, MAX_TEXT, lines=True)
    lines = text.strip("\n").splitlines()
    if not lines or not all(line.startswith(";@") for line in lines):
        raise FactError(field, "is not ';@' lines only")
    try:
        nodes = parse_declarations(Source("<learned>", text))
    except InputError as e:
        raise FactError(field, f"does not parse: {e.message}") from None
    if (len(nodes) != 1 or not isinstance(nodes[0], SList) or len(nodes[0]) < 2
            or not isinstance(nodes[0][0], Sym) or nodes[0][0].lower() != ":hazard"):
        raise FactError(field, "is not one '(:hazard NAME ...)' declaration")


def _atoms(x: Any, field: str) -> None:
    check_list(x, field, check_atom)


def _names(x: Any, field: str) -> None:
    check_list(x, field, check_name)


def _opt(check):
    return lambda x, field: check(x, field, none=True)


_PLAIN = lambda x, field: check_int(x, field)  # noqa: E731
# kind -> its body's fields and the check of each (every one required)
BODIES: dict[str, dict[str, Any]] = {
    "source": {"atom": check_atom},
    "hazard": {"expected": _atoms, "actual": _atoms, "step": _PLAIN, "action": _opt(check_atom), "mission": _PLAIN,
               "hazard": check_name, "hazard_class": _opt(check_name), "source_facts": _atoms},
    "avoid": {"schema": check_name},
    "class": {"name": check_name, "schemas": _names, "visibility": _names, "recommendation": _recommendation},
    "escalation": {"class": check_name, "response": lambda x, f: check_one_of(x, f, _RESPONSES)},
    "unlocked": {"predicate": check_name},
    "learned": {"name": check_name, "class": _opt(check_name), "bound": lambda x, f: check_one_of(x, f, ("complete", "sound")),
                "strikes": lambda x, f: check_int(x, f, 1, none=True), "declaration": _declaration},
}
OPTIONAL = {"hazard": {"cost": _cost}}


def _key_rule(kind: str, key: str, b: dict) -> str:
    """What is wrong with a fact's key given its body ('' when nothing): a key is its identity."""
    want = {"source": b["atom"] if kind == "source" else None, "avoid": b.get("schema"),
            "unlocked": b.get("predicate"), "escalation": f"{b.get('class')}:{b.get('response')}",
            "class": json.dumps(b, sort_keys=True)}.get(kind)
    if kind in ("source", "avoid", "unlocked", "escalation", "class"):
        return "" if key == want else "is not the one its body gives (a fact's key is its identity)"
    if kind == "hazard":
        return "" if _HAZARD_KEY.fullmatch(key) else "expected MISSION:STEP:N (after RUN/AGENT/)"
    if not _DIGEST.fullmatch(key):
        return "expected sha256: and 16 hex digits"
    return ""


def check_body(kind: str, key: str, body: dict, strict: bool) -> None:
    """The fields of a body of ``kind`` that are there, each of its type and syntax; ``strict``
    (an import): every field there and no other, and the key the one the body gives."""
    fields, optional = BODIES[kind], OPTIONAL.get(kind, {})
    for name, check in {**fields, **optional}.items():
        if name in body:
            check(body[name], f"body.{name}")
        elif strict and name in fields:
            raise FactError(f"body.{name}", "is missing")
    if strict:
        unknown = sorted(set(body) - set(fields) - set(optional))
        if unknown:
            raise FactError(f"body.{unknown[0]}", f"is not a field of a {kind} fact")
        if kind == "learned":
            name = str(parse_declarations(Source("<learned>", body["declaration"]))[0][1])
            if name != body["name"]:
                raise FactError("body.name", f"is {shown(body['name'])}, its declaration's {shown(name)}")
        wrong = _key_rule(kind, key, body)
        if wrong:
            raise FactError("key", f"{shown(key)} {wrong}")


def check_fact(domain: Any, world: Any, kind: Any, key: Any, body: Any, mission: Any, agent: Any, run: Any,
               learned_at: Any, strict: bool = False) -> str:
    """FactError for the first field of the fact that is not well formed, else its ``learned_at``
    as the stores write it.  ``strict``: as ``afplan knowledge import`` judges (``check_body``),
    and the world '' exactly for the domain-wide kinds; otherwise as a store judges what it
    writes and reads: whatever could hurt a reader (types, ranges, syntax, Unicode, size)."""
    check_text(domain, "domain")
    check_one_of(kind, "kind", KINDS)
    check_text(world, "world", empty=True)
    if strict and (world == "") != (kind in WIDE_KINDS):
        raise FactError("world", f"is {shown(world)}: the world of a {kind} fact is "
                        + ("'' (it holds in every world)" if kind in WIDE_KINDS else "the world it holds in"))
    check_text(key, "key", MAX_TEXT)
    check_int(mission, "mission")
    check_text(agent, "agent", empty=not strict)
    check_text(run, "run", empty=not strict)
    when = check_time(learned_at)
    if not isinstance(body, dict):
        raise FactError("body", f"is {kind_of(body)}, expected an object")
    check_json(body, "body")
    check_body(kind, key, body, strict)
    return when


def check_json(x: Any, field: str, depth: int = 0) -> None:
    """Every value within limits: nesting, strings (Unicode, length), numbers (finite)."""
    if depth > MAX_DEPTH:
        raise FactError(field, f"nests deeper than {MAX_DEPTH}")
    if isinstance(x, dict):
        for k, v in x.items():
            check_text(k, f"{field} (a field name)", MAX_NAME)
            check_json(v, f"{field}.{k}", depth + 1)
    elif isinstance(x, list):
        if len(x) > MAX_ITEMS:
            raise FactError(field, f"has {len(x)} items, at most {MAX_ITEMS} allowed")
        for i, v in enumerate(x):
            check_json(v, f"{field}[{i}]", depth + 1)
    elif isinstance(x, str):
        check_text(x, field, MAX_TEXT, empty=True, lines=True)
    elif isinstance(x, float) and not math.isfinite(x):
        raise FactError(field, f"is {x!r}, not a number JSON holds")
    elif isinstance(x, int) and not isinstance(x, bool) and abs(x) > MAX_ID:
        raise FactError(field, "is a number too large")
    elif not isinstance(x, (bool, int, float, type(None))):
        raise FactError(field, f"is {kind_of(x)}")


def depth_of(text: str, limit: int) -> int:
    """The nesting of the JSON ``text`` (strings left out), counted no further than ``limit + 1``:
    what may be handed to a recursive parser.  Innermost pairs are removed ``limit`` times (each pass
    a regular expression's, in C); brackets left over are counted one by one (deeper, or unpaired)."""
    bare = re.sub(r'"(?:[^"\\]|\\.)*"', "", text)
    bare = re.sub(r"[^\[\]{}]+", "", bare)
    for n in range(limit + 1):
        if not bare:
            return n
        bare = re.sub(r"\[\]|\{\}", "", bare)
    # left over: deeper, or brackets that do not pair (the parser then says where)
    depth = deepest = 0
    for c in bare:
        depth += 1 if c in "[{" else -1
        deepest = max(deepest, depth)
        if deepest > limit:
            return limit + 1
    return deepest


def load_body(text: Any) -> Any:
    """A body's JSON, read back from a store: FactError unless it is within the limits."""
    if not isinstance(text, str):
        raise FactError("body", f"is {kind_of(text)} in the store, expected JSON text")
    if len(text) > MAX_BODY:
        raise FactError("body", f"is {len(text)} characters of JSON, at most {MAX_BODY} allowed")
    if depth_of(text, MAX_DEPTH + 1) > MAX_DEPTH + 1:
        raise FactError("body", f"nests deeper than {MAX_DEPTH}")
    try:
        return json.loads(text, parse_constant=_no_constant, parse_int=parse_int)
    except (ValueError, RecursionError) as e:
        raise FactError("body", f"is not JSON ({e})") from None


def _no_constant(name: str):
    raise ValueError(f"{name} is not a number JSON holds")


def parse_int(text: str) -> int:
    if len(text.lstrip("-")) > 20:
        raise ValueError(f"a number of {len(text.lstrip('-'))} digits")
    return int(text)
