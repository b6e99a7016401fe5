"""Larger instances of the shared FOND domains, generated: the scale families of bench/fond.py.

Each family keeps the shared domain file (read from ../shared/benchmarks/fond, never
copied) and generates problems of growing size, seeded, into a directory the caller
gives (a temporary one at bench time; never the repository):

- ``blocksworld-ipc08``: n blocks; series ``random`` (start and goal towers drawn with a
  seeded generator) and ``reverse`` (one tower, the goal the same tower upside down);
- ``tireworld``: a seeded random road graph (a random spanning tree and n // 2 more roads,
  two-way) with a chain ``v - c1 - c2 - goal`` hung from the place farthest from the start;
  series ``spares`` (a spare at every place) and ``stranded`` (the same roads and spares
  but none at c1 and c2);
- ``triangle-tireworld``: the standard triangle of size n (IPC 2008; the generator below
  gives the shared p01..p08 token for token, ``check_standard``);
- ``beam-walk``: the standard beam of 2^(k+1) positions (shared pk, k = 1..8);
- ``doors``: the standard k + 2 rooms (shared pk, k = 1..8).

**Ground truth** (``Instance.truth``, with its reason):

- blocksworld: a strong-cyclic policy always exists.  Using only ``pick-up``,
  ``pick-up-from-table``, ``put-on-block`` and ``put-down``, whose other outcomes drop the
  block on the table, every state reached is a legal tower configuration, from which
  unstacking onto the table and building the goal succeeds under fairness.
- tireworld ``spares``: yes.  Drive a shortest road to the goal; wherever a flat strikes,
  load that place's spare (not used yet: the road visits no place twice) and change it
  (its failure leaves the state unchanged, so fairness ends it).
- tireworld ``stranded``: no.  Every road to the goal passes c1 then c2, neither with a
  spare.  Against the outcomes "flat after every move, every change succeeds" each move
  uses a spare (the one carried or the one where the car arrives), and the car is at c1
  only with the spare it carried used up, so it never leaves c1 for c2 unstranded; spares
  being finite, whatever the policy, this run ends in a state that is no goal and where
  nothing helps: a dead end every policy reaches.
- triangle-tireworld: yes for every size (the road along the spares' edge; PRP's and the
  cfond-asp records find one for sizes 1-40).
- beam-walk: yes (a fall is walked back to the ladder and climbed).
- doors: yes (take the key, then every door can be passed, open or closed).

**A lower bound on the states** (``Instance.lower_bound``) where one is easy to prove: the
states of the nondeterministic state graph as the analysis counts them (merged by their
relevant parts, ``analysis/relevance.py``, which clears only atoms no later step can read):

- blocksworld: the legal configurations with the hand empty, a(n) = sets of ordered towers
  (OEIS A000262: 501 for 5 blocks, 58,941,091 for 10), each reachable by the intended
  outcomes of single-block moves (the graph of legal configurations is strongly connected),
  every block's atoms still readable (it can still be moved);
- tireworld: m * 2^m for the m places of the random graph: the car at any of them, not flat,
  holding no spare, with the spares of any subset used (drive to each place of the subset,
  arrive flat, load its spare, change; choose no flat elsewhere); every spare still readable
  (the car can still drive to it);
- beam-walk: exactly 2 per position (on the beam or not).

Records: the cfond-asp benchexec records number triangle-tireworld 01-40, beam-walk 01-11
and doors 01-15 as the standard generator does (their policy sizes grow as the pattern
does), so the generated standard instances carry that number (``Instance.record``); the
random blocksworld and tireworld instances are none of the records' instances.
"""

from __future__ import annotations

import random
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path

FAMILIES = ("blocksworld-ipc08", "tireworld", "triangle-tireworld", "beam-walk", "doors")

