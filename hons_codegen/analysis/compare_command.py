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
import sys
import time
from pathlib import Path

from hons_codegen.analysis.mappings_command import parse_names
from hons_codegen.analysis.verdicts import analyse_spec, spec_verdict, with_mapping
from hons_codegen.derive.load import load_spec
from hons_codegen.derive.mappings import MAPPINGS
from hons_codegen.derive.mappings.applicability import state_problems
from hons_codegen.errors import SpecError, SpecErrors
from hons_codegen.reports import Report, fmt
from hons_codegen.simulate.metrics import metrics
from hons_codegen.simulate.trajectory import Trajectory
from hons_codegen.spec.model import Spec

SCOPE = ("compares mappings inside this paper's law (same plant, gains, fuzzy layout and x(0)); it is not a "
         "comparison with the cited papers' whole controllers")


def applicability(spec: Spec, name: str) -> list[str]:
    """Why mapping ``name`` cannot be built for the spec at all (the loader's check); [] if it can."""
    variant = with_mapping(spec, name)
    return [msg for i in range(spec.n) for msg in state_problems(variant, i)]


def run_loop(spec: Spec, engine: str, plant_fmu: str | None = None) -> Trajectory:
    """One closed loop: CasADi CVODES, the generated C simulation, or (engine "fmu") the sampled
    loop of the generated C controller with the user's plant FMU stepped over each sample."""
    if engine == "fmu":
        from hons_codegen.simulate.engines.fmu_engine import FmuSim

        sim = FmuSim(spec, plant_fmu)
        try:
            return sim.run()  # at deployment.dt, else simulation.sampled.dt
        finally:
            sim.close()
    if engine == "c":
        from hons_codegen.simulate.engines.c_engine import CSim

        csim = CSim(spec)
        try:
            return csim.run()
        finally:
            csim.close()
    from hons_codegen.simulate.engines.casadi_engine import run_casadi

    return run_casadi(spec)


def resolve_engine(spec: Spec, args: argparse.Namespace) -> str:
    """--engine and --plant-fmu: a plant FMU runs in the sampled loop of the generated C (engine
    "fmu"); it is opened once here, so a bad FMU is a located exit 2 before any loop runs."""
    path = getattr(args, "plant_fmu", None)
    engine = getattr(args, "engine", None)
    if not path:
        return engine or "casadi"
    if engine == "casadi":
        raise SpecErrors([SpecError(args.spec, "--plant-fmu", "a plant FMU runs in the sampled loop of "
                                    "the generated C, not with --engine casadi")])
    from hons_codegen.simulate.engines.fmu_engine import FmuSim, FmuSimError

    try:
        FmuSim(spec, path).close()
    except FmuSimError as exc:
        raise SpecErrors([SpecError(path, "--plant-fmu", str(exc))]) from None
    return "fmu"


def compare(spec: Spec, names: list[str], engine: str = "casadi", note=lambda s: None,
            force: bool = False, plant_fmu: str | None = None) -> tuple[dict, dict[str, Trajectory]]:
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
            tr = run_loop(variant, engine, plant_fmu)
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


def table_lines(rows: dict) -> list[str]:
    head = ["mapping", "eq", "applicable", "status", "violations", "error_max", "error_rms", "max|u|", "settling"]
    body = []
    for r in rows.values():
        if "status" not in r or r.get("status") == "error":
            body.append([r["mapping"], r["eq"], "yes" if r["applicable"] else "no",
                         r.get("status", "not run"), "-", "-", "-", "-", "-"])
            continue
        body.append([r["mapping"], r["eq"], "yes" if r["applicable"] else "no (forced)", r["status"],
                     str(r["violations"]), fmt(r["error_max"]),
                     fmt(r["error_rms"]), fmt(r["max_abs_u"]), fmt(r["settling_time"])])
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
    engine = resolve_engine(spec, args)
    plant_fmu = str(Path(args.plant_fmu).resolve()) if engine == "fmu" else None
    rows, trs = compare(spec, names, engine, note, force=bool(getattr(args, "force", False)), plant_fmu=plant_fmu)
    doc = {"spec": str(args.spec), "name": spec.name, "engine": engine, "scope": SCOPE, "mappings": rows}
    if plant_fmu is not None:
        dep = spec.deployment
        doc["plant_fmu"] = plant_fmu
        doc["dt"] = dep.dt if dep is not None else spec.simulation.sampled.dt
    return doc, trs


def run(args: argparse.Namespace) -> int:
    spec = load_spec(args.spec)
    quiet = bool(getattr(args, "quiet", False))

    def note(text: str) -> None:
        if not quiet:
            print(f"compare: {text}", file=sys.stderr, flush=True)

    doc, trs = build(spec, args, note)
    rows = doc["mappings"]
    written = []
    to_stdout = Report(doc).emit(args.json, args.spec)  # '-': the JSON alone on stdout
    if args.plots:
        from hons_codegen.analysis.compare_plots import write_plots

        try:
            written = write_plots(spec, trs, rows, args.plots)
        except OSError as exc:
            raise SpecErrors([SpecError(args.plots, "--plots", f"cannot write the plots: {exc}")]) from None
    if not to_stdout:
        print_report(spec, rows, doc["engine"])
        for p in written:
            print(f"wrote {p}")
    return 0
