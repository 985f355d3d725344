"""Overlay plots of `compare` in the style of the paper's Figs 2-3 and 5-6: the output of every
mapping's loop with y_d and x_1's bounds, and the tracking errors z_1 = y - y_d."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hons_codegen.numeric.plant import bounds_on_grid, reference_on_grid
from hons_codegen.simulate.trajectory import Trajectory
from hons_codegen.spec.model import Spec


def write_plots(spec: Spec, trs: dict[str, Trajectory], rows: dict, out_dir: str) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    x1 = spec.states[0].name
    tb = np.linspace(0.0, spec.simulation.horizon, 2001)
    lo, hi = bounds_on_grid(spec, tb)
    yd = reference_on_grid(spec, tb)
    label = {nm: f"{nm} {r['eq']}" + ("" if r.get("status") == "completed" else f" ({r.get('status')})")
             for nm, r in rows.items() if nm in trs}
    written = []

    fig, ax = plt.subplots(figsize=(8.2, 3.8), dpi=110)
    ax.plot(tb, yd, "k-", lw=1.2, label="y_d")
    for nm, tr in trs.items():
        ax.plot(tr.t, tr.col(x1), lw=1.0, label=f"y, {label[nm]}")
    for arr, name in ((lo[0], "L_1"), (hi[0], "H_1")):
        v = np.where(np.isfinite(arr), arr, np.nan)
        ax.plot(tb, v, "r--", lw=0.9, label=name)
    vals = np.concatenate([yd] + [tr.col(x1) for tr in trs.values()])
    vals = vals[np.isfinite(vals)]
    if vals.size:
        span = max(float(vals.max() - vals.min()), 1e-6)
        ax.set_ylim(float(vals.min()) - 0.5 * span, float(vals.max()) + 0.5 * span)
    _finish(ax, f"{spec.name}: tracking with each mapping (this paper's law; cf. Figs 2 and 5)")
    path = out / f"{spec.name}_compare_tracking.png"
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    written.append(path)

    fig, ax = plt.subplots(figsize=(8.2, 3.4), dpi=110)
    for nm, tr in trs.items():
        ax.plot(tr.t, tr.col(x1) - reference_on_grid(spec, tr.t), lw=1.0, label=label[nm])
    ax.axhline(0.0, color="k", lw=0.6)
    _finish(ax, f"{spec.name}: tracking error z_1 = y - y_d (cf. Figs 3 and 6)")
    path = out / f"{spec.name}_compare_error.png"
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    written.append(path)
    return written


def _finish(ax, title: str) -> None:
    ax.set_title(title, fontsize=10)
    ax.set_xlabel("Time (s)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, ncol=2, loc="best")
