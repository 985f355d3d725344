"""The plots a reader expects (simulate.plots): labelled axes, legends only for bounds that exist,
alpha clipped with a note, a staircase for sampled u, an overview with saturation shaded. Each
test reads the matplotlib objects of a figure built from a trajectory made here."""

from __future__ import annotations

import dataclasses as dc

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from hons_codegen.derive.load import load_spec  # noqa: E402
from hons_codegen.derive.plant import columns  # noqa: E402
from hons_codegen.simulate.plots import figures, saturated_spans  # noqa: E402
from hons_codegen.simulate.trajectory import Trajectory  # noqa: E402
from hons_codegen.spec.expressions import T  # noqa: E402
from tests.ctools import EXAMPLES, ROOT  # noqa: E402

POSITIVE = ROOT / "tests" / "specs" / "positive_band.yaml"  # x1 in (0.5, 1.6), x2 unbounded


def _trajectory(spec, mode: str = "continuous", u_fn=None, alpha_scale: float = 1.0) -> Trajectory:
    t = np.linspace(0.0, float(spec.simulation.horizon), 401)
    cols = columns(spec)
    data = np.zeros((t.size, len(cols)))
    put = lambda name, v: data.__setitem__((slice(None), cols.index(name)), v)  # noqa: E731
    put("t", t)
    yd = np.array([float(spec.reference.subs(T, tk)) for tk in t])
    put("y_d", yd)
    for i, st in enumerate(spec.states):
        put(st.name, yd + 0.01 * np.sin(3 * t) if i == 0 else 0.2 * np.cos(t))
        put(f"alpha_{i}", alpha_scale * np.cos(t))
        put(f"theta_{i + 1}", 3.0 + 0 * t)
        lo = [float(st.piece_at(tk).lower.subs(T, tk)) if st.piece_at(tk).lower is not None else -np.inf for tk in t]
        hi = [float(st.piece_at(tk).upper.subs(T, tk)) if st.piece_at(tk).upper is not None else np.inf for tk in t]
        put(f"lower_{st.name}", lo)
        put(f"upper_{st.name}", hi)
    put("u", u_fn(t) if u_fn else np.sin(t))
    return Trajectory("c-dopri5", mode, 0.025 if mode == "sampled" else None, cols, data, "completed")


@pytest.fixture(autouse=True)
def _close():
    yield
    plt.close("all")


def _labels(fig) -> list[str]:
    return [lb for ax in fig.axes for lb in ax.get_legend_handles_labels()[1]]


def test_every_axis_is_labelled():
    spec = load_spec(POSITIVE)
    figs = figures(spec, _trajectory(spec))
    assert set(figs) == {"tracking", "error", "x2_alpha1", "u", "theta", "overview"}
    for stem, fig in figs.items():
        for ax in fig.axes:
            assert ax.get_ylabel(), stem
        assert fig.axes[-1].get_xlabel() == "time t (s)", stem


def test_legends_name_only_the_bounds_that_exist():
    spec = load_spec(POSITIVE)
    figs = figures(spec, _trajectory(spec))
    assert {"$L_1$", "$H_1$"} <= set(_labels(figs["tracking"]))
    x2 = _labels(figs["x2_alpha1"])
    assert not any(lb.startswith(("$L_2", "$H_2")) for lb in x2) and "$x_2$" in x2
    # one-sided: an upper bound only, no L_1 in the legend
    spec1 = dc.replace(spec, states=(dc.replace(spec.states[0], pieces=tuple(
        dc.replace(pc, lower=None) for pc in spec.states[0].pieces)), spec.states[1]))
    labels = _labels(figures(spec1, _trajectory(spec1))["tracking"])
    assert "$H_1$" in labels and "$L_1$" not in labels


def test_alpha_is_clipped_to_the_view_with_a_note():
    spec = load_spec(POSITIVE)
    fig = figures(spec, _trajectory(spec, alpha_scale=50.0))["x2_alpha1"]
    ax = fig.axes[0]
    lo, hi = ax.get_ylim()
    assert hi < 5 and lo > -5  # the view follows x_2, not alpha_1 (range +-50)
    assert any("leaves the view" in t.get_text() for t in ax.texts)
    calm = figures(spec, _trajectory(spec, alpha_scale=0.1))["x2_alpha1"].axes[0]
    assert not any("leaves the view" in t.get_text() for t in calm.texts)


def test_sampled_u_is_a_staircase_continuous_u_a_line():
    spec = load_spec(POSITIVE)
    sampled = figures(spec, _trajectory(spec, "sampled"))["u"].axes[0].lines[0]
    assert sampled.get_drawstyle() == "steps-post"
    cont = figures(spec, _trajectory(spec))["u"].axes[0].lines[0]
    assert cont.get_drawstyle() == "default"


