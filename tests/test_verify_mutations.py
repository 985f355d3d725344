"""Every verify check can fail: break what it checks and assert that check's id reports a failure.

Mutations swap one quantity of the derivation (dataclasses.replace), one mapping form, one spec
field (bypassing the loader), one constant a lemma claims (monkeypatch), or one generated file.
"""

from __future__ import annotations

import dataclasses as dc
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from hons_codegen.derive import mapping
from hons_codegen.derive.derivation import Derivation, Quantity, derive
from hons_codegen.derive.load import load_spec
from hons_codegen.derive.mapping import HUND, LBAR, H, L, X
from hons_codegen.spec.expressions import T, parse
from hons_codegen.spec.intervals import compile_point
from hons_codegen.verify.checks import implementation as impl_checks
from hons_codegen.verify.checks import law as law_checks
from hons_codegen.verify.checks import lemmas as lemma_checks
from hons_codegen.verify.checks import settling as settling_checks
from hons_codegen.verify.registry import ERRATUM, FAIL, HOLDS_ON, NOT_RUN, PASS, Subject, run_all

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def spec():
    return load_spec(ROOT / "examples" / "example1.yaml")


@pytest.fixture(scope="module")
def subj(spec):
    return Subject.of(spec)


def statuses(subj: Subject, cid: str) -> list[str]:
    rs = run_all(subj, only=[cid])
    assert rs, f"no check {cid}"
    return [r.status for r in rs]


def fails(subj: Subject, cid: str) -> bool:
    return FAIL in statuses(subj, cid)


# ---------------------------------------------------------------- mutation helpers

def swap_step(d: Derivation, name: str, fn) -> Derivation:
    """A derivation with the step quantity ``name`` replaced by fn(old_expr, quantities_by_name)."""
    steps = []
    hit = False
    for sb in d.steps:
        by = {it.name: it for it in sb.items if isinstance(it, Quantity)}
        items = []
        for it in sb.items:
            if isinstance(it, Quantity) and it.name == name:
                it = dc.replace(it, expr=fn(it.expr, by))
                hit = True
            items.append(it)
        steps.append(dc.replace(sb, items=tuple(items)))
    assert hit, name
    return dc.replace(d, steps=tuple(steps))


def swap_value(d: Derivation, state: int, sym: sp.Symbol, fn) -> Derivation:
    """Replace a per-piece value (xi_i, alpha_0, mu_n) of state ``state`` by fn(old_expr, piece_block)."""
    sb = d.states[state]
    pieces = []
    for pb in sb.pieces:
        vals = tuple(dc.replace(q, expr=fn(q.expr, pb)) if q.symbol == sym else q for q in pb.values)
        pieces.append(dc.replace(pb, values=vals))
    states = list(d.states)
    states[state] = dc.replace(sb, pieces=tuple(pieces))
    return dc.replace(d, states=tuple(states))


def with_derivation(subj: Subject, d: Derivation) -> Subject:
    return dc.replace(subj, derivation=d)


def with_spec(spec, **kw) -> Subject:
    s = dc.replace(spec, **kw)
    return Subject.of(s)


def replace_piece(spec, i: int, **kw):
    st = spec.states[i]
    pc = dc.replace(st.pieces[0], **kw)
    states = list(spec.states)
    states[i] = dc.replace(st, pieces=(pc,) + st.pieces[1:])
    return tuple(states)


def _bounds_syms(pb):
    lo = next(q.symbol for q in pb.bounds if q.symbol.name.startswith("L_"))
    hi = next(q.symbol for q in pb.bounds if q.symbol.name.startswith("H_"))
    return lo, hi


def forms_with(**over):
    def forms(kind: str) -> mapping.GenericForm:
        g = mapping.generic(kind)
        return dc.replace(g, **{k: f(g) for k, f in over.items()})
    return forms


# ---------------------------------------------------------------- baseline

