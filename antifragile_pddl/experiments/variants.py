"""The scenario an episode plays: its family's scenario, its missions in the episode's order,
the episode's sweep point's keys overridden.

An episode whose missions are played as written and that sweeps nothing plays its
family's scenario (``worlds.scenario_path``).  Any other plays a variant, written beside
the generated worlds as ``DIR/worlds/<family>/<stem>.<order>.<key>=<value>,....toml``
(``<stem>`` the scenario's: ``world-7``, or ``scenario`` for a scenario file; ``<order>``
``reversed``, or ``shuffled-seed-<seed>`` and ``latin-seed-<seed>``, whose order changes
with the seed; only the parts that apply), so that the record's ``replay`` plays that
file.  A variant is its scenario, as read by tomllib and written back:

- the ``[[mission]]`` tables in the episode's order, each with its ``name`` (a mission
  without one is named ``mission <k>`` as written, as the scenario reader would name it);
  every mission names a ``start`` -- the experiment reader refuses to reorder a scenario
  whose missions do not, since a mission without one starts where the one before it
  ended, which another order changes;
- ``[[hazard]] active_from`` unchanged: a position in the game ("hazards strike from the
  second mission played"), not a mission;
- the swept keys set (``SWEEPABLE``: which table each belongs to);
- ``problem`` and ``domain`` as absolute paths (the variant lives elsewhere); comments gone.

Variants are written only when missing or different, through a temporary file.
"""

from __future__ import annotations

import json
import os
import re
import tomllib
from pathlib import Path
from typing import Any

from .orders import tag
from .spec import Job, sweep_value
from .world_sampler import write_if_changed

# A scenario key a sweep may set: the table it belongs to and what values it takes
# (low, high, integer?) -- the scenario reader's own ranges
SWEEPABLE: dict[str, tuple[str, float, float, bool]] = {
    "hazard_probability": ("environment", 0.0, 1.0, False),
    "max_hazards": ("agent", 1, float("inf"), True),
    "cost_tolerance": ("agent", 0.0, float("inf"), False),
}
_BARE = re.compile(r"^[A-Za-z0-9_-]+$")


def scenario_of(job: Job, worlds_dir: Path, write: bool = True) -> Path:
    """The scenario file ``job`` plays (written, with ``write``, when it is a variant)."""
    from .worlds import scenario_path

    base = Path(scenario_path(job.source, job.world, worlds_dir, write))
    if not is_variant(job):
        return base
    parts = [base.stem]
    if job.reordered:
        parts.append(tag(job.order, job.seed))
    if job.sweep:
        parts.append(",".join(f"{k}={sweep_value(v)}" for k, v in job.sweep))
    where = Path(worlds_dir) / job.family / (".".join(parts) + ".toml")
    if write:
        where.parent.mkdir(parents=True, exist_ok=True)
        write_if_changed(where, variant_text(job, base))
    return where


def is_variant(job: Job) -> bool:
    return job.reordered or bool(job.sweep)


def variant_text(job: Job, base: Path) -> str:
    data = tomllib.loads(base.read_text(encoding="utf-8"))
    missions = data.get("mission", [])
    named = [m if "name" in m else {"name": f"mission {i + 1}", **m} for i, m in enumerate(missions)]
    data["mission"] = [named[i] for i in job.mission_order]
    for key, value in job.sweep:
        data.setdefault(SWEEPABLE[key][0], {})[key] = value
    for key in ("problem", "domain"):
        if isinstance(data.get(key), str):
            data[key] = os.path.normpath(os.path.join(base.parent.absolute(), data[key]))
    order = ", ".join(str(i + 1) for i in job.mission_order)
    head = [f"# {base.name} as episode {job.id} plays it (afplan batch: experiments/variants.py):",
            f"#   its missions played in the order {order} of {base.name} (order {job.order!r})"]
    head += [f"#   {k} = {sweep_value(v)}" for k, v in job.sweep]
    return "\n".join(head) + "\n" + dump_toml(data)


# ---------------------------------------------------------------- writing TOML


def dump_toml(data: dict[str, Any]) -> str:
    """A table of tomllib's as TOML text: its plain keys first, then each table (``[name]``)
    and array of tables (``[[name]]``); deeper tables inline.  What tomllib reads back is
    ``data``."""
    out = [f"{_key(k)} = {_value(v)}" for k, v in data.items() if not _is_table(v) and not _is_tables(v)]
    for k, v in data.items():
        if _is_table(v):
            out += ["", f"[{_key(k)}]", *(f"{_key(a)} = {_value(b)}" for a, b in v.items())]
        elif _is_tables(v):
            for t in v:
                out += ["", f"[[{_key(k)}]]", *(f"{_key(a)} = {_value(b)}" for a, b in t.items())]
    return "\n".join(out) + "\n"


def _is_table(v: Any) -> bool:
    return isinstance(v, dict)


def _is_tables(v: Any) -> bool:
    return isinstance(v, list) and bool(v) and all(isinstance(t, dict) for t in v)


def _key(k: str) -> str:
    return k if _BARE.match(k) else _string(k)


def _value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return _string(v)
    if isinstance(v, list):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{_key(a)} = {_value(b)}" for a, b in v.items()) + " }" if v else "{}"
    raise ValueError(f"a scenario value TOML cannot be written back by afplan: {v!r}")


def _string(s: str) -> str:
    """A TOML basic string: JSON's escapes are TOML's, but for DEL, which TOML escapes."""
    return json.dumps(s, ensure_ascii=False).replace("\x7f", "\\u007f")
