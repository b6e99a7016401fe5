"""The translation cache (planning/translations.py): a second run of the same files reads the
translator's output back instead of translating, and plays exactly the same game.

Fast Downward is real and nothing is mocked: a hit is seen by the entry left as it was (the
same inode and mtime: a translation would have replaced it), a miss by a fresh entry.  One
translation of the case study's envelope (over a truncated entry: rebuilt) for the
in-process tests, three ``afplan run`` processes (two at once) for the command line.  The suite runs with ``AFPLAN_NO_CACHE``
(tests/conftest.py): these tests give the cache a folder of their own.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from antifragile_pddl.agent.game import load
from antifragile_pddl.authoring.envelope import envelope
from antifragile_pddl.cli.common import use_translation_cache
from antifragile_pddl.pddl.writer import write_domain, write_problem
from antifragile_pddl.planning import translations
from antifragile_pddl.planning.grounded import TRANSLATE_OPTIONS, GroundedTask
from antifragile_pddl.planning.translations import TranslationCache
from conftest import ROOT, read_trace, without_timings

ROBOT = "domains/robot/domain.pddl"


@pytest.fixture(scope="module")
def robot():
    sc = load(str(ROOT / ROBOT), None)
    return envelope(sc.authored, sc.problem)


@pytest.fixture(scope="module")
def translated(robot, tmp_path_factory):
    """The case study's envelope translated once into a cache where a truncated entry was
    left under its key: (the task, the cache's folder, the entry left)."""
    folder = tmp_path_factory.mktemp("cache") / "translations"
    cache = TranslationCache(folder)
    texts = write_domain(robot.domain), write_problem(robot.problem, robot.domain)
    folder.mkdir()
    left = translations._header(cache.key(*texts, TRANSLATE_OPTIONS), b"") + b"\nbegin_version\n3\n"
    cache.path(cache.key(*texts, TRANSLATE_OPTIONS)).write_bytes(left)
    cold = GroundedTask.translate(robot, cache=cache)
    assert not cold.cached
    return cold, folder, left


def _entry(folder: Path) -> Path:
    entries = list(folder.iterdir())
    assert [e.suffix for e in entries] == [".sas"], entries  # one entry, no temporary file left
    return entries[0]


def _stamp(path: Path) -> tuple[int, int]:
    st = path.stat()
    return st.st_ino, st.st_mtime_ns


def _cache_of(translated, tmp_path) -> tuple[TranslationCache, Path]:
    folder = tmp_path / "translations"
    shutil.copytree(translated[1], folder)
    return TranslationCache(folder), _entry(folder)


def test_a_warm_translation_is_read_back_not_translated(robot, translated, tmp_path):
    cache, entry = _cache_of(translated, tmp_path)
    before = _stamp(entry)
    warm = GroundedTask.translate(robot, cache=cache)
    assert warm.cached and warm.sas == translated[0].sas
    assert _stamp(entry) == before


def test_the_key_is_the_text_the_translator_reads_and_its_options(robot, translated):
    cache = TranslationCache(translated[1])
    texts = write_domain(robot.domain), write_problem(robot.problem, robot.domain)
    key = cache.key(*texts, TRANSLATE_OPTIONS)
    assert _entry(translated[1]).name == f"{key}.sas"
    assert cache.key(texts[0], texts[1] + " ", TRANSLATE_OPTIONS) != key
    assert cache.key(*texts, ()) != key
    assert cache.key(texts[1], texts[0], TRANSLATE_OPTIONS) != key


def test_a_corrupt_truncated_or_foreign_entry_is_ignored_and_rebuilt(translated, tmp_path):
    cache, entry = _cache_of(translated, tmp_path)
    assert entry.read_bytes() != translated[2]  # the fixture's truncated entry: translated and replaced
    assert cache.load(entry.stem) == translated[0].sas
    key = entry.stem
    good = entry.read_bytes()
    head, body = good.split(b"\n", 1)
    bad = {
        "truncated": good[: len(good) // 2],
        "empty": b"",
        "garbage": os.urandom(300),
        "another key": head.replace(key.encode(), b"0" * 64) + b"\n" + body,
        "another format": head.replace(translations.FORMAT.encode(), b"afplan-translation 0") + b"\n" + body,
        "a body not its own": head + b"\n" + body.replace(b"begin_operator", b"begin_operatox", 1),
        "no SAS": translations._header(key, b"not a translation\n") + b"\nnot a translation\n",
        "half a SAS": translations._header(key, body[: len(body) // 2]) + b"\n" + body[: len(body) // 2],
    }
    for why, data in bad.items():
        entry.write_bytes(data)
        assert cache.load(key) is None, why


def test_an_unwritable_folder_is_no_cache_and_one_note(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(translations, "_NOTED", set())
    (tmp_path / "a-file").write_text("")
    cache = TranslationCache(tmp_path / "a-file" / "translations")
    for _ in range(2):
        cache.store("0" * 64, "begin_version\n")
        assert cache.load("0" * 64) is None
    notes = capsys.readouterr().err.splitlines()
    assert len(notes) == 1 and "cannot be written" in notes[0] and "translating without it" in notes[0]
    # the command line sees it once, before any game, and tells its workers: no cache
    monkeypatch.setattr(translations, "_NOTED", set())
    monkeypatch.delenv(translations.NO_CACHE_ENV)
    monkeypatch.setenv(translations.CACHE_ENV, str(tmp_path / "a-file"))
    use_translation_cache(False)
    assert os.environ[translations.NO_CACHE_ENV] == "1" and translations.user_cache() is None
    assert len(capsys.readouterr().err.splitlines()) == 1


def test_the_user_cache_follows_the_environment(monkeypatch, tmp_path):
    monkeypatch.delenv(translations.NO_CACHE_ENV)
    monkeypatch.delenv(translations.CACHE_ENV)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert translations.user_directory() == tmp_path / "xdg" / "afplan" / "translations"
    monkeypatch.setenv("XDG_CACHE_HOME", "relative/ignored")
    assert translations.user_directory() == Path.home() / ".cache" / "afplan" / "translations"
    monkeypatch.setenv(translations.CACHE_ENV, str(tmp_path / "mine"))
    assert translations.user_cache() == TranslationCache(tmp_path / "mine" / "translations")
    monkeypatch.setenv(translations.NO_CACHE_ENV, "1")
    assert translations.user_cache() is None


def _run(tmp_path: Path, name: str, cache: Path, *extra: str) -> subprocess.Popen:
    env = {k: v for k, v in os.environ.items() if k != translations.NO_CACHE_ENV}
    env[translations.CACHE_ENV] = str(cache)
    return subprocess.Popen([sys.executable, "-m", "antifragile_pddl.cli.main", "run", ROBOT, "--seed", "1",
                             "--trace", str(tmp_path / f"{name}.jsonl"), *extra], cwd=ROOT, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _finished(proc: subprocess.Popen) -> None:
    out, err = proc.communicate(timeout=600)
    assert proc.returncode == 0, err[-2000:]
    assert err == ""  # no note


def test_afplan_run_cold_warm_and_no_cache_play_the_same_game(tmp_path):
    cache, unused = tmp_path / "cache", tmp_path / "unused"
    cold, fresh = _run(tmp_path, "cold", cache), _run(tmp_path, "fresh", unused, "--no-cache")
    _finished(cold)
    _finished(fresh)
    assert not unused.exists()  # --no-cache: nothing written, not even the folder
    entry = _entry(cache / "translations")  # AFPLAN_CACHE honoured
    before = _stamp(entry)
    _finished(warm := _run(tmp_path, "warm", cache))
    assert _stamp(entry) == before  # read back, not translated again
    traces = {name: [without_timings(e) for e in read_trace(tmp_path / f"{name}.jsonl")]
              for name in ("cold", "warm", "fresh")}
    assert any(e["type"] == "plan" and e.get("route") == "grounded" for e in traces["warm"])
    assert traces["warm"] == traces["cold"] == traces["fresh"]
