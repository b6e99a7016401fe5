"""The report of a batch: its results as a table and as the plots researchers expect.

``read_results(DIR)`` reads ``DIR/episodes.jsonl`` (one episode a line, as ``afplan
batch`` writes it; a torn last line, the one a killed batch may leave, is ignored) into
two pandas tables: ``episodes`` (one row per episode) and ``missions`` (one row per
mission of an episode that finished ``ok``; a ``failed`` episode is counted, and its
missions are left out of every mean).

Statistics are over seeds.  For each design, scenario family and seed, the missions of
that seed (over every world of the family) give one value -- the fraction achieved, the
mean executed cost of those achieved, ...; the estimate is the mean of those values and
its 95% confidence interval is Student's t-interval over the seeds (``scipy.stats``).
One seed gives no interval: the bounds are left empty and ``interval`` says why.

- ``summary(results)``: one row per design and scenario family (``SUMMARY_COLUMNS``).
- ``learning_curve(results)``: success rate, executed cost and hazards met against the
  mission index -- does mission k go better once hazards have been met?
- ``planning_time(results)``, ``support_cost(results)``: per design, and against the
  mission index.
- ``memory_and_fleet(results)``, only for results with an ``antifragile-memory`` or a
  ``fleet-N`` design: surprises (hazards that struck at a source the agent did not know
  of) and success against the episode index, the agent without memory as a flat
  reference (``memory_curve``: for that design the seed is the episode's place in the
  chain, so its intervals are over the family's worlds); surprises per agent-mission and
  the surprise-free rate against the number of agents (``fleet_curve``: ``antifragile``
  is 1 agent, ``fleet-N`` N; intervals over seeds, as in the table).
- ``learning_and_training(results)``, only for results with an ``antifragile-learning`` or
  ``antifragile-trained`` design: per design and family, the success rate, the
  surprise-free rate (missions achieved with no surprise: first encounters that went
  right), surprises per mission and the cost of the missions achieved, with intervals
  over seeds, as in the table.

A fleet's record holds every agent's missions (``agent``: "agent-1" to "agent-N"; a
mission without one is agent-1's): its missions are agent-missions, and its means are
per agent-mission.  Records of an older batch, without ``surprises``, ``recalled``,
``recalled_from_others``, ``episode`` or ``agent``, report as they did: those numbers
are unknown (NaN, empty in the CSV), and the text table shows surprises only when some
design recorded them.

Each plot comes back as PNG bytes (matplotlib's Agg backend); a family is a column of
panels, and a design has the same colour and marker in every plot.
"""

from __future__ import annotations

import io
import json
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..agent.designs import fleet_size
from ..errors import InputError, Loc
from ..experiments.statistics import CONFIDENCE, METHOD, PENALTY, Estimate, relative_cost, summarise

EPISODES = "episodes.jsonl"
MEMORY_AND_FLEET = "memory-and-fleet.png"
LEARNING_AND_TRAINING = "learning-and-training.png"
OPTIONAL_FILES = (MEMORY_AND_FLEET, LEARNING_AND_TRAINING)  # files of a report written only for some results
LEARNERS = ("antifragile-learning", "antifragile-trained")  # the designs learning-and-training.png is about

# A design's colour is fixed by its name, so that it is the same in every plot (and in
# every report with the same designs): the baselines and the paper's agent by name, the
# other designs (the antifragile agent's variants) in the order of their names.
DESIGN_COLOURS = {"plan-once": "#7f7f7f", "visible-only": "#ff7f0e", "all-visible": "#1f77b4",
                  "antifragile": "#2ca02c"}
OTHER_COLOURS = ("#d62728", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22",
                 "#393b79", "#ad494a", "#637939", "#7b4173", "#843c39", "#3182bd")
MARKERS = ("o", "s", "^", "D", "v", "P", "X", "<", ">", "h", "*", "p")
BASELINES = ("plan-once", "visible-only", "all-visible", "antifragile")
LOG_SPREAD = 100.0  # designs this many times apart: a log scale
DODGE = 0.05  # mission indices apart, design after design, in the plots against the mission index

# The metrics of a mission, as episodes.jsonl names them (a missing one is unknown: NaN).
# ``surprises``: hazards that struck at a source the agent did not know of (a first
# encounter gone wrong); ``recalled``: facts recalled from the knowledge store before the
# mission, ``recalled_from_others`` those of them another agent learned; ``episode``: the
# episode's place in an antifragile-memory chain (1 = an empty store); ``optimum``: the
# mission's hazard-free optimum (experiments/optimum.py), the yardstick of relative cost.
MISSION_NUMBERS = ("cost", "optimum", "steps", "hazards", "replans", "planning_s", "empowering", "unlocked",
                   "support_cost", "attempts", "surprises", "recalled", "recalled_from_others", "episode")
AGENT = "agent-1"  # the agent of a mission that names none: the only one
MEMORY = "antifragile-memory"
NO_MEMORY = "antifragile"  # the same agent, starting every episode from nothing
RATES = ("success", "surprise_free")  # proportions: exact intervals at 0% and 100% (statistics.rate_estimate)

SUMMARY_COLUMNS = [
    "design", "family", "episodes", "failed_episodes", "seeds", "worlds", "agents", "missions",
    "success_rate", "success_rate_ci_low", "success_rate_ci_high", "success_rate_interval",
    "relative_cost", "relative_cost_ci_low", "relative_cost_ci_high", "above_penalty",
    "cost_achieved", "cost_achieved_ci_low", "cost_achieved_ci_high",
    "hazards_per_mission", "replans_per_mission",
    "planning_s_per_mission", "planning_s_ci_low", "planning_s_ci_high",
    "empowering_per_mission", "unlocked_per_mission",
    "support_cost_per_mission", "support_cost_ci_low", "support_cost_ci_high",
    "surprises_per_mission", "surprises_per_mission_ci_low", "surprises_per_mission_ci_high",
    "surprise_free_rate", "surprise_free_rate_ci_low", "surprise_free_rate_ci_high",
    "interval",
]


