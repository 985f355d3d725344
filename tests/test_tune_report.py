"""What `tune` reports about what it traded, each held against a computation of its own.

- its verification verdict is verify's result object: the object is mutated and tune follows;
- T (76) before and after: derive.fixedtime's bound of the source and of the written spec;
- the saturated fraction: the time at the actuator limit counted here from the replayed
  trajectory of the chosen design on every fresh case it was checked on;
- the front draws no rejected trial among the feasible ones;
- a whole number of the design stays whole in the written spec (`r2: 3`, not `3.0`).
"""

from __future__ import annotations

import dataclasses
import json
import re
from pathlib import Path

import numpy as np
import pytest

from hons_codegen.derive.fixedtime import settling_bound
from hons_codegen.derive.load import load_spec, load_spec_bytes
from hons_codegen.spec import yaml_source
from hons_codegen.verify import runner as verify_runner
from hons_codegen.verify.registry import FAIL, PASS
from tests.test_robust import SPEC_TEXT, cli

SEED, CASES, VALIDATE = 3, 2, 3
ARGS = ("--budget", "6", "--cases", str(CASES), "--validate", str(VALIDATE), "--workers", "0", "--seed", str(SEED),
        "--margin", "1", "--max-saturation", "0.5")


@pytest.fixture(scope="module")
def tuned(tmp_path_factory) -> dict:
    """One tune run, with verify's result object caught on its way to tune."""
    d = tmp_path_factory.mktemp("tune_report")
    src = d / "src.yaml"
    src.write_text(SPEC_TEXT)
    seen = []
    real = verify_runner.verify_spec

    def spy(path: str, *a, **k):
        seen.append(real(path, *a, **k))
        return seen[-1]

    mp = pytest.MonkeyPatch()
    mp.setattr(verify_runner, "verify_spec", spy)
    try:
        rc, out, err = cli("tune", src, "-o", d / "tuned.yaml", "--json", d / "t.json", "--plots", d / "plots", *ARGS)
    finally:
        mp.undo()
    assert rc in (0, 1), err
    doc = json.loads((d / "t.json").read_text())
    assert doc["chosen"] is not None, out
    return {"rc": rc, "out": out, "doc": doc, "dir": d, "src": src, "verify": seen}


def test_the_verdict_is_verify_s_object(tuned):
    (rep,) = tuned["verify"]
    doc = tuned["doc"]
    assert doc["verify_exit"] == rep.exit_code
    assert tuned["rc"] == (0 if rep.exit_code == 0 else 1)
    assert doc["settling"]["after"]["T_paper_76"] == rep.fixed_time["T_paper_76"]


def test_tune_follows_a_mutated_verify_result(tuned, monkeypatch, tmp_path):
    (rep,) = tuned["verify"]
    victim = next(r for r in rep.results if r.status == PASS)
    results = [dataclasses.replace(r, status=FAIL, detail="failed on purpose") if r is victim else r
               for r in rep.results]
    mutated = dataclasses.replace(rep, results=results, fixed_time={**rep.fixed_time, "T_paper_76": 4242.0})
    assert mutated.exit_code == 1 and rep.exit_code == 0
    monkeypatch.setattr(verify_runner, "verify_spec", lambda path, *a, **k: mutated)
    rc, out, err = cli("tune", tuned["src"], "-o", tmp_path / "t.yaml", "--json", tmp_path / "t.json", "--quiet", *ARGS)
    doc = json.loads((tmp_path / "t.json").read_text())
    assert rc == 1 and doc["verify_exit"] == 1
    assert any(victim.name in line and line.startswith("FAIL") for line in doc["verify_not_passed"])
    assert doc["settling"]["after"]["T_paper_76"] == 4242.0
    assert "4242 s after tuning" in out


