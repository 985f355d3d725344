"""Reading the spec's fields one by one: numbers, per-step lists, expressions, bounds pieces, fuzzy layout.

``spec.loader`` drives the whole resolution (``_Resolver.run``); the helpers here turn one raw
field into its exact value, report any problem at the field's path and return a harmless stand-in
(1, 0, an unbounded piece) so loading goes on and every problem is reported at once. The state
bounds pieces (``lower``/``upper`` or piecewise ``bounds`` with ``until``) and the fuzzy layout
(explicit ``steps`` or evenly spaced ``rules``) are resolved here too: self-contained, and
nothing else in the loader needs their details.
"""

from __future__ import annotations

from pathlib import Path
from typing import Protocol

import sympy as sp

from hons_codegen.spec.enclosures import undefined_constant
from hons_codegen.spec.expressions import ExpressionError, parse, parse_number_literal, unprintable_power
from hons_codegen.spec.model import FuzzyLayout, Piece
from hons_codegen.spec.schema import ExprText, Number, PerStep, RawFuzzy, RawPiece, RawState


def power_message(bad: sp.Pow, text: str) -> str:
    """Why the code cannot evaluate a fractional power, with the expression as written."""
    return (f"the power ({bad.base})**({bad.exp}) in {_clip(text)!r} has a base that may be negative (sympy "
            "cannot prove it >= 0 for every t), so the generated code cannot evaluate it; write oddpow(x, r) "
            "for an odd root, or abs(x)**r where the base is meant to be >= 0")


MAX_PIECES = 32  # time pieces of one state's bounds


class Collects(Protocol):
    """Where problems go: ``add(path, message)`` (the loader's collector)."""

    def add(self, path: tuple, message: str) -> None: ...


def _clip(text: str, n: int = 120) -> str:
    return text if len(text) <= n else text[:n] + "..."