@dataclass(frozen=True)
class ResultTables:
    """A batch's results, read: one row per episode, one per mission of an ``ok`` episode."""

    directory: Path
    name: str  # the experiment's name (its file's ``name``), else the directory's
    episodes: Any  # pandas.DataFrame
    missions: Any  # pandas.DataFrame
    torn: bool = False  # a torn last line was ignored
    duplicates: int = 0  # records of an episode recorded before (the first one is kept)

    @property
    def designs(self) -> list[str]:
        return design_order(self.episodes["design"].unique())

    @property
    def families(self) -> list[str]:
        return sorted(self.episodes["family"].unique())


# ---------------------------------------------------------------- reading


def read_results(directory: str | Path) -> ResultTables:
    """Read a batch's results directory; bad input is an InputError located in its file."""
    d = Path(directory)
    if not d.exists():
        raise InputError("no such results directory", Loc(str(d)))
    if not d.is_dir():
        raise InputError("not a directory: expected a batch's results directory (afplan batch -o DIR)",
                         Loc(str(d)))
    path = d / EPISODES
    if not path.is_file():
        raise InputError(f"no {EPISODES}: not a batch's results directory (afplan batch -o DIR writes it)",
                         Loc(str(path)))
    try:
        data = path.read_bytes()
    except OSError as e:
        raise InputError(f"cannot read: {e.strerror}", Loc(str(path))) from None
    records, torn = _records(path, data)
    if not records:
        raise InputError("no episode recorded" + (" (only a torn line)" if torn else ""), Loc(str(path)))
    import pandas as pd  # here: bad input is told without paying for it

    by_id: dict[str, dict] = {}
    for record in records:
        by_id.setdefault(record["id"], record)  # the first, as a batch's --resume counts it recorded
    episodes = pd.DataFrame([{k: r[k] for k in ("id", "family", "world", "design", "scenario", "seed",
                                                 "status", "error", "elapsed_s")}
                             | {"missions": len(r["missions"])} for r in by_id.values()])
    rows = [{"id": r["id"], "family": r["family"], "world": r["world"], "design": r["design"],
             "seed": r["seed"], "variant": r["variant"], **m}
            for r in by_id.values() if r["status"] == "ok" for m in r["missions"]]
    columns = ["id", "family", "world", "design", "seed", "variant", "agent", "number", "name", "achieved",
               *MISSION_NUMBERS]
    missions = pd.DataFrame(rows, columns=columns)
    missions["achieved"] = missions["achieved"].astype(bool)
    for c in ("number", *MISSION_NUMBERS):
        missions[c] = pd.to_numeric(missions[c], errors="coerce").astype(float)
    missions["number"] = missions["number"].astype(int)
    missions["agent"] = missions["agent"].astype(str)
    return ResultTables(d, _experiment_name(d), episodes, missions, torn, len(records) - len(by_id))


def _experiment_name(d: Path) -> str:
    """The experiment's ``name`` from its copy in the results, else the directory's name."""
    try:
        doc = tomllib.loads((d / "experiment.toml").read_text())
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
        return d.absolute().name
    for table in (doc, doc.get("experiment")):
        if isinstance(table, dict) and isinstance(table.get("name"), str) and table["name"].strip():
            return table["name"].strip()
    return d.absolute().name


def _records(path: Path, data: bytes) -> tuple[list[dict], bool]:
    """The episode records of episodes.jsonl, checked; and whether a torn last line was dropped.

    A torn line is a last line with no newline that does not parse: what a batch killed
    while writing leaves.  Any other line that is not an episode record is an error."""
    lines = data.split(b"\n")
    ends_complete = lines[-1] == b""
    if ends_complete:
        lines.pop()
    records, torn = [], False
    for number, raw in enumerate(lines, 1):
        last = number == len(lines) and not ends_complete
        loc = Loc(str(path), number, 1)
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError as e:
            if last:
                torn = True
                continue
            raise InputError(f"not an episode record: not UTF-8 text (byte {e.start + 1})",
                             Loc(str(path), number, e.start + 1)) from None
        if not text.strip():
            continue
        try:
            obj = json.loads(text)
        except json.JSONDecodeError as e:
            if last:
                torn = True
                continue
            raise InputError(f"not an episode record: {e.msg}", Loc(str(path), number, e.colno)) from None
        records.append(_episode(obj, text, loc))
    return records, torn


def _episode(obj: Any, text: str, loc: Loc) -> dict:
    """The record, checked and with defaults (family from the id, world 0)."""

    def fail(message: str, key: str | None = None, after: int = 0) -> InputError:
        col = text.find(f'"{key}"', after) + 1 if key else 0
        return InputError(f"not an episode record: {message}", Loc(loc.file, loc.line, col or 1))

    if not isinstance(obj, dict):
        raise fail(f"expected a JSON object, got {_kind(obj)}")
    for key in ("id", "design", "status", "missions", "seed"):
        if key not in obj:
            raise fail(f"no '{key}'")
    for key in ("id", "design"):
        if not isinstance(obj[key], str) or not obj[key]:
            raise fail(f"'{key}' must be a non-empty string, got {_kind(obj[key])}", key)
    if obj["status"] not in ("ok", "failed"):
        raise fail(f"'status' must be \"ok\" or \"failed\", got {json.dumps(obj['status'])}", "status")
    if not _is_int(obj["seed"]):
        raise fail(f"'seed' must be an integer, got {_kind(obj['seed'])}", "seed")
    family = obj.get("family", obj["id"].split("/", 1)[0])
    if not isinstance(family, str) or not family:
        raise fail(f"'family' must be a non-empty string, got {_kind(family)}", "family")
    world = obj.get("world", 0)
    if not _is_int(world):
        raise fail(f"'world' must be an integer, got {_kind(world)}", "world")
    missions = obj["missions"]
    if not isinstance(missions, list):
        raise fail(f"'missions' must be a list, got {_kind(missions)}", "missions")
    at = text.find('"missions"')
    checked = []
    for i, m in enumerate(missions):
        where = f"missions[{i}]"
        if i and isinstance(m, dict) and "number" in m:  # the keys of this mission, not of the first one
            at = max(at, text.find('"number"', text.find('"number"', at) + 1))
        if not isinstance(m, dict):
            raise fail(f"{where} must be an object, got {_kind(m)}", "missions")
        if not _is_int(m.get("number")) or m["number"] < 1:
            raise fail(f"{where}.number must be a positive integer, got {_kind(m.get('number'))}", "number", at)
        if not isinstance(m.get("achieved"), bool):
            raise fail(f"{where}.achieved must be true or false, got {_kind(m.get('achieved'))}", "achieved", at)
        for key in MISSION_NUMBERS:
            v = m.get(key)
            if v is not None and (isinstance(v, bool) or not isinstance(v, (int, float))):
                raise fail(f"{where}.{key} must be a number or null, got {_kind(v)}", key, at)
        agent = m.get("agent")
        if agent is not None and (not isinstance(agent, str) or not agent):
            raise fail(f"{where}.agent must be a non-empty string or null, got {_kind(agent)}", "agent", at)
        checked.append({"number": m["number"], "name": str(m.get("name", "")), "achieved": m["achieved"],
                        "agent": agent or AGENT, **{k: m.get(k) for k in MISSION_NUMBERS}})
    return {"id": obj["id"], "family": family, "world": world, "design": obj["design"],
            "scenario": obj.get("scenario"), "seed": obj["seed"], "status": obj["status"],
            "error": obj.get("error"), "elapsed_s": obj.get("elapsed_s"), "missions": checked,
            "variant": _variant(obj)}


