#!/usr/bin/env python3
"""macq's OBSERVER against afplan's hazard learner, on the same transitions (docs/learning.md).

    make bench-macq-setup    # once: bench/.venv-macq from bench/requirements-macq.lock
    make bench-macq          # bench/.venv-macq/bin/python bench/macq_observer.py [--runs 3]

macq is a benchmark extra, never a runtime dependency: without it (``make bench`` runs this
script with the project's venv) it says so and exits 0, leaving bench/results/macq.json as
it was.  bench/.venv-macq holds macq and afplan (installed editable, as in .venv).

For each family and run of bench/learning.py (the same walks, ``learning.observed``), after
the 1st, 2nd, 5th, 10th, 20th and 50th strike: every strike so far becomes one macq trace of
two steps, the state before (every atom of the before- and observed states, true or false)
with the trigger step as a ground macq ``Action``, then the state observed.  OBSERVER
(``Extract(traces.tokenize(IdentityObservation), modes.OBSERVER)``) learns one ground action
per trigger step seen to strike: its precondition the (positive) intersection of the states
before, its effects the union of the changes.  Quiet steps are not given to it: it has no
use for them (they would be the action's own effect).  afplan's learner is given the same
strikes and every quiet step before them, as in bench/learning.py.

Scores are experiments/learning_quality.py's, computed the same way: syntactic precision and
recall of sources (with the trigger's precondition at that step on both sides) and effects,
at the first strike of each true hazard a learned action (schema) learned from, micro-
averaged; and in the same 300 sampled situations, agreement and strike precision/recall
(OBSERVER's ground action strikes where it is the step and its precondition holds).

Prints a table; writes bench/results/macq.json with the figures and the versions used.
"""

from __future__ import annotations

import platform
import sys
import time
from importlib import metadata
from statistics import mean

import learning
from toolkit.cli import Benchmark, run

try:
    from macq.extract import Extract, modes
    from macq.observation import IdentityObservation
    from macq.trace import Action, Fluent, PlanningObject, State as MacqState, Step as MacqStep, Trace, TraceList
except ImportError:
    Extract = None

LEARNERS = ("observer", "sound", "complete")
FIELDS = ("source_precision", "source_recall", "effect_precision", "effect_recall",
          "agreement", "strike_precision", "strike_recall")


class Observer:
    """OBSERVER on the strikes of one problem: afplan atoms and steps to macq's, and back."""

    def __init__(self, scenario):
        self.domain = scenario.authored.domain
        self.types = {o.name: o.type for o in (*self.domain.constants, *scenario.problem.objects)}
        self.objects: dict[str, PlanningObject] = {}
        self.atoms: dict[str, object] = {}  # str(Fluent) -> m.Atom

    def obj(self, name: str) -> PlanningObject:
        if name not in self.objects:
            self.objects[name] = PlanningObject(self.types.get(name, "object"), name)
        return self.objects[name]

    def fluent(self, atom) -> Fluent:
        f = Fluent(atom.predicate, [self.obj(a) for a in atom.args])
        self.atoms.setdefault(str(f), atom)
        return f

    def trace(self, x) -> Trace:
        """One strike: the state before and the trigger step, then the state observed."""
        keys = sorted(x.before | x.observed, key=str)
        before = MacqState({self.fluent(a): a in x.before for a in keys})
        after = MacqState({self.fluent(a): a in x.observed for a in keys})
        action = Action(x.step.action, [self.obj(a) for a in x.step.args])
        return Trace([MacqStep(before, action, 1), MacqStep(after, None, 2)])

    def learn(self, strikes) -> dict[tuple, tuple[set, set]]:
        """(action, args) -> (precondition literals, effect literals) of OBSERVER's model."""
        model = Extract(TraceList([self.trace(x) for x in strikes]).tokenize(IdentityObservation), modes.OBSERVER)
        out = {}
        for a in model.actions:
            key = (a.name, tuple(o.name for o in a.obj_params))
            out[key] = ({(True, self.atoms[f]) for f in a.precond},
                        {(True, self.atoms[f]) for f in a.add} | {(False, self.atoms[f]) for f in a.delete})
        return out


