"""PNG plots in the style of the paper's Figs 2-12 (matplotlib, headless Agg backend), and one
overview figure of every state with its bounds and u with the saturated intervals shaded.

Every axis is labelled (the time axis in s, states by name); a bound is drawn, and named in the
legend, only where the state has one; a virtual control that leaves the view is clipped with a
note; a sampled u is drawn as the staircase the zero-order hold applies.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hons_codegen.numeric.plant import bounds_on_grid
from hons_codegen.simulate.metrics import actuator_limit, at_limit
from hons_codegen.simulate.trajectory import Trajectory
from hons_codegen.spec.model import Spec

FIG_STEMS = ("tracking", "error", "u", "theta", "overview")  # plus x{k}_alpha{k-1} per further state


def _finite(v: np.ndarray) -> np.ndarray:
    out = np.array(v, dtype=float)
    out[~np.isfinite(out)] = np.nan
    return out


def _limits(ax, main: list[np.ndarray], pad: float = 0.35) -> tuple[float, float] | None:
    """Y range from the signals that matter, so a bound like 1/(t-5) does not flatten the plot."""
    vals = [m[np.isfinite(m)] for m in main if m.size]
    vals = np.concatenate(vals) if vals else np.zeros(0)
    if not vals.size:
        return None
    lo, hi = float(vals.min()), float(vals.max())
    span = max(hi - lo, 1e-6)
    view = (lo - pad * span, hi + pad * span)
    ax.set_ylim(*view)
    return view


def label(spec: Spec, key: str, text: str | None = None) -> str:
    """An axis label with the spec's unit (``units:``), e.g. "x1 (rad)"; t defaults to s. The unit is
    the spec's text: a '$' is escaped so matplotlib does not read it as math."""
    unit = spec.units.get(key, "s" if key == "t" else "")
    unit = unit.replace("$", r"\$")
    head = text if text is not None else ("time t" if key == "t" else key)
    return f"{head} ({unit})" if unit else head


def has_side(spec: Spec, i: int, side: str) -> bool:
    """Whether state i has a finite ``side`` ("lower"/"upper") bound on some time piece."""
    return any((pc.lower if side == "lower" else pc.upper) is not None for pc in spec.states[i].pieces)


def saturated_spans(spec: Spec, tr: Trajectory) -> list[tuple[float, float]]:
    """The intervals [t_k, t_k+1) where |u| is at u_max (as metrics counts them)."""
    limit = actuator_limit(spec)
    if limit is None or tr.t.size < 2:
        return []
    t, u = tr.t, tr.col("u")
    at = at_limit(u[:-1], limit)
    spans: list[tuple[float, float]] = []
    for k in np.flatnonzero(at):
        a, b = float(t[k]), float(t[k + 1])
        if spans and abs(spans[-1][1] - a) <= 1e-15:
            spans[-1] = (spans[-1][0], b)
        else:
            spans.append((a, b))
    return spans