def _T76(path: Path) -> float:
    """(76) in floats from the spec's YAML as written, the paper's formulas of Lemma 5, (70) and
    (73) transcribed here (not derive's): P_i = p - p_i + 2, pi_i, lambda_1, lambda_2, then
    T = 1/(lambda_1 eta (1 - r1)) + 1/(lambda_2 eta (r2 - 1))."""
    from fractions import Fraction

    import yaml

    y = yaml.safe_load(path.read_text())
    n = len(y["states"])
    ps = [float(Fraction(str(st["p"]))) for st in y["states"]]
    p = max(ps)
    des, an = y["design"], y.get("analysis", {})
    per = lambda v: [float(v)] * n if not isinstance(v, list) else [float(w) for w in v]  # noqa: E731
    lam1, lam2, sig, r2 = per(des["lambda1"]), per(des["lambda2"]), per(des["sigma"]), float(des["r2"])
    r1, eta, v = float(an.get("r1", 0.5)), float(an.get("eta", 0.5)), per(an.get("v", 1))
    P = [p - pi + 2 for pi in ps]
    pis = [(P[i] / (p + 1)) ** ((p + 1) / P[i]) * (((ps[i] - 1) / (P[i] * v[i])) ** ((ps[i] - 1) / P[i])
                                                   if ps[i] != 1 else 1.0) for i in range(n)]
    l1 = min([(lam1[j] * P[j] / pis[j]) ** r1 for j in range(n)] + [(sig[j] / 2) ** r1 for j in range(n)])
    l2 = min([min(lam2) * P[j] ** r2 / n ** (r2 - 1) for j in range(n)]
             + [(sig[j] / 2) ** r2 / n ** (r2 - 1) for j in range(n)]) / 2 ** (r2 - 1)
    return 1 / (l1 * eta * (1 - r1)) + 1 / (l2 * eta * (r2 - 1))


def test_T76_before_and_after_are_the_paper_s_bound(tuned):
    doc, d = tuned["doc"], tuned["dir"]
    before, after = _T76(tuned["src"]), _T76(d / "tuned.yaml")
    assert before != pytest.approx(after, rel=1e-6)  # the tuning changed the design, so T moved
    assert float(settling_bound(load_spec(str(tuned["src"]))).T) == pytest.approx(before, rel=1e-12)
    assert doc["settling"]["before"]["T_paper_76"] == pytest.approx(before, rel=1e-12)
    assert doc["settling"]["after"]["T_paper_76"] == pytest.approx(after, rel=1e-12)
    line = next(ln for ln in tuned["out"].splitlines() if "fixed-time bound T (76)" in ln)
    assert f"{before:.4g} s before" in line and f"{after:.4g} s after tuning" in line
    head = next(ln for ln in (d / "tuned.yaml").read_text().splitlines() if ln.startswith("# fixed-time bound T (76)"))
    got = [float(v) for v in re.findall(r"T \(76\): (\S+) s \(source design (\S+) s\)", head)[0]]
    assert got == [pytest.approx(after, rel=1e-3), pytest.approx(before, rel=1e-3)], head


def _time_at_limit(t: np.ndarray, u: np.ndarray, u_max: float) -> float:
    """The fraction of [0, horizon] with |u| at u_max, counted from the rows (u held over each)."""
    at = np.isclose(np.abs(u[:-1]), u_max, rtol=1e-9, atol=0.0)
    return float(np.sum(np.diff(t)[at]) / (t[-1] - t[0]))


def test_the_saturated_fraction_is_the_time_at_u_max(tuned):
    from hons_codegen.simulate.cases import draw_case
    from hons_codegen.simulate.evaluate import Evaluator
    from hons_codegen.tune.command import for_evaluation
    from hons_codegen.tune.space import Space

    doc = tuned["doc"]
    chosen = doc["chosen"]
    spec = load_spec_bytes("src.yaml", for_evaluation(SPEC_TEXT).encode())
    design = Space.of(spec).design(chosen["values"])
    ev = Evaluator(spec)
    try:
        counted, biggest = [], 0.0
        for k in range(VALIDATE):
            case = draw_case(spec.deployment, {p: float(v) for p, v in spec.plant_params.items()}, SEED + 1, k)
            how = ev.choice(SEED + 1, design)
            tr = ev.trajectory(case, SEED + 1, design, method=how["method"], substeps=how["substeps"])
            u = tr.col("u")
            counted.append(_time_at_limit(tr.t, u, 1.0))
            biggest = max(biggest, float(np.max(np.abs(u))))
    finally:
        ev.close()
    sample = spec.deployment.dt / spec.simulation.horizon
    assert abs(chosen["saturated_fraction"] - max(counted)) <= 0.5 * sample
    assert chosen["max_abs_u"] == pytest.approx(biggest, rel=1e-12)
    assert biggest >= 1.0 - 1e-9 and max(counted) > 0.01  # this design does lean on its limit (u_max 1)
    shown = re.search(r"chosen: max \|u\| \S+, saturated (\S+)% of the time", tuned["out"]).group(1)
    assert float(shown) == pytest.approx(100 * max(counted), rel=0.06, abs=0.006)
    assert (float(shown) > 0) == (max(counted) > 0)


