"""``hons-codegen tune``: a design for the deployment, written as a spec and verified.

The search runs every candidate through the generated C with runtime design parameters (one
build evaluates every candidate), on the same robust cases for every trial. The best designs
are then re-checked on a fresh, larger set of cases (another seed) so the written design is not
one that only fits the cases it was searched on; ``verify`` runs on the written spec.
"""

from __future__ import annotations

import argparse
import math
import shlex
import sys
import time

from hons_codegen import __version__
from hons_codegen.derive.load import load_spec_bytes
from hons_codegen.errors import SpecError, SpecErrors
from hons_codegen.reports import Report, fmt, percent, temp_names, write_report
from hons_codegen.robust.command import read_spec
from hons_codegen.robust.runner import Runner
from hons_codegen.spec import yaml_source
from hons_codegen.tune.search import MARGIN, MAX_SATURATION, MIN_MARGIN, Limits, SearchResult, Trial, evaluate, search
from hons_codegen.tune.space import PER_STEP, Space
from hons_codegen.tune.spec_text import replace_sections
from hons_codegen.tune.summary import not_passed, print_summary
from hons_codegen.verify.runner import settling_times


def _bad(args: argparse.Namespace, option: str, message: str) -> SpecErrors:
    return SpecErrors([SpecError(args.spec, option, message)])


def _positive(args: argparse.Namespace, option: str, v: float | None) -> None:
    if v is not None and not (math.isfinite(v) and v > 0):
        raise _bad(args, option, f"expected a positive number, got {v}")


def with_deployment(text: str, **changes) -> str:
    """The spec text with deployment fields changed (dt, u_max)."""
    data = yaml_source.load("<spec>", text).data
    given = {k: v for k, v in changes.items() if v is not None}
    if not given:
        return text
    dep = dict(data.get("deployment") or {})
    dep.update(given)
    return replace_sections(text, {"deployment": dep})


def for_evaluation(text: str) -> str:
    """The spec text with codegen.runtime_params on, so one build evaluates any design."""
    data = yaml_source.load("<spec>", text).data
    cg = dict(data.get("codegen") or {})
    cg["runtime_params"] = True
    return replace_sections(text, {"codegen": cg})


def yaml_number(v: float) -> int | float:
    """A design value as the spec writes it: six significant digits, a whole number as an integer
    (``r2: 2``, not ``2.0``)."""
    x = float(f"{v:.6g}")
    return int(x) if x.is_integer() and abs(x) < 2.0 ** 53 else x


def design_block(text: str, design: dict) -> dict:
    """The YAML design section for a full design (per-step lists collapsed when all equal)."""
    raw = dict(yaml_source.load("<spec>", text).data.get("design") or {})
    out: dict = {}
    for k in ("lambda1", "lambda2", "sigma", "gamma", "a", "epsilon", "delta", "r2", "g_lower", "theta0"):
        v = design[k]
        if k in PER_STEP:
            v = [yaml_number(x) for x in v]
            out[k] = v[0] if len(set(v)) == 1 else v
        else:
            out[k] = yaml_number(v)
    if "fuzzy" in raw:
        out["fuzzy"] = raw["fuzzy"]
    return out


# expectations about the source design's performance, which the tuned design was not judged by
_DESIGN_EXPECTATIONS = ("min_margin", "error_max", "error_rms", "settling_time", "within_bound_T", "max_abs_u")


def retarget_expectations(text: str) -> str:
    """Drop the source design's performance expectations from ``simulation.expect`` (the tuned design
    is judged by robust over the deployment set instead); keep outcome, violations and viability."""
    data = yaml_source.load("<spec>", text).data
    sim = data.get("simulation")
    if not isinstance(sim, dict) or not isinstance(sim.get("expect"), dict):
        return text
    expect = {k: v for k, v in sim["expect"].items() if k not in _DESIGN_EXPECTATIONS}
    if expect == sim["expect"]:
        return text
    return replace_sections(text, {"simulation": {**sim, "expect": expect}})


