"""What the generated code can represent: the chosen real type's range, and exact sizes.

A spec can be mathematically fine and still give useless code: a constant that is ``inf`` in C
(``1e15**64``), a bound that overflows the real type somewhere on the horizon
(``exp(exp(exp(exp(t))))``), a pole inside the horizon, a ``theta0`` that is 0 once it is a float,
or powers whose exact constants have thousands of digits (``p: '1001/999'``). Each is refused
here with the field it comes from; the bounds over time are judged with the rigorous enclosures
of ``spec.intervals``, so "finite on the horizon" is proven, not sampled.
"""

from __future__ import annotations

import math
import os
import sys
from collections.abc import Callable, Iterable

import sympy as sp

from hons_codegen.budget import BudgetExceeded
from hons_codegen.spec.expressions import MAX_EXACT_BITS, T

# largest finite value and smallest normal value of each real type
REAL_RANGE = {"double": (sys.float_info.max, sys.float_info.min),
              "float": (3.4028234663852886e38, 1.1754943508222875e-38)}
# wall-clock seconds the spec loader may spend proving conditions over time, for the whole spec
LOAD_BUDGET = float(os.environ.get("HONS_LOAD_BUDGET", "60"))
# |bound| and |y_d^(k)| stay below this: (14) and (33) square them and multiply them by x
TIME_LIMIT = {"double": 2.0**511, "float": 2.0**63}

Add = Callable[[tuple, str], None]


def _bits(r: sp.Rational) -> int:
    r = sp.Rational(r)
    return max(abs(int(r.p)).bit_length(), int(r.q).bit_length())


def number_problem(value: sp.Expr, real: str) -> str | None:
    """Why the exact number ``value`` does not survive as a ``real`` literal (None if it does)."""
    big, tiny = REAL_RANGE[real]
    r = sp.Rational(value)
    if r == 0:
        return None
    if _bits(r) > 4 * MAX_EXACT_BITS:
        return f"the number has about {int(_bits(r) * 0.30103)} digits"
    mag = abs(r)
    if mag > sp.Rational(big):
        return f"{_show(r)} overflows the {real} type (largest {big:.4g})"
    if mag < sp.Rational(tiny):
        return f"{_show(r)} is below the smallest normal {real} ({tiny:.4g}): it would be 0 or lose its digits"
    return None


def _show(r: sp.Rational) -> str:
    try:
        return f"{float(r):.6g}" if math.isfinite(float(r)) and float(r) != 0 else f"about 10^{_log10(r):.0f}"
    except (OverflowError, ValueError):
        return f"about 10^{_log10(r):.0f}"


def _log10(r: sp.Rational) -> float:
    r = abs(sp.Rational(r))
    return (int(r.p).bit_length() - int(r.q).bit_length()) * 0.30103


def check_numbers(path: tuple, values: Iterable[sp.Expr], real: str, add: Add, what: str = "") -> None:
    for v in values:
        if v is None:
            continue
        why = number_problem(v, real)
        if why is not None:
            add(path, f"{what}{why}")
            return


def check_expression_numbers(path: tuple, expr: sp.Expr, real: str, add: Add) -> None:
    """Every constant an expression holds must be a usable literal of the real type."""
    why = constant_problem(expr, real)
    if why is not None:
        add(path, f"the constant in this expression: {why}")


def _maximal_constants(e: sp.Expr):
    """The constants a printer emits as literals: a constant expression; in a sum or product with
    symbols, the sum (product) of its constant terms (factors); below that, the constant arguments."""
    if not e.free_symbols:
        yield e
        return
    if e.is_Add or e.is_Mul:
        consts = [a for a in e.args if not a.free_symbols]
        if consts:
            yield sp.Add(*consts) if e.is_Add else sp.Mul(*consts)
        args = [a for a in e.args if a.free_symbols]
    else:
        args = list(e.args)
    for a in args:
        if isinstance(a, sp.Expr):
            yield from _maximal_constants(a)


