"""``afplan knowledge``: see what a knowledge store holds, export it, import it, forget some of it."""

from __future__ import annotations

import click

from .common import atomic_write, check_output_file, emit_json, json_option, note

STORE_HELP = "STORE is an SQLite file or a postgresql://USER:PASSWORD@HOST/DB URL."


def _before(ctx, param, value):
    if value is None:
        return None
    from ..store.base import parse_before

    try:
        return parse_before(value)
    except ValueError:
        raise click.BadParameter(f"{value!r} is neither YYYY-MM-DD nor an ISO 8601 time") from None


def _select_options(f):
    f = click.option("--world", metavar="W", help="Only world W ('' for the domain-wide facts).")(f)
    return click.option("--domain", metavar="D", help="Only domain D.")(f)


@click.group("knowledge")
def command() -> None:
    """What agents learned and kept (afplan run --knowledge STORE): show, export, import, forget.

    STORE is an SQLite file or a postgresql://USER:PASSWORD@HOST/DB URL. A fact belongs
    to a domain and a world; the world of 'class', 'avoid' and 'learned' facts is ''
    (domain-wide: they hold in every world of the domain).

    The examples read the store that 'afplan run domains/robot/domain.pddl
    --knowledge out/robot/knowledge.sqlite' writes.

    Examples:

    \b
        afplan knowledge show out/robot/knowledge.sqlite
        afplan knowledge export out/robot/knowledge.sqlite -o out/robot/knowledge.json
    """


@command.command("show")
@click.argument("store", metavar="STORE")
@_select_options
@click.option("--quarantined", is_flag=True,
              help="List the quarantined facts instead: rows that are not well-formed facts (described below).")
@json_option("One JSON object on stdout (described below).")
def show(store, domain, world, quarantined, as_json) -> None:
    """Counts per domain, world and kind, then the facts (kind, key, who learned each,
    in which run and mission, and when).

    \b
    --json prints {"store", "backend": "sqlite"|"postgresql", "format": "afplan-knowledge",
    "schema_version", "created_by", "total": number of facts,
    "counts": [{"domain", "world", "kind", "facts"}, ...],
    "facts": [{"id", "domain", "world", "kind", "key", "body", "mission", "agent", "run",
    "learned_at"}, ...]} (facts as afplan knowledge export writes them).

    A row of STORE that is not a well-formed fact (written by another program, or by a
    fleet mate that bypassed afplan) is quarantined: kept, never recalled, reported once.
    --quarantined lists those (--json: {"store", "quarantined": [{"id", "domain", "world",
    "kind", "key", "learned_at", "reason"}, ...]}); forget --quarantined removes them.
    """
    from ..store import open_store
    from ..store.exchange import fact_json

    if quarantined:
        _show_quarantined(store, domain, world, as_json)
        return
    with open_store(store, create=False) as s:
        summary = s.summary(domain, world)
        facts = s.facts(domain, world)
    if as_json:
        emit_json({**summary.to_json(), "facts": [fact_json(r) for r in facts]})
        return
    click.echo(_heading(summary, domain, world))
    groups: dict[tuple[str, str], list] = {}
    for r in facts:
        groups.setdefault((r.domain, r.fact.world), []).append(r)
    kind_w = max((len(r.fact.kind) for r in facts), default=0)
    key_w = min(max((len(r.fact.key) for r in facts), default=0), 40)
    id_w = max((len(str(r.id)) for r in facts), default=0)
    for (d, w), rs in groups.items():
        click.echo(f"\n{_place(d, w)}: {_n(len(rs), 'fact')} "
                   f"({', '.join(f'{c.facts} {c.kind}' for c in _by_kind(summary, d, w))})")
        for r in rs:
            f = r.fact
            when = r.learned_at[:19].replace("T", " ") + " UTC"
            click.echo(f"  #{r.id:<{id_w}}  {f.kind:<{kind_w}}  {_short(f.key):<{key_w}}  "
                       f"(agent {r.agent}, run {r.run}, mission {f.mission}, {when})")


def _show_quarantined(store, domain, world, as_json) -> None:
    from ..store import open_store

    with open_store(store, create=False) as s:
        bad = s.quarantined(domain, world)
        where = s.where
    if as_json:
        emit_json({"store": where, "quarantined": [q.to_json() for q in bad]})
        return
    click.echo(f"{where}: {_n(len(bad), 'quarantined fact')}")
    for q in bad:
        click.echo(f"  #{q.id}  {q.domain}, {'domain-wide' if q.world == '' else 'world ' + q.world}  "
                   f"{q.kind}  {_short(q.key, 40)}  ({q.learned_at}): {q.reason}")


def _heading(summary, domain, world) -> str:
    name = {"sqlite": "SQLite", "postgresql": "PostgreSQL"}.get(summary.backend, summary.backend)
    of = [x for x in (f"domain {domain}" if domain is not None else "",
                      ("domain-wide" if world == "" else f"world {world}") if world is not None else "") if x]
    return (f"{summary.store}: {name} knowledge store, schema version {summary.schema_version} "
            f"(created by {summary.created_by}): {_n(summary.total, 'fact')}" + (f" of {', '.join(of)}" if of else ""))


def _by_kind(summary, domain, world):
    from ..agent.memory import KINDS

    order = {k: i for i, k in enumerate(KINDS)}
    return sorted((c for c in summary.counts if c.domain == domain and c.world == world),
                  key=lambda c: (order.get(c.kind, len(order)), c.kind))


