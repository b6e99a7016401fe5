"""S-expressions with source positions: the first stage of reading PDDL.

A PDDL file is read twice from one text: once as PDDL (comments skipped), and
once for the afplan declarations, which live in comment lines starting with
``;@`` so that every other PDDL tool ignores them.  Both readings keep the
character offset of every node, so that any later stage can name the file,
line and column of what it rejects.
"""

from __future__ import annotations

import bisect
import re
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import InputError, Loc

_TOKEN = re.compile(r"\(|\)|;[^\n]*|[^\s();]+")
_DECLARATION_LINE = re.compile(r"^[ \t]*;@([^\n]*)", re.M)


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


@dataclass
class Source:
    """The text of one file and the way from offsets to line and column."""

    name: str
    text: str
    _line_starts: list[int] = field(default_factory=list, repr=False)

    @classmethod
    def from_path(cls, path: str | Path) -> "Source":
        p = Path(path)
        try:
            text = p.read_text(encoding="utf-8", errors="replace")
        except FileNotFoundError:
            raise InputError("no such file", Loc(str(path))) from None
        except IsADirectoryError:
            raise InputError("is a directory, expected a PDDL file", Loc(str(path))) from None
        except OSError as e:
            raise InputError(f"cannot read: {e.strerror}", Loc(str(path))) from None
        return cls(str(path), text)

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
    """Read every top-level S-expression of ``text`` (default: the source's text)."""
    text = source.text if text is None else text
    stack: list[SList] = []
    top: list[Node] = []
    first_close = -1  # where the first top-level list (define) closed: where a stray ')' comes from
    for m in _TOKEN.finditer(text):
        tok = m.group()
        if tok == "(":
            stack.append(SList(m.start()))
        elif tok == ")":
            if not stack:
                hint = ""
                if first_close >= 0:
                    opened, closed = source.loc(top[0]), source.loc(first_close)
                    hint = (f" (the list opened at {opened.line}:{opened.col} was closed at "
                            f"{closed.line}:{closed.col})")
                raise source.error(m.start(), "unbalanced ')': no '(' is open here" + hint)
            done = stack.pop()
            if not stack and first_close < 0:
                first_close = m.start()
            (stack[-1] if stack else top).append(done)
        elif tok[0] == ";":
            continue
        else:
            (stack[-1] if stack else top).append(Sym(tok, m.start()))
    if stack:
        raise source.error(stack[-1], "unbalanced '(': this list is never closed")
    return top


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
