"""An environment afplan did not build: a program spoken to in JSON Lines over its stdin/stdout.

The protocol (version 1, docs/environments.md): the agent writes one request a line, the
environment answers each with one JSON object a line -- ``hello`` (protocol, domain, problem
digest: both sides must play the same task), ``mission`` and ``reset`` (-> the observed
atoms), ``act`` a ground action (-> the observed atoms, the executed cost, the events: the
hazards that struck), ``close``.  The hidden world lives in the environment: the agent
knows only what the replies say.  A reply that is not JSON, not an object, of the wrong
shape or naming an atom the domain does not have is a protocol error
(``EnvironmentProtocolError``, exit 2), told with the line of the environment's output it
came on; an environment that exits or stays silent past the per-message timeout is gone
(``EnvironmentGone``, exit 3).  Either way the process (and its process group) is ended.
"""

from __future__ import annotations

import hashlib
import json
import os
import selectors
import shlex
import signal
import subprocess
import tempfile
import time
from pathlib import Path

from ..authoring.scenario import Scenario, Waypoint
from ..errors import AfplanError, ExitCode, InputError, Loc
from ..pddl import model as m
from ..pddl.semantics import Semantics, State
from ..planning.plans import Step
from . import Environment, Strike

PROTOCOL = 1
OUTPUT = "environment stdout"
VERBS = ("hello", "mission", "reset", "act", "close")  # the file named in a protocol error's location


class EnvironmentProtocolError(InputError):
    """The environment said something the protocol does not allow (exit 2)."""


class EnvironmentGone(AfplanError):
    """The environment exited, or said nothing within the timeout (exit 3)."""

    exit_code = ExitCode.PLANNER_FAILURE


def problem_digest(scenario: Scenario) -> str:
    """``sha256:`` of the problem file's bytes: what both sides of the handshake must agree on."""
    loc = scenario.problem.loc
    data = Path(loc.file).read_bytes() if loc is not None and Path(loc.file).is_file() else b""
    return "sha256:" + hashlib.sha256(data).hexdigest()


