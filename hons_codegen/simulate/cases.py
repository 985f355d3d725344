"""The Monte Carlo cases of a deployment: x(0) in its box, plant parameters in their ranges, noise.

Every draw of case k comes from ``SeedSequence([seed, k, stream])`` and nothing else (stream 0: x(0)
and parameters, stream 1: noise), so one case can be
replayed exactly (``simulate --case K --seed S``) and the results do not depend on how cases were
split over workers.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace

import numpy as np

from hons_codegen.spec.deployment_section import Deployment


@dataclass(frozen=True)
class Case:
    index: int
    x0: tuple[float, ...]
    params: dict[str, float]  # plant parameters of this case (all of plant.params)

    def as_dict(self) -> dict:
        return {"index": self.index, "x0": list(self.x0), "params": dict(self.params)}


@dataclass(frozen=True)
class Scale:
    """A deployment set scaled: each factor multiplies one perturbation of the stated set.

    The draws of a case do not change with the factors: a scaled case is the stated case with its
    noise multiplied, its x(0) and parameters moved away from the centre of their box and ranges,
    its disturbance multiplied, its period multiplied; ``delay`` replaces the stated delay (in
    samples). So a margin is a property of the same seeded cases, not of a new draw.
    """

    noise: float = 1.0
    uncertainty: float = 1.0
    x0_box: float = 1.0
    disturbance: float = 1.0
    dt: float = 1.0
    delay: int | None = None

    def is_stated(self) -> bool:
        return self == Scale()

    def as_dict(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self) if getattr(self, f.name) != f.default}

    def option(self) -> str:
        """The text of ``--scale`` that selects this set ("" for the stated one)."""
        d = self.as_dict()
        together = {getattr(self, k) for k in JOINT}
        if len(together) == 1 and together != {1.0}:
            d = {"joint": together.pop(), **{k: v for k, v in d.items() if k not in JOINT}}
        return ",".join(f"{k}={v:.6g}" for k, v in d.items())

    @staticmethod
    def parse(text: str) -> Scale:
        """``noise=1.5,delay=2`` -> Scale; ``joint=F`` scales noise, uncertainty, x0_box and disturbance."""
        out = Scale()
        for part in filter(None, (p.strip() for p in text.split(","))):
            key, sep, value = part.partition("=")
            key = key.strip()
            if not sep or key not in {*(f.name for f in fields(Scale)), "joint"}:
                raise ValueError(f"expected KIND=FACTOR with KIND one of noise, uncertainty, x0_box, disturbance, "
                                 f"dt, delay, joint; got {part!r}")
            try:
                v = int(value) if key == "delay" else float(value)
            except ValueError:
                raise ValueError(f"{key}: expected a {'whole number of samples' if key == 'delay' else 'number'}, "
                                 f"got {value.strip()!r}") from None
            if key == "delay":
                if not 0 <= v <= MAX_DELAY:
                    raise ValueError(f"delay: expected 0 to {MAX_DELAY} samples, got {v}")
            elif not (np.isfinite(v) and 0 < v <= 1000):
                raise ValueError(f"{key}: expected a factor > 0 and <= 1000, got {value.strip()}")
            out = joint(v, out) if key == "joint" else replace(out, **{key: v})
        return out


STATED = Scale()  # the deployment set as the spec states it
MAX_DELAY = 8  # the run loop's HONS_SIM_MAX_DELAY
JOINT = ("noise", "uncertainty", "x0_box", "disturbance")  # what "all of them scaled together" scales


def joint(factor: float, base: Scale | None = None) -> Scale:
    return replace(base or Scale(), **{k: factor for k in JOINT})


def scaled_case(case: Case, dep: Deployment, scale: Scale) -> Case:
    """The case with x(0) and the uncertain parameters moved ``scale`` times as far from the centres."""
    if scale.x0_box == 1.0 and scale.uncertainty == 1.0:
        return case
    x0 = tuple((lo + hi) / 2 + scale.x0_box * (v - (lo + hi) / 2)
               for v, (lo, hi) in zip(case.x0, dep.x0_box, strict=True))
    params = dict(case.params)
    for name, (lo, hi) in dep.uncertainty.items():
        params[name] = (lo + hi) / 2 + scale.uncertainty * (params[name] - (lo + hi) / 2)
    return Case(case.index, x0, params)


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


def noise_for(dep: Deployment, seed: int, index: int, samples: int, scaled: bool = True) -> np.ndarray | None:
    """Measurement noise of case ``index``: (samples, n) normal draws scaled per state; None if none.

    ``scaled=False`` gives the standard normal draws alone (the run loop multiplies each column by
    its std, which saves a pass over the array)."""
    if not any(s > 0 for s in dep.noise_std):
        return None
    draws = _rng(seed, index, 1).standard_normal((samples, len(dep.noise_std)))
    return draws * np.asarray(dep.noise_std, dtype=float) if scaled else draws


def draw_cases(dep: Deployment, nominal: dict[str, float], seed: int, count: int) -> list[Case]:
    return [draw_case(dep, nominal, seed, k) for k in range(count)]


def widened(dep: Deployment, factor: float) -> dict[str, tuple[float, float]]:
    """The uncertainty ranges with their half-widths times ``factor`` about their centres (what
    ``Scale.uncertainty`` does to a drawn case's parameters)."""
    return {k: ((lo + hi) / 2 - factor * (hi - lo) / 2, (lo + hi) / 2 + factor * (hi - lo) / 2)
            for k, (lo, hi) in dep.uncertainty.items()}
