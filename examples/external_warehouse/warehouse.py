"""A small warehouse world, written without afplan, spoken to over afplan's environment protocol.

    python warehouse.py [--seed N] [--drop P]

It reads JSON Lines requests on stdin and answers each with one JSON line on stdout
(docs/environments.md).  Its world is its own code: the map below, oil on c1 (a robot
moving off it by ``move`` skids back where it came from), a cart parked on c4 (a robot
moving into it bumps, stays, and that way is closed), and a loose gripper (moving with the
box, it drops it where the robot was, with probability P -- once: the robot then grips
harder).  Its sensors report where the robot is, the roads, the box, the hand and the
speed; never the oil, the cart or the grip.
"""

import argparse
import hashlib
import json
import random
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
DOMAIN = "external-warehouse"
ROWS = [["bay", "c1", "c2"], ["c3", "c4", "c5"], ["c6", "c7", "dock"]]
OIL, CART = {"c1"}, {"c4"}
START = "bay"  # where the robot starts, and where reset takes it
COST = {"move": 1.0, "pick": 1.0, "put": 1.0, "slow-down": 1.0, "creep": 3.0}


def roads():
    """Every pair of cells side by side on the map, both ways."""
    out = set()
    for r, row in enumerate(ROWS):
        for c, cell in enumerate(row):
            for dr, dc in ((0, 1), (1, 0)):
                if r + dr < len(ROWS) and c + dc < len(row):
                    other = ROWS[r + dr][c + dc]
                    out |= {(cell, other), (other, cell)}
    return out


class Warehouse:
    def __init__(self, seed, drop):
        self.rng = random.Random(seed)
        self.seed, self.drop = seed, drop
        self.roads = roads()
        self.robot, self.came_from = START, None
        self.box, self.held = "c2", False  # the box is on the shelf at c2
        self.slow, self.gripped_hard = False, False

    def atoms(self):
        out = [f"(at {self.robot})", f"(box-at b1 {self.box})" if not self.held else "(holding b1)"]
        out += [f"(road {a} {b})" for a, b in sorted(self.roads)]
        out += [] if self.held else ["(hand-empty)"]
        return out + (["(slow)"] if self.slow else [])

    def act(self, action, args):
        """Carry out one action; the events of any hazard that struck."""
        if action in ("move", "creep") and len(args) == 2 and args[0] == self.robot and tuple(args) in self.roads:
            return self.go(action, *args)
        if action == "pick" and args == ["b1", self.robot] and not self.held and self.box == self.robot:
            self.held = True
        elif action == "put" and args == ["b1", self.robot] and self.held:
            self.held, self.box = False, self.robot
        elif action == "slow-down" and not args:
            self.slow = True
        return []  # anything else does nothing, as a real robot would not

    def go(self, action, here, there):
        if action == "move" and there in CART:  # bumped into the cart: it stays where it was
            return [{"hazard": "bump", "binding": {"?from": here, "?to": there}, "instead": True}]
        if action == "move" and here in OIL and self.came_from is not None:  # skids back
            back, self.robot = self.came_from, self.came_from
            return [{"hazard": "spill", "binding": {"?from": here, "?to": there, "?back": back}, "instead": True}]
        self.came_from, self.robot = here, there
        if action == "move" and self.held and not self.gripped_hard and self.rng.random() < self.drop:
            self.held, self.box, self.gripped_hard = False, here, True
            return [{"hazard": "drop", "binding": {"?from": here, "?to": there, "?b": "b1"}, "instead": True}]
        return []


def answer(world, request):
    verb = request.get("verb")
    if verb == "hello":
        digest = "sha256:" + hashlib.sha256((HERE / "problem.pddl").read_bytes()).hexdigest()
        return {"protocol": 1, "domain": DOMAIN, "problem": digest, "seed": world.seed}
    if verb == "mission":  # its one mission starts in the bay
        world.robot, world.came_from = START, None
        return {"atoms": world.atoms()}
    if verb == "reset":
        world.robot, world.came_from = START, None
        return {"atoms": world.atoms()}
    if verb == "act":
        events = world.act(request["action"], list(request["args"]))
        return {"atoms": world.atoms(), "cost": COST.get(request["action"], 0.0), "events": events}
    return {"error": f"unknown verb {verb!r}"}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--drop", type=float, default=0.5, help="the chance the loose gripper drops the box")
    args = parser.parse_args()
    world = Warehouse(args.seed, args.drop)
    for line in sys.stdin:
        request = json.loads(line)
        if request.get("verb") == "close":
            return 0
        print(json.dumps({"verb": request.get("verb"), **answer(world, request)}), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
