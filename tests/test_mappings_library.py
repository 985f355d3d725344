"""The mapping library (docs/mappings.md): one definition of xi per mapping, mu and nu derived, the
kinds each supports, and the applicability verdicts on boundaries whose answer is known by hand."""

from __future__ import annotations

import math

import pytest
import sympy as sp

from hons_codegen.analysis.cases import CASES, run_case
from hons_codegen.cli import main
from hons_codegen.derive.mapping import generic
from hons_codegen.derive.mappings import KINDS, MAPPINGS, Bound
from hons_codegen.derive.mappings.base import HD, LD, H, L, X, derive_forms
from hons_codegen.derive.mappings.questions import NO, YES, analyse
from hons_codegen.spec.expressions import T
from hons_codegen.spec.model import Piece
from hons_codegen.verify.checks.printed import mu_nu_printed, same
from tests.ctools import EXAMPLES

R = sp.Rational


def _bound(name: str, **vals) -> Bound:
    m = MAPPINGS[name]
    v = {p.key: p.default(2) for p in m.params}
    v.update({k: sp.Rational(x) for k, x in vals.items()})
    return Bound(m, tuple(v.items()))


def _supported(name: str) -> list[str]:
    m = MAPPINGS[name]
    st = m.structural({p.key: p.default(2) for p in m.params})
    return [k for k in KINDS if derive_forms(m, k, st).form is not None]


@pytest.mark.parametrize("name", list(MAPPINGS))
def test_identity_xi_dot_is_mu_x_dot_plus_nu(name):
    """d/dt xi(x(t), L(t), H(t)) = mu x' + nu with L', H' for L_dot, H_dot: exactly, every kind, every branch."""
    m = MAPPINGS[name]
    st = m.structural({p.key: p.default(2) for p in m.params})
    xf, lf, hf = (sp.Function(s, real=True)(T) for s in ("xf", "lf", "hf"))
    for kind in _supported(name):
        f = derive_forms(m, kind, st).form
        rep = {X: xf, L: lf, H: hf, LD: sp.diff(lf, T), HD: sp.diff(hf, T)}
        res = sp.piecewise_fold(sp.diff(f.xi.subs(rep), T) - (f.mu.subs(rep) * sp.diff(xf, T) + f.nu.subs(rep)))
        parts = [e for e, _c in res.args] if isinstance(res, sp.Piecewise) else [res]
        assert all(sp.simplify(sp.together(p)) == 0 for p in parts), (name, kind)
        assert same(sp.diff(f.xi, X), f.mu), (name, kind)


def test_kinds_each_mapping_supports():
    """Derived, not declared: (21) and (31) tend to 0 without bounds (Remarks 5-6); (25) and (28) to x."""
    assert _supported("umf") == list(KINDS)
    assert _supported("nmf21") == ["two-sided"]
    assert _supported("nmf25") == list(KINDS)
    assert _supported("nmf28") == list(KINDS)
    assert _supported("nmf31") == ["two-sided", "lower", "upper"]
    assert _supported("identity") == ["none"]
    assert "0" in derive_forms(MAPPINGS["nmf21"], "none").why


def test_umf_derived_mu_is_printed_33_exactly():
    """The derived mu is (33) as a tree (so the generated code is byte-identical); nu equals (34)."""
    f = generic("two-sided")
    printed_mu, printed_nu = mu_nu_printed("umf")
    assert f.mu == printed_mu
    assert same(f.nu, printed_nu)
    assert (generic("none").xi, generic("none").mu, generic("none").nu) == (X, 1, 0)  # Remark 9


@pytest.mark.parametrize("name", ["nmf21", "nmf25"])
def test_derived_mu_nu_equal_the_papers_23_24_27(name):
    f = derive_forms(MAPPINGS[name], "two-sided").form
    mu, nu = mu_nu_printed(name)
    assert same(f.mu, mu)
    if name == "nmf21":
        assert same(f.nu, nu)  # (24)
    else:  # (26) prints nu = 0: true only for constant bounds
        assert not same(f.nu, nu) and same(f.nu.subs({LD: 0, HD: 0}), 0)


