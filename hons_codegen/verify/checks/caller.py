"""What verify can and cannot say when the controller reads signals from the caller.

With ``--caller-signals`` the generated code takes y_d and its derivatives, or a state's L_i, H_i,
from ``NAME_inputs`` instead of the spec's expressions of t. The checks over time (spec.bounds-order,
spec.15, spec.yd-inside, spec.yd-smooth, and the interval proofs behind them) are about the spec's
expressions, so for the caller's signals they hold only where those equal the expressions; the
controller checks at every call what it can (finite values, L_i < H_i, L_1 < y_d < H_1), and the rest
is what the caller must guarantee. This check says which is which.
"""

from __future__ import annotations

from hons_codegen.verify.registry import CONSTRAINTS, EXACT, HOLDS_ON, PASS, Outcome, Subject, check

_METHOD = "scope of the proofs: the checks over time read the spec's expressions, not the caller's signals"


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
