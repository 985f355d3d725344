"""Plots of a tune run: the trade-off front, error against joint margin, error against period.

On the front, a trial a constraint rejected (a violating case, too much time at the actuator
limit, a failure with the set widened by --margin, g_lower above the widened set's least g_n, or
any of these on the fresh cases of --validate) is never drawn among the feasible ones: each
reason has its own marker and legend entry.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

# why a trial is not feasible, in the order search.Trial.feasible asks; (label, marker, colour)
REJECTED = {"violating": ("rejected: a violating case", "x", "tab:red"),
            "saturation": ("rejected: over --max-saturation", "v", "tab:orange"),
            "margin": ("rejected: fails the widened set (--margin)", "s", "tab:purple"),
            "g_lower": ("rejected: g_lower not covered", "d", "tab:brown"),
            "fresh": ("rejected on the fresh cases (--validate)", "P", "tab:gray")}


def _finite(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def rejection(t: dict, max_saturation: float) -> str | None:
    """Why a trial's dict (``Trial.as_dict``) is not feasible; None when it is."""
    if t.get("feasible", t["violating_cases"] == 0):
        return None
    if t["violating_cases"] or not _finite(t["error_max"]):
        return "violating"
    if t["saturated_fraction"] > max_saturation:
        return "saturation"
    if t.get("g_lower_covered") is False:
        return "g_lower"
    return "margin"


def groups(doc: dict) -> dict[str, list[dict]]:
    """The trials drawable on the front (finite error and |u|), by 'feasible' or rejection reason;
    a trial feasible on the search cases but not on the fresh ones is 'fresh'."""
    fresh = {t["trial"] for t in doc.get("validated", []) if rejection(t, doc["max_saturation"])}
    out: dict[str, list[dict]] = {}
    for t in doc["trials"]:
        if _finite(t["error_max"]) and _finite(t["max_abs_u"]):
            why = rejection(t, doc["max_saturation"]) or ("fresh" if t["trial"] in fresh else "feasible")
            out.setdefault(why, []).append(t)
    return out


@contextmanager
def _figure(path: Path, xlabel: str, ylabel: str, title: str) -> Iterator[Any]:
    """One figure of a tune run: axes to draw on, labelled, gridded, legend, saved to ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 3.6), dpi=110)
    try:
        yield ax
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.set_title(title, fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(path)
    finally:
        plt.close(fig)


def _front(doc: dict, ax: Any) -> None:
    g = groups(doc)
    feas = g.get("feasible", [])
    ax.scatter([t["max_abs_u"] for t in feas], [t["error_max"] for t in feas], s=12, label="feasible trials")
    for reason, (label, marker, colour) in REJECTED.items():
        rows = g.get(reason, [])
        if rows:
            ax.scatter([t["max_abs_u"] for t in rows], [t["error_max"] for t in rows], s=16, marker=marker,
                       color=colour, alpha=0.7, label=f"{label} ({len(rows)})")
    front = doc["front"]
    ax.plot([t["max_abs_u"] for t in front], [t["error_max"] for t in front], "r.-", label="front (search cases)")


def _margins(doc: dict, ax: Any) -> None:
    jm = doc["joint_margins"]
    by_trial = {str(t["trial"]): t for t in doc["trials"]}
    pts = [(v["factor"], by_trial[k]["error_max"]) for k, v in jm.items() if v["factor"] is not None]
    ax.plot([p[0] for p in pts], [p[1] for p in pts], "o", label="front designs")
    chosen = doc.get("chosen")
    if chosen and str(chosen["trial"]) in jm and jm[str(chosen["trial"])]["factor"] is not None:
        ax.plot([jm[str(chosen["trial"])]["factor"]], [chosen["error_max"]], "r*", ms=12, label="chosen")
    ax.axvline(doc["margin"], color="0.5", ls=":", label=f"--margin {doc['margin']:g}")


def _dt_sweep(doc: dict, ax: Any) -> None:
    rows = [r for r in doc["dt_sweep"] if r["feasible"]]
    ax.semilogx([r["dt"] for r in rows], [r["error_max"] for r in rows], "o-")


def write_tune_plots(doc: dict, out_dir: str | Path) -> list[Path]:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    name = doc["name"]
    n_feas = len(groups(doc).get("feasible", []))
    figures: list[tuple[str, Callable[[dict, Any], None], str, str, str]] = [
        ("tune_front.png", _front, "max |u| over the cases", "worst max |y - y_d|",
         f"{name}: tune trade-off ({n_feas} of {len(doc['trials'])} trials feasible)")]
    if doc.get("joint_margins"):
        figures.append(("tune_margin.png", _margins,
                        "joint margin (factor on noise, uncertainty, x(0) box, disturbance)",
                        "worst max |y - y_d| (stated set)", f"{name}: error against joint margin, on the search cases"))
    if doc.get("dt_sweep"):
        figures.append(("tune_dt_sweep.png", _dt_sweep, "sample period dt (s)", "best worst-case max |y - y_d|",
                        f"{name}: best achievable error against sample period"))
    written = []
    for file, draw, xlabel, ylabel, title in figures:
        with _figure(out / file, xlabel, ylabel, title) as ax:
            draw(doc, ax)
        written.append(out / file)
    return written
