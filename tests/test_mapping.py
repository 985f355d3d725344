"""The UMF (14) and mu (33), nu (34): the identity d xi/dt = mu x' + nu, exactly, for the
example's own boundaries and every one-sided form; the limits of Remark 9."""

from __future__ import annotations

import pytest
import sympy as sp

from hons_codegen.derive.load import load_spec
from hons_codegen.derive.mapping import HUND, LBAR, H, L, X, generic, piece_map, umf
from hons_codegen.spec.expressions import T
from hons_codegen.spec.model import Piece
from tests.ctools import EXAMPLES, ROOT


def identity_residual(pm, lbar, hund) -> sp.Expr:
    """d/dt xi(x(t), t) - (mu x'(t) + nu), with x an undefined function of t."""
    xf = sp.Function("xf", real=True)(T)
    xi = pm.instantiate(pm.form.xi, xf, lbar, hund)
    mu = pm.instantiate(pm.form.mu, xf, lbar, hund)
    nu = pm.instantiate(pm.form.nu, xf, lbar, hund)
    return sp.simplify(sp.together(sp.diff(xi, T) - (mu * sp.diff(xf, T) + nu)))


@pytest.mark.parametrize("spec_file", [EXAMPLES / "example1.yaml", ROOT / "tests" / "specs" / "general.yaml"])
def test_umf_identity_for_spec_boundaries(spec_file):
    spec = load_spec(spec_file)
    checked = 0
    for st in spec.states:
        for piece in st.pieces:
            assert identity_residual(piece_map(piece), st.L_bar, st.H_under) == 0
            checked += 1
    assert checked >= 2


def test_identity_catches_a_wrong_nu():
    piece = Piece(None, None, sp.sin(T) - 2, 3 + sp.cos(T))
    pm = piece_map(piece)
    bad = type(pm)(pm.piece, type(pm.form)(pm.form.kind, pm.form.xi, pm.form.mu, -pm.form.nu), pm.lower, pm.upper,
                   pm.lower_dot, pm.upper_dot)
    assert identity_residual(bad, sp.Rational(1, 10), -sp.Rational(1, 10)) != 0


def test_one_sided_forms_are_the_limits():
    """Hand-derived limits of (14) and (33), compared with the derived forms."""
    lower = generic("lower")
    assert sp.simplify(lower.xi - (X / 2 - (L * X + LBAR) / (2 * (X - L)))) == 0
    assert sp.simplify(lower.mu - (sp.Rational(1, 2) + (L**2 + LBAR) / (2 * (X - L) ** 2))) == 0
    upper = generic("upper")
    assert sp.simplify(upper.xi - ((H * X - HUND) / (2 * (H - X)) + X / 2)) == 0
    assert sp.simplify(upper.mu - (sp.Rational(1, 2) + (H**2 - HUND) / (2 * (H - X) ** 2))) == 0
    none = generic("none")
    assert (none.xi, none.mu, none.nu) == (X, 1, 0)  # Remark 9


def test_mu_is_dxi_dx_and_positive_under_15():
    two = generic("two-sided")
    assert sp.simplify(sp.diff(two.xi, X) - two.mu) == 0
    # (15) as L^2 + Lbar = a > 0, H^2 - Hunder = b > 0; inside the set x = L + d1, H = x + d2
    a, b, d1, d2 = sp.symbols("a b d1 d2", positive=True)
    mu = sp.simplify(two.mu.subs({LBAR: a - L**2, HUND: H**2 - b}).subs(H, X + d2).subs(X, L + d1))
    assert mu.is_positive is True, mu
    # and without (15) it can be negative: the check is not vacuous
    assert two.mu.subs({LBAR: -2, HUND: 2, L: -1, H: 1, X: 0}) < 0


def test_umf_blows_up_at_boundaries():
    f = umf(X, L, H, LBAR, HUND).subs({L: -1, H: 2, LBAR: sp.Rational(1, 10), HUND: -sp.Rational(1, 10)})
    assert sp.limit(f, X, 2, "-") == sp.oo
    assert sp.limit(f, X, -1, "+") == -sp.oo


def test_example1_spec_loads_with_corrected_l1():
    spec = load_spec(EXAMPLES / "example1.yaml")
    assert spec.states[0].pieces[0].lower.subs(T, 0) == sp.Rational(-19, 20)


@pytest.mark.parametrize("name", ["example1", "example2", "fig2_nmf21", "fig5_case6", "fig5_nmf31", "fig7a_positive",
                                  "fig7b_negative"])
def test_the_derivation_substitutes_as_sympy_subs_does(name: str) -> None:
    """The derivation puts each state's x, L_i(t), H_i(t) and constants into the generic forms by a
    structural replacement (``xreplace``: the keys are symbols). sympy's simultaneous ``subs`` is the
    independent reading of the same substitution: the two agree on every xi_i, alpha_0 and mu_n."""
    import sympy as sp

    from hons_codegen.derive.derivation import derive
    from hons_codegen.derive.load import load_spec
    from hons_codegen.derive.mapping import H, L, X

    spec = load_spec(ROOT / "examples" / f"{name}.yaml")
    for runtime in (False, True):
        d = derive(spec, runtime_params=runtime)
        for sb in d.states:
            i = sb.index
            for pb in sb.pieces:
                base = {**pb.pmap.bound.subs, **{g: s for s, g in ((pb.lower, L), (pb.upper, H)) if s is not None}}
                forms = {d.xi[i]: (pb.pmap.form.xi, d.x[i]), d.alpha[0]: (pb.pmap.form.xi, d.reference[0].symbol),
                         d.mu_n: (pb.pmap.form.mu, d.x[i])}
                for q in pb.values:
                    generic, at = forms[q.symbol]
                    expected = generic.subs({X: at, **base}, simultaneous=True)
                    assert q.expr == expected or sp.simplify(q.expr - expected) == 0, (name, q.symbol)