def _validate(args, runner: Runner, result: SearchResult, seed: int, cases: int, horizon: float,
              top: int = 8) -> list[Trial]:
    """The best feasible designs of the search, in score order, on fresh cases until one has no
    violating case (at most ``top``): a design that only fits the search cases is not written."""
    picks = [t for t in sorted(result.trials, key=lambda t: t.score) if t.feasible][:top]
    out = []
    for t in picks:
        out.append(evaluate(runner, seed, list(range(cases)), t.design, args.limits, t.number, t.values, horizon,
                            "validate"))
        if out[-1].feasible:
            break
    return sorted(out, key=lambda t: t.score)


def joint_margin(runner: Runner, seed: int, cases: int, design: dict, resolution: float = 0.05,
                 top: float = 8.0) -> dict:
    """The joint margin of a design on ``cases`` cases (robust --margins' search, joint kind only)."""
    from hons_codegen.robust.command import level
    from hons_codegen.robust.margins import search_factor

    idx = list(range(cases))
    return search_factor("joint", lambda sc, label: level(runner.run(seed, idx, design=design, label=label,
                                                                    scale=sc), 0.0), 1.0, top, resolution)


def _tune_once(args, text: str, seed: int, cases: int, budget: int, validate: int, quiet: bool,
               measure_margins: bool = True) -> dict:
    raw = for_evaluation(text).encode()
    spec = load_spec_bytes(args.spec, raw)
    space = Space.of(spec)
    horizon = spec.simulation.horizon
    runs = cases * budget * (2 if args.limits.margin > 1 else 1) + 2 * validate
    with Runner(args.spec, raw, workers=args.workers, scheduler=args.scheduler, progress=False, runs=runs,
                plant_fmu=getattr(args, "plant_fmu_path", None)) as runner:
        result = search(space, runner, seed, cases, budget, horizon, progress=not quiet, limits=args.limits)
        checked = _validate(args, runner, result, seed + 1, validate, horizon) if validate else []
        chosen = next((t for t in checked if t.feasible), None) if validate else (
            result.best if result.best.feasible else None)
        margins = {}
        if measure_margins and args.limits.margin > 1 and margin_kinds(spec):
            for t in ([chosen] if chosen else []) + [t for t in result.front() if t is not chosen][:7]:
                margins[t.number] = joint_margin(runner, seed, cases, t.design)
        workers = runner.parallelism
    return {"spec": spec, "space": space, "result": result, "validated": checked, "chosen": chosen,
            "workers": workers, "joint_margins": margins}


def margin_kinds(spec) -> bool:
    """Whether the deployment set has an amplitude to scale (noise, ranges, x(0) box, disturbance)."""
    from hons_codegen.robust.margins import present

    return present(spec.deployment)["joint"]


def _check_paths(args: argparse.Namespace) -> None:
    """-o, --json, --plots and --scheduler usable before the search starts; -o never the source
    spec unless --in-place."""
    from hons_codegen.arg_checks import check_output_dir, check_output_file, check_scheduler, same_file

    check_output_file(args.spec, "-o", args.output, allow_stdout=False)
    if same_file(args.output, args.spec) and not getattr(args, "in_place", False):
        raise _bad(args, "-o", f"{args.output} is the source spec; tune writes a new spec, so give another "
                   "file (or --in-place to replace the source)")
    check_output_file(args.spec, "--json", args.json)
    check_output_dir(args.spec, "--plots", args.plots)
    check_scheduler(args.spec, args.scheduler)
    for stale in temp_names(args.output):  # what a killed run left
        stale.unlink(missing_ok=True)


