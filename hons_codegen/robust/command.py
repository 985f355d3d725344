"""``hons-codegen robust``: Monte Carlo of the sampled loop over the spec's deployment set.

Every case runs the generated C (the controller the firmware will run) at the deployment's
sample period on a drawn plant: x(0) in its box, plant parameters in their ranges, measurement
noise, the computation delay and the disturbance. Exit 0 when no case violates a constraint
and the spec's expectations hold, 1 otherwise, 2 on bad input.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

from hons_codegen.derive.load import load_spec_bytes
from hons_codegen.errors import SpecError, SpecErrors
from hons_codegen.reports import Report, fmt, percent
from hons_codegen.robust.margins import FACTORS, RESOLUTION, Level, margins, replay
from hons_codegen.robust.report import aggregate, judge
from hons_codegen.robust.runner import Runner
from hons_codegen.simulate.cases import Scale, draw_cases
from hons_codegen.spec.loader import read_spec_file
from hons_codegen.spec.model import Spec


def read_spec(path: str) -> tuple[bytes, Spec]:
    raw = read_spec_file(path)  # a FIFO or a device is refused at once, never waited on
    spec = load_spec_bytes(path, raw)
    if spec.deployment is None:
        raise SpecErrors([SpecError(path, "deployment", "the spec has no deployment section (dt, u_max, noise, "
                                    "x0_box, delay, disturbance, uncertainty): nothing to draw cases from")])
    return raw, spec


def check_scale_out(args: argparse.Namespace) -> None:
    """The options checked before any case runs: workers, the scheduler (answers now), the outputs."""
    from hons_codegen.arg_checks import check_output_dir, check_output_file, check_scheduler

    if args.workers is not None and not 0 <= args.workers <= 256:
        raise SpecErrors([SpecError(args.spec, "--workers", f"expected 0 to 256 workers, got {args.workers}")])
    check_output_file(args.spec, "--json", getattr(args, "json", None))
    check_output_dir(args.spec, "--plots", getattr(args, "plots", None))
    check_scheduler(args.spec, getattr(args, "scheduler", None))


def parse_scale(args: argparse.Namespace) -> Scale:
    try:
        return Scale.parse(getattr(args, "scale", None) or "")
    except ValueError as exc:
        raise SpecErrors([SpecError(args.spec, "--scale", str(exc))]) from None


def margin_options(args: argparse.Namespace) -> tuple[tuple[float, float], float]:
    """--factor-range LO,HI and --resolution R, checked."""
    lo, hi = FACTORS
    if getattr(args, "factor_range", None):
        try:
            lo, hi = (float(v) for v in args.factor_range.split(","))
        except ValueError:
            raise SpecErrors([SpecError(args.spec, "--factor-range", f"expected LO,HI, got {args.factor_range!r}")]) \
                from None
        if not (0 < lo < hi <= 1000 and math.isfinite(hi)):
            raise SpecErrors([SpecError(args.spec, "--factor-range", f"expected 0 < LO < HI <= 1000 (a range "
                                        f"that is not empty), got {args.factor_range}")])
    res = RESOLUTION if getattr(args, "resolution", None) is None else args.resolution
    if not (math.isfinite(res) and 0.001 <= res <= 0.5):
        raise SpecErrors([SpecError(args.spec, "--resolution", f"expected a relative resolution in [0.001, 0.5], "
                                    f"got {res}")])
    return (lo, hi), res


def check_plant_fmu(args: argparse.Namespace, spec: Spec) -> str | None:
    """--plant-fmu FILE: opened once here, so a bad FMU is a located exit 2 before any case runs."""
    path = getattr(args, "plant_fmu", None)
    if not path:
        return None
    from hons_codegen.simulate.engines.fmu_engine import FmuSim, FmuSimError

    try:
        FmuSim(spec, path).close()
    except FmuSimError as exc:
        raise SpecErrors([SpecError(path, "--plant-fmu", str(exc))]) from None
    return str(Path(path).resolve())


def g_lower_warnings(spec: Spec, scale: Scale) -> list[str]:
    """Assumption 1 over the parameter ranges the cases are drawn from (scaled as ``--scale``
    scales them): a g_lower above the least g_n found means some drawn plants are outside what the
    design assumes, so the paper's guarantees say nothing about those cases. Numeric evidence (the
    search verify's plant.g-lower and tune use), said as such."""
    from hons_codegen.numeric.search import g_n_minimum
    from hons_codegen.simulate.cases import widened

    dep = spec.deployment
    ranges = widened(dep, scale.uncertainty)
    g_min, where, _method = g_n_minimum(spec, ranges, 20230328)
    if g_min >= float(spec.g_lower):
        return []
    scaled = f" scaled {scale.uncertainty:g}x" if scale.uncertainty != 1 else ""
    shown = ", ".join(f"{k} in [{lo:.4g}, {hi:.4g}]" for k, (lo, hi) in ranges.items()) or "no uncertain parameter"
    return [f"design.g_lower = {float(spec.g_lower):g} is above the least g_n found over the constraint set and "
            f"the uncertainty range{scaled} ({shown}): {where}; Assumption 1 does not hold for every drawn plant, "
            "so the paper's guarantees do not cover those cases (a numeric search, not a proof)"]


