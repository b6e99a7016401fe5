"""afplan: antifragile goal-driven planning agents authored in PDDL."""

__version__ = "0.1.0"
