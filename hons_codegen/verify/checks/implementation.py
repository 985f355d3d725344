"""The generated code against the derivation: CasADi's reading of the law vs a plain sympy
evaluation, and the compiled C and the generated Python vs CasADi, at points inside the set."""

from __future__ import annotations

import atexit
import concurrent.futures
import importlib.util
import math
import random
import shutil
import sys
import tempfile
import threading
from collections import OrderedDict
from pathlib import Path

import casadi as ca
import numpy as np
import sympy as sp

from hons_codegen.derive.derivation import Derivation, Fuzzy, Quantity
from hons_codegen.numeric.casadi_bridge import law_expressions, law_function
from hons_codegen.numeric.cbinding import CController
from hons_codegen.numeric.cbuild import BuildError, build_shared, find_cc
from hons_codegen.numeric.inputs import expression_inputs
from hons_codegen.verify.checks.common import bounds_at, state_points
from hons_codegen.verify.checks.proofs import fmt
from hons_codegen.verify.registry import CONSTRAINTS, FAIL, NOT_RUN, NUMERIC, PASS, Outcome, Subject, check, prepares


def _bisect(f, target: float, lo: float, hi: float) -> float:
    """x in (lo, hi) with f(x) = target, f increasing from -oo to +oo on (lo, hi) (xi_i, Remark 8)."""
    if math.isfinite(lo) and math.isfinite(hi):
        a, b = lo, hi
    else:
        c = lo + 1.0 if math.isfinite(lo) else (hi - 1.0 if math.isfinite(hi) else 0.0)
        a = lo if math.isfinite(lo) else None
        b = hi if math.isfinite(hi) else None
        step = 1.0
        while a is None:
            if f(c - step) < target:
                a = c - step
            step *= 2.0
        step = 1.0
        while b is None:
            if f(c + step) > target:
                b = c + step
            step *= 2.0
    for _ in range(200):
        m = 0.5 * (a + b)
        if m <= a or m >= b:
            break
        if f(m) < target:
            a = m
        else:
            b = m
    return 0.5 * (a + b)


def _points(subj: Subject, n: int, salt: int) -> list[tuple[float, list[float], list[float]]]:
    """Points near the law's own manifold: x_i chosen so that e_i is small (|e_i| <= 0.3), as along a
    closed-loop run. Far from it alpha_i grows with each step and u overflows for large n, which the
    code must then report (see _random_points)."""
    rng = random.Random(subj.seed + salt)
    law, xi = _alpha_xi(subj.derivation)
    out = []
    for t, x, th in _random_points(subj, n, salt):
        x = list(x)
        for i, st in enumerate(subj.spec.states):
            target = float(law(t, x, th)[i]) + rng.uniform(-0.3, 0.3)  # alpha_(i) + e_(i+1)

            def xi_of(v: float, i: int = i, t: float = t) -> float:
                return float(xi[i](t, v))

            x[i] = _bisect(xi_of, target, *bounds_at(st.piece_at(t), t))
        out.append((t, x, th))
    return out


_BUILT_FUNCTIONS: OrderedDict[tuple[int, str], tuple[Derivation, object, object]] = OrderedDict()


def _of(d: Derivation, what: str, make):
    """CasADi functions of a derivation built once for the checks that read them (the law, alpha and
    xi): keyed by the derivation object itself (kept alive with its entry) and the function that
    builds them, the last few kept."""
    key = (id(d), what)
    hit = _BUILT_FUNCTIONS.get(key)
    if hit is None or hit[0] is not d or hit[1] is not make:
        hit = _BUILT_FUNCTIONS[key] = (d, make, make(d))
        while len(_BUILT_FUNCTIONS) > 8:
            _BUILT_FUNCTIONS.popitem(last=False)
    return hit[2]


def _alpha_xi(d: Derivation) -> tuple[ca.Function, list[ca.Function]]:
    return _of(d, "alpha-xi", _make_alpha_xi)


def _make_alpha_xi(d: Derivation) -> tuple[ca.Function, list[ca.Function]]:
    """alpha, and each xi_i as a Function of (t, x_i) alone, from the CasADi reading: the bisection
    evaluates one xi_i, not the whole law, whose cost grows as n^2 (the fuzzy inputs). xi_i depending
    on anything else would make CasADi refuse the Function (free variables), not pass silently."""
    t, x, th = ca.SX.sym("t"), ca.SX.sym("x", d.spec.n), ca.SX.sym("theta", d.spec.n)
    out = law_expressions(d, t, x, th)
    return (ca.Function("alpha", [t, x, th], [out["alpha"]]),
            [ca.Function(f"xi_{i + 1}", [t, x[i]], [out["xi"][i]]) for i in range(d.spec.n)])


