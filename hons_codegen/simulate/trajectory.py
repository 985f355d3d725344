"""The trajectory every engine returns: one table of samples, how the run ended, and its cost."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from hons_codegen.reports import json_safe

STATUSES = ("completed", "boundary_exit", "divergence", "stall", "step_cap", "wall_cap", "nonfinite")


@dataclass
class Trajectory:
    engine: str  # "casadi-cvodes" or "c-dopri5"
    mode: str  # "continuous" or "sampled"
    dt: float | None  # sample period (sampled mode)
    columns: list[str]
    data: np.ndarray  # one row per sample, see plant.columns
    status: str  # one of STATUSES
    stop: dict | None = None  # where a run that did not complete stopped: t, state, value, lower, upper
    stats: dict = field(default_factory=dict)
    wall_s: float = 0.0
    measures: dict | None = None  # sampled C runs: what the run loop measured itself (robust's figures)

    def col(self, name: str) -> np.ndarray:
        return self.data[:, self.columns.index(name)]

    @property
    def t(self) -> np.ndarray:
        return self.data[:, 0]


def json_number(v: float) -> float | str:
    """JSON has no infinity: unbounded sides are reported as the strings '-inf' / 'inf' (the
    report contract's rule, ``reports.json_safe``)."""
    return json_safe(float(v))
