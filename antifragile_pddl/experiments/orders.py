"""Mission orders: in which order an episode plays its scenario's missions.

A learning curve read by mission number mixes two things: what the agent learned in the
missions before, and how hard the missions at that number happen to be (the robot
generator, say, draws each goal far from the ends before it, so that later missions are
shorter).  Playing the missions in other orders separates them: by position, what was
learned; by mission, how hard it is.  An experiment names the orders (``order`` in
``experiment_file.py``); ``mission_order`` gives an episode's.

- ``as-written``: the scenario's order.
- ``reversed``: the last mission first.
- ``shuffled``: a permutation drawn from the episode's seed and world index alone
  (``random.Random`` seeded with a string, which hashes it with SHA-512, never with
  Python's per-process hash): the same seed and world, the same order in every process.
- ``latin``: the rows of a Latin square, so that each mission is at each position equally
  often.  The square is Williams's: row r plays mission ``(w[p] + r) mod n`` at position
  ``p``, ``w = 0, 1, n-1, 2, n-2, 3, ...``; every column holds each mission once, and for an
  even number of missions each mission also follows each other one exactly once (the
  carry-over of what the agent learned in the mission before is balanced too).  The
  ``i``-th seed of world ``w`` (of ``S`` seeds) takes row ``(w * S + i) mod n``: with
  ``S`` a multiple of ``n`` the seeds of every world form whole squares; with fewer seeds
  than missions the rows go on from world to world, so that each mission is at each
  position equally often over the worlds of a family when ``worlds * S`` is a multiple of
  ``n`` (and never twice at one position within a world).
"""

from __future__ import annotations

import random

AS_WRITTEN, REVERSED, SHUFFLED, LATIN = "as-written", "reversed", "shuffled", "latin"
ORDERS = (AS_WRITTEN, REVERSED, SHUFFLED, LATIN)
SEEDED = (SHUFFLED, LATIN)  # orders that differ from seed to seed


def mission_order(order: str, n: int, seed: int, seed_index: int, seeds: int, world: int) -> tuple[int, ...]:
    """The missions' indexes (0-based, as written) in the order an episode plays them: the
    ``seed_index``-th of ``seeds`` seeds (``seed``) on world ``world`` of its family."""
    if order == AS_WRITTEN:
        return tuple(range(n))
    if order == REVERSED:
        return tuple(range(n - 1, -1, -1))
    if order == SHUFFLED:
        out = list(range(n))
        random.Random(f"afplan mission order: seed {seed}, world {world}").shuffle(out)
        return tuple(out)
    if order == LATIN:
        return latin_row(n, (world * seeds + seed_index) % n if n else 0)
    raise ValueError(f"unknown mission order {order!r} (known: {', '.join(ORDERS)})")


def latin_row(n: int, row: int) -> tuple[int, ...]:
    """Row ``row`` of Williams's Latin square of ``n`` missions: ``w = 0, 1, n-1, 2, n-2, ...``
    shifted by ``row``."""
    first = [0] + [(k + 1) // 2 if k % 2 else n - k // 2 for k in range(1, n)]
    return tuple((w + row) % n for w in first[:n])


def tag(order: str, seed: int) -> str:
    """How a variant's file name says the order: the seed for a seeded one."""
    return f"{order}-seed-{seed}" if order in SEEDED else order
