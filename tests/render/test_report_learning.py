"""learning-and-training.png: written only for results with a learning design, one row of
panels per family; its numbers are the table's (the same intervals over seeds)."""

from __future__ import annotations

import pytest

from antifragile_pddl.render import batch_report as rp

from test_report_memory import _assert_png, _records, _write

# Per world, design and seed: missions "T1" (achieved, 1 surprise) or "F0" (failed, none).
LEARNING = {
    (0, "antifragile"): {1: "T1 T0", 2: "T1 T0", 3: "T0 T0"},
    (0, "antifragile-learning"): {1: "T2 F1", 2: "T1 T1", 3: "F2 T0"},
    (0, "antifragile-trained"): {1: "T1 T0", 2: "T1 T1", 3: "T1 T0"},
}


@pytest.mark.parametrize("designs, written", [(["antifragile", "antifragile-learning", "antifragile-trained"], True),
                                              (["antifragile-trained"], True),
                                              (["antifragile"], False)])
def test_the_figure_is_written_for_learning_designs(tmp_path, designs, written):
    table = {k: v for k, v in LEARNING.items() if k[1] in designs}
    results = rp.read_results(_write(tmp_path / "batch", _records({"unseen": table, "other": table})))
    _, files = rp.report_files(results)
    assert (rp.LEARNING_AND_TRAINING in files) is written
    if written:
        path = tmp_path / rp.LEARNING_AND_TRAINING
        path.write_bytes(files[rp.LEARNING_AND_TRAINING])
        width, height = _assert_png(path, min_size=(1200, 300))
        assert width > height  # four measures side by side, a row per family


def test_its_numbers_are_the_tables(tmp_path):
    """The surprise-free rate the figure draws for the learner: per seed of the one world,
    missions achieved with no surprise -- 0/2, 0/2, 1/2 -- so a mean of 1/6, as the table says."""
    results = rp.read_results(_write(tmp_path / "batch", _records({"unseen": LEARNING})))
    row = rp.summary(results).set_index("design").loc["antifragile-learning"]
    assert row["surprise_free_rate"] == pytest.approx(1 / 6)
    assert row["success_rate"] == pytest.approx(4 / 6)
    ms = results.missions
    drawn = rp.interval_columns(ms[ms["family"] == "unseen"], ["design"], {"surprise_free": "value"})
    drawn = drawn.set_index("design").loc["antifragile-learning"]
    assert (drawn["value"], drawn["value_low"], drawn["value_high"]) == pytest.approx(
        (row["surprise_free_rate"], row["surprise_free_rate_ci_low"], row["surprise_free_rate_ci_high"]))