def constant_problem(expr: sp.Expr, real: str) -> str | None:
    """Why a constant that ``expr`` holds is no usable ``real`` literal (overflow, or nonzero but below
    the smallest normal number), judged on its rigorous enclosure; None when all are fine."""
    from hons_codegen.spec.intervals import Undefined, Unsupported, enclose

    big, tiny = REAL_RANGE[real]
    for c in _maximal_constants(expr):
        if c.is_Rational:
            why = number_problem(c, real)
            if why is not None:
                return why
            continue
        try:
            iv = enclose(c, 0.0, 0.0)
        except (Undefined, Unsupported):
            continue
        lo, hi = abs(iv.lo), abs(iv.hi)
        if min(lo, hi) > big and (iv.lo > 0 or iv.hi < 0):
            return f"{_clip(c)} is about {iv.hi:.3g}, beyond the largest {real} ({big:.3g})"
        if max(lo, hi) < tiny and (iv.lo > 0 or iv.hi < 0):
            return f"{_clip(c)} is about {iv.hi:.3g}, below the smallest normal {real} ({tiny:.3g})"
    return None


def law_constant_problem(expr: sp.Expr, real: str) -> str | None:
    """``constant_problem``, and for the law's own constants also a magnitude at most TIME_LIMIT:
    the law multiplies them by squares and powers of state-dependent terms, so a constant like
    1/(4 a) = 2.5e299 (a = 1e-300) is a literal but overflows at every x. (A tiny constant is only
    ever added or multiplied, never divided by: it stays allowed, like sigma = 1e-300.)"""
    why = constant_problem(expr, real)
    if why is not None:
        return why
    limit = sp.Integer(2) ** int(math.log2(TIME_LIMIT[real]))
    for c in _maximal_constants(expr):
        if c.is_Rational and abs(c) > limit:
            return (f"{_show(c)} is beyond 2^{int(math.log2(limit))}, so the law overflows {real} when it "
                    "multiplies it by the state's terms")
    return None


def _clip(e: sp.Expr, n: int = 60) -> str:
    text = str(e)
    return text if len(text) <= n else text[: n - 3] + "..."


def check_powers(spec, add: Add) -> None:
    """The exact constants the law derives from p_i stay small: (p_i/((P_i-1) delta_i))^(p_i/(P_i-1))
    and ((P_i-1)/(p+1))^((p+1)/(P_i-1)) of phi_i (40)/(50) are computed exactly."""
    p = spec.p
    for i, st in enumerate(spec.states):
        P = spec.P(i)
        if P - 1 == 0:
            continue
        for base, ex in ((st.p / ((P - 1) * spec.delta[i]), st.p / (P - 1)), ((P - 1) / (p + 1), (p + 1) / (P - 1))):
            cost = _bits(base) * abs(int(sp.Rational(ex).p))
            if cost > MAX_EXACT_BITS:
                add(("states", i, "p"), f"p = {st.p} (with p = max p_i = {p}) makes the exact constant "
                    f"({base})^({ex}) of phi_{i + 1} (40)/(50) need about {int(cost * 0.30103)} digits (at most "
                    f"{int(MAX_EXACT_BITS * 0.30103)}); use odd ratios with smaller terms, like 3 or 5/3")
                return


# significand bits of each real type: a rounding is amplified A times, and at A >= 2^bits nothing is left
SIGNIFICAND_BITS = {"double": 53, "float": 24}
MAX_EXPONENT = {"double": 1024, "float": 128}  # log2 of the first power of two past the type's range


def step_gain_floor_log2(spec, i: int) -> float:
    """log2 of the least Lambda_i of step i < n (53) anywhere: G_i >= lambda1_i + phi_i and phi_i grows
    with Psi_i = a_i + sqrt(1 + theta_i^2)/(4 a_i ||Omega_i||^2) > a_i + 1/(4 a_i) (theta_i > 0,
    ||Omega||^2 <= 1). In logarithms, so a design constant like a_i = 1e-300 gives a huge floor, not
    an overflow."""
    p, p_i, P = float(spec.p), float(spec.states[i].p), float(spec.P(i))
    a, delta = float(spec.a[i]), float(spec.delta[i])
    log_psi = _log2_sum(math.log2(a), math.log2(0.25) - math.log2(a))
    log_phi = ((p + 1) / (P - 1)) * (math.log2((P - 1) / (p + 1)) + log_psi) \
        + (p_i / (P - 1)) * math.log2(p_i / ((P - 1) * delta))
    return _log2_sum(math.log2(float(spec.lambda1[i])), log_phi) / p_i