def level(results: list, factor: float) -> Level:
    bad = [r.index for r in results if r.violated]
    return Level(factor, len(bad), len(results), bad[0] if bad else None)


def run(args: argparse.Namespace) -> int:
    raw, spec = read_spec(args.spec)
    check_scale_out(args)
    scale = parse_scale(args)
    factor_range, resolution = margin_options(args)
    if args.margins and not scale.is_stated():
        raise SpecErrors([SpecError(args.spec, "--scale", "--margins searches from the stated set: leave --scale out")])
    dep = spec.deployment
    assert dep is not None
    count = dep.cases if args.cases is None else args.cases
    seed = dep.seed if args.seed is None else args.seed
    if not 1 <= count <= 1_000_000:
        raise SpecErrors([SpecError(args.spec, "--cases", f"expected 1 to 1000000 cases, got {count}")])
    if seed < 0:
        raise SpecErrors([SpecError(args.spec, "--seed", f"expected a seed >= 0, got {seed}")])
    quiet = args.quiet or args.json == "-"
    started = time.perf_counter()
    nominal = {k: float(v) for k, v in spec.plant_params.items()}
    cases = draw_cases(dep, nominal, seed, count)
    warnings = g_lower_warnings(spec, scale)
    for w in warnings:
        if not quiet:
            print(f"robust: warning: {w}", file=sys.stderr, flush=True)
    margin_doc = None
    runs = count * (50 if args.margins else 1)
    plant_fmu = check_plant_fmu(args, spec)
    with Runner(args.spec, raw, workers=args.workers, scheduler=args.scheduler, progress=not quiet,
                runs=runs, plant_fmu=plant_fmu) as runner:
        indices = list(range(count))
        results = runner.run(seed, indices, label="robust", scale=scale)
        if args.margins:
            margin_doc = margins(dep, lambda sc, label: level(runner.run(seed, indices, label=label, scale=sc), 0.0),
                                 level(results, 1.0), factor_range=factor_range, resolution=resolution,
                                 delays=(0, 1, 2))
            for kind, m in margin_doc.items():
                m["replay"] = replay(args.spec, seed, kind, m["first_failing"], m["failing_case"])
        workers = runner.parallelism
    report = aggregate(spec, seed, cases, results, time.perf_counter() - started)
    report["workers"] = workers
    report["scale"] = scale.as_dict()
    report["warnings"] = warnings
    if margin_doc is not None:
        report["margins"] = margin_doc
    report["expectations"] = judge(spec, report)
    report["passed"] = all(e["passed"] for e in report["expectations"])
    Report(report).emit(args.json, args.spec)
    if args.plots:
        from hons_codegen.robust.plots import write_margin_plot, write_robust_plots

        written = write_robust_plots(spec, seed, results, args.plots)
        if margin_doc is not None:
            written.append(write_margin_plot(spec, seed, margin_doc, args.plots))
    else:
        written = []
    if args.json != "-":
        print_summary(report)
        if margin_doc is not None:
            print_margins(margin_doc)
        for p in written:
            print(f"wrote {p}")
    return 0 if report["passed"] else 1


def print_summary(r: dict) -> None:
    d = r["deployment"]
    scaled = f" (scaled: {', '.join(f'{k} x{v:g}' for k, v in r['scale'].items())})" if r.get("scale") else ""
    print(f"{r['name']}: {r['cases']} cases{scaled} (seed {r['seed']}, {r['workers']} worker(s), {r['wall_s']:.3g} s); "
          f"dt = {d['dt']:g} s, u_max = {d['u_max']}, delay {d['delay']}, noise std {d['noise_std']}")
    print(f"  violating cases: {r['violating_cases']} of {r['cases']}; worst margin {fmt(r['worst_margin'])}")
    print(f"  worst case: max |y - y_d| = {fmt(r['error_max'])} (t >= {d['error_after']:g}), "
          f"rms {fmt(r['error_rms'])}; max |u| = {fmt(r['max_abs_u'])}; "
          f"saturated {percent(r['saturated_fraction'])} of samples")
    w = r["worst_case"]
    print(f"  worst case {w['index']}: x0 = {[round(v, 6) for v in w['x0']]}, params = {w['params']}, "
          f"status {w['status']}; replay: {w['replay']}")
    for e in r["expectations"]:
        print(f"    {'PASS' if e['passed'] else 'FAIL'} {e['name']}: {fmt(e['measured'])} (expected {e['expected']})")


def print_margins(doc: dict) -> None:
    """The margins as a table: one row per perturbation."""
    print("  margins (largest factor with no violating case; the same seeded cases at every factor):")
    print(f"    {'perturbation':<13} {'margin':>8} {'first fails':>12} {'tried':>6}  verdict")
    for kind, m in doc.items():
        unit = " smp" if m.get("unit") == "samples" else "x"
        f = "-" if m["factor"] is None else f"{m['factor']:.3g}{unit}"
        ff = "-" if m["first_failing"] is None else f"{m['first_failing']:.3g}{unit}"
        print(f"    {kind:<13} {f:>8} {ff:>12} {len(m['levels']):>6}  {m['verdict']}")
    for kind, m in doc.items():
        if m.get("replay"):
            print(f"    replay the first failing case of {kind}: {m['replay']}")