def _random_points(subj: Subject, n: int, salt: int) -> list[tuple[float, list[float], list[float]]]:
    rng = random.Random(subj.seed + 7919 * salt)
    return [(t, x, [0.05 + 10 * rng.random() ** 2 for _ in range(subj.spec.n)])
            for t, x in state_points(subj.spec, rng, n)]


def _casadi(d: Derivation, clamp: bool = False):
    """The law through CasADi; with ``clamp`` u as the generated code outputs it: clamped to
    [-u_max, u_max] after (59) when the spec sets deployment.u_max (theta_dot is unchanged)."""
    f = _of(d, "law", law_function)
    dep = d.spec.deployment
    u_max = dep.u_max if clamp and dep is not None else None

    def call(t: float, x: list[float], th: list[float]) -> tuple[float, list[float]]:
        out = f(t, x, th)
        u = float(out[0])
        if u_max is not None and math.isfinite(u):
            u = min(u_max, max(-u_max, u))
        return u, [float(v) for v in np.array(out[1]).ravel()]

    return call


def sympy_law(d: Derivation, t: float, x: list[float], th: list[float]) -> tuple[float, list[float]]:
    """The derivation evaluated by sympy substitution at 30 digits (shares nothing with CasADi)."""
    env: dict[sp.Symbol, sp.Expr] = {d.t: sp.Float(t, 30)}
    for i in range(d.spec.n):
        env[d.x[i]] = sp.Float(x[i], 30)
        env[d.theta[i]] = sp.Float(th[i], 30)

    def ev(expr: sp.Expr) -> sp.Expr:  # only the expression's own symbols: subs with all of env is O(n^2)
        e = sp.sympify(expr)
        return sp.N(e.subs({s: env[s] for s in e.free_symbols}), 30)

    for q in d.reference:
        env[q.symbol] = ev(q.expr)
    for sb in d.states:
        st = d.spec.states[sb.index]
        pc = st.piece_at(t)
        pb = sb.pieces[st.pieces.index(pc)]
        for q in pb.bounds + pb.values:
            env[q.symbol] = ev(q.expr)
    for blk in d.steps:
        for item in blk.items:
            if isinstance(item, Fuzzy):
                z = [float(ev(zk)) for zk in item.inputs]
                dist = [sum((zk - float(ck)) ** 2 for zk, ck in zip(z, row, strict=True)) / float(s) ** 2
                        for row, s in zip(item.layout.centers, item.layout.spreads, strict=True)]
                w = [math.exp(min(dist) - dj) for dj in dist]  # shifted: the ratio is unchanged, never 0/0
                env[item.symbol] = sp.Float(sum(v * v for v in w) / sum(w) ** 2, 30)
            else:
                assert isinstance(item, Quantity)
                env[item.symbol] = ev(item.expr)
    return float(env[d.u]), [float(env[s]) for s in d.theta_dot]


def _err(a: float, b: float) -> float:
    if not (math.isfinite(a) and math.isfinite(b)):
        return math.inf
    return abs(a - b) / (1.0 + abs(b))


def _finite(u: float, td: list[float]) -> bool:
    return all(math.isfinite(v) and abs(v) < 1e300 for v in [u, *td])


_UNIT_ROUNDOFF = {"double": 2.0**-53, "float": 2.0**-24}
_ROUNDING_SLACK = 1e3  # the tolerance's floor: this many unit roundoffs times the cascade's amplification
_FLOOR_CAP = 1e-2  # a floor above this would no longer test the law; the point is then held to it


def amplification(d: Derivation):
    """(t, x, theta) -> A = prod_i max(1, Lambda_i), read off the CasADi law as |alpha_i / e_i| and
    |u / e_n|: a rounding of xi_1 reaches u multiplied by about A (alpha_(i+1) = -Lambda_i e_i and
    e_(i+1) = xi_(i+1) - alpha_(i+1)), so double agrees with the exact law only to a few eps A
    (docs/spec.md, 'How many states'). A factor with e_i = 0 counts as 1 (the smaller tolerance)."""
    f = _of(d, "law", law_function)

    def at(t: float, x: list[float], th: list[float]) -> float:
        out = f(t, x, th)
        e, a, u = np.array(out[3]).ravel(), np.array(out[4]).ravel(), float(out[0])
        lam = [abs(a[i + 1] / e[i]) if e[i] != 0 else 1.0 for i in range(len(e) - 1)]
        lam.append(abs(u / e[-1]) if e[-1] != 0 else 1.0)
        return math.prod(max(1.0, v) for v in lam if math.isfinite(v))

    return at