def test_nmf28_follows_30_on_each_side_of_zero():
    xi = derive_forms(MAPPINGS["nmf28"], "two-sided", (("m", 2),)).form.xi
    vals = {L: -1, H: 2}
    assert xi.subs({**vals, X: R(-1, 2)}) == R(-1, 2) / (1 - R(1, 16))
    assert xi.subs({**vals, X: 1}) == 1 / (1 - R(1, 16))


# ---------------------------------------------------------------- verdicts known by hand

L5, H5 = R(1, 5), R(9, 5)  # 0 < L < H: case 5; sqrt(L H) = 3/5


def test_nmf21_case5_mu_vanishes_at_sqrt_LH():
    """(23): mu = (x^2 - L H)/... = 0 at x = sqrt(L H): located there, so (21) does not apply to case 5."""
    pc = Piece(None, None, L5 + 0 * T, H5 + 0 * T)
    a = analyse(_bound("nmf21"), pc, 20.0, R(7, 20) + sp.sin(T) / 20, "x1", 2)
    assert a["applies"].verdict == YES  # no condition of its own: the analysis says why it fails
    assert a["mu_vanishes"].verdict == YES and a["monotone"].verdict == NO
    assert a["mu_vanishes"].where[0]["x"] == pytest.approx(math.sqrt(float(L5 * H5)), abs=1e-5)
    assert a["barrier"].verdict == NO  # xi -> +oo at L+ (residue L/(H - L) > 0)
    assert a["other_preimage"].verdict == YES


def test_nmf21_case2_keeps_mu_but_loses_the_barrier_where_L_is_0():
    """Case 2 (L <= 0 < H, L = 0 at t = pi): mu stays positive (at L = 0, mu = 1/(H - x)^2), but
    x/((x - L)(H - x)) -> 1/H as x -> L = 0: no barrier there. Remark 5 gives mu = 0 as the reason."""
    r = run_case(MAPPINGS["nmf21"], next(c for c in CASES if c.key == "2"))
    assert r["verdict"] == NO and r["agrees"] is True
    assert r["failing"] == ["barrier"] and r["reason_agrees"] is False
    where = r["pieces"][0]["barrier"]["where"][0]
    assert where["t"] == pytest.approx(math.pi, abs=1e-4) and abs(where["x"]) < 1e-6


def test_nmf31_needs_its_constants():
    """(31) with L_bar below max L fails its condition, located in time; raised, it applies (case 6)."""
    pc = Piece(None, None, sp.sin(T) - R(1, 2), sp.sin(T) + R(1, 2))
    low = analyse(_bound("nmf31"), pc, 20.0, sp.sin(T), "x1", 2)
    assert low["applies"].verdict == NO and "L < L_bar fails at t = 0.5" in low["applies"].detail
    ok = analyse(_bound("nmf31", L_bar=1, H_under=-1), pc, 20.0, sp.sin(T), "x1", 2)
    assert ok["applies"].verdict == YES and ok["mu_vanishes"].verdict == NO and ok["barrier"].verdict == YES


def test_nmf28_case5_no_barrier_at_the_lower_bound():
    """With 0 < L the branch x <= 0 of (30) is empty: xi = x/(1 - (x/H)^2m) is finite at x = L."""
    pc = Piece(None, None, L5 + 0 * T, H5 + 0 * T)
    a = analyse(_bound("nmf28"), pc, 20.0, R(1, 2) + 0 * T, "x1", 2)
    assert a["mu_vanishes"].verdict == NO and a["monotone"].verdict == YES
    assert a["barrier"].verdict == NO and "finite as x -> L+" in a["barrier"].detail


@pytest.mark.parametrize("case", CASES, ids=[c.key for c in CASES])
def test_umf_works_in_every_case(case):
    """Remark 7 and Fig. 7: (14) in cases 1-6, unconstrained and switching."""
    r = run_case(MAPPINGS["umf"], case)
    assert r["verdict"] == YES and r["agrees"] is True, r["notes"]


# ---------------------------------------------------------------- specs select mappings

def _spec(tmp_path, text: str):
    p = tmp_path / "s.yaml"
    p.write_text((EXAMPLES / "example1.yaml").read_text() + text)
    return p


