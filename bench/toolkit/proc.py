"""Wall and CPU seconds of the process tree, and peak memory, read from /proc.

The machine is shared: CPU time is what load does not inflate, so every measurement gives
both.  CPU time counts this process, the children it waited for and the living
descendants (such as unified-planning's fork server), read from /proc.

Peak memory of one untimed call (``memory_of``): tracemalloc's peak (Python allocations of
the call); the process's peak RSS during the call (VmHWM after resetting it through
/proc/self/clear_refs); and for child processes the largest VmHWM of any descendant,
sampled every 2 ms (a child exec'd from a large parent inherits that parent's RSS in its
ru_maxrss; VmHWM does not).
"""

from __future__ import annotations

import os
import resource
import subprocess
import tempfile
import threading
import time
import tracemalloc
from pathlib import Path
from typing import Callable

CLK = os.sysconf("SC_CLK_TCK")


def _children() -> dict[int, list[tuple[int, list[str]]]]:
    kids: dict[int, list[tuple[int, list[str]]]] = {}
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            with open(f"/proc/{d}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        kids.setdefault(int(fields[1]), []).append((int(d), fields))
    return kids


def descendants(root: int | None = None) -> list[tuple[int, list[str]]]:
    """(pid, /proc/pid/stat fields after the command) of every living descendant."""
    kids, out, stack = _children(), [], [root or os.getpid()]
    while stack:
        for pid, fields in kids.get(stack.pop(), ()):
            out.append((pid, fields))
            stack.append(pid)
    return out


def living_cpu() -> float:
    """utime + stime + cutime + cstime of the living descendants (stat fields 14-17)."""
    return sum(sum(int(x) for x in f[11:15]) for _, f in descendants()) / CLK


def own_cpu() -> float:
    """CPU seconds of this process and of the children it has waited for."""
    s, c = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return s.ru_utime + s.ru_stime + c.ru_utime + c.ru_stime


def measure(fn: Callable[[], object]) -> tuple[float, float, object]:
    """(wall s, CPU s of the process tree, value) of ``fn()``."""
    living, own = living_cpu(), own_cpu()
    start = time.perf_counter()
    value = fn()
    wall = time.perf_counter() - start
    return wall, own_cpu() - own + living_cpu() - living, value


def timed(cmd: list[str], cwd: Path, env: dict | None = None, stdin: Path | None = None
          ) -> tuple[float, float, int, str]:
    """``cmd`` in a child process: wall s, CPU s of it and everything it waited for, exit
    code, output (stdout and stderr)."""
    with tempfile.TemporaryFile("w+") as out, open(stdin or os.devnull, "rb") as src:
        start = time.perf_counter()
        proc = subprocess.Popen(cmd, cwd=cwd, stdin=src, stdout=out, stderr=subprocess.STDOUT, env=env)
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - start
        out.seek(0)
        return wall, usage.ru_utime + usage.ru_stime, os.waitstatus_to_exitcode(status), out.read()


def status_kib(pid: int | str, key: str) -> int | None:
    """A /proc/PID/status figure in KiB (VmRSS, VmHWM), None if the process is gone."""
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith(key + ":"):
                    return int(line.split()[1])
    except OSError:
        return None
    return None


def reset_hwm() -> bool:
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
        return True
    except OSError:
        return False


class TreePeak:
    """Samples the process tree every ``interval`` s: the largest VmHWM of any descendant
    started since, and the largest sum of VmRSS over this process and those descendants."""

    def __init__(self, interval: float = 0.002):
        self.interval, self.child_hwm_kib, self.tree_rss_kib = interval, 0, 0
        self.children_seen: set[int] = set()
        self._before = {pid for pid, _ in descendants()}  # long-lived ones (a fork server) are not the call's
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _run(self) -> None:
        while not self._stop.is_set():
            total = status_kib("self", "VmRSS") or 0
            for pid, _ in descendants():
                if pid in self._before:
                    continue
                self.children_seen.add(pid)
                self.child_hwm_kib = max(self.child_hwm_kib, status_kib(pid, "VmHWM") or 0)
                total += status_kib(pid, "VmRSS") or 0
            self.tree_rss_kib = max(self.tree_rss_kib, total)
            self._stop.wait(self.interval)

    def __enter__(self) -> "TreePeak":
        self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        self._thread.join()


def memory_of(fn: Callable[[], object], python_heap: bool = True) -> dict:
    """Peak memory of one untimed ``fn()`` (and one more under tracemalloc when
    ``python_heap``), in KiB; see the module docstring."""
    out: dict = {"rss_before_kib": status_kib("self", "VmRSS")}
    if python_heap:
        tracemalloc.start()
        try:
            fn()
            out["tracemalloc_peak_kib"] = tracemalloc.get_traced_memory()[1] // 1024
        finally:
            tracemalloc.stop()
    hwm_ok = reset_hwm()
    with TreePeak() as peak:
        fn()
    out["self_peak_rss_kib"] = status_kib("self", "VmHWM") if hwm_ok else None
    out["largest_child_hwm_kib"] = peak.child_hwm_kib or None
    out["tree_peak_rss_kib"] = peak.tree_rss_kib
    out["children"] = len(peak.children_seen)
    return out
