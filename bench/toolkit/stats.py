"""Summaries of samples, interleaved repetitions and ratios.

Variants are measured interleaved rep by rep, after one untimed warm-up of each, so that
drift on a shared machine hits them alike; a ratio is of two medians of the same run.
"""

from __future__ import annotations

import statistics
from typing import Callable

Measured = tuple[float, float, object]  # wall s, CPU s, the value


def summary(samples: list[float]) -> dict:
    return {"median": statistics.median(samples), "min": min(samples), "max": max(samples),
            "samples": samples}


def latency_ms(seconds: list[float]) -> dict:
    """Latencies in milliseconds: count, median, 99th percentile, mean, largest."""
    ms = sorted(s * 1000 for s in seconds)
    p99 = statistics.quantiles(ms, n=100, method="inclusive")[98] if len(ms) > 1 else ms[0]
    return {"n": len(ms), "median_ms": round(statistics.median(ms), 4), "p99_ms": round(p99, 4),
            "mean_ms": round(statistics.fmean(ms), 4), "max_ms": round(ms[-1], 4)}


def ratio(x: float | None, y: float | None) -> float | None:
    return x / y if x is not None and y else None


def interleaved(variants: dict[str, Callable[[], Measured]], reps: int,
                progress: Callable[[int, dict[str, float]], None] | None = None
                ) -> tuple[dict[str, dict[str, list[float]]], dict[str, object]]:
    """Each variant once as a warm-up, then ``reps`` rounds of each in turn:
    ({variant: {"wall": [...], "cpu": [...]}} of the rounds after the warm-up, the last
    value of each).  ``progress(rep, {variant: wall})`` after each round (rep 0: the warm-up)."""
    samples = {k: {"wall": [], "cpu": []} for k in variants}
    last: dict[str, object] = {}
    for rep in range(reps + 1):
        walls = {}
        for key, fn in variants.items():
            wall, cpu, last[key] = fn()
            walls[key] = wall
            if rep:
                samples[key]["wall"].append(wall)
                samples[key]["cpu"].append(cpu)
        if progress:
            progress(rep, walls)
    return samples, last


def medians(samples: dict[str, dict[str, list[float]]], kind: str) -> dict[str, float]:
    """{variant: median} of the ``kind`` ("wall" or "cpu") samples of ``interleaved``."""
    return {k: statistics.median(v[kind]) for k, v in samples.items() if v[kind]}
