"""The scalar Python controller's recurrence (6) of one step, with its constants in place.

``_fuzzy_diag`` (the template's generic helper, as the C's) takes ten arguments and walks the
centres in two loops; in CPython the call and the loops cost about as much as the arithmetic. For a
step of at most ``UNROLL_MAX`` centres ``_fuzzy_diag_K(s)`` does the same floating-point operations
in the same order with the step's constants written in: a product with a constant 1.0 is left out
(exact), ``a - c0`` with c0 < 0 is ``a + (-c0)`` (IEEE subtraction is that addition), the centre
term ``dim (c0 + J h)`` is read from a tuple of the values the expression has at J = 0..m-1
(computed here in the same doubles), and the loops are unrolled into one guarded block per centre
(the guards are nested intervals of J, so each block runs exactly when the loop's iteration would).
The last ``fwd *= q`` of each loop, whose value nothing reads, is left out.
"""

from __future__ import annotations

from hons_codegen.derive.program import FuzzyCall

UNROLL_MAX = 8  # centres per step up to which the recurrence is unrolled (a spec allows 64)


def _value(text: str) -> float:
    """The double a literal of ``number_text`` evaluates to in Python (``a/b``: a division, as the
    compiler folds it)."""
    if "/" in text:
        a, b = text.split("/")
        return float(a) / float(b)
    return float(text)


def helper_name(f: FuzzyCall) -> str:
    return f"_fuzzy_diag_{f.step + 1}"


def unrolled(f: FuzzyCall) -> bool:
    return f.diag is not None and f.diag.m <= UNROLL_MAX


def _times(value: float) -> str:
    """`` * value`` unless value is 1.0 (x * 1.0 is x in IEEE arithmetic, inf and NaN too)."""
    return "" if value == 1.0 else f" * {value!r}"


def _atom(text: str) -> str:
    """``text`` as an operand: a literal as it is, anything else in parentheses."""
    try:
        float(text)
    except ValueError:
        return f"({text})"
    return text


def helper(f: FuzzyCall, args: list[str], tiny: str) -> list[str]:
    """The lines of ``_fuzzy_diag_K``; ``args`` are ``diag_args`` without the sum (their literals,
    ``a/b`` among them: each constant is written as the double it evaluates to)."""
    dim_t, inv_dim_t, c0_t, h_t, inv_h_t, m_t, inv2_t, curv_t, q_t = args
    dim, inv_dim, c0, h, inv_h, inv2, curv = (_value(a) for a in (dim_t, inv_dim_t, c0_t, h_t, inv_h_t, inv2_t,
                                                                   curv_t))
    m, q = int(m_t), _atom(q_t)
    two_h = 2.0 * h
    centre = tuple(dim * (c0 + j * h) for j in range(m))  # the same doubles as dim * (c0 + J * h)
    shift = "" if c0 == 0.0 else (f" + {-c0!r}" if c0 < 0.0 else f" - {c0!r}")
    lead = "" if two_h == 1.0 else f"{two_h!r} * "
    ind = "    "
    jv = f"s * {inv_dim!r}{shift}" if inv_h == 1.0 else f"(s * {inv_dim!r}{shift}) * {inv_h!r}"
    lines = [
        f"def {helper_name(f)}(s: float) -> tuple[float, float]:",
        f'    """_fuzzy_diag(s, {", ".join(args)}) of step {f.step + 1}: the same',
        '    operations with the constants in place and the centres unrolled (see _fuzzy_diag)."""',
        f"    jv = {jv}",
        "    if not jv > 0.0:",
        "        jv = 0.0",
        f"    if jv > {m - 1}.0:",
        f"        jv = {m - 1}.0",
        "    J = int(jv + 0.5)",
        f"    b = {lead}(({', '.join(map(repr, centre))}{',' if m == 1 else ''})[J] - s){_times(inv2)}",
        f"    fwd = math.exp(-(b + {curv!r})) if J < {m - 1} else 0.0",
        f"    bwd = 0.0 if J == 0 else ({q} / fwd if fwd > {tiny} else math.exp(b - {curv!r}))",
        "    sw = sw2 = 1.0",
    ]
    for j in range(1, m):  # the j-th centre above J, present when J + j <= m - 1
        lines += [f"{ind}if J < {m - j}:"] + ([f"{ind}    fwd *= {q}", f"{ind}    w *= fwd"] if j > 1
                                                 else [f"{ind}    w = fwd"])
        lines += [f"{ind}    sw += w", f"{ind}    sw2 += w * w"]
    for j in range(1, m):  # the j-th centre below J, present when J - j >= 0
        lines += [f"{ind}if J > {j - 1}:"] + ([f"{ind}    bwd *= {q}", f"{ind}    w *= bwd"] if j > 1
                                                 else [f"{ind}    w = bwd"])
        lines += [f"{ind}    sw += w", f"{ind}    sw2 += w * w"]
    return lines + ["    ss = sw * sw", "    return sw2 / ss, ss / sw2"]