def test_example1_baseline(subj):
    """Unmutated, every check passes except (68), which holds only on a bounded set, and the errata."""
    rs = run_all(subj)
    bad = [(r.name, r.status, r.detail) for r in rs if r.status not in (PASS, ERRATUM)]
    assert [(n, s) for n, s, _ in bad] == [("thm.68[r2 = 3]", HOLDS_ON)], bad


# ---------------------------------------------------------------- the law

def test_printed_44_exponent(subj, spec):
    P1 = spec.P(0)
    d = swap_step(subj.derivation, "Lambda_1", lambda e, q: q["G_1"].symbol ** (1 / P1))
    m = with_derivation(subj, d)
    rs = run_all(m, only=["law.lambda-exponent"])
    bad = [r for r in rs if r.status == FAIL]
    assert len(bad) == 1 and bad[0].instance == "step 1" and "printed (44)" in bad[0].detail
    assert fails(m, "step.46")


def test_phi_too_small(subj):
    d = swap_step(subj.derivation, "phi_1", lambda e, q: e * sp.Rational(9, 10))
    m = with_derivation(subj, d)
    rs = [r for r in run_all(m, only=["law.young-phi"]) if r.status == FAIL]
    assert rs and "too small" in rs[0].detail


def test_phi_not_tight(subj):
    d = swap_step(subj.derivation, "phi_2", lambda e, q: e * 2)
    assert fails(with_derivation(subj, d), "law.young-phi")


def test_step46_without_lambda2_term(subj, spec):
    d = swap_step(subj.derivation, "G_1", lambda e, q: spec.lambda1[0] + q["phi_1"].symbol)
    rs = [r for r in run_all(with_derivation(subj, d), only=["step.46"]) if r.status == FAIL]
    assert rs and "violated" in rs[0].detail


def test_step62_without_mu(subj, spec):
    d = swap_step(subj.derivation, "gain_2", lambda e, q: q["G_2"].symbol / spec.g_lower)
    rs = [r for r in run_all(with_derivation(subj, d), only=["step.46"]) if r.status == FAIL]
    assert rs and rs[0].instance == "step 2"


def test_alpha_scaled(subj):
    d = swap_step(subj.derivation, "alpha_1", lambda e, q: 2 * e)
    assert fails(with_derivation(subj, d), "step.41")


def test_errors_wrong_sign(subj):
    d = swap_step(subj.derivation, "e_2", lambda e, q: subj.derivation.xi[1] + subj.derivation.alpha[1])
    assert fails(with_derivation(subj, d), "law.errors")


def test_psi_too_small(subj):
    d = swap_step(subj.derivation, "Psi_1", lambda e, q: sp.Rational(1, 10) + sp.sqrt(1 + subj.derivation.theta[0] ** 2)
                  / (8 * sp.Rational(1, 10) * subj.derivation.omega2[0]))
    assert fails(with_derivation(subj, d), "law.fuzzy-young")


def test_adaptive_gain_wrong(subj):
    d = swap_step(subj.derivation, "theta_dot_1", lambda e, q: e + e.coeff(sp.Abs(subj.derivation.e[0]))
                  * sp.Abs(subj.derivation.e[0]))
    assert fails(with_derivation(subj, d), "law.adaptive")


def test_mu_n_in_law_wrong(subj):
    d = swap_value(subj.derivation, 1, subj.derivation.mu_n,
                   lambda e, pb: (lambda lo, hi: (lo**2 + sp.Rational(1, 10)) / (2 * (subj.derivation.x[1] - lo))
                                  + (hi**2 + sp.Rational(1, 10)) / (2 * (hi - subj.derivation.x[1]) ** 2))(*_bounds_syms(pb)))
    assert fails(with_derivation(subj, d), "law.mu-n")


# ---------------------------------------------------------------- the mapping (14)

def test_nu_sign_flipped(subj):
    m = dc.replace(subj, forms=forms_with(nu=lambda g: -g.nu))
    assert fails(m, "umf.identity")
    assert fails(m, "umf.ad")


