"""The nonlinear level: the ALE fluid-structure system, its march in ``eps`` and the
surface onsets along it."""

__all__: list[str] = []