def test_spec_selects_mappings_and_bad_choices_are_located(tmp_path, capsys):
    good = _spec(tmp_path, "mapping: nmf28\nmapping_params:\n  nmf28: {m: 2}\n")
    assert main(["generate", str(good), "-o", str(tmp_path / "out")]) == 0
    assert "(28)-(30)" in (tmp_path / "out" / "example1_controller.c").read_text()
    capsys.readouterr()
    bad = _spec(tmp_path, "mapping: nmf9\nmapping_params:\n  nmf31: {L_bar: -0.5, q: 1}\n  nmf28: {m: 1}\n")
    assert main(["generate", str(bad), "-o", str(tmp_path / "bad")]) == 2
    err = capsys.readouterr().err
    assert "mapping: unknown mapping 'nmf9'" in err
    assert "mapping_params.nmf31.q: nmf31 (31) has no constant 'q'" in err
    assert not (tmp_path / "bad").exists()
    low = _spec(tmp_path, "mapping: nmf31\nmapping_params:\n  nmf31: {L_bar: -0.5}\n")
    assert main(["generate", str(low), "-o", str(tmp_path / "low")]) == 2
    err = capsys.readouterr().err
    line = len((EXAMPLES / "example1.yaml").read_text().splitlines()) + 1
    assert f"s.yaml:{line}: mapping: nmf31 (31) does not apply to x1: (31): L < L_bar fails at t = 0.97" in err
    m1 = _spec(tmp_path, "mapping: nmf28\nmapping_params:\n  nmf28: {m: 1}\n")
    assert main(["generate", str(m1), "-o", str(tmp_path / "m1")]) == 2
    assert "2m > n = 2" in capsys.readouterr().err


def test_a_state_can_choose_its_own_mapping(tmp_path):
    text = (EXAMPLES / "example1.yaml").read_text().replace(
        "    L_bar: 0.1\n    H_under: -0.1\n  - name: x2", "    L_bar: 0.1\n    H_under: -0.1\n    mapping: nmf21\n  - name: x2", 1)
    p = tmp_path / "s.yaml"
    p.write_text(text)
    from hons_codegen.derive.load import load_spec

    spec = load_spec(p)
    assert [st.mapping for st in spec.states] == ["nmf21", "umf"]


def test_library_owns_where_mu_nu_are_printed_and_their_special_case():
    """Each mapping says where the paper prints its mu, nu (``eq_printed``) exactly when the paper does
    (verify's typed-again formulas); the derived mu equals the printed one, and the derived nu equals
    the printed one except where the library notes the special case it holds for: there the two differ
    in general and agree for constant L, H (dL/dt = dH/dt = 0)."""
    noted = []
    for name, m in MAPPINGS.items():
        pr = mu_nu_printed(name)
        assert bool(m.eq_printed) == (pr is not None), name
        if pr is None:
            assert not m.printed_nu_note, name
            continue
        f = derive_forms(m, "two-sided").form
        assert same(f.mu, pr[0]), name
        if not m.printed_nu_note:
            assert same(f.nu, pr[1]), name
            continue
        noted.append(name)
        assert not same(f.nu, pr[1]), f"{name}: the note is not needed, the printed nu holds"
        assert same(f.nu.subs({LD: 0, HD: 0}), pr[1].subs({LD: 0, HD: 0})), name
    assert noted == ["nmf25"]  # (26): nu = 0 for constant L, H only


def test_verify_reads_the_printed_equations_and_special_case_from_the_library(tmp_path):
    """map.printed on a spec with (25): labelled with the library's eq_printed, the derived nu passes
    with the library's note (the paper's (26) holds for constant L, H only)."""
    from hons_codegen.derive.load import load_spec
    from hons_codegen.verify.checks.mapping import printed_derivatives
    from hons_codegen.verify.registry import PASS, Subject

    outs = list(printed_derivatives(Subject.of(load_spec(_spec(tmp_path, "mapping: nmf25\n")))))
    assert [o.instance for o in outs] == [f"nmf25 {MAPPINGS['nmf25'].eq_printed}"]
    assert outs[0].status == PASS and MAPPINGS["nmf25"].printed_nu_note in outs[0].detail
