"""Test stand-in: name, seeds, designs (names of Design), [[scenario]] name/domain/file."""
import tomllib
from pathlib import Path

from antifragile_pddl.agent.design import Design
from antifragile_pddl.errors import InputError, Loc
from antifragile_pddl.experiments.spec import DesignSpec, Experiment, ScenarioSource


def read_experiment(path):
    p = Path(path)
    try:
        text = p.read_text()
        data = tomllib.loads(text)
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise InputError(str(e), Loc(str(p), 1, 1)) from None
    try:
        designs = tuple(DesignSpec(d, Design(d)) for d in data["designs"])
    except ValueError as e:
        raise InputError(f"unknown design: {e}", Loc(str(p), 1, 1)) from None
    sources = []
    for s in data["scenario"]:
        f = p.parent / s["file"]
        if not f.is_file():
            raise InputError(f"no such scenario file: {f}", Loc(str(p), 1, 1))
        sources.append(ScenarioSource(s["name"], p.parent / s["domain"], file=f))
    return Experiment(p, data.get("name", p.stem), tuple(sources), tuple(data["seeds"]), designs, text)
