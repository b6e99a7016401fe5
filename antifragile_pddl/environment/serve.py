"""afplan's own simulator served over the environment protocol (docs/environments.md).

    python -m antifragile_pddl.environment.serve DOMAIN --scenario S [--seed N]

The world is ``Environment``'s, seeded as ``afplan run --seed N`` seeds it, so a game played
against it over the protocol is the game played in process.  It is fully instrumented: it
reports the whole state after each message, and the agent's Monitor senses of it what the
visible actions let it, as it does in process.
"""

from __future__ import annotations

import argparse
import json
import sys

from ..authoring.scenario import read_scenario
from ..errors import AfplanError
from ..planning.plans import Step
from . import Environment
from .external import PROTOCOL, problem_digest


def _atoms(env: Environment) -> list[str]:
    return sorted(str(a) for a in env.state)


class Server:
    """One game: answers each request of the protocol with what the simulator did."""

    def __init__(self, env: Environment, seed_given: bool):
        self.env, self.seed_given = env, seed_given
        self.missions = env.missions()

    def answer(self, request: dict) -> dict | None:
        verb = request.get("verb")
        if verb == "hello":
            sc = self.env.scenario
            if not self.seed_given and isinstance(request.get("seed"), int):  # the agent's --seed
                self.env = Environment(sc, request["seed"])
                self.missions = self.env.missions()
            return {"protocol": PROTOCOL, "domain": sc.authored.domain.name, "problem": problem_digest(sc),
                    "seed": self.env.seed}
        if verb == "mission":
            next(self.missions, None)
            return {"atoms": _atoms(self.env)}
        if verb == "reset":
            self.env.reset(request.get("waypoint"))
            return {"atoms": _atoms(self.env)}
        if verb == "act":
            strike = self.env.execute(Step(request["action"], tuple(request["args"])))
            events = [] if strike is None else [{
                "hazard": strike.hazard, "binding": dict(strike.binding), "instead": strike.trigger is not None,
                "visibility": dict(strike.visibility), "injected": strike.injected}]
            return {"atoms": _atoms(self.env), "cost": self.env.step_cost, "events": events}
        if verb == "close":
            return None
        return {"error": f"unknown verb {verb!r}"}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m antifragile_pddl.environment.serve", description=__doc__)
    parser.add_argument("domain")
    parser.add_argument("--scenario", required=True)
    parser.add_argument("--seed", type=int, help="default: the agent's (its hello), else the scenario's")
    args = parser.parse_args(argv)
    try:
        server = Server(Environment(read_scenario(args.scenario, args.domain), args.seed), args.seed is not None)
    except AfplanError as e:
        print(e, file=sys.stderr)
        return int(e.exit_code)
    for line in sys.stdin:
        try:
            request = json.loads(line)
            reply = server.answer(request)
        except (ValueError, KeyError, TypeError, AttributeError) as e:  # a request it cannot read: said
            reply = {"error": f"cannot read the request: {e}"}
        if reply is None:
            break
        if "error" not in reply:
            reply = {"verb": request["verb"], **reply}
        print(json.dumps(reply), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
