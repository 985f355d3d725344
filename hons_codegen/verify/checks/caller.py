"""What verify can and cannot say when the controller reads signals from the caller.

With ``--caller-signals`` the generated code takes y_d and its derivatives, or a state's L_i, H_i,
from ``NAME_inputs`` instead of the spec's expressions of t. The checks over time (spec.bounds-order,
spec.15, spec.yd-inside, spec.yd-smooth, and the interval proofs behind them) are about the spec's
expressions, so for the caller's signals they hold only where those equal the expressions; the
controller checks at every call what it can (finite values, L_i < H_i, L_1 < y_d < H_1), and the rest
is what the caller must guarantee. This check says which is which.
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

from hons_codegen.numeric.cbinding import CController
from hons_codegen.numeric.cbuild import BuildError, build_shared, find_cc
from hons_codegen.numeric.inputs import expression_inputs
from hons_codegen.verify.registry import (
    CONSTRAINTS,
    EXACT,
    FAIL,
    HOLDS_ON,
    NOT_RUN,
    NUMERIC,
    PASS,
    Outcome,
    Subject,
    check,
)

_METHOD = "scope of the proofs: the checks over time read the spec's expressions, not the caller's signals"
ERR_SIGNALS = 6


def _probes(subj: Subject) -> dict[str, dict]:
    """Inputs the generated controller must refuse with NAME_ERR_SIGNALS: each value it reads made
    non-finite, each pair of bounds crossed, y_d put outside x_1's bounds (at mid-horizon)."""
    spec, cs = subj.spec, subj.caller
    t = float(spec.horizon) / 2
    good = expression_inputs(spec, t)
    out: dict[str, dict] = {}

    def bad(what: str, field: str, i: int, v: float) -> None:
        e = {k: list(vals) for k, vals in good.items()}
        e[field][i] = v
        out[what] = e

    if cs.reference:
        for k in range(spec.n):
            bad(f"y_d^({k}) = NaN", "yd", k, math.nan)
        if math.isfinite(good["upper"][0]):
            bad("y_d above H_1", "yd", 0, good["upper"][0] + 1.0)
        if math.isfinite(good["lower"][0]):
            bad("y_d below L_1", "yd", 0, good["lower"][0] - 1.0)
    for i in cs.bounds:
        lo, hi = good["lower"][i], good["upper"][i]
        if math.isfinite(lo):
            bad(f"L_{i + 1} = inf", "lower", i, math.inf)
        if math.isfinite(hi):
            bad(f"H_{i + 1} = NaN", "upper", i, math.nan)
        if math.isfinite(lo) and math.isfinite(hi):
            bad(f"L_{i + 1} = H_{i + 1}", "lower", i, hi)
    return out