def test_nu_slightly_off_caught_by_ad(subj):
    m = dc.replace(subj, forms=forms_with(nu=lambda g: g.nu + sp.Rational(1, 1000)))
    rs = [r for r in run_all(m, only=["umf.ad"]) if r.status == FAIL]
    assert rs and "nu" in (rs[0].worst or "")


def test_mu_formula_wrong(subj):
    wrong = (L**2 + LBAR) / (2 * (X - L) ** 2) - (H**2 - HUND) / (2 * (H - X) ** 2)
    m = dc.replace(subj, forms=forms_with(mu=lambda g: wrong if g.kind == "two-sided" else g.mu))
    rs = [r for r in run_all(m, only=["umf.mu-positive"]) if r.status == FAIL]
    assert rs and "negative" in rs[0].detail
    assert fails(m, "umf.identity")
    assert fails(m, "umf.monotone")
    assert fails(m, "law.mu-n")


def test_derived_nu_not_the_printed_34(subj):
    m = dc.replace(subj, forms=forms_with(nu=lambda g: 2 * g.nu if g.kind == "two-sided" else g.nu))
    rs = [r for r in run_all(m, only=["map.printed"]) if r.status == FAIL]
    assert rs and "nu" in rs[0].detail and "printed" in rs[0].detail


def test_xi_wrong_constant(subj, spec):
    st = spec.states[0]

    def wrong(e, pb):
        lo, hi = _bounds_syms(pb)
        return mapping.umf(subj.derivation.x[0], lo, hi, st.L_bar, -st.H_under)

    m = with_derivation(subj, swap_value(subj.derivation, 0, subj.derivation.xi[0], wrong))
    assert fails(m, "umf.eq14")
    assert fails(m, "umf.identity")
    assert fails(m, "thm.tracking")


def test_alpha0_wrong(subj):
    m = with_derivation(subj, swap_value(subj.derivation, 0, subj.derivation.alpha[0], lambda e, pb: e + 1))
    assert fails(m, "umf.eq14")


def test_xi_wrong_limit(subj, spec):
    st = spec.states[0]

    def wrong(e, pb):
        lo, hi = _bounds_syms(pb)
        x = subj.derivation.x[0]
        return (hi * x - st.H_under) / (2 * (hi - x)) - (lo * x + st.L_bar) / (4 * (x - lo))

    m = with_derivation(subj, swap_value(subj.derivation, 0, subj.derivation.xi[0], wrong))
    rs = [r for r in run_all(m, only=["umf.limits"]) if r.status == FAIL]
    assert rs and "not x" in rs[0].detail


def test_boundaries_jump_at_switch(spec):
    st = spec.states[0]
    p1 = dc.replace(st.pieces[0], start=None, end=sp.Integer(5), lower=None, upper=None)
    p2 = dc.replace(st.pieces[0], start=sp.Integer(5), end=None, lower=sp.Rational(-3, 2), upper=sp.Rational(3, 2))
    states = (dc.replace(st, pieces=(p1, p2)),) + spec.states[1:]
    assert fails(with_spec(spec, states=states), "umf.switch")


# ---------------------------------------------------------------- the spec over the horizon

def test_bounds_cross_between_grid_points(spec):
    pc = spec.states[1].pieces[0]
    c = sp.Rational(3217, 1000)
    upper = pc.lower + 50 * (T - c) ** 2 - sp.Rational(1, 10**6)
    f = compile_point(upper - pc.lower)
    assert all(f(t) > 0 for t in np.arange(0.0, 20.0, 0.01)), "the dip must fall between grid points"
    m = with_spec(spec, states=replace_piece(spec, 1, upper=upper))
    rs = [r for r in run_all(m, only=["spec.bounds-order"]) if r.status == FAIL]
    assert rs and "violated" in rs[0].detail and rs[0].instance == "x2"