def _variant(obj: dict) -> str:
    """What sets an episode apart from the others of its world, design and seed: its mission
    order and sweep point ("" for neither, as an older record); two designs' missions pair
    only within one variant."""
    order = obj.get("order") or "as-written"
    sweep = obj.get("sweep") if isinstance(obj.get("sweep"), dict) else {}
    return ",".join([str(order), *(f"{k}={json.dumps(sweep[k])}" for k in sorted(sweep))])


def _is_int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _kind(v: Any) -> str:
    text = json.dumps(v)
    return text if len(text) <= 40 else text[:37] + "..."


# ---------------------------------------------------------------- statistics


def surprise_free(missions):
    """Per mission: 1.0 if achieved with no surprise, 0.0 if not, NaN if surprises were not recorded."""
    return (missions["achieved"] & (missions["surprises"] == 0)).astype(float).where(missions["surprises"].notna())


def mission_values(missions):
    """The missions with what the statistics average: ``success`` (1 or 0),
    ``cost_achieved`` (the executed cost of a mission achieved, else NaN), ``relative_cost``
    (over the hazard-free optimum, a failure at ``PENALTY``) and ``surprise_free``."""
    return missions.assign(success=missions["achieved"].astype(float),
                           cost_achieved=missions["cost"].where(missions["achieved"]),
                           relative_cost=relative_cost(missions), surprise_free=surprise_free(missions))


def interval_columns(missions, by: list[str], metrics: dict[str, str], unit: str | None = None,
                     exact_on_one_world: bool = True):
    """For each group of ``by`` of ``missions``: each metric's mean, ``_low``, ``_high``,
    ``_n`` and ``_interval`` (its words), over the family's worlds (``statistics.summarise``;
    ``unit`` forces one).  Without ``exact_on_one_world`` a rate of a one-world family keeps
    the bootstrap's interval at 0% and 100% too (a curve's point: its one mission)."""
    import pandas as pd

    frame = mission_values(missions)
    rates = tuple(m for m in metrics if m in RATES)
    if exact_on_one_world or not rates:
        return summarise(frame, by, metrics, rates, unit)
    worlds = frame.groupby("family")["world"].transform("nunique")
    parts = [summarise(frame[worlds >= 2], by, metrics, rates, unit), summarise(frame[worlds < 2], by, metrics, (), unit)]
    return pd.concat([p for p in parts if not p.empty], ignore_index=True) if any(not p.empty for p in parts) else parts[0]


def summary(results: ResultTables):
    """One row per design and scenario family, columns ``SUMMARY_COLUMNS``."""
    keys = ["design", "family"]
    eps = results.episodes.groupby(keys).agg(
        episodes=("id", "size"), failed_episodes=("status", lambda s: int((s == "failed").sum())),
        seeds=("seed", "nunique"), worlds=("world", "nunique")).reset_index()
    stats = interval_columns(results.missions, keys, {
        "success": "success_rate", "relative_cost": "relative_cost", "cost_achieved": "cost_achieved",
        "planning_s": "planning_s", "support_cost": "support_cost", "surprises": "surprises_per_mission",
        "surprise_free": "surprise_free_rate"})
    valued = mission_values(results.missions)
    valued = valued.assign(above_penalty=valued["achieved"] & (valued["relative_cost"] > PENALTY))
    means = valued.groupby(keys).agg(
        missions=("achieved", "size"), above_penalty=("above_penalty", "sum"), hazards_per_mission=("hazards", "mean"),
        replans_per_mission=("replans", "mean"), empowering_per_mission=("empowering", "mean"),
        unlocked_per_mission=("unlocked", "mean")).reset_index()
    table = eps.merge(means, on=keys, how="left").merge(stats, on=keys, how="left")
    table["missions"] = table["missions"].fillna(0).astype(int)
    table["above_penalty"] = table["above_penalty"].fillna(0).astype(int)
    renamed = {"planning_s": "planning_s_per_mission", "support_cost": "support_cost_per_mission"}
    for name in ("success_rate", "relative_cost", "cost_achieved", "planning_s", "support_cost",
                 "surprises_per_mission", "surprise_free_rate"):
        table = table.rename(columns={f"{name}_low": f"{name}_ci_low", f"{name}_high": f"{name}_ci_high"})
    table = table.rename(columns=renamed)
    table["agents"] = [agents_of(d) for d in table["design"]]
    units = _units(results)
    table["interval"] = [units.get((d, f), "none: no mission recorded") for d, f in zip(table["design"], table["family"])]
    table["success_rate_interval"] = table["success_rate_interval"].fillna("none: no mission recorded")
    order = {d: i for i, d in enumerate(results.designs)}
    table = table.sort_values(["family", "design"], key=lambda c: c.map(order) if c.name == "design" else c)
    return table[SUMMARY_COLUMNS].reset_index(drop=True)


