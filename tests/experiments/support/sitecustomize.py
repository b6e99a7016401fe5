"""On the PYTHONPATH of every process a batch test starts (``afplan batch``, its workers,
Dask's): the test hooks of ``afplan_test_hooks``."""

import afplan_test_hooks  # noqa: F401
