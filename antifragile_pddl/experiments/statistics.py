"""The statistics of a batch, with the world as the unit of replication (scipy.stats).

Worlds carry the variance: two seeds of one world often play the same game, two worlds
never do.  So every interval here is a cluster bootstrap over the family's worlds: a
world's value is the mean of its missions over every seed it was played with (the seeds'
episodes averaged), the estimate is the mean of the worlds' values (each world counts
once), and the interval is ``scipy.stats.bootstrap`` of that mean, resampling worlds with
replacement (``METHOD`` percentile, ``RESAMPLES`` resamples, seeded with ``SEED``: the
same numbers give the same interval).  A family with one world -- a scenario file -- has no
interval over worlds: its unit is the seed (a seed's value, the mean of its missions), and
the interval is the seeds' spread only, said so ("over 6 seeds of one world").  Values
that do not vary give a point, [x, x]; one unit gives no interval.

A proportion (the success rate) is a mean like the others, its interval the bootstrap's;
but where every unit is at 0% or at 100% the bootstrap can only say [0, 0] or [1, 1], so
the interval there is the exact (Clopper-Pearson) binomial interval over the family's
distinct missions (world x mission; each was achieved in every seed, or in none):
``scipy.stats.binomtest(k, n).proportion_ci(method="exact")`` -- 20 of 20 gives
[0.832, 1].  It counts missions as independent trials, which worlds are and a world's
missions may not be: the number of missions is stated beside it.

A paired comparison (``paired``) sets a design against a reference on the same family,
world, seed, mission number and agent: the mean of the differences (design minus
reference, paired within one mission order and sweep point) over the pairs, its interval
the same cluster bootstrap over worlds of each world's mean difference; the shares of pairs where the design is better, worse, tied; the
matched-pairs rank-biserial correlation of the worlds' mean differences (Kerby 2014: +1
when the design is higher on every world, -1 lower) as the effect size; and
``scipy.stats.wilcoxon`` of those differences over worlds as a test (none with one world:
its seeds are not independent replications of anything but the seed).

A mission's relative cost (``relative_cost``) is its executed cost over its hazard-free
optimum (``optimum.py``), not conditioned on success: a mission not achieved counts at
``PENALTY`` times its optimum; a mission whose optimum is unknown (an older record, the
planner found none) is left out.  ``performance_profile`` gives, per design, the share of
(world, seed) runs -- or of missions -- whose relative cost is at most tau (a run: its
total executed cost over its missions' total optimum, never within tau when a mission
failed).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Any

CONFIDENCE = 0.95
RESAMPLES = 9999
METHOD = "percentile"  # BCa's bias correction counts resamples below the estimate: with few worlds
# many resamples equal it but for rounding, and the interval moved with the order of a sum
SEED = 20260522  # the bootstrap's: a report is the same report each time it is made
PENALTY = 10.0  # a mission not achieved counts at this many times its hazard-free optimum
KEYS = ("family", "world", "seed", "variant", "number", "agent")  # what makes two missions a pair (variant:
# the mission order and sweep point of an episode, when its frame has one)


@dataclass(frozen=True)
class Estimate:
    """A mean and its interval, and what the interval is over."""

    value: float
    low: float
    high: float
    n: int  # units the interval is over (missions for an exact interval)
    unit: str  # "world", "seed" (of one world) or "mission" (exact binomial)

    @property
    def words(self) -> str:
        if self.unit == "mission":
            return f"{CONFIDENCE:.0%} exact binomial over {self.n} missions"
        if self.n == 0:
            return "none: no mission recorded"
        if self.n == 1:
            return "none: one world, one seed" if self.unit == "seed" else "none: one world"
        over = f"{self.n} worlds" if self.unit == "world" else f"{self.n} seeds of one world"
        return f"{CONFIDENCE:.0%} {METHOD} bootstrap over {over}"


def bootstrap_interval(values) -> tuple[float, float]:
    """The bootstrap interval of the mean of ``values`` (NaN dropped): (NaN, NaN) for fewer
    than two, a point when they do not vary."""
    import numpy as np
    from scipy import stats

    a = np.asarray(values, dtype=float)
    a = a[~np.isnan(a)]
    if len(a) < 2:
        return math.nan, math.nan
    if np.all(a == a[0]):
        return float(a[0]), float(a[0])
    ci = stats.bootstrap((a,), np.mean, confidence_level=CONFIDENCE, n_resamples=RESAMPLES, method=METHOD,
                         rng=np.random.default_rng(SEED)).confidence_interval
    return float(ci.low), float(ci.high)


def exact_interval(successes: int, trials: int) -> tuple[float, float]:
    """The Clopper-Pearson interval of ``successes`` in ``trials``."""
    from scipy import stats

    ci = stats.binomtest(successes, trials).proportion_ci(confidence_level=CONFIDENCE, method="exact")
    return float(ci.low), float(ci.high)


def family_units(frame) -> dict[str, str]:
    """Each family's unit of replication: "world" with two worlds or more, else "seed"."""
    worlds = frame.groupby("family")["world"].nunique()
    return {f: ("world" if n >= 2 else "seed") for f, n in worlds.items()}