def test_overview_has_every_state_and_shades_saturation():
    spec = load_spec(EXAMPLES / "deploy" / "example1.yaml")
    u_max = spec.deployment.u_max
    tr = _trajectory(spec, "sampled", u_fn=lambda t: np.clip(2 * u_max * np.sin(t), -u_max, u_max))
    fig = figures(spec, tr)["overview"]
    assert len(fig.axes) == spec.n + 1
    assert [ax.get_ylabel() for ax in fig.axes] == [s.name for s in spec.states] + ["u"]
    spans = saturated_spans(spec, tr)
    # independent: the time at +-u_max from the samples, with numpy
    t, u = tr.t, tr.col("u")
    at = np.abs(u[:-1]) >= u_max * (1 - 1e-12)
    assert sum(b - a for a, b in spans) == pytest.approx(float(np.sum(np.diff(t)[at])), rel=1e-12)
    assert len(spans) >= 2
    shaded = [p for p in fig.axes[-1].patches]
    assert len(shaded) == len(spans) and "saturated" in _labels(fig)
    free = figures(spec, _trajectory(spec, "sampled", u_fn=lambda t: 0.1 * np.sin(t)))["overview"]
    assert not free.axes[-1].patches


def test_units_from_the_spec_label_every_axis(tmp_path):
    text = POSITIVE.read_text() + 'units: {t: "min", u: "N m", x1: "rad", x2: "$rad/s$"}\n'
    path = tmp_path / "units.yaml"
    path.write_text(text)
    spec = load_spec(path)
    figs = figures(spec, _trajectory(spec))
    assert figs["tracking"].axes[0].get_ylabel() == "y = x1 (rad)"
    assert figs["u"].axes[0].get_ylabel() == "u (N m)"
    assert figs["x2_alpha1"].axes[0].get_ylabel() == r"x2 (\$rad/s\$)"  # shown as typed, not as math
    assert all(f.axes[-1].get_xlabel() == "time t (min)" for f in figs.values())
    assert [ax.get_ylabel() for ax in figs["overview"].axes] == ["x1 (rad)", r"x2 (\$rad/s\$)", "u (N m)"]
    for fig in figs.values():
        fig.savefig(tmp_path / "probe.png")  # the labels render (no mathtext parse error)


def test_bad_units_are_located_spec_errors(tmp_path):
    from hons_codegen.errors import SpecErrors

    path = tmp_path / "bad.yaml"
    path.write_text(POSITIVE.read_text() + "units:\n  x9: rad\n  u: \"\"\n")
    with pytest.raises(SpecErrors) as info:
        load_spec(path)
    msgs = {e.field: (e.line, e.message) for e in info.value.errors}
    lines = path.read_text().splitlines()
    assert "x9" in msgs["units.x9"][1] and lines[msgs["units.x9"][0] - 1].strip().startswith("x9")
    assert "1 to 24 printable" in msgs["units.u"][1]


def test_robust_histograms_count_on_integer_ticks_with_units(tmp_path):
    """robust's histograms: counts of cases on whole-number ticks (11 cases would give 0.5 steps by
    default), each measure's unit on its axis (the margin's only when the bounded states share one)."""
    from hons_codegen.robust.plots import histogram_figures
    from hons_codegen.simulate.evaluate import CaseResult

    text = POSITIVE.read_text() + 'units: {u: "N m", x1: "rad", x2: "rad/s"}\n'
    path = tmp_path / "units.yaml"
    path.write_text(text)
    spec = load_spec(path)
    rng = np.random.default_rng(3)
    results = [CaseResult(k, "completed", False, *rng.uniform(0.01, 0.2, 4), 0.0, 20.0, None) for k in range(11)]
    figs = histogram_figures(spec, 1, results)
    for key, fig in figs.items():
        ax = fig.axes[0]
        fig.canvas.draw()
        ticks = [t for t in ax.get_yticks() if ax.get_ylim()[0] <= t <= ax.get_ylim()[1]]
        assert len(ticks) >= 2 and all(float(t).is_integer() for t in ticks), (key, ticks)
    assert figs["error_max"].axes[0].get_xlabel() == "error_max (rad)"
    assert figs["max_abs_u"].axes[0].get_xlabel() == "max_abs_u (N m)"
    assert figs["margin"].axes[0].get_xlabel() == "margin (rad)"  # x2 is unbounded here: x1's unit only
