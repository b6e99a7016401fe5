"""Test stand-in: a few of the metrics, from the trace."""


def mission_metrics(events, authored):
    out = {}
    for e in events:
        if e["type"] == "mission":
            m = out.setdefault(e["number"], {"number": e["number"], "name": e["name"], "achieved": False,
                                             "steps": 0, "hazards": 0, "replans": 0, "planning_s": 0.0,
                                             "attempts": 0})
            m["attempts"] += 1
        elif e["type"] == "step":
            out[e["mission"]]["steps"] += 1
        elif e["type"] == "hazard":
            out[e["mission"]]["hazards"] += 1
        elif e["type"] == "plan":
            out[e["mission"]]["replans"] += 1
            out[e["mission"]]["planning_s"] += e.get("planner_s") or 0.0
        elif e["type"] == "goal_achieved":
            out[e["mission"]]["achieved"] = True
    return list(out.values())
