"""Learned hazards kept in the knowledge store (``learned`` facts): ``afplan run --hazards learn
--knowledge STORE`` writes the schemas it learns, a later run starts with them as prior
schemas, and ``afplan knowledge export --hazards`` writes them as declarations a domain file
takes.  Real SQLite files, real Fast Downward, the warehouse's one-mission scenario (two short
runs) so that the case study's 17 s are not paid twice."""

from __future__ import annotations

import json
import re
from dataclasses import replace
from pathlib import Path

import pytest
from click.testing import CliRunner

from antifragile_pddl.agent import designs
from antifragile_pddl.agent.game import load, options_for, run_game
from antifragile_pddl.agent.knowledge import Knowledge
from antifragile_pddl.agent.learner import HazardModel, Transition
from antifragile_pddl.agent.memory import DOMAIN_WIDE, KINDS, Fact, Session, facts_of, learned_key, with_facts
from antifragile_pddl.agent.trace import atom_of
from antifragile_pddl.authoring.declarations import read_authored, read_hazards
from antifragile_pddl.authoring.declarations_writer import write_hazards
from antifragile_pddl.cli.main import main
from antifragile_pddl.pddl.semantics import State
from antifragile_pddl.planning.plans import Step
from antifragile_pddl.planning.solve import PlanRequest
from antifragile_pddl.render.account import lines
from antifragile_pddl.store import open_store
from antifragile_pddl.store.exchange import export_text, facts_of_export

ROOT = Path(__file__).resolve().parents[2]
WAREHOUSE = ROOT / "domains/warehouse/domain.pddl"
ROBOT = ROOT / "domains/robot/domain.pddl"
REQUEST = PlanRequest(config="optimal")

# a declaration that no longer fits the domain: a predicate it does not declare
LAVA = Fact("learned", "sha256:00000000000000aa", {
    "name": "lava-move", "class": "lava", "bound": "sound", "strikes": 1,
    "declaration": ";@ (:hazard lava-move\n;@   :parameters (?from ?to - place)\n;@   :triggers ((move ?from ?to))\n"
                   ";@   :source (and (at ?from) (lava ?from))\n;@   :effect (and (not (at ?from)))\n;@   :class lava)\n"},
    DOMAIN_WIDE)


def _one_mission(tmp: Path) -> Path:
    """The warehouse scenario with its first mission only (the one that meets the skid)."""
    path = tmp / "one.toml"
    path.write_text(f'problem = "{ROOT / "problems/warehouse/p01.pddl"}"\ndomain = "{WAREHOUSE}"\nseed = 1\n\n'
                    '[recommendation]\nwhen = "now"\nduration = "all"\nmode = "resilient"\n\n'
                    '[[waypoint]]\nname = "bay"\nstate = ["(at bay)"]\n\n'
                    '[[mission]]\nname = "to the dock"\ngoal = "(at dock)"\nstart = "bay"\n\n'
                    '[world]\nfacts = ["(wet c4)"]\n\n[[hazard]]\nschema = "skid"\n')
    return path


def _play(scenario: Path, store: Path, run: str):
    sc = load(str(WAREHOUSE), str(scenario))
    with open_store(str(store)) as s:
        session = Session(s, sc.authored.domain.name, sc.problem.name, "agent-1", run)
        result = run_game(sc, options_for(sc, designs.ANTIFRAGILE, hazards="learn"), REQUEST, seed=1, memory=session)
    return result, session


def _events(result, type_: str, **match) -> list[dict]:
    return [e for e in result.trace.events if e["type"] == type_ and all(e.get(k) == v for k, v in match.items())]


