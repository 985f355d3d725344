"""The spec's ``deployment`` section: the loop the controller will really run in.

A firmware loop samples at a fixed period, its actuator saturates, its sensors are noisy, it may
apply u one sample late, and its plant is not the nominal model. This section states all of
that, so ``robust`` can draw cases from it and ``tune`` can search designs that survive it. It
is validated with the same strictness as the rest of the spec (file, field, line); the resolved
``Deployment`` holds floats, since everything that reads it is numeric.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal

import sympy as sp
from pydantic import BaseModel, ConfigDict, Field

Number = int | float
MAX_CASES = 1_000_000


class _Raw(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)


class RawTuneRange(_Raw):
    """A searched design parameter: log-uniform on [low, high] (both > 0)."""

    low: Number
    high: Number


class RawTune(_Raw):
    """What ``tune`` may change. A parameter left out keeps the spec's design value."""

    search: dict[str, RawTuneRange | Number] = Field(default_factory=dict)


class RawPlantFmu(_Raw):
    """Which variables of a plant FMU (``--plant-fmu``) are x_1..x_n and u; parameters by name."""

    states: list[str]  # the FMU's variables that are x_1..x_n, in order
    u: str  # the FMU's input that is u
    params: dict[str, str] = Field(default_factory=dict)  # plant parameter -> FMU variable (default: same name)
    disturbance: str | None = None  # an FMU parameter that scales deployment.disturbance (default: none)


class RawDeployment(_Raw):
    dt: Number  # sample period of the firmware loop, s
    u_max: Number | None = None  # actuator limit: |u| <= u_max (clamped by the controller)
    noise_std: Number | list[Number] = 0  # measurement noise std, one per state (a number: every state)
    x0_box: list[list[Number] | Number] | Number | None = None  # per state [lo, hi], or +-d around plant.x0
    delay: Literal[0, 1, 2] = 0  # computation delay in samples: u computed from x(t_k) is applied at t_{k+delay}
    disturbance: int | float | str = 0  # additive on dx_n/dt, an expression of t
    uncertainty: dict[str, list[Number]] = Field(default_factory=dict)  # plant parameter -> [lo, hi]
    cases: int = 200  # Monte Carlo cases of `robust` when --cases is not given
    seed: int = 1
    error_after: Number | None = None  # tracking error judged for t >= this (default: simulation.expect)
    error_max: Number | None = None  # robust expectation: worst-case max |y - y_d| after error_after
    tune: RawTune = Field(default_factory=RawTune)
    plant_fmu: RawPlantFmu | None = None  # variable names of a plant FMU (simulate --plant-fmu)


@dataclass(frozen=True)
class PlantFmuNames:
    """The names of x_1..x_n, u, the plant parameters and the disturbance scale in a plant FMU."""

    states: tuple[str, ...]
    u: str
    params: dict[str, str]  # plant parameter -> FMU variable
    disturbance: str | None = None
    declared: bool = True  # False: the defaults (the spec's own names), no deployment.plant_fmu


# design parameters `tune` may search (all per step except r2, g_lower)
TUNABLE = ("lambda1", "lambda2", "sigma", "gamma", "a", "epsilon", "delta", "theta0", "r2", "g_lower")


@dataclass(frozen=True)
class Deployment:
    dt: float
    u_max: float | None
    noise_std: tuple[float, ...]
    x0_box: tuple[tuple[float, float], ...]  # per state; lo == hi where the state is not drawn
    delay: int
    disturbance: sp.Expr  # of t
    uncertainty: dict[str, tuple[float, float]]
    cases: int
    seed: int
    error_after: float
    error_max: float | None
    tune: dict[str, tuple[float, float] | float] = field(default_factory=dict)
    plant_fmu: PlantFmuNames | None = None


def _plant_fmu(raw: RawPlantFmu | None, n: int, params: dict[str, float],
               add: Callable[[tuple, str], None]) -> PlantFmuNames | None:
    if raw is None:
        return None
    base = ("deployment", "plant_fmu")
    if len(raw.states) != n:
        add(base + ("states",), f"expected one FMU variable name per state ({n}), got {len(raw.states)}")
    for i, nm in enumerate(raw.states):
        if not nm.strip():
            add(base + ("states", i), "expected a variable name, got an empty one")
    if len(set(raw.states)) != len(raw.states):
        add(base + ("states",), "a variable name is given twice")
    if not raw.u.strip():
        add(base + ("u",), "expected a variable name, got an empty one")
    for key in raw.params:
        if key not in params:
            known = ", ".join(sorted(params)) or "none (declare them under plant.params)"
            add(base + ("params", key), f"unknown plant parameter '{key}' (known: {known})")
    return PlantFmuNames(states=tuple(raw.states), u=raw.u, params={k: raw.params.get(k, k) for k in params},
                         disturbance=raw.disturbance)