def _units(results: ResultTables) -> dict[tuple[str, str], str]:
    """What the bootstrap intervals of each design and family are over, in words."""
    ms = results.missions
    worlds = ms.groupby("family")["world"].nunique()
    out = {}
    for (design, family), g in ms.groupby(["design", "family"]):
        unit = "world" if worlds[family] >= 2 else "seed"
        out[(design, family)] = Estimate(0.0, 0.0, 0.0, g[unit].nunique(), unit).words
    return out


def agents_of(design: str) -> int:
    """The agents of a design: N for ``fleet-N``, 1 for any other."""
    return fleet_size(design) or 1


def summary_csv(table) -> str:
    return table.to_csv(index=False, float_format="%.6g", lineterminator="\n")


def pct(m, lo, hi) -> str:
    """A rate and its interval, in percent ("-": unknown)."""
    if m != m:
        return "-"
    return f"{m:.0%}" + (f" [{lo:.0%}, {hi:.0%}]" if lo == lo else "")


def num(m, lo, hi, fmt: str = ".1f") -> str:
    """A number and its interval ("-": unknown)."""
    if m != m:
        return "-"
    return format(m, fmt) + (f" [{lo:{fmt}}, {hi:{fmt}}]" if lo == lo else "")


def aligned(rows) -> str:
    """A table of strings, left-aligned, its lines' trailing blanks cut."""
    widths = {c: max(len(c), *(len(v) for v in rows[c])) for c in rows.columns}
    text = rows.to_string(index=False, justify="left",
                          formatters={c: (lambda v, w=w: v.ljust(w)) for c, w in widths.items()})
    return "\n".join(line.rstrip() for line in text.splitlines())


def summary_text(table) -> str:
    """The per-design table for a terminal, a block per scenario family: episodes, success
    rate, relative cost and executed cost of the missions achieved with their intervals,
    hazards (and surprises, when the batch recorded them) per mission, planning time and
    support cost per mission.  A fleet's missions are its agents' missions: its means are
    per agent-mission."""
    import pandas as pd

    def plain(v, fmt: str) -> str:  # rounded first: two means of the same numbers print alike
        return "-" if pd.isna(v) else format(round(float(v), 9), fmt)

    surprises = table["surprises_per_mission"].notna().any()  # results of an older batch: no column
    relative = table["relative_cost"].notna().any()  # an older batch recorded no optimum
    fleets = (table["agents"] > 1).any()
    blocks = []
    for family, t in table.groupby("family", sort=False):
        rows = pd.DataFrame({
            "design": t["design"],
            "episodes": [f"{e}" + (f" ({f} failed)" if f else "") for e, f in zip(t["episodes"], t["failed_episodes"])],
            "success": [pct(*r) for r in zip(t["success_rate"], t["success_rate_ci_low"], t["success_rate_ci_high"])],
            **({"relative cost": [num(*r, fmt=".2f") for r in zip(t["relative_cost"], t["relative_cost_ci_low"],
                                                                 t["relative_cost_ci_high"])]} if relative else {}),
            "cost if achieved": [num(*r) for r in zip(t["cost_achieved"], t["cost_achieved_ci_low"],
                                                      t["cost_achieved_ci_high"])],
            "hazards": [plain(v, ".2f") for v in t["hazards_per_mission"]],
            **({"surprises": [plain(v, ".2f") for v in t["surprises_per_mission"]]} if surprises else {}),
            "planning s": [plain(v, ".3f") for v in t["planning_s_per_mission"]],
            "support": [plain(v, ".0f") for v in t["support_cost_per_mission"]],
        })
        blocks.append(_summary_head(family, t, fleets, relative) + "\n" + aligned(rows))
    return "\n\n".join(blocks)


def _summary_head(family: str, t, fleets: bool, relative: bool) -> str:
    """A family block's first lines: what the rows are and what each interval is over."""
    worlds, seeds = int(t["worlds"].max()), int(t["seeds"].max())
    head = f"{family} ({worlds} world{'s' if worlds != 1 else ''}, {seeds} seed{'s' if seeds != 1 else ''}): " \
           f"per design, means per mission" + (" (per agent-mission for a fleet)" if fleets else "")
    over = next((w for w in t["interval"] if not w.startswith("none")), t["interval"].iloc[0])
    lines = [head, f"  [{over}]" if not over.startswith("none") else f"  no interval: {over.removeprefix('none: ')}"]
    exact = sorted({w for w in t["success_rate_interval"] if "exact" in w})
    if exact:
        lines.append(f"  success at 0% or 100%: {' / '.join(exact)} (world x mission, seeds pooled)")
    if relative:
        above = [f"{d} {n}" for d, n in zip(t["design"], t["above_penalty"]) if n]
        lines.append(f"  relative cost: executed cost / hazard-free optimum, a mission not achieved at {PENALTY:g}x"
                     + (f" (achieved, costing more: {', '.join(above)})" if above else ""))
    return "\n".join(lines)


# ---------------------------------------------------------------- plots


def design_order(designs) -> list[str]:
    """The baselines and the paper's agent first, in that order, then the others by name."""
    designs = set(designs)
    return [d for d in BASELINES if d in designs] + sorted(designs - set(BASELINES))


def design_styles(designs) -> dict[str, tuple[str, str]]:
    """Each design's (colour, marker), the same in every plot."""
    out, others = {}, 0
    for d in design_order(designs):
        if d in DESIGN_COLOURS:
            out[d] = (DESIGN_COLOURS[d], MARKERS[BASELINES.index(d)])
        else:
            out[d] = (OTHER_COLOURS[others % len(OTHER_COLOURS)],
                      MARKERS[(len(BASELINES) + others) % len(MARKERS)])
            others += 1
    return out


def pyplot():
    import matplotlib

    matplotlib.use("Agg")  # files only: no display is needed, nor wanted
    import matplotlib.pyplot as plt

    return plt


def png(fig) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    pyplot().close(fig)
    return buf.getvalue()


def _curve(results: ResultTables, metric: str):
    """Per design, family and mission index: mean, low, high over the family's worlds (a
    one-world family's over its seeds, with no exact interval for its one mission a point)."""
    return interval_columns(results.missions, ["design", "family", "number"], {metric: "value"},
                            exact_on_one_world=False)