def test_bounds_touch_at_one_instant(spec):
    pc = spec.states[1].pieces[0]
    upper = pc.lower + 50 * (T - sp.Rational(3217, 1000)) ** 2
    assert fails(with_spec(spec, states=replace_piece(spec, 1, upper=upper)), "spec.bounds-order")


def test_condition_15_violated(spec):
    states = list(spec.states)
    states[1] = dc.replace(states[1], L_bar=sp.Rational(-7, 10))
    assert fails(with_spec(spec, states=tuple(states)), "spec.15")


def test_x0_on_the_bound(spec):
    x0 = (spec.states[0].pieces[0].lower.subs(T, 0),) + spec.x0[1:]
    assert fails(with_spec(spec, x0=x0), "spec.x0-inside")


def test_yd_touching_a_bound(spec):
    upper = spec.reference + sp.Rational(3, 10) * (1 - sp.cos(T - sp.Rational(5, 2)))
    rs = [r for r in run_all(with_spec(spec, states=replace_piece(spec, 0, upper=upper)), only=["spec.yd-inside"])
          if r.status == FAIL]
    assert rs and "H_1 - y_d" in rs[0].instance


def test_example1_lower_bound_as_printed(spec):
    """The paper prints L_1 = -0.2*2^(-0.3t) - 0.5 sin t - 0.75: it crosses y_d (examples/rejected)."""
    printed = parse("-0.2*2**(-0.3*t) - 0.5*sin(t) - 0.75", {"t": T})
    rs = [r for r in run_all(with_spec(spec, states=replace_piece(spec, 0, lower=printed)), only=["spec.yd-inside"])
          if r.status == FAIL]
    assert rs and "y_d - L_1" in rs[0].instance


def test_yd_unbounded(spec):
    assert fails(with_spec(spec, reference=1 / (T - sp.Rational(7, 2))), "spec.yd-smooth")


@pytest.mark.parametrize("r2", [sp.Rational(9, 4), sp.Integer(2)])
def test_r2_at_or_below_limit(spec, r2):
    assert fails(with_spec(spec, r2=r2), "spec.r2")


def test_p_not_odd(spec):
    states = list(spec.states)
    states[0] = dc.replace(states[0], p=sp.Integer(2))
    assert fails(with_spec(spec, states=tuple(states)), "spec.powers")


def test_design_constant_zero(spec):
    m = with_spec(spec, lambda1=(sp.Integer(0), sp.Integer(15)))
    assert fails(m, "spec.design")
    assert fails(m, "bound.V")


def test_g_lower_above_nominal_g(spec):
    assert fails(with_spec(spec, g_lower=sp.Rational(5, 2)), "plant.g-lower")


# ---------------------------------------------------------------- lemma constants

def test_lemma3_xi_too_small(subj, monkeypatch):
    monkeypatch.setattr(lemma_checks, "lemma3_xi", lambda p: sp.Integer(1))
    assert fails(subj, "lemma.3-7")


def test_lemma3_8_constant_too_small(subj, monkeypatch):
    orig = lemma_checks.lemma3_8_constant
    monkeypatch.setattr(lemma_checks, "lemma3_8_constant", lambda *a: orig(*a) / 2)
    assert fails(subj, "lemma.3-8")


def test_lemma4_9_without_eps(subj, monkeypatch):
    monkeypatch.setattr(lemma_checks, "lemma4_rhs", lambda chi, eps: chi * chi / np.sqrt(chi * chi + eps * eps))
    assert fails(subj, "lemma.4-9")


def test_lemma4_10_constant_one(subj, monkeypatch):
    monkeypatch.setattr(lemma_checks, "lemma4_10_constant", lambda n, kappa: 1.0)
    rs = run_all(subj, only=["lemma.4-10"])
    assert {r.instance for r in rs if r.status == FAIL} == {"(66): kappa = 3, n = 2", "(72): kappa = 3, n = 2"}


