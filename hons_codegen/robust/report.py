"""The robustness report: worst cases over the set, and the judgement against the spec."""

from __future__ import annotations

import numpy as np

from hons_codegen.reports import json_safe
from hons_codegen.simulate.cases import Case
from hons_codegen.simulate.evaluate import CaseResult
from hons_codegen.spec.model import Spec


def _num(v: float) -> float | str:
    return json_safe(float(v))  # the report contract's one rule for numbers


def aggregate(spec: Spec, seed: int, cases: list[Case], results: list[CaseResult], wall_s: float) -> dict:
    """Top-level figures are worst cases over the set; ``mean`` holds the averages for context."""
    dep = spec.deployment
    assert dep is not None
    violating = [r for r in results if r.violated]
    err = np.array([r.error_max for r in results])
    worst = max(results, key=lambda r: (r.violated, r.error_max, -r.margin))
    case = cases[results.index(worst)]
    finite_err = err[np.isfinite(err)]
    return {
        "spec": spec.file, "name": spec.name, "seed": seed,
        "deployment": {"dt": dep.dt, "u_max": dep.u_max, "noise_std": list(dep.noise_std),
                       "x0_box": [list(b) for b in dep.x0_box], "delay": dep.delay,
                       "disturbance": str(dep.disturbance),
                       "uncertainty": {k: list(v) for k, v in dep.uncertainty.items()},
                       "error_after": dep.error_after, "horizon": spec.simulation.horizon},
        "cases": len(results),
        "violating_cases": len(violating),
        "violating_indices": [r.index for r in violating][:100],
        "worst_margin": _num(min(r.margin for r in results)),
        "error_max": _num(float(err.max())),
        "error_rms": _num(max(r.error_rms for r in results)),
        "max_abs_u": _num(max(r.max_abs_u for r in results)),
        "saturated_fraction": max(r.saturated_fraction for r in results),
        "mean": {"error_max": _num(float(finite_err.mean())) if finite_err.size else "inf",
                 "saturated_fraction": float(np.mean([r.saturated_fraction for r in results]))},
        "worst_case": {**case.as_dict(), **{k: (_num(v) if isinstance(v, float) else v)
                                             for k, v in worst.as_dict().items() if k != "index"},
                       "replay": f"hons-codegen simulate {spec.file} --case {case.index} --seed {seed}"},
        "wall_s": wall_s,
    }


def judge(spec: Spec, report: dict) -> list[dict]:
    """Expectations of a robust run: no violating case; error and |u| limits where the spec gives them."""
    dep = spec.deployment
    assert dep is not None
    out = [{"name": "violating_cases", "expected": 0, "measured": report["violating_cases"],
            "passed": report["violating_cases"] == 0}]
    if dep.error_max is not None:
        e = report["error_max"]
        out.append({"name": f"error_max (t >= {dep.error_after:g}, worst case)", "expected": f"<= {dep.error_max}",
                    "measured": e, "passed": isinstance(e, float) and e <= dep.error_max})
    mu = spec.simulation.expect.max_abs_u
    if mu is not None:
        out.append({"name": "max_abs_u (worst case)", "expected": f"<= {mu}", "measured": report["max_abs_u"],
                    "passed": isinstance(report["max_abs_u"], float) and report["max_abs_u"] <= mu})
    return out
