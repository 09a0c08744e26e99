"""The questions asked of the levels: every level on one question, the cheapest adequate
level for an experiment, the inverse problem, parameter sweeps and how far marches get."""

__all__: list[str] = []
