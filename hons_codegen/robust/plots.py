"""Histograms of a robust run: tracking error and constraint margin over the cases."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from hons_codegen.robust.evaluate import CaseResult
from hons_codegen.spec.model import Spec


def write_robust_plots(spec: Spec, seed: int, results: list[CaseResult], out_dir: str | Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for key, title in (("error_max", "worst |y - y_d| per case"), ("margin", "smallest constraint margin per case"),
                       ("max_abs_u", "max |u| per case")):
        vals = np.array([getattr(r, key) for r in results], dtype=float)
        finite = vals[np.isfinite(vals)]
        fig, ax = plt.subplots(figsize=(6.4, 3.4), dpi=110)
        ax.hist(finite, bins=min(40, max(5, int(math.sqrt(finite.size)))) if finite.size else 1, color="#3b6ea8")
        bad = int(vals.size - finite.size)
        ax.set_title(f"{spec.name}: {title} ({vals.size} cases, seed {seed}"
                     + (f"; {bad} runs stopped early" if bad else "") + ")", fontsize=9)
        ax.set_xlabel(key)
        ax.set_ylabel("cases")
        ax.grid(True, alpha=0.3)
        path = out / f"robust_{key}.png"
        fig.tight_layout()
        fig.savefig(path)
        plt.close(fig)
        written.append(path)
    return written
