"""The control law of docs/mathematics.md §6 ((36)-(61)) as an ordered list of named sympy quantities.

Each quantity is defined over the inputs (t, x, theta) and the symbols of quantities defined
before it, so a printer can emit one named temporary per line in derivation order, and the
checks can substitute back to get any quantity as a closed expression.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import sympy as sp

from hons_codegen.derive.mapping import H, L, PieceMap, X, piece_map
from hons_codegen.derive.mappings import for_state
from hons_codegen.derive.params import Slot, design_params
from hons_codegen.spec.expressions import AbsPow, T
from hons_codegen.spec.model import FuzzyLayout, Piece, Spec


@dataclass(frozen=True)
class Quantity:
    symbol: sp.Symbol
    expr: sp.Expr
    eq: str
    doc: str

    @property
    def name(self) -> str:
        return self.symbol.name


@dataclass(frozen=True)
class Fuzzy:
    """||Omega_i||^2 of Lemma 2 (6): emitted as a call to a shared, overflow-safe helper."""

    symbol: sp.Symbol
    step: int  # 0-based
    inputs: tuple[sp.Expr, ...]
    layout: FuzzyLayout

    @property
    def name(self) -> str:
        return self.symbol.name


@dataclass(frozen=True)
class PieceBlock:
    """The mapping of one state on one time piece: bounds, the in-set test, and outputs."""

    piece: Piece
    pmap: PieceMap
    bounds: tuple[Quantity, ...]  # L_i, H_i as functions of t (those that are finite)
    values: tuple[Quantity, ...]  # xi_i, mu_i, alpha_0 in terms of L_i, H_i, x_i, y_d
    lower: sp.Symbol | None = None  # the symbol of L_i among ``bounds`` (its role), None when infinite
    upper: sp.Symbol | None = None  # the symbol of H_i among ``bounds``

    def generic(self) -> dict[sp.Symbol, sp.Symbol]:
        """This piece's bound symbols -> the mapping library's generic L, H."""
        return {s: g for s, g in ((self.lower, L), (self.upper, H)) if s is not None}


@dataclass(frozen=True)
class StateBlock:
    index: int  # 0-based
    name: str
    outputs: tuple[sp.Symbol, ...]  # assigned in every piece
    pieces: tuple[PieceBlock, ...]


@dataclass(frozen=True)
class StepBlock:
    index: int  # 0-based
    title: str
    items: tuple[Quantity | Fuzzy, ...]


@dataclass
class Derivation:
    spec: Spec
    t: sp.Symbol
    x: tuple[sp.Symbol, ...]
    theta: tuple[sp.Symbol, ...]
    reference: tuple[Quantity, ...]
    states: tuple[StateBlock, ...]
    steps: tuple[StepBlock, ...]
    u: sp.Symbol
    theta_dot: tuple[sp.Symbol, ...]
    xi: tuple[sp.Symbol, ...]
    e: tuple[sp.Symbol, ...]
    alpha: tuple[sp.Symbol, ...]  # alpha_0 .. alpha_{n-1}
    omega2: tuple[sp.Symbol, ...]
    mu_n: sp.Symbol
    constants: dict[str, sp.Expr] = field(default_factory=dict)
    params: tuple[Slot, ...] = ()  # runtime design parameters (codegen.runtime_params); () when folded

    def step_quantities(self) -> list[Quantity]:
        return [q for b in self.steps for q in b.items if isinstance(q, Quantity)]

    def fuzzies(self) -> list[Fuzzy]:
        return [q for b in self.steps for q in b.items if isinstance(q, Fuzzy)]


def _sym(name: str, positive: bool = False) -> sp.Symbol:
    return sp.Symbol(name, positive=True) if positive else sp.Symbol(name, real=True)


def derive(spec: Spec, runtime_params: bool = False) -> Derivation:
    """The law of ``spec``; with ``runtime_params`` over symbols for the design constants
    (``derive.params``), else with the spec's numbers folded in (what verify checks)."""
    n = spec.n
    dp = design_params(spec, runtime_params)
    p = spec.p
    x = spec.symbols
    theta = tuple(_sym(f"theta_{i + 1}", positive=True) for i in range(n))

    # reference y_d and derivatives up to order n-1 (Assumption 2)
    yd_syms = tuple(_sym(f"yd_{k}") for k in range(n))
    reference = []
    d = spec.reference
    for k in range(n):
        reference.append(Quantity(yd_syms[k], d, "A2", f"y_d^({k})" if k else "y_d"))
        d = sp.diff(d, T)

    xi = tuple(_sym(f"xi_{i + 1}") for i in range(n))
    alpha = tuple(_sym(f"alpha_{i}") for i in range(n))
    mu_n = _sym(f"mu_{n}", positive=True)
    states = []
    for i, st in enumerate(spec.states):
        outs = [xi[i]] + ([alpha[0]] if i == 0 else []) + ([mu_n] if i == n - 1 else [])
        blocks = []
        bound = for_state(spec, i)
        m = bound.mapping
        what = "unified mapping of" if m.name == "umf" else f"{m.title}: xi of"
        for piece in st.pieces:
            pm = piece_map(piece, bound)
            lsym, hsym = _sym(f"L_{i + 1}"), _sym(f"H_{i + 1}")
            bounds = []
            if piece.lower is not None:
                bounds.append(Quantity(lsym, piece.lower, "(13)", f"lower boundary L_{i + 1}(t)"))
            if piece.upper is not None:
                bounds.append(Quantity(hsym, piece.upper, "(13)", f"upper boundary H_{i + 1}(t)"))
            local = {}
            if piece.lower is not None:
                local[L] = lsym
            if piece.upper is not None:
                local[H] = hsym
            base = {**bound.subs, **local}
            vals = [Quantity(xi[i], pm.form.xi.xreplace({X: x[i], **base}), m.eq,
                             f"{what} {st.name}")]
            if i == 0:
                vals.append(Quantity(alpha[0], pm.form.xi.xreplace({X: yd_syms[0], **base}),
                                     "(36)", f"alpha_0: {m.eq} applied to y_d on x_1's boundaries"))
            if i == n - 1:
                vals.append(Quantity(mu_n, pm.form.mu.xreplace({X: x[i], **base}), m.eq_mu,
                                     f"mu_{n} = d xi_{n} / d x_{n}"))
            blocks.append(PieceBlock(piece, pm, tuple(bounds), tuple(vals),
                                     lsym if piece.lower is not None else None,
                                     hsym if piece.upper is not None else None))
        states.append(StateBlock(i, st.name, tuple(outs), tuple(blocks)))

    steps = []
    e_syms = tuple(_sym(f"e_{i + 1}") for i in range(n))
    omega2 = tuple(_sym(f"omega2_{i + 1}", positive=True) for i in range(n))
    u = _sym("u")
    theta_dot = tuple(_sym(f"theta_dot_{i + 1}") for i in range(n))
    constants: dict[str, sp.Expr] = {}
    for i in range(n):
        k = i + 1
        last = i == n - 1
        P = spec.P(i)
        p_i = spec.states[i].p
        a_i, delta_i = dp.a[i], dp.delta[i]
        ki = P * dp.r2 - p - 1
        constants[f"k_{k}"] = ki
        constants[f"P_{k}"] = P
        prev = alpha[0] if i == 0 else alpha[i]
        items: list[Quantity | Fuzzy] = []
        e_i = e_syms[i]
        items.append(Quantity(e_i, xi[i] - prev, "(36)", f"error e_{k} = xi_{k} - alpha_{i}"))
        z = tuple(x[: i + 1]) + (xi[i],) + tuple(yd_syms[: i + 1]) + (theta[i],)
        items.append(Fuzzy(omega2[i], i, z, spec.fuzzy[i]))
        psi = _sym(f"Psi_{k}", positive=True)
        items.append(Quantity(psi, a_i + sp.sqrt(1 + theta[i] ** 2) / (4 * a_i * omega2[i]),
                              "(40)" if i == 0 else "(50)", f"Psi_{k}"))
        phi = _sym(f"phi_{k}", positive=True)
        young = (p_i / ((P - 1) * delta_i)) ** (p_i / (P - 1))
        items.append(Quantity(phi, ((P - 1) * psi / (p + 1)) ** ((p + 1) / (P - 1)) * young,
                              "(40)" if i == 0 else "(50)", f"phi_{k}: tight Young constant, sup = delta_{k}"))
        e2k = _sym(f"e2k_{k}", positive=True)
        items.append(Quantity(e2k, AbsPow(e_i, 2 * ki), "(44)", f"|e_{k}|^(2 k_{k}), k_{k} = {ki}"))
        g = _sym(f"G_{k}", positive=True)
        items.append(Quantity(g, dp.lambda1[i] + dp.lambda2[i] * e2k / sp.sqrt(e2k + dp.epsilon[i] ** 2) + phi,
                              "(60)" if last else "(53)", f"G_{k}"))
        lam = _sym(f"Lambda_{k}", positive=True)
        if not last:
            items.append(Quantity(lam, g ** (1 / p_i), "(53)", f"Lambda_{k} = G_{k}^(1/p_{k})"))
            items.append(Quantity(alpha[i + 1], -lam * e_i, "(52)", f"virtual control alpha_{k}"))
        else:
            gain = _sym(f"gain_{k}", positive=True)
            items.append(Quantity(gain, g / (mu_n * dp.g_lower), "(60)", f"G_{k} / (mu_{k} g_lower)"))
            items.append(Quantity(lam, gain ** (1 / p_i), "(60)", f"Lambda_{k} = (G_{k} / (mu_{k} g_lower))^(1/p_{k})"))
            items.append(Quantity(u, -lam * e_i, "(59)", "control input u"))
        eq = "(45)" if i == 0 else ("(61)" if last else "(54)")
        items.append(Quantity(theta_dot[i], dp.gamma[i] * AbsPow(e_i, P - 1) / (4 * a_i * omega2[i])
                              - dp.sigma[i] * theta[i], eq, f"adaptive law d theta_{k} / dt"))
        title = f"step {k} of {n}" + (": actual control" if last else ": virtual control")
        steps.append(StepBlock(i, title, tuple(items)))

    return Derivation(spec=spec, t=T, x=x, theta=theta, reference=tuple(reference), states=tuple(states),
                      steps=tuple(steps), u=u, theta_dot=theta_dot, xi=xi, e=e_syms, alpha=alpha,
                      omega2=omega2, mu_n=mu_n, constants=constants, params=dp.slots)
