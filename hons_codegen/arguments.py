"""The command line's grammar: every command's arguments, their defaults and their checks.

Below both ``cli`` (which runs a parsed command) and ``api`` (which forms a call's options with the
same parser, so a default changed here is the API's default too); it imports nothing of the stages.
"""

from __future__ import annotations

import argparse
import sys

from hons_codegen import __version__

EXIT_BAD_INPUT = 2
DESCRIPTION = """Command line: hons-codegen generate|verify|simulate|robust|tune|mappings|compare|fmu.

Exit 0 ok, 1 a check failed, 2 bad input. The same calls from Python: hons_codegen.load (docs/api.md).
"""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # type: ignore[override]
        self.print_usage(sys.stderr)
        print(f"hons-codegen: error: {message}", file=sys.stderr)
        raise SystemExit(EXIT_BAD_INPUT)


def _codegen_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--real", choices=["double", "float"], help="override the spec's codegen.real "
                   "(e.g. float for a single-precision FPU)")
    p.add_argument("--caller-signals", metavar="LIST", help="'reference' and/or state names, comma separated: "
                   "y_d and its derivatives, and those states' L_i, H_i, come from the caller (NAME_inputs) "
                   "instead of the spec's expressions of t")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="hons-codegen", description=DESCRIPTION)
    parser.add_argument("--version", action="version", version=f"hons-codegen {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    gen = sub.add_parser("generate", help="write the C and Python controllers for SPEC into DIR (atomically)")
    _spec(gen)
    gen.add_argument("-o", "--output", metavar="DIR", required=True, help="output folder (made if missing; "
                     "replaced atomically, other files kept)")
    _codegen_options(gen)
    gen.add_argument("--check", action="store_true", help="write nothing; exit 0 when DIR holds exactly what "
                     "SPEC generates, 1 naming each file that differs (drift check for CI)")
    gen.add_argument("-v", "--verbose", action="store_true", help="with --check: a unified diff of each file")
    gen.add_argument("--templates", metavar="DIR", help="a folder laid out like templates/ (c/, python/): each "
                     "file replaces the built-in template of the same path; {%% include \"hons/FILE\" %%} pulls in the "
                     "built-in one (docs/templates.md)")
    ver = sub.add_parser("verify", help="run every check the controller's guarantees rest on")
    _spec(ver)
    ver.add_argument("--json", metavar="FILE", help="write the report as JSON ('-': stdout, nothing else printed)")
    ver.add_argument("--junit", metavar="FILE", help="write the report as JUnit XML")
    ver.add_argument("--strict", action="store_true", help="a result that holds only on a stated set fails")
    ver.add_argument("--caller-signals", metavar="LIST", help="verify the controller generated with "
                     "--caller-signals LIST: what the caller must guarantee instead of the checks over time")
    ver.add_argument("--budget", type=_seconds, metavar="S", help="wall-clock seconds per check (default 120); "
                     "a check over it is 'not run: budget exceeded' and verify exits 1")
    ver.add_argument("--quiet", action="store_true", help="no progress line on stderr")
    ver.add_argument("-v", "--verbose", action="store_true", help="print every result in full (long ones are "
                     "cut to the terminal's width otherwise)")
    sim = sub.add_parser("simulate", help="simulate the closed loop on the spec's nominal plant")
    _spec(sim)
    sim.add_argument("--mode", choices=["continuous", "sampled"], default="continuous",
                     help="continuous-time loop (default) or the sampled-data loop of the generated C (zero-order "
                     "hold at --dt)")
    sim.add_argument("--dt", type=float, metavar="S", help="sample period of the sampled-data loop")
    sim.add_argument("--json", metavar="FILE", help="write the report as JSON ('-': stdout, nothing else printed)")
    sim.add_argument("--plots", metavar="DIR", help="write PNG plots into DIR")
    sim.add_argument("--find-max-dt", action="store_true", help="search the largest passing sample period")
    sim.add_argument("--engine", choices=["casadi", "c"], help="continuous time: CasADi CVODES (default) or the "
                     "generated C simulation")
    sim.add_argument("--horizon", type=float, metavar="T", help="simulate [0, T] instead of the spec's horizon")
    sim.add_argument("--csv", metavar="FILE", help="write the trajectory as CSV")
    sim.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    sim.add_argument("--case", type=int, metavar="K", help="replay Monte Carlo case K of the deployment set "
                     "(sampled loop at deployment.dt, as robust runs it)")
    sim.add_argument("--seed", type=int, metavar="S", help="the seed of --case (default: deployment.seed)")
    sim.add_argument("--scale", metavar="KIND=F,...", help="with --case: the case of the scaled deployment set "
                     "(as robust --scale and --margins run it)")
    sim.add_argument("--plant-fmu", metavar="FILE", dest="plant_fmu", help="run the sampled loop with this FMI 2.0 "
                     "Co-Simulation FMU in place of the nominal plant (names: deployment.plant_fmu)")
    rob = sub.add_parser("robust", help="Monte Carlo of the sampled loop over the spec's deployment set")
    _spec(rob)
    rob.add_argument("--cases", type=int, metavar="N", help="number of cases (default: deployment.cases)")
    rob.add_argument("--seed", type=int, metavar="S", help="seed of the draws (default: deployment.seed)")
    rob.add_argument("--json", metavar="FILE", help="write the report as JSON ('-': stdout, nothing else printed)")
    rob.add_argument("--plots", metavar="DIR", help="write histograms into DIR")
    rob.add_argument("--quiet", action="store_true", help="no progress bar")
    rob.add_argument("--margins", action="store_true", help="also the largest factor on each perturbation (noise, "
                     "uncertainty, x0_box, disturbance, delay, dt, joint) with no violating case")
    rob.add_argument("--factor-range", metavar="LO,HI", dest="factor_range", help="--margins: the factors searched "
                     "(default 1,8)")
    rob.add_argument("--resolution", type=float, metavar="R", help="--margins: relative resolution (default 0.05)")
    rob.add_argument("--plant-fmu", metavar="FILE", dest="plant_fmu", help="run every case with this FMI 2.0 "
                     "Co-Simulation FMU in place of the nominal plant (names: deployment.plant_fmu)")
    rob.add_argument("--scale", metavar="KIND=F,...", help="run the deployment set scaled, e.g. noise=1.5,delay=2 "
                           "or joint=1.5 (noise, uncertainty, x0_box and disturbance together)")
    _scale_out(rob)
    tun = sub.add_parser("tune", help="search a design for the deployment (worst-case error, no violation), "
                         "write it as a spec and verify it")
    _spec(tun)
    tun.add_argument("-o", "--output", metavar="TUNED.yaml", required=True, help="the tuned spec to write "
                     "(the source's text and comments, the design section replaced)")
    tun.add_argument("--in-place", action="store_true", dest="in_place", help="allow -o to be SPEC itself "
                     "(it is replaced by the tuned spec)")
    tun.add_argument("--dt", type=float, metavar="DT", help="sample period (default: deployment.dt)")
    tun.add_argument("--u-max", type=float, metavar="U", dest="u_max", help="actuator limit "
                     "(default: deployment.u_max)")
    tun.add_argument("--cases", type=int, metavar="N", help="robust cases per trial (default 50)")
    tun.add_argument("--budget", type=int, metavar="B", help="trials (default 100)")
    tun.add_argument("--validate", type=int, metavar="M", help="fresh cases the best designs are re-checked on "
                     "(default max(4N, 200); 0: none)")
    tun.add_argument("--seed", type=int, metavar="S", help="seed of the sampler and "
                     "the cases (default: deployment.seed)")
    tun.add_argument("--max-saturation", type=float, metavar="F", dest="max_saturation",
                     help="largest fraction of a case's samples at the actuator limit a design may have (default 0.05)")
    tun.add_argument("--min-margin", type=float, metavar="D", dest="min_margin",
                     help="worst distance to a bound below which a design is charged (default 0.02)")
    tun.add_argument("--margin", type=float, metavar="M", help="a design must also pass with noise, uncertainty, "
                     "x(0) box and disturbance all M times the stated ones, and g_lower hold over the widened "
                     "ranges (default 1.5; 1: the stated set only)")
    tun.add_argument("--plant-fmu", metavar="FILE", dest="plant_fmu", help="run every trial's cases with this "
                     "FMI 2.0 Co-Simulation FMU in place of the nominal plant (names: deployment.plant_fmu)")
    tun.add_argument("--dt-sweep", metavar="A,B,C", help="also the best error at each of these sample periods")
    tun.add_argument("--json", metavar="FILE", help="write the report as JSON ('-': stdout, nothing else printed)")
    tun.add_argument("--plots", metavar="DIR", help="write the trade-off and dt-sweep plots into DIR")
    tun.add_argument("--quiet", action="store_true", help="no progress bar")
    _scale_out(tun)
    mp = sub.add_parser("mappings", help="which mapping of the library (docs/mappings.md) to use for each of "
                        "SPEC's constrained states, and why")
    _spec(mp)
    mp.add_argument("--json", metavar="FILE", help="write the report as JSON ('-': stdout, nothing else printed)")
    mp.add_argument("--mappings", metavar="A,B", help="only these mappings (default: all)")
    mp.add_argument("--cases", action="store_true", help="also the table of the paper's cases 1-6, unconstrained "
                    "and switching (independent of SPEC; slow)")
    fmu = sub.add_parser("fmu", help="write the controller (or with --plant the nominal plant) as an FMI 2.0 "
                         "Co-Simulation FMU DIR/NAME.fmu")
    _spec(fmu)
    fmu.add_argument("-o", "--output", metavar="DIR", required=True, help="the folder NAME.fmu (or NAME_plant.fmu) "
                     "is written into")
    fmu.add_argument("--plant", action="store_true", help="the spec's nominal plant with its parameters "
                     "(DIR/NAME_plant.fmu) instead of the controller")
    fmu.add_argument("--fmi", choices=["2", "3"], default="2", help="FMI version of the controller FMU (default 2.0)")
    _codegen_options(fmu)
    cmp_ = sub.add_parser("compare", help="the same closed loop with each mapping (inside this paper's law)")
    _spec(cmp_)
    cmp_.add_argument("--mappings", metavar="A,B", help="mappings to compare (default: all)")
    cmp_.add_argument("--engine", choices=["casadi", "c"], default=None, help="CasADi CVODES (default) or "
                      "the generated C simulation")
    cmp_.add_argument("--plant-fmu", metavar="FILE", dest="plant_fmu", help="run each mapping's generated C "
                      "controller in the sampled loop (deployment.dt) with this FMI 2.0 Co-Simulation plant FMU")
    cmp_.add_argument("--json", metavar="FILE", help="write the report as JSON ('-': stdout, nothing else printed)")
    cmp_.add_argument("--plots", metavar="DIR", help="write overlay plots (Figs 2-3 / 5-6 style) into DIR")
    cmp_.add_argument("--force", action="store_true", help="also run the mappings that do not apply to SPEC "
                      "(`mappings` says why); their rows are marked applicable: false")
    cmp_.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    return parser


def _spec(p: argparse.ArgumentParser) -> None:
    p.add_argument("spec", metavar="SPEC", help="the spec file (YAML; README.md, 'The spec file')")


def _seconds(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of seconds, got {text!r}") from None
    if not (v > 0 and v < 1e7):
        raise argparse.ArgumentTypeError(f"expected 0 < seconds < 1e7, got {text}")
    return v


def _scale_out(p: argparse.ArgumentParser) -> None:
    g = p.add_mutually_exclusive_group()
    g.add_argument("--workers", type=int, metavar="K", help="local Dask workers (default: one per core; 0: serial, "
                   "in this process)")
    g.add_argument("--scheduler", metavar="ADDR", help="run on this Dask scheduler (tcp://HOST:PORT); its workers "
                   "need hons-codegen and a C compiler")