def _compare(points, ref, other, what: str, tol: float = 0.0, floor=None) -> Outcome | tuple[float, str, int, int]:
    """Largest relative difference where the reference is finite, as a multiple of the point's
    tolerance max(tol, floor(t, x, theta)) (``floor``: the law's own rounding there, None: 0); where
    the reference overflows, the implementation must refuse (a nonzero code / an exception)."""
    worst, where, compared, refused = 0.0, "", 0, 0
    for t, x, th in points:
        got = other(t, x, th)
        u_ref, td_ref = ref(t, x, th)
        if not _finite(u_ref, td_ref):
            if isinstance(got, str) or not _finite(*got):
                refused += 1
                continue
            return Outcome(FAIL, f"{what} returned u = {fmt(got[0])} where the law overflows (u = {fmt(u_ref)}) "
                           f"at t = {t:.6g}, x = {[fmt(v) for v in x]}", NUMERIC, "-")
        if isinstance(got, str):
            return Outcome(FAIL, f"{what} refused a point inside the constraint set: {got} at t = {t:.6g}, "
                           f"x = {[fmt(v) for v in x]} (the law gives u = {fmt(u_ref)})", NUMERIC, "-")
        compared += 1
        allowed = max(tol, min(floor(t, x, th), _FLOOR_CAP)) if floor is not None else tol
        for name, a, b in [("u", got[0], u_ref)] + [(f"theta_dot[{i}]", a, b) for i, (a, b) in
                                                      enumerate(zip(got[1], td_ref, strict=True))]:
            e = _err(a, b) / allowed if allowed > 0 else _err(a, b)
            if e >= worst:
                worst, where = e, (f"{name} at t = {t:.6g}, x = [{', '.join(fmt(v) for v in x)}]: {fmt(a)} vs "
                                   f"{fmt(b)} (relative {fmt(_err(a, b))}, tolerance there {fmt(allowed)})")
    return worst, where, compared, refused


def _floor(d: Derivation, real: str):
    """The tolerance's floor at a point: _ROUNDING_SLACK unit roundoffs of ``real`` times the amplification."""
    amp = amplification(d)
    return lambda t, x, th: _ROUNDING_SLACK * _UNIT_ROUNDOFF[real] * amp(t, x, th)


def _verdict(res, tol: float, what: str, method: str) -> Outcome:
    if isinstance(res, Outcome):
        return Outcome(res.status, res.detail, NUMERIC, method)
    worst, where, compared, refused = res
    ok = worst <= 1.0 and compared > 0
    extra = f"; {refused} points where the law overflows were refused, as they must be" if refused else ""
    return Outcome(PASS if ok else FAIL, f"{what}: largest relative difference {fmt(worst)} times the point's "
                   f"tolerance over {compared} points" + extra + ("" if ok else f" (tolerance max({tol:g}, "
                                                        f"{_ROUNDING_SLACK:g} eps A))" if compared
                                                        else " (nothing compared)"),
                   NUMERIC, method + f"; tolerance per point max({tol:g}, {_ROUNDING_SLACK:g} eps A, capped at "
                   f"{_FLOOR_CAP:g}), A = prod max(1, Lambda_i) there", worst=where)


@check("impl.casadi-law", "(36)-(61)", "CasADi's reading of the law equals a direct sympy evaluation", CONSTRAINTS)
def casadi_law(subj: Subject):
    pts = _points(subj, 3, 1)
    res = _compare(pts, lambda t, x, th: sympy_law(subj.derivation, t, x, th), _casadi(subj.derivation), "CasADi",
                   1e-10, _floor(subj.derivation, "double"))
    yield _verdict(res, 1e-10, "CasADi law vs sympy", "3 random (t, theta) with x inside the constraint set and "
                   "|e_i| <= 0.3; sympy substitution at 30 digits vs casadi_bridge.law_function in double")


class _Built:
    """The generated C of one run of the checks, compiled in a folder of its own (removed after use)."""

    def __init__(self, subj: Subject, cc: str) -> None:
        self.folder = Path(tempfile.mkdtemp(prefix="hons-verify-"))
        atexit.register(shutil.rmtree, self.folder, True)  # an abandoned check's folder too
        self.so: Path | None = None
        self.error: str | None = None
        try:
            for fname, text in subj.render(subj.spec).items():
                (self.folder / fname).write_text(text, encoding="utf-8")
            src = self.folder / f"{subj.spec.name}_controller.c"
            self.so = build_shared(cc, src, self.folder / f"lib{subj.spec.name}.so")
        except BuildError as exc:
            self.error = str(exc)

    def remove(self) -> None:
        shutil.rmtree(self.folder, ignore_errors=True)