class FieldReader:
    """The per-field helpers of the spec resolver; every problem goes to ``col`` at its path."""

    col: Collects

    def number(self, path: tuple, value: Number) -> sp.Rational:
        try:
            return parse_number_literal(value)
        except ExpressionError as exc:
            self.col.add(path, str(exc))
            return sp.Integer(1)

    def positive(self, path: tuple, value: Number) -> sp.Rational:
        v = self.number(path, value)
        if not v > 0:
            self.col.add(path, f"expected a positive number, got {value}")
            return sp.Integer(1)
        return v

    def per_step(self, path: tuple, value: PerStep, n: int) -> tuple[sp.Rational, ...]:
        if isinstance(value, list):
            if len(value) != n:
                self.col.add(path, f"expected one number per step ({n}), got {len(value)}")
                return tuple(sp.Integer(1) for _ in range(n))
            return tuple(self.positive(path + (j,), v) for j, v in enumerate(value))
        v = self.positive(path, value)
        return tuple(v for _ in range(n))

    def expr(self, path: tuple, value: ExprText, variables: dict, allow_inf: bool = False) -> sp.Expr:
        text = value if isinstance(value, str) else repr(value)
        try:
            out = parse(text, variables, allow_inf=allow_inf)
        except ExpressionError as exc:
            where = f" (at column {exc.col + 1})" if exc.col is not None else ""
            self.col.add(path, f"{exc}{where}: {_clip(text)!r}")
            return sp.Integer(0)
        why = undefined_constant(out) if out not in (sp.oo, -sp.oo) else None
        if why is not None:
            self.col.add(path, f"the expression is not a real number: {why}: {_clip(text)!r}")
            return sp.Integer(0)
        if set(variables) == {"t"} and out not in (sp.oo, -sp.oo):  # the text as written, proven over its window later
            self.__dict__.setdefault("timed", []).append((path, text, out))
        bad = unprintable_power(out) if out not in (sp.oo, -sp.oo) else None
        if bad is not None:  # reported after the proofs, unless they found what is wrong first (a pole, a domain)
            self.__dict__.setdefault("deferred", []).append((path, power_message(bad, text)))
        return out

    def pieces(self, i: int, st: RawState, t_only: dict) -> tuple[Piece, ...]:
        base = ("states", i)
        if st.bounds is not None and (st.lower is not None or st.upper is not None):
            self.col.add(base + ("bounds",), "give either lower/upper or bounds (piecewise), not both")
            return (Piece(None, None, None, None),)
        if st.bounds is None:
            raws = [(base, RawPiece(lower=st.lower if st.lower is not None else "-inf",
                                    upper=st.upper if st.upper is not None else "inf"))]
        else:
            if not st.bounds:
                self.col.add(base + ("bounds",), "expected at least one piece")
            if len(st.bounds) > MAX_PIECES:  # each piece is proven and printed as a branch: bounded work
                self.col.add(base + ("bounds",), f"{len(st.bounds)} pieces; at most {MAX_PIECES} per state")
                return (Piece(None, None, None, None),)
            raws = [(base + ("bounds", k), piece) for k, piece in enumerate(st.bounds)]
        out: list[Piece] = []
        prev: sp.Rational | None = None
        for k, (path, rp) in enumerate(raws):
            last = k == len(raws) - 1
            end = None
            if rp.until is not None:
                end = self.number(path + ("until",), rp.until)
                if last:
                    self.col.add(path + ("until",), "the last piece must not have 'until' (it holds onwards)")
                    end = None
                elif end <= 0 or (prev is not None and end <= prev):
                    self.col.add(path + ("until",), "'until' times must be positive and increasing")
            elif not last:
                self.col.add(path + ("until",), "every piece but the last needs 'until' (its end time)")
            lo = self.expr(path + ("lower",), rp.lower, t_only, allow_inf=True)
            hi = self.expr(path + ("upper",), rp.upper, t_only, allow_inf=True)
            if lo == sp.oo:
                self.col.add(path + ("lower",), "a lower bound of +inf leaves no room")
            if hi == -sp.oo:
                self.col.add(path + ("upper",), "an upper bound of -inf leaves no room")
            out.append(Piece(prev, end, None if lo in (-sp.oo, sp.oo) else lo, None if hi in (sp.oo, -sp.oo) else hi))
            prev = end
        return tuple(out)

    def fuzzy(self, fz: RawFuzzy, n: int) -> tuple[FuzzyLayout, ...]:
        path = ("design", "fuzzy")
        if fz.steps is not None:
            if len(fz.steps) != n:
                self.col.add(path + ("steps",), f"expected {n} entries (one per step), got {len(fz.steps)}")
                return ()
            out = []
            for i, step in enumerate(fz.steps):
                sp_path = path + ("steps", i)
                dim = 2 * (i + 1) + 2
                if not step.centers or len(step.spreads) != len(step.centers):
                    self.col.add(sp_path, "expected as many spreads as centers (one per rule), at least one")
                    continue
                rows = []
                for j, row in enumerate(step.centers):
                    if len(row) != dim:
                        self.col.add(sp_path + ("centers", j), f"step {i + 1} centers have {dim} entries "
                                     f"(x_1..x_{i + 1}, xi_{i + 1}, y_d..y_d^({i}), theta_{i + 1}), got {len(row)}")
                    rows.append(tuple(self.number(sp_path + ("centers", j, k), v) for k, v in enumerate(row)))
                spreads = tuple(self.positive(sp_path + ("spreads", j), v) for j, v in enumerate(step.spreads))
                out.append(FuzzyLayout(tuple(rows), spreads))
            return tuple(out)
        if fz.rules < 1 or fz.rules > 64:
            self.col.add(path + ("rules",), f"expected 1 to 64 rules, got {fz.rules}")
            return ()
        if len(fz.center_range) != 2:
            self.col.add(path + ("center_range",), "expected [low, high]")
            return ()
        lo, hi = (self.number(path + ("center_range",), v) for v in fz.center_range)
        if fz.rules > 1 and not hi > lo:
            self.col.add(path + ("center_range",), "expected low < high")
        spread = self.positive(path + ("spread",), fz.spread)
        m = fz.rules
        cs = [lo + (hi - lo) * sp.Rational(j, m - 1) for j in range(m)] if m > 1 else [(lo + hi) / 2]
        return tuple(FuzzyLayout(tuple(tuple(c for _ in range(2 * (i + 1) + 2)) for c in cs),
                                 tuple(spread for _ in cs)) for i in range(n))

    def templates(self, text: str | None, file: str) -> str | None:
        """codegen.templates: a folder laid out like templates/ (as generate --templates), relative to
        the spec file; it must exist and hold only templates the tool renders."""
        if text is None:
            return None
        from hons_codegen import template_dirs

        if not text.strip() or "\0" in text:
            self.col.add(("codegen", "templates"), f"expected a folder name, got {text!r}")
            return None
        for msg in template_dirs.user_problems(Path(file).parent / text, template_dirs.builtin_names())[:5]:
            self.col.add(("codegen", "templates"), msg)
        return text
