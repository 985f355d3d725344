"""PNG plots in the style of the paper's Figs 2-12 (matplotlib, headless Agg backend)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hons_codegen.numeric.plant import bounds_on_grid
from hons_codegen.simulate.trajectory import Trajectory
from hons_codegen.spec.model import Spec


def _finite(v: np.ndarray) -> np.ndarray:
    out = np.array(v, dtype=float)
    out[~np.isfinite(out)] = np.nan
    return out


def _limits(ax, main: list[np.ndarray], pad: float = 0.35) -> None:
    """Y range from the signals that matter, so a bound like 1/(t-5) does not flatten the plot."""
    vals = np.concatenate([m[np.isfinite(m)] for m in main if m.size]) if main else np.zeros(0)
    if vals.size:
        lo, hi = float(vals.min()), float(vals.max())
        span = max(hi - lo, 1e-6)
        ax.set_ylim(lo - pad * span, hi + pad * span)


def write_plots(spec: Spec, tr: Trajectory, out_dir: str | Path, viability: dict | None = None) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    names = [s.name for s in spec.states]
    n = spec.n
    t = tr.t
    how = f"{tr.engine}, {tr.mode}" + (f", dt = {tr.dt:g} s" if tr.dt else "")
    stopped = "" if tr.status == "completed" else \
        f"\nstopped: {tr.status} at t = {tr.stop['t']:.4g} s ({tr.stop.get('state')})"
    # bounds over the whole horizon (also past an early stop), evaluated from the spec
    tb = np.linspace(0.0, spec.simulation.horizon, 2001) if tr.status != "completed" else t
    lo_all, hi_all = bounds_on_grid(spec, tb) if tr.status != "completed" else (None, None)

    def bound(side: str, i: int) -> tuple[np.ndarray, np.ndarray]:
        if lo_all is None:
            return t, _finite(tr.col(f"{side}_{names[i]}"))
        return tb, _finite((lo_all if side == "lower" else hi_all)[i])
    written: list[Path] = []

    def figure(stem: str, title: str):
        fig, ax = plt.subplots(figsize=(8.2, 3.6), dpi=110)
        ax.set_title(f"{spec.name}: {title}{stopped}", fontsize=10)
        ax.set_xlabel("Time (s)")
        ax.grid(True, alpha=0.3)
        return fig, ax, out / f"{stem}.png"

    def save(fig, ax, path: Path) -> None:
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
        ax.text(0.995, 0.01, how, transform=ax.transAxes, ha="right", va="bottom", fontsize=6, alpha=0.6)
        fig.tight_layout()
        fig.savefig(path)
        plt.close(fig)
        written.append(path)

    y, yd = tr.col(names[0]), tr.col("y_d")
    (tl, lo1), (_, hi1) = bound("lower", 0), bound("upper", 0)
    fig, ax, path = figure("tracking", "output y, reference y_d and bounds L_1, H_1 (Figs 2, 5, 7, 8)")
    ax.plot(tl, hi1, "g-.", lw=1.0, label="$H_1$")
    ax.plot(tl, lo1, "m-.", lw=1.0, label="$L_1$")
    ax.plot(t, yd, "r--", lw=1.2, label="$y_d$")
    ax.plot(t, y, "b-", lw=1.2, label="$y = x_1$")
    _limits(ax, [y, yd, np.clip(lo1, np.nanmin(y) - 2, None), np.clip(hi1, None, np.nanmax(y) + 2)], 0.1)
    save(fig, ax, path)

    fig, ax, path = figure("error", "tracking error z_1 = y - y_d (Figs 3, 6, 9)")
    ax.plot(t, y - yd, "b-", lw=1.2, label="$z_1 = y - y_d$")
    ax.axhline(0.0, color="k", lw=0.6)
    band = spec.simulation.settle_band
    ax.axhline(band, color="0.5", ls=":", lw=0.8, label=f"settle band ±{band:g}")
    ax.axhline(-band, color="0.5", ls=":", lw=0.8)
    save(fig, ax, path)

    for i in range(1, n):  # every further state with the virtual control it tracks (Figs 4, 10 for x_2)
        k = i + 1
        xi, ai = tr.col(names[i]), tr.col(f"alpha_{i}")
        (tl, lo_i), (_, hi_i) = bound("lower", i), bound("upper", i)
        stem = "x2_alpha1" if k == 2 else f"x{k}_alpha{i}"
        fig, ax, path = figure(stem, f"x_{k}, virtual control alpha_{i} and bounds L_{k}, H_{k}"
                               + (" (Figs 4, 10)" if k == 2 else ""))
        ax.plot(tl, hi_i, "g-.", lw=1.0, label=f"$H_{k}$")
        ax.plot(tl, lo_i, "m-.", lw=1.0, label=f"$L_{k}$")
        ax.plot(t, ai, "r--", lw=1.0, label=rf"$\alpha_{i}$")
        ax.plot(t, xi, "b-", lw=1.2, label=f"$x_{k}$")
        if viability and names[i] in viability.get("arrays", {}):
            arr = viability["arrays"]
            ax.plot(arr["t"], arr[names[i]], color="0.45", ls=":", lw=1.0, label=f"$x_{k}$ needed along $y_d$")
        _limits(ax, [xi, lo_i, hi_i], 0.1)
        save(fig, ax, path)

    u = tr.col("u")
    fig, ax, path = figure("u", "control input u (Fig. 11)")
    ax.plot(t, u, "b-", lw=1.0, label="$u$")
    dep = spec.deployment
    if dep is not None and dep.u_max is not None:
        for sgn in (1, -1):
            ax.axhline(sgn * dep.u_max, color="0.5", ls=":", lw=0.8, label="$\\pm u_{max}$" if sgn > 0 else None)
    if u.size > 20:
        tail = u[int(0.05 * u.size):]
        _limits(ax, [tail], 0.15)
        big = np.max(np.abs(u))
        if big > np.max(np.abs(tail)) * 1.5:
            ax.text(0.01, 0.97, f"max |u| = {big:.3g} (initial transient, clipped)", transform=ax.transAxes,
                    va="top", fontsize=7)
    save(fig, ax, path)

    fig, ax, path = figure("theta", "adaptive estimates (Fig. 12)")
    for i in range(n):
        ax.plot(t, tr.col(f"theta_{i + 1}"), lw=1.2, label=rf"$\hat\Theta_{i + 1}$")
    save(fig, ax, path)
    return written