def _place(domain: str, world: str) -> str:
    return f"{domain}, domain-wide" if world == "" else f"{domain}, world {world}"


def _n(n: int, what: str) -> str:
    return f"{n} {what}{'s' * (n != 1)}"


def _short(key: str, width: int = 72) -> str:
    return key if len(key) <= width else key[:width - 3] + "..."


@command.command("export")
@click.argument("store", metavar="STORE")
@click.option("-o", "--output", metavar="FILE", type=click.Path(dir_okay=False),
              help="Write to FILE (default: stdout).")
@_select_options
@click.option("--hazards", "hazards", is_flag=True,
              help="Write the learned hazard schemas instead, as ;@ (:hazard ...) declarations to paste "
                   "into the domain file (described above).")
def export(store, output, domain, world, hazards) -> None:
    """Every fact of STORE (or of one domain or world) as JSON:
    {"format": "afplan-knowledge", "version": 1, "facts": [...]}, each fact with every
    column (id, domain, world, kind, key, body, mission, agent, run, learned_at).
    afplan knowledge import reads it back.

    With --hazards, the hazard schemas agents learned (afplan run --hazards learn
    --knowledge STORE: the 'learned' facts), the latest learned of each name, as a PDDL
    comment block of ;@ (:hazard ...) declarations: pasted into the domain file, they are
    its declared hazards (afplan check reads them). Give --domain when STORE holds learned
    hazards of several domains. Exit 2, writing nothing, when there is none.

    For example, after 'afplan run domains/robot/domain.pddl --hazards learn --knowledge
    out/robot/learned.sqlite':

    \b
        afplan knowledge export out/robot/learned.sqlite --hazards -o out/robot/learned.pddl
    """
    from ..store import open_store
    from ..store.exchange import export_text, hazards_text, well_formed

    check_output_file(output, "-o")
    with open_store(store, create=False) as s:
        facts = s.facts(domain, world)
        where = s.where
    kept = [r for r in facts if well_formed(r)]
    if len(kept) < len(facts):  # written by an older afplan or a program that bypassed it
        note(f"{where}: {_n(len(facts) - len(kept), 'fact')} not well formed left out of the export "
             f"(#{', #'.join(str(r.id) for r in facts if r not in kept)[:200]})")
    facts = kept
    text = hazards_text(facts, where) if hazards else export_text(facts)
    if output is None:
        click.echo(text, nl=False)
        return
    atomic_write(output, text, "-o")
    if hazards:
        n = text.count(";@ (:hazard ")
        note(f"exported {_n(n, 'learned hazard')} of {where} to {output}")
    else:
        note(f"exported {_n(len(facts), 'fact')} of {where} to {output}")


@command.command("import")
@click.argument("store", metavar="STORE")
@click.argument("file", type=click.Path(dir_okay=False))
def import_(store, file) -> None:
    """Add the facts of FILE (afplan knowledge export's JSON) to STORE, created if missing.

    Facts keep who learned them, in which run and when, and get new ids; those STORE knows
    already are skipped. All in one transaction: a bad FILE imports nothing."""
    from ..store import open_store
    from ..store.exchange import read_export

    facts = read_export(file)  # the whole file checked before the store is even opened
    with open_store(store, create=True) as s:
        new = s.add(facts)
        where = s.where
    click.echo(f"imported {_n(len(facts), 'fact')} from {file} into {where}: {new} new, "
               f"{len(facts) - new} already known")


@command.command("forget")
@click.argument("store", metavar="STORE")
@_select_options
@click.option("--before", metavar="YYYY-MM-DD|ISO", callback=_before,
              help="Only facts learned before then (a date: its midnight UTC; a time without zone: UTC).")
@click.option("--all", "everything", is_flag=True, help="Every fact of STORE.")
@click.option("--quarantined", is_flag=True,
              help="The quarantined facts (afplan knowledge show --quarantined), of --domain and --world if given.")
def forget(store, domain, world, before, everything, quarantined) -> None:
    """Delete facts from STORE: those of a domain, a world, learned before a time (the
    selectors combine: all must hold), the --quarantined ones, or --all of them."""
    from ..store import open_store

    if quarantined:
        if everything or before is not None:
            raise click.UsageError("--quarantined goes with --domain and --world only")
        with open_store(store, create=False) as s:
            n = s.forget_ids(q.id for q in s.quarantined(domain, world))
            click.echo(f"forgot {_n(n, 'quarantined fact')} in {s.where}")
        return
    selected = domain is not None or world is not None or before is not None
    if not selected and not everything:
        raise click.UsageError("say which facts to forget: --domain, --world, --before, or --all for every fact")
    if selected and everything:
        raise click.UsageError("--all forgets every fact: it does not go with --domain, --world or --before")
    with open_store(store, create=False) as s:
        n = s.forget(domain, world, before)
        where = s.where
    what = [x for x in (f"domain {domain}" if domain is not None else "",
                        ("domain-wide" if world == "" else f"world {world}") if world is not None else "",
                        f"learned before {_when(before)}" if before is not None else "") if x]
    if everything:
        click.echo(f"forgot all {_n(n, 'fact')} in {where}")
    else:
        click.echo(f"forgot {_n(n, 'fact')} ({', '.join(what)}) in {where}")


def _when(t) -> str:
    from datetime import timezone

    t = t.astimezone(timezone.utc)
    return t.strftime("%Y-%m-%d %H:%M:%S" + (".%f" if t.microsecond else "") + " UTC")
