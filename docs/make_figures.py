"""Regenerate the figures of docs/simulation.md: .venv/bin/python docs/make_figures.py

Each figure is a `simulate` plot of an example (hons_codegen.simulate.plots), copied into docs/img,
plus one 2x2 panel of the Fig. 7 cases drawn here from the same trajectories.
"""

from __future__ import annotations

import shutil
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from hons_codegen.derive.load import load_spec  # noqa: E402
from hons_codegen.simulate.engines.c_engine import CSim  # noqa: E402
from hons_codegen.simulate.engines.casadi_engine import run_casadi  # noqa: E402
from hons_codegen.simulate.plots import write_plots  # noqa: E402
from hons_codegen.simulate.viability import check_viability  # noqa: E402

IMG = ROOT / "docs" / "img"
PICKS = [("example1", "tracking"), ("example1", "x2_alpha1"), ("fig5_case6_printed", "x2_alpha1"),
         ("example2", "tracking"), ("example2", "u")]


def main() -> None:
    IMG.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        for stem, plot in PICKS:
            spec = load_spec(ROOT / "examples" / f"{stem}.yaml")
            out = Path(tmp) / stem
            if not out.exists():
                write_plots(spec, run_casadi(spec), out, check_viability(spec))
            shutil.copy(out / f"{plot}.png", IMG / f"{stem}_{plot}.png")
        spec = load_spec(ROOT / "examples" / "example1_sampled.yaml")
        sim = CSim(spec)
        try:
            write_plots(spec, sim.run(dt=0.00165), Path(tmp) / "sampled", check_viability(spec))
        finally:
            sim.close()
        shutil.copy(Path(tmp) / "sampled" / "x2_alpha1.png", IMG / "example1_sampled_1.65ms_x2_alpha1.png")
    fig7()
    for p in sorted(IMG.iterdir()):
        print(p.relative_to(ROOT))


def fig7() -> None:
    cases = [("fig7a_positive", "(a) both bounds > 0"), ("fig7b_negative", "(b) both bounds < 0"),
             ("fig7c_sign_changing", "(c) sign-changing bounds"), ("fig7d_switching", "(d) unconstrained until t = 5")]
    fig, axes = plt.subplots(2, 2, figsize=(10, 6), dpi=100, sharex=True)
    for ax, (stem, title) in zip(axes.ravel(), cases, strict=True):
        spec = load_spec(ROOT / "examples" / f"{stem}.yaml")
        tr = run_casadi(spec)
        t = tr.t
        lo, hi = (np.where(np.isfinite(v), v, np.nan) for v in (tr.col("lower_x1"), tr.col("upper_x1")))
        ax.plot(t, hi, "g-.", lw=1.0, label="$H_1$")
        ax.plot(t, lo, "m-.", lw=1.0, label="$L_1$")
        ax.plot(t, tr.col("y_d"), "r--", lw=1.2, label="$y_d$")
        ax.plot(t, tr.col("x1"), "b-", lw=1.1, label="$y$")
        y = tr.col("x1")
        ax.set_ylim(min(y.min(), tr.col("y_d").min()) - 0.6, max(y.max(), tr.col("y_d").max()) + 0.6)
        ax.set_title(f"Fig. 7{title}", fontsize=10)
        ax.grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize=8, loc="upper right", ncol=2)
    for ax in axes[1]:
        ax.set_xlabel("Time (s)")
    fig.tight_layout()
    fig.savefig(IMG / "fig7_tracking.png")
    plt.close(fig)


if __name__ == "__main__":
    main()
