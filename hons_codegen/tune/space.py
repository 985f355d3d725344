"""The searched design space: which parameters ``tune`` varies, on which log-scaled ranges.

Every positive choice of these parameters keeps the paper's guarantees (Theorem 1), so the
search is free to trade them for sampling robustness; g_lower (a property of the plant,
Assumption 1), theta0, epsilon and r_2 are kept as the spec gives them unless the spec's
``deployment.tune.search`` names them. A searched value applies to every step.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from hons_codegen.spec.model import Spec

PER_STEP = ("lambda1", "lambda2", "sigma", "gamma", "a", "epsilon", "delta", "theta0")
DEFAULT_RANGES = {"lambda1": (0.05, 50.0), "lambda2": (0.05, 50.0), "gamma": (0.1, 100.0), "sigma": (0.05, 10.0),
                  "a": (0.02, 2.0), "delta": (0.2, 100.0)}


def r2_floor(spec: Spec) -> float:
    """r_2 must exceed max(1, (3/2 + p)/P_i) for every step (so that 2k_i > 1)."""
    return float(max(max(sp.Integer(1), (sp.Rational(3, 2) + spec.p) / spec.P(i)) for i in range(spec.n)))


def spec_design(spec: Spec) -> dict:
    """The spec's own design as plain floats: per-step lists and the two scalars."""
    out: dict = {k: [float(v) for v in getattr(spec, k)] for k in PER_STEP}
    out["r2"], out["g_lower"] = float(spec.r2), float(spec.g_lower)
    return out


@dataclass(frozen=True)
class Space:
    ranges: dict[str, tuple[float, float]]  # searched, log-uniform
    fixed: dict[str, float]  # set by the spec's tune section to one value
    base: dict  # the spec's design

    @staticmethod
    def of(spec: Spec) -> Space:
        dep = spec.deployment
        given = dict(dep.tune) if dep is not None else {}
        ranges = {k: v for k, v in DEFAULT_RANGES.items() if k not in given}
        fixed: dict[str, float] = {}
        for k, v in given.items():
            if isinstance(v, tuple):
                ranges[k] = v
            else:
                fixed[k] = float(v)
        if "r2" in ranges:
            lo, hi = ranges["r2"]
            floor = r2_floor(spec) * 1.001
            ranges["r2"] = (max(lo, floor), max(hi, floor * 1.5))
        return Space(ranges, fixed, spec_design(spec))

    def design(self, values: dict[str, float]) -> dict:
        """A full design from searched values (the rest from the spec and the fixed entries)."""
        out = {k: (list(v) if isinstance(v, list) else v) for k, v in self.base.items()}
        for k, v in {**self.fixed, **values}.items():
            out[k] = [float(v)] * len(self.base["lambda1"]) if k in PER_STEP else float(v)
        return out

    def baseline(self) -> dict[str, float] | None:
        """The spec's design as a point of the space, when it lies inside (per-step values equal)."""
        point = {}
        for k, (lo, hi) in self.ranges.items():
            v = self.base[k]
            vals = set(v) if isinstance(v, list) else {v}
            if len(vals) != 1:
                return None
            (x,) = vals
            if not lo <= x <= hi:
                return None
            point[k] = x
        return point
