"""Experiment files (TOML): which scenarios, seeds and agent designs a batch crosses.

``read_experiment(path)`` reads one into an ``Experiment`` (``spec.py``), checking
everything a batch needs before its first episode: every error is an ``InputError``
naming the file, line and column of the offending value (exit 2 at the CLI).

The format (``tests/experiments/small.toml`` is a complete, commented example)::

    name = "antifragility"            # optional: the file's stem
    seeds = [1, 2, 3]                 # or: seeds = { from = 1, count = 20 }
    designs = ["plan-once", "visible-only", "all-visible", "antifragile",
               "antifragile-later-current-resilient-direct"]
    order = "as-written"              # or reversed, shuffled, latin, or a list of them (an axis)

    [[scenario]]                      # a scenario file (paths relative to this file)
    name = "case-study"
    file = "../problems/robot/scenario.toml"
    # domain = "..."                  # only for a scenario file that names no domain

    [[scenario]]                      # a problem file's one-mission scenario (any domain:
    name = "faults-01"                # a FOND benchmark's other outcomes strike as hazards)
    domain = "../../shared/benchmarks/fond/faults-ipc08/d01.pddl"
    problem = "../../shared/benchmarks/fond/faults-ipc08/p01.pddl"

    [[scenario]]                      # seeded generated robot worlds
    name = "grid-8x8"
    domain = "../domains/robot/domain.pddl"
    count = 20                        # worlds world_seed, world_seed + 1, ...
    world_seed = 100
    [scenario.world]                  # every key optional (defaults: spec.WorldParams)
    width = 8                         # 3 to 40 cells, and height likewise
    height = 8
    blocked = 0.15                    # the fraction of shelves, 0 to 0.6
    oil = 2                           # spills of each surface (one to three cells each)
    ice = 1
    sand = 0
    active_from = 1                   # the first mission hazards strike in (1 to missions)
    missions = 4                      # 1 to 100
    hazard_probability = 1.0          # 0 to 1
    max_hazards = 12                  # strikes per mission attempt before the agent asks for help

    [[scenario]]                      # seeded worlds of the user's own domain (sampler_table.py)
    name = "rover"
    domain = "../tests/domains/zoo/sample_rover/domain.pddl"
    problem = "../tests/domains/zoo/sample_rover/problem.pddl"
    count = 5
    order = ["as-written", "latin"]   # this family's orders (default: the top level's)
    [scenario.world]
    start = ["(at lander)"]
    missions = [{ goal = "(at ?s)", over = "site", count = 4 }]
    place = [{ predicate = "soft", count = 2, on_route = "road" }]

    [sweep]                           # scenario keys as axes, crossed ([[sweep.point]]: listed)
    hazard_probability = [0.25, 0.5, 1.0]

    [training]                        # what the antifragile-trained design learns first
    scenario = "grid-8x8"             # a [[scenario]] family, played only to train
    schedule = "schedules/robot-spills.toml"   # its deliberate hazards (docs/training.md)
    episodes = 2                      # per world of that family (default 1)
    seed = 0

Top-level keys: ``name``, ``order``, ``sweep``, ``knowledge`` (a knowledge store, an SQLite file or a
``postgresql://`` URL: the ``antifragile-memory`` and ``fleet-<N>`` episodes start from what
it held when the batch began and add what they learn to it), ``seeds`` (a non-empty list of distinct integers of at least
0, or ``{ from, count }``), ``designs`` (a non-empty list of distinct design names:
``agent.designs.REGISTRY``), ``training`` (for the ``antifragile-trained`` design, which
needs it: ``trained.py``) and at least one ``[[scenario]]``.  A scenario family has a
``name`` (distinct; letters, digits, ``.``, ``_`` and ``-``: it names results and a
folder) and either a ``file`` (read here: a bad scenario file is reported where the
experiment names it, with the scenario's own error) or a ``domain`` for generated worlds
(``worlds.py``) with optional ``count`` (at least 1), ``world_seed`` (at least 0) and
``[scenario.world]`` table -- robot worlds, or with a ``problem`` worlds sampled on it --
and an optional ``order``.  ``order`` at the top level is every family's default
(``orders.py``: a mission without a ``start`` refuses every order but ``as-written``, since it
starts where the mission before it ended); ``[sweep]`` is ``axes_table.py``'s, and a family of
a problem file's one mission takes none (it has no scenario keys to override).  Paths are
relative to the experiment file and kept as absolute paths, so that workers elsewhere find
them.
"""

