"""The plant's f and g must be finite functions on the constraint set: a pole, a domain edge or an
overflow of double inside the state box is refused at the field's line, with the point, before
anything is written. Each refusal is confirmed from the text alone (mpmath at 50 digits at the
reported point, or the pole's place); each accepted variant is confirmed finite by numpy on a dense
grid of the box the message would name."""

from __future__ import annotations

import re

import mpmath
import numpy as np
import pytest

from hons_codegen.cli import main
from tests.test_hostile import assert_located, patched
from tests.test_hostile3_plant import F, G, mp_text

BOX = {"x1": (-1.33037, 1.23131), "x2": (-1.2, 1.48438)}  # Example 1's state box, as the messages state it

UNDEFINED = [  # (field, patch): the text is undefined, or beyond double, at a point of the box
    ("plant.f[0]", (F, 'f: ["1/x1", "x1*x2**2"]')),
    ("plant.f[1]", (F, 'f: ["sin(x1)*exp(-0.5*x2)", "log(x2)"]')),
    ("plant.g[0]", (G, 'g: ["1 + x1**2 + acos(x1)", "3 - cos(x1)*cos(x2)"]')),
    ("plant.f[0]", (F, 'f: ["exp(1000*x1)", "x1*x2**2"]')),
]

UNFINISHED = [  # (field, patch, where the pole is): no enclosure near it is finite
    ("plant.f[0]", (F, 'f: ["1/(x1 - 0.3)", "x1*x2**2"]'), {"x1": 0.3}),
    ("plant.f[1]", (F, 'f: ["sin(x1)*exp(-0.5*x2)", "x1/t"]'), {"t": 0.0}),
]

ACCEPTED = [  # finite on the whole box, though not everywhere
    'f: ["abs(x1)", "x1*x2**2"]',
    'f: ["x1/(1 + x1**2)", "x1*x2**2"]',
    'f: ["tan(x1)", "x1*x2**2"]',  # its poles at +-pi/2 lie outside x1's box
    'f: ["exp(500*x1)", "x1*x2**2"]',  # e^616 < 1.8e308
    'f: ["1/(x2 + 1.3)", "log(x2 + 1.25)"]',
]


def _point(line: str) -> dict[str, str]:
    m = re.search(r" (?:at|near) ((?:\w+ = [-+0-9.e]+(?:, )?)+)", line)
    assert m, line
    return dict(kv.split(" = ") for kv in m.group(1).rstrip(", ").split(", "))


def _generate(tmp_path, capsys, text: str) -> tuple[int, str, object]:
    spec = tmp_path / "s.yaml"
    spec.write_text(text)
    rc = main(["generate", str(spec), "-o", str(tmp_path / "out")])
    return rc, capsys.readouterr().err, spec


@pytest.mark.parametrize(("field", "patch"), UNDEFINED)
def test_undefined_or_overflowing_plant_is_refused_at_a_point(tmp_path, capsys, field, patch):
    rc, err, spec = _generate(tmp_path, capsys, patched(patch))
    assert_located(rc, err, str(spec), field, "is not defined, or not finite in double, at")
    assert not (tmp_path / "out").exists()
    line = next(ln for ln in err.splitlines() if f" {field}:" in ln)
    assert re.search(r"s\.yaml:\d+: ", line)
    point = _point(line)
    for name, value in point.items():  # inside the box the message names
        lo, hi = BOX[name]
        assert lo <= float(value) <= hi
    text = re.search(r'\["(.*?)", "(.*?)"\]', patch[1]).groups()[int(field[-2])]
    value = mp_text(text, point)  # mpmath, from the text, at the reported point
    assert value is None or abs(value) > mpmath.mpf("1.7976931348623157e308"), (text, point, value)


@pytest.mark.parametrize(("field", "patch", "pole"), UNFINISHED)
def test_a_pole_in_the_box_is_refused_as_unproven_near_it(tmp_path, capsys, field, patch, pole):
    rc, err, spec = _generate(tmp_path, capsys, patched(patch))
    assert_located(rc, err, str(spec), field, "could not prove")
    assert not (tmp_path / "out").exists()
    line = next(ln for ln in err.splitlines() if f" {field}:" in ln)
    point = _point(line.split("no enclosure")[0])
    for name, at in pole.items():
        assert abs(float(point[name]) - at) < 1e-6, (line, pole)


@pytest.mark.parametrize("f", ACCEPTED)
def test_finite_plants_load(tmp_path, capsys, f):
    grid = np.meshgrid(*(np.linspace(lo, hi, 801) for lo, hi in BOX.values()), indexing="ij")
    env = {"x1": grid[0], "x2": grid[1], "abs": np.abs, "tan": np.tan, "exp": np.exp, "log": np.log,
           "sin": np.sin, "cos": np.cos}
    with np.errstate(all="ignore"):
        for text in re.search(r'\["(.*?)", "(.*?)"\]', f).groups():
            assert np.isfinite(eval(text, {"__builtins__": {}}, env)).all(), text  # numpy: finite on the box
    rc, err, _ = _generate(tmp_path, capsys, patched((F, f)))
    assert rc == 0, err