def test_a_float_controller_at_its_limit_counts_as_saturated(tmp_path):
    """A float controller clamps to the float nearest u_max (0.7 is 0.69999999): still saturated."""
    from hons_codegen.simulate.cases import draw_case
    from hons_codegen.simulate.evaluate import Evaluator

    text = SPEC_TEXT.replace("u_max: 1           # active in the transient", "u_max: 0.7") + \
        "codegen: {real: float}\n"
    spec = load_spec_bytes("f.yaml", text.encode())
    ev = Evaluator(spec)
    try:
        case = draw_case(spec.deployment, {p: float(v) for p, v in spec.plant_params.items()}, 1, 0)
        got = ev.run(case, 1)
        how = ev.choice(1)
        tr = ev.trajectory(case, 1, method=how["method"], substeps=how["substeps"])
    finally:
        ev.close()
    counted = float(np.mean(np.isclose(np.abs(tr.col("u")[:-1]), 0.7, rtol=1e-6, atol=0.0)))
    assert counted > 0.01  # the loop does reach its limit
    assert abs(got.saturated_fraction - counted) <= 1.0 / (tr.t.size - 1)


def test_the_front_never_draws_a_rejected_trial_as_feasible(tuned):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from hons_codegen.tune.plots import _front

    doc = dict(tuned["doc"])
    base = doc["trials"][0]
    # one trial of each kind, judged here from its figures: feasible, violating, over the saturation limit
    fake = [{**base, "trial": 100, "feasible": True, "violating_cases": 0, "saturated_fraction": 0.0,
             "error_max": 0.11, "max_abs_u": 0.5},
            {**base, "trial": 101, "feasible": False, "violating_cases": 1, "saturated_fraction": 0.0,
             "error_max": 0.22, "max_abs_u": 0.6},
            {**base, "trial": 102, "feasible": False, "violating_cases": 0, "saturated_fraction": 0.9,
             "error_max": 0.33, "max_abs_u": 1.0}]
    doc["trials"] = fake
    doc["validated"] = []
    fig, ax = plt.subplots()
    try:
        _front(doc, ax)
        drawn = {c.get_label(): {tuple(p) for p in c.get_offsets()} for c in ax.collections}
    finally:
        plt.close(fig)
    assert drawn["feasible trials"] == {(0.5, 0.11)}
    rejected = {k: v for k, v in drawn.items() if k.startswith("rejected")}
    assert set().union(*rejected.values()) == {(0.6, 0.22), (1.0, 0.33)}
    assert any("saturation" in k and v == {(1.0, 0.33)} for k, v in rejected.items())
    assert (tuned["dir"] / "plots" / "tune_front.png").stat().st_size > 0


def test_a_trial_rejected_on_the_fresh_cases_is_not_drawn_as_feasible(tuned):
    from hons_codegen.tune.plots import groups

    doc = dict(tuned["doc"])
    base = {**doc["trials"][0], "feasible": True, "violating_cases": 0, "saturated_fraction": 0.0,
            "error_max": 0.1, "max_abs_u": 0.5}
    doc["trials"] = [{**base, "trial": 7}, {**base, "trial": 8}]
    doc["validated"] = [{**base, "trial": 7, "feasible": False, "violating_cases": 0, "saturated_fraction": 0.9}]
    g = groups(doc)
    assert [t["trial"] for t in g["feasible"]] == [8] and [t["trial"] for t in g["fresh"]] == [7]


def test_whole_numbers_stay_whole_in_the_tuned_spec(tuned):
    text = (tuned["dir"] / "tuned.yaml").read_text()
    design = yaml_source.load("t.yaml", text).data["design"]
    assert design["r2"] == 3 and isinstance(design["r2"], int)
    assert re.search(r"^  r2: 3$", text, re.M)
    assert design["theta0"] == [3, 4] and all(isinstance(v, int) for v in design["theta0"])


def test_yaml_number():
    from hons_codegen.tune.command import yaml_number

    assert [yaml_number(v) for v in (2.0, 2.0000001, 1234567.0, 0.1, 1e20)] == [2, 2, 1234570, 0.1, 1e20]
    assert isinstance(yaml_number(2.0), int) and isinstance(yaml_number(1e20), float)


def test_the_source_spec_is_untouched(tuned):
    assert Path(tuned["src"]).read_text() == SPEC_TEXT
