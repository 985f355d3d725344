"""What verify shares to be fast keeps every check's answer: umf.identity's chain-rule route is
the identity written out for the spec's own L(t), H(t) (checked numerically against it where the
identity fails), the C built before the checks gives the C check's results and leaves nothing
behind, and the checks split over two processes give the serial results, also when the other
process dies."""

from __future__ import annotations

import dataclasses as dc
import math
import os
import random
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest
import sympy as sp

from hons_codegen.derive.load import load_spec
from hons_codegen.derive.mapping import generic
from hons_codegen.spec.expressions import T
from hons_codegen.verify import parallel
from hons_codegen.verify.checks import mapping as mapping_checks
from hons_codegen.verify.registry import FAIL, PASS, Subject, run_all

ROOT = Path(__file__).resolve().parents[1]
SPECS = [ROOT / "examples" / "example1.yaml", ROOT / "tests" / "specs" / "general.yaml"]


@pytest.fixture(scope="module")
def subj():
    return Subject.of(load_spec(SPECS[0]))


def _written_out(subj: Subject, sb, pb, form) -> sp.Expr:
    """The residual with the piece's L(t), H(t) substituted and differentiated by sympy (the old route)."""
    d = subj.derivation
    xf = sp.Function("x")(T)
    xi = mapping_checks._value(pb, d.xi[sb.index]).subs({q.symbol: q.expr for q in pb.bounds}, simultaneous=True)
    xi = xi.subs(d.x[sb.index], xf)
    loc = {**mapping_checks.consts_of(subj, sb.index), **mapping_checks._time_subs(pb)}
    mu = form.mu.subs(loc, simultaneous=True).subs(mapping_checks.X, xf)
    nu = form.nu.subs(loc, simultaneous=True).subs(mapping_checks.X, xf)
    return sp.diff(xi, T) - (mu * sp.diff(xf, T) + nu), xf


@pytest.mark.parametrize("path", SPECS, ids=lambda p: p.stem)
def test_identity_is_proved_by_the_chain_rule_route(path):
    """Every piece of the examples is proved without writing the bounds out (what makes it fast)."""
    s = Subject.of(load_spec(path))
    n = 0
    for sb, _st, _k, pb, _inst in mapping_checks._blocks(s):
        res = mapping_checks._identity_generic(s, sb, pb, mapping_checks.form_of(s, sb.index, pb.piece.kind))
        assert res is not None and mapping_checks._expands_to_zero(res)
        n += 1
    assert n >= 2
    assert {r.status for r in run_all(s, only=["umf.identity"])} == {PASS}


def test_chain_rule_residual_is_the_written_out_one(subj):
    """With a wrong nu the two residuals are nonzero, and equal at random points once L, H, L', H'
    take the spec's values: the generic residual is the written-out one, so its zero proves it."""
    rng = random.Random(5)
    sb, pb = subj.derivation.states[0], subj.derivation.states[0].pieces[0]
    g = generic(pb.piece.kind)
    form = dc.replace(g, nu=-g.nu)
    gen = mapping_checks._identity_generic(subj, sb, pb, form)
    out, xf = _written_out(subj, sb, pb, form)
    ls, hs, lds, hds, xs, xd = sp.symbols("L_s H_s Ldot_s Hdot_s X_s Xdot_s", real=True)
    lo, hi = pb.piece.lower, pb.piece.upper
    for _ in range(6):
        t = rng.uniform(0.0, 20.0)
        a, b = float(lo.subs(T, t)), float(hi.subs(T, t))
        x, v = a + rng.uniform(0.1, 0.9) * (b - a), rng.uniform(-2.0, 2.0)
        want = float(out.subs(sp.Derivative(xf, T), v).subs(xf, x).subs(T, t).evalf(30))
        got = float(gen.subs({ls: a, hs: b, lds: float(sp.diff(lo, T).subs(T, t)),
                              hds: float(sp.diff(hi, T).subs(T, t)), xs: x, xd: v, T: t}).evalf(30))
        assert abs(want) > 1e-6  # the mutation shows
        assert math.isclose(got, want, rel_tol=1e-9)
    assert FAIL in {r.status for r in run_all(dc.replace(subj, forms=lambda k: form if k == g.kind else generic(k)),
                                              only=["umf.identity"])}


def test_identity_with_bounds_not_the_pieces_decides_written_out(subj):
    """A law whose L_1 quantity is not the piece's: the chain-rule route declines, the written-out
    identity fails the check, as it did before."""
    d = subj.derivation
    sb = d.states[0]
    pieces = tuple(dc.replace(pb, bounds=tuple(dc.replace(q, expr=q.expr + sp.sin(T) / 100) if q.symbol == pb.lower
                                                else q for q in pb.bounds)) for pb in sb.pieces)
    m = dc.replace(subj, derivation=dc.replace(d, states=(dc.replace(sb, pieces=pieces),) + d.states[1:]))
    assert mapping_checks._identity_generic(m, m.derivation.states[0], pieces[0],
                                            mapping_checks.form_of(m, 0, pieces[0].piece.kind)) is None
    assert FAIL in {r.status for r in run_all(m, only=["umf.identity"])}


