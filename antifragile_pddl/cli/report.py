"""``afplan report``: a batch's results as a table (CSV and on stdout) and plots (PNG)."""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

import click

from ..errors import InputError, Loc
from .common import check_output_dir, note


@click.command("report")
@click.argument("results_dir", metavar="DIR", type=click.Path())
@click.option("-o", "--output", "out", required=True, type=click.Path(),
              help="Write the report into this directory (created if missing; the report's files in it "
                   "are replaced, nothing else).")
@click.option("--reference", metavar="DESIGN", default=None,
              help="The design every other is compared with in the paired table (default: antifragile, "
                   "else the first design of the table).")
def command(results_dir, out, reference) -> None:
    """Report on a batch's results DIR (what afplan batch -o DIR wrote).  The world is the
    unit: every interval is a 95% percentile bootstrap over the family's worlds (a one-world
    family: over its seeds, said so), a rate at 0% or 100% the exact binomial interval
    over its missions.

    First the paired table (OUT/paired.csv): per family, each design against the
    reference (--reference) on the same world, seed and mission -- the difference in
    success rate, in relative cost (executed cost / the mission's hazard-free optimum, a
    mission not achieved at 10x) with the shares of pairs better, worse and tied, the
    rank-biserial effect size and a Wilcoxon test over worlds, and in executed cost on
    the missions both achieved.  Then per design and family (OUT/summary.csv): success
    rate, relative cost and the cost of the missions achieved, hazards, replans,
    planning time, empowering and unlocked actions, the support cost carried, and
    surprises (hazards at a source the agent did not know of) with the rate of missions
    achieved with no surprise.  A fleet-N design's missions are its agents' missions:
    its means are per agent-mission (column agents: N).

    Writes performance-profile.png (the share of runs, and of missions, within tau times
    the hazard-free optimum, per design), learning-curve.png (success
    rate, executed cost and hazards met against the mission index: does mission k go
    better once hazards have been met?), planning-time.png and support-cost.png, and,
    when the results have an antifragile-memory or fleet-N design, memory-and-fleet.png
    (surprises and success episode after episode with memory; surprises and the
    surprise-free rate against fleet size), and, with an antifragile-learning or
    antifragile-trained design, learning-and-training.png (success, surprise-free rate,
    surprises and cost per design); prints the table and lists the files
    written.  Failed episodes are counted and left out of the means; a torn last line
    of episodes.jsonl (a batch killed while writing) is ignored.

    Example:

        afplan report out/antifragility -o out/antifragility/report
    """
    from ..render.batch_report import OPTIONAL_FILES, read_results, report_files
    from ..render.comparison import PAIRED, comparison_files, reference_design

    check_output_dir(out, "-o")
    results = read_results(results_dir)
    reference = reference_design(results, reference)
    if results.torn:
        note(f"{Path(results_dir) / 'episodes.jsonl'}: ignored a torn last line (a batch stopped while writing it)")
    if results.duplicates:
        note(f"{results.duplicates} episode record(s) repeated an earlier one: the first of each is reported")
    failed = int((results.episodes["status"] == "failed").sum())
    if failed:
        note(f"{failed} of {len(results.episodes)} episodes failed: counted, and left out of the means")
    text, files = report_files(results)
    paired, more = comparison_files(results, reference)
    files = {**more, **files}
    _publish(Path(out), files)
    click.echo("\n\n".join(t for t in (paired, text) if t))
    if reference is None:
        note("one design: no paired table")
    for name in files:
        note(f"wrote {Path(out) / name}")
    for name in (PAIRED, *OPTIONAL_FILES):  # an earlier report's file these results do not have: it would mislead
        stale = Path(out) / name
        if name not in files and stale.is_file():
            try:
                stale.unlink()
                note(f"removed {stale}: an earlier report's (these results have no design it is about)")
            except OSError as e:
                note(f"could not remove {stale}, an earlier report's: {e.strerror or e}")


def _publish(out: Path, files: dict[str, bytes]) -> None:
    """Write ``files`` into ``out`` all or none: into a directory beside (or inside) it first,
    then moved.  A new ``out`` (and its missing parents) is removed again on failure."""
    created: list[Path] = []
    staging: Path | None = None
    try:
        if out.is_dir():
            staging = Path(tempfile.mkdtemp(prefix=".afplan-report-", dir=out))
            _write(staging, files)
            for name in files:
                os.replace(staging / name, out / name)
            staging.rmdir()
            return
        p = out.absolute().parent
        while not p.exists():
            created.append(p)
            p = p.parent
        out.absolute().parent.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.absolute().parent))
        _write(staging, files)
        os.rename(staging, out)
    except OSError as e:
        _undo(staging, created)
        raise InputError(f"-o: cannot write the report: {e.strerror or e}", Loc(str(out))) from None
    except BaseException:
        _undo(staging, created)
        raise


def _write(directory: Path, files: dict[str, bytes]) -> None:
    for name, data in files.items():
        with open(directory / name, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())


def _undo(staging: Path | None, created: list[Path]) -> None:
    if staging is not None and staging.exists():
        shutil.rmtree(staging, ignore_errors=True)
    for d in created:  # deepest first; one somebody else put a file in stays
        try:
            d.rmdir()
        except OSError:
            break
