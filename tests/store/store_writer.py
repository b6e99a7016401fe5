"""What the store tests run in other processes: writers that hammer one store.

- ``soak``: one of N writers for a fixed time (a spawned multiprocessing child): unique facts
  of its own, interleaved with a shared set every writer learns too; it says how many of
  each it was told were new, and checks that it reads back every fact of its own.
- ``scribble``: a writer that is killed (``python store_writer.py STORE SEED``): facts with
  bodies of random size carrying their own checksum, a line on stdout after each commit.
"""

from __future__ import annotations

import hashlib
import json
import random
import sys
import time
import traceback

DOMAIN = "soak"


def shared_facts(n: int):
    """The facts every writer learns: half domain-wide (avoid), half of one world (source)."""
    from antifragile_pddl.agent.memory import DOMAIN_WIDE, Fact

    return [Fact("avoid", f"shared-{i}", {"i": i}, DOMAIN_WIDE) if i % 2 else
            Fact("source", f"(shared s{i})", {"atom": f"(shared s{i})"}, "common") for i in range(n)]


def soak(spec: str, writer: int, seconds: float, shared: int, start_at: float, reopen_s: float = 15.0) -> dict:
    from antifragile_pddl.agent.memory import Fact
    from antifragile_pddl.store import open_store

    order = shared_facts(shared)
    if writer % 2:  # half the writers in one order, half shuffled: both race on the same keys
        random.Random(writer).shuffle(order)
    out = {"writer": writer, "unique": 0, "shared_new": 0, "recalls": 0, "reopened": 0, "errors": []}
    world = f"own-{writer}"
    time.sleep(max(0.0, start_at - time.time()))
    deadline = start_at + seconds
    try:
        store = open_store(spec)  # all at once: the first ones create the store
        opened = time.monotonic()
        n = 0
        mine: list = []
        while time.time() < deadline:
            fact = Fact("hazard", f"{writer}:{n}", {"writer": writer, "n": n}, world, mission=writer)
            if not store.learn(DOMAIN, f"agent-{writer}", "soak", fact):
                out["errors"].append(f"unique fact {fact.key} said known")
                break
            n += 1
            out["unique"] = n
            if order:
                out["shared_new"] += store.learn(DOMAIN, f"agent-{writer}", "soak", order.pop())
            if n % 200 == 0:  # it reads back what it wrote (the ids above the last it saw: its own
                # facts were committed one after the other, so none of a smaller id can come later)
                got = [r for r in store.recall(DOMAIN, world, after=mine[-1].id if mine else 0)
                       if r.fact.kind == "hazard"]
                mine += got
                out["recalls"] += 1
                if len(mine) != n or [r.fact.body["n"] for r in got] != list(range(n - len(got), n)):
                    out["errors"].append(f"recalled {len(mine)} of its {n} facts, or out of order")
                    break
            if time.monotonic() - opened > reopen_s:  # a process opening the store while others write
                store.close()
                store = open_store(spec)
                opened = time.monotonic()
                out["reopened"] += 1
        while order:  # a writer too slow to finish the shared set in time finishes it now
            out["shared_new"] += store.learn(DOMAIN, f"agent-{writer}", "soak", order.pop())
        store.close()
    except Exception:
        out["errors"].append(traceback.format_exc())
    return out


_NOISE = "".join(random.Random(0).choices("abcdefghijklmnopqrstuvwxyz0123456789", k=1_000_000))


def payload_fact(rng: random.Random, n: int, seed: int):
    """A fact whose body says its own checksum (bodies up to 100 KB: writes of many pages)."""
    from antifragile_pddl.agent.memory import Fact

    size = rng.choice([10, 1000, 20_000, 100_000])
    start = rng.randrange(len(_NOISE) - size)
    data = f"{seed}:{n}:" + _NOISE[start:start + size]  # cheap to make: the writer's time goes in writing
    return Fact("hazard", f"{seed}:{n}", {"n": n, "data": data, "sha256": hashlib.sha256(data.encode()).hexdigest()},
                f"world-{seed % 3}")


def scribble(spec: str, seed: int) -> None:
    from antifragile_pddl.store import open_store

    rng = random.Random(seed)
    with open_store(spec) as store:
        n = 0
        while True:
            fact = payload_fact(rng, n, seed)
            store.learn("kill", f"agent-{seed}", "scribble", fact)
            print(json.dumps({"key": fact.key}), flush=True)  # committed
            n += 1


if __name__ == "__main__":
    scribble(sys.argv[1], int(sys.argv[2]))


def open_at_once(spec: str, writer: int, start_at: float) -> str:
    """Open a store (new: created by whoever comes first) at ``start_at``, learn one fact;
    '' or the error."""
    from antifragile_pddl.agent.memory import Fact
    from antifragile_pddl.store import open_store

    time.sleep(max(0.0, start_at - time.time()))
    try:
        with open_store(spec) as store:
            store.learn(DOMAIN, f"agent-{writer}", "open", Fact("avoid", "everyone", {}, ""))
            store.learn(DOMAIN, f"agent-{writer}", "open", Fact("avoid", f"mine-{writer}", {}, ""))
        return ""
    except Exception:
        return traceback.format_exc()
