"""The plant's f and g are proven to be the text as written over the state box, not only their
constant parts: sympy reads ``atan(acos(tanh(16 + 0*x2)))`` as exactly 0 (it is 2.25e-7), and a state
in the text keeps it out of the constant check. Such a spec is refused at the field and line, with
the part as written and a point x of the box where mpmath at 50 digits, evaluating that part as
written, differs from sympy's form by more than the tolerance. Close variants (sympy's exact
rewrites, differences far below the tolerance) load; every example is proven."""

from __future__ import annotations

import ast
import math
import re
from pathlib import Path

import mpmath
import numpy as np
import pytest
import sympy as sp

from hons_codegen.cli import main
from hons_codegen.derive.load import load_spec_bytes
from hons_codegen.errors import SpecErrors
from hons_codegen.spec import plant_cells, plant_proof
from hons_codegen.spec.expressions import T, parse
from hons_codegen.spec.intervals import compile_point
from tests.test_hostile import assert_located, patched
from tests.test_hostile2_source import mp_value

ROOT = Path(__file__).resolve().parents[1]
F = 'f: ["sin(x1)*exp(-0.5*x2)", "x1*x2**2"]'
G = 'g: ["1 + x1**2", "3 - cos(x1)*cos(x2)"]'
X1, X2 = sp.Symbol("x1", real=True), sp.Symbol("x2", real=True)
VARS = {"t": T, "x1": X1, "x2": X2}
BUMP = "atan(acos(tanh(16 + 0*x2))*exp(-10000*(x1 - 0.7)**2))"  # 0 to sympy; 2.25e-7 at x1 = 0.7 as written

REFUSED = [  # (field, patch, the part that differs as written)
    ("plant.f[0]", (F, 'f: ["sin(x1)*exp(-0.5*x2) + x1*atan(acos(tanh(16 + 0*x2)))", "x1*x2**2"]'),
     "atan(acos(tanh(16 + 0*x2)))"),
    ("plant.g[1]", (G, 'g: ["1 + x1**2", "3 - cos(x1)*cos(x2) + 1e6*atan(acos(tanh(16 + 0*x1*x2)))"]'),
     "atan(acos(tanh(16 + 0*x1*x2)))"),
    ("plant.f[1]", (F, 'f: ["sin(x1)*exp(-0.5*x2)", "x1*x2**2 + 1e7*atan(acos(tanh(16 + 0*t)))*x1"]'),
     "atan(acos(tanh(16 + 0*t)))"),
    ("plant.g[0]", (G, f'g: ["1 + x1**2 + 1e7*{BUMP}", "3 - cos(x1)*cos(x2)"]'), BUMP),
]


def mp_text(text: str, point: dict[str, str]) -> mpmath.mpf | None:
    """The text evaluated by mpmath at 50 digits (numbers exactly as written), or None where undefined."""
    return mp_value(text, names=point)


def mp_form(text: str, point: dict[str, str]) -> mpmath.mpf:
    """sympy's form of the text, evaluated by sympy at 50 digits at the point (exact rationals)."""
    with mpmath.workdps(50):
        form = parse(text, VARS).subs({VARS[k]: sp.Rational(v) for k, v in point.items()})
        return mpmath.mpf(str(sp.N(form, 50)))


def differs(text: str, point: dict[str, str]) -> bool:
    """Beyond half the loader's double tolerance (2^-51·|form| + 2^-65): a margin of 2 below what it refused."""
    with mpmath.workdps(50):
        v, f = mp_text(text, point), mp_form(text, point)
        return v is not None and abs(v - f) > mpmath.mpf(2) ** -51 * abs(f) + mpmath.mpf(2) ** -65


def reported_point(line: str) -> dict[str, str]:
    m = re.search(r"written at (.*?) \(the box", line)
    assert m, line
    return dict(re.fullmatch(r"(\w+) = ([-+0-9.e]+)", p.strip()).groups() for p in m.group(1).split(","))


