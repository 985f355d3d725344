"""The search: Optuna's seeded TPE sampler over the log-scaled space, every trial a robust run.

A trial's score is the worst tracking error over the cases when none violates a constraint and
no case spends more than ``max_saturation`` of its samples at the actuator limit (Theorem 1's
argument does not cover saturated intervals, and a loop that chatters between +-u_max is no
design for hardware); otherwise a penalty above every feasible score that still orders the
rest (saturating designs before violating ones; fewer violating cases, runs that last longer).
A feasible design whose worst constraint margin is below ``min_margin`` pays for the shortfall
(MARGIN_WEIGHT per unit): a design that grazes a bound on the search cases fails on fresh ones,
since noise and sampling near a bound are where the loop breaks. The spec's own design is the
first trial.

With a margin M > 1 (``tune --margin``, default 1.5) a design must also have no violating case
with the noise, the uncertainty half-widths, the x(0) box and the disturbance all M times the
stated ones (the same cases, ``simulate.cases.Scale``), and its g_lower must hold over the widened
uncertainty range (Assumption 1); the error it is scored by is the stated set's. A design that
passes the stated set but not the scaled one ranks between the feasible and the saturating ones.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from hons_codegen.robust.runner import Runner
from hons_codegen.simulate.cases import joint
from hons_codegen.simulate.evaluate import CaseResult
from hons_codegen.tune.space import Space

PENALTY = 1e3
MAX_SATURATION = 0.05  # default: at most 5% of a case's samples at the actuator limit
MIN_MARGIN = 0.02  # default: the worst distance to a bound a design is not charged for
MARGIN_WEIGHT = 10.0
MARGIN = 1.5  # default tune --margin: every amplitude of the set 1.5 times the stated one


@dataclass(frozen=True)
class Limits:
    max_saturation: float = MAX_SATURATION
    min_margin: float = MIN_MARGIN
    margin: float = 1.0  # joint factor the design must also survive (1: the stated set only)
    g_floor: float = math.inf  # the least g_n over the widened uncertainty range: g_lower must not exceed it


@dataclass
class Trial:
    number: int
    values: dict[str, float]
    design: dict
    score: float
    violating: int
    error_max: float
    error_rms: float
    max_abs_u: float
    saturated_fraction: float
    margin: float
    limits: Limits = Limits()
    margin_violating: int | None = None  # cases violating with the set scaled by limits.margin (None: not run)

    @property
    def stated_feasible(self) -> bool:
        return (self.violating == 0 and math.isfinite(self.error_max)
                and self.saturated_fraction <= self.limits.max_saturation)

    @property
    def g_ok(self) -> bool:
        return float(self.design.get("g_lower", 0.0)) <= self.limits.g_floor * (1 + 1e-12)

    @property
    def feasible(self) -> bool:
        if not self.stated_feasible or not self.g_ok:
            return False
        return self.limits.margin <= 1.0 or self.margin_violating == 0

    def as_dict(self) -> dict:
        f = lambda v: v if math.isfinite(v) else "inf"  # noqa: E731
        return {"trial": self.number, "values": self.values, "score": f(self.score), "violating_cases": self.violating,
                "error_max": f(self.error_max), "error_rms": f(self.error_rms), "max_abs_u": f(self.max_abs_u),
                "saturated_fraction": self.saturated_fraction, "worst_margin": f(self.margin),
                "margin_violating_cases": self.margin_violating, "g_lower_covered": self.g_ok,
                "feasible": self.feasible}


def score(results: list[CaseResult], horizon: float, limits: Limits = Limits()) -> float:
    viol = sum(r.violated for r in results)
    worst = max(r.error_max for r in results)
    sat = max(r.saturated_fraction for r in results)
    margin = min(r.margin for r in results)
    if viol == 0 and math.isfinite(worst):
        if sat > limits.max_saturation:
            return 0.5 * PENALTY * (1.0 + sat)
        return worst + MARGIN_WEIGHT * max(0.0, limits.min_margin - margin)
    lasted = sum(min(r.t_end / horizon, 1.0) for r in results) / len(results)
    return PENALTY * (1.0 + viol / len(results) + (1.0 - lasted))


def summarize(number: int, values: dict, design: dict, results: list[CaseResult], horizon: float,
              limits: Limits = Limits(), scaled: list[CaseResult] | None = None) -> Trial:
    t = Trial(number, values, design, score(results, horizon, limits), sum(r.violated for r in results),
              max(r.error_max for r in results), max(r.error_rms for r in results),
              max(r.max_abs_u for r in results), max(r.saturated_fraction for r in results),
              min(r.margin for r in results), limits,
              None if scaled is None else sum(r.violated for r in scaled))
    if t.stated_feasible and not t.feasible:  # the stated set passes, the widened one does not
        t.score = 0.25 * PENALTY * (1.0 + (t.margin_violating or 0) / len(results) + (0.0 if t.g_ok else 1.0))
    return t


def evaluate(runner: Runner, seed: int, indices: list[int], design: dict, limits: Limits, number: int,
             values: dict, horizon: float, label: str) -> Trial:
    """A design on the stated cases and, when it passes them, on the same cases scaled by the margin."""
    results = runner.run(seed, indices, design=design, label=label)
    t = summarize(number, values, design, results, horizon, limits)
    if limits.margin > 1.0 and t.stated_feasible:
        scaled = runner.run(seed, indices, design=design, label=f"{label} x{limits.margin:g}",
                            scale=joint(limits.margin))
        t = summarize(number, values, design, results, horizon, limits, scaled)
    return t


@dataclass
class SearchResult:
    trials: list[Trial] = field(default_factory=list)

    @property
    def best(self) -> Trial:
        return min(self.trials, key=lambda t: t.score)

    def front(self) -> list[Trial]:
        """Feasible trials not dominated in (worst error, max |u|): the trade-off a user picks from."""
        feas = sorted((t for t in self.trials if t.feasible), key=lambda t: (t.error_max, t.max_abs_u))
        out: list[Trial] = []
        for t in feas:
            if not out or t.max_abs_u < out[-1].max_abs_u:
                out.append(t)
        return out


def search(space: Space, runner: Runner, seed: int, cases: int, budget: int, horizon: float,
           progress: bool = True, limits: Limits = Limits()) -> SearchResult:
    import optuna

    from hons_codegen.progress import bar as progress_bar

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    sampler = optuna.samplers.TPESampler(seed=seed, n_startup_trials=max(5, min(20, budget // 4)), multivariate=True)
    study = optuna.create_study(direction="minimize", sampler=sampler)
    base = space.baseline()
    if base is not None:
        study.enqueue_trial(base)
    out = SearchResult()
    indices = list(range(cases))
    bar = progress_bar(budget, "tune", "trial", progress)
    try:
        for _ in range(budget):
            trial = study.ask()
            values = {k: trial.suggest_float(k, lo, hi, log=True) for k, (lo, hi) in sorted(space.ranges.items())}
            design = space.design(values)
            t = evaluate(runner, seed, indices, design, limits, trial.number, values, horizon, f"trial {trial.number}")
            study.tell(trial, t.score)
            out.trials.append(t)
            bar.update(1)
            bar.set_postfix(best=f"{out.best.score:.4g}")
    finally:
        bar.close()
    return out
