"""What the spec's ``deployment`` section changes about the guarantees.

An actuator limit ``deployment.u_max`` makes the generated controllers clamp u after (59). The
proof of Theorem 1 substitutes the law's own u of (59) into (62), so its bound covers only the
intervals on which that u is inside the limit; verify says so instead of reporting a pass.
"""

from __future__ import annotations

from hons_codegen.verify.checks.proofs import fmt
from hons_codegen.verify.registry import CONSTRAINTS, EXACT, HOLDS_ON, PASS, Outcome, Subject, check


def u_max_of(subj: Subject) -> float | None:
    dep = subj.spec.deployment
    return None if dep is None else dep.u_max


@check("deploy.saturation", "(59), (62), Theorem 1",
       "with an actuator limit u_max, the boundedness argument covers only intervals where |u| < u_max",
       CONSTRAINTS)
def saturation(subj: Subject):
    u_max = u_max_of(subj)
    method = "scope of the proof: Theorem 1 substitutes u of (59) into (62); the clamp is not part of the law"
    if u_max is None:
        yield Outcome(PASS, "no deployment.u_max: the generated u is the law's (59) itself, as Theorem 1 assumes "
                      "(vacuous: nothing is clamped)", EXACT, method)
        return
    m = fmt(u_max)
    yield Outcome(
        HOLDS_ON,
        f"the generated controllers clamp u to [-{m}, {m}] after (59) (signals u_unsat and saturated report it). "
        "Theorem 1's boundedness argument, dV/dt <= -kappa V + Delta' (bound.V), substitutes the law's own u of "
        f"(59) into (62), so it covers only the intervals of time where |u| < {m}; while the actuator saturates, "
        "V may grow and neither boundedness nor the constraints (13) are guaranteed by the proof. The adaptive "
        "law (45), (54), (61) is unchanged: it uses the errors e_i, not u. A simulation with the limit "
        "(`simulate`, `robust`) shows whether a run stays inside it",
        EXACT, method, f"u_max = {m}", holds_on=f"intervals of t on which |u(t)| < {m} (u of (59), unclamped)")