def unit_values(frame, by: list[str], metrics: list[str], unit: str | None = None):
    """One row per group of ``by`` and unit (column ``unit_id``): each metric's mean over the
    unit's missions, NaN left out.  ``unit``: "world" or "seed" for every family, else each
    family's own (``family_units``)."""
    units = family_units(frame) if unit is None else {f: unit for f in frame["family"].unique()}
    tagged = frame.assign(unit_id=[w if units[f] == "world" else s
                                   for f, w, s in zip(frame["family"], frame["world"], frame["seed"])],
                          unit=frame["family"].map(units))
    return tagged.groupby([*by, "unit", "unit_id"])[metrics].mean().reset_index()


def estimate(values, unit: str) -> Estimate:
    """The mean of the unit ``values`` (NaN dropped) and its bootstrap interval."""
    import numpy as np

    a = np.asarray(values, dtype=float)
    a = a[~np.isnan(a)]
    if len(a) == 0:
        return Estimate(math.nan, math.nan, math.nan, 0, unit)
    low, high = bootstrap_interval(a)
    return Estimate(float(a.mean()), low, high, len(a), unit)


def rate_estimate(values, unit: str, missions: int) -> Estimate:
    """A proportion's estimate: the bootstrap's, or the exact interval over ``missions``
    distinct missions when every unit is at 0 or every unit is at 1."""
    e = estimate(values, unit)
    if e.n and missions and e.value in (0.0, 1.0):
        low, high = exact_interval(int(e.value) * missions, missions)
        return Estimate(e.value, low, high, missions, "mission")
    return e


def summarise(frame, by: list[str], metrics: dict[str, str], rates: tuple[str, ...] = (),
              unit: str | None = None):
    """For each group of ``by``: per metric (column -> name in the result) ``name``,
    ``name_low``, ``name_high``, ``name_n`` and ``name_interval`` (its words); the metrics in
    ``rates`` are proportions (``rate_estimate``)."""
    import pandas as pd

    units = unit_values(frame, by, list(metrics), unit)
    distinct = frame.drop_duplicates([*by, "world", "number", "agent"]).groupby(by).size() if rates else None
    rows = []
    for key, group in units.groupby(by, sort=True):
        key = key if isinstance(key, tuple) else (key,)
        row: dict[str, Any] = dict(zip(by, key))
        kind = group["unit"].iloc[0]
        for metric, name in metrics.items():
            if metric in rates:
                e = rate_estimate(group[metric], kind, int(distinct.loc[key if len(key) > 1 else key[0]]))
            else:
                e = estimate(group[metric], kind)
            row |= {name: e.value, f"{name}_low": e.low, f"{name}_high": e.high, f"{name}_n": e.n,
                    f"{name}_interval": e.words}
        rows.append(row)
    columns = [*by, *(f"{n}{s}" for n in metrics.values() for s in ("", "_low", "_high", "_n", "_interval"))]
    return pd.DataFrame(rows, columns=columns)


# ---------------------------------------------------------------- relative cost


def relative_cost(missions):
    """Per mission: executed cost over the hazard-free optimum; ``PENALTY`` when not
    achieved -- also where no plan reaches the goal from the mission's true start (what the
    design did before stranded it there: the optimum recorded as None); NaN when an achieved
    mission's optimum is unknown (or 0 with a cost paid: no ratio says it), and for every
    mission of records with no optimum at all (a batch from before optima were recorded)."""
    import numpy as np
    import pandas as pd

    optimum = missions["optimum"].astype(float)
    cost = missions["cost"].astype(float)
    achieved = missions["achieved"].astype(bool)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(optimum > 0, cost / optimum, np.where(cost == 0, 1.0, np.nan))
    out = pd.Series(np.where(achieved, ratio, PENALTY), index=missions.index)
    return out.where(optimum.notna() | (~achieved & optimum.notna().any()))


