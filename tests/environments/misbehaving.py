"""An environment that answers the handshake, then breaks the protocol one way (plain Python).

    python misbehaving.py HOW PROBLEM_FILE

HOW: truncated (half a JSON object), unknown-verb, wrong-types, unknown-atom, silent (says
nothing, and leaves a child of its own asleep), exits (dies), digest (plays another problem).
"""

import hashlib
import json
import subprocess
import sys
import time

BROKEN = {
    "truncated": '{"verb": "mission", "atoms": ["(at bay)"',
    "unknown-verb": '{"verb": "teleport", "atoms": []}',
    "wrong-types": '{"verb": "mission", "atoms": "(at bay)"}',
    "unknown-atom": '{"verb": "mission", "atoms": ["(at bay)", "(flying bay)"]}',
}


def main():
    how, problem = sys.argv[1], sys.argv[2]
    digest = "sha256:" + hashlib.sha256(open(problem, "rb").read()).hexdigest()
    for line in sys.stdin:
        request = json.loads(line)
        if request["verb"] == "hello":
            wrong = how == "digest"
            print(json.dumps({"verb": "hello", "protocol": 1, "domain": "warehouse",
                              "problem": "sha256:0" if wrong else digest}), flush=True)
            continue
        if how == "silent":
            subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
            time.sleep(60)
        if how == "exits":
            print("the world ended", file=sys.stderr)
            return 1
        print(BROKEN[how], flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