from __future__ import annotations

import os
import re
from dataclasses import fields
from pathlib import Path
from typing import Any

from ..authoring.declarations import read_authored
from ..authoring.scenario import problem_scenario, read_scenario
from ..authoring.toml_text import TomlText, decode
from ..errors import InputError, read_input_bytes
from ..agent.designs import Design, design
from .axes_table import AxesTable
from .orders import AS_WRITTEN
from .sampler_table import SamplerTable
from .spec import Experiment, ScenarioSource, SweepPoint, Training, WorldParams
from .trained import check_schedule
from .worlds import HAZARDS

_TOP = ("name", "seeds", "designs", "knowledge", "order", "sweep", "scenario", "training")
_TRAINING_KEYS = ("scenario", "schedule", "episodes", "seed")
TRAINED = "antifragile-trained"
_FILE_KEYS = ("name", "file", "domain", "order")
_WORLD_KEYS = ("name", "domain", "count", "world_seed", "world", "order")
_PROBLEM_KEYS = ("name", "domain", "problem", "order")
_SAMPLED_KEYS = ("name", "domain", "problem", "count", "world_seed", "world", "order")
_SCENARIO_KEYS = tuple(dict.fromkeys(_FILE_KEYS + _WORLD_KEYS + _PROBLEM_KEYS + _SAMPLED_KEYS))
_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]*$")
# (low, high) of each world parameter; high None: no upper bound
_INT_RANGES = {"width": (3, 40), "height": (3, 40), "oil": (0, None), "ice": (0, None), "sand": (0, None),
               "missions": (1, 100), "active_from": (1, None), "max_hazards": (1, None)}
_FLOAT_RANGES = {"blocked": (0.0, 0.6), "hazard_probability": (0.0, 1.0)}
# what the generator writes into a robot world: the domain must have it
_ROBOT_PREDICATES = ("at", "facing", "fine-pos", "free", "adj", "oil", "ice", "sand")


def read_experiment(path: str | Path) -> Experiment:
    return _ExperimentReader(Path(path)).read()