def test_c_built_before_the_checks(subj, monkeypatch, tmp_path):
    """The C compiled by run_all's prepare step gives the same result as a build inside the check,
    and its folder is removed after the check."""
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    prepared = run_all(subj, only=["impl.c-law"])
    from hons_codegen.verify.registry import REGISTRY, run_check

    inside = list(run_check(REGISTRY["impl.c-law"], dc.replace(subj, work=None)))
    assert [(r.status, r.detail) for r in prepared] == [(r.status, r.detail) for r in inside]
    assert prepared[0].status == PASS
    assert not list(tmp_path.glob("hons-verify-*"))


def _key(rs):
    return [(r.id, r.instance, r.status, r.kind, r.method, r.detail, r.worst) for r in rs]


def _forks_here(name: str) -> bool:
    """True: verify forks in this process, so test ``name`` runs here. False: a thread another test
    left alive keeps verify in one process, so the test was run in a fresh interpreter instead (and
    passed there). Skips only where verify never forks (not Linux, one usable core)."""
    from hons_codegen.verify.registry import all_checks

    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    if not sys.platform.startswith("linux") or cores < 2:
        pytest.skip("verify forks only on Linux with two usable cores")
    if parallel.jobs(all_checks()) == 2:
        return True
    assert os.environ.get("HONS_TEST_FRESH") != "1", "a fresh interpreter on 2 cores must fork"
    env = {k: v for k, v in os.environ.items() if k != "HONS_VERIFY_JOBS"} | {"HONS_TEST_FRESH": "1"}
    r = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", f"{__file__}::{name}"],
                       env=env, cwd=ROOT, capture_output=True, text=True, timeout=1200)
    assert r.returncode == 0 and "1 passed" in r.stdout, r.stdout[-3000:] + r.stderr[-2000:]
    return False


def test_two_processes_give_the_serial_results(subj, monkeypatch):
    if not _forks_here("test_two_processes_give_the_serial_results"):
        return
    forked = run_all(subj)
    monkeypatch.setenv("HONS_VERIFY_JOBS", "1")
    serial = run_all(subj)
    assert _key(forked) == _key(serial)
    monkeypatch.delenv("HONS_VERIFY_JOBS")

    def broken(*_a, **_k):  # the forked copy dies before it answers: its share runs here
        raise RuntimeError("the copy's answer is lost")

    monkeypatch.setattr(parallel.pickle, "dumps", broken)
    assert _key(run_all(subj)) == _key(serial)


# ---------------------------------------------------------------- the checks tune's closing verify takes

def _rows(rs):
    return [(r.id, r.instance, r.status, r.kind, r.method, r.detail, r.worst) for r in rs]


def test_early_checks_of_the_source_are_the_tuned_specs(monkeypatch):
    """The mapping checks run early on the deployed Example 1 are taken by verify of the tuned spec
    (another design, the same states) and give exactly what verify computes there itself."""
    from hons_codegen.verify import reuse
    from hons_codegen.verify.runner import verify_spec

    if not _forks_here("test_early_checks_of_the_source_are_the_tuned_specs"):
        return
    source = load_spec(ROOT / "examples" / "deploy" / "example1.yaml")
    early = reuse.Early(source)
    tuned = str(ROOT / "examples" / "tuned" / "example1.yaml")
    with_early = verify_spec(tuned, early=early)
    assert early.taken == sorted(cd.id for cd in reuse.checks())
    assert len(early.taken) >= 7
    monkeypatch.setenv("HONS_VERIFY_JOBS", "1")
    alone = verify_spec(tuned)
    assert _rows(with_early.results) == _rows(alone.results)
    assert with_early.exit_code == alone.exit_code == 0


def test_early_checks_are_not_taken_for_other_inputs():
    """A spec whose state constants differ (L_bar) gets no early result: its checks run again."""
    from hons_codegen.verify import reuse

    spec = load_spec(SPECS[0])
    other = dc.replace(spec, states=(dc.replace(spec.states[0], L_bar=spec.states[0].L_bar * 2),) + spec.states[1:])
    a, b = Subject.of(spec), Subject.of(other)
    assert reuse.view(a) != reuse.view(b)
    assert reuse.view(a) == reuse.view(Subject.of(load_spec(SPECS[0])))

    class Done(reuse.Early):
        def __init__(self, subj):  # the early results as a run in this process gives them
            self._wait, self.taken = None, []
            self._got = (reuse.view(subj), run_all(subj, only=[c.id for c in reuse.checks()]))

    early = Done(a)
    assert early.results_for(b) is None and early.taken == []
    assert early.results_for(a) is not None and early.taken