class Channel:
    """The environment's process: one request written, one reply line read within ``timeout``."""

    def __init__(self, command: str, timeout: float):
        argv = shlex.split(command)
        if not argv:
            raise InputError("--environment: no command given")
        self.name, self.timeout, self.line, self.buffer = argv[0], timeout, 0, b""
        self.stderr = tempfile.TemporaryFile()
        try:
            # a session of its own: closing ends whatever it started too
            self.proc = subprocess.Popen(argv, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self.stderr,
                                         start_new_session=True)
        except OSError as e:
            self.stderr.close()
            raise EnvironmentGone(f"--environment: cannot start {argv[0]}: {e.strerror or e}") from None

    def ask(self, request: dict) -> dict:
        """Send ``request``; its reply, a JSON object (a protocol error if it is not)."""
        verb = request["verb"]
        try:
            self.proc.stdin.write((json.dumps(request) + "\n").encode())
            self.proc.stdin.flush()
        except (BrokenPipeError, OSError):
            raise self.gone(f"before {verb}") from None
        raw = self._read_line(verb)
        try:
            reply = json.loads(raw)
        except (json.JSONDecodeError, UnicodeDecodeError) as e:
            raise self.bad(f"reply to {verb} is not JSON ({getattr(e, 'msg', e)})") from None
        if not isinstance(reply, dict):
            raise self.bad(f"reply to {verb} is not a JSON object")
        if "error" in reply:
            raise self.bad(f"the environment refused {verb}: {reply['error']}")
        said = reply.get("verb")
        if said != verb:  # every reply names the request it answers
            what = f"unknown verb {said!r}" if said not in VERBS else f"a reply to {said}"
            raise self.bad(f"{what} where the reply to {verb} was due" if said is not None
                           else f"reply to {verb} names no verb")
        return reply

    def _read_line(self, verb: str) -> bytes:
        deadline = time.monotonic() + self.timeout
        with selectors.DefaultSelector() as sel:
            sel.register(self.proc.stdout, selectors.EVENT_READ)
            while b"\n" not in self.buffer:
                left = deadline - time.monotonic()
                if left <= 0 or not sel.select(left):
                    raise EnvironmentGone(f"no reply to {verb} within {self.timeout:g} s",
                                          Loc(OUTPUT, self.line + 1, 1))
                chunk = os.read(self.proc.stdout.fileno(), 65536)
                if not chunk:
                    if self.buffer:  # a last line with no newline: the process ended in mid-message
                        self.line += 1
                        raise self.bad(f"reply to {verb} cut short: the environment exited in mid-line")
                    raise self.gone(f"before replying to {verb}")
                self.buffer += chunk
        raw, self.buffer = self.buffer.split(b"\n", 1)
        self.line += 1
        return raw

    def bad(self, message: str) -> EnvironmentProtocolError:
        return EnvironmentProtocolError(message, Loc(OUTPUT, self.line, 1))

    def gone(self, when: str) -> EnvironmentGone:
        try:
            code = f"exited with code {self.proc.wait(timeout=self.timeout)}"
        except subprocess.TimeoutExpired:  # alive, but its output closed: as good as gone
            code = "closed its output"
        self.stderr.seek(0)
        tail = self.stderr.read().decode(errors="replace").strip().splitlines()[-1:]
        said = f"; its stderr ends: {tail[0]}" if tail else ""
        return EnvironmentGone(f"the environment ({self.name}) {code} {when}{said}",
                               Loc(OUTPUT, self.line, 1) if self.line else None)

    def close(self) -> None:
        """Say close (if it still listens), then end its process group and reap it."""
        if self.proc.poll() is None:
            try:
                self.proc.stdin.write(b'{"verb": "close"}\n')
                self.proc.stdin.close()
                self.proc.wait(timeout=min(self.timeout, 2.0))
            except (OSError, subprocess.TimeoutExpired):
                pass
        try:
            os.killpg(self.proc.pid, signal.SIGKILL)  # anything it started and left behind
        except (ProcessLookupError, PermissionError):
            pass
        self.proc.wait()
        for f in (self.proc.stdout, self.stderr):
            f.close()
        if not self.proc.stdin.closed:
            try:
                self.proc.stdin.close()
            except OSError:
                pass