@pytest.fixture(scope="module")
def two_runs(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("learned")
    scenario, store = _one_mission(tmp), tmp / "k.sqlite"
    first, s1 = _play(scenario, store, "run-1")
    with open_store(str(store)) as s:
        s.learn("warehouse", "agent-0", "run-0", LAVA)  # unfit in the second run
        stored = [r for r in s.facts() if r.fact.kind == "learned"]
    second, s2 = _play(scenario, store, "run-2")
    return tmp, store, first, s1, stored, second, s2


def test_the_learned_schemas_are_kept_and_a_second_run_plans_with_them_from_its_first_mission(two_runs):
    _, store, first, s1, stored, second, s2 = two_runs
    assert first.all_achieved and second.all_achieved
    # the first run: told no hazard, it meets the skid unknown and keeps what it learned
    assert s1.recalled == 0 and _events(first, "plan")[0]["hazard_bound"] is None
    assert not _events(first, "hazard")[0]["class_known"]
    mine = [r for r in stored if r.run == "run-1"]
    assert mine and all(r.fact.world == DOMAIN_WIDE and r.domain == "warehouse" for r in mine)
    for r in mine:
        b = r.fact.body
        assert b["bound"] in ("complete", "sound") and b["strikes"] >= 1
        (h,) = read_hazards(b["declaration"], replace(read_authored(WAREHOUSE), hazards=()))
        assert h.name == b["name"] and r.fact.key == learned_key(h)
    adopted = {h.name: h for h in first.summary.knowledge.authored.hazards}
    latest = {r.fact.body["name"]: r for r in mine}  # by id: the last written of each name
    assert {n: r.fact.body["declaration"] for n, r in latest.items()} == \
        {n: write_hazards((h,)) for n, h in adopted.items()}  # what the agent ended with
    # the second run: the priors before its first mission, the latest of each name
    (recalled,) = _events(second, "recalled")
    assert recalled["mission"] == 1
    priors = [f for f in recalled["facts"] if f["kind"] == "learned"]
    assert {f["name"] for f in priors} == set(latest) and s2.unfit == 1  # LAVA
    assert any("learned hazard" in line for line in lines(recalled))
    k2 = second.summary.knowledge
    assert {h.name for h, _ in k2.prior_hazards} == set(latest)
    assert all(h.name in {x.name for x in k2.authored.hazards} for h, _ in k2.prior_hazards)
    # planned against the recalled schema from its first plan, and the skid is met as known
    assert {p["hazard_bound"] for p in _events(first, "plan", purpose="mission")} == {None}
    plan = _events(second, "plan", mission=1, purpose="mission")[0]
    assert plan["hazard_bound"] in ("complete", "sound")
    hazard = _events(second, "hazard")[0]
    assert hazard["hazard"] in latest and hazard["class_known"]
    # a strike the prior explains confirms it: the learner is not fed it, so nothing of its
    # own is learned (fed, it would lump what the priors keep apart into one schema)
    assert not _events(second, "learned")
    assert k2.authored.hazards[len(k2.prior_hazards):] == ()
    assert k2.hazard_model.strikes == 0 and len(k2.hazard_model.observations) > 0  # quiet steps still fed


def test_the_export_of_the_learned_hazards_is_a_declaration_block_a_domain_takes(two_runs, tmp_path):
    _, store, *_ = two_runs
    out = tmp_path / "learned.pddl"
    r = CliRunner().invoke(main, ["knowledge", "export", str(store), "--hazards", "-o", str(out)])
    assert r.exit_code == 0, r.output
    block = out.read_text()
    assert all(line.startswith(";") for line in block.splitlines())  # a PDDL comment, nothing else
    assert "lava" in block  # the store's latest of each name, whatever domain file reads it
    # pasted into the warehouse domain with its own hazard removed (and the lava one left out)
    block = re.sub(r"; lava-move.*\n(;@.*\n)+", "", block)
    domain = tmp_path / "domain.pddl"
    text = re.sub(r";@ \(:hazard skid\n(;@.*\n)+", "", WAREHOUSE.read_text())
    assert ":hazard" not in text
    domain.write_text(text.replace("(define (domain", block + "\n(define (domain", 1))
    authored = read_authored(domain)
    with open_store(str(store)) as s:
        kept = {r.fact.body["name"] for r in s.facts() if r.fact.kind == "learned"}
    assert {h.name for h in authored.hazards} == set(kept) - {"lava-move"}
    check = CliRunner().invoke(main, ["check", str(domain)])
    assert check.exit_code == 0, check.output


def test_the_robots_learned_hazards_paste_into_its_domain(tmp_path):
    """A schema learned on the robot (from one strike, as the agent feeds its learner), kept
    as the agent keeps it, exported and pasted into the domain without its declared hazards."""
    sc = load(str(ROBOT), None)
    statics = {a for a in sc.problem.init if a.predicate not in sc.authored.fluent_predicates}
    oil = {atom_of(f"(oil {c})") for c in ("c1_1", "c2_1", "c3_1", "c1_0", "c2_0", "c3_0")}
    state = lambda *t: State(statics | oil | {atom_of(x) for x in t})  # noqa: E731
    agent = replace(sc.authored, hazards=())
    model = HazardModel.empty(agent.domain, sc.problem).observe(Transition(
        state("(at c1_1)", "(facing east)", "(fine-pos mid)"), Step("move", ("c1_1", "c2_1", "east")),
        state("(at c2_1)", "(facing east)", "(fine-pos mid)"), state("(at c1_0)", "(facing east)", "(fine-pos n)")))
    k = replace(Knowledge.initial(agent, sc.problem, State()), hazard_model=model)
    k = k.with_learned_hazards(model, model.schemas("sound"), tuple((h.name, "sound") for h in model.schemas("sound")))
    facts = [f for f in facts_of(k, "warehouse", frozenset()) if f.kind == "learned"]
    assert len(facts) == 1 and facts[0].body["strikes"] == 1 and facts[0].body["bound"] == "sound"
    store = tmp_path / "k.sqlite"
    with open_store(str(store)) as s:
        assert s.learn("robot", "agent-1", "run-1", facts[0])
        assert not s.learn("robot", "agent-1", "run-1", facts[0])  # insert-only, once
    out = tmp_path / "learned.pddl"
    r = CliRunner().invoke(main, ["knowledge", "export", str(store), "--hazards", "--domain", "robot", "-o", str(out)])
    assert r.exit_code == 0, r.output
    text = re.sub(r";@ \(:hazard .*\n(;@ .*\n)+", "", ROBOT.read_text())
    assert ":hazard" not in text
    domain = tmp_path / "domain.pddl"
    domain.write_text(text.replace("(define (domain", out.read_text() + "\n(define (domain", 1))
    assert read_authored(domain).hazards == model.schemas("sound")
    check = CliRunner().invoke(main, ["check", str(domain)])
    assert check.exit_code == 0, check.output
    # no learned hazard: nothing written, exit 2
    empty, none = tmp_path / "empty.sqlite", tmp_path / "none.pddl"
    with open_store(str(empty)) as s:
        s.learn("robot", "a", "r", Fact("avoid", "oil-slip", {"schema": "oil-slip"}, DOMAIN_WIDE))
    r = CliRunner().invoke(main, ["knowledge", "export", str(empty), "--hazards", "-o", str(none)])
    assert r.exit_code == 2 and not none.exists()
    assert f"{empty}: no learned hazards (run afplan run --hazards learn --knowledge {empty})" in r.stderr


def test_priors_the_latest_of_a_name_the_unfit_apart_and_local_names_kept_off_them(two_runs):
    _, store, first, *_ = two_runs
    sc = load(str(WAREHOUSE), None)
    agent = replace(sc.authored, hazards=())
    learning = replace(Knowledge.initial(agent, sc.problem, State()),
                       hazard_model=HazardModel.empty(agent.domain, sc.problem))
    (h,) = first.summary.knowledge.authored.hazards[:1]
    older = replace(h, hazard_class="older")
    with open_store(str(store)) as s:
        got = s.recall("warehouse", sc.problem.name)
    base = got[0]

    def fact(schema, body=None, n=0):
        b = body or {"name": schema.name, "class": schema.hazard_class, "bound": "sound", "strikes": 1,
                     "declaration": write_hazards((schema,))}
        return replace(base, id=10_000 + n, learned_at=f"2030-01-0{n + 1}T00:00:00.000000Z",
                       fact=Fact("learned", f"k{n}", b, DOMAIN_WIDE))

    recalled = [fact(h, n=2), fact(older, n=1),  # the same name: the later learned (h) wins
                fact(h, {"name": "x", "bound": "sound", "declaration": ";@ (:hazard x :source (and) "}, 3),
                fact(h, {"name": "y", "bound": "sideways", "declaration": write_hazards((h,))}, 4),
                replace(base, fact=Fact("avoid", h.name, {"schema": h.name}, DOMAIN_WIDE))]
    k, unfit = with_facts(learning, recalled)
    assert [r.fact.key for r in unfit] == ["k3", "k4"]
    assert k.prior_hazards == ((h, "sound"),) and k.authored.hazards == (h,) and h.name in k.avoid
    # the agent's own learned schema of the prior's name is renamed; adopting again keeps the prior
    k = k.with_learned_hazards(k.hazard_model, (replace(h, hazard_class="mine"),), ((h.name, "complete"),))
    assert [x.name for x in k.authored.hazards] == [h.name, f"{h.name}-2"]
    assert dict(k.hazard_bounds) == {h.name: "sound", f"{h.name}-2": "complete"}
    assert k.authored.hazards[1].hazard_class == "mine"
    # an agent told the domain's hazards leaves learned facts alone
    declared = Knowledge.initial(sc.authored, sc.problem, State())
    with open_store(str(store)) as s:
        session = Session(s, "warehouse", sc.problem.name, "agent-9", "run-9")
        k, used = session.recall(declared, 1)
    assert k.authored.hazards == sc.authored.hazards and not any(r.fact.kind == "learned" for r in used)


def test_learned_facts_survive_an_export_and_an_import(two_runs, tmp_path):
    _, store, *_ = two_runs
    assert "learned" in KINDS
    with open_store(str(store)) as s:
        original = s.facts()
    doc = json.loads(export_text(original))
    back = facts_of_export(doc, "export.json")
    same = lambda r: (r.domain, r.fact.kind, r.fact.key, r.fact.world, json.dumps(r.fact.body, sort_keys=True),  # noqa: E731
                      r.agent, r.run, r.learned_at)
    assert [same(r) for r in back] == [same(r) for r in original]
    assert any(r.fact.kind == "learned" for r in back)
    path = tmp_path / "k.json"
    path.write_text(export_text(original))
    other = tmp_path / "other.sqlite"
    r = CliRunner().invoke(main, ["knowledge", "import", str(other), str(path)])
    assert r.exit_code == 0, r.output
    with open_store(str(other)) as s:
        assert sorted(map(same, s.facts())) == sorted(map(same, original))
    a = CliRunner().invoke(main, ["knowledge", "export", str(store), "--hazards"])
    b = CliRunner().invoke(main, ["knowledge", "export", str(other), "--hazards"])
    assert a.exit_code == b.exit_code == 0
    strip = lambda t: re.sub(r"kept in \S+", "", t)  # noqa: E731
    assert strip(a.stdout) == strip(b.stdout)