def score(learned: dict, part, truth, situations, semantics, domain) -> dict:
    """learning_quality.quality's overall scores, for OBSERVER's ground actions."""
    from antifragile_pddl.experiments.learning_quality import (_action_binding, _count, _effect, _literals,
                                                               _scores, strikes_at)
    from antifragile_pddl.pddl import model as m
    pres = {a.name: a.precondition for a in domain.actions}
    c, done = [0] * 6, set()
    for x in part:  # each learned action's first strike of each hazard, as quality() counts a schema's
        if x.strike is None or (x.step, x.strike.hazard) in done:
            continue
        done.add((x.step, x.strike.hazard))
        true = next(h for h in truth if h.name == x.strike.hazard)
        pre = _literals(pres.get(x.step.action, m.TRUE), _action_binding(domain, x.step))
        source, effect = learned[(x.step.action, x.step.args)]
        theirs = dict(x.strike.binding)
        _count(c, 0, source | pre, _literals(true.source, theirs) | pre)
        _count(c, 3, effect, _effect(true.effect, theirs))
    verdicts = []
    for s, st in situations:
        mine = learned.get((st.action, st.args))
        verdicts.append((any(strikes_at(h, semantics, s, st) for h in truth),
                         mine is not None and all(a in s for _, a in mine[0])))
    q = _scores(sum(x.strike is not None for x in part), c, verdicts)
    return {f: getattr(q, f) for f in FIELDS}


def measure(scenario, seed: int) -> dict[int, dict[str, dict]]:
    """strike count -> learner -> overall scores, for one run: afplan's two bounds
    (learning.measure on the same observations), then OBSERVER's."""
    o = learning.observed(scenario, seed)
    out = learning.measure(scenario, seed, o)
    observer = Observer(scenario)
    for k in out:
        part = o.labelled[:o.ends[k - 1]]
        t = time.perf_counter()
        learned = observer.learn([x for x in part if x.strike is not None])
        elapsed = time.perf_counter() - t
        out[k]["observer"] = {**score(learned, part, o.truth, o.situations, o.semantics, observer.domain),
                              "schemas": len(learned), "extract_s": elapsed}
    return out


def averaged(results: list[dict], counts) -> list[dict]:
    rows = []
    for k in counts:
        reached = [r[k] for r in results if k in r]
        if not reached:
            continue
        row = {"k": k, "runs": len(reached)}
        for learner in LEARNERS:
            row[learner] = {}
            for f in (*FIELDS, "schemas"):
                values = [r[learner][f] for r in reached if r[learner][f] is not None]
                row[learner][f] = round(mean(values), 3) if values else None
        row["observer"]["extract_s"] = round(mean(r["observer"]["extract_s"] for r in reached), 4)
        rows.append(row)
    return rows


def table(rows_by_family: dict[str, list[dict]]) -> str:
    def f(v):
        return "  -  " if v is None else f"{v:5.2f}"

    def part(r):
        return (f"{f(r['source_precision'])} {f(r['source_recall'])} {f(r['agreement'])} "
                f"{f(r['strike_precision'])} {f(r['strike_recall'])} {r['schemas']:5.1f}")

    cols = f"{'src P':>5} {'src R':>5} {'agree':>5} {'hitP':>5} {'hitR':>5} {'n':>5}"
    head = (f"{'family':<19} {'k':>3} | effect P R: {'OBS':>11} {'afplan':>11} | OBSERVER: {cols} | "
            f"sound: {cols} | complete: {cols}")
    lines = [head, "-" * len(head)]
    for family, rows in rows_by_family.items():
        for r in rows:
            o, s, c = r["observer"], r["sound"], r["complete"]
            lines.append(f"{family:<19} {r['k']:>3} |             {f(o['effect_precision'])} {f(o['effect_recall'])} "
                         f"{f(s['effect_precision'])} {f(s['effect_recall'])} |           {part(o)} |        "
                         f"{part(s)} |           {part(c)}")
    return "\n".join(lines)


def versions() -> dict:
    import antifragile_pddl
    requires = [r.split(";")[0].split("[")[0].split("<")[0].split(">")[0].split("=")[0].split("!")[0].strip()
                for r in metadata.requires("macq") or []]
    out = {"python": platform.python_version(), "afplan": antifragile_pddl.__version__,
           "macq": metadata.version("macq")}
    for name in sorted(set(requires)):
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            pass
    return out


def measure_all(run) -> None:
    run.result["versions"] = versions()
    learning.measure_families(run, lambda runs: averaged([measure(scenario, seed) for scenario, seed in runs],
                                                         learning.COUNTS))


def report(out: dict) -> None:
    print(table({k: v["rows"] for k, v in out["families"].items()}))
    print(f"\nk: strikes observed; OBS: OBSERVER (macq {out['versions']['macq']}); src/effect P R: syntactic "
          f"precision and recall; agree, hitP, hitR: agreement and strike precision/recall in "
          f"{learning.SITUATIONS} sampled situations; n: ground actions (OBSERVER) or schemas (afplan). "
          f"{out['elapsed_s']:.0f} s")


BENCHMARK = Benchmark("macq", __doc__, measure_all, report, learning.options, quick=learning.BENCHMARK.quick)

if __name__ == "__main__":
    if Extract is None:
        print("macq is not installed: make bench-macq-setup (then make bench-macq); "
              "bench/results/macq.json left as it was")
        sys.exit(0)
    sys.exit(run(BENCHMARK, __file__))
