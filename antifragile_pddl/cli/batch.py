"""``afplan batch``: run an experiment's episodes (scenarios x seeds x designs) into a results directory."""

from __future__ import annotations

from pathlib import Path

import click

from .common import cache_option, check_output_dir, note, use_translation_cache


class _Command(click.Command):
    def format_epilog(self, ctx, formatter) -> None:
        """The designs an experiment may name (the registry is imported only for --help)."""
        from ..agent.designs import REGISTRY

        formatter.write_paragraph()
        formatter.write_text("Designs (the experiment's designs = [...]):")
        with formatter.indentation():
            formatter.write_dl(REGISTRY.forms())


@click.command("batch", cls=_Command)
@click.argument("experiment", type=click.Path(dir_okay=False))
@click.option("-o", "--output", "out_dir", required=True, metavar="DIR", type=click.Path(file_okay=False),
              help="The results directory: experiment.toml, meta.json, episodes.jsonl.")
@click.option("--workers", type=click.IntRange(min=1),
              help="Local worker processes, one episode each at a time (default: the cores this process may use).")
@click.option("--scheduler", metavar="tcp://HOST:PORT",
              help="Run on the Dask distributed cluster whose scheduler is there (pip install "
                   "'antifragile-pddl[dask]'); the workers must see the same files at the same paths.")
@click.option("--resume", is_flag=True,
              help="Run only the episodes DIR has not recorded (after a kill or Ctrl-C).")
@click.option("--limit", type=click.IntRange(min=1),
              help="Only the first N episodes of the experiment (a quick look before the real run).")
@click.option("--traces", is_flag=True,
              help="Also write each episode's trace (what afplan run --trace writes) into DIR/traces/, "
                   "named by its record's 'traces'.")
@cache_option("Translate afresh in every worker of this machine: no Fast Downward translation read "
              "from or written to the translation cache ($AFPLAN_CACHE/translations, by default "
              "~/.cache/afplan/translations; a Dask cluster's workers use their own). The cache only saves time: "
              "an episode plays the same with or without it.")
def command(experiment, out_dir, workers, scheduler, resume, limit, traces, no_cache) -> None:
    """Run the episodes of EXPERIMENT (a TOML file) into DIR; exit 0 when every one is ok,
    1 when some failed (each failure is recorded with its error).

    Each finished episode is a line of DIR/episodes.jsonl at once, so a batch killed or
    stopped with Ctrl-C loses only the episodes it was playing: run it again with --resume.
    Its 'replay' is the afplan run command that plays the same game (null, with a
    'replay_note' saying why, for the designs that are not one afplan run).

    Example:

    \b
        afplan batch experiments/antifragility.toml -o out/antifragility --limit 12

    (its first 12 episodes, a quick look; without --limit, all 1116 take about 6 minutes
    on 2 cores)
    """
    import time

    from ..experiments import runner
    from ..experiments.experiment_file import read_experiment
    from ..experiments.results_dir import check_results_dir, open_results
    from ..experiments.spec import jobs as jobs_of

    if workers is not None and scheduler is not None:
        raise click.UsageError("--workers and --scheduler exclude each other (the cluster has its own workers)")
    exp = read_experiment(experiment)
    selected = jobs_of(exp)[:limit] if limit else jobs_of(exp)
    check_output_dir(out_dir, "-o")
    check_results_dir(out_dir, exp.text, resume)  # refused: exit 2, nothing written
    use_translation_cache(no_cache)  # before any worker starts: they inherit it
    client = runner.connect(scheduler) if scheduler else None
    try:
        where = {"scheduler": scheduler} if scheduler else {"workers": workers or runner.cores()}
        for message in runner.cluster_notes(client) if client is not None else ():
            note(message)
        with open_results(out_dir, exp.text, resume, {"jobs": len(selected), **where}) as results:
            if exp.knowledge is not None:  # what the memory and fleet episodes start from
                from ..experiments.experiment_store import take_snapshot

                take_snapshot(exp.knowledge, out_dir)
            if exp.training is not None and any(j.design.trained for j in selected):
                from ..experiments.trained import run_training  # what antifragile-trained starts from

                run_training(exp, out_dir, note)
            done = results.recorded()
            todo = [j for j in selected if j.id not in done]
            if resume and done:
                note(f"{len(selected) - len(todo)} of {len(selected)} episodes recorded already; running "
                     f"the other {len(todo)}")
                untraced = sum(not results.records[j.id].get("traces") for j in selected if j.id in done)
                if traces and untraced:
                    note(f"--traces: {untraced} of the episodes recorded already have no trace (recorded "
                         "without --traces); their records' replay commands play them again")
            if todo:
                n = min(workers or runner.cores(), len(todo))
                on = (f"the Dask cluster at {scheduler}" if client is not None
                      else f"{n} local worker process{'es' * (n != 1)}")
                note(f"{len(todo)} episodes on {on}")
            progress = runner.Progress(len(todo))
            start = time.perf_counter()
            try:
                tally = runner.run_jobs(todo, out_dir, results.append, workers=workers, scheduler=client,
                                        progress=progress, traces=traces)
            except BaseException as e:
                _finish_anyway(results, interrupted=True, **_counts(results, selected))
                if not isinstance(e, KeyboardInterrupt):
                    raise
                note(f"interrupted after {time.perf_counter() - start:.1f} s: {_summary(results, selected)}; "
                     "run the same command with --resume to play the rest")
                raise
            results.finish(interrupted=False, seconds=round(tally.seconds, 3), **_counts(results, selected))
            click.echo(f"afplan batch: {tally.ok} ok, {tally.failed} failed in {tally.seconds:.1f} s "
                       f"({tally.rate:.2f} episodes/s); {_summary(results, selected)} "
                       f"in {Path(out_dir) / 'episodes.jsonl'}")
            if any(results.records[j.id]["status"] != "ok" for j in selected if j.id in results.records):
                raise SystemExit(1)
    finally:
        if client is not None:
            client.close()


def _finish_anyway(results, **run) -> None:
    """The end of an interrupted or failed run into meta.json if it can be: a results
    directory that cannot take it (removed, full) must not hide why the run ended."""
    from ..errors import AfplanError

    try:
        results.finish(**run)
    except (AfplanError, OSError):
        pass  # meta.json keeps this run unended, as after a kill


def _counts(results, selected) -> dict:
    records = [results.records[j.id] for j in selected if j.id in results.records]
    failed = sum(r["status"] != "ok" for r in records)
    return {"ok": len(records) - failed, "failed": failed}


def _summary(results, selected) -> str:
    c = _counts(results, selected)
    return f"{c['ok'] + c['failed']} of {len(selected)} episodes recorded ({c['failed']} failed)"
