"""The report's main table: each design against a reference, paired; and the performance profile.

Every design of a batch plays the same worlds, seeds and missions, so a design is compared
with the reference (``antifragile``, or the design ``afplan report --reference`` names)
mission by mission: the pairs are the missions of the same family, world, seed, mission
number and agent (``statistics.paired``).  Per family and design, ``paired_table`` gives:

- ``success_diff``: the difference in the success rate (design minus reference), its
  interval the cluster bootstrap over worlds (a one-world family: over its seeds);
- ``relative_cost_diff``: the difference in relative cost (executed cost over the
  mission's hazard-free optimum, a mission not achieved at ``PENALTY`` times it), with
  the shares of pairs where the design's is lower (``better``), higher (``worse``) or the
  same (``tied``), the rank-biserial correlation of the worlds' mean differences
  (``effect``) and the Wilcoxon signed-rank p over worlds (``p``; none with one world);
- ``cost_both_diff``: the difference in executed cost on the missions both achieved
  (``both_achieved`` pairs), the comparison "cost if achieved" cannot make.

``performance_profile_figure``: per family, the share of (world, seed) runs -- and of
missions -- whose relative cost is at most tau, per design, tau on a log axis.
"""

from __future__ import annotations

from ..errors import InputError, Loc
from ..experiments.statistics import PENALTY, paired, performance_profile
from .batch_report import (EPISODES, ResultTables, aligned, design_styles, family_title, legend, mission_values,
                           no_data, png, pyplot)

PAIRED = "paired.csv"
PROFILE = "performance-profile.png"
REFERENCE = "antifragile"  # the reference when none is named: the paper's agent
DODGE = 0.8  # percentage points apart, design after design, in the profile
MEASURES = (("success", "success", False), ("relative_cost", "relative_cost", True),
            ("cost_achieved", "cost_both", True))  # (value, columns, lower is better)
PAIRED_COLUMNS = [
    "family", "design", "reference", "worlds", "seeds", "pairs", "interval",
    "success_diff", "success_diff_low", "success_diff_high",
    "success_better", "success_worse", "success_tied", "success_effect", "success_p",
    "relative_cost_diff", "relative_cost_diff_low", "relative_cost_diff_high",
    "relative_cost_better", "relative_cost_worse", "relative_cost_tied", "relative_cost_effect", "relative_cost_p",
    "both_achieved", "cost_both_diff", "cost_both_diff_low", "cost_both_diff_high",
]


def reference_design(results: ResultTables, named: str | None = None) -> str | None:
    """The design the others are compared with: ``named``, else ``antifragile``, else the
    first in the report's order; None when the results have one design."""
    designs = results.designs
    if named is not None:
        if named not in designs:
            raise InputError(f"--reference: no design '{named}' in these results (they have {', '.join(designs)})",
                             Loc(str(results.directory / EPISODES)))
        return named
    if len(designs) < 2:
        return None
    return REFERENCE if REFERENCE in designs else designs[0]


def paired_table(results: ResultTables, reference: str):
    """One row per family and design other than ``reference``: ``PAIRED_COLUMNS``."""
    import pandas as pd

    frame = mission_values(results.missions)
    rows = []
    for family in results.families:
        f = frame[frame["family"] == family]
        present = set(f["design"])
        if reference not in present:
            continue
        for design in (d for d in results.designs if d != reference and d in present):
            row = {"family": family, "design": design, "reference": reference,
                   "worlds": f["world"].nunique(), "seeds": f["seed"].nunique()}
            for value, name, lower in MEASURES:
                p = paired(f, design, reference, value, lower_is_better=lower)
                d = p.difference
                row |= {f"{name}_diff": d.value, f"{name}_diff_low": d.low, f"{name}_diff_high": d.high}
                if name == "cost_both":
                    row["both_achieved"] = p.pairs
                    continue
                row |= {f"{name}_better": p.better, f"{name}_worse": p.worse, f"{name}_tied": p.tied,
                        f"{name}_effect": p.effect, f"{name}_p": p.p}
                if name == "success":
                    row |= {"pairs": p.pairs, "interval": d.words}
            rows.append(row)
    return pd.DataFrame(rows, columns=PAIRED_COLUMNS)


def paired_csv(table) -> str:
    return table.to_csv(index=False, float_format="%.6g", lineterminator="\n")


def paired_text(table) -> str:
    """The paired table for a terminal, a block per family ("" when there is none)."""
    import pandas as pd

    if table.empty:
        return ""
    relative = table["relative_cost_diff"].notna().any()
    main = "relative_cost" if relative else "success"  # an older batch recorded no optimum
    blocks = []
    for family, t in table.groupby("family", sort=False):
        rows = pd.DataFrame({
            "design": t["design"],
            "pairs": [str(int(n)) for n in t["pairs"]],
            "success Δ (points)": [_signed(m * 100, lo * 100, hi * 100, ".0f")
                                   for m, lo, hi in zip(t["success_diff"], t["success_diff_low"], t["success_diff_high"])],
            **({"relative cost Δ": [_signed(*r, ".2f") for r in zip(t["relative_cost_diff"], t["relative_cost_diff_low"],
                                                                  t["relative_cost_diff_high"])]} if relative else {}),
            "better/worse/tied": [f"{b:.0%}/{w:.0%}/{x:.0%}" if b == b else "-"
                                  for b, w, x in zip(t[f"{main}_better"], t[f"{main}_worse"], t[f"{main}_tied"])],
            "r": [f"{r:+.2f}" if r == r else "-" for r in t[f"{main}_effect"]],
            "p": [f"{p:.2g}" if p == p else "-" for p in t[f"{main}_p"]],
            "cost Δ, both achieved (pairs)": [
                (_signed(m, lo, hi, ".1f") if m == m else "-") + f" ({int(n)})"
                for m, lo, hi, n in zip(t["cost_both_diff"], t["cost_both_diff_low"], t["cost_both_diff_high"],
                                        t["both_achieved"])],
        })
        blocks.append(_paired_head(family, t, main) + "\n" + aligned(rows))
    return "\n\n".join(blocks)