def units_note(results: ResultTables, what: str = "bands") -> str:
    """What a figure's bands or whiskers are over, in words."""
    ms = results.missions
    if ms.empty:
        return "no mission recorded"
    worlds = ms.groupby("family")["world"].nunique()
    seeds = ms.groupby("family")["seed"].nunique()
    counts = sorted({int(n) for n in worlds if n >= 2})
    one = any(seeds[f] >= 2 for f in worlds.index if worlds[f] < 2)
    if not counts and not one:
        return "one world, one seed: no interval"
    over = [f"each family's worlds ({', '.join(map(str, counts))})"] if counts else []
    over += ["a one-world family's seeds"] if one else []
    return f"{what}: {CONFIDENCE:.0%} {METHOD} bootstrap over {' and '.join(over)}"


def _grid(results: ResultTables, rows: int, height: float, col_width: float = 4.6):
    plt = pyplot()
    cols = len(results.families)
    rows_of_legend = math.ceil(len(results.designs) / _legend_columns(results, col_width * cols + 1.4))
    fig, axes = plt.subplots(rows, cols, figsize=(col_width * cols + 1.4, height + 0.3 + 0.22 * rows_of_legend),
                             squeeze=False, layout="constrained")
    return fig, axes


def legend(fig, results: ResultTables, styles) -> None:
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], color=styles[d][0], marker=styles[d][1], linewidth=2, label=d)
               for d in results.designs]
    fig.legend(handles=handles, title="design", loc="outside lower center", frameon=False, fontsize=9,
               ncols=_legend_columns(results, fig.get_figwidth()))


def _legend_columns(results: ResultTables, width: float) -> int:
    """As many legend columns as the longest design name lets fit in ``width`` inches."""
    longest = max(len(d) for d in results.designs)
    return max(1, min(len(results.designs), int(width / (0.075 * longest + 0.7))))


