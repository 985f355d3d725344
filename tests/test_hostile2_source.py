"""The proofs are about the text as written: where sympy's reading of a spec expression differs
from the value of the text (sympy makes ``atan(acos(tanh(16)))`` exactly 0; it is 2.25e-7), the
spec is refused at the field and line, with the part of the text. The values are checked here
against mpmath at 50 digits evaluating the text itself."""

from __future__ import annotations

import ast
import math
import random

import mpmath
import pytest

from hons_codegen.cli import main
from hons_codegen.spec.enclosures import enclose
from hons_codegen.spec.expressions import ExpressionError, T, parse
from hons_codegen.spec.interval_arithmetic import Undefined, Unsupported
from tests.test_hostile import X2_LOWER, _random_text, assert_located, patched

X1_UPPER = 'upper: "0.3*2**(-0.3*t) + 0.5*sin(t) + 0.5"'
_MP = {"sin": mpmath.sin, "cos": mpmath.cos, "tan": mpmath.tan, "asin": mpmath.asin, "acos": mpmath.acos,
       "atan": mpmath.atan, "sinh": mpmath.sinh, "cosh": mpmath.cosh, "tanh": mpmath.tanh, "exp": mpmath.exp,
       "log": mpmath.log, "sqrt": mpmath.sqrt, "abs": abs, "pi": mpmath.pi, "E": mpmath.e,
       "oddpow": lambda x, r: mpmath.sign(x) * abs(x) ** r}


def mp_value(text: str, t: str | None = None, names: dict[str, str] | None = None):
    """The text evaluated by mpmath at 50 digits (numbers as decimals, exactly as written; t and the
    other ``names`` at the values given), or None where it is not a finite real number."""
    tree = ast.parse(text.strip(), mode="eval")

    class Exact(ast.NodeTransformer):
        def visit_Constant(self, node):
            return ast.copy_location(ast.Call(ast.Name("mpf", ast.Load()), [ast.Constant(repr(node.value))], []), node)

    tree = ast.fix_missing_locations(Exact().visit(tree))
    with mpmath.workdps(50):
        env = {**_MP, "mpf": mpmath.mpf, "t": mpmath.mpf(t) if t else None,
               **{k: mpmath.mpf(v) for k, v in (names or {}).items()}}
        try:
            v = eval(compile(tree, "<spec>", "eval"), {"__builtins__": {}}, env)
        except (ValueError, ZeroDivisionError, TypeError, OverflowError):
            return None
        if not isinstance(v, mpmath.mpf) or not mpmath.isfinite(v):
            return None
        return v


def _contains(iv, v) -> bool:
    """The enclosure holds the text's value (a margin of 1e-15 relative for mpmath's own rounding to a float)."""
    m = 1e-15 * max(1.0, abs(float(v)))
    return math.isfinite(iv.lo) and math.isfinite(iv.hi) and iv.lo - m <= float(v) <= iv.hi + m


def test_the_true_value_is_not_sympys():
    assert abs(mp_value("atan(acos(tanh(16)))") - mpmath.mpf("2.2507034943851347848e-7")) < 1e-20
    with pytest.raises(ExpressionError, match="atan\\(acos\\(tanh\\(16\\)\\)\\)") as exc:
        parse("1e7*atan(acos(tanh(16))) - 1", {"t": T})
    assert exc.value.col == 4  # the part that differs, not the whole text


@pytest.mark.parametrize("field,pairs", [
    ("states[1].lower", [(X2_LOWER, 'lower: "1e7*atan(acos(tanh(16))) - 1"')]),
    ("states[0].upper", [(X1_UPPER, 'upper: "0.5*sin(t) + 0.4 + 1e7*atan(acos(tanh(16)))"')]),
    ("states[1].lower", [(X2_LOWER, 'lower: "-1 - 0.2*sin(t + 5) + t*atan(acos(tanh(17)))"')]),
    ("reference", [('reference: "0.5*sin(t)"', 'reference: "0.5*sin(t) + 1e6*atan(acos(tanh(16)))"')]),
])
def test_a_spec_whose_text_sympy_misreads_is_refused(tmp_path, capsys, field, pairs):
    spec = tmp_path / "s.yaml"
    spec.write_text(patched(*pairs))
    rc = main(["generate", str(spec), "-o", str(tmp_path / "out")])
    assert_located(rc, capsys.readouterr().err, str(spec), field, "as written")
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("text", ["sin(pi)", "log(exp(3))", "acos(tanh(20)) + 1", "sqrt(2)**2", "tan(pi/2 - t)",
                                  "cos(pi/2)*t + 1", "exp(log(2)*t)"])
def test_exact_simplifications_are_kept(text):
    e = parse(text, {"t": T})
    for t in ("0.375", "1.625"):
        v = mp_value(text, t)
        assert v is not None
        assert _contains(enclose(e, float(t), float(t)), v), (text, t)


@pytest.mark.parametrize("seed", range(4))
def test_an_accepted_expression_is_its_text(seed):
    """Random expressions: whatever parse accepts, its form's value at sample times equals the
    text's own value (mpmath), except where the text is ill-conditioned there."""
    rng = random.Random(seed)
    checked = 0
    for _ in range(150):
        text = _random_text(rng, 4)
        try:
            e = parse(text, {"t": T})
        except ExpressionError:
            continue
        for t in ("0.6875", "2.3125"):
            v = mp_value(text, t)
            if v is None or abs(v) > 1e8:
                continue
            with mpmath.workdps(50):  # skip points where a nudge of t by 1e-12 moves the text by > 1e-6
                near = mp_value(text, str(mpmath.mpf(t) + mpmath.mpf("1e-12")))
            if near is None or abs(near - v) > 1e-6:
                continue
            try:
                iv = enclose(e, float(t), float(t))
            except (Undefined, Unsupported):
                continue
            assert _contains(iv, v), (text, t, iv, v)
            checked += 1
    assert checked > 50