def _paired_head(family: str, t, main: str) -> str:
    reference, worlds, seeds = t["reference"].iloc[0], int(t["worlds"].iloc[0]), int(t["seeds"].iloc[0])
    over = t["interval"].iloc[0]
    what = "relative cost" if main == "relative_cost" else "success"
    side = "lower/higher" if main == "relative_cost" else "higher/lower"
    test = "Wilcoxon signed-rank over worlds" if worlds >= 2 else "no test: one world"
    lines = [f"{family} ({worlds} world{'s' if worlds != 1 else ''}, {seeds} seed{'s' if seeds != 1 else ''}): "
             f"each design against {reference}, paired on the same world, seed and mission; Δ = design − {reference}",
             f"  [{over}]" if not over.startswith("none") else f"  no interval: {over.removeprefix('none: ')}"]
    if main == "relative_cost":
        lines.append(f"  relative cost: executed cost / hazard-free optimum, a mission not achieved at {PENALTY:g}x")
    lines.append(f"  better/worse/tied: pairs where the design's {what} is {side}/the same; "
                 f"r: rank-biserial of the {'worlds' if worlds >= 2 else 'seeds'}' mean Δ {what}; p: {test}")
    return "\n".join(lines)


def _signed(m, lo, hi, fmt: str) -> str:
    if m != m:
        return "-"
    return f"{m:+{fmt}}" + (f" [{lo:+{fmt}}, {hi:+{fmt}}]" if lo == lo else "")


# ---------------------------------------------------------------- the performance profile


def performance_profile_figure(results: ResultTables) -> bytes:
    """performance-profile.png: a column per family; the share of (world, seed) runs within
    tau times the hazard-free optimum (every mission achieved), then of missions."""
    import numpy as np

    plt = pyplot()
    styles = design_styles(results.designs)
    ms = results.missions
    done = ms[ms["achieved"] & (ms["optimum"] > 0)]
    ratios = done["cost"] / done["optimum"]
    ratios = ratios[ratios > 0]
    low = min(1.0, float(ratios.min()) * 0.95) if not ratios.empty else 1.0
    high = max(2.0, float(ratios.max()) * 1.25) if not ratios.empty else PENALTY
    taus = np.geomspace(low, high, 400)
    ticks = [t for t in (0.5, 0.75, 1, 1.5, 2, 3, 5, 7, 10, 15, 20, 30, 50, 100) if low <= t <= high]
    cols = len(results.families)
    fig, axes = plt.subplots(2, cols, squeeze=False, layout="constrained", figsize=(4.8 * cols + 1.4, 8.4))
    for r, per in enumerate(("run", "mission")):
        profile = performance_profile(ms, taus, per)
        for c, family in enumerate(results.families):
            ax = axes[r][c]
            _profile_panel(ax, profile[profile["family"] == family], results.designs, styles, per)
            ax.set_xscale("log")
            ax.set_xticks(ticks, [f"{t:g}" for t in ticks])
            ax.minorticks_off()
            ax.set_xlim(low, high)
            ax.set_ylim(-3, 103)
            ax.grid(alpha=0.3)
            ax.set_xlabel("τ: cost within τ × the hazard-free optimum (log scale)")
            if c == 0:
                ax.set_ylabel("share of (world, seed) runs (%)\nevery mission achieved" if per == "run"
                              else "share of missions (%)\nachieved")
            if r == 0:
                ax.set_title(family_title(results, family), fontsize=10)
    fig.suptitle("Performance profile: how often is a design's cost within τ times the hazard-free optimum?\n"
                 f"{results.name} — a failed mission never is (it stops its run's curve below 100%)", fontsize=11)
    legend(fig, results, styles)
    return png(fig)


def _profile_panel(ax, profile, designs, styles, per: str) -> None:
    drawn = False
    for i, d in enumerate(designs):
        p = profile[profile["design"] == d].sort_values("tau")
        if p.empty:
            continue
        colour, marker = styles[d]
        share = p["share"] * 100 + DODGE * (i - (len(designs) - 1) / 2)  # one design's line not hidden under another's
        ax.step(p["tau"], share, where="post", color=colour, linewidth=1.8)
        ax.plot([p["tau"].iloc[-1]], [share.iloc[-1]], marker=marker, color=colour, markersize=6)
        drawn = True
    if drawn:
        n = int(profile["n"].max())
        ax.text(0.98, 0.03, f"{n} {per}s a design", transform=ax.transAxes, ha="right", va="bottom", fontsize=8,
                color="#555555")
    else:
        no_data(ax)


def comparison_files(results: ResultTables, reference: str | None):
    """The paired table's text, and its files (paired.csv; performance-profile.png)."""
    files = {PROFILE: performance_profile_figure(results)}
    if reference is None:
        return "", files
    table = paired_table(results, reference)
    return paired_text(table), {PAIRED: paired_csv(table).encode(), **files}
