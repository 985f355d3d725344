"""Plots of a tune run: the search history, the trade-off front and the error-vs-period curve."""

from __future__ import annotations

from pathlib import Path


def write_tune_plots(doc: dict, out_dir: str | Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    feas = [t for t in doc["trials"] if t.get("feasible", t["violating_cases"] == 0)
            and isinstance(t["error_max"], float)]
    fig, ax = plt.subplots(figsize=(6.4, 3.6), dpi=110)
    ax.scatter([t["max_abs_u"] for t in feas], [t["error_max"] for t in feas], s=12, label="feasible trials")
    front = doc["front"]
    ax.plot([t["max_abs_u"] for t in front], [t["error_max"] for t in front], "r.-", label="front")
    ax.set_xlabel("max |u| over the cases")
    ax.set_ylabel("worst max |y - y_d|")
    ax.set_title(f"{doc['name']}: tune trade-off ({len(feas)} of {len(doc['trials'])} trials feasible)", fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    written.append(out / "tune_front.png")
    fig.savefig(written[-1])
    plt.close(fig)
    jm = doc.get("joint_margins") or {}
    if jm:
        by_trial = {str(t["trial"]): t for t in doc["trials"]}
        pts = [(v["factor"], by_trial[k]["error_max"]) for k, v in jm.items() if v["factor"] is not None]
        fig, ax = plt.subplots(figsize=(6.4, 3.6), dpi=110)
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "o", label="front designs")
        chosen = doc.get("chosen")
        if chosen and str(chosen["trial"]) in jm and jm[str(chosen["trial"])]["factor"] is not None:
            ax.plot([jm[str(chosen["trial"])]["factor"]], [chosen["error_max"]], "r*", ms=12, label="chosen")
        ax.axvline(doc["margin"], color="0.5", ls=":", label=f"--margin {doc['margin']:g}")
        ax.set_xlabel("joint margin (factor on noise, uncertainty, x(0) box, disturbance)")
        ax.set_ylabel("worst max |y - y_d| (stated set)")
        ax.set_title(f"{doc['name']}: error against joint margin, on the search cases", fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        written.append(out / "tune_margin.png")
        fig.savefig(written[-1])
        plt.close(fig)
    if doc.get("dt_sweep"):
        rows = [r for r in doc["dt_sweep"] if r["feasible"]]
        fig, ax = plt.subplots(figsize=(6.4, 3.6), dpi=110)
        ax.semilogx([r["dt"] for r in rows], [r["error_max"] for r in rows], "o-")
        ax.set_xlabel("sample period dt (s)")
        ax.set_ylabel("best worst-case max |y - y_d|")
        ax.set_title(f"{doc['name']}: best achievable error against sample period", fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        fig.tight_layout()
        written.append(out / "tune_dt_sweep.png")
        fig.savefig(written[-1])
        plt.close(fig)
    return written
