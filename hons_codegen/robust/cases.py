"""The Monte Carlo cases of a deployment: x(0) in its box, plant parameters in their ranges, noise.

Every draw of case k comes from ``SeedSequence([seed, k, stream])`` and nothing else (stream 0: x(0)
and parameters, stream 1: noise), so one case can be
replayed exactly (``simulate --case K --seed S``) and the results do not depend on how cases were
split over workers.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hons_codegen.spec.deployment_section import Deployment


@dataclass(frozen=True)
class Case:
    index: int
    x0: tuple[float, ...]
    params: dict[str, float]  # plant parameters of this case (all of plant.params)

    def as_dict(self) -> dict:
        return {"index": self.index, "x0": list(self.x0), "params": dict(self.params)}


def _rng(seed: int, index: int, stream: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence([int(seed), int(index), stream]))


def draw_case(dep: Deployment, nominal: dict[str, float], seed: int, index: int) -> Case:
    """x(0) uniform in the box, each uncertain parameter uniform in its range, others nominal."""
    rng = _rng(seed, index, 0)
    x0 = tuple(float(rng.uniform(lo, hi)) if hi > lo else float(lo) for lo, hi in dep.x0_box)
    params = dict(nominal)
    for name in sorted(dep.uncertainty):
        lo, hi = dep.uncertainty[name]
        params[name] = float(rng.uniform(lo, hi)) if hi > lo else float(lo)
    return Case(index, x0, params)


def noise_for(dep: Deployment, seed: int, index: int, samples: int) -> np.ndarray | None:
    """Measurement noise of case ``index``: (samples, n) normal draws scaled per state; None if none."""
    if not any(s > 0 for s in dep.noise_std):
        return None
    rng = _rng(seed, index, 1)
    return rng.standard_normal((samples, len(dep.noise_std))) * np.asarray(dep.noise_std, dtype=float)


def draw_cases(dep: Deployment, nominal: dict[str, float], seed: int, count: int) -> list[Case]:
    return [draw_case(dep, nominal, seed, k) for k in range(count)]
