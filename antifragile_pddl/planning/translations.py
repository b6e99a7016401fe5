"""Fast Downward's translations kept on disk: a second ``afplan run`` of the same files starts warm.

``GroundedTask.translate`` runs the translator once a game on an envelope task (0.37 s on
the case study, 34 s on a 40x40 grid).  A ``TranslationCache`` keeps its output (the SAS
file, verbatim) under a key that hashes everything the output depends on: the exact
domain and problem text written for the translator (the envelope's: domain, problem and
envelope in one), the translator's options, the translator itself (Fast Downward's
version and up-fast-downward's, the Python that runs it) and this file's format.  An
entry read back is the very text the translator wrote, so a warm game plays exactly the
cold one.

The user's cache is ``$AFPLAN_CACHE/translations``, by default under
``$XDG_CACHE_HOME/afplan`` (``~/.cache/afplan``); ``AFPLAN_NO_CACHE`` set (what ``--no-cache``
does, for the command and the workers it starts) skips it.  Entries are written to a
temporary file in the same directory and renamed into place, so concurrent writers and a
killed run never leave half an entry; an entry that is not what its name says (another
key or format, a body that does not match its checksum, a SAS file that does not read)
is ignored and written again.  A directory that cannot be written degrades to no cache,
with one note on stderr.  Delete the folder at any time.
"""

from __future__ import annotations

import hashlib
import os
import sys
import tempfile
import time
from contextlib import suppress
from dataclasses import dataclass
from pathlib import Path

from ..errors import InternalError
from .sas import SasTask, read_sas

CACHE_ENV = "AFPLAN_CACHE"  # the cache's folder (its translations in translations/)
NO_CACHE_ENV = "AFPLAN_NO_CACHE"  # set (not empty): no cache read or written
FORMAT = "afplan-translation 1"  # an entry's first line: FORMAT, its key, the body's sha256
SUBFOLDER = "translations"
STALE_TEMPORARY_S = 3600  # a writer's temporary file this old was left by a killed run


class User:
    """``GroundedTask.translate``'s default (``USER``): the user's cache, as the environment
    says when it translates."""

    def __repr__(self) -> str:
        return "USER"


USER = User()


def user_directory() -> Path:
    """Where the user's translations go: ``$AFPLAN_CACHE/translations``, else
    ``$XDG_CACHE_HOME/afplan/translations`` (an absolute XDG_CACHE_HOME only, as the XDG
    specification says), else ``~/.cache/afplan/translations``."""
    root = os.environ.get(CACHE_ENV)
    if root:
        return Path(root).expanduser() / SUBFOLDER
    xdg = os.environ.get("XDG_CACHE_HOME", "")
    base = Path(xdg) if os.path.isabs(xdg) else Path.home() / ".cache"
    return base / "afplan" / SUBFOLDER


def user_cache() -> "TranslationCache | None":
    """The user's cache, or None when ``AFPLAN_NO_CACHE`` is set (or no home is known)."""
    if os.environ.get(NO_CACHE_ENV):
        return None
    try:
        return TranslationCache(user_directory())
    except (RuntimeError, KeyError):  # Path.home() without HOME or a password entry
        return None


def translator_identity() -> tuple[str, ...]:
    """What names the translator that runs: Fast Downward's version (its driver's
    ``version.py``), the up-fast-downward distribution installed beside it, the Python."""
    from .fast_downward import downward_dir

    downward = downward_dir()
    try:
        version = (downward / "driver" / "version.py").read_text()
    except OSError:
        version = "unknown"
    try:
        dists = sorted(n for n in os.listdir(downward.parent.parent)
                       if n.endswith(".dist-info") and n.startswith(("up_fast_downward-", "fast_downward")))
    except OSError:
        dists = []
    return (version, *dists, sys.implementation.cache_tag or sys.version)


@dataclass(frozen=True)
class TranslationCache:
    directory: Path

    def key(self, domain_text: str, problem_text: str, options: tuple[str, ...]) -> str:
        h = hashlib.sha256()
        for part in (FORMAT, *translator_identity(), *options, domain_text, problem_text):
            h.update(part.encode())
            h.update(b"\0")
        return h.hexdigest()

    def path(self, key: str) -> Path:
        return self.directory / f"{key}.sas"

    def load(self, key: str) -> SasTask | None:
        """The translation kept under ``key``, or None: none, or one not to be trusted."""
        try:
            data = self.path(key).read_bytes()
        except OSError:
            return None
        head, _, body = data.partition(b"\n")
        if head != _header(key, body):
            return None  # another format or key, or a body that is not the one written
        try:
            return read_sas(body.decode())
        except (InternalError, ValueError, IndexError, UnicodeDecodeError):
            return None

    def store(self, key: str, sas_text: str) -> None:
        """Keep the translator's output under ``key`` (atomically: a reader sees the whole
        entry or none); a folder that cannot be written is noted once and left alone."""
        body = sas_text.encode()
        try:
            self.directory.mkdir(parents=True, exist_ok=True)
            fd, temporary = tempfile.mkstemp(dir=self.directory, prefix=".", suffix=".tmp")
            try:
                with os.fdopen(fd, "wb") as f:
                    f.write(_header(key, body) + b"\n" + body)
                os.replace(temporary, self.path(key))
            except BaseException:
                with suppress(OSError):
                    os.unlink(temporary)
                raise
        except OSError as e:
            note_unusable(self.directory, e)
            return
        self._sweep()

    def usable(self) -> bool:
        """Whether entries can be written here (the folder made if missing); noted once if not."""
        try:
            self.directory.mkdir(parents=True, exist_ok=True)
            fd, temporary = tempfile.mkstemp(dir=self.directory, prefix=".", suffix=".tmp")
            os.close(fd)
            os.unlink(temporary)
        except OSError as e:
            note_unusable(self.directory, e)
            return False
        return True

    def _sweep(self) -> None:
        """Remove the temporary files killed writers left (an hour old)."""
        with suppress(OSError):
            old = time.time() - STALE_TEMPORARY_S
            for entry in os.scandir(self.directory):
                if entry.name.startswith(".") and entry.name.endswith(".tmp"):
                    with suppress(OSError):
                        if entry.stat().st_mtime < old:
                            os.unlink(entry.path)


def _header(key: str, body: bytes) -> bytes:
    return f"{FORMAT} {key} {hashlib.sha256(body).hexdigest()}".encode()


_NOTED: set[str] = set()  # the folders this process has said it cannot use


def note_unusable(directory: Path, error: OSError) -> None:
    """One note on stderr per folder and process: the cache is not used, nothing fails."""
    if str(directory) in _NOTED:
        return
    _NOTED.add(str(directory))
    why = error.strerror or str(error)
    print(f"afplan: translation cache {directory} cannot be written ({why}): translating without it "
          f"(set {CACHE_ENV} to move it, or pass --no-cache)", file=sys.stderr, flush=True)
