"""The throw-away PostgreSQL server the store tests start, for the store and fleet benchmarks.

It lives in tests/store/pg_server.py (a plain module, no pytest in it), which is not an
installed package: it is loaded from its file, once, under its own name.
"""

from __future__ import annotations

import importlib.util
import sys

from .paths import ROOT

PG_SERVER = ROOT / "tests" / "store" / "pg_server.py"


def pg_server():
    """The module tests/store/pg_server.py (``postgres_server()``, ``Unavailable``)."""
    name = "afplan_tests_pg_server"
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(name, PG_SERVER)
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module  # before it runs: its dataclasses look their module up
        spec.loader.exec_module(module)
    return sys.modules[name]