def test_lemma5_pi_wrong(subj, monkeypatch):
    orig = lemma_checks.lemma5_pi
    monkeypatch.setattr(lemma_checks, "lemma5_pi", lambda *a: 2 * orig(*a))
    assert fails(subj, "lemma.5-11")


def test_omega_range_claimed_too_narrow(subj, monkeypatch):
    monkeypatch.setattr(lemma_checks, "omega_claimed", lambda m: (sp.Rational(2, m), sp.Integer(1)))
    assert fails(subj, "lemma.omega-range")


def test_young_eps_constant_too_small(subj, monkeypatch):
    monkeypatch.setattr(law_checks, "young_eps_terms", lambda P, eps: ((P - 1) / P, eps**P / (2 * P)))
    assert fails(subj, "law.young-eps")


# ---------------------------------------------------------------- the settling analysis

def test_64_as_printed_is_false(subj, monkeypatch):
    """(64) printed with the estimate theta = Theta - Theta~ in place of the true weight Theta."""
    monkeypatch.setattr(settling_checks, "theta_young_rhs", lambda tt, th: -tt**2 / 2 + (th - tt) ** 2 / 2)
    assert fails(subj, "bound.64")


def test_65_constant_too_small(subj, monkeypatch):
    orig = settling_checks.r1_constant
    monkeypatch.setattr(settling_checks, "r1_constant", lambda r1: orig(r1) / 2)
    assert fails(subj, "thm.65-67")


def test_66_with_max_instead_of_min(spec, monkeypatch):
    monkeypatch.setattr(settling_checks, "lambda2_bar", lambda s: sp.Max(*s.lambda2))
    assert fails(with_spec(spec, lambda2=(sp.Integer(5), sp.Integer(7))), "thm.66")


def test_68_never_passes(subj, monkeypatch):
    assert statuses(subj, "thm.68") == [HOLDS_ON]
    r2 = subj.spec.r2
    below = settling_checks.printed_68_constant(r2) - 1  # below min_X (X^r2 - X): holds nowhere
    monkeypatch.setattr(settling_checks, "printed_68_constant", lambda r: below)
    assert statuses(subj, "thm.68") == [FAIL]


def _patched_bound(monkeypatch, **change):
    orig = settling_checks.settling_bound

    def bound(spec):
        sb = orig(spec)
        return dc.replace(sb, **{k: f(getattr(sb, k)) for k, f in change.items()})

    monkeypatch.setattr(settling_checks, "settling_bound", bound)


def test_70_lambda1_wrong(subj, monkeypatch):
    _patched_bound(monkeypatch, lambda1=lambda v: 2 * v)
    assert fails(subj, "thm.70")


def test_73_lambda2_not_positive(subj, monkeypatch):
    _patched_bound(monkeypatch, lambda2=lambda v: -v)
    assert fails(subj, "thm.73")


def test_lemma1_bound_halved(subj, monkeypatch):
    orig = settling_checks.lemma1_T
    monkeypatch.setattr(settling_checks, "lemma1_T", lambda *a: orig(*a) / 2)
    assert fails(subj, "lemma.1")


# ---------------------------------------------------------------- the deployment section

def test_actuator_limit_is_not_a_pass(spec):
    """With deployment.u_max the controller clamps u: Theorem 1 then covers only |u| < u_max."""
    from hons_codegen.spec.deployment_section import Deployment

    dep = Deployment(dt=0.01, u_max=2.0, noise_std=(0.0,) * spec.n, x0_box=tuple((v, v) for v in map(float, spec.x0)),
                     delay=0, disturbance=sp.Integer(0), uncertainty={}, cases=1, seed=1, error_after=0.0,
                     error_max=None)
    rs = run_all(with_spec(spec, deployment=dep), only=["deploy.saturation"])
    assert [r.status for r in rs] == [HOLDS_ON] and "|u| < 2" in rs[0].detail and rs[0].holds_on


# ---------------------------------------------------------------- generated code

