"""The ``afplan`` command: a click group whose commands live one per module.

Errors raised anywhere become ``file:line:col: message`` on stderr and an exit
code here, at the edge, and nowhere else.  Command modules keep heavy imports
(unified-planning, networkx, matplotlib) inside their functions, so that
``afplan --help`` answers at once.
"""

from __future__ import annotations

import os
import sys

import click

from .. import __version__
from ..errors import AfplanError, ExitCode


class AfplanGroup(click.Group):
    def invoke(self, ctx: click.Context):
        try:
            return super().invoke(ctx)
        except AfplanError as e:
            click.echo(str(e), err=True)
            ctx.exit(int(e.exit_code))
        except KeyboardInterrupt:
            click.echo("afplan: interrupted", err=True)
            ctx.exit(130)
        except BrokenPipeError:  # the reader went away (afplan ... | head): nothing left to say
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
            ctx.exit(141)
        except (click.exceptions.Exit, click.ClickException, click.Abort):
            raise
        except Exception as e:  # a bug of ours: say so, without a traceback unless asked
            if os.environ.get("AFPLAN_DEBUG"):
                raise
            click.echo(f"afplan: internal error: {type(e).__name__}: {e} "
                       "(set AFPLAN_DEBUG=1 for a traceback)", err=True)
            ctx.exit(int(ExitCode.PLANNER_FAILURE))


@click.group(cls=AfplanGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, "--version", prog_name="afplan")
def main() -> None:
    """afplan: antifragile planning agents authored in PDDL.

    Exit codes: 0 success, 1 goal not achieved or property violated,
    2 bad input or usage, 3 planner or internal failure.
    """


def _register() -> None:
    from . import check, classify, compile, plan, run

    for module in (check, compile, plan, run, classify):
        main.add_command(module.command)
    from .report import command as report; main.add_command(report)  # noqa: E702  (afplan report: one line)
    from .batch import command as batch; main.add_command(batch)  # noqa: E702  (afplan batch: one line)
    from .knowledge import command as knowledge; main.add_command(knowledge)  # noqa: E702  (afplan knowledge: one line)
    from .fleet import command as fleet; main.add_command(fleet)  # noqa: E702  (afplan fleet: one line)
    from .train import command as train; main.add_command(train)  # noqa: E702  (afplan train: one line)


_register()

if __name__ == "__main__":
    sys.exit(main())
