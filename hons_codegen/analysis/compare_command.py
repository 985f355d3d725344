"""``hons-codegen compare SPEC --mappings umf,nmf21,...``: one closed loop per mapping, all else equal.

Same plant, gains, fuzzy layout, x(0) and horizon: only the mapping of every constrained state
changes (``verdicts.with_mapping``; a state without bounds keeps xi = x). A mapping that `mappings`
says fails on the spec (``verdicts``, the same verdicts) is reported ``applicable: false`` with the
reason and not run, unless ``--force``. Each loop runs through the simulate engines and is measured by
``simulate.metrics``. This compares mappings inside *this paper's law*; the cited papers' whole
controllers ([31] for Figs 2-3, [19] for Figs 5-6) differ in more than the mapping, so a row
here is not a reproduction of theirs. docs/mappings.md.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time

from hons_codegen.analysis.mappings_command import parse_names
from hons_codegen.analysis.verdicts import analyse_spec, spec_verdict, with_mapping
from hons_codegen.derive.load import load_spec
from hons_codegen.derive.mappings import MAPPINGS
from hons_codegen.derive.mappings.applicability import state_problems
from hons_codegen.errors import SpecError, SpecErrors
from hons_codegen.simulate.metrics import metrics
from hons_codegen.simulate.trajectory import Trajectory
from hons_codegen.spec.model import Spec

SCOPE = ("compares mappings inside this paper's law (same plant, gains, fuzzy layout and x(0)); it is not a "
         "comparison with the cited papers' whole controllers")


def applicability(spec: Spec, name: str) -> list[str]:
    """Why mapping ``name`` cannot be built for the spec at all (the loader's check); [] if it can."""
    variant = with_mapping(spec, name)
    return [msg for i in range(spec.n) for msg in state_problems(variant, i)]


def run_loop(spec: Spec, engine: str) -> Trajectory:
    if engine == "c":
        from hons_codegen.simulate.engines.c_engine import CSim

        csim = CSim(spec)
        try:
            return csim.run()
        finally:
            csim.close()
    from hons_codegen.simulate.engines.casadi_engine import run_casadi

    return run_casadi(spec)


def compare(spec: Spec, names: list[str], engine: str = "casadi", note=lambda s: None,
            force: bool = False) -> tuple[dict, dict[str, Trajectory]]:
    """mapping -> row (and its metrics), and the trajectories of the loops that ran."""
    rows: dict = {}
    trs: dict[str, Trajectory] = {}
    verdicts = analyse_spec(spec, names)
    for name in names:
        m = MAPPINGS[name]
        ok, reason = spec_verdict(verdicts[name])
        built = applicability(spec, name)
        if built or (not ok and not force):
            rows[name] = {"mapping": name, "eq": m.eq, "applicable": False, "why": "; ".join(built) or reason}
            note(f"{name}: does not apply")
            continue
        t0 = time.perf_counter()
        variant = with_mapping(spec, name)
        try:
            tr = run_loop(variant, engine)
        except Exception as exc:  # noqa: BLE001 - one mapping's failure is that row's result, not a crash
            rows[name] = {"mapping": name, "eq": m.eq, "applicable": ok, "status": "error",
                          "why": f"{type(exc).__name__}: {exc}"}
            continue
        rep = metrics(variant, tr)
        te = rep["tracking_error"]
        rows[name] = {"mapping": name, "eq": m.eq, "applicable": ok, "forced": not ok,
                      **({"why": reason} if reason != "works on every constrained state" else {}),
                      "status": rep["status"],
                      "violations": sum(v["count"] for v in rep["violations"].values()),
                      "error_max": te["max"], "error_rms": te["rms"], "error_after": te["after"],
                      "max_abs_u": rep["max_abs_u"], "settling_time": rep["settling_time"],
                      "settle_band": rep["settle_band"], "stop": rep["stop"], "metrics": rep}
        trs[name] = tr
        note(f"{name}: {rep['status']} ({time.perf_counter() - t0:.1f} s)")
    return rows, trs


def _f(v, spec: str = ".4g") -> str:
    if v is None:
        return "-"
    if isinstance(v, float) and not math.isfinite(v):
        return str(v)
    return format(v, spec) if isinstance(v, (int, float)) else str(v)


def table_lines(rows: dict) -> list[str]:
    head = ["mapping", "eq", "applicable", "status", "violations", "error_max", "error_rms", "max|u|", "settling"]
    body = []
    for r in rows.values():
        if "status" not in r or r.get("status") == "error":
            body.append([r["mapping"], r["eq"], "yes" if r["applicable"] else "no",
                         r.get("status", "not run"), "-", "-", "-", "-", "-"])
            continue
        body.append([r["mapping"], r["eq"], "yes" if r["applicable"] else "no (forced)", r["status"],
                     str(r["violations"]), _f(r["error_max"]),
                     _f(r["error_rms"]), _f(r["max_abs_u"]), _f(r["settling_time"])])
    w = [max(len(x) for x in col) for col in zip(head, *body, strict=True)]
    lines = [head, ["-" * k for k in w], *body]
    return ["  ".join(x.ljust(k) for x, k in zip(r, w, strict=True)).rstrip() for r in lines]


def print_report(spec: Spec, rows: dict, engine: str) -> None:
    after = next((r["error_after"] for r in rows.values() if r.get("error_after") is not None),
                 spec.simulation.expect.error_after)
    print(f"compare {spec.name}: {SCOPE}.")
    print(f"engine {engine}; errors |y - y_d| for t >= {after:g} s; settling into +-{spec.simulation.settle_band:g}")
    for line in table_lines(rows):
        print("  " + line)
    for r in rows.values():
        if r.get("why"):
            print(f"  {r['mapping']}: {r['why'][:400]}")
        elif r.get("stop"):
            st = r["stop"]
            print(f"  {r['mapping']}: stopped at t = {st['t']:.6g} s: {st.get('detail', '')[:200]}")


def build(spec: Spec, args: argparse.Namespace, note=lambda s: None) -> tuple[dict, dict[str, Trajectory]]:
    """The report (the JSON's dict) and the trajectories of the loops that ran."""
    names = parse_names(args, args.mappings)
    rows, trs = compare(spec, names, args.engine, note, force=bool(getattr(args, "force", False)))
    return {"spec": str(args.spec), "name": spec.name, "engine": args.engine, "scope": SCOPE,
            "mappings": rows}, trs


def run(args: argparse.Namespace) -> int:
    spec = load_spec(args.spec)
    quiet = bool(getattr(args, "quiet", False))

    def note(text: str) -> None:
        if not quiet:
            print(f"compare: {text}", file=sys.stderr, flush=True)

    doc, trs = build(spec, args, note)
    rows = doc["mappings"]
    written = []
    if args.json:
        try:
            with open(args.json, "w", encoding="utf-8") as fh:
                fh.write(json.dumps(doc, indent=2, default=_json_default) + "\n")
        except OSError as exc:
            raise SpecErrors([SpecError(args.json, "--json", f"cannot write the report: {exc}")]) from None
    if args.plots:
        from hons_codegen.analysis.compare_plots import write_plots

        try:
            written = write_plots(spec, trs, rows, args.plots)
        except OSError as exc:
            raise SpecErrors([SpecError(args.plots, "--plots", f"cannot write the plots: {exc}")]) from None
    print_report(spec, rows, args.engine)
    for p in written:
        print(f"wrote {p}")
    return 0


def _json_default(o):
    try:
        import numpy as np

        if isinstance(o, np.generic):
            return o.item()
    except ImportError:  # pragma: no cover
        pass
    if isinstance(o, float) and not math.isfinite(o):
        return str(o)
    return str(o)
