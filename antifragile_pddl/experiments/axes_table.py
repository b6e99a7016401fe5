"""The axes an experiment file adds to scenarios x designs x seeds: mission orders and sweeps,
read with every error at ``file:line:col`` (``experiment_file.py`` reads the rest).

``order`` (top level, and per ``[[scenario]]``, which overrides it): one of ``orders.ORDERS``
or a list of them, an axis crossed with the designs and seeds.  ``[sweep]``: scenario keys
(``variants.SWEEPABLE``) with lists of values, every combination played (the first key
outermost)::

    [sweep]
    hazard_probability = [0.25, 0.5, 1.0]
    max_hazards = [4, 12]

or points listed one by one::

    [[sweep.point]]
    hazard_probability = 0.25
    [[sweep.point]]
    hazard_probability = 1.0
    cost_tolerance = 0.5
"""

from __future__ import annotations

import re
from typing import Any

from ..authoring.toml_text import TomlText
from ..errors import InputError, Loc
from .orders import ORDERS
from .spec import SweepPoint
from .variants import SWEEPABLE


class AxesTable:
    def __init__(self, doc: TomlText):
        self.doc = doc

    def orders(self, value: Any, table: str | None, i: int | None) -> tuple[str, ...]:
        """``order``: one of ``orders.ORDERS``, or a non-empty list of distinct ones (an axis)."""
        values = value if isinstance(value, list) else [value]
        if not values:
            raise self.doc.error("'order' is empty: give at least one order", table, i, "order")
        for k, o in enumerate(values):
            if not isinstance(o, str) or o not in ORDERS:
                raise self.doc.error(f"'order' must be one of {' | '.join(ORDERS)}, or a list of them, not {o!r}",
                                 table, i, "order", item=o if isinstance(o, str) else None)
            if o in values[:k]:
                raise self.doc.error(f"order '{o}' is given twice", table, i, "order")
        return tuple(values)

    def sweep(self, data: dict) -> tuple[SweepPoint, ...]:
        """``[sweep]``: lists of values, crossed (every combination, the first key outermost),
        or ``[[sweep.point]]`` tables, listed; ``((),)`` without one."""
        if "sweep" not in data:
            return ((),)
        table = data["sweep"]
        if not isinstance(table, dict):
            raise self.doc.error("'sweep' must be a table ([sweep])", table="sweep")
        if "point" in table:
            others = [k for k in table if k != "point"]
            if others:
                raise self.doc.error(f"[sweep] lists points ([[sweep.point]]) or crosses values ({others[0]} = [...]), "
                                 "not both", "sweep", None, others[0], at_key=True)
            return self.sweep_points(table["point"])
        if not table:
            raise self.doc.error("[sweep] is empty: give a scenario key and its values, such as "
                             "hazard_probability = [0.25, 0.5, 1.0]", table="sweep")
        axes = []
        for key, values in table.items():
            self.sweep_key(key, "sweep", None)
            if not isinstance(values, list) or not values:
                raise self.doc.error(f"'{key}' in [sweep] must be a non-empty list of values (crossed with the other "
                                 "keys'), or write [[sweep.point]] tables", "sweep", None, key)
            for k, v in enumerate(values):
                self.sweep_value(key, v, lambda m, item=v: self.doc.error(m, "sweep", None, key, item=item))
                if v in values[:k]:
                    raise self.doc.error(f"{key} = {v!r} is given twice", "sweep", None, key)
            axes.append([(key, _normal(key, v)) for v in values])
        points: list[SweepPoint] = [()]
        for axis in axes:
            points = [(*p, kv) for p in points for kv in axis]
        return tuple(points)

    def sweep_points(self, points: Any) -> tuple[SweepPoint, ...]:
        if not isinstance(points, list) or not points or not all(isinstance(p, dict) for p in points):
            raise self.doc.error("'point' must be written as [[sweep.point]] tables, at least one", table="sweep")
        out: list[SweepPoint] = []
        for n, p in enumerate(points):
            if not p:
                raise InputError("a [[sweep.point]] sets no key", self._point_loc(n, None))
            for key, v in p.items():
                self.sweep_key(key, "sweep.point", n)
                self.sweep_value(key, v, lambda m, n=n, key=key: InputError(m, self._point_loc(n, key)))
            point = tuple((k, _normal(k, v)) for k, v in p.items())
            if point in out:
                raise InputError("this [[sweep.point]] is given twice", self._point_loc(n, None))
            out.append(point)
        return tuple(out)

    def sweep_key(self, key: str, table: str, n: int | None) -> None:
        if key not in SWEEPABLE:
            err = (InputError(f"unknown sweep key '{key}' (a scenario key: {', '.join(SWEEPABLE)})",
                              self._point_loc(n, key, at_key=True)) if n is not None
                   else self.doc.error(f"unknown sweep key '{key}' (a scenario key: {', '.join(SWEEPABLE)})",
                                   table, None, key, at_key=True))
            raise err

    def sweep_value(self, key: str, v: Any, error) -> None:
        _, low, high, integer = SWEEPABLE[key]
        ok = _int(v) if integer else isinstance(v, (int, float)) and not isinstance(v, bool)
        if not ok or not low <= v <= high:
            kind = "an integer" if integer else "a number"
            span = f"from {low:g} to {high:g}" if high != float("inf") else f"of at least {low:g}"
            raise error(f"'{key}' must be {kind} {span}, not {v!r}")

    def _point_loc(self, n: int, key: str | None, at_key: bool = False):
        """Where the ``n``-th ``[[sweep.point]]`` (its ``key``) is written."""
        count, header = -1, None
        for i, ln in enumerate(self.doc.lines):
            if re.match(r"^\s*\[\[\s*sweep\s*\.\s*point\s*\]\]", ln):
                count += 1
                if count == n:
                    header = i
            elif header is not None and re.match(r"^\s*\[", ln):
                break
            elif header is not None and key is not None and re.match(rf"\s*{re.escape(key)}\s*=", ln):
                col = ln.index(key) + 1 if at_key else re.match(rf"\s*{re.escape(key)}\s*=\s*", ln).end() + 1
                return Loc(str(self.doc.path), i + 1, col)
        if header is None:
            return self.doc.loc_of("sweep", None, "point")
        return Loc(str(self.doc.path), header + 1, 1)


def _normal(key: str, v: Any) -> Any:
    """A swept value as the scenario reads it: a float for a number key (1 is 1.0)."""
    return v if SWEEPABLE[key][3] else float(v)


def _int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)
