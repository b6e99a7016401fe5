"""How far the analysis explores by default (``--state-limit``): one home for the one-step
state graph, the deep analysis's outcome graphs and the policy searches' budget."""

DEFAULT_STATE_LIMIT = 300_000