@pytest.mark.parametrize("field,patch,part", REFUSED, ids=[r[0] + "-" + r[2][:12] for r in REFUSED])
def test_a_misread_part_with_states_is_refused_at_its_field_with_a_point(tmp_path, capsys, field, patch, part):
    spec = tmp_path / "s.yaml"
    spec.write_text(patched(patch))
    rc = main(["generate", str(spec), "-o", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert_located(rc, err, str(spec), field, "differs from the text as written")
    assert not (tmp_path / "out").exists()
    line = [ln for ln in err.splitlines() if f" {field}:" in ln][0]
    assert f"the part that differs is {part!r}, which sympy reads as '0'" in line and re.search(r"s\.yaml:\d+: ", line)
    point = reported_point(line)
    assert differs(part, point), (part, point)  # mpmath, from the text itself, at the reported point
    whole = re.search(r'\["(.*?)", "(.*?)"\]', patch[1]).groups()[int(field[-2])]
    names = {nd.id for nd in ast.walk(ast.parse(whole, mode="eval")) if isinstance(nd, ast.Name)}
    assert names & {"x1", "x2", "t"} <= set(point)  # the point is the whole field's
    assert differs(whole, point), (whole, point)


def test_the_bump_lies_between_every_sample_point_of_the_box():
    """The g[0] variant differs only near x1 = 0.7: the box's corners, its centre and a 5 x 5 grid
    see no difference (mpmath), so a check at sample points would have accepted it."""
    lo1, hi1, lo2, hi2 = -1.33, 1.23, -1.2, 1.48
    for a in np.linspace(lo1, hi1, 5):
        for b in np.linspace(lo2, hi2, 5):
            assert not differs(BUMP, {"x1": repr(float(a)), "x2": repr(float(b))})
    assert differs(BUMP, {"x1": "0.7", "x2": "0"})


ACCEPTED = [  # (patch, row, proven: a rewritten node was proven) sympy's exact rewrites of nodes with states,
    # and a difference far below the tolerance
    ((F, 'f: ["sqrt(exp(x1 + x2))", "x1*x2**2"]'), ("f", 0), True),
    ((F, 'f: ["log(exp(x1*x2))", "x1*x2**2"]'), ("f", 0), True),
    ((F, 'f: ["sin(atan(x1*x2))", "x1*x2**2"]'), ("f", 0), True),
    ((F, 'f: ["sqrt(exp(x1))*exp(-0.5*x2)", "x1*x2**2"]'), ("f", 0), True),
    ((G, 'g: ["1 + x1**2", "3 - cos(acos(x1/2))*cos(x2)"]'), ("g", 1), True),
    ((G, 'g: ["1 + x1**2 + 1e-30*atan(acos(tanh(16 + 0*x2)))", "3 - cos(x1)*cos(x2)"]'), ("g", 0), True),
    ((F, 'f: ["sin(-x1)*exp(-0.5*x2) + sqrt(exp(x1 + x2 + 0*t))", "x1*x2**2"]'), ("f", 0), True),
    ((F, 'f: ["sin(-x1)*exp(-0.5*x2)", "x1*abs(-x2)**2"]'), ("f", 0), False),  # parity: sin(-u) = -sin(u)
    ((F, 'f: ["oddpow(sin(x1), 3)*exp(-0.5*x2)", "x1*x2**2"]'), ("f", 0), False),  # an odd integer power
    ((F, 'f: ["oddpow(exp(x1), 5/3)*exp(-0.5*x2)", "x1*x2**2"]'), ("f", 0), True),  # exp(5*x1/3), proven
]


@pytest.mark.parametrize("patch,row,proven", ACCEPTED, ids=[p[0][1][4:40] for p in ACCEPTED])
def test_close_variants_load(patch, row, proven, monkeypatch):
    ran = []
    real = plant_cells.prove_node
    monkeypatch.setattr(plant_cells, "prove_node", lambda p, box: ran.append(real(p, box)) or ran[-1])
    spec = load_spec_bytes("ok.yaml", patched(patch).encode())
    text = re.search(r'\["(.*?)", "(.*?)"\]', patch[1]).groups()[row[1]]
    form = (spec.plant_f if row[0] == "f" else spec.plant_g)[row[1]]
    # evidence the acceptance is right: mpmath of the text against sympy's form at points of the box
    for a in (-1.2, -0.3, 0.45, 1.1):
        for b in (-1.1, 0.2, 1.4):
            pt = {"x1": repr(a), "x2": repr(b), "t": "2.5"}
            v = mp_text(text, pt)
            f = mpmath.mpf(str(sp.N(form.subs({X1: sp.Rational(pt["x1"]), X2: sp.Rational(pt["x2"]),
                                               T: sp.Rational(5, 2)}), 40)))
            assert abs(v - f) <= 1e-15 * abs(f) + 1e-18
    assert bool(ran) == proven and (not ran or ran[-1].status == "proven")  # proven, not skipped
    if "1e-30" in patch[1]:  # the part differs (2.25e-37), the field as a whole within its tolerance
        assert [r.status for r in ran] == ["violated", "proven"]
    else:
        assert all(r.status == "proven" for r in ran)


def test_an_unfinished_proof_is_refused_saying_so(tmp_path, capsys, monkeypatch):
    """sqrt(exp(x1)*exp(x2)) is exp(x1/2)*exp(x2/2) to sympy, with no inner part holding both states
    linearly: the proof in two variables runs out of its cells, and the field is refused, saying so
    (and how to write it); written as sympy reads it, it needs no proof and loads."""
    spec = tmp_path / "s.yaml"
    spec.write_text(patched((F, 'f: ["sqrt(exp(x1)*exp(x2))", "x1*x2**2"]')))
    rc = main(["generate", str(spec), "-o", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert_located(rc, err, str(spec), "plant.f[0]", "could not prove that sympy's reading of")
    assert f"the cell budget ({plant_cells.MAX_CELLS_K}) ran out" in err and not (tmp_path / "out").exists()
    assert "write that part as sympy reads it" in err and "'exp(x1/2)*exp(x2/2)'" in err
    load_spec_bytes("ok.yaml", patched((F, 'f: ["exp(x1/2)*exp(x2/2)", "x1*x2**2"]')).encode())
    monkeypatch.setattr(plant_cells, "MAX_CELLS", 3)  # one variable: its own budget
    spec.write_text(patched((F, 'f: ["sqrt(exp(x1))", "x1*x2**2"]')))
    rc = main(["generate", str(spec), "-o", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert_located(rc, err, str(spec), "plant.f[0]", "the cell budget (3) ran out")


def test_the_state_box_is_the_hull_of_the_constraint_set_over_the_horizon():
    """Against numpy on 200,001 times: the box holds every bound value and is at most 1% wider."""
    spec = load_spec_bytes("ok.yaml", (ROOT / "examples" / "example1.yaml").read_bytes())
    ts = np.linspace(0.0, float(spec.horizon), 200_001)
    for i, st in enumerate(spec.states):
        pc = st.pieces[0]
        lo = np.array([compile_point(pc.lower)(t) for t in ts[::50]])
        hi = np.array([compile_point(pc.upper)(t) for t in ts[::50]])
        a, b = plant_proof.state_box(spec, i)
        assert a <= lo.min() and b >= hi.max()
        assert (b - a) <= 1.01 * (hi.max() - lo.min())


def test_a_one_sided_state_gets_the_g_lower_band():
    spec = load_spec_bytes("ok.yaml", patched(('upper: "1.5 - 2**(-0.3*t)"', 'upper: inf')).encode())
    a, b = plant_proof.state_box(spec, 1)
    assert a <= -1.2 and b >= -0.8 + plant_proof.BAND and math.isfinite(b)


EXAMPLES = sorted(p for p in (ROOT / "examples").rglob("*.yaml") if "rejected" not in p.parts)


@pytest.mark.parametrize("path", EXAMPLES + [ROOT / "benchmarks" / "synthetic_n20.yaml"],
                         ids=lambda p: str(p.relative_to(ROOT)))
def test_every_example_is_proven(path, monkeypatch):
    """Each row proven; none of the examples' nodes is a rewrite of sympy's (docs/hostile-input.md), and
    sympy's form of each row agrees with mpmath's value of its text at the box's corners."""
    spec = load_spec_bytes(str(path), path.read_bytes())
    rewritten: list = []
    real = plant_proof.nodes_to_prove
    monkeypatch.setattr(plant_proof, "nodes_to_prove", lambda *a: rewritten.extend(real(*a)) or real(*a))
    found: list[tuple] = []
    syms = {"t": T, **{st.name: st.symbol for st in spec.states}, **spec.param_symbols()}
    items = [(("plant", "f", j), str(e)) for j, e in enumerate(_texts(path, "f"))]
    items += [(("plant", "g", j), str(e)) for j, e in enumerate(_texts(path, "g"))]
    assert len(items) == 2 * spec.n
    plant_proof.check_plant(spec, items, syms, lambda p, m: found.append((p, m)))
    assert found == [] and rewritten == []
    corners = [plant_proof.state_box(spec, i) for i in range(min(spec.n, 2))]
    for (_, key, j), text in items[:: max(1, spec.n // 2)]:
        form = (spec.plant_f if key == "f" else spec.plant_g)[j]
        for a in corners[0]:
            for b in corners[-1]:
                pt = {spec.states[0].name: repr(a), spec.states[min(spec.n, 2) - 1].name: repr(b)}
                for st in spec.states[2:]:
                    pt[st.name] = "0.25"
                values = {st.symbol: sp.Rational(pt[st.name]) for st in spec.states}
                v = mp_text(text, {**pt, "t": "1.5", **{k: repr(float(x)) for k, x in spec.plant_params.items()}})
                f = sp.N(form.subs({**values, T: sp.Rational(3, 2)}), 30)
                assert v is not None and abs(v - mpmath.mpf(str(f))) <= 1e-14 * (1 + abs(v)), (text, pt)


def _texts(path: Path, key: str) -> list:
    import yaml

    return yaml.safe_load(path.read_text())["plant"][key]


def test_a_refusal_is_not_cached_as_a_load(tmp_path):
    text = patched(REFUSED[0][1])
    for _ in range(2):
        with pytest.raises(SpecErrors, match=r"plant\.f\[0\]"):
            load_spec_bytes("s.yaml", text.encode())


def test_the_reduction_through_a_part_of_the_inner_form():
    """sqrt(W) with W's form exp(x1 + x2): L = x1 + x2, H = exp, G = exp(U/2); proven over L's range
    in one variable; a G off by 1e-12 (relative) is found to differ there."""
    from hons_codegen.spec.plant_cells import _Node, prove_node
    from hons_codegen.spec.plant_reduce import U_NAME, U, as_function_of, replaced, u_range

    g, lin, h = as_function_of(sp.exp(X1 / 2 + X2 / 2), sp.exp(X1 + X2), [X1, X2])
    assert (g, lin, h) == (sp.exp(U / 2), X1 + X2, sp.exp(U))
    rng = u_range(lin, [X1, X2], [(-1.0, 1.0), (-2.0, 0.5)], {})
    assert rng[0] <= -3.0 and rng[1] >= 1.5 and rng[1] - rng[0] <= 4.5 * 1.01  # against the exact [-3, 1.5]
    call = ast.parse("sqrt(exp(x1)*exp(x2))", mode="eval").body
    tau = replaced(call, call.args[0])
    assert ast.unparse(tau) == f"sqrt({U_NAME})" and ast.unparse(call) == "sqrt(exp(x1) * exp(x2))"
    syms = {U_NAME: U}
    assert prove_node(_Node(tau, g, [U_NAME], syms, {}, "double", (U_NAME, h)), [rng]).status == "proven"
    off = _Node(tau, g * (1 + sp.Rational(1, 10**12)), [U_NAME], syms, {}, "double", (U_NAME, h))
    res = prove_node(off, [rng])
    assert res.status == "violated"
    with mpmath.workdps(50):  # sqrt(exp(u)) against exp(u/2)·(1 + 1e-12) at the point found
        u = mpmath.mpf(repr(res.point[0]))
        assert abs(mpmath.sqrt(mpmath.exp(u)) - mpmath.exp(u / 2) * (1 + mpmath.mpf(10) ** -12)) > 2 ** -50 * mpmath.exp(u / 2)


def test_the_parameters_enter_at_their_values_as_written(tmp_path, capsys):
    """plant.params (k = 1.0 in the deployment example) in a misread part and in an exact rewrite."""
    src = (ROOT / "examples" / "deploy" / "example1.yaml").read_text()
    row = '"k*(3 - cos(x1)*cos(x2))"'
    assert row in src
    load_spec_bytes("ok.yaml", src.replace(row, '"k*sqrt(exp(k*x1 + x2)) + 2"').encode())
    bad = "k*(3 - cos(x1)*cos(x2)) + 1e7*k*atan(acos(tanh(16 + 0*x1))*exp(-10000*(x1 - 0.5)**2))"
    spec = tmp_path / "s.yaml"
    spec.write_text(src.replace(row, f'"{bad}"'))
    rc = main(["generate", str(spec), "-o", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert_located(rc, err, str(spec), "plant.g[1]", "differs from the text as written")
    point = reported_point([ln for ln in err.splitlines() if " plant.g[1]:" in ln][0])
    with mpmath.workdps(50):
        at = {**point, "k": "1.0"}
        v = mp_text(bad, at)
        form = parse(bad, {**VARS, "k": sp.Symbol("k", real=True)}).subs(sp.Symbol("k", real=True), 1)
        f = mpmath.mpf(str(sp.N(form.subs({VARS[n]: sp.Rational(p) for n, p in point.items()}), 50)))
        assert abs(v - f) > mpmath.mpf(2) ** -50 * abs(f)


def test_a_parameter_hides_no_misread_constant(tmp_path, capsys):
    """atan(acos(tanh(16 + 0*k))): no state, no t, and k keeps it out of the constant check."""
    src = (ROOT / "examples" / "deploy" / "example1.yaml").read_text()
    part = "atan(acos(tanh(16 + 0*k)))"
    spec = tmp_path / "s.yaml"
    spec.write_text(src.replace('"k*(3 - cos(x1)*cos(x2))"', f'"k*(3 - cos(x1)*cos(x2)) + 1e-30*{part}"'))
    rc = main(["generate", str(spec), "-o", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert_located(rc, err, str(spec), "plant.g[1]", f"the part that differs is {part!r}")
    assert "for the parameters as written" in err
    with mpmath.workdps(50):
        assert abs(mp_text(part, {"k": "1.0"})) > 2 ** -64  # sympy's form is exactly 0
    assert parse(part, {**VARS, "k": sp.Symbol("k", real=True)}) == 0


def test_the_tolerance_is_the_real_types():
    """A difference of 2.25e-9 on a row of about 1 to 3.5: beyond double's 2^-50 relative, within
    float's 2^-21 (generate --real float proves everything in float)."""
    text = patched((G, 'g: ["1 + x1**2 + 0.01*atan(acos(tanh(16 + 0*x2)))", "3 - cos(x1)*cos(x2)"]')).encode()
    load_spec_bytes("f.yaml", text, real="float")
    with pytest.raises(SpecErrors, match=r"plant\.g\[0\]: .*differs from the text as written") as exc:
        load_spec_bytes("d.yaml", text, real="double")
    point = reported_point(str(exc.value))
    assert differs("1 + x1**2 + 0.01*atan(acos(tanh(16 + 0*x2)))", point)
    with mpmath.workdps(50):
        d = abs(mp_text("0.01*atan(acos(tanh(16 + 0*x2)))", point))
        assert 2 ** -50 * 3.5 < d < 2 ** -21 / 4  # the margins on both sides
