"""Finding what planner processes and temporary files a test left behind.

Every process a test starts carries a marker in its environment (``MARK``, inherited by
Fast Downward's translator and search), so a survivor is found in /proc even once it has
been orphaned; multiprocessing's forkserver children carry the server's environment and
are found as the server's children instead (``forked``).
"""

from __future__ import annotations

import multiprocessing.util
import os
import signal
import tempfile
import time
import uuid
from pathlib import Path

import pytest

MARK = "AFPLAN_TEST_MARK"

SERVERS = (b"multiprocessing.forkserver", b"multiprocessing.resource_tracker")


def interruptible() -> None:
    """A child's ``preexec_fn``: SIGINT at its default, whatever this process inherited (a
    shell's background job ignores it), so that the child's Python raises KeyboardInterrupt."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def zombie(pid: int) -> bool:
    """Whether ``pid`` has exited and waits to be reaped (or is gone)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] in ("Z", "X")
    except (OSError, IndexError):
        return True


def parent_of(pid: int) -> int | None:
    try:
        return int(Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[1])
    except (OSError, ValueError):
        return None


def cmdline(pid: int) -> bytes:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes()
    except OSError:
        return b""


def pids() -> list[int]:
    return [int(e.name) for e in Path("/proc").iterdir() if e.name.isdigit()]


def servers(of: int | None = None) -> list[int]:
    """The multiprocessing servers (forkserver, resource tracker) that are children of ``of``."""
    of = os.getpid() if of is None else of
    return [p for p in pids() if parent_of(p) == of and any(s in cmdline(p) for s in SERVERS)]


def forked(of: int | None = None) -> list[int]:
    """The processes the forkserver among ``of``'s children has forked, zombies included."""
    return [p for p in pids() if parent_of(p) in servers(of)]


def marked(mark: str) -> list[int]:
    """Live processes whose environment carries ``mark`` (zombies have none), but our servers."""
    found = []
    ours = servers()
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit() or int(entry.name) in [os.getpid(), *ours]:
            continue
        try:
            environ = (entry / "environ").read_bytes()
        except OSError:
            continue  # gone, or not ours
        if f"{MARK}={mark}".encode() in environ.split(b"\0"):
            found.append(int(entry.name))
    return found


def children() -> list[int]:
    """This process's children, zombies included, but multiprocessing's servers."""
    ours = servers()
    return [p for p in pids() if parent_of(p) == os.getpid() and p not in ours]


def temporary_files(root: Path, ours: bool) -> list[Path]:
    """What is in ``root``; with ``ours``, but where this process's forkserver has its socket."""
    return [p for p in root.iterdir() if not (ours and p.name.startswith("pymp-") and servers())]


def assert_nothing_left(mark: str, root: Path, grace: float = 1.0, ours: bool = True) -> None:
    """``ours``: the planners were this process's (its forkserver may have started in ``root``)."""
    # A process sent SIGKILL can take a moment to vanish from /proc.
    end = time.monotonic() + grace
    while (marked(mark) or children() or forked()) and time.monotonic() < end:
        time.sleep(0.05)
    assert marked(mark) == [], "planner processes left running"
    assert children() == [], "unreaped children left"
    assert forked() == [], "forked planner processes left"
    assert temporary_files(root, ours) == [], "temporary files left"


def short_root(tmp_path: Path) -> Path:
    """An empty directory for planners' temporary files, at a path short enough for
    multiprocessing's forkserver socket below it (pytest-xdist's ``tmp_path`` is not; the
    planner would take its slow way): a symbolic link from /tmp into ``tmp_path``, removed
    when the test process ends."""
    root = tmp_path / "tmp"
    root.mkdir()
    link = Path(tempfile.mkdtemp(prefix="af-", dir="/tmp")) / "t"
    link.symlink_to(root)
    # after multiprocessing has removed its own directory below it (its priority -100)
    multiprocessing.util.Finalize(None, _remove_link, args=(link,), exitpriority=-200)
    return link


def _remove_link(link: Path) -> None:
    link.unlink(missing_ok=True)
    link.parent.rmdir()


@pytest.fixture
def isolated(tmp_path, monkeypatch):
    """A fresh marker and temporary root for this test's planner processes."""
    mark = uuid.uuid4().hex
    root = short_root(tmp_path)
    monkeypatch.setenv(MARK, mark)
    monkeypatch.setattr(tempfile, "tempdir", str(root))
    return mark, root