def _refusals(subj: Subject) -> Outcome:
    """Compile the generated C and feed it the probes: each must give NAME_ERR_SIGNALS."""
    spec = subj.spec
    method = ("the generated C compiled and called at t = horizon/2 with the spec's values, then with each "
              "value made non-finite, each pair of bounds crossed and y_d outside x_1's bounds")
    cc = find_cc()
    if cc is None:
        return Outcome(NOT_RUN, "no C compiler found: the per-call checks of the generated C were not probed",
                       NUMERIC, method, "per-call checks")
    t = float(spec.horizon) / 2
    good = expression_inputs(spec, t)
    x = [(lo + hi) / 2 if math.isfinite(lo) and math.isfinite(hi) else lo + 0.5 if math.isfinite(lo)
         else hi - 0.5 if math.isfinite(hi) else 0.0 for lo, hi in zip(good["lower"], good["upper"], strict=True)]
    with tempfile.TemporaryDirectory(prefix="hons-verify-") as tmp:
        d = Path(tmp)
        for fname, text in subj.render(spec).items():
            (d / fname).write_text(text, encoding="utf-8")
        try:
            so = build_shared(cc, d / f"{spec.name}_controller.c", d / f"lib{spec.name}.so")
        except BuildError as exc:
            return Outcome(FAIL, f"the generated C does not compile: {exc}", NUMERIC, method, "per-call checks")
        c = CController.for_spec(so, spec, caller=subj.caller)
        wrong = []
        rc0 = c.evaluate(c.state(), t, x, good)[0]
        if rc0 == ERR_SIGNALS:
            wrong.append(f"the spec's own values refused (code {rc0})")
        probes = _probes(subj)
        for what, inp in {**probes, "no inputs (NULL)": None}.items():
            rc, sig = c.evaluate(c.state(), t, x, inp)
            if rc != ERR_SIGNALS or sig.u != float(spec.safe_u) or any(v != 0.0 for v in sig.theta_dot):
                wrong.append(f"{what}: code {rc}, u = {sig.u:g}")
    if wrong:
        return Outcome(FAIL, "the generated controller does not refuse inconsistent caller signals with "
                       "NAME_ERR_SIGNALS: " + "; ".join(wrong), NUMERIC, method, "per-call checks")
    return Outcome(PASS, f"all {len(probes) + 1} inconsistent inputs refused with NAME_ERR_SIGNALS and the safe "
                   "output; the spec's own values accepted", NUMERIC, method, "per-call checks")


@check("caller.signals", "(13), (15), (36), A2",
       "with caller-supplied signals, what the checks over time cannot prove and the caller must guarantee",
       CONSTRAINTS)
def caller_signals(subj: Subject):
    cs = subj.caller
    spec = subj.spec
    if cs is None or not cs.any:
        yield Outcome(PASS, "no caller-supplied signals: y_d and every L_i, H_i are the spec's expressions, which "
                      "spec.bounds-order, spec.15, spec.yd-inside and spec.yd-smooth prove over the horizon "
                      "(vacuous)", EXACT, _METHOD)
        return
    if cs.reference:
        yield Outcome(
            HOLDS_ON,
            "spec.yd-inside and spec.yd-smooth are proved for the spec's reference over [0, horizon], not for "
            "in->yd. The controller checks at every call that each in->yd[k] is finite and that "
            "L_1 < in->yd[0] < H_1 (NAME_ERR_SIGNALS otherwise). The caller must guarantee what it cannot "
            "check: in->yd[k] is the k-th derivative of in->yd[0] at the t passed with it (the law uses them "
            "as fuzzy inputs and in alpha_0 (36)), y_d and its derivatives up to order n-1 stay bounded "
            "(Assumption 2), and y_d keeps a margin from x_1's bounds, as spec.yd-inside shows for the "
            "expression",
            EXACT, _METHOD, "reference", holds_on="times at which in->yd equals the spec's y_d and its derivatives")
    for i in cs.bounds:
        st = spec.states[i]
        k = i + 1
        yield Outcome(
            HOLDS_ON,
            f"spec.bounds-order, spec.15 and spec.x0-inside are proved for the spec's L_{k}, H_{k} of {st.name}, "
            f"not for in->lower[{i}], in->upper[{i}]. The controller checks at every call that the sides it "
            f"reads are finite and L_{k} < H_{k}" + (" and L_1 < y_d < H_1" if i == 0 else "")
            + f" (NAME_ERR_SIGNALS otherwise), and x_{k} inside them (NAME_ERR_CONSTRAINT). The caller must "
            f"guarantee what it cannot check: (15), L_{k}^2 + {st.L_bar} > 0 and H_{k}^2 - ({st.H_under}) > 0; "
            f"L_{k}, H_{k} continuously differentiable with bounded derivatives (the drift nu_{k} (34) the fuzzy "
            f"system approximates must stay bounded); which sides are bounded follows the spec's pieces",
            EXACT, _METHOD, st.name, holds_on=f"times at which the caller's bounds of {st.name} equal the spec's")
    yield _refusals(subj)
