"""Number formats and the tables a benchmark prints."""

from __future__ import annotations


def fmt(x: float | None, spec: str = ".3f", scale: float = 1.0) -> str:
    """``x * scale`` formatted, "-" when not measured."""
    return "-" if x is None else format(x * scale, spec)


def mib(kib: float | None) -> str:
    return "-" if not kib else f"{kib / 1024:.0f}"


def markdown(head: list[str], rows: list[list]) -> str:
    """A Markdown table (the README's tables are pasted from these)."""
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(str(x) for x in row) + " |" for row in rows]
    return "\n".join(lines)


def aligned(head: list[str], rows: list[list]) -> str:
    """Columns padded to their widest cell, the first left-aligned, the others right-aligned."""
    lines = [head] + [[str(x) for x in row] for row in rows]
    widths = [max(len(line[i]) if i < len(line) else 0 for line in lines) for i in range(len(head))]
    return "\n".join("  ".join(x.rjust(w) if i else x.ljust(w) for i, (x, w) in enumerate(zip(line, widths)))
                     for line in lines)
