"""TOML files read with their positions: ``file:line:col`` for errors on what tomllib read.

tomllib gives values without positions; ``TomlText`` finds them again in the text the
way a reader of the file would.  A place is named by a table, an index and a key:

- ``table`` None: the top of the file; ``"agent"``: the ``[agent]`` table, or with
  ``index`` the index-th ``[[agent]]`` table; ``"scenario.world"`` with ``index``: the
  ``[scenario.world]`` sub-table that belongs to the index-th ``[[scenario]]``;
- ``key``: the line ``key = ...`` inside that table; the column is that of the value
  (or, with ``at_key``, of the key itself);
- ``inner``: a key inside an inline table written as the key's value
  (``seeds = { from = 1, count = 20 }``; with ``at_key``, where that inner key is), and
  ``item``: one item of an array written as the key's value (``designs = ["plan-once",
  "bogus"]``).

A place that cannot be found falls back to the nearest enclosing one it can (the
table's header, then the first line of the file).  Scenario files
(``authoring/scenario.py``) and experiment files (``experiments/experiment_file.py``)
both read their TOML through here.
"""

from __future__ import annotations

import bisect
import re
import tomllib
from pathlib import Path
from typing import Any

from ..errors import InputError, Loc

# [table], [[table]], [table.sub] (keys of letters, digits, '_' and '-'), at a line's start
_HEADER = re.compile(r"^\s*(\[\[|\[)\s*([\w-]+(?:\s*\.\s*[\w-]+)*)\s*\]")


def decode(raw: bytes, path: Path, what: str) -> str:
    """The text of a TOML file: UTF-8, with or without a byte-order mark (``what``: "a
    scenario", say, for the messages)."""
    if raw.startswith(b"\xef\xbb\xbf"):
        raw = raw[3:]
    if b"\x00" in raw:
        raise InputError(f"not a text file (it holds NUL bytes; {what} is a TOML text file)",
                         Loc(str(path)))
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as e:
        before = raw[:e.start].decode("utf-8")
        line = before.count("\n") + 1
        col = len(before) - (before.rfind("\n") + 1) + 1
        raise InputError(f"not valid UTF-8 (byte 0x{raw[e.start]:02x}); {what} is a TOML text file",
                         Loc(str(path), line, col)) from None


class TomlText:
    """The text of one TOML file, its parsed table, and where each value is written."""

    def __init__(self, path: Path, text: str):
        self.path, self.text = path, text
        self.lines = text.splitlines(keepends=True)
        self.starts = [0]
        for ln in self.lines:
            self.starts.append(self.starts[-1] + len(ln))

    def loads(self) -> dict[str, Any]:
        """The table tomllib reads, or an InputError at the place tomllib names."""
        try:
            return tomllib.loads(self.text)
        except tomllib.TOMLDecodeError as e:
            m_ = re.search(r"\(at line (\d+), column (\d+)\)", str(e))
            msg = re.sub(r"\s*\(at line \d+, column \d+\)", "", str(e))
            loc = Loc(str(self.path), int(m_.group(1)), int(m_.group(2))) if m_ else Loc(str(self.path))
            raise InputError(f"not valid TOML: {msg}", loc) from None

    # ---- places

    def loc_of(self, table: str | None, index: int | None, key: str | None, at_key: bool = False,
               inner: str | None = None, item: Any = None) -> Loc:
        """Where the value of ``key`` of a table is written (see the module docstring)."""
        line = self.find(table, index, key)
        if table is not None and "." in table and line is None:  # written inline, or missing
            root, _, sub = table.rpartition(".")
            if key is None:
                return self.loc_of(root, index, sub, at_key)
            return self.loc_of(root, index, sub, inner=key, item=item)
        if line is None:
            return Loc(str(self.path), 1, 1)
        text = self.lines[line]
        col = len(text) - len(text.lstrip()) + 1
        if key is not None and (not at_key or inner is not None):
            m_ = re.match(rf"\s*{re.escape(key)}\s*=\s*", text)
            if m_ is None:  # the key is not on this line: the table's header stands in
                return Loc(str(self.path), line + 1, col)
            col = m_.end() + 1
            start = self.starts[line] + m_.end()
            found = self._inner(start, inner, at_key) if inner is not None else None
            if item is not None:
                found = self.item_offset(found if found is not None else start, item)
            if found is not None:
                return self.loc_at(found)
        return Loc(str(self.path), line + 1, col)

    def loc_at(self, offset: int) -> Loc:
        line = bisect.bisect_right(self.starts, offset) - 1
        return Loc(str(self.path), line + 1, offset - self.starts[line] + 1)

    def error(self, message: str, table: str | None = None, index: int | None = None,
              key: str | None = None, at_key: bool = False, inner: str | None = None,
              item: Any = None) -> InputError:
        return InputError(message, self.loc_of(table, index, key, at_key, inner, item))

    def find(self, table: str | None, index: int | None, key: str | None) -> int | None:
        """The line (0-based) of ``key`` in the table (of its header without ``key``), or None."""
        if table is not None and "." in table:
            return self._find_sub(table, index, key)
        current, count, header_line = None, -1, None
        for i, ln in enumerate(self.lines):
            h = _header(ln)
            if h:
                current = h
                if current == table:
                    count += 1
                    if (index is None or count == index) and key is None:
                        return i
                    header_line = i if index is None or count == index else header_line
                continue
            in_place = (current is None and table is None) or (
                current == table and (index is None or count == index))
            if in_place and key is not None and re.match(rf"\s*{re.escape(key)}\s*=", ln):
                return i
        return header_line

    def _find_sub(self, table: str, index: int | None, key: str | None) -> int | None:
        """A sub-table ``[root.sub]`` of the index-th ``[[root]]`` (None when it has no header)."""
        root, _, sub = table.partition(".")
        current, count, in_block, header_line = None, -1, index is None, None
        for i, ln in enumerate(self.lines):
            h = _header(ln)
            if h:
                current = h
                if h == root:
                    count += 1
                    in_block = index is None or count == index
                elif in_block and h == table:
                    if key is None:
                        return i
                    header_line = i
                elif not h.startswith(root + "."):
                    in_block = in_block and index is None
                continue
            if in_block and current == table and key is not None and re.match(rf"\s*{re.escape(key)}\s*=", ln):
                return i
        return header_line

    def _inner(self, start: int, key: str, at_key: bool = False) -> int | None:
        """The offset of the value of ``key`` (or of ``key`` itself) in the inline table
        starting at ``start``."""
        end = self.text.find("\n", start)
        m_ = re.compile(rf"(?<![\w-]){re.escape(key)}\s*=\s*").search(self.text, start,
                                                                    len(self.text) if end < 0 else end)
        return None if m_ is None else m_.start() if at_key else m_.end()

    def item_offset(self, start: int, item: Any) -> int | None:
        """The offset of ``item`` in the array starting at ``start`` (strings in either quote)."""
        if isinstance(item, str):
            for quoted in (f'"{item}"', f"'{item}'"):
                found = self.text.find(quoted, start)
                if found >= 0:
                    return found
            return None
        m_ = re.compile(rf"(?<![\w.+-]){re.escape(str(item))}(?![\w.])").search(self.text, start)
        return m_.start() if m_ else None


def _header(line: str) -> str | None:
    m_ = _HEADER.match(line)
    return re.sub(r"\s+", "", m_.group(2)) if m_ else None