# Sizes measured by default, per family (blocks; places; triangle size; k of 2^(k+1) positions; k of k + 2 rooms).
SIZES: dict[str, tuple[int, ...]] = {
    "blocksworld-ipc08": (5, 6, 8, 10, 12, 15, 20),
    "tireworld": (8, 10, 12, 14, 16, 20, 24, 32, 48, 64),
    "triangle-tireworld": (8, 10, 12, 15, 20, 25, 30, 35, 40),
    "beam-walk": (8, 9, 10, 11, 12, 13, 14),
    "doors": (8, 15, 30, 60, 120, 250, 500),
}
SERIES: dict[str, tuple[str, ...]] = {
    "blocksworld-ipc08": ("random", "reverse"),
    "tireworld": ("spares", "stranded"),
    "triangle-tireworld": ("standard",),
    "beam-walk": ("standard",),
    "doors": ("standard",),
}
SIZE_WORD = {"blocksworld-ipc08": "blocks", "tireworld": "places", "triangle-tireworld": "n",
             "beam-walk": "k", "doors": "k"}


@dataclass(frozen=True)
class Instance:
    family: str  # the shared domain's folder
    series: str
    size: int
    name: str  # the problem's file stem
    text: str  # the problem's PDDL
    truth: bool | None  # a strong-cyclic policy exists (None: not known)
    reason: str  # why
    lower_bound: int | None = None  # at least this many states (see the module docstring)
    record: str | None = None  # the cfond-asp records' instance number of the same problem
    facts: dict = field(default_factory=dict)  # a few words on its shape (places, spares, ...)

    @property
    def key(self) -> str:
        return f"{self.family}/{self.series}/{self.size}"

    def write(self, folder: Path) -> Path:
        path = Path(folder) / self.family / f"{self.name}.pddl"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(self.text)
        return path


def domain_file(fond: Path, family: str) -> Path:
    return Path(fond) / family / "domain.pddl"


def generate(family: str, series: str, size: int) -> Instance:
    return _GENERATORS[family](series, size)


def instances(families=None, sizes: dict[str, tuple[int, ...]] | None = None, max_size: int | None = None,
              series: set[str] | None = None) -> list[Instance]:
    """Every instance of the families (default all), each series by growing size."""
    out = []
    for fam in families or FAMILIES:
        for ser in SERIES[fam]:
            if series and ser not in series and f"{fam}/{ser}" not in series:
                continue
            for n in (sizes or {}).get(fam, SIZES[fam]):
                if max_size is None or n <= max_size:
                    out.append(generate(fam, ser, n))
    return out


# ---------------------------------------------------------------- blocksworld


def a000262(n: int) -> int:
    """Sets of lists of n labelled blocks: the legal tower configurations with the hand empty."""
    a = [1, 1]
    for k in range(2, n + 1):
        a.append((2 * k - 1) * a[k - 1] - (k - 1) * (k - 2) * a[k - 2])
    return a[n]


def _random_towers(rng: random.Random, blocks: list[str]) -> list[list[str]]:
    order = blocks[:]
    rng.shuffle(order)
    towers: list[list[str]] = []
    for b in order:
        if not towers or rng.random() < 0.3:
            towers.append([b])
        else:
            rng.choice(towers).append(b)
    return towers


def _tower_facts(towers: list[list[str]]) -> list[str]:
    facts = ["(emptyhand)"]
    for t in towers:  # bottom first
        facts.append(f"(on-table {t[0]})")
        facts += [f"(on {up} {down})" for down, up in zip(t, t[1:])]
        facts.append(f"(clear {t[-1]})")
    return facts


def _canon(towers: list[list[str]]) -> frozenset:
    return frozenset(tuple(t) for t in towers)


def blocksworld(series: str, n: int) -> Instance:
    blocks = [f"b{i}" for i in range(1, n + 1)]
    if series == "reverse":
        start, goal = [blocks[:]], [blocks[::-1]]
        name = f"bw-reverse-{n}"
    elif series == "random":
        rng = random.Random(1000 + n)
        start = _random_towers(rng, blocks)
        goal = _random_towers(rng, blocks)
        while _canon(goal) == _canon(start) or all(len(t) == 1 for t in goal):
            goal = _random_towers(rng, blocks)
        name = f"bw-random-{n}"
    else:
        raise ValueError(f"blocksworld series: random or reverse, not {series!r}")
    text = (f"(define (problem {name})\n  (:domain blocks-domain)\n  (:objects {' '.join(blocks)} - block)\n"
            f"  (:init {' '.join(_tower_facts(start))})\n  (:goal (and {' '.join(_tower_facts(goal))}))\n)\n")
    return Instance("blocksworld-ipc08", series, n, name, text, True,
                    "legal towers only, each drop lands on the table: always a strong-cyclic policy",
                    a000262(n), None, {"start_towers": len(start), "goal_towers": len(goal)})