def resolve_deployment(raw: RawDeployment, n: int, x0: tuple[float, ...], params: dict[str, float],
                       horizon: float, default_error_after: float, parse_t: Callable[[tuple, object], sp.Expr],
                       add: Callable[[tuple, str], None]) -> Deployment:
    """Ranges, lengths and names; ``add(path, message)`` records an error at a field."""
    base = ("deployment",)

    def finite(path: tuple, v: Number) -> float:
        f = float(v)
        if not math.isfinite(f):
            add(base + path, f"expected a finite number, got {v}")
            return 0.0
        return f

    def positive(path: tuple, v: Number) -> float:
        f = finite(path, v)
        if not f > 0:
            add(base + path, f"expected a positive number, got {v}")
            return 1.0
        return f

    dt = positive(("dt",), raw.dt)
    if dt > horizon:
        add(base + ("dt",), f"the sample period {dt:g} is longer than the horizon {horizon:g}")
    elif horizon / dt > 5_000_000:
        add(base + ("dt",), f"dt {dt:g} gives more than 5e6 samples over the horizon {horizon:g} s")
    u_max = None if raw.u_max is None else positive(("u_max",), raw.u_max)

    if isinstance(raw.noise_std, list):
        if len(raw.noise_std) != n:
            add(base + ("noise_std",), f"expected one number per state ({n}), got {len(raw.noise_std)}")
        stds = [finite(("noise_std", i), v) for i, v in enumerate(raw.noise_std)][:n]
        stds += [0.0] * (n - len(stds))
    else:
        stds = [finite(("noise_std",), raw.noise_std)] * n
    for i, s in enumerate(stds):
        if s < 0:
            add(base + ("noise_std",) + ((i,) if isinstance(raw.noise_std, list) else ()),
                f"expected a standard deviation >= 0, got {s:g}")

    box: list[tuple[float, float]] = [(v, v) for v in x0]
    if raw.x0_box is not None:
        items = raw.x0_box if isinstance(raw.x0_box, list) else [raw.x0_box] * n
        if len(items) != n:
            add(base + ("x0_box",), f"expected one entry per state ({n}), got {len(items)}")
        for i, item in enumerate(items[:n]):
            path = ("x0_box",) + ((i,) if isinstance(raw.x0_box, list) else ())
            if isinstance(item, list):
                if len(item) != 2:
                    add(base + path, "expected [low, high]")
                    continue
                lo, hi = finite(path, item[0]), finite(path, item[1])
                if lo > hi:
                    add(base + path, f"the box is empty: low {lo:g} > high {hi:g}")
                    continue
                box[i] = (lo, hi)
            else:
                d = finite(path, item)
                if d < 0:
                    add(base + path, f"expected a half-width >= 0, got {d:g}")
                    continue
                box[i] = (x0[i] - d, x0[i] + d)

    unc: dict[str, tuple[float, float]] = {}
    for name, rng in raw.uncertainty.items():
        path = ("uncertainty", name)
        if name not in params:
            known = ", ".join(sorted(params)) or "none (declare them under plant.params)"
            add(base + path, f"unknown plant parameter '{name}' (known: {known})")
            continue
        if len(rng) != 2:
            add(base + path, "expected [low, high]")
            continue
        lo, hi = finite(path, rng[0]), finite(path, rng[1])
        if lo > hi:
            add(base + path, f"the range is empty: low {lo:g} > high {hi:g}")
            continue
        unc[name] = (lo, hi)

    if not 1 <= raw.cases <= MAX_CASES:
        add(base + ("cases",), f"expected 1 to {MAX_CASES} cases, got {raw.cases}")
    if raw.seed < 0:
        add(base + ("seed",), f"expected an integer >= 0, got {raw.seed}")
    error_after = default_error_after if raw.error_after is None else finite(("error_after",), raw.error_after)
    if not 0 <= error_after < horizon:
        add(base + ("error_after",), f"expected 0 <= error_after < horizon ({horizon:g}), got {error_after:g}")
    error_max = None if raw.error_max is None else positive(("error_max",), raw.error_max)

    tune: dict[str, tuple[float, float] | float] = {}
    for key, value in raw.tune.search.items():
        path = ("tune", "search", key)
        if key not in TUNABLE:
            add(base + path, f"'{key}' is not a design parameter tune can search (one of: {', '.join(TUNABLE)})")
            continue
        if isinstance(value, RawTuneRange):
            lo, hi = positive(path + ("low",), value.low), positive(path + ("high",), value.high)
            if lo > hi:
                add(base + path, f"the range is empty: low {lo:g} > high {hi:g}")
                continue
            tune[key] = (lo, hi)
        else:
            tune[key] = positive(path, value)

    disturbance = parse_t(base + ("disturbance",), raw.disturbance)
    return Deployment(dt=dt, u_max=u_max, noise_std=tuple(stds), x0_box=tuple(box), delay=raw.delay,
                      disturbance=disturbance, uncertainty=unc, cases=max(1, min(raw.cases, MAX_CASES)),
                      seed=max(raw.seed, 0), error_after=error_after, error_max=error_max, tune=tune,
                      plant_fmu=_plant_fmu(raw.plant_fmu, n, params, add))