def _log2_sum(x: float, y: float) -> float:
    """log2(2^x + 2^y) without forming either power."""
    hi, lo = max(x, y), min(x, y)
    return hi + math.log2(1.0 + 2.0 ** (lo - hi))


def cascade_bits(spec) -> list[float]:
    """log2 of the least rounding amplification after each virtual-control step: entry k is
    log2 prod_(i <= k) max(1, Lambda_i floor). alpha_(i+1) = -Lambda_i e_i and e_(i+1) = xi_(i+1) -
    alpha_(i+1), so a rounding of xi_1 reaches e_n multiplied by prod_(i < n) Lambda_i."""
    out, acc = [], 0.0
    for i in range(spec.n - 1):
        acc += max(0.0, step_gain_floor_log2(spec, i))
        out.append(acc)
    return out


def check_cascade(spec, add: Add) -> None:
    """The number of states is bounded by what the real type can carry through the cascade: once the
    least amplification prod_(i < n) Lambda_i reaches 2^bits (1/eps), u has no correct bit anywhere,
    even on the law's manifold (docs/spec.md, 'How many states')."""
    bits = SIGNIFICAND_BITS[spec.real]
    if any(step_gain_floor_log2(spec, i) >= MAX_EXPONENT[spec.real] for i in range(spec.n - 1)):
        return  # a gain past the type's range: the law's own check refuses the design constants, at design
    acc = cascade_bits(spec)
    if not acc or acc[-1] < bits:
        return
    most = 1 + next(k for k, v in enumerate(acc) if v >= bits)  # the most states whose amplification fits
    add(("states",), f"{spec.n} states are more than {spec.real} can carry through the backstepping cascade: a "
        f"rounding of xi_1 reaches u multiplied by at least prod_(i<n) Lambda_i >= 2^{acc[-1]:.1f} (each "
        f"Lambda_i >= (lambda1_i + phi_i)^(1/p_i) with Psi_i > a_i + 1/(4 a_i)), beyond 2^{bits} = 1/eps of "
        f"{spec.real}, so u would be rounding noise; with these design constants at most {most} states fit "
        f"(a smaller lambda1, a larger delta{', or codegen.real: double' if spec.real == 'float' else ''})")


def time_function_problem(expr: sp.Expr, w: tuple[float, float], real: str) -> str | None:
    """Why ``expr`` is not defined and within the real type's safe range on all of ``w`` (None: it is)."""
    from hons_codegen.spec.intervals import Unsupported, prove_positive

    limit = TIME_LIMIT[real]
    if T not in expr.free_symbols:
        try:
            v = sp.Rational(expr) if expr.is_Rational else None
        except TypeError:
            v = None
        if v is not None:
            return None if abs(v) < limit else f"its value {_show(v)} is beyond +-{limit:.3g}"
    try:
        res = prove_positive(sp.Integer(1) - (expr / sp.Integer(2) ** int(math.log2(limit))) ** 2, w[0], w[1],
                             mean_value=False, max_cells=20_000)
    except Unsupported as exc:
        return f"it cannot be bounded ({exc})"
    except BudgetExceeded:  # the loader reports the budget, not this expression
        raise BudgetExceeded(f"proving an expression finite on t in [{w[0]:g}, {w[1]:g}]") from None
    if res.status == "proven":
        return None
    if res.status == "violated":
        if res.undefined:
            return f"it is undefined at t = {res.worst_t:.9g} ({res.undefined})"
        return f"its magnitude reaches {limit:.3g} at t = {res.worst_t:.9g} (the {real} code would overflow)"
    near = res.undecided_t if res.undecided_t is not None else res.worst_t
    return (f"it could not be proven finite on t in [{w[0]:g}, {w[1]:g}] (undecided near t = {near:.9g}: a pole, "
            f"or growth beyond {limit:.3g}?)")
