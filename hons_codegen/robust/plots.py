"""Histograms of a robust run: tracking error and constraint margin over the cases."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from hons_codegen.simulate.evaluate import CaseResult
from hons_codegen.spec.model import Spec

HISTOGRAMS = (("error_max", "worst |y - y_d| per case"), ("margin", "smallest constraint margin per case"),
              ("max_abs_u", "max |u| per case"))


def _unit_key(spec: Spec, key: str) -> str | None:
    """Whose unit a histogram's values carry: y = x_1 for the error, u for |u|; the margin is in
    the unit of the state it was smallest on, one unit only when every bounded state shares it."""
    from hons_codegen.simulate.plots import has_side

    if key == "error_max":
        return spec.states[0].name
    if key == "max_abs_u":
        return "u"
    bounded = [st.name for i, st in enumerate(spec.states) if has_side(spec, i, "lower") or has_side(spec, i, "upper")]
    units = {spec.units.get(name, "") for name in bounded}
    return bounded[0] if len(units) == 1 else None


def histogram_figures(spec: Spec, seed: int, results: list[CaseResult]) -> dict:
    """key -> matplotlib figure of that measure over the cases (counts on integer ticks)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import MaxNLocator

    from hons_codegen.simulate.plots import label

    figs = {}
    for key, title in HISTOGRAMS:
        vals = np.array([getattr(r, key) for r in results], dtype=float)
        finite = vals[np.isfinite(vals)]
        fig, ax = plt.subplots(figsize=(6.4, 3.4), dpi=110)
        ax.hist(finite, bins=min(40, max(5, int(math.sqrt(finite.size)))) if finite.size else 1, color="#3b6ea8")
        bad = int(vals.size - finite.size)
        ax.set_title(f"{spec.name}: {title} ({vals.size} cases, seed {seed}"
                     + (f"; {bad} runs stopped early" if bad else "") + ")", fontsize=9)
        who = _unit_key(spec, key)
        ax.set_xlabel(label(spec, who, key) if who is not None else f"{key} (each state's unit)")
        ax.set_ylabel("cases")
        ax.yaxis.set_major_locator(MaxNLocator(integer=True))  # a count of cases is a whole number
        ax.grid(True, alpha=0.3)
        fig.tight_layout()
        figs[key] = fig
    return figs


def write_robust_plots(spec: Spec, seed: int, results: list[CaseResult], out_dir: str | Path) -> list[Path]:
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for key, fig in histogram_figures(spec, seed, results).items():
        path = out / f"robust_{key}.png"
        fig.savefig(path)
        plt.close(fig)
        written.append(path)
    return written


def write_margin_plot(spec: Spec, seed: int, margins: dict, out_dir: str | Path) -> Path:
    """The violating fraction of the seeded cases against each perturbation's factor."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    fig, (ax, axd) = plt.subplots(1, 2, figsize=(9.6, 3.6), dpi=110, gridspec_kw={"width_ratios": [3, 1]})
    for kind, m in margins.items():
        if not m["levels"]:
            continue
        xs = [lv["factor"] for lv in m["levels"]]
        ys = [lv["fraction"] for lv in m["levels"]]
        target = axd if kind == "delay" else ax
        target.plot(xs, ys, "o-" if kind != "delay" else "s-", ms=4, label=kind)
    ax.set_xscale("log")
    ax.set_xlabel("factor on the stated perturbation")
    ax.set_ylabel("violating fraction of the cases")
    ax.axvline(1.0, color="0.5", lw=0.8, ls=":")
    ax.set_ylim(-0.03, 1.03)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    axd.set_xlabel("delay (samples)")
    axd.set_xticks([0, 1, 2])
    axd.set_ylim(-0.03, 1.03)
    axd.grid(True, alpha=0.3)
    fig.suptitle(f"{spec.name}: margins of the deployment set (seed {seed})", fontsize=9)
    path = out / "robust_margins.png"
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path
