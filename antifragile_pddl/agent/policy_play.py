"""The game of a design that acts by a precomputed policy (``Mechanisms.acts_by``).

``policy`` acts by the deep analysis's policy on its visible actions, ``mdp-optimal`` by
the expected-cost optimum of the MDP it knows (``policy_solvers.py`` says what each
knows).  Each mission: the ``mission`` event, the policy solved where it starts (a ``plan``
event, purpose ``policy``, route ``policy`` or ``mdp``, its steps those the policy takes
when every step has its likeliest outcome), then one step at a time: the policy's action
in the agent's state, run by the Executor as a plan of one step -- validated against the
compiled task of the agent's model, as every plan is -- in the same Environment, the
Monitor watching.  A step whose outcome is not the action's own effect is a ``hazard``
event (for ``policy``: a deviation the Monitor sees; ``hazard`` names the ground hazard
of the outcome it takes to have happened, None when none it knows explains it).

Off the policy (a state it has no action for: an unknown hazard struck) the agent solves
again from its belief, with the same knowledge (a plan event, purpose ``recovery:policy``);
when that finds no policy the mission fails.  A mission also fails with "no policy" when
none exists from its start, past ``max_hazards`` hazards (as every design), past
``STEP_LIMIT`` steps, or when the agent sees the goal hold but the world does not.  Past
the state limit the game stops (``DoesNotFit``: the trace's ``stopped`` event, the batch
record ``failed``): nothing is guessed.  No reset, no unlocking, no learning.
"""

from __future__ import annotations

from ..authoring.scenario import Mission, Scenario
from ..environment.world import World
from ..pddl.semantics import Semantics, State
from ..planning.plans import Plan
from .executor import Executor
from .knowledge import Knowledge
from .monitor import Monitor, merge
from .planner import Planner
from .policy_solvers import DoesNotFit, MdpSolver, PolicySolver, Solved, Stop, hidden_steps, start_visibility
from .room import MissionOutcome, RunOptions, RunSummary, agent_view
from .trace import Trace, atoms, formula_text

STEP_LIMIT = 1_000  # steps of one mission: a strong-cyclic policy may go round while luck holds out


