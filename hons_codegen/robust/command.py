"""``hons-codegen robust``: Monte Carlo of the sampled loop over the spec's deployment set.

Every case runs the generated C (the controller the firmware will run) at the deployment's
sample period on a drawn plant: x(0) in its box, plant parameters in their ranges, measurement
noise, the computation delay and the disturbance. Exit 0 when no case violates a constraint
and the spec's expectations hold, 1 otherwise, 2 on bad input.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

from hons_codegen.errors import SpecError, SpecErrors
from hons_codegen.reports import write_report
from hons_codegen.robust.cases import draw_cases
from hons_codegen.robust.report import aggregate, judge
from hons_codegen.robust.runner import Runner
from hons_codegen.spec.loader import load_spec_bytes, read_spec_file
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


def run(args: argparse.Namespace) -> int:
    raw, spec = read_spec(args.spec)
    check_scale_out(args)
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
    with Runner(args.spec, raw, workers=args.workers, scheduler=args.scheduler, progress=not quiet) as runner:
        results = runner.run(seed, list(range(count)), label="robust")
        workers = runner.parallelism
    report = aggregate(spec, seed, cases, results, time.perf_counter() - started)
    report["workers"] = workers
    report["expectations"] = judge(spec, report)
    report["passed"] = all(e["passed"] for e in report["expectations"])
    text = json.dumps(report, indent=2, allow_nan=False) + "\n"
    if args.json == "-":
        sys.stdout.write(text)
    elif args.json:
        write_report(args.spec, "--json", args.json, text)
    if args.plots:
        from hons_codegen.robust.plots import write_robust_plots

        written = write_robust_plots(spec, seed, results, args.plots)
    else:
        written = []
    if args.json != "-":
        print_summary(report)
        for p in written:
            print(f"wrote {p}")
    return 0 if report["passed"] else 1


def _f(v) -> str:
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def print_summary(r: dict) -> None:
    d = r["deployment"]
    print(f"{r['name']}: {r['cases']} cases (seed {r['seed']}, {r['workers']} worker(s), {r['wall_s']:.3g} s); "
          f"dt = {d['dt']:g} s, u_max = {d['u_max']}, delay {d['delay']}, noise std {d['noise_std']}")
    print(f"  violating cases: {r['violating_cases']} of {r['cases']}; worst margin {_f(r['worst_margin'])}")
    print(f"  worst case: max |y - y_d| = {_f(r['error_max'])} (t >= {d['error_after']:g}), rms {_f(r['error_rms'])}; "
          f"max |u| = {_f(r['max_abs_u'])}; saturated {100 * r['saturated_fraction']:.1f}% of samples")
    w = r["worst_case"]
    print(f"  worst case {w['index']}: x0 = {[round(v, 6) for v in w['x0']]}, params = {w['params']}, "
          f"status {w['status']}; replay: {w['replay']}")
    for e in r["expectations"]:
        print(f"    {'PASS' if e['passed'] else 'FAIL'} {e['name']}: {_f(e['measured'])} (expected {e['expected']})")