class _Figures:
    """Builds each figure of one run; ``figures`` returns them by stem, ``write_plots`` saves them."""

    def __init__(self, spec: Spec, tr: Trajectory, viability: dict | None, headless: bool = True) -> None:
        import matplotlib

        if headless:  # files only; a notebook keeps its own (inline) backend
            matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        self.plt, self.spec, self.tr, self.viability = plt, spec, tr, viability
        self.names = [s.name for s in spec.states]
        self.how = f"{tr.engine}, {tr.mode}" + (f", dt = {tr.dt:g} s" if tr.dt else "")
        self.stopped = "" if tr.status == "completed" else \
            f"\nstopped: {tr.status} at t = {tr.stop['t']:.4g} s ({tr.stop.get('state')})"
        # bounds over the whole horizon (also past an early stop), evaluated from the spec
        self.tb = np.linspace(0.0, spec.simulation.horizon, 2001) if tr.status != "completed" else tr.t
        self.lo_all, self.hi_all = bounds_on_grid(spec, self.tb) if tr.status != "completed" else (None, None)

    def bound(self, side: str, i: int) -> tuple[np.ndarray, np.ndarray]:
        if self.lo_all is None:
            return self.tr.t, _finite(self.tr.col(f"{side}_{self.names[i]}"))
        return self.tb, _finite((self.lo_all if side == "lower" else self.hi_all)[i])

    def new(self, title: str, ylabel: str):
        fig, ax = self.plt.subplots(figsize=(8.2, 3.6), dpi=110)
        ax.set_title(f"{self.spec.name}: {title}{self.stopped}", fontsize=10)
        self.dress(ax, ylabel)
        return fig, ax

    def dress(self, ax, ylabel: str, xlabel: bool = True) -> None:
        if xlabel:
            ax.set_xlabel(label(self.spec, "t"))
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)

    def finish(self, fig, ax) -> None:
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
        ax.text(0.995, 0.01, self.how, transform=ax.transAxes, ha="right", va="bottom", fontsize=6, alpha=0.6)
        fig.tight_layout()

    def bounds(self, ax, i: int) -> list[np.ndarray]:
        """Draw state i's bounds that exist; return them for the y range."""
        k, drawn = i + 1, []
        for side, style, sym in (("upper", "g-.", "H"), ("lower", "m-.", "L")):
            if has_side(self.spec, i, side):
                tl, v = self.bound(side, i)
                ax.plot(tl, v, style, lw=1.0, label=f"${sym}_{k}$")
                drawn.append(v)
        return drawn

    def tracking(self):
        tr, y, yd = self.tr, self.tr.col(self.names[0]), self.tr.col("y_d")
        fig, ax = self.new("output y, reference y_d and bounds L_1, H_1 (Figs 2, 5, 7, 8)",
                           label(self.spec, self.names[0], f"y = {self.names[0]}"))
        drawn = self.bounds(ax, 0)
        ax.plot(tr.t, yd, "r--", lw=1.2, label="$y_d$")
        ax.plot(tr.t, y, "b-", lw=1.2, label="$y = x_1$")
        near = [np.clip(b, np.nanmin(y) - 2, np.nanmax(y) + 2) for b in drawn]
        _limits(ax, [y, yd, *near], 0.1)
        self.finish(fig, ax)
        return fig

    def error(self):
        tr = self.tr
        fig, ax = self.new("tracking error z_1 = y - y_d (Figs 3, 6, 9)",
                           label(self.spec, self.names[0], "z_1 = y - y_d"))
        ax.plot(tr.t, tr.col(self.names[0]) - tr.col("y_d"), "b-", lw=1.2, label="$z_1 = y - y_d$")
        ax.axhline(0.0, color="k", lw=0.6)
        band = self.spec.simulation.settle_band
        ax.axhline(band, color="0.5", ls=":", lw=0.8, label=f"settle band ±{band:g}")
        ax.axhline(-band, color="0.5", ls=":", lw=0.8)
        self.finish(fig, ax)
        return fig

    def state(self, i: int):
        """x_{i+1} with the virtual control alpha_i it tracks (Figs 4, 10 for x_2)."""
        tr, k = self.tr, i + 1
        xi, ai = tr.col(self.names[i]), tr.col(f"alpha_{i}")
        fig, ax = self.new(f"x_{k}, virtual control alpha_{i}" + (f" and bounds of x_{k}" if any(
            has_side(self.spec, i, s) for s in ("lower", "upper")) else " (x_" + str(k) + " unconstrained)")
            + (" (Figs 4, 10)" if k == 2 else ""), label(self.spec, self.names[i]))
        drawn = self.bounds(ax, i)
        if self.viability and self.names[i] in self.viability.get("arrays", {}):
            arr = self.viability["arrays"]
            ax.plot(arr["t"], arr[self.names[i]], color="0.45", ls=":", lw=1.0, label=f"$x_{k}$ needed along $y_d$")
        view = _limits(ax, [xi, *drawn], 0.1)
        ax.plot(tr.t, ai, "r--", lw=1.0, label=rf"$\alpha_{i}$")
        ax.plot(tr.t, xi, "b-", lw=1.2, label=f"$x_{k}$")
        if view is not None:
            ax.set_ylim(*view)  # alpha does not set the range: it is clipped to the view
            fin = ai[np.isfinite(ai)]
            if fin.size and (fin.min() < view[0] or fin.max() > view[1]):
                ax.text(0.01, 0.97, rf"$\alpha_{i}$ leaves the view (range [{fin.min():.3g}, {fin.max():.3g}]), "
                        "clipped", transform=ax.transAxes, va="top", fontsize=7)
        self.finish(fig, ax)
        return fig

    def u_axis(self, ax) -> None:
        tr, u = self.tr, self.tr.col("u")
        if tr.mode == "sampled":  # the zero-order hold: u is constant over each sample period
            ax.step(tr.t, u, where="post", color="b", lw=1.0, label="$u$ (held)")
        else:
            ax.plot(tr.t, u, "b-", lw=1.0, label="$u$")
        dep = self.spec.deployment
        if dep is not None and dep.u_max is not None:
            for sgn in (1, -1):
                ax.axhline(sgn * dep.u_max, color="0.5", ls=":", lw=0.8, label="$\\pm u_{max}$" if sgn > 0 else None)
            for k, (a, b) in enumerate(saturated_spans(self.spec, tr)):
                ax.axvspan(a, b, color="orange", alpha=0.25, lw=0, label="saturated" if k == 0 else None)
        if u.size > 20:
            tail = u[int(0.05 * u.size):]
            _limits(ax, [tail], 0.15)
            big = np.max(np.abs(u))
            if big > np.max(np.abs(tail)) * 1.5:
                ax.text(0.01, 0.97, f"max |u| = {big:.3g} (initial transient, clipped)", transform=ax.transAxes,
                        va="top", fontsize=7)

    def u(self):
        fig, ax = self.new("control input u (Fig. 11)", label(self.spec, "u"))
        self.u_axis(ax)
        self.finish(fig, ax)
        return fig

    def theta(self):
        fig, ax = self.new("adaptive estimates (Fig. 12)", r"$\hat\Theta_i$")
        for i in range(self.spec.n):
            ax.plot(self.tr.t, self.tr.col(f"theta_{i + 1}"), lw=1.2, label=rf"$\hat\Theta_{i + 1}$")
        self.finish(fig, ax)
        return fig

    def overview(self):
        """Every state with its bounds (x_1 with y_d), then u with the saturated intervals shaded."""
        n, tr = self.spec.n, self.tr
        fig, axes = self.plt.subplots(n + 1, 1, figsize=(8.2, 1.9 * (n + 1) + 0.6), dpi=110, sharex=True)
        axes[0].set_title(f"{self.spec.name}: every state with its bounds, and u{self.stopped}", fontsize=10)
        for i, ax in enumerate(axes[:-1]):
            x = tr.col(self.names[i])
            drawn = self.bounds(ax, i)
            if i == 0:
                ax.plot(tr.t, tr.col("y_d"), "r--", lw=1.0, label="$y_d$")
            ax.plot(tr.t, x, "b-", lw=1.1, label=f"${self.names[i]}$" if self.names[i].isidentifier() else "x")
            _limits(ax, [x, *(np.clip(b, np.nanmin(x) - 2, np.nanmax(x) + 2) for b in drawn)], 0.1)
            self.dress(ax, label(self.spec, self.names[i]), xlabel=False)
            ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False)
        self.u_axis(axes[-1])
        self.dress(axes[-1], label(self.spec, "u"))
        axes[-1].legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False)
        axes[-1].text(0.995, 0.01, self.how, transform=axes[-1].transAxes, ha="right", va="bottom", fontsize=6,
                      alpha=0.6)
        fig.tight_layout()
        return fig


def state_stem(k: int) -> str:
    return "x2_alpha1" if k == 2 else f"x{k}_alpha{k - 1}"


def figures(spec: Spec, tr: Trajectory, viability: dict | None = None) -> dict[str, object]:
    """stem -> matplotlib Figure of every plot of one run (the caller closes them)."""
    f = _Figures(spec, tr, viability)
    out: dict[str, object] = {"tracking": f.tracking(), "error": f.error()}
    for i in range(1, spec.n):
        out[state_stem(i + 1)] = f.state(i)
    out |= {"u": f.u(), "theta": f.theta(), "overview": f.overview()}
    return out


def overview_figure(spec: Spec, tr: Trajectory):
    """The overview alone, on the current backend (``SimulationRun.plot()`` in a notebook)."""
    return _Figures(spec, tr, None, headless=False).overview()


def write_plots(spec: Spec, tr: Trajectory, out_dir: str | Path, viability: dict | None = None) -> list[Path]:
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    for stem, fig in figures(spec, tr, viability).items():
        path = out / f"{stem}.png"
        fig.savefig(path)  # type: ignore[attr-defined]
        plt.close(fig)  # type: ignore[arg-type]
        written.append(path)
    return written
