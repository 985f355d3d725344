"""Margins of a deployed loop: how far each perturbation of the deployment set can grow.

A linear loop has gain, phase and delay margins; the sampled, saturated, nonlinear loop here has
their empirical equivalents: for each perturbation of the stated set (the noise std, the
half-width of every uncertainty range, the x(0) box, the disturbance's amplitude, the delay, the
sample period) and for the four amplitudes scaled together (``joint``), the largest factor at
which none of the seeded cases violates. The cases are the same at every factor (``Scale``), so
the answer is about one set of draws made larger, found by doubling from 1 and then bisection on a
log scale until the first failing factor is within ``resolution`` of the answer.

Pass/fail need not be monotone in the factor: the answer is the largest factor the search saw
pass with every factor it tried below also passing, and ``levels`` lists every factor tried.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace

from hons_codegen.simulate.cases import JOINT, Scale, joint
from hons_codegen.spec.deployment_section import Deployment

KINDS = ("noise", "uncertainty", "x0_box", "disturbance", "delay", "dt", "joint")
RESOLUTION = 0.05
FACTORS = (1.0, 8.0)
DELAYS = (0, 1, 2)  # samples


@dataclass(frozen=True)
class Level:
    """The seeded cases at one factor: how many violate, and the first one that does."""

    factor: float
    violating: int
    cases: int
    first_violating: int | None

    def as_dict(self) -> dict:
        return {"factor": self.factor, "violating": self.violating, "cases": self.cases,
                "fraction": self.violating / self.cases if self.cases else 0.0}


Evaluate = Callable[[Scale, str], Level]  # (the scaled set, a label for progress) -> its level


def present(dep: Deployment) -> dict[str, bool]:
    """Which perturbations the stated set has (a zero one has nothing to scale)."""
    amp = {"noise": any(s > 0 for s in dep.noise_std),
           "uncertainty": any(hi > lo for lo, hi in dep.uncertainty.values()),
           "x0_box": any(hi > lo for lo, hi in dep.x0_box),
           "disturbance": dep.disturbance != 0}
    return {**amp, "delay": True, "dt": True, "joint": any(amp.values())}


def scale_for(kind: str, factor: float) -> Scale:
    if kind == "joint":
        return joint(factor)
    if kind == "delay":
        return Scale(delay=int(factor))
    return Scale(**{kind: factor})


def search_factor(kind: str, evaluate: Evaluate, lo: float = FACTORS[0], hi: float = FACTORS[1],
                  resolution: float = RESOLUTION, stated: Level | None = None) -> dict:
    """The largest factor in [lo, hi] with no violating case, to ``resolution`` (relative)."""
    levels: dict[float, Level] = {}

    def at(f: float) -> Level:
        if f not in levels:
            lv = stated if (stated is not None and f == 1.0) else evaluate(scale_for(kind, f), f"{kind} x{f:.3g}")
            levels[f] = replace(lv, factor=f)
        return levels[f]

    passed, failed = None, None
    if at(lo).violating:  # the set at the low end already fails: look below it, down to lo / 8
        failed, f = lo, lo / 2
        while f >= lo / 8 and at(f).violating:
            failed, f = f, f / 2
        passed = f if f >= lo / 8 else None
    else:
        passed, f = lo, min(2 * lo, hi)
        while f <= hi and not at(f).violating:
            passed = f
            if f >= hi:
                break
            f = min(2 * f, hi)
        failed = None if passed >= hi else f
    while passed is not None and failed is not None and failed / passed > 1 + resolution:
        mid = math.sqrt(passed * failed)
        if at(mid).violating:
            failed = mid
        else:
            passed = mid
    return _result(kind, passed, failed, levels, resolution, lo, hi)


def search_delay(evaluate: Evaluate, stated_delay: int, stated: Level | None = None,
                 delays: tuple[int, ...] = DELAYS) -> dict:
    """The largest delay in samples (of 0, 1, 2) at which it and every shorter one pass."""
    levels: dict[float, Level] = {}
    passed = failed = None
    for d in delays:
        lv = stated if (stated is not None and d == stated_delay) else evaluate(Scale(delay=d), f"delay {d}")
        levels[float(d)] = lv = replace(lv, factor=float(d))
        if lv.violating:
            failed = d
            break
        passed = d
    out = _result("delay", passed, failed, levels, 0.0, delays[0], delays[-1])
    out["unit"] = "samples"
    out["verdict"] = ("fails without a delay" if passed is None else
                      f"passes with every delay up to {passed} sample(s)" if failed is None else
                      f"passes with a delay of {passed} sample(s), fails at {failed}")
    out["stated"] = stated_delay
    return out


def _result(kind: str, passed: float | None, failed: float | None, levels: dict[float, Level], resolution: float,
            lo: float, hi: float) -> dict:
    first = levels[failed] if failed is not None else None
    if passed is None:
        verdict = f"fails at every factor tried, down to {min(levels):.3g}"
    elif passed < lo:
        verdict = f"the stated set fails: passes only at {passed:.3g}x"
    elif failed is None:
        verdict = f"passes up to the largest factor tried ({hi:g}): the margin is at least that"
    else:
        verdict = f"passes at {passed:.3g}x, fails at {failed:.3g}x"
    return {"kind": kind, "factor": passed, "first_failing": failed, "resolution": resolution,
            "cases": next(iter(levels.values())).cases if levels else 0,
            "failing_case": None if first is None else first.first_violating,
            "below_stated": passed is not None and passed < lo if kind != "delay" else passed is None,
            "verdict": verdict, "levels": [levels[f].as_dict() for f in sorted(levels)]}


def margins(dep: Deployment, evaluate: Evaluate, stated: Level, kinds: tuple[str, ...] = KINDS,
            factor_range: tuple[float, float] = FACTORS, resolution: float = RESOLUTION,
            delays: tuple[int, ...] = DELAYS) -> dict:
    """Every margin the stated set has; an absent perturbation is reported as absent, not run."""
    have = present(dep)
    out: dict[str, dict] = {}
    for kind in kinds:
        if not have[kind]:
            out[kind] = {"kind": kind, "factor": None, "first_failing": None, "resolution": resolution,
                         "cases": stated.cases, "failing_case": None, "below_stated": False, "levels": [],
                         "verdict": "not in the deployment set (zero): nothing to scale"}
        elif kind == "delay":
            out[kind] = search_delay(evaluate, dep.delay, stated, delays)
        else:
            out[kind] = search_factor(kind, evaluate, factor_range[0], factor_range[1], resolution,
                                      stated if factor_range[0] == 1.0 else None)
    if "joint" in out:
        out["joint"]["scales"] = [k for k in JOINT if have[k]]
    return out


def replay(spec_file: str, seed: int, kind: str, factor: float | None, case: int | None) -> str | None:
    """The command that replays a margin's failing case at its first failing factor."""
    if factor is None or case is None:
        return None
    return f"hons-codegen simulate {spec_file} --case {case} --seed {seed} --scale {scale_for(kind, factor).option()}"