def _lines(ax, curve, family: str, results: ResultTables, styles, scale: float = 1.0, floor: float = 0.0) -> bool:
    """One line per design (with its band) against the mission index; False: nothing to draw.
    With ``floor`` (a log scale), a 0 is a gap in the line and a band reaches down to the floor."""
    drawn = False
    designs = results.designs
    for i, d in enumerate(designs):
        c = curve[(curve["design"] == d) & (curve["family"] == family)].sort_values("number")
        c = c[c["value"].notna()]
        if c.empty:
            continue
        colour, marker = styles[d]
        x = c["number"] + DODGE * (i - (len(designs) - 1) / 2)  # designs side by side, not hidden under another
        value, low, high = c["value"] * scale, c["value_low"] * scale, c["value_high"] * scale
        if floor:
            value, low = value.where(value > 0), low.clip(lower=floor)
        ax.plot(x, value, color=colour, marker=marker, linewidth=1.8, markersize=5)
        if c["value_low"].notna().any():
            ax.fill_between(x, low, high, color=colour, alpha=0.12, linewidth=0)
        drawn = True
    numbers = sorted(results.missions.loc[results.missions["family"] == family, "number"].unique())
    if numbers:
        ax.set_xticks(numbers if len(numbers) <= 12 else numbers[::max(1, len(numbers) // 10)])
        ax.set_xlim(numbers[0] - 0.35, numbers[-1] + 0.35)
    ax.grid(alpha=0.3)
    if not drawn:
        no_data(ax)
    return drawn


def no_data(ax) -> None:
    ax.text(0.5, 0.5, "no data: not recorded", transform=ax.transAxes, ha="center", va="center", color="#999999")


def family_title(results: ResultTables, family: str) -> str:
    e = results.episodes[results.episodes["family"] == family]
    worlds = e["world"].nunique()
    return f"{family}  ({worlds} world{'s' if worlds != 1 else ''}, {e['seed'].nunique()} " \
           f"seed{'s' if e['seed'].nunique() != 1 else ''})"


def learning_curve(results: ResultTables) -> bytes:
    """Success rate, cost relative to each mission's own hazard-free optimum (a mission not
    achieved at the penalty; an older batch without optima: the executed cost of achieved
    missions) and hazards met, against the mission index in the order of play (averaged over
    the experiment's mission orders): one line per design with its 95% band, one column per
    scenario family."""
    styles = design_styles(results.designs)
    fig, axes = _grid(results, 3, 9.0)
    relative = "optimum" in results.missions and results.missions["optimum"].notna().any()
    cost = (("relative_cost", f"relative cost: executed / optimum\n(a mission not achieved at {PENALTY:g}x, log)", 1.0)
            if relative else ("cost_achieved", "executed cost of\nachieved missions (cost units)", 1.0))
    rows = [("success", "success rate (%)", 100.0), cost, ("hazards", "hazards met (per mission)", 1.0)]
    for r, (metric, label, scale) in enumerate(rows):
        curve = _curve(results, metric)
        for c, family in enumerate(results.families):
            ax = axes[r][c]
            _lines(ax, curve, family, results, styles, scale, floor=0.5 if metric == "relative_cost" else 0.0)
            if metric == "success":
                ax.set_ylim(-3, 103)
            elif metric == "hazards":
                ax.set_ylim(bottom=0)
            elif metric == "relative_cost":
                log_ratio_axis(ax)
            if c == 0:
                ax.set_ylabel(label)
            if r == 0:
                ax.set_title(family_title(results, family), fontsize=10)
            if r == len(rows) - 1:
                ax.set_xlabel("mission index (order of play)")
    fig.suptitle(f"Learning curve: does mission k go better once hazards have been met?\n"
                 f"{results.name} — {units_note(results)}; a mission's points set slightly apart", fontsize=11)
    legend(fig, results, styles)
    return png(fig)


def log_ratio_axis(ax) -> None:
    """A log axis for cost ratios, ticks at the ratios one reads (1, 1.5, 2, 3, 5, 10)."""
    from matplotlib.ticker import FixedLocator, NullLocator, ScalarFormatter

    ax.set_yscale("log")
    low, high = ax.get_ylim()
    ax.set_ylim(max(low, 0.7), max(high, 1.2))
    ax.yaxis.set_major_locator(FixedLocator([0.75, 1, 1.5, 2, 3, 5, 10, 20]))
    ax.yaxis.set_major_formatter(ScalarFormatter())
    ax.yaxis.set_minor_locator(NullLocator())


def planning_time(results: ResultTables) -> bytes:
    """Planning time per mission: per design (bars with 95% whiskers) and against the mission index."""
    top = results.missions["planning_s"].max()
    ms = not math.isnan(top) and top < 1.0  # milliseconds read better than 0.004 s
    return _metric_figure(results, "planning_s", f"planning time per mission ({'ms' if ms else 's'})",
                          "Planning time: every planner call of a mission, replans included",
                          1000.0 if ms else 1.0)


def support_cost(results: ResultTables) -> bytes:
    """Support cost carried per mission (visible actions x steps): per design and against the mission index."""
    return _metric_figure(results, "support_cost", "support cost carried per mission\n(visible actions × steps)",
                          "Support cost carried: the visible action set, paid for at every step")


def _metric_figure(results: ResultTables, metric: str, label: str, title: str, scale: float = 1.0) -> bytes:
    """Rows: per design over all missions (horizontal bars with 95% whiskers; points and
    whiskers on a log scale when the designs are orders of magnitude apart), then against
    the mission index; one column per family."""
    styles = design_styles(results.designs)
    designs = results.designs
    fig, axes = _grid(results, 2, 4.0 + 0.32 * len(designs) + 3.4)
    overall = interval_columns(results.missions, ["design", "family"], {metric: "value"})
    curve = _curve(results, metric)
    positive = [v * scale for v in (*overall["value"], *overall["value_low"], *curve["value"]) if v > 0]
    log = bool(positive) and max(positive) / min(positive) > LOG_SPREAD
    floor = min(positive) / 2 if log else 0.0
    for c, family in enumerate(results.families):
        ax = axes[0][c]
        o = overall[overall["family"] == family].set_index("design").reindex(designs)
        ys = list(range(len(designs)))[::-1]
        values = o["value"].to_numpy(dtype=float) * scale
        if all(math.isnan(v) for v in values):
            no_data(ax)
        elif log:
            _dots(ax, ys, designs, values, o["value_low"].to_numpy(dtype=float) * scale,
                  o["value_high"].to_numpy(dtype=float) * scale, styles, floor)
        else:
            _bars(ax, ys, designs, values, o["value_low"].to_numpy(dtype=float) * scale,
                  o["value_high"].to_numpy(dtype=float) * scale, styles)
        ax.set_yticks(ys, designs if c == 0 else [""] * len(designs))
        ax.set_ylim(-0.6, len(designs) - 0.4)
        ax.set_xlabel(label + (" (log scale)" if log else ""))
        ax.set_title(f"{family_title(results, family)}\nall missions", fontsize=10)
        ax.grid(axis="x", alpha=0.3)
        ax2 = axes[1][c]
        _lines(ax2, curve, family, results, styles, scale, floor)
        if log:
            ax2.set_yscale("log")
            ax2.set_ylim(bottom=floor)
        else:
            ax2.set_ylim(bottom=0)
        ax2.set_title("by mission index", fontsize=10)
        ax2.set_xlabel("mission index (order of play)")
        if c == 0:
            ax2.set_ylabel(label + ("\n(log scale)" if log else ""))
    fig.suptitle(f"{title}\n{results.name} — {units_note(results, 'whiskers and bands')}", fontsize=11)
    legend(fig, results, styles)
    return png(fig)


def _bars(ax, ys, designs, values, lows, highs, styles) -> None:
    clean = [0.0 if math.isnan(v) else v for v in values]
    err = [[0.0 if math.isnan(v - lo) else v - lo for v, lo in zip(values, lows)],
           [0.0 if math.isnan(hi - v) else hi - v for v, hi in zip(values, highs)]]
    ax.barh(ys, clean, xerr=err, color=[styles[d][0] for d in designs], alpha=0.85, capsize=3,
            error_kw={"elinewidth": 1.2, "ecolor": "#333333"})
    ends = [v + e for v, e in zip(clean, err[1])]
    top = max(ends)
    for y, v, end in zip(ys, values, ends):  # the value, right of its whisker
        ax.text(end + top * 0.03, y, _fmt(v), va="center", fontsize=8, color="#333333")
    ax.set_xlim(0, top * 1.3 or 1)


def _dots(ax, ys, designs, values, lows, highs, styles, floor: float) -> None:
    """Points with whiskers on a log axis (a bar's length means nothing there); 0 said in words."""
    ax.set_xscale("log")
    top = max(v for v in (*values, *highs) if not math.isnan(v))
    for y, d, v, lo, hi in zip(ys, designs, values, lows, highs):
        if math.isnan(v):
            continue
        if v <= 0:
            ax.text(floor * 1.1, y, "0", va="center", fontsize=8, color="#333333")
            continue
        lo = v if math.isnan(lo) else max(lo, floor)
        hi = v if math.isnan(hi) else hi
        colour, marker = styles[d]
        ax.errorbar([v], [y], xerr=[[v - lo], [hi - v]], fmt=marker, color=colour, markersize=8, capsize=3,
                    elinewidth=1.4)
        ax.text(hi * 1.25, y, _fmt(v), va="center", fontsize=8, color="#333333")
    ax.set_xlim(floor, top * 8)


def _fmt(v: float) -> str:
    if math.isnan(v):
        return "no data"
    return f"{v:.0f}" if abs(v) >= 1000 else f"{v:.3g}"


# ---------------------------------------------------------------- memory and fleets


def has_memory_or_fleet(results: ResultTables) -> bool:
    """Whether the results have a design memory-and-fleet.png is about."""
    return any(d == MEMORY or agents_of(d) > 1 for d in results.designs)


def memory_curve(results: ResultTables):
    """The antifragile-memory design against the episode index, and its reference.

    Returns ``(curve, reference)``.  ``curve``: one row per family and episode index (the
    mission's ``episode``; a record without one is placed by its seed's rank among the
    design's seeds, as a batch chains them), with ``surprises`` (per mission) and
    ``success`` (the fraction achieved), each with ``_low``, ``_high``, ``_n`` and
    ``_interval``: the bootstrap over the family's worlds -- the seed of a memory episode is
    its place in the chain, so the worlds are the repetitions (one world: no interval).
    ``reference``: one row per family, the same for the ``antifragile`` design (no memory:
    one value a world, the mean over its seeds; the interval over the worlds)."""
    import pandas as pd

    metrics = {"surprises": "surprises", "success": "success"}
    ms = results.missions
    memory = ms[ms["design"] == MEMORY].copy()
    if memory.empty:
        curve = pd.DataFrame(columns=["family", "episode"])
    else:
        rank = memory.groupby("family")["seed"].rank(method="dense")
        memory["episode"] = memory["episode"].fillna(rank).astype(int)
        curve = interval_columns(memory, ["family", "episode"], metrics, unit="world")
    plain = ms[ms["design"] == NO_MEMORY]
    if plain.empty:
        reference = pd.DataFrame(columns=["family"])
    else:
        reference = interval_columns(plain, ["family"], metrics, unit="world")
    return curve, reference


def fleet_curve(results: ResultTables):
    """Surprises per agent-mission and the surprise-free rate against the number of agents:
    one row per family and design (``antifragile`` is 1 agent, ``fleet-N`` N), sorted by
    ``agents``, each with ``_low``, ``_high``, ``_n`` and ``_interval``: as in summary.csv,
    over the family's worlds (the seeds of a one-world family)."""
    import pandas as pd

    ms = results.missions
    chosen = ms[(ms["design"] == NO_MEMORY) | ms["design"].map(lambda d: agents_of(d) > 1)]
    if chosen.empty:
        return pd.DataFrame(columns=["family", "design", "agents"])
    curve = interval_columns(chosen, ["family", "design"], {"surprises": "surprises",
                                                           "surprise_free": "surprise_free"})
    curve.insert(2, "agents", [agents_of(d) for d in curve["design"]])
    return curve.sort_values(["family", "agents"]).reset_index(drop=True)


MEMORY_ROWS = (("surprises", "surprises per mission", 1.0), ("success", "success rate (%)", 100.0))
FLEET_ROWS = (("surprises", "surprises per agent-mission", 1.0),
              ("surprise_free", "surprise-free rate (%):\nachieved, no surprise", 100.0))


def memory_and_fleet(results: ResultTables) -> bytes:
    """memory-and-fleet.png: does knowledge carried between episodes, or shared between agents,
    spare the agent surprises?  The rows for memory (when the results have antifragile-memory):
    surprises per mission and success rate against the episode index, the antifragile agent
    without memory a flat dashed reference, bands over the family's worlds; the rows for
    fleets (when they have a fleet-N): surprises per agent-mission and the surprise-free
    rate against the number of agents, whiskers over seeds.  One column per family."""
    from matplotlib.lines import Line2D

    plt = pyplot()
    styles = design_styles(results.designs)
    fleets = sorted((d for d in results.designs if agents_of(d) > 1), key=agents_of)
    memory = MEMORY in results.designs
    sections = ([("memory", r) for r in MEMORY_ROWS] if memory else []) + \
               ([("fleet", r) for r in FLEET_ROWS] if fleets else [])
    shown = [d for d in results.designs if d == NO_MEMORY or d == MEMORY or d in fleets]
    cols = len(results.families)
    fig, axes = plt.subplots(len(sections), cols, figsize=(4.9 * cols + 1.4, 2.75 * len(sections) + 2.0),
                             squeeze=False, layout="constrained")
    curve, reference = memory_curve(results) if memory else (None, None)
    fcurve = fleet_curve(results) if fleets else None
    for c, family in enumerate(results.families):
        first = {"memory": True, "fleet": True}
        for r, (section, (metric, label, scale)) in enumerate(sections):
            ax = axes[r][c]
            if section == "memory":
                top = _memory_panel(ax, curve, reference, family, metric, scale, styles)
                note = _over(curve[curve["family"] == family], metric, "bands")
                ax.set_xlabel(f"episode on the same world (seed k = episode k; 1 = empty memory)\n{note}",
                              fontsize=9)
                title = "Does memory help? Episode after episode"
            else:
                top = _fleet_panel(ax, fcurve, family, metric, scale, styles)
                note = _over(fcurve[fcurve["family"] == family], metric, "whiskers")
                ax.set_xlabel(f"agents sharing one store (1 = antifragile alone)\n{note}", fontsize=9)
                title = "Does sharing help? Against fleet size"
            if metric in RATES:
                ax.set_ylim(-3, 103)
            else:  # room above the highest point or whisker
                ax.set_ylim(0, max(top * 1.12, 0.1))
            if c == 0:
                ax.set_ylabel(label)
            if first[section]:
                head = f"{family_title(results, family)}\n" if r == 0 else ""
                ax.set_title(head + title, fontsize=10)
                first[section] = False
            ax.grid(alpha=0.3)
    fig.suptitle("Memory and sharing: does what was learned before spare the agent surprises?\n"
                 f"{results.name} — a surprise: a hazard that struck at a source the agent did not know of",
                 fontsize=11)
    words = {NO_MEMORY: "antifragile: no memory, alone" + (" (dashed: reference)" if memory else ""),
             MEMORY: "antifragile-memory: memory carried episode to episode"}
    handles = [Line2D([], [], color=styles[d][0], marker=styles[d][1], linewidth=2,
                      linestyle="--" if d == NO_MEMORY and memory else "-",
                      label=words.get(d, f"{d}: {agents_of(d)} agents sharing one store")) for d in shown]
    fig.legend(handles=handles, title="design", loc="outside lower center", frameon=False, fontsize=9,
               ncols=max(1, min(len(handles), int(fig.get_figwidth() / 4.2))))
    return png(fig)


def _over(curve, metric: str, what: str) -> str:
    """What a panel's bands or whiskers are, in words."""
    words = list(curve[f"{metric}_interval"].dropna()) if not curve.empty and f"{metric}_interval" in curve else []
    if not words:
        return "not recorded"
    best = max(words, key=lambda w: (not w.startswith("none"), METHOD in w))
    return f"{what}: {best}" if not best.startswith("none") else f"no {what}: {best.removeprefix('none: ')}"


def _memory_panel(ax, curve, reference, family: str, metric: str, scale: float, styles) -> float:
    """The memory design's line and band against the episode index, the reference dashed;
    returns the highest value drawn (0: nothing)."""
    drawn, top = False, 0.0
    ref = reference[reference["family"] == family] if reference is not None and not reference.empty else reference
    if ref is not None and not ref.empty and not math.isnan(ref[metric].iloc[0]):
        colour = styles[NO_MEMORY][0]
        value, low, high = (float(ref[k].iloc[0]) * scale for k in (metric, f"{metric}_low", f"{metric}_high"))
        ax.axhline(value, color=colour, linestyle="--", linewidth=1.6, zorder=3)  # seen over the line it meets
        top = value
        if not math.isnan(low):
            ax.axhspan(low, high, color=colour, alpha=0.07, linewidth=0)
            top = max(top, high)
        drawn = True
    c = curve[curve["family"] == family].sort_values("episode") if not curve.empty else curve
    c = c[c[metric].notna()] if not c.empty else c
    if not c.empty:
        colour, marker = styles[MEMORY]
        x = c["episode"].astype(float)
        ax.plot(x, c[metric] * scale, color=colour, marker=marker, linewidth=1.8, markersize=6, zorder=2)
        top = max(top, float(c[metric].max()) * scale)
        if c[f"{metric}_low"].notna().any():
            ax.fill_between(x, c[f"{metric}_low"] * scale, c[f"{metric}_high"] * scale, color=colour,
                            alpha=0.15, linewidth=0)
            top = max(top, float(c[f"{metric}_high"].max()) * scale)
        episodes = sorted(int(e) for e in c["episode"])
        ax.set_xticks(episodes if len(episodes) <= 12 else episodes[::max(1, len(episodes) // 10)])
        ax.set_xlim(episodes[0] - 0.3, episodes[-1] + 0.3)
        drawn = True
    if not drawn:
        no_data(ax)
    return top


def _fleet_panel(ax, curve, family: str, metric: str, scale: float, styles) -> float:
    """Points with whiskers against the number of agents (a log-2 axis), joined by a grey
    line; returns the highest value drawn (0: nothing)."""
    c = curve[(curve["family"] == family)]
    c = c[c[metric].notna()] if not c.empty else c
    if c.empty:
        no_data(ax)
        return 0.0
    x = c["agents"].astype(float).to_numpy()
    values = c[metric].to_numpy(dtype=float) * scale
    ax.plot(x, values, color="#999999", linewidth=1.2, zorder=1)
    for xi, d, v, lo, hi in zip(x, c["design"], values, c[f"{metric}_low"] * scale, c[f"{metric}_high"] * scale):
        colour, marker = styles[d]
        err = None if math.isnan(lo) else [[v - lo], [hi - v]]
        ax.errorbar([xi], [v], yerr=err, fmt=marker, color=colour, markersize=7, capsize=4, elinewidth=1.4,
                    zorder=2)
    ax.set_xscale("log", base=2)
    sizes = sorted({int(a) for a in x})
    ax.set_xticks(sizes, [str(a) for a in sizes])
    ax.minorticks_off()
    ax.set_xlim(sizes[0] / 1.35, sizes[-1] * 1.35)
    highs = (c[f"{metric}_high"] * scale).dropna()
    return float(max(values.max(), highs.max() if not highs.empty else 0.0))


def has_learners(results: ResultTables) -> bool:
    return any(d in LEARNERS for d in results.designs)


def learning_and_training(results: ResultTables) -> bytes:
    """learning-and-training.png: does an agent that learns its hazards, or learned them in
    training, do as well as one told them?  A row per family, a column per measure, a bar
    per design with its 95% whisker over the family's worlds (as in the table)."""
    plt = pyplot()
    styles, designs, families = design_styles(results.designs), results.designs, results.families
    measures = (("success", "success rate"), ("surprise_free", "surprise-free rate"),
                ("surprises", "surprises per mission"), ("cost_achieved", "cost of the missions achieved"))
    ms = results.missions
    fig, axes = plt.subplots(len(families), len(measures), squeeze=False, layout="constrained",
                             figsize=(3.9 * len(measures) + 1.6, (0.45 * len(designs) + 1.3) * len(families) + 0.8))
    ys = list(range(len(designs)))[::-1]
    for r, family in enumerate(families):
        for c, (metric, label) in enumerate(measures):
            ax = axes[r][c]
            o = interval_columns(ms[ms["family"] == family], ["design"], {metric: "value"})
            o = o.set_index("design").reindex(designs)
            values = o["value"].to_numpy(dtype=float)
            if all(math.isnan(v) for v in values):
                no_data(ax)
            else:
                _bars(ax, ys, designs, values, o["value_low"].to_numpy(dtype=float),
                      o["value_high"].to_numpy(dtype=float), styles)
            ax.set_yticks(ys, designs if c == 0 else [""] * len(designs))
            ax.set_ylim(-0.6, len(designs) - 0.4)
            ax.set_title(label if r == 0 else "", fontsize=10)
            ax.grid(axis="x", alpha=0.3)
            if c == 0:
                ax.set_ylabel(family_title(results, family), fontsize=9)
    fig.suptitle(f"Declared, learned and trained hazards\n{results.name} — "
                 f"{units_note(results, 'whiskers')}", fontsize=11)
    return png(fig)


def report_files(results: ResultTables):
    """The per-design table's text, and these files of the report by name: the table as
    CSV, the plots as PNG; memory-and-fleet.png only when the results have an
    antifragile-memory or a fleet-N design, learning-and-training.png only with
    antifragile-learning or -trained (the paired table and the performance profile:
    ``comparison.comparison_files``)."""
    table = summary(results)
    files = {"summary.csv": summary_csv(table).encode(), "learning-curve.png": learning_curve(results),
             "planning-time.png": planning_time(results), "support-cost.png": support_cost(results)}
    if has_memory_or_fleet(results):
        files[MEMORY_AND_FLEET] = memory_and_fleet(results)
    if has_learners(results):
        files[LEARNING_AND_TRAINING] = learning_and_training(results)
    return summary_text(table), files