class _ExperimentReader:
    def __init__(self, path: Path):
        self.path = path
        self.text = decode(read_input_bytes(path, "experiment ", "an experiment file (TOML)"), path,
                           "an experiment")
        self.doc = TomlText(path, self.text)
        self.error = self.doc.error

    def read(self) -> Experiment:
        data = self.doc.loads()
        for k in data:
            if k not in _TOP:
                table = isinstance(data[k], (dict, list))
                raise self.error(f"unknown key '{k}' (known: {', '.join(_TOP)})",
                                 table=k if table else None, key=None if table else k, at_key=True)
        name = data.get("name", self.path.stem)
        if not isinstance(name, str) or not name.strip():
            raise self.error("'name' must be a non-empty string", key="name")
        seeds = self.seeds(data)
        designs = self.designs(data)
        self.axes = AxesTable(self.doc)
        self.orders_here = self.axes.orders(data.get("order", AS_WRITTEN), None, None)
        sweep = self.axes.sweep(data)
        scenarios = self.scenarios(data)
        self.sweepable(scenarios, sweep, data)
        knowledge = self.knowledge(data)
        training = self.training(data, scenarios, designs)
        return Experiment(self.path, name, scenarios, seeds, designs, self.text, knowledge, training, sweep)

    def training(self, data: dict, scenarios: tuple[ScenarioSource, ...],
                 designs: tuple[Design, ...]) -> Training | None:
        """``[training]``: the family trained on (not evaluated), the injection schedule
        (checked against that family's first world), episodes per world and the seed."""
        trained = any(d.trained for d in designs)
        if "training" not in data:
            if trained:
                raise self.error(f"the design '{TRAINED}' needs a [training] table (the family it trains on "
                                 "and the injection schedule: docs/training.md)", key="designs", item=TRAINED)
            return None
        t = data["training"]
        if not isinstance(t, dict):
            raise self.error("'training' must be a table ([training])", table="training")
        for k in t:
            if k not in _TRAINING_KEYS:
                raise self.error(f"unknown key '{k}' in [training] (known: {', '.join(_TRAINING_KEYS)})",
                                 "training", None, k, at_key=True)
        if not trained:
            raise self.error(f"[training] is for the design '{TRAINED}', which 'designs' does not name",
                             table="training")
        for k in ("scenario", "schedule"):
            if k not in t:
                raise self.error(f"[training] has no '{k}'", table="training")
        names = [s.name for s in scenarios]
        family = t["scenario"]
        if family not in names:
            raise self.error(f"[training] names no [[scenario]] of this file: {family!r} (they are: "
                             f"{', '.join(names)})", "training", None, "scenario")
        if len(names) == 1:
            raise self.error(f"'{family}' is the only [[scenario]]: it is played only to train, and "
                             "nothing would be left to evaluate on", "training", None, "scenario")
        for k, low in (("episodes", 1), ("seed", 0)):
            v = t.get(k, low)
            if not _int(v) or v < low:
                raise self.error(f"'{k}' must be an integer of at least {low}, not {v!r}", "training", None, k)
        value = t["schedule"]
        if not isinstance(value, str) or not value:
            raise self.error("'schedule' must be a file name", "training", None, "schedule")
        schedule = Path(_absolute(self.path.parent / value))
        if not schedule.is_file():
            raise self.error(f"schedule file '{value}' does not exist (relative to the experiment file)",
                             "training", None, "schedule")
        source = next(s for s in scenarios if s.name == family)
        try:
            check_schedule(source, schedule)
        except InputError as e:
            raise self.error(f"the training schedule is bad: {e}", "training", None, "schedule") from None
        return Training(family, schedule, t.get("episodes", 1), t.get("seed", 0))

    def knowledge(self, data: dict) -> str | None:
        """The experiment's knowledge store (a path relative to this file, or a URL), checked:
        an existing store must be one this afplan reads; a new one, creatable."""
        if "knowledge" not in data:
            return None
        value = data["knowledge"]
        if not isinstance(value, str) or not value.strip():
            raise self.error("'knowledge' must be a store: an SQLite file or a postgresql:// URL", key="knowledge")
        from ..store.base import is_url

        spec = value if is_url(value) else str((self.path.parent / value).absolute())
        if not is_url(spec) and not Path(spec).exists():
            if not Path(spec).parent.is_dir():
                raise self.error(f"knowledge store {value}: no directory {Path(spec).parent}", key="knowledge")
            return spec
        from ..store import open_store

        try:
            open_store(spec, create=False).close()
        except InputError as e:
            raise self.error(f"knowledge store: {e}", key="knowledge") from None
        return spec

    # ---- seeds and designs

    def seeds(self, data: dict) -> tuple[int, ...]:
        if "seeds" not in data:
            raise self.error("the experiment names no 'seeds' (a list such as [1, 2, 3], or "
                             "{ from = 1, count = 20 })")
        value = data["seeds"]
        if isinstance(value, dict):
            for k in value:
                if k not in ("from", "count"):
                    raise self.error(f"unknown key '{k}' in 'seeds' (known: from, count)", key="seeds", inner=k,
                                     at_key=True)
            start, count = value.get("from", 0), value.get("count")
            if not _int(start) or start < 0:
                raise self.error(f"'from' must be an integer of at least 0, not {start!r}",
                                 key="seeds", inner="from")
            if count is None:
                raise self.error("'seeds' needs a 'count' (seeds = { from = 1, count = 20 })", key="seeds")
            if not _int(count) or count < 1:
                raise self.error(f"'count' must be an integer of at least 1, not {count!r}",
                                 key="seeds", inner="count")
            return tuple(range(start, start + count))
        if not isinstance(value, list):
            raise self.error("'seeds' must be a list of integers or { from = ..., count = ... }", key="seeds")
        if not value:
            raise self.error("'seeds' is empty: give at least one seed", key="seeds")
        for i, s in enumerate(value):
            if not _int(s) or s < 0:
                raise self.error(f"a seed must be an integer of at least 0, not {s!r}", key="seeds", item=s)
            if s in value[:i]:
                raise self._twice("seeds", value, i, f"seed {s} is given twice")
        return tuple(value)

    def designs(self, data: dict) -> tuple[Design, ...]:
        if "designs" not in data:
            raise self.error("the experiment names no 'designs' (a list such as [\"plan-once\", \"antifragile\"])")
        value = data["designs"]
        if not isinstance(value, list) or not all(isinstance(d, str) for d in value):
            raise self.error("'designs' must be a list of design names", key="designs")
        if not value:
            raise self.error("'designs' is empty: name at least one design", key="designs")
        out = []
        for i, d in enumerate(value):
            try:
                out.append(design(d))
            except ValueError as e:
                raise self.error(str(e), key="designs", item=d) from None
            if d in value[:i]:
                raise self._twice("designs", value, i, f"design '{d}' is named twice")
        return tuple(out)

    def _twice(self, key: str, value: list, i: int, message: str) -> InputError:
        """An error at the second writing of ``value[i]`` in the array ``key``."""
        first = self.doc.loc_of(None, None, key, item=value[i])
        offset = self.doc.starts[first.line - 1] + first.col - 1
        later = self.doc.item_offset(offset + 1, value[i])
        return InputError(message, self.doc.loc_at(later) if later is not None else first)

    # ---- mission orders and sweeps

    def sweepable(self, scenarios: tuple[ScenarioSource, ...], sweep: tuple[SweepPoint, ...], data: dict) -> None:
        """A sweep overrides scenario keys: a problem file's family has no scenario to override."""
        if sweep == ((),):
            return
        for i, s in enumerate(scenarios):
            if s.problem is not None:
                raise self.error(f"[sweep] sets scenario keys, and '{s.name}' is a problem file's one-mission "
                                 "scenario, which has none: write a scenario file for it (file = ...)",
                                 "scenario", i, "problem")

    # ---- scenarios

    def scenarios(self, data: dict) -> tuple[ScenarioSource, ...]:
        tables = data.get("scenario")
        if tables is None:
            raise self.error("the experiment has no [[scenario]]")
        if not isinstance(tables, list) or not all(isinstance(t, dict) for t in tables):
            raise self.error("'scenario' must be written as [[scenario]] tables", table="scenario")
        if not tables:
            raise self.error("the experiment has no [[scenario]]", key="scenario")
        out, names = [], []
        for i, t in enumerate(tables):
            source = self.scenario(t, i)
            if source.name in names:
                raise self.error(f"scenario '{source.name}' is defined twice (scenario names must differ)",
                                 "scenario", i, "name")
            names.append(source.name)
            out.append(source)
        return tuple(out)

    def scenario(self, t: dict, i: int) -> ScenarioSource:
        for k in t:
            if k not in _SCENARIO_KEYS:
                raise self.error(f"unknown key '{k}' in [[scenario]] (known: {', '.join(_SCENARIO_KEYS)})",
                                 "scenario" if not isinstance(t[k], dict) else f"scenario.{k}", i,
                                 k if not isinstance(t[k], dict) else None, at_key=True)
        if "name" not in t:
            raise self.error(f"[[scenario]] number {i + 1} has no 'name'", "scenario", i)
        name = t["name"]
        if not isinstance(name, str) or not _NAME.match(name):
            raise self.error(f"a scenario 'name' must be a string of letters, digits, '.', '_' and '-' "
                             f"(it names results and a folder), not {name!r}", "scenario", i, "name")
        orders = self.axes.orders(t["order"], "scenario", i) if "order" in t else self.orders_here
        if "file" in t:
            for k in t:
                if k not in _FILE_KEYS:
                    raise self.error(f"'{k}' is for generated worlds, and this scenario names a 'file'",
                                     "scenario" if k != "world" else "scenario.world", i,
                                     k if k != "world" else None, at_key=True)
            return self.scenario_file(t, i, name, orders)
        if "domain" not in t:
            raise self.error(f"scenario '{name}' needs a 'file' (a scenario file) or a 'domain' "
                             "(with a 'problem' file, or generated robot worlds)", "scenario", i)
        domain = self.file_key(t, i, "domain", "domain")
        if "problem" in t and "world" not in t:
            return self.problem_file(t, i, name, domain, orders)
        if "problem" not in t:
            self.robot_domain(domain, i)
        count = t.get("count", 1)
        if not _int(count) or count < 1:
            raise self.error(f"'count' must be an integer of at least 1, not {count!r}", "scenario", i, "count")
        world_seed = t.get("world_seed", 0)
        if not _int(world_seed) or world_seed < 0:
            raise self.error(f"'world_seed' must be an integer of at least 0, not {world_seed!r}",
                             "scenario", i, "world_seed")
        if "problem" in t:  # sampled worlds of the user's own domain and problem
            world = self.sampled(t, i, domain, count, world_seed)
            return ScenarioSource(name, domain, world=world, count=count, world_seed=world_seed, orders=orders,
                                  missions=world.mission_count)
        world = self.world(t.get("world", {}), i)
        return ScenarioSource(name, domain, world=world, count=count, world_seed=world_seed, orders=orders,
                              missions=world.missions)

    def sampled(self, t: dict, i: int, domain: Path, count: int, world_seed: int):
        """``[scenario.world]`` of worlds sampled on the family's problem (``sampler_table.py``)."""
        problem = self.file_key(t, i, "problem", "problem")
        if not isinstance(t["world"], dict):
            raise self.error("'world' must be a table ([scenario.world])", "scenario", i, "world")
        return SamplerTable(self.doc, i, domain, problem, self.doc.loc_of("scenario", i, "problem")).read(
            t["world"], count, world_seed)

    def scenario_file(self, t: dict, i: int, name: str, orders: tuple[str, ...]) -> ScenarioSource:
        file = self.file_key(t, i, "file", "scenario")
        domain = self.file_key(t, i, "domain", "domain") if "domain" in t else None
        try:
            scenario = read_scenario(file, domain)
        except InputError as e:
            raise self.error(f"scenario file of '{name}' is bad: {e}", "scenario", i, "file") from None
        self.reorderable(scenario, orders, t, i)
        source = scenario.authored.source
        used = Path(_absolute(Path(source.name))) if source is not None else domain
        return ScenarioSource(name, used, file=file, orders=orders, missions=len(scenario.missions))

    def reorderable(self, scenario, orders: tuple[str, ...], t: dict, i: int) -> None:
        """A scenario whose missions another order plays must name every mission's start: one
        without starts where the mission before it ended, which the order changes."""
        moved = [o for o in orders if o != AS_WRITTEN]
        loose = [(k, x) for k, x in enumerate(scenario.missions, 1) if x.start is None]
        if not moved or not loose or len(scenario.missions) < 2:
            return
        k, x = loose[0]
        where = ("scenario", i, "order") if "order" in t else (None, None, "order")
        raise self.error(f"order '{moved[0]}' plays the missions of {Path(scenario.path).name} in another order, "
                         f"and its mission {k} '{x.name}' ({x.loc}) names no 'start': it starts where the mission "
                         "before it ended, which another order changes; give every mission a start (a waypoint "
                         "or facts), or play it as-written", *where, item=moved[0])

    def problem_file(self, t: dict, i: int, name: str, domain: Path, orders: tuple[str, ...]) -> ScenarioSource:
        """A problem file's one-mission scenario (``afplan run DOMAIN --problem PROBLEM``)."""
        for k in t:
            if k not in _PROBLEM_KEYS:
                raise self.error(f"'{k}' is for generated worlds: a 'problem' without a [scenario.world] "
                                 "is that problem's one mission", "scenario", i, k, at_key=True)
        problem = self.file_key(t, i, "problem", "problem")
        try:
            problem_scenario(read_authored(domain), problem)
        except InputError as e:
            raise self.error(f"scenario '{name}' is bad: {e}", "scenario", i, "problem") from None
        return ScenarioSource(name, domain, problem=problem, orders=orders)

    def file_key(self, t: dict, i: int, key: str, what: str) -> Path:
        value = t[key]
        if not isinstance(value, str) or not value:
            raise self.error(f"'{key}' must be a file name", "scenario", i, key)
        p = Path(_absolute(self.path.parent / value))
        if not p.is_file():
            raise self.error(f"{what} file '{value}' does not exist (relative to the experiment file)",
                             "scenario", i, key)
        return p

    def robot_domain(self, domain: Path, i: int) -> None:
        """Generated worlds are robot worlds: the domain must have what the generator writes."""
        try:
            authored = read_authored(domain)
        except InputError as e:
            raise self.error(f"the domain is bad: {e}", "scenario", i, "domain") from None
        predicates = {p.name for p in authored.domain.predicates}
        schemas = {h.name for h in authored.hazards}
        missing = [p for p in _ROBOT_PREDICATES if p not in predicates]
        missing += [h for h in HAZARDS.values() if h not in schemas]
        if missing:
            raise self.error("generated worlds are robot worlds: the domain lacks "
                             f"{', '.join(missing)} (domains/robot/domain.pddl has them)", "scenario", i, "domain")

    def world(self, table: Any, i: int) -> WorldParams:
        where = ("scenario.world", i)
        if not isinstance(table, dict):
            raise self.error("'world' must be a table ([scenario.world])", "scenario", i, "world")
        known = [f.name for f in fields(WorldParams)]
        for k in table:
            if k not in known:
                raise self.error(f"unknown key '{k}' in [scenario.world] (known: {', '.join(known)})",
                                 *where, k, at_key=True)
        values: dict[str, Any] = {}
        for k, v in table.items():
            if k in _INT_RANGES:
                low, high = _INT_RANGES[k]
                if k == "active_from":
                    high = table.get("missions", WorldParams.missions)
                    high = high if _int(high) else None
                if not _int(v) or v < low or (high is not None and v > high):
                    span = f"from {low} to {high}" if high is not None else f"of at least {low}"
                    raise self.error(f"'{k}' must be an integer {span}, not {v!r}", *where, k)
            else:
                low, high = _FLOAT_RANGES[k]
                if isinstance(v, bool) or not isinstance(v, (int, float)) or not low <= v <= high:
                    raise self.error(f"'{k}' must be a number from {low:g} to {high:g}, not {v!r}", *where, k)
                v = float(v)
            values[k] = v
        params = WorldParams(**values)
        free = params.width * params.height - round(params.blocked * params.width * params.height)
        if free < params.missions + 1:
            key = "missions" if "missions" in table else None
            raise self.error(f"{params.missions} missions need {params.missions + 1} free cells (a dock and a "
                             f"goal each); a {params.width}x{params.height} grid with blocked = {params.blocked:g} "
                             f"has {free}", *where, key)
        return params


def _int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _absolute(p: Path) -> str:
    return os.path.normpath(os.path.abspath(p))
