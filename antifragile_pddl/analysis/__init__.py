"""Fragility analysis: the paper's definitions of fragile, robust and resilient made executable.

The pipeline, one module per stage:

- ``system``: what is analysed -- the missions T_G, the hazards H, the action set
  under consideration (visible only, visible plus unlocked hidden actions, all);
- ``ground``: the compiled task and the hazard schemas as ground actions and hazards;
- ``encoding``: states as ints (packed fields for exactly-one predicates, bits for the rest);
- ``successors``: the fast successor generator;
- ``graph``: the reachable state graph S_Act and the ground hazard transitions H;
- ``verdicts``: plan and system classification, exactly per the definitions, with witnesses;
- ``evaluate``: one action set of one system, explored and classified;
- ``unlock``: minimal unlock sets (the paper's open problem), exact and planner-based;
- ``planned``: what the planner still answers when the state space is too large;
- ``analyze``: the whole analysis of one system, as ``afplan classify`` runs it;
- ``report``: the analysis as JSON and as text;
- ``export``: the state graph as GraphML (``afplan classify --graph``);
- ``deep``: deep resilience (``afplan classify --depth``) -- the nondeterministic state
  graph (each step's outcome set: the action's own successor and the hazards that strike
  on it), k-resilience for k successive hazards, strong-cyclic and strong policies;
- ``policy``: a deep policy as a document (``--policy``) and as a graph (``--graph``);
- ``guarantee``: plans robust or resilient against the declared hazards (``afplan plan --mode``).

The brute-force oracle straight from the definitions lives with the tests
(``tests/analysis/oracle.py``), and so does the validator of deep policies
(``tests/analysis/policy_validator.py``), independent of all of this.

See docs/analysis.md for the conventions and their reasons.
"""
