"""What the commands share: loading tasks, writing outputs whole, JSON on stdout."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING, Any

import click

from ..errors import InputError, Loc

if TYPE_CHECKING:
    from ..authoring.declarations import AuthoredDomain
    from ..pddl.model import Problem


def load(domain: str, problem: str | None) -> tuple[AuthoredDomain, Problem | None]:
    # Imported here: every command module imports this one, and `afplan --help` must not
    # pay for the PDDL machinery.
    from ..authoring.declarations import read_authored
    from ..pddl.reader import read_problem

    authored = read_authored(domain)
    return authored, (read_problem(problem, authored.domain) if problem else None)


def atomic_write(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path`` whole or not at all (a temporary file, then a rename)."""
    path = Path(path)
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise InputError(f"cannot write: directory '{parent}' does not exist", Loc(str(path)))
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=parent)
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_files(directory: str | Path, files: dict[str, str]) -> None:
    """Write several files into ``directory``; none is replaced unless all could be written."""
    d = Path(directory)
    try:
        d.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise InputError(f"cannot create output directory: {e.strerror}", Loc(str(d))) from None
    staged = []
    try:
        for name, text in files.items():
            fd, tmp = tempfile.mkstemp(prefix=f".{name}.", dir=d)
            with os.fdopen(fd, "w") as f:
                f.write(text)
            staged.append((tmp, d / name))
        for tmp, final in staged:
            os.replace(tmp, final)
    except BaseException:
        for tmp, _ in staged:
            Path(tmp).unlink(missing_ok=True)
        raise


def emit_json(obj: Any) -> None:
    click.echo(json.dumps(obj, indent=2, sort_keys=False))


def note(message: str) -> None:
    """A diagnostic for the user, on stderr."""
    click.echo(f"afplan: {message}", err=True)
