"""S-expressions with source positions: the first stage of reading PDDL.

A PDDL file is read twice from one text: once as PDDL (comments skipped), and
once for the afplan declarations, which live in comment lines starting with
``;@`` so that every other PDDL tool ignores them.  Both readings keep the
character offset of every node, so that any later stage can name the file,
line and column of what it rejects.

What the reader accepts, every tool after it (afplan's own stages, Fast
Downward's translator, unified-planning's reader, the ``pddl`` package) must
read too, so the text is checked here, before anything is built from it:

- **Text, UTF-8.**  A file that is not valid UTF-8 and holds control bytes (a
  PNG, random bytes, UTF-16) is refused as "not a text file" (one without control
  bytes is read as Latin-1, as Fast Downward reads every file); a UTF-8
  byte-order mark is dropped (columns of the first line count from the first
  character after it); a NUL byte or another control character outside
  comments is refused where it stands.
- **ASCII names.**  Fast Downward reads ASCII names only (it refuses any other
  character outside comments), so a non-ASCII name is refused where it stands;
  comments may hold any text.  A '?' inside a name is refused too: Fast Downward
  splits ``a?b`` into ``a`` and ``?b``.
- **Nesting depth.**  At most ``MAX_DEPTH`` (32) levels of parentheses, counting
  ``(define ...)`` as the first.  Real files nest at most 7 deep (every IPC
  file in the shared benchmarks); unified-planning's reader fails with a
  RecursionError beyond about 46 levels of formula nesting, and afplan's
  compilation adds up to five levels (visibility, hazard guards), so 32 keeps
  every reader of afplan's output safe.  afplan's own stages recurse once or
  twice per level, far below Python's limit.  Deeper text is refused at the
  parenthesis that goes too deep: "nesting deeper than 32 levels of parentheses".
"""

from __future__ import annotations

import bisect
import re
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import InputError, Loc, read_input_bytes

_TOKEN = re.compile(r"\(|\)|;[^\n]*|[^\s();]+")
_DECLARATION_LINE = re.compile(r"^[ \t]*;@([^\n]*)", re.M)
_NOT_PRINTABLE_ASCII = re.compile(r"[^\x21-\x7e]")
_BOM = "\ufeff"

MAX_DEPTH = 32


class Sym(str):
    """A symbol token; a str that remembers its offset in the source."""

    __slots__ = ("offset",)
    offset: int

    def __new__(cls, text: str, offset: int) -> "Sym":
        s = super().__new__(cls, text)
        s.offset = offset
        return s


class SList(list):
    """A parenthesised list; remembers the offset of its opening parenthesis."""

    __slots__ = ("offset",)

    def __init__(self, offset: int):
        super().__init__()
        self.offset = offset


Node = Sym | SList

_BINARY_BYTES = re.compile(rb"[\x00-\x08\x0e-\x1f\x7f]")


def _decode(data: bytes, name: str) -> str:
    """The text of a file: UTF-8; or, without control bytes, an 8-bit legacy text (Fast
    Downward reads files as Latin-1, so old files with accents in comments keep working:
    outside comments ``symbol`` refuses any non-ASCII character anyway)."""
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        if _BINARY_BYTES.search(data) is None:
            return data.decode("latin-1")
        raise InputError(f"not a text file (not valid UTF-8: byte {e.start} is 0x{data[e.start]:02x}, and "
                         "it holds control bytes); PDDL files are UTF-8 or ASCII text", Loc(name)) from None


@dataclass
class Source:
    """The text of one file and the way from offsets to line and column."""

    name: str
    text: str
    _line_starts: list[int] = field(default_factory=list, repr=False)

    def __post_init__(self) -> None:
        if self.text.startswith(_BOM):  # offsets (and columns) count from after the mark
            self.text = self.text[len(_BOM):]

    @classmethod
    def from_path(cls, path: str | Path) -> "Source":
        data = read_input_bytes(path, "", "a PDDL file")
        return cls(str(path), _decode(data, str(path)))

    def loc(self, node_or_offset: Node | int) -> Loc:
        offset = node_or_offset if isinstance(node_or_offset, int) else node_or_offset.offset
        if not self._line_starts:
            self._line_starts = [0] + [m.end() for m in re.finditer("\n", self.text)]
        i = bisect.bisect_right(self._line_starts, offset) - 1
        return Loc(self.name, i + 1, offset - self._line_starts[i] + 1)

    def error(self, node_or_offset: Node | int, message: str) -> InputError:
        return InputError(message, self.loc(node_or_offset))

    def end(self) -> int:
        return len(self.text)


def parse(source: Source, text: str | None = None) -> list[Node]:
    """Read every top-level S-expression of ``text`` (default: the source's text).

    Iterative (an explicit stack), and refusing lists nested deeper than
    ``MAX_DEPTH``, so that no later stage recurses deeper than it can.
    """
    text = source.text if text is None else text
    stack: list[SList] = []
    top: list[Node] = []
    first_close = -1  # where the first top-level list (define) closed: where a stray ')' comes from
    for m in _TOKEN.finditer(text):
        tok = m.group()
        if tok == "(":
            if len(stack) >= MAX_DEPTH:
                raise source.error(m.start(), f"nesting deeper than {MAX_DEPTH} levels of parentheses "
                                   "(afplan's limit, so that every PDDL tool reads what it writes)")
            stack.append(SList(m.start()))
        elif tok == ")":
            if not stack:
                raise _unbalanced_close(source, top, first_close, m.start())
            done = stack.pop()
            if not stack and first_close < 0:
                first_close = m.start()
            (stack[-1] if stack else top).append(done)
        elif tok[0] == ";":
            continue
        else:
            (stack[-1] if stack else top).append(symbol(source, tok, m.start()))
    if stack:
        raise source.error(stack[-1], "unbalanced '(': this list is never closed")
    return top


def _unbalanced_close(source: Source, top: list[Node], first_close: int, offset: int) -> InputError:
    hint = ""
    if first_close >= 0:
        opened, closed = source.loc(top[0]), source.loc(first_close)
        hint = f" (the list opened at {opened.line}:{opened.col} was closed at {closed.line}:{closed.col})"
    return source.error(offset, "unbalanced ')': no '(' is open here" + hint)


def symbol(source: Source, tok: str, offset: int) -> Sym:
    """A name token, refused where Fast Downward would not read it the same way."""
    bad = _NOT_PRINTABLE_ASCII.search(tok)
    if bad is not None:
        c = bad.group()
        at = offset + bad.start()
        if c == "\x00":
            raise source.error(at, "NUL byte in the text (is this a text file?)")
        if ord(c) < 0x20 or ord(c) == 0x7f:
            raise source.error(at, f"control character U+{ord(c):04X} in a name")
        raise source.error(offset, f"non-ASCII name '{tok}': Fast Downward reads ASCII names only")
    if "?" in tok[1:]:
        raise source.error(offset + tok.index("?", 1), f"'?' inside the name '{tok}': only a variable "
                           "starts with '?' (Fast Downward splits the name there)")
    return Sym(tok, offset)


def declaration_text(source: Source) -> str:
    """The ``;@`` comment contents of a file, at their own offsets, all else blanked.

    Blanking (not deleting) keeps every offset valid, so a declaration's
    position in the returned text is its position in the file.
    """
    chars = [c if c == "\n" else " " for c in source.text]
    for m in _DECLARATION_LINE.finditer(source.text):
        chars[m.start(1):m.end(1)] = m.group(1)
    return "".join(chars)


def parse_declarations(source: Source) -> list[Node]:
    if ";@" not in source.text:
        return []
    return parse(source, declaration_text(source))
