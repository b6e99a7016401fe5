"""A throw-away PostgreSQL server on this machine, for the tests and the benchmark.

    with postgres_server() as server:
        url = server.create_database("scratch")   # postgresql://postgres@/scratch?host=...&port=...
        ...

Uses Debian's server binaries (``/usr/lib/postgresql/<version>/bin``: ``initdb``, ``pg_ctl``):
a new cluster in a temporary directory, listening only on a Unix socket in that directory
(no TCP port is opened; the port number only names the socket), trust authentication for
the superuser ``postgres``.  Run as root, the binaries run as the ``postgres`` user
(``runuser``), the server refusing root, with the directory given to that user.  On leaving
the ``with`` the server is stopped (it is waited for) and the directory removed.

``Unavailable`` (with the reason) when the binaries or psycopg are not there.
A plain module (no pytest in it): ``tests/store/conftest.py`` and ``bench/store.py`` use it.
"""

from __future__ import annotations

import contextlib
import glob
import os
import pwd
import re
import shutil
import socket
import subprocess
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator
from urllib.parse import quote

SUPERUSER = "postgres"
FAST = {"fsync": "off", "synchronous_commit": "off", "full_page_writes": "off"}  # tests: durability not measured


class Unavailable(Exception):
    """No PostgreSQL server can be started here (the message says why)."""


def binaries() -> Path:
    """The bin directory of the newest Debian PostgreSQL server installed."""
    found = [Path(p).parent for p in glob.glob("/usr/lib/postgresql/*/bin/initdb")
             if (Path(p).parent / "pg_ctl").exists()]
    if not found:
        raise Unavailable("postgresql server binaries not found: .ci/run installs Debian's postgresql")

    def version(p: Path) -> tuple[int, ...]:
        return tuple(int(x) for x in re.findall(r"\d+", p.parent.name)) or (0,)

    return max(found, key=version)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@dataclass
class Server:
    directory: Path  # the cluster's data (directory/data), log and socket
    port: int
    pid: int  # the postmaster

    def url(self, dbname: str = "postgres") -> str:
        return f"postgresql://{SUPERUSER}@/{dbname}?host={quote(str(self.directory), safe='/')}&port={self.port}"

    def create_database(self, name: str) -> str:
        """A new, empty database ``name`` (letters, digits, _); its URL."""
        if not re.fullmatch(r"[a-z_][a-z0-9_]*", name):
            raise ValueError(f"database name {name!r}")
        import psycopg

        with psycopg.connect(self.url(), autocommit=True) as c:
            c.execute(f"CREATE DATABASE {name}")
        return self.url(name)

    def alive(self) -> bool:
        return _alive(self.pid)


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@contextlib.contextmanager
def postgres_server(settings: dict[str, str] | None = None, base: str | None = None) -> Iterator[Server]:
    """A running server (``settings``: postgresql.conf parameters, e.g. ``FAST``)."""
    try:
        import psycopg  # noqa: F401  (the tests and the benchmark talk to it through psycopg)
    except ImportError:
        raise Unavailable("psycopg is not installed (pip install 'antifragile-pddl[postgres]')") from None
    bin_dir = binaries()
    as_user: list[str] = []
    if os.geteuid() == 0:  # the server refuses to run as root
        try:
            owner = pwd.getpwnam(SUPERUSER)
        except KeyError:
            raise Unavailable(f"running as root and there is no '{SUPERUSER}' user to run the server as") from None
        if not shutil.which("runuser"):
            raise Unavailable("running as root and runuser is not there to run the server as 'postgres'")
        as_user = ["runuser", "-u", SUPERUSER, "--"]
    # A directory the server's user can reach (pytest's own temporary root is root's only).
    root = base or tempfile.gettempdir()
    if not os.access(root, os.X_OK) or (as_user and (os.stat(root).st_mode & 0o001) == 0):
        root = "/tmp"
    directory = Path(tempfile.mkdtemp(prefix="afplan-pg-", dir=root))
    data = directory / "data"
    log = directory / "server.log"
    started = False
    try:
        if as_user:
            os.chown(directory, owner.pw_uid, owner.pw_gid)
        _run(as_user + [str(bin_dir / "initdb"), "-D", str(data), "-U", SUPERUSER, "-A", "trust", "-E", "UTF8",
                        "--locale=C", "--no-sync"], "initdb")
        port = _free_port()
        options = [f"-k {directory}", f"-p {port}", "-c listen_addresses=''"]
        options += [f"-c {k}={v}" for k, v in (settings or {}).items()]
        started = True
        _run(as_user + [str(bin_dir / "pg_ctl"), "-D", str(data), "-l", str(log), "-w", "-t", "60",
                        "-o", " ".join(options), "start"], "pg_ctl start", log)
        pid = int((data / "postmaster.pid").read_text().split()[0])
        yield Server(directory, port, pid)
    finally:
        try:
            if started:
                _stop(as_user, bin_dir, data)
        finally:
            shutil.rmtree(directory, ignore_errors=True)


def _stop(as_user: list[str], bin_dir: Path, data: Path) -> None:
    pid_file = data / "postmaster.pid"
    if not pid_file.exists():
        return
    pid = int(pid_file.read_text().split()[0])
    for mode in ("fast", "immediate"):
        subprocess.run(as_user + [str(bin_dir / "pg_ctl"), "-D", str(data), "-m", mode, "-w", "-t", "30", "stop"],
                       capture_output=True, text=True)
        end = time.monotonic() + 10
        while _alive(pid) and time.monotonic() < end:
            time.sleep(0.05)
        if not _alive(pid):
            return
    os.kill(pid, 9)


def _run(argv: list[str], what: str, log: Path | None = None) -> None:
    done = subprocess.run(argv, capture_output=True, text=True, cwd="/")
    if done.returncode != 0:
        tail = log.read_text()[-2000:] if log is not None and log.exists() else ""
        raise RuntimeError(f"{what} failed ({done.returncode}): {done.stderr[-2000:]}{done.stdout[-1000:]}\n{tail}")
