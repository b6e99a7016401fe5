"""What the commands share: loading tasks, checking and writing outputs, JSON on stdout.

Every output a command is given (``--plan-file``, ``--trace``, ``--figures``, ``-o``)
is checked before any work with ``check_output_file`` / ``check_output_dir``: the
path must be writable, or creatable under the nearest existing directory.  Missing
parent directories are created only when the output is written (``atomic_write``,
``write_files``, ``trace_output``), so a command that fails leaves nothing behind.
"""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING, Any, Iterator

import click

from ..errors import InputError, Loc

if TYPE_CHECKING:
    from ..agent.trace import TraceLock
    from ..authoring.declarations import AuthoredDomain
    from ..pddl.model import Problem


def allow_domain_mismatch_option(command):
    """``--allow-domain-mismatch``, shared by every command that reads a domain and a problem."""
    return click.option(
        "--allow-domain-mismatch", is_flag=True,
        help="Read a problem whose (:domain X) names another domain than the domain file's "
             "(an error otherwise: Fast Downward refuses such a pair); compiled problems name "
             "the domain they are compiled with.")(command)


# The options several commands share, each defined once (as sqlite-utils' output_options):
# what differs between commands is only what the help says the option does there.

class DesignName(click.ParamType):
    """A design of the agent registry (``agent/designs.py``) one game can play: not a design
    that needs a batch (memory carried across episodes, training) or a fleet."""

    name = "DESIGN"

    def convert(self, value, param, ctx):
        from ..agent.designs import design

        try:
            found = design(value)
        except ValueError as e:
            self.fail(str(e), param, ctx)
        if found.memory or found.trained or found.fleet:
            self.fail(f"'{value}' plays across episodes: use it in an experiment file (afplan batch)"
                      + (" or afplan fleet" if found.fleet else ""), param, ctx)
        return found


def design_option(help: str):
    return click.option("--design", type=DesignName(), default="antifragile", show_default=True, help=help)


CACHE_HELP = ("Translate afresh: no Fast Downward translation read from or written to the translation "
              "cache ($AFPLAN_CACHE/translations, by default ~/.cache/afplan/translations; AFPLAN_NO_CACHE=1 "
              "does the same). The cache only saves time: a game plays the same with or without it.")


def cache_option(help: str = CACHE_HELP):
    """``--no-cache`` (the parameter ``no_cache``), for ``use_translation_cache``."""
    return click.option("--no-cache", "no_cache", is_flag=True, help=help)


def use_translation_cache(no_cache: bool) -> None:
    """Whether the command's translations use the cache (``planning/translations.py``): not
    with --no-cache, nor when its folder cannot be written (noted once, here, rather than
    by each worker).  Either way ``AFPLAN_NO_CACHE`` says so to this process and to the
    workers it starts, which inherit its environment (a Dask cluster's own do not)."""
    from ..planning import translations

    cache = translations.user_cache()
    if cache is None or (not no_cache and cache.usable()):
        return
    os.environ[translations.NO_CACHE_ENV] = "1"


def json_option(help: str):
    """``--json`` (the parameter ``as_json``): the command's data as JSON on stdout."""
    return click.option("--json", "as_json", is_flag=True, help=help)


def timeout_option(help: str = "Seconds per planner call.", default: float | None = None):
    """``--timeout S``: wall-clock seconds, above 0 (None: no limit)."""
    return click.option("--timeout", type=click.FloatRange(min=0, min_open=True), default=default,
                        show_default=default is not None, help=help)


def seed_option(help: str, default: int | None = None):
    """``--seed N``: the seed of the environment (None: the scenario's)."""
    return click.option("--seed", type=int, default=default, show_default=default is not None, help=help)


def config_option(help: str = "Fast Downward configuration.", default: str | None = "optimal"):
    """``--config``: a Fast Downward configuration by name, or a search string."""
    return click.option("--config", default=default, show_default=default is not None, help=help)


def planner_option(help: str = "unified-planning engine."):
    """``--planner NAME``: any installed unified-planning engine (Fast Downward by default)."""
    return click.option("--planner", default="fast-downward", show_default=True, help=help)


def route_option(help: str):
    """``--route auto|up|driver``: how the planner is called."""
    return click.option("--route", type=click.Choice(["auto", "up", "driver"]), default="auto",
                        show_default=True, help=help)


