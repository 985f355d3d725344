"""Caller-supplied signals (``generate --caller-signals``): what the law reads from ``NAME_inputs``.

With ``reference``, y_d and its derivatives y_d^(1..n-1) (Assumption 2) are inputs instead of
the spec's expression of t; with a state in ``bounds``, its L_i, H_i (13) are. The law needs no
derivative of a bound: nu_i (34) is part of the function the fuzzy approximator absorbs
(docs/mathematics.md §6). The program checks at every call what the spec loader proved for the
expressions over the horizon: the values are finite, L_i < H_i, and L_1 < y_d < H_1.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp


@dataclass(frozen=True)
class CallerSignals:
    reference: bool = False
    bounds: tuple[int, ...] = ()  # 0-based states whose L_i, H_i the caller supplies

    @property
    def any(self) -> bool:
        return self.reference or bool(self.bounds)

    def states(self, i: int) -> bool:
        return i in self.bounds


def yd_in(k: int) -> sp.Symbol:
    """y_d^(k) as the caller passes it (``in->yd[k]``)."""
    return sp.Symbol(f"in_yd_{k}", real=True)


def lower_in(i: int) -> sp.Symbol:
    return sp.Symbol(f"in_lower_{i}", real=True)


def upper_in(i: int) -> sp.Symbol:
    return sp.Symbol(f"in_upper_{i}", real=True)


def input_names(n: int, ref: str) -> dict[sp.Symbol, str]:
    """How each input symbol is spelled through ``ref`` (``in->`` in C, ``inp.`` in Python)."""
    out = {}
    for k in range(n):
        out[yd_in(k)] = f"{ref}yd[{k}]"
        out[lower_in(k)] = f"{ref}lower[{k}]"
        out[upper_in(k)] = f"{ref}upper[{k}]"
    return out
