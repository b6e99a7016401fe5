"""Fragility analysis: the paper's definitions of fragile, robust and resilient made executable.

The pipeline, one module per stage:

- ``system``: what is analysed -- the missions T_G, the hazards H, the action set
  under consideration (visible only, visible plus unlocked hidden actions, all);
- ``ground``: the compiled task and the hazard schemas as integer-encoded ground
  actions and hazards, with a fast successor generator;
- ``graph``: the reachable state graph S_Act and the ground hazard transitions H;
- ``classify``: plan and system classification, exactly per the definitions, with witnesses;
- ``unlock``: minimal unlock sets (the paper's open problem), exact and planner-based;
- ``planned``: what the planner still answers when the state space is too large;
- ``analyze``: the whole analysis of one system, as ``afplan classify`` runs it;
- ``oracle``: the brute-force oracle straight from the definitions (for tests).

See docs/analysis.md for the conventions and their reasons.
"""