def run(args: argparse.Namespace) -> int:
    raw, spec = read_spec(args.spec)
    _positive(args, "--dt", args.dt)
    _positive(args, "--u-max", args.u_max)
    for opt, v, lo in (("--cases", args.cases, 1), ("--budget", args.budget, 1), ("--validate", args.validate, 0)):
        if v is not None and not lo <= v <= 100_000:
            raise _bad(args, opt, f"expected {lo} to 100000, got {v}")
    if args.max_saturation is None:
        args.max_saturation = MAX_SATURATION
    if not 0 <= args.max_saturation <= 1:
        raise _bad(args, "--max-saturation", f"expected a fraction in [0, 1], got {args.max_saturation}")
    min_margin = MIN_MARGIN if getattr(args, "min_margin", None) is None else args.min_margin
    if not (math.isfinite(min_margin) and min_margin >= 0):
        raise _bad(args, "--min-margin", f"expected a distance >= 0, got {min_margin}")
    margin = MARGIN if getattr(args, "margin", None) is None else args.margin
    if not (math.isfinite(margin) and 0 < margin <= 8):
        raise _bad(args, "--margin", f"expected a factor in (0, 8] (1: the stated set only), got {margin}")
    if margin < 1:
        raise _bad(args, "--margin", f"a margin below 1 would judge a smaller set than the stated one, got {margin}")
    if args.workers is not None and not 0 <= args.workers <= 256:
        raise _bad(args, "--workers", f"expected 0 to 256 workers, got {args.workers}")
    _check_paths(args)
    # the costlier checks after the cheap ones (paths, scheduler): g_n over the widened ranges, the FMU
    g_floor = math.inf
    if margin > 1 and spec.deployment.uncertainty:  # type: ignore[union-attr]
        from hons_codegen.numeric.search import g_n_minimum
        from hons_codegen.simulate.cases import widened

        g_floor = g_n_minimum(spec, widened(spec.deployment, margin), 20230328)[0]
        if not g_floor > 0:
            raise _bad(args, "--margin", f"over the uncertainty range widened {margin:g}x, g_n reaches "
                       f"{g_floor:.4g} <= 0: Assumption 1 fails for every design (take a smaller margin)")
        if "g_lower" not in Space.of(spec).ranges and float(spec.g_lower) > g_floor:
            raise _bad(args, "--margin", f"g_lower = {float(spec.g_lower):g} is above the least g_n found over the "
                       f"uncertainty range widened {margin:g}x ({g_floor:.4g}): Assumption 1 would not hold for any "
                       "design; lower design.g_lower, search it (deployment.tune.search.g_lower) or take a smaller "
                       "--margin")
    args.limits = Limits(args.max_saturation, min_margin, margin, g_floor)
    from hons_codegen.robust.command import check_plant_fmu

    args.plant_fmu_path = check_plant_fmu(args, spec)
    sweep = []
    if args.dt_sweep:
        try:
            sweep = [float(v) for v in args.dt_sweep.split(",") if v.strip()]
        except ValueError:
            raise _bad(args, "--dt-sweep",
                       f"expected sample periods separated by commas, got {args.dt_sweep!r}") from None
        for v in sweep:
            _positive(args, "--dt-sweep", v)
    quiet = args.quiet or args.json == "-"
    seed = args.seed if args.seed is not None else spec.deployment.seed  # type: ignore[union-attr]
    cases = args.cases or 50
    budget = args.budget or 100
    validate = args.validate if args.validate is not None else max(4 * cases, 200)
    text = with_deployment(raw.decode(), dt=args.dt, u_max=args.u_max)
    source = spec
    if text != raw.decode():  # the overrides must leave a valid spec (exit 2 otherwise); none: loaded above
        source = load_spec_bytes(args.spec, text.encode())
    from hons_codegen.verify.reuse import Early

    early = Early(source)  # the checks no design change touches, on the other core while the search runs
    started = time.perf_counter()
    run1 = _tune_once(args, text, seed, cases, budget, validate, quiet)
    chosen: Trial | None = run1["chosen"]
    reached = run1["joint_margins"].get(chosen.number) if chosen is not None else None
    command = "hons-codegen " + " ".join(shlex.quote(a) for a in (getattr(args, "argv", None) or ["tune", args.spec]))
    doc: dict = {"spec": args.spec, "name": spec.name, "seed": seed, "cases": cases, "budget": budget,
                 "u_max": run1["spec"].deployment.u_max,
                 "max_saturation": args.max_saturation, "min_margin": min_margin,
                 "margin": margin, "g_floor_widened": args.limits.g_floor if math.isfinite(args.limits.g_floor)
                 else None,
                 "joint_margins": {str(k): {kk: v[kk] for kk in ("factor", "first_failing", "resolution", "cases",
                                                                 "verdict")}
                                   for k, v in run1["joint_margins"].items()},
                 "validate_cases": validate, "workers": run1["workers"], "searched": run1["space"].ranges,
                 "fixed": run1["space"].fixed, "trials": [t.as_dict() for t in run1["result"].trials],
                 "front": [t.as_dict() for t in run1["result"].front()],
                 "best_searched": run1["result"].best.as_dict(),
                 "validated": [t.as_dict() for t in run1["validated"]],
                 "chosen": chosen.as_dict() if chosen else None,
                 "settling": {"before": settling_times(spec), "after": None}}
    verify_rc = None
    if chosen is not None:
        dep = run1["spec"].deployment
        header = [f"Tuned by hons-codegen {__version__}: {command}",
                  f"seed {seed}; searched on {cases} cases x {budget} trials; checked on {validate} fresh cases "
                  f"(seed {seed + 1}): {chosen.violating} violating, worst max|y - y_d| {chosen.error_max:.4g} "
                  f"(t >= {dep.error_after:g}), max|u| {chosen.max_abs_u:.4g}, saturated "
                  f"{percent(chosen.saturated_fraction)} of the time at dt = {dep.dt:g} s",
                  (f"margin: no violating case of the {validate or cases} with noise, uncertainty, x(0) box and "
                   f"disturbance all {margin:g}x; joint margin on the {cases} search cases "
                   + (f"{reached['factor']:.3g}x ({reached['verdict']})" if reached else "not measured")
                   if margin > 1 else "margin: none asked (--margin 1)"),
                  "Only the design section, the source design's performance expectations (dropped from",
                  "simulation.expect) and, for --dt/--u-max, the deployment differ from the source spec."]
        design = {"design": design_block(text, chosen.design)}
        after = settling_times(load_spec_bytes(args.output, retarget_expectations(
            replace_sections(text, design, header)).encode()))  # valid as written; a comment line more below
        before = doc["settling"]["before"]
        header.insert(3, f"fixed-time bound T (76): {fmt(after['T_paper_76'])} s (source design "
                         f"{fmt(before['T_paper_76'])} s); least bound {fmt(after['T_least_aldana_lopez_2019'])} s "
                         f"(source {fmt(before['T_least_aldana_lopez_2019'])} s)")
        tuned = retarget_expectations(replace_sections(text, design, header))
        write_report(args.spec, "-o", args.output, tuned)
        doc["written"] = str(args.output)
        verified = _verify(str(args.output), quiet, early)
        verify_rc, doc["verify_not_passed"] = verified.exit_code, not_passed(verified)
        doc["verify_reused"] = {"checks": early.taken, "from": "the source spec's run of them, started with the "
                                "search, taken because their inputs (states, bounds, reference, mapping constants, "
                                "the derived xi_i, mu_i, alpha_0, mapping forms, samples, seed) are equal"}
        doc["settling"]["after"] = {k: verified.fixed_time[k] for k in doc["settling"]["before"]}
    doc["verify_exit"] = verify_rc
    if sweep:
        doc["dt_sweep"] = []
        for dt in sweep:
            r = _tune_once(args, with_deployment(text, dt=dt), seed, cases, budget, 0, quiet, measure_margins=False)
            best = r["result"].best
            doc["dt_sweep"].append({"dt": dt, "feasible": best.feasible,
                                    "error_max": best.error_max if best.feasible else None,
                                    "max_abs_u": best.max_abs_u if best.feasible else None})
    doc["wall_s"] = time.perf_counter() - started
    if args.plots:
        from hons_codegen.tune.plots import write_tune_plots

        doc["plots"] = [str(p) for p in write_tune_plots(doc, args.plots)]
    if not Report(doc).emit(args.json, args.spec):
        print_summary(doc)
    return 0 if chosen is not None and verify_rc == 0 else 1


def _verify(path: str, quiet: bool, early=None):
    """verify on the written spec, in process: verify's result object (``verify.runner.Report``);
    ``early`` (``verify.reuse.Early``): the design-independent checks run on the source spec, taken
    where the written spec gives them the same inputs."""
    from hons_codegen.verify.runner import summary_line, verify_spec

    rep = verify_spec(path, early=early)
    if not quiet:
        print("verify on the tuned spec:\n  " + "\n  ".join(not_passed(rep) + [summary_line(rep)]), file=sys.stderr)
    return rep