def performance_profile(missions, taus, per: str = "run"):
    """The share of (world, seed) runs (``per="run"``) or of missions (``per="mission"``)
    of each design and family whose relative cost is at most each tau: a run's, its total
    executed cost over its missions' total optimum, infinite when a mission failed; a
    mission's, its own, infinite when it failed.  Runs and missions whose optimum is not
    known are left out.  One row per design, family and tau; ``n`` the runs or missions."""
    import numpy as np
    import pandas as pd

    ms = missions[missions["optimum"].notna()]
    if per == "run":
        g = ms.assign(failed=~ms["achieved"].astype(bool)).groupby(["design", "family", "world", "seed", "agent"])
        runs = g.agg(cost=("cost", "sum"), optimum=("optimum", "sum"), failed=("failed", "any")).reset_index()
    else:
        runs = ms.assign(failed=~ms["achieved"].astype(bool))
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(runs["optimum"] > 0, runs["cost"] / runs["optimum"], np.where(runs["cost"] == 0, 1.0, np.inf))
    runs = runs.assign(ratio=np.where(runs["failed"], np.inf, ratio))
    rows = []
    for (design, family), group in runs.groupby(["design", "family"], sort=True):
        r = group["ratio"].to_numpy()
        for tau in taus:
            rows.append({"design": design, "family": family, "tau": float(tau), "share": float(np.mean(r <= tau)),
                         "n": len(r)})
    return pd.DataFrame(rows, columns=["design", "family", "tau", "share", "n"])


# ---------------------------------------------------------------- paired comparisons


def rank_biserial(differences) -> float:
    """The matched-pairs rank-biserial correlation of ``differences`` (zeros left out, as
    the Wilcoxon test leaves them): the ranks of the positive |d| less those of the
    negative, over their sum; NaN when every difference is 0."""
    import numpy as np
    from scipy import stats

    d = np.asarray(differences, dtype=float)
    d = d[~np.isnan(d) & (d != 0)]
    if len(d) == 0:
        return math.nan
    ranks = stats.rankdata(np.abs(d))
    return float((ranks[d > 0].sum() - ranks[d < 0].sum()) / ranks.sum())


def wilcoxon_p(differences) -> float:
    """The two-sided Wilcoxon signed-rank p of ``differences`` (NaN for fewer than two; 1
    when every one is 0)."""
    import numpy as np
    from scipy import stats

    d = np.asarray(differences, dtype=float)
    d = d[~np.isnan(d)]
    if len(d) < 2:
        return math.nan
    if np.all(d == 0):
        return 1.0
    with warnings.catch_warnings():  # few worlds: scipy says the normal approximation is rough
        warnings.simplefilter("ignore")
        return float(stats.wilcoxon(d).pvalue)


@dataclass(frozen=True)
class Paired:
    """A design against a reference on one metric, pair by pair."""

    pairs: int
    difference: Estimate  # of the mean difference, design minus reference, over worlds
    better: float  # share of pairs where the design is better (higher, or lower for a cost)
    worse: float
    tied: float
    effect: float  # rank-biserial of the units' mean differences (+1: the design higher on every unit)
    p: float  # Wilcoxon over worlds (NaN with one world)


def paired(frame, design: str, reference: str, metric: str, lower_is_better: bool = False) -> Paired:
    """``design`` against ``reference`` on ``metric`` in ``frame``, the missions of one
    family: the missions of both paired on ``KEYS`` (a pair where either value is NaN is
    left out)."""
    import numpy as np

    keys = [k for k in KEYS if k in frame.columns]
    mine = frame.loc[frame["design"] == design, [*keys, metric]]
    theirs = frame.loc[frame["design"] == reference, [*keys, metric]]
    pairs = mine.merge(theirs, on=keys, suffixes=("", "_reference")).dropna(subset=[metric, f"{metric}_reference"])
    d = (pairs[metric] - pairs[f"{metric}_reference"]).to_numpy(dtype=float)
    if len(d) == 0:
        none = Estimate(math.nan, math.nan, math.nan, 0, "world")
        return Paired(0, none, math.nan, math.nan, math.nan, math.nan, math.nan)
    units = unit_values(pairs.assign(difference=d), [], ["difference"])
    kind = units["unit"].iloc[0]
    e = estimate(units["difference"], kind)
    sign = -1.0 if lower_is_better else 1.0
    return Paired(len(d), e, float(np.mean(sign * d > 0)), float(np.mean(sign * d < 0)), float(np.mean(d == 0)),
                  rank_biserial(units["difference"]),
                  wilcoxon_p(units["difference"]) if kind == "world" else math.nan)
