"""What the benchmarks in bench/ share; each bench/<name>.py is one benchmark.

A benchmark is run as a script (``.venv/bin/python bench/<name>.py``): Python puts the
script's directory, bench/, first on the module path, so ``toolkit`` is this package and
``antifragile_pddl`` the installed one; nothing edits the path.

- ``cli``: the shape of a benchmark (its options, ``--quick``, ``--results-dir``, ``--out``,
  ``--snapshot``, workers in fresh processes) and the run that measures, saves and reports;
- ``paths``: the repository, the results, the robot domain, the shared benchmarks, afplan;
- ``proc``: wall and CPU seconds of the process tree, peak memory, from /proc;
- ``stats``: summaries of samples, interleaved repetitions, ratios;
- ``workers``: a benchmark's own script in a fresh process, its result read back;
- ``machine``: what the results were measured on;
- ``results``: saving a benchmark's JSON, merging them into bench/results.json;
- ``report``: number formats and the tables printed;
- ``grids``: robot grids from the experiments' world generator;
- ``hazard_case``: the replan after a hazard that replan, crossover and grounding measure;
- ``internals``: the product's private parts a measurement reaches into, in one place;
- ``snapshot``: a benchmark on a copy of a commit's product;
- ``postgres``: the store tests' throw-away PostgreSQL server.
"""
