"""The cases 1-6 of the paper's introduction, the unconstrained and the switching case, each as one
representative boundary, and every mapping checked on each with the same questions (``questions``):
the table of docs/mappings.md, compared with what Remarks 5-7 claim.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import sympy as sp

from hons_codegen.derive.mappings import MAPPINGS, Bound, Mapping
from hons_codegen.derive.mappings.questions import NA, NO, UNKNOWN, YES, analyse, failing, works
from hons_codegen.spec.expressions import T
from hons_codegen.spec.intervals import compile_point
from hons_codegen.spec.model import Piece, window

R = sp.Rational
HORIZON = 20.0
N_STATES = 2  # as the paper's examples: the default m of (29) is then 2


@dataclass(frozen=True)
class Case:
    key: str
    title: str
    pieces: tuple[Piece, ...]
    yd: sp.Expr


def _two(lo: sp.Expr, hi: sp.Expr) -> tuple[Piece, ...]:
    return (Piece(None, None, lo, hi),)


CASES = (
    Case("1", "L < 0 < H", _two(-R(4, 5) + sp.sin(T) / 10, R(9, 10) + sp.cos(T) / 10), R(3, 10) * sp.sin(T)),
    Case("2", "L <= 0 < H (L touches 0 at t = pi)", _two(-R(3, 10) * (1 + sp.cos(T)), 1 + sp.sin(T) / 5),
         R(1, 2) + sp.sin(T) / 5),
    Case("3", "L < 0 <= H (H touches 0 at t = 2 pi)", _two(-1 - sp.sin(T) / 5, R(3, 10) * (1 - sp.cos(T))),
         -R(1, 2) + sp.sin(T) / 5),
    Case("4", "L < H < 0 (Fig. 7(b))", _two(-R(3, 2) + sp.sin(T) / 5, -R(1, 5) - sp.cos(T) / 10),
         -R(4, 5) + sp.sin(T) / 5),
    Case("5", "0 < L < H (Fig. 7(a))", _two(R(1, 5) + sp.sin(T) / 10, R(6, 5) + sp.cos(T) / 10),
         R(7, 10) + sp.sin(T) / 5),
    Case("6", "L, H change sign (Remark 2)", _two(sp.sin(T) - R(1, 2), sp.sin(T) + R(1, 2)), sp.sin(T)),
    Case("none", "no bounds (Remark 9)", (Piece(None, None, None, None),), sp.sin(T)),
    Case("switching", "none until t = 5, then bounds from infinity (Fig. 7(d))",
         (Piece(None, sp.Integer(5), None, None),
          Piece(sp.Integer(5), None, R(1, 5) - R(1, 5) * 2 ** (-R(3, 10) * T) + R(3, 10) * sp.sin(T) - 1 / (T - 5),
                R(3, 10) * 2 ** (-R(3, 10) * T) + 1 / (T - 5) + R(3, 10) * sp.sin(T) + R(4, 5))),
         R(1, 2) + R(3, 10) * sp.sin(T)),
)


def representative_bound(m: Mapping, case: Case) -> Bound:
    """The mapping with constants that suit the case: defaults, and for (31) L_bar above every L(t)
    and H_under below every H(t) (sampled, rounded out by 0.5), as Remark 6 requires."""
    vals = {p.key: p.default(N_STATES) for p in m.params}
    if m.name == "nmf31":
        los, his = [], []
        for pc in case.pieces:
            for a, b in window(pc, HORIZON):
                ts = np.linspace(a + 1e-3 * (pc.start is not None), b, 801)
                if pc.lower is not None:
                    los += [compile_point(pc.lower)(float(t)) for t in ts]
                if pc.upper is not None:
                    his += [compile_point(pc.upper)(float(t)) for t in ts]
        if los:
            vals["L_bar"] = R(math.ceil(2 * max(los) + 1), 2)
        if his:
            vals["H_under"] = R(math.floor(2 * min(his) - 1), 2)
    return Bound(m, tuple((k, sp.Rational(v)) for k, v in vals.items()))


def run_case(m: Mapping, case: Case) -> dict:
    b = representative_bound(m, case)
    pieces = []
    for k, pc in enumerate(case.pieces):
        where = f"case {case.key}" + (f", piece {k + 1}" if len(case.pieces) > 1 else "")
        pieces.append(analyse(b, pc, HORIZON, case.yd, where, N_STATES))
    verdicts = [works(a) for a in pieces]
    verdict = NO if NO in verdicts else (UNKNOWN if UNKNOWN in verdicts else YES)
    notes = [summary(a) for a in pieces if works(a) != YES]
    if len(case.pieces) > 1 and all(a["applies"].verdict == YES for a in pieces) and \
            pieces[0]["limit_x"].verdict != YES:
        verdict = NO
        notes.append("xi jumps at the switch: the bounds come in from infinity, where xi does not tend to x")
    claim = m.claims.get(case.key)
    agree = None if claim is None or verdict == UNKNOWN else ((claim == "applies") == (verdict == YES))
    fails = sorted({k for a in pieces for k in failing(a)})
    if pieces[0]["limit_x"].verdict != YES and (case.key == "none" or len(case.pieces) > 1):
        fails.append("limit_x")
    reason = m.reasons.get(case.key)
    reason_agrees = None if reason is None or verdict == YES else reason in fails
    return {"mapping": m.name, "case": case.key, "verdict": verdict, "claim": claim, "agrees": agree,
            "failing": fails, "paper_reason": reason, "reason_agrees": reason_agrees,
            "constants": {k: str(v) for k, v in b.values}, "notes": notes,
            "pieces": [{k: (v.as_dict() if hasattr(v, "as_dict") else v) for k, v in a.items()} for a in pieces]}


_ORDER = ("applies", "defined", "mu_vanishes", "monotone", "barrier", "alpha0_finite")
_WANT = {"applies": YES, "defined": YES, "mu_vanishes": NO, "monotone": YES, "barrier": YES, "alpha0_finite": YES}
_SHORT = {"applies": "does not apply", "defined": "xi undefined inside", "mu_vanishes": "mu = 0",
          "monotone": "not monotone", "barrier": "no barrier", "alpha0_finite": "alpha_0 not finite"}


def summary(a: dict) -> str:
    """The first question that failed (or stayed open), in a few words with its place."""
    for k in _ORDER:
        ans = a.get(k)
        if ans is None or ans.verdict in (_WANT[k], NA):
            continue
        word = _SHORT[k] if ans.verdict != UNKNOWN else f"{k}: undecided"
        at = f" at t = {ans.where[0]['t']:.4g}, x = {ans.where[0]['x']:.4g}" if ans.where else ""
        if k == "applies":
            return f"{word}: {ans.detail}"
        return f"{word}{at} ({ans.detail[:160]})"
    return ""


def table(mappings: list[str] | None = None) -> list[dict]:
    names = mappings or list(MAPPINGS)
    return [run_case(MAPPINGS[nm], case) for case in CASES for nm in names]


def cell(r: dict) -> str:
    mark = {YES: "works", NO: "fails", UNKNOWN: "open"}[r["verdict"]]
    if r["verdict"] == NO and r["notes"] and r["notes"][0].startswith("does not apply"):
        mark = "n/a"
    paper = {"applies": "+", "does not apply": "-", None: " "}[r["claim"]]
    agree = {True: "", False: " DISAGREES", None: ""}[r["agrees"]]
    if r["agrees"] and r.get("reason_agrees") is False:
        agree = " other reason"
    return f"{mark} ({paper}){agree}"
