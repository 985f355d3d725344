"""Names the caller-signal inputs use (``in_yd_<k>``, ``in_lower_<k>``, ``in_upper_<k>``) are
reserved like every other name of the generated program: a state or parameter named so is a
located exit 2 with nothing written; a close legitimate name generates the same law as ``x1``."""

from __future__ import annotations

import importlib.util
import re

import pytest

from hons_codegen.cli import main
from hons_codegen.derive.load import load_spec
from hons_codegen.derive.names import reserved_families
from tests.test_hostile import BASE, assert_located


def _renamed(new: str) -> str:
    return re.sub(r"\bx1\b", new, BASE)


@pytest.mark.parametrize("name", ["in_yd_0", "in_yd_1", "in_lower_0", "in_upper_0", "in_upper_1", "in_lower_12"])
@pytest.mark.parametrize("caller", [None, "reference", "reference,x2"])
def test_caller_signal_name_as_state_is_refused(tmp_path, capsys, name, caller):
    spec = tmp_path / "s.yaml"
    spec.write_text(_renamed(name))
    out = tmp_path / "out"
    argv = ["generate", str(spec), "-o", str(out)] + (["--caller-signals", caller] if caller else [])
    rc = main(argv)
    assert_located(rc, capsys.readouterr().err, str(spec), "states[0].name", name)
    assert not out.exists()


def test_caller_signal_name_as_parameter_is_refused(tmp_path, capsys):
    text = BASE.replace('f: ["sin(x1)*exp(-0.5*x2)"', 'params: {in_upper_1: 0.5}\n  f: ["in_upper_1*sin(x1)*exp(-0.5*x2)"')
    spec = tmp_path / "p.yaml"
    spec.write_text(text)
    rc = main(["generate", str(spec), "-o", str(tmp_path / "out")])
    assert_located(rc, capsys.readouterr().err, str(spec), "plant.params.in_upper_1", "in_upper_1")
    assert not (tmp_path / "out").exists()


def test_the_families_cover_every_input_of_every_option():
    fams = reserved_families(load_spec("examples/example1.yaml"))
    for fam in ("in_yd_<k>", "in_lower_<k>", "in_upper_<k>", "theta_<k>", "L_<k>", "H_<k>"):
        assert fam in fams, sorted(fams)


def _u(folder, name: str, t: float, x: list[float]) -> float:
    ms = importlib.util.spec_from_file_location(f"m_{name}_{id(folder)}", folder / f"{name}_controller.py")
    mod = importlib.util.module_from_spec(ms)
    ms.loader.exec_module(mod)
    inputs = getattr(mod, "Inputs", None)
    if inputs is None:
        return mod.Controller().control(t, x)[0]
    import math
    yd = [0.5 * math.sin(t), 0.5 * math.cos(t)]
    return mod.Controller().control(t, x, inputs(yd))[0]


@pytest.mark.parametrize("caller", [None, "reference"])
def test_a_close_legitimate_name_gives_the_law_of_x1(tmp_path, capsys, caller):
    extra = ["--caller-signals", caller] if caller else []
    a, b = tmp_path / "a.yaml", tmp_path / "b.yaml"
    a.write_text(BASE)
    b.write_text(_renamed("in_yd"))  # no digits: not the family in_yd_<k>
    assert main(["generate", str(a), "-o", str(tmp_path / "oa"), *extra]) == 0
    assert main(["generate", str(b), "-o", str(tmp_path / "ob"), *extra]) == 0
    capsys.readouterr()
    for t, x in ((1.0, [0.3, 0.2]), (0.5, [-0.1, 0.4])):
        ua, ub = _u(tmp_path / "oa", "example1", t, x), _u(tmp_path / "ob", "example1", t, x)
        assert abs(ua - ub) <= 1e-12 * max(1.0, abs(ua)), (ua, ub)