def scenario_option(help: str):
    """``--scenario FILE``: a scenario file (TOML)."""
    return click.option("--scenario", type=click.Path(dir_okay=False), help=help)


def problem_option(help: str):
    """``--problem FILE``: a problem file (for a game, its one-mission scenario)."""
    return click.option("--problem", type=click.Path(dir_okay=False), help=help)


def hazards_option(help: str, default: str = "declared"):
    """``--hazards declared|learn``: the agent is told the domain's hazards, or learns them."""
    return click.option("--hazards", type=click.Choice(["declared", "learn"]), default=default,
                        show_default=True, help=help)


def knowledge_option(help: str, required: bool = False):
    """``--knowledge STORE`` (the parameter ``store``): a knowledge store."""
    return click.option("--knowledge", "store", required=required, metavar="STORE", help=help)


def world_option(help: str = "The world's name in the knowledge store (default: the problem's name)."):
    """``--world NAME`` (the parameter ``world_name``): the world's name in a knowledge store."""
    return click.option("--world", "world_name", metavar="NAME", help=help)


def store_options(help: str):
    """``--knowledge STORE`` (the parameter ``store``), ``--agent`` and ``--world``: a knowledge
    store and the names the agent and its world have in it."""
    def decorate(command):
        for option in reversed((
                knowledge_option(help),
                click.option("--agent", "agent_name", default="agent-1", show_default=True,
                             help="The agent's name in the knowledge store."),
                world_option())):
            command = option(command)
        return command
    return decorate


@contextlib.contextmanager
def knowledge_session(store: str | None, scenario, options, agent_name: str, world_name: str | None):
    """The agent's ``Session`` on the knowledge store (``--knowledge``, ``--agent``,
    ``--world``), or None without a store or for a design that neither learns nor recalls."""
    if store is None:
        yield None
        return
    import uuid

    from ..agent.memory import Session
    from ..store import open_store

    if not options.mechanisms.learns:
        note(f"--knowledge: the {options.design.name} agent neither learns nor recalls; the store is not used")
        yield None
        return
    store_parents(store)
    with open_store(store) as opened:
        run = f"run-{uuid.uuid4().hex[:12]}"
        yield Session(opened, scenario.authored.domain.name, world_name or scenario.problem.name, agent_name, run)


def load_task(domain: str, problem: str | None, allow_domain_mismatch: bool = False,
         intended: tuple[str, ...] = ()) -> tuple[AuthoredDomain, Problem | None]:
    """The authored domain (a FOND one determinised, ``intended`` its ACTION=K choices)
    and the problem."""
    # Imported here: every command module imports this one, and `afplan --help` must not
    # pay for the PDDL machinery.
    from ..authoring.declarations import read_authored
    from ..authoring.fond import parse_intended
    from ..pddl.reader import read_problem

    authored = read_authored(domain, parse_intended(intended))
    return authored, (read_problem(problem, authored.domain, allow_domain_mismatch) if problem else None)


def _nearest_existing(path: Path) -> Path:
    """The nearest ancestor of ``path`` that exists, as the user wrote it ('.' at worst)."""
    p = path
    while not p.exists() and p != p.parent:
        p = p.parent
    return p


def _check_under(path: Path, option: str, what: str) -> None:
    """``path`` does not exist: its nearest existing ancestor must be a directory one can write in."""
    base = _nearest_existing(path)
    if not base.is_dir():
        raise InputError(f"{option}: cannot write the {what}: '{base}' is not a directory", Loc(str(path)))
    _probe(base, path, option, what)


def _probe(directory: Path, path: Path, option: str, what: str) -> None:
    """Create and remove a file in ``directory``: the only sure test (permission bits say
    nothing to root, nor about read-only or virtual file systems such as /proc)."""
    try:
        fd, probe = tempfile.mkstemp(prefix=".afplan-probe-", dir=directory)
    except OSError as e:
        raise InputError(f"{option}: cannot write the {what}: {e.strerror} in '{directory}'",
                         Loc(str(path))) from None
    os.close(fd)
    os.unlink(probe)