# ---------------------------------------------------------------- tireworld


def _road_graph(rng: random.Random, m: int) -> set[tuple[int, int]]:
    edges = {(rng.randrange(i), i) for i in range(1, m)}  # a random spanning tree
    tries = 0
    while len(edges) < m - 1 + m // 2 and tries < 50 * m:
        tries += 1
        a, b = sorted(rng.sample(range(m), 2))
        edges.add((a, b))
    return edges


def _farthest(edges: set[tuple[int, int]], m: int, start: int) -> int:
    near: dict[int, list[int]] = {i: [] for i in range(m)}
    for a, b in edges:
        near[a].append(b)
        near[b].append(a)
    dist = {start: 0}
    queue = deque([start])
    while queue:
        u = queue.popleft()
        for v in near[u]:
            if v not in dist:
                dist[v] = dist[u] + 1
                queue.append(v)
    return max(sorted(dist), key=lambda v: dist[v])


def tireworld(series: str, n: int) -> Instance:
    if n < 5:
        raise ValueError("tireworld: at least 5 places (2 in the graph, the chain c1 - c2 - goal)")
    if series not in ("spares", "stranded"):
        raise ValueError(f"tireworld series: spares or stranded, not {series!r}")
    m = n - 3
    rng = random.Random(2000 + n)
    edges = _road_graph(rng, m)
    start = 0
    hook = _farthest(edges, m, start)
    c1, c2, goal = m, m + 1, m + 2
    edges |= {(hook, c1), (c1, c2), (c2, goal)}
    spares = [i for i in range(n) if series == "spares" or i not in (c1, c2)]
    roads = "".join(f"\n         (road n{a} n{b}) (road n{b} n{a})" for a, b in sorted(edges))
    name = f"tire-{series}-{n}"
    text = (f"(define (problem {name})\n  (:domain tire-adl)\n"
            f"  (:objects {' '.join(f'n{i}' for i in range(n))} - location)\n"
            f"  (:init (vehicle-at n{start}){roads}\n"
            + "".join(f"         (spare-in n{i})\n" for i in spares)
            + f"  )\n  (:goal (vehicle-at n{goal}))\n)\n")
    truth, reason = ((True, "a spare at every place: a shortest road, a flat changed where it strikes")
                     if series == "spares" else
                     (False, "the goal only past c1 - c2, neither with a spare: a flat at each strands the car"))
    return Instance("tireworld", series, n, name, text, truth, reason, m * 2 ** m, None,
                    {"roads": len(edges), "spares": len(spares), "graph_places": m})


# ---------------------------------------------------------------- triangle-tireworld


