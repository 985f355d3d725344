"""The calibration's one-case decision gives the adaptive answers: on designs drawn from tune's own
search space for the deployed Example 1, wherever the first case alone chose one RK4 step per
sample, every case of a trial run with it agrees with the adaptive DOPRI5 run of the same case to
the stated tolerance (the same verdicts); where it declined, the three-case calibration decides as
before; a set one RK4 step does not follow (the tuned design's x(0) box and noise 16 times) is not
taken on one case."""

from __future__ import annotations

import math
import random
from pathlib import Path

import pytest

from hons_codegen.derive.load import load_spec_bytes
from hons_codegen.simulate.cases import STATED, Scale, draw_case
from hons_codegen.simulate.evaluate import CALIBRATION_CASES, QUICK_TOLERANCE, TOLERANCE, Evaluator, _difference
from hons_codegen.tune.command import for_evaluation
from hons_codegen.tune.space import Space

ROOT = Path(__file__).resolve().parents[1]
DEPLOY = ROOT / "examples" / "deploy" / "example1.yaml"
TUNED = ROOT / "examples" / "tuned" / "example1.yaml"
SEED = 1


def _evaluation(path: Path):
    raw = for_evaluation(path.read_text()).encode()
    return load_spec_bytes(str(path), raw)


@pytest.fixture(scope="module")
def deployed():
    spec = _evaluation(DEPLOY)
    ev = Evaluator(spec)
    yield spec, ev
    ev.close()


def _designs(spec, n: int) -> list[dict]:
    space = Space.of(spec)
    rng = random.Random(2026)
    out = [space.design(space.baseline())] if space.baseline() else []
    while len(out) < n:
        vals = {k: math.exp(rng.uniform(math.log(lo), math.log(hi))) for k, (lo, hi) in sorted(space.ranges.items())}
        out.append(space.design(vals))
    return out


def _adaptive_and_rk4(ev: Evaluator, design: dict | None, cases: int, scale: Scale = STATED, substeps: int = 1):
    nominal = {k: float(v) for k, v in ev.spec.plant_params.items()}
    pairs = []
    for k in range(cases):
        c = draw_case(ev.dep, nominal, SEED, k)
        pairs.append((ev._measure(c, SEED, design, scale, "dopri5", 1), ev._measure(c, SEED, design, scale, "rk4",
                                                                                     substeps)))
    return pairs


def test_one_case_decisions_give_the_adaptive_answers(deployed):
    spec, ev = deployed
    quick = full = 0
    for design in _designs(spec, 8):
        how = ev.calibrate(SEED, design)
        pairs = _adaptive_and_rk4(ev, design, 12)
        if "one case decides" in how["reason"]:
            quick += 1
            assert how["method"] == "rk4" and how["substeps"] == 1
            assert _difference(*pairs[0]) <= QUICK_TOLERANCE
            # every case of a trial (12 here) as the adaptive method gives it, to the tolerance, same verdicts
            assert max(_difference(a, b) for a, b in pairs) <= TOLERANCE
        else:
            full += 1
            assert _difference(*pairs[0]) > QUICK_TOLERANCE
            if how["method"] == "rk4":  # the three-case rule as before
                m = how["substeps"]
                got = pairs if m == 1 else _adaptive_and_rk4(ev, design, CALIBRATION_CASES, substeps=m)
                assert max(_difference(a, b) for a, b in got[:CALIBRATION_CASES]) <= TOLERANCE
    assert quick >= 4  # the fast path is what the search takes on this example


def test_a_set_rk4_does_not_follow_is_not_decided_on_one_case():
    spec = _evaluation(TUNED)
    ev = Evaluator(spec)
    try:
        wide = Scale(x0_box=16.0, noise=16.0)
        how = ev.calibrate(SEED, None, wide)
        a, b = _adaptive_and_rk4(ev, None, 1, wide)[0]
        assert _difference(a, b) > 1e6 * TOLERANCE  # far from either rule's edge
        assert "one case decides" not in how["reason"]
        assert how["method"] == "dopri5" or how["substeps"] > 1
    finally:
        ev.close()


def test_quick_decision_counts_one_adaptive_run(monkeypatch):
    """A design the first case decides costs one adaptive run and one RK4 run, which is the case's run."""
    spec = _evaluation(TUNED)
    ev = Evaluator(spec)
    try:
        calls = []
        run = ev.sim.run

        def counted(*args, **kw):
            calls.append(kw.get("method"))
            return run(*args, **kw)

        monkeypatch.setattr(ev.sim, "run", counted)
        got = [ev.run_index(k, SEED) for k in range(4)]
        assert "one case decides" in ev.choice(SEED)["reason"]
        assert calls == ["dopri5", "rk4", "rk4", "rk4", "rk4"]
        fresh = Evaluator(spec)
        try:
            fresh.choice(SEED)
            fresh._calibrated.clear()
            assert got == [fresh.run_index(k, SEED) for k in range(4)]
        finally:
            fresh.close()
    finally:
        ev.close()