@prepares("impl.c-law")
def _start_c_build(subj: Subject) -> None:
    """Compile the generated C while the symbolic checks run (the compiler is another process)."""
    cc = find_cc()
    if cc is None or subj.work is None:
        return
    done = concurrent.futures.Future()

    def work() -> None:
        try:
            done.set_result(_Built(subj, cc))
        except BaseException as exc:  # noqa: BLE001 - handed to the check, which reports it
            done.set_exception(exc)

    subj.work["c-build"] = (cc, done)
    threading.Thread(target=work, name="verify: C build", daemon=True).start()


@check("impl.c-law", "(36)-(61)", "the generated C (compiled, called through ctypes) equals the derivation's law",
       CONSTRAINTS)
def c_law(subj: Subject):
    spec = subj.spec
    started = (subj.work or {}).pop("c-build", None)
    cc = started[0] if started else find_cc()
    method = (f"{subj.samples} random (t, theta) with x inside the constraint set and |e_i| <= 0.3 (x_i by "
              f"bisection on the monotone xi_i), plus {subj.samples // 2} uniform points of the set (seed "
              f"{subj.seed}); {spec.name}_control of the generated C vs casadi_bridge.law_function")
    if cc is None:
        yield Outcome(NOT_RUN, "no C compiler found (set CC or install cc/gcc/clang): the generated C was not checked",
                      NUMERIC, method)
        return
    built = started[1].result() if started else _Built(subj, cc)
    try:
        if built.so is None:
            yield Outcome(FAIL, f"the generated C does not compile: {built.error}", NUMERIC, method)
            return
        claw = CController.for_spec(built.so, spec, caller=subj.caller)

        def other(t, x, th):  # with caller-supplied signals, the spec's own values fed in (numeric.inputs)
            rc, u, td = claw.control(claw.state(th), t, x, expression_inputs(spec, t) if subj.caller else None)
            return f"return code {rc}" if rc != 0 else (u, td)

        tol = 1e-3 if spec.real == "float" else 1e-9
        pts = _points(subj, subj.samples, 2) + _random_points(subj, subj.samples // 2, 4)
        res = _compare(pts, _casadi(subj.derivation, clamp=True), other, "C", tol, _floor(subj.derivation, spec.real))
        theta0 = claw.initial_theta()
        ok0 = all(abs(a - float(b)) <= 1e-6 * max(1.0, abs(float(b))) for a, b in zip(theta0, spec.theta0, strict=True))
        out = _verdict(res, tol, f"C ({cc}, {spec.real})", method)
        if not ok0:
            out = Outcome(FAIL, out.detail + f"; {spec.name}_init sets theta = {theta0}, the spec says "
                          f"{[str(v) for v in spec.theta0]}", NUMERIC, method, worst=out.worst)
        yield out
    finally:
        built.remove()


def _py_inputs(mod, subj: Subject, t: float) -> list:
    """The generated Python's Inputs from the spec's own values (caller-supplied signals), else nothing."""
    if subj.caller is None or not subj.caller.any:
        return []
    e = expression_inputs(subj.spec, t)
    return [mod.Inputs(*(([e["yd"]] if subj.caller.reference else []) + ([e["lower"], e["upper"]]
                                                                           if subj.caller.bounds else [])))]


@check("impl.python-law", "(36)-(61)", "the generated Python controller equals the derivation's law", CONSTRAINTS)
def python_law(subj: Subject):
    spec = subj.spec
    files = subj.render(spec)
    fname = f"{spec.name}_controller.py"
    method = (f"{subj.samples} random (t, theta) with x inside the constraint set and |e_i| <= 0.3, plus "
              f"{subj.samples // 2} uniform points of the set (seed {subj.seed}); Controller.control of the "
              "generated module vs casadi_bridge.law_function")
    with tempfile.TemporaryDirectory(prefix="hons-verify-") as tmp:
        path = Path(tmp) / fname
        path.write_text(files[fname], encoding="utf-8")
        modname = f"_hons_verify_{spec.name}_{abs(hash(files[fname]))}"
        mspec = importlib.util.spec_from_file_location(modname, path)
        assert mspec and mspec.loader
        mod = importlib.util.module_from_spec(mspec)
        sys.modules[modname] = mod
        try:
            mspec.loader.exec_module(mod)
        finally:
            sys.modules.pop(modname, None)
    ctl = mod.Controller()

    def other(t, x, th):
        ctl.theta = np.array(th, dtype=float)
        try:
            u, td = ctl.control(t, x, *_py_inputs(mod, subj, t))
        except ArithmeticError as exc:
            return f"{type(exc).__name__}: {exc}"
        return float(u), [float(v) for v in td]

    pts = _points(subj, subj.samples, 3) + _random_points(subj, subj.samples // 2, 5)
    res = _compare(pts, _casadi(subj.derivation, clamp=True), other, "Python", 1e-9, _floor(subj.derivation, "double"))
    yield _verdict(res, 1e-9, "Python", method)