def check_output_file(path: str | Path | None, option: str) -> None:
    """Before any work: can ``option``'s file ``path`` be written (missing directories created)?
    None (the option not given) passes."""
    if path is None:
        return
    p = Path(path)
    if p.is_dir():
        raise InputError(f"{option}: cannot write the file: it is a directory", Loc(str(path)))
    if _special(p):  # a device or a pipe: opening it could block or consume
        if not os.access(p, os.W_OK):
            raise InputError(f"{option}: cannot write the file: Permission denied", Loc(str(path)))
        return
    if p.exists():
        try:
            open(p, "a").close()  # opened for appending: nothing in it changes
        except OSError as e:
            raise InputError(f"{option}: cannot write the file: {e.strerror}", Loc(str(path))) from None
        _probe(p.absolute().parent, p, option, "file")  # written whole, through a file beside it
        return
    _check_under(p, option, "file")


def check_output_dir(path: str | Path | None, option: str) -> None:
    """Before any work: can files be written into ``option``'s directory ``path`` (created if
    missing)?  None (the option not given) passes."""
    if path is None:
        return
    p = Path(path)
    if p.exists():
        if not p.is_dir():
            raise InputError(f"{option}: cannot write the directory: it is a file", Loc(str(path)))
        _probe(p, p, option, "directory")
        return
    _check_under(p, option, "directory")


def _make_parents(path: Path, option: str) -> list[Path]:
    """Create the missing directories above ``path``; return them, deepest first."""
    missing = []
    p = path.absolute().parent
    while not p.exists():
        missing.append(p)
        p = p.parent
    try:
        path.absolute().parent.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        _remove_dirs(missing)
        raise InputError(f"{option}: cannot write the file: {e.strerror}", Loc(str(path))) from None
    return missing


def _remove_dirs(dirs: list[Path]) -> None:
    for d in dirs:  # deepest first; one somebody else put a file in stays
        try:
            d.rmdir()
        except OSError:
            break


@contextlib.contextmanager
def trace_output(path: str | Path, option: str = "--trace") -> Iterator[TraceLock]:
    """Hold the trace file ``path`` (another run given it is refused: exit 2, nothing touched);
    yields the lock, which the game's ``Trace`` writes under.

    Creates missing parent directories; when the command ends with nothing written (it
    failed on its input), removes the file and those directories again."""
    from ..agent.trace import hold

    check_output_file(path, option)
    created = _make_parents(Path(path), option)
    try:
        with hold(path) as lock:
            yield lock
    finally:
        if not Path(path).exists():
            _remove_dirs(created)


def hold_trace(path: str | Path | None, option: str = "--trace") -> TraceLock | None:
    """``trace_output`` for the rest of the running command (until its click context closes):
    the lock to write the trace under (None without a path)."""
    if not path:
        return None
    return click.get_current_context().with_resource(trace_output(path, option))


def _special(path: Path) -> bool:
    """Is ``path`` there and neither a regular file nor a directory (a device, a pipe)?"""
    return path.exists() and not path.is_file() and not path.is_dir()


def atomic_write(path: str | Path, text: str, option: str = "output") -> None:
    """Write ``text`` to ``path`` whole or not at all (a temporary file, then a rename);
    missing parent directories are created.  A path that exists and is no regular file (a
    device such as /dev/null, a pipe) is written to as it is: a rename would replace it."""
    path = Path(path)
    if _special(path):
        try:
            with open(path, "w") as f:
                f.write(text)
        except OSError as e:
            raise InputError(f"{option}: cannot write to it: {e.strerror}", Loc(str(path))) from None
        return
    created = _make_parents(path, option)
    parent = path.absolute().parent
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=parent)
    except OSError as e:
        _remove_dirs(created)
        raise InputError(f"{option}: cannot write the file: {e.strerror}", Loc(str(path))) from None
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        _remove_dirs(created)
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


def intended_option(f):
    return click.option("--intended", multiple=True, metavar="ACTION=K",
                        help="A FOND action's intended outcome (K from 1; default the first listed); "
                             "its other outcomes are hazards. Repeatable.")(f)


def store_parents(spec: str | None, option: str = "--knowledge") -> None:
    """A new SQLite store's missing directories, created (a URL, or a store that exists, is
    left to ``open_store`` to check); an InputError when they cannot be."""
    if spec is None or "://" in spec or Path(spec).exists():
        return
    _check_under(Path(spec), option, "knowledge store")
    _make_parents(Path(spec), option)