def triangle(series: str, n: int) -> Instance:
    """The standard triangle of size n: rows i = 1..2n+1 of 2n+2-i places l-i-j; an even row
    joined to the row above at every column with a spare at each place, an odd row at its
    odd columns with spares at its two ends; the car at l-1-1, the goal l-1-(2n+1)."""
    if series != "standard":
        raise ValueError(f"triangle-tireworld series: standard, not {series!r}")
    size = 2 * n + 1
    loc = "l-{}-{}".format
    facts = [f"(vehicle-at {loc(1, 1)})"]
    facts += [f"(road {loc(1, j)} {loc(1, j + 1)})" for j in range(1, size)]
    for i in range(2, size + 1):
        width = size - i + 1
        if i % 2 == 0:
            cols = range(1, width + 1)
            spares = list(cols)
        else:
            facts += [f"(road {loc(i, j)} {loc(i, j + 1)})" for j in range(1, width)]
            cols = range(1, width + 1, 2)
            spares = [1, width]
        facts += [f"(road {loc(i - 1, j)} {loc(i, j)})" for j in cols]
        facts += [f"(road {loc(i, j)} {loc(i - 1, j + 1)})" for j in cols]
        facts += [f"(spare-in {loc(i, j)})" for j in spares]
    facts.append("(not-flattire)")
    objects = " ".join(loc(i, j) for i in range(1, size + 1) for j in range(1, size + 1))
    text = (f"\n(define (problem triangle-tire-{n})\n  (:domain triangle-tire)\n"
            f"  (:objects {objects} - location)\n  (:init {''.join(facts)})\n"
            f"  (:goal (vehicle-at {loc(1, size)})))\n\n")
    return Instance("triangle-tireworld", series, n, f"triangle-{n}", text, True,
                    "every size has one: the road along the spares' edge",
                    None, f"{n:02d}" if n <= 40 else None, {"places": size * (size + 1) // 2})


# ---------------------------------------------------------------- beam-walk, doors


def beam_walk(series: str, k: int) -> Instance:
    if series != "standard":
        raise ValueError(f"beam-walk series: standard, not {series!r}")
    n = 2 ** (k + 1)
    p = [f"p{i}" for i in range(n)]
    text = (f"(define (problem beam-walk-{n})\n(:domain beam-walk)\n(:objects\n{' '.join(p)} - location\n)\n"
            f"(:init\n{' '.join(f'(next-fwd {a} {b})' for a, b in zip(p, p[1:]))}\n"
            f"{' '.join(f'(next-bwd {b} {a})' for a, b in zip(p, p[1:]))}\n"
            f"(ladder-at p0)\n(position p0)\n)\n\n(:goal\n(and (up) (position {p[-1]}) )\n)\n\n)\n")
    return Instance("beam-walk", series, k, f"beam-walk-{k}", text, True,
                    "a fall is walked back to the ladder and climbed", 2 * n, f"{k:02d}" if k <= 11 else None,
                    {"positions": n})


def doors(series: str, k: int) -> Instance:
    if series != "standard":
        raise ValueError(f"doors series: standard, not {series!r}")
    rooms = k + 2
    L = [f"L{i}" for i in range(1, rooms + 1)]
    D = [f"D{i}" for i in range(2, rooms + 1)]
    init = ([f"(player-at L1)", "(initial-location L1)"] + [f"(open {d})" for d in D]
            + [f"(door-in D{i} L{i})" for i in range(2, rooms + 1)]
            + [f"(door-out D{i} L{i - 1})" for i in range(2, rooms + 1)] + [f"(final-location L{rooms})"])
    text = ("(define (problem doors-0)\n(:domain doors)\n(:objects\n"
            + "".join(f"{x} - location\n" for x in L) + "".join(f"{d} - door\n" for d in D)
            + ")\n(:init\n" + "".join(f"{f}\n" for f in init) + f")\n(:goal (player-at L{rooms})))")
    return Instance("doors", series, k, f"doors-{k}", text, True,
                    "take the key, then every door can be passed, open or closed", None,
                    f"{k:02d}" if k <= 15 else None, {"rooms": rooms})


_GENERATORS = {"blocksworld-ipc08": blocksworld, "tireworld": tireworld, "triangle-tireworld": triangle,
               "beam-walk": beam_walk, "doors": doors}
STANDARD = ("triangle-tireworld", "beam-walk", "doors")  # the generator is the shared instances' own


def tokens(text: str) -> list[str]:
    """PDDL's tokens, comments dropped, case folded."""
    text = "\n".join(line.split(";", 1)[0] for line in text.splitlines())
    return text.replace("(", " ( ").replace(")", " ) ").lower().split()


def check_standard(fond: Path) -> list[str]:
    """The standard generators against the shared p01..p08: the differences (empty: the same)."""
    bad = []
    for fam in STANDARD:
        for problem in sorted((Path(fond) / fam).glob("p[0-9]*.pddl")):
            k = int(problem.stem[1:])
            if tokens(generate(fam, "standard", k).text) != tokens(problem.read_text()):
                bad.append(f"{fam} {problem.name}: the generator's size {k} differs")
    return bad
