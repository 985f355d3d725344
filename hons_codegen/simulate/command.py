"""``hons-codegen simulate``: run the closed loop, measure it, judge it against the spec, report.

Continuous time runs through CasADi's CVODES (``closedloop``) or, with ``--engine c``, through the
emitted C simulation; sampled data always runs the emitted C (``csim``), because the question is
whether the firmware's controller works at the firmware's rate. Exit 0 when every expectation
holds, 1 when one is missed or the run could not be completed as expected, 2 on bad input.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time

from hons_codegen.derive.load import load_spec
from hons_codegen.errors import SpecError, SpecErrors
from hons_codegen.reports import Report, fmt, write_report
from hons_codegen.simulate.engines.c_engine import CompileError, CSim
from hons_codegen.simulate.engines.casadi_engine import run_casadi
from hons_codegen.simulate.engines.fmu_engine import FmuSimError
from hons_codegen.simulate.max_dt import find_max_dt
from hons_codegen.simulate.metrics import judge, metrics
from hons_codegen.simulate.trajectory import Trajectory
from hons_codegen.simulate.viability import check_viability
from hons_codegen.spec.model import Spec


class _Progress:
    """A line on stderr at most once a second, only for runs that take that long, and only on a
    terminal: a redirected stderr (a log file, CI) gets the notes, not the progress."""

    def __init__(self, quiet: bool, horizon: float) -> None:
        self.quiet, self.horizon = quiet, horizon
        self.last = time.perf_counter()

    def __call__(self, t: float, wall: float) -> None:
        now = time.perf_counter()
        if self.quiet or wall < 1.0 or now - self.last < 1.0 or not sys.stderr.isatty():
            return
        self.last = now
        print(f"simulate: t = {t:.4g} of {self.horizon:g} s ({100 * t / self.horizon:.0f}%), {wall:.1f} s",
              file=sys.stderr, flush=True)

    def note(self, text: str) -> None:
        if not self.quiet:
            print(f"simulate: {text}", file=sys.stderr, flush=True)


def _bad(args: argparse.Namespace, option: str, message: str) -> SpecErrors:
    return SpecErrors([SpecError(args.spec, option, message)])


def _check_args(args: argparse.Namespace, spec: Spec) -> float:
    if getattr(args, "plant_fmu", None) is not None:
        if getattr(args, "engine", None) == "casadi":
            raise _bad(args, "--plant-fmu", "a plant FMU runs in the sampled-data loop, not with --engine casadi")
        args.mode = "sampled"  # the FMU is stepped over each sample with u held
    horizon = spec.simulation.horizon
    if getattr(args, "horizon", None) is not None:
        h = args.horizon
        if not (math.isfinite(h) and 0 < h <= float(spec.horizon)):
            raise _bad(args, "--horizon",
                       f"expected 0 < horizon <= {float(spec.horizon):g} (the spec's horizon), got {h}")
        horizon = h
    if args.dt is not None:
        if not (math.isfinite(args.dt) and 0 < args.dt <= horizon):
            raise _bad(args, "--dt", f"expected a sample period in (0, {horizon:g}], got {args.dt}")
        if args.mode != "sampled":
            raise _bad(args, "--dt", "a sample period needs --mode sampled")
    if args.find_max_dt and args.mode != "sampled":
        raise _bad(args, "--find-max-dt", "needs --mode sampled")
    if getattr(args, "scale", None) and getattr(args, "case", None) is None:
        raise _bad(args, "--scale", "scales the deployment set of a replayed case: give --case K too")
    if args.find_max_dt and args.dt is not None:
        raise _bad(args, "--find-max-dt", "give either --dt or --find-max-dt")
    if args.mode == "sampled" and getattr(args, "engine", None) == "casadi":
        raise _bad(args, "--engine", "the sampled-data loop always runs the generated C (--engine c)")
    if args.mode == "sampled":
        if args.find_max_dt:
            _check_buffer(args, spec, horizon, spec.simulation.sampled.dt_min, "simulation.sampled.dt_min")
        elif args.dt is not None:
            _check_buffer(args, spec, horizon, args.dt, "--dt")
        else:
            _check_buffer(args, spec, horizon, spec.simulation.sampled.dt, "simulation.sampled.dt")
    elif getattr(args, "engine", None) == "c":
        _check_buffer(args, spec, horizon, 0.0, "simulation.output_dt")
    return horizon


MAX_BUFFER_BYTES = 1 << 30  # the trajectory buffer of one run (rows x columns of doubles)


def _check_buffer(args: argparse.Namespace, spec: Spec, horizon: float, dt: float, field: str) -> None:
    """Refuse a run whose trajectory buffer would be too large before anything is allocated: the C
    simulation keeps a row per min(output_dt, dt) (``engines.c_engine``), so --dt 1e-12 would ask for
    terabytes."""
    every = spec.simulation.output_dt
    step = min(every, dt) if dt > 0 else every
    rows = horizon / step + 16 + 2 * spec.n * 64
    cols = 1 + 7 * spec.n + 2
    need = rows * cols * 8
    if not need <= MAX_BUFFER_BYTES:
        raise _bad(args, field, f"a run over {horizon:g} s with a row every {step:g} s needs about "
                   f"{need / 2**30:.3g} GiB of trajectory buffer (at most {MAX_BUFFER_BYTES / 2**30:g} GiB); "
                   "use a longer sample period or a shorter --horizon")


def simulate_doc(args: argparse.Namespace, spec: Spec) -> tuple[dict, Trajectory, dict]:
    """Run the loop ``args`` asks for (mode, dt, engine, horizon, case, find_max_dt): the report
    (the JSON's dict), the trajectory and the viability analysis (with its arrays, for plots).
    Shared by the CLI and ``hons_codegen.api``, so both report the same."""
    horizon = _check_args(args, spec)
    quiet = bool(getattr(args, "quiet", False)) or getattr(args, "json", None) == "-"
    progress = _Progress(quiet, horizon)
    engine = getattr(args, "engine", None) or "casadi"
    started = time.perf_counter()
    viability = check_viability(spec, horizon)
    csim: CSim | None = None
    search = None
    try:
        if (args.mode == "sampled" or engine == "c") and getattr(args, "case", None) is None:
            try:
                csim = _plant_fmu_sim(args, spec) if getattr(args, "plant_fmu", None) else CSim(spec)
            except CompileError as exc:
                raise _bad(args, "--mode", f"cannot build the generated C simulation: {exc}") from None
        if getattr(args, "case", None) is not None:
            args.mode = "sampled"
            tr, case_doc = replay_case(args, spec, horizon)
            report = metrics(spec, tr)
            report["case"] = case_doc
            expectations = judge(spec, report, viability, horizon)
        elif args.find_max_dt:
            assert csim is not None
            search, tr, report, expectations = find_max_dt(spec, csim, horizon, viability, progress.note)
        else:
            if args.mode == "sampled":
                assert csim is not None
                tr = csim.run(dt=args.dt or spec.simulation.sampled.dt, horizon=horizon, progress=progress)
            elif engine == "c":
                assert csim is not None
                tr = csim.run(horizon=horizon, progress=progress)
            else:
                tr = run_casadi(spec, horizon, progress)
            report = metrics(spec, tr)
            expectations = judge(spec, report, viability, horizon)
    except FmuSimError as exc:  # --plant-fmu: the FMU would not load or initialise
        raise SpecErrors([SpecError(args.plant_fmu, "--plant-fmu", str(exc))]) from None
    finally:
        if csim is not None:
            csim.close()
    passed = all(e["passed"] is not False for e in expectations) and (search is None or search["max_dt"] is not None)
    report["wall_total_s"] = time.perf_counter() - started
    doc = {"spec": str(args.spec), "name": spec.name, "mode": args.mode, "horizon": horizon,
           **report, "viability": {k: v for k, v in viability.items() if k != "arrays"},
           "expectations": expectations, "passed": passed}
    if search is not None:
        doc["find_max_dt"] = search
    return doc, tr, viability


def run(args: argparse.Namespace) -> int:
    spec = load_spec(args.spec)
    doc, tr, viability = simulate_doc(args, spec)
    passed = doc["passed"]
    written: list[str] = []
    report = Report(doc)
    to_stdout = args.json == "-"  # only the JSON on stdout, after the files
    if not to_stdout:
        report.emit(args.json, args.spec)
    if getattr(args, "csv", None):
        _write(args, args.csv, "--csv", _csv(tr))
    if args.plots:
        from hons_codegen.simulate.plots import write_plots

        try:
            written = [str(p) for p in write_plots(spec, tr, args.plots, viability)]
        except OSError as exc:
            raise _bad(args, "--plots", f"cannot write the plots: {exc}") from None
    try:  # files first, so a closed pipe on stdout (| head) loses nothing
        if to_stdout:
            report.emit("-", args.spec)
        else:
            print_summary(doc)
            for path in written:
                print(f"wrote {path}")
        sys.stdout.flush()
    except BrokenPipeError:
        sys.stdout = open(os.devnull, "w")  # silence the interpreter's final flush
    return 0 if passed else 1


def _plant_fmu_sim(args: argparse.Namespace, spec: Spec):
    """--plant-fmu FILE: the sampled loop with that FMU in place of the nominal plant (exit 2 on a bad FMU)."""
    from hons_codegen.simulate.engines.fmu_engine import FmuSim

    try:
        return FmuSim(spec, args.plant_fmu)
    except FmuSimError as exc:
        raise SpecErrors([SpecError(args.plant_fmu, "--plant-fmu", str(exc))]) from None


def replay_case(args: argparse.Namespace, spec: Spec, horizon: float) -> tuple[Trajectory, dict]:
    """Monte Carlo case K of ``robust``, exactly: the same draws, the same C, rows every sample."""
    from hons_codegen.simulate.cases import Scale, draw_case
    from hons_codegen.simulate.evaluate import Evaluator, measure

    dep = spec.deployment
    if dep is None:
        raise _bad(args, "--case", "the spec has no deployment section to draw the case from")
    seed = dep.seed if args.seed is None else args.seed
    if args.case < 0 or seed < 0:
        raise _bad(args, "--case", f"expected a case index and a seed >= 0, got {args.case} and {seed}")
    if args.find_max_dt or args.dt is not None or horizon != spec.simulation.horizon:
        raise _bad(args, "--case", "a replayed case runs as robust does: at deployment.dt over the whole horizon")
    try:
        scale = Scale.parse(getattr(args, "scale", None) or "")
    except ValueError as exc:
        raise _bad(args, "--scale", str(exc)) from None
    try:
        ev = Evaluator(spec)
    except CompileError as exc:
        raise _bad(args, "--case", f"cannot build the generated C simulation: {exc}") from None
    if getattr(args, "plant_fmu", None):
        ev.sim.close()
        ev.sim = _plant_fmu_sim(args, spec)  # FmuSim: CSim's interface (simulate.engines.fmu_engine)
    try:
        case = draw_case(dep, {k: float(v) for k, v in spec.plant_params.items()}, seed, args.case)
        how = ev.choice(seed, None, scale)
        tr = ev.trajectory(case, seed, scale=scale, method=how["method"], substeps=how["substeps"])  # as robust ran it
        robust = measure(spec, tr, dep.error_after, ev.u_limit, ev.grid)
    finally:
        ev.close()
    return tr, {**case.as_dict(), "seed": seed, "scale": scale.as_dict(), "integrator": how,
                "robust_measures": robust}


def print_summary(doc: dict) -> None:
    it = doc["integrator"]
    how = f"{doc['mode']}, {it['engine']}" + (f", dt = {it['dt']:g} s" if it.get("dt") else "")
    steps = it.get("nsteps", it.get("steps"))
    print(f"{doc['name']}: {how}, horizon {doc['horizon']:g} s: {doc['status']} "
          f"(wall {doc['wall_s']:.3g} s, {steps} steps)")
    stiff = it.get("stiff_steps") or 0
    if steps and stiff > 0.2 * steps and steps > 10_000:
        print(f"  note: {stiff} of {steps} steps of the explicit C integrator were at its stability limit "
              "(a stiff phase, e.g. a state riding its bound); CVODES (--engine casadi) is faster there")
    if doc.get("stop"):
        st = doc["stop"]
        print(f"  stopped at t = {st['t']:.6g} s: {st.get('detail', '')}; state {st.get('state')} = "
              f"{fmt(st.get('value'))}, bounds ({fmt(st.get('lower'))}, {fmt(st.get('upper'))}); x = "
              + ", ".join(f"{k} {fmt(v)}" for k, v in (st.get("x") or {}).items()))
    v = doc["viability"]
    if not v.get("checked") and v.get("reason"):
        print(f"  viability: not checked: {v['reason']}")
    elif v.get("first_violation"):
        fv = v["first_violation"]
        spans = ", ".join(f"{iv['state']} on [{iv['from']:g}, {iv['to']:g}]" for iv in v["intervals"][:4])
        extra = f"; needed {fv['needed']:.4g}, bounds ({fmt(fv['lower'])}, {fmt(fv['upper'])})" \
            if fv.get("needed") is not None else f"; {fv.get('detail', '')}"
        print(f"  viability: along y_d the nominal plant needs a state outside its bounds first at t = "
              f"{fv['t']:g} s ({fv['state']}{extra})" + (f": {spans}" if spans else "")
              + (f"; viable after {v['viable_after']:g} s" if v.get("viable_after") is not None else ""))
        if v.get("reason"):
            print(f"    {v['reason']}")
    else:
        print(f"  viability: the needed states stay inside their bounds over the horizon "
              f"(min margins {fmt(v.get('min_margin'))})")
    viol = ", ".join(f"{k} {d['count']} (min margin {fmt(d['min_margin'])})" for k, d in doc["violations"].items())
    print(f"  violations: {viol}")
    te = doc["tracking_error"]
    after = f"t >= {fmt(te['after'], 'g')} s" + (
        " (simulation.expect.error_after, default 0: the start-up transient is included)" if not te["after"] else "")
    settle = (f"{fmt(doc['settling_time'])} s" if doc["settling_time"] is not None else "not reached")
    print(f"  tracking error |y - y_d|: max {fmt(te['max'])}, rms {fmt(te['rms'])} for {after}; "
          f"settling (band +-{fmt(doc['settle_band'], 'g')}): {settle}; "
          f"fixed-time bound T (76) = {fmt(doc['bound_T'])} s")
    print(f"  max |u| = {fmt(doc['max_abs_u'])}; theta final = {fmt(doc['theta_final'])}")
    if doc.get("saturation"):
        sat = doc["saturation"]
        print(f"  saturated (|u| = u_max = {sat['u_max']:g}): {sat['time_s']:.4g} s, "
              f"{100 * sat['fraction']:.1f}% of the run (Theorem 1's bound does not cover these intervals)")
    if doc.get("find_max_dt"):
        fm = doc["find_max_dt"]
        en = fm["ensemble"]
        print(f"  largest passing sample period: {fmt(fm['max_dt'])} s"
              + (f" (first failing {fm['first_failing']:.4g} s)" if fm.get("first_failing") else "")
              + f"; grid steps of {100 * fm['rtol']:g}% from {fm['dt_min']:g} s, the nominal run passing at each "
              f"up to it and {en['runs']} runs with x(0) moved by <= {en['x0_jitter']:g} at each down to half of it"
              + (f"; {fm['note']}" if fm.get("note") else ""))
    exs = doc["expectations"]
    nfail = sum(1 for e in exs if e["passed"] is False)
    nskip = sum(1 for e in exs if e["passed"] is None)
    print(f"  expectations: {sum(1 for e in exs if e['passed'])} passed, {nfail} failed"
          + (f", {nskip} skipped" if nskip else ""))
    for e in exs:
        mark = {True: "PASS", False: "FAIL", None: "SKIP"}[e["passed"]]
        print(f"    {mark} {e['name']}: {fmt(e['measured'])} (expected {e['expected']})")


def _csv(tr: Trajectory) -> str:
    lines = [",".join(tr.columns)]
    lines += [",".join(repr(float(v)) for v in row) for row in tr.data]
    return "\n".join(lines) + "\n"


def _write(args: argparse.Namespace, path: str, option: str, text: str) -> None:
    write_report(args.spec, option, path, text)