def _render_replacing(old: str, new: str, suffix: str):
    from hons_codegen.codegen.emit import render

    def r(spec):
        files = dict(render(spec).files)
        key = next(k for k in files if k.endswith(suffix))
        assert old in files[key], f"{old!r} not in {key}"
        files[key] = files[key].replace(old, new, 1)
        return files

    return r


def test_generated_c_constant_changed(subj):
    m = dc.replace(subj, render=_render_replacing("phi_1 + 15.0", "phi_1 + 15.5", "_controller.c"))
    assert fails(m, "impl.c-law")


def test_generated_c_does_not_compile(subj):
    m = dc.replace(subj, render=_render_replacing("phi_1 + 15.0", "phi_1 + ", "_controller.c"))
    rs = [r for r in run_all(m, only=["impl.c-law"]) if r.status == FAIL]
    assert rs and "does not compile" in rs[0].detail


def test_no_compiler_is_not_a_pass(subj, monkeypatch):
    monkeypatch.setattr(impl_checks, "find_cc", lambda: None)
    assert statuses(subj, "impl.c-law") == [NOT_RUN]


def test_generated_python_constant_changed(subj):
    m = dc.replace(subj, render=_render_replacing("25.0*c1_0*abs(e_1)", "25.5*c1_0*abs(e_1)", "_controller.py"))
    assert fails(m, "impl.python-law")


def test_casadi_reading_differs_from_sympy(subj, monkeypatch):
    d = swap_step(subj.derivation, "theta_dot_1", lambda e, q: e * sp.Rational(101, 100))
    real = impl_checks.law_function
    monkeypatch.setattr(impl_checks, "law_function", lambda _d: real(d))
    assert fails(subj, "impl.casadi-law")


# ---------------------------------------------------------------- the whole run

def test_a_mutation_fails_the_whole_verify(subj, spec, tmp_path):
    from hons_codegen.verify.runner import build_report, junit_xml

    d = swap_step(subj.derivation, "phi_1", lambda e, q: e / 2)
    rep = build_report(spec, subject=with_derivation(subj, d))
    assert rep.exit_code == 1
    failed = [r for r in rep.results if r.status == FAIL]
    # the generated code is rendered from the spec, so it no longer matches the mutated law either
    assert {r.id for r in failed} == {"law.young-phi", "impl.c-law", "impl.python-law"}
    assert rep.verdict("constraints")["state"] == "not established"
    root = junit_xml(rep).getroot()
    assert int(root.get("failures")) == len(failed)


def test_every_check_has_a_mutation():
    """Keep the suite complete: each registered check id appears in a test of this file."""
    from hons_codegen.verify.registry import PAPER, all_checks

    text = Path(__file__).read_text()
    missing = [c.id for c in all_checks() if c.guarantee != PAPER and f'"{c.id}"' not in text]
    assert not missing, missing


def test_derive_untouched_by_mutations(spec, subj):
    """The helpers copy: the module's derivation is still the real one."""
    assert str(derive(spec).steps[0].items) == str(subj.derivation.steps[0].items)


# ---------------------------------------------------------------- caller-supplied signals

def test_caller_signals_fail_when_the_controller_does_not_check_them(spec):
    """caller.signals probes the generated C with inconsistent caller signals; a controller whose
    check of L_2 < H_2 was taken out (L_2 = H_2 is then not refused as such) fails it."""
    import re

    from hons_codegen.verify.runner import _subject

    subj = _subject(spec, "reference,x2")
    assert FAIL not in statuses(subj, "caller.signals") and HOLDS_ON in statuses(subj, "caller.signals")
    render = subj.render

    def broken(s):
        files = dict(render(s))
        key = f"{s.name}_controller.c"
        files[key], k = re.subn(r"isfinite\(L_2\) && isfinite\(H_2\) && L_2 < H_2", "isfinite(L_2) && isfinite(H_2)",
                                files[key])
        assert k == 1
        return files

    assert fails(dc.replace(subj, render=broken), "caller.signals")
