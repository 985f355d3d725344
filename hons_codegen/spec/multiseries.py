"""Truncated Taylor series in several variables with Arb coefficients: the multivariate counterpart
of flint's ``arb_series``, with the same methods, so ``spec.text_series`` evaluates the text as
written and sympy's form with either (``spec.plant_proof`` proves the plant's f and g with them).

A series holds the coefficients of h^α (h = x − c, |α| < n) in a dict keyed by α. Where the constant
term c is a ball covering a box, each coefficient encloses ∂^α f(ξ)/α! for every ξ in the box: every
operation is the same arithmetic program in c, evaluated on balls (inclusion monotone). An
elementary function φ(x) is φ's univariate series at the constant term (flint's ``arb_series``, so
its rules and domains are Arb's) composed with the non-constant part: φ(c + h) = Σ_k φ^(k)(c)/k!·h^k.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator

from flint import arb, arb_series, ctx

Key = tuple[int, ...]


class MSeries:
    """Σ a_α h^α over |α| < n in k variables (a dense-enough dict: the terms a box's proof keeps)."""

    __slots__ = ("k", "n", "d")

    def __init__(self, k: int, n: int, d: dict[Key, arb]) -> None:
        self.k, self.n, self.d = k, n, d

    @classmethod
    def const(cls, v: arb, k: int, n: int) -> MSeries:
        return cls(k, n, {(0,) * k: arb(v)})

    @classmethod
    def var(cls, i: int, c: arb, k: int, n: int) -> MSeries:
        """x_i = c + h_i."""
        d = {(0,) * k: arb(c)}
        if n > 1:
            d[tuple(1 if j == i else 0 for j in range(k))] = arb(1)
        return cls(k, n, d)

    def like(self, v: arb) -> MSeries:
        """A constant of the same shape."""
        return MSeries.const(v, self.k, self.n)

    # ------------------------------------------------------------ what arb_series callers read
    def __getitem__(self, j: int) -> arb:
        if j != 0:
            raise IndexError("only the constant term is read by index")
        return self.d.get((0,) * self.k, arb(0))

    def coeffs(self) -> list[arb]:
        return list(self.d.values())

    def terms(self) -> Iterator[tuple[Key, arb]]:
        return iter(self.d.items())

    # ------------------------------------------------------------ arithmetic
    def _lift(self, o: object) -> MSeries:
        if isinstance(o, MSeries):
            return o
        return self.like(arb(o))  # type: ignore[arg-type]

    def __add__(self, o: object) -> MSeries:
        o = self._lift(o)
        d = dict(self.d)
        for a, v in o.d.items():
            d[a] = d[a] + v if a in d else v
        return MSeries(self.k, self.n, d)

    __radd__ = __add__

    def __neg__(self) -> MSeries:
        return MSeries(self.k, self.n, {a: -v for a, v in self.d.items()})

    def __pos__(self) -> MSeries:
        return self

    def __sub__(self, o: object) -> MSeries:
        return self + (-self._lift(o))

    def __rsub__(self, o: object) -> MSeries:
        return self._lift(o) - self

    def __mul__(self, o: object) -> MSeries:
        if not isinstance(o, MSeries):
            s = arb(o)  # type: ignore[arg-type]
            return MSeries(self.k, self.n, {a: v * s for a, v in self.d.items()})
        n = self.n
        out: dict[Key, arb] = {}
        right = [(b, sum(b), w) for b, w in o.d.items()]
        for a, v in self.d.items():
            da = sum(a)
            for b, db, w in right:
                if da + db >= n:
                    continue
                key = tuple(x + y for x, y in zip(a, b, strict=True))
                p = v * w
                out[key] = out[key] + p if key in out else p
        return MSeries(self.k, n, out)

    __rmul__ = __mul__

    def __truediv__(self, o: object) -> MSeries:
        if not isinstance(o, MSeries):
            return self * (1 / arb(o))  # type: ignore[arg-type]
        return self * o.inv()

    def __rtruediv__(self, o: object) -> MSeries:
        return self.inv() * arb(o)  # type: ignore[arg-type]

    # ------------------------------------------------------------ elementary functions
    def _compose(self, fn: Callable[[arb_series], arb_series]) -> MSeries:
        """φ(c + h) = Σ_k a_k h^k with a_k φ's univariate coefficients at the constant term c."""
        c = self[0]
        old = ctx.cap
        ctx.cap = self.n
        try:
            u = fn(arb_series([c, 1], prec=self.n) if self.n > 1 else arb_series([c], prec=1))
        finally:
            ctx.cap = old
        a = [u[j] if j < len(u) else arb(0) for j in range(self.n)]
        h = MSeries(self.k, self.n, {k: v for k, v in self.d.items() if any(k)})
        res = self.like(a[-1])
        for j in range(self.n - 2, -1, -1):  # Horner; h has no constant term, so truncation is exact
            res = res * h + a[j]
        return res

    def inv(self) -> MSeries:
        return self._compose(lambda u: 1 / u)

    def exp(self) -> MSeries:
        return self._compose(lambda u: u.exp())

    def log(self) -> MSeries:
        return self._compose(lambda u: u.log())

    def sqrt(self) -> MSeries:
        return self._compose(lambda u: u.sqrt())

    def sin(self) -> MSeries:
        return self._compose(lambda u: u.sin())

    def cos(self) -> MSeries:
        return self._compose(lambda u: u.cos())

    def tan(self) -> MSeries:
        return self._compose(lambda u: u.tan())

    def atan(self) -> MSeries:
        return self._compose(lambda u: u.atan())

    def asin(self) -> MSeries:
        return self._compose(lambda u: u.asin())

    def acos(self) -> MSeries:
        return self._compose(lambda u: u.acos())
