"""Test stand-in: scenario files only."""
from pathlib import Path


def scenario_path(source, world, out_dir):
    if source.file is None:
        raise NotImplementedError("generated worlds: worlds.py has not landed")
    return Path(source.file)