class ExternalEnvironment:
    """The agent's world over the protocol: ``state`` is the atoms the last reply observed."""

    # the scenario's hazard activation, the goal test and the camera, over the observed atoms
    active_hazards = Environment.active_hazards
    achieved = Environment.achieved
    camera = Environment.camera

    def __init__(self, scenario: Scenario, command: str, seed: int | None = None, timeout: float = 10.0):
        self.scenario, self.authored, self.options = scenario, scenario.authored, scenario.environment
        self.semantics = Semantics(self.authored.domain, scenario.problem)
        self.channel = Channel(command, timeout)
        self.mission_number, self.steps, self.step_cost = 0, 0, 0.0
        self.strikes: list[dict] = []
        self.last_strike: Strike | None = None
        self.state: State = frozenset()
        try:
            self.seed = self._hello(seed)
        except BaseException:
            self.close()
            raise

    def __enter__(self) -> "ExternalEnvironment":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        self.channel.close()

    def _hello(self, seed: int | None) -> int | None:
        ours = {"protocol": PROTOCOL, "domain": self.authored.domain.name, "problem": problem_digest(self.scenario)}
        reply = self.channel.ask({"verb": "hello", **ours, "seed": seed})
        for key, value in ours.items():
            if reply.get(key) != value:
                raise self.channel.bad(f"hello: the environment plays {key} {reply.get(key)!r}, the agent {value!r}")
        theirs = reply.get("seed", seed)
        if theirs is not None and (not isinstance(theirs, int) or isinstance(theirs, bool)):
            raise self.channel.bad(f"hello: seed must be an integer or null, not {theirs!r}")
        return theirs

    def missions(self):
        """The scenario's missions; the environment is told each one begins (it puts the world at its start)."""
        for i, mission in enumerate(self.scenario.missions, 1):
            self.mission_number = i
            self.state = self._observed(self.channel.ask({"verb": "mission", "number": i, "name": mission.name}),
                                        "mission")
            yield i, mission

    def reset(self, waypoint: str | None = None) -> Waypoint | None:
        name = waypoint or self.scenario.reset or (self.scenario.waypoints[0].name
                                                   if self.scenario.waypoints else None)
        self.state = self._observed(self.channel.ask({"verb": "reset", "waypoint": name}), "reset")
        return self.scenario.waypoint(name) if name is not None else None

    def execute(self, step: Step) -> Strike | None:
        self.steps += 1
        reply = self.channel.ask({"verb": "act", "action": step.action, "args": list(step.args)})
        self.state = self._observed(reply, "act")
        cost = reply.get("cost")
        if not isinstance(cost, (int, float)) or isinstance(cost, bool) or cost < 0:
            raise self.channel.bad(f"reply to act: cost must be a number >= 0, not {cost!r}")
        self.step_cost = float(cost)
        events = reply.get("events", [])
        if not isinstance(events, list):
            raise self.channel.bad("reply to act: events must be a list")
        strikes = [self._strike(e, step) for e in events]
        self.last_strike = strikes[-1] if strikes else None
        return self.last_strike

    def _observed(self, reply: dict, verb: str) -> State:
        found = reply.get("atoms")
        if not isinstance(found, list) or not all(isinstance(a, str) for a in found):
            raise self.channel.bad(f"reply to {verb}: atoms must be a list of strings like \"(at bay)\"")
        return frozenset(self._atom(a, verb) for a in found)

    def _atom(self, text: str, verb: str) -> m.Atom:
        parts = text.strip().removeprefix("(").removesuffix(")").split() if text.strip().startswith("(") else []
        if not parts or not text.strip().endswith(")"):
            raise self.channel.bad(f"reply to {verb}: {text!r} is not an atom like \"(at bay)\"")
        decl = self.authored.domain.predicate(parts[0])
        if decl is None or len(decl.parameters) != len(parts) - 1:
            raise self.channel.bad(f"reply to {verb}: the domain has no atom {text} "
                                   f"({'no predicate ' + parts[0] if decl is None else 'wrong arity'})")
        unknown = [x for x in parts[1:] if x not in self.semantics.object_type]
        if unknown:
            raise self.channel.bad(f"reply to {verb}: {text} names no object of the problem: {unknown[0]}")
        return m.Atom(parts[0], tuple(parts[1:]))

    def _strike(self, event, step: Step) -> Strike:
        """An event ``{"hazard": NAME, "binding": {...}, "instead": bool, "visibility": {...}}``."""
        if not isinstance(event, dict) or not isinstance(event.get("hazard"), str):
            raise self.channel.bad("reply to act: an event must be an object naming its hazard")
        binding, vis = event.get("binding", {}), event.get("visibility", {})
        if not isinstance(binding, dict) or not all(isinstance(v, str) for v in binding.values()):
            raise self.channel.bad("reply to act: an event's binding must map parameters to objects")
        if not isinstance(vis, dict) or not all(isinstance(v, bool) for v in vis.values()):
            raise self.channel.bad("reply to act: an event's visibility must map predicates to true or false")
        injected = event.get("injected") is True
        self.strikes.append({"mission": self.mission_number, "step": self.steps, "hazard": event["hazard"],
                             "binding": dict(binding), "injected": injected})
        return Strike(event["hazard"], tuple(sorted(binding.items())), frozenset(), self.state,
                      tuple(sorted(vis.items(), key=lambda pv: (not pv[1], pv[0]))),
                      step if event.get("instead") else None, injected=injected)