class PolicyGame:
    """One game of a design that acts by a policy: the components, and the missions in turn."""

    def __init__(self, scenario: Scenario, env: World, options: RunOptions, trace: Trace, planner: Planner):
        self.scenario, self.env, self.options, self.trace, self.planner = scenario, env, options, trace, planner
        self.mdp = options.mechanisms.acts_by == "mdp"
        # the MDP knows the model and the true world; the policy agent is told what any agent is
        self.authored = scenario.authored if self.mdp else agent_view(scenario.authored, options)
        self.solver = MdpSolver(scenario) if self.mdp else PolicySolver(self.authored, scenario.problem)
        self.fluents = frozenset(scenario.authored.fluent_predicates)
        self.semantics = Semantics(self.authored.domain, scenario.problem)
        camera = env.camera if scenario.environment.camera else None
        self.monitor = Monitor(self.authored, self.semantics, self.fluents, camera,
                               cost_tolerance=scenario.cost_tolerance)
        self.executor = Executor(env, self.monitor, self.semantics, trace, set(self.fluents), memo=planner.memo)

    def run(self) -> RunSummary:
        visible = start_visibility(self.authored, self.scenario, not self.options.mechanisms.partition)
        k = Knowledge.initial(self.authored, self.scenario.problem, frozenset(), visible)
        outcomes, stopped = [], None
        for number, mission in self.env.missions():
            k = k.with_belief(self._mission_start(k, mission))
            self.trace.emit("mission", number=number, name=mission.name, attempt=1,
                            goal=formula_text(mission.goal), start=atoms(self.env.state, self.fluents),
                            visible=list(k.visible_actions()))
            k, outcome, stopped = self._mission(k, number, mission)
            outcomes.append(outcome)
            if stopped is not None:
                break
        return RunSummary(tuple(outcomes), k.visible_actions(), k, stopped)

    def _mission_start(self, k: Knowledge, mission: Mission) -> State:
        """The agent's state at a mission start: the whole world for the MDP; else, as every
        agent sees it, what it was told, where the mission starts, what its sensors show."""
        if self.mdp:
            return self.env.state
        init = self.scenario.problem.init
        first = not any(a.predicate in self.fluents for a in k.belief)
        belief = frozenset(a for a in init if first or a.predicate not in self.fluents) | k.belief
        belief = self.scenario.start_state(mission, belief)
        return merge(belief, self.monitor.observe(self.env.state, k.visible_actions()))

    def _solve(self, k: Knowledge, number: int, mission: Mission, purpose: str) -> Solved | Stop:
        where = "from the mission's start" if purpose == "policy" else "off the policy, from where it is"
        if self.mdp:
            solved = self.solver.solve(k, mission.goal, mission.name, where, self.env)
        else:
            solved = self.solver.solve(k, mission.goal, mission.name, where)
        if isinstance(solved, Stop):
            return solved
        s = solved.encode(k.belief, k.visible)
        steps, cost = solved.path(s)
        f = solved.fields
        self.trace.emit("plan", mission=number, purpose=purpose, actions=[str(x) for x in steps],
                        visible=list(k.visible_actions()), mode=f["mode"], cost=cost,
                        hidden_steps=hidden_steps(self.authored, steps), engine=f["engine"], note=f["note"],
                        planner_s=round(f["planner_s"], 4), route=self.solver.route, policy=f["policy"],
                        **f.get("times", {}))
        return solved

    def _mission(self, k: Knowledge, number: int, mission: Mission) -> tuple[Knowledge, MissionOutcome, str | None]:
        tally = [0, 0.0, 0]  # steps, cost, hazards

        def ended(why: str | None, stop: str | None = None):
            steps, cost, hazards = tally
            if why is not None and stop is None:
                self.trace.emit("mission_failed", mission=number, reason=why)
            elif why is None:
                self.trace.emit("goal_achieved", mission=number, steps=steps, cost=cost, hazards=hazards)
            return k, MissionOutcome(number, mission.name, why is None, 1, steps, cost, hazards, why or ""), stop

        solved = self._solve(k, number, mission, "policy")
        while True:
            if isinstance(solved, Stop):
                return ended(solved.reason, solved.reason if solved.halt else None)
            s = solved.encode(k.belief, k.visible)
            if self.semantics.holds(mission.goal, k.belief, {}):
                break
            a = solved.act(s) if s is not None else None
            if a is None:  # off the policy: solve again from where it believes it is
                solved = self._solve(k, number, mission, "recovery:policy")
                if not isinstance(solved, Stop) and solved.act(solved.encode(k.belief, k.visible)) is None:
                    solved = Stop("no policy: off the policy, and solving again gives no action here")
                continue
            if tally[0] >= STEP_LIMIT:
                return ended(f"{STEP_LIMIT} steps in one mission without reaching the goal")
            k, struck = self._step(k, number, solved, s, a, tally)
            if struck and tally[2] > self.options.max_hazards:
                return ended(f"{tally[2]} hazards in one mission (max_hazards = {self.options.max_hazards}): "
                             "external support needed")
        if not self.env.achieved(mission.goal):
            return ended("the agent sees the goal hold but it does not hold in the world")
        return ended(None)

    def _step(self, k: Knowledge, number: int, solved: Solved, s: int, a: int, tally: list) -> tuple[Knowledge, bool]:
        """One step of the policy, run and watched; the belief after it, and whether a hazard struck."""
        step, before = solved.step(a), k.belief
        ex = self.executor.run(Plan((step,)), k, number, None)
        tally[0] += 1
        tally[1] += self.planner.cost(before, Plan((step,)))
        k = ex.knowledge
        if self.mdp:
            belief, h = self.solver.after(solved, s, a, k, self.env)
            struck = h is None or h >= 0
        else:
            belief, h = self.solver.after(solved, s, a, k, ex.observation, self.env)
            struck = ex.observation is not None
        k = k.with_belief(belief)
        if struck:
            tally[2] += 1
            o = ex.observation
            expected = solved.world(solved.task.actions[a].effect.apply(s))[0]
            name = solved.hazard_name(h) if h is not None else None
            decl = next((x for x in self.authored.hazards if x.name == name), None)
            self.trace.emit("hazard", mission=number, step=0, action=str(step),
                            expected=atoms(expected, self.fluents), actual=atoms(self.env.state, self.fluents),
                            observed=atoms(o.atoms if o is not None else self.env.state, self.fluents),
                            hazard=name, hazard_class=decl.hazard_class if decl else None, class_known=False,
                            recurring=h is not None, source=atoms(before, self.fluents),
                            camera=atoms(o.camera) if o is not None else [], inferred=[],
                            policy_step=tally[0] - 1,
                            **({"cost_violation": {"expected": o.cost[0], "executed": o.cost[1]}}
                               if o is not None and o.cost is not None else {}))
        return k, struck


def play_by_policy(scenario: Scenario, env: World, options: RunOptions, trace: Trace,
                   planner: Planner) -> RunSummary:
    """Play every mission of ``scenario`` by the design's policy (see the module docstring)."""
    return PolicyGame(scenario, env, options, trace, planner).run()


def is_unfit(reason: object) -> bool:
    """Did the game stop because the state space did not fit (not a planner failure)?"""
    return isinstance(reason, DoesNotFit)
