"""Experiment files: the complete example reads as documented, the shipped experiment
reads, and every bad file is refused with the file, line and column of the offending value."""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

from antifragile_pddl.agent import designs
from antifragile_pddl.authoring.policy import Duration, Mode, Recommendation, Strategy, Timing
from antifragile_pddl.errors import ExitCode, InputError
from antifragile_pddl.experiments.experiment_file import read_experiment
from antifragile_pddl.experiments.spec import WorldParams, jobs

ROOT = Path(__file__).resolve().parents[2]  # not from conftest: tests/experiments has its own

HERE = Path(__file__).resolve().parent
BAD = sorted((HERE / "bad").glob("*.toml"))
CASE = ROOT / "problems/robot/scenario.toml"
ROBOT = ROOT / "domains/robot/domain.pddl"


def write(tmp_path: Path, text: str, name: str = "experiment.toml") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def test_the_complete_example_reads_as_its_comments_say():
    e = read_experiment(HERE / "small.toml")
    assert e.name == "small" and e.seeds == (1, 2)
    assert [d.name for d in e.designs] == ["visible-only", "antifragile"]
    assert list(e.designs) == [designs.VISIBLE_ONLY, designs.ANTIFRAGILE]
    case, grid = e.scenarios
    assert case.name == "case-study" and case.file == CASE and case.domain == ROBOT and case.world is None
    assert grid.name == "grid-5x5" and grid.file is None and grid.domain == ROBOT
    assert (grid.count, grid.world_seed) == (2, 7)
    assert grid.world == WorldParams(width=5, height=5, blocked=0.15, oil=2, ice=0, sand=0, active_from=1,
                                     missions=3, hazard_probability=1.0)
    assert e.text == (HERE / "small.toml").read_text()
    ids = [j.id for j in jobs(e)]
    assert len(ids) == len(set(ids)) == 12  # "1 case study + 2 generated worlds ... = 12 episodes"
    assert ids[0] == "case-study/0/visible-only/1" and ids[-1] == "grid-5x5/1/antifragile/2"


def test_the_antifragility_experiment_reads_and_its_size_comment_is_true():
    path = ROOT / "experiments/antifragility.toml"
    e = read_experiment(path)
    names = [d.name for d in e.designs]
    assert names[:4] == ["plan-once", "visible-only", "all-visible", "antifragile"] and len(names) == 6
    assert [s.name for s in e.scenarios][0] == "case-study"
    n = len(jobs(e))
    assert f"= {n} episodes" in path.read_text()


def test_seeds_as_a_range_and_a_world_as_an_inline_table(tmp_path):
    p = write(tmp_path, f"""
seeds = {{ from = 3, count = 4 }}
designs = ["antifragile-later-current-resilient-direct"]
[[scenario]]
name = "g"
domain = "{ROBOT}"
world = {{ width = 4, height = 5, oil = 1, missions = 2 }}
""")
    e = read_experiment(p)
    assert e.name == "experiment" and e.seeds == (3, 4, 5, 6)
    (d,) = e.designs
    assert d.mechanisms == designs.ANTIFRAGILE.mechanisms and d.strategy is Strategy.DIRECT
    assert d.recommendation == Recommendation(Timing.LATER, Duration.CURRENT, Mode.RESILIENT)
    assert e.scenarios[0].world == WorldParams(width=4, height=5, oil=1, missions=2)
    assert e.scenarios[0].count == 1 and e.scenarios[0].world_seed == 0


def test_relative_paths_are_kept_absolute_so_workers_elsewhere_find_them(tmp_path, monkeypatch):
    (tmp_path / "sub").mkdir()
    relative = os.path.relpath(CASE, tmp_path / "sub")
    write(tmp_path / "sub", f'seeds = [0]\ndesigns = ["plan-once"]\n[[scenario]]\nname = "c"\nfile = "{relative}"\n')
    monkeypatch.chdir(tmp_path)
    e = read_experiment(Path("sub/experiment.toml"))
    assert e.scenarios[0].file == CASE and e.scenarios[0].file.is_absolute()
    assert e.scenarios[0].domain == ROBOT


@pytest.mark.parametrize("fixture", BAD, ids=lambda p: p.stem)
def test_bad_experiment_files_are_refused_with_their_location(fixture):
    expect = re.match(r"# expect: (\d+):(\d+): (.*)", fixture.read_text().splitlines()[0])
    assert expect, f"{fixture.name} needs an '# expect: LINE:COL: MESSAGE' first line"
    line, col, message = expect.groups()
    with pytest.raises(InputError) as e:
        read_experiment(fixture)
    assert e.value.exit_code == ExitCode.BAD_INPUT
    assert str(e.value).startswith(f"{fixture}:{line}:{col}: {message}"), str(e.value)


def test_a_bad_scenario_file_is_reported_where_the_experiment_names_it_with_its_own_error():
    with pytest.raises(InputError) as e:
        read_experiment(HERE / "bad/bad-scenario-file.toml")
    inner = ROOT / "tests/scenarios/bad/unknown-hazard.toml"
    assert f": {inner}:9:10: unknown hazard schema 'flood'" in str(e.value)


def test_an_unknown_design_lists_the_valid_forms():
    with pytest.raises(InputError) as e:
        read_experiment(HERE / "bad/unknown-design.toml")
    for form in ("plan-once", "visible-only", "all-visible", "antifragile-<when>-<duration>-<mode>[-<strategy>]",
                 "now | later", "current | all", "robust | resilient", "rejoin | leave-first | direct"):
        assert form in str(e.value)


def test_every_error_class_has_a_fixture():
    """The brief's list: unknown keys and designs, bad ranges, empty lists, duplicates, missing files."""
    stems = {p.stem for p in BAD}
    assert {"unknown-key", "unknown-design", "unknown-scenario-key", "unknown-world-key", "width-too-small",
            "blocked-out-of-range", "negative-count", "negative-spills", "empty-seeds", "empty-designs",
            "duplicate-scenario", "missing-scenario-file", "missing-domain", "bad-scenario-file"} <= stems


@pytest.mark.parametrize("raw, what", [(b"seeds = [1]\x00", "NUL"), (b"seeds = [1] # \xff\n", "UTF-8")])
def test_binary_and_badly_encoded_files_are_input_errors(tmp_path, raw, what):
    p = tmp_path / "x.toml"
    p.write_bytes(raw)
    with pytest.raises(InputError) as e:
        read_experiment(p)
    assert what in str(e.value) and "an experiment is a TOML text file" in str(e.value)


def test_a_missing_experiment_file_is_an_input_error(tmp_path):
    with pytest.raises(InputError) as e:
        read_experiment(tmp_path / "nothing.toml")
    assert "no such experiment file" in str(e.value)
