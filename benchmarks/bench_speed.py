"""Cost of one law evaluation: the generated C against its two peers, built and timed in one run.

Peers: CasADi's own C code generation of the same derivation (``numeric.casadi_bridge``: u,
theta_dot and the in-set flag as one SX function), and, for Example 1, the law written by hand
(``benchmarks/hand_example1.c``). Each sits in its own translation unit (no inlining across),
all are compiled with gcc -O2 and called through the same wrapper signature on the same
precomputed inputs, in short interleaved rounds. Times are the fastest round (on a shared machine
other load only adds time); a ratio is the median over rounds of the two times of the same round,
which were measured within a fraction of a second of each other. Before timing, the
peers must agree with the generated controller (relative 1e-9) at every input, and every call
must succeed (no error path is timed).

The generated Python controller of Example 1 is timed the same way: one scalar ``evaluate`` call
(and, as its floor, the law alone: ``_law`` on plain floats), one ``control`` call (u alone, no
record; its body ``_law_u`` alone as its floor), and ``evaluate_batch`` over the same 4096 points,
per point: the median of five calls in a row, the steady state the scalar loop's 4096 calls are in
(the first call after that loop, its arrays pushed out of the caches, is printed too); the batch is
first checked against the scalar calls (the same codes,
values to 1e-12). The Python figures are the thread's CPU time (``time.thread_time``), which
time slices given to other processes on a shared machine do not add to (caches shared with them
still can); the machine's load (``os.getloadavg()``) is printed before and after.

Run: .venv/bin/python benchmarks/bench_speed.py [--calls N] [--rounds R] [--specs LIST] [--python-rounds R]
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hons_codegen.codegen.emit import generate  # noqa: E402
from hons_codegen.derive.load import load_spec  # noqa: E402
from hons_codegen.numeric.cbuild import build, find_cc  # noqa: E402

FLAGS = ("-std=c99", "-O2")
SPECS = {"example1": ROOT / "examples" / "example1.yaml", "synth10": ROOT / "benchmarks" / "synthetic_n10.yaml",
         "synth20": ROOT / "benchmarks" / "synthetic_n20.yaml"}
HAND = {"example1": ROOT / "benchmarks" / "hand_example1.c"}

DRIVER = r"""
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "NAME_controller.h"
#include "casadi_law.h"

#define N NAME_N
#define K 4096
typedef int (*law_fn)(const double th[N], double t, const double x[N], double *u, double td[N]);

static double T[K], X[K][N], TH[K][N];

static int gen(const double th[N], double t, const double x[N], double *u, double td[N])
{
    NAME_state s;
    int i;
    NAME_init(&s);
    for (i = 0; i < N; ++i) s.theta[i] = th[i];
    return NAME_control(&s, t, x, u, td);
}

static casadi_int iw[1024];
static double *w;

static int cas(const double th[N], double t, const double x[N], double *u, double td[N])
{
    const double *arg[3];
    double *res[3], inside;
    arg[0] = &t; arg[1] = x; arg[2] = th;
    res[0] = u; res[1] = td; res[2] = &inside;
    law_ut(arg, res, iw, w, 0);
    return inside > 0.5 ? 0 : 3;
}
HAND_DECL

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

int main(int argc, char **argv)
{
    const long calls = argc > 1 ? atol(argv[1]) : 1000000;
    const int rounds = argc > 2 ? atoi(argv[2]) : 7;
    law_fn f[3] = {gen, cas, HAND_FN};
    const int nf = HAND_FN ? 3 : 2;
    double ns[3][256], worst = 0.0;
    volatile double sink = 0.0;
    casadi_int sz_arg, sz_res, sz_iw, sz_w;
    long k, fails = 0;
    int i, r, j;
    law_ut_work(&sz_arg, &sz_res, &sz_iw, &sz_w);
    if (sz_iw > 1024 || rounds > 256) return 2;
    w = (double *)malloc(sizeof(double) * (size_t)(sz_w + 1));
    for (k = 0; k < K; ++k) {
        T[k] = 10.0 * (double)(k * 487 % K) / (double)K;
        for (i = 0; i < N; ++i) {
            X[k][i] = 0.05 * sin(0.37 * (double)k + i);
            TH[k][i] = 1.0 + 0.5 * sin(0.11 * (double)k + 2 * i);
        }
        X[k][0] = 0.5 * sin(T[k]) + 0.02 * sin(0.013 * (double)k);
    }
    for (k = 0; k < K; ++k) { /* every peer agrees with the generated law, and no call fails */
        double u0, td0[N];
        fails += gen(TH[k], T[k], X[k], &u0, td0) != 0;
        for (j = 1; j < nf; ++j) {
            double u1, td1[N];
            fails += f[j](TH[k], T[k], X[k], &u1, td1) != 0;
            worst = fmax(worst, fabs(u1 - u0) / fmax(1e-300, fabs(u0)));
            for (i = 0; i < N; ++i) worst = fmax(worst, fabs(td1[i] - td0[i]) / fmax(1.0, fabs(td0[i])));
        }
    }
    for (r = 0; r < rounds; ++r) {
        for (j = 0; j < nf; ++j) {
            const int m = (j + r) % nf;
            double u, td[N];
            const double a = now();
            for (k = 0; k < calls; ++k) {
                const long q = k & (K - 1);
                f[m](TH[q], T[q], X[q], &u, td);
                sink += u;
            }
            ns[m][r] = (now() - a) / (double)calls;
        }
    }
    printf("%ld %.3g", fails, worst);
    for (j = 0; j < nf; ++j) {
        for (r = 0; r < rounds; ++r) printf(" %.2f", ns[j][r]);
        printf(" |");
    }
    printf("\n");
    return sink == 12345.0;
}
"""


def casadi_source(spec, out: Path) -> None:
    """CasADi's C of law_ut(t, x, theta) -> (u, theta_dot, inside), from the derivation."""
    import casadi as ca

    from hons_codegen.derive.derivation import derive
    from hons_codegen.numeric.casadi_bridge import law_expressions

    d = derive(spec)
    t, x, th = ca.SX.sym("t"), ca.SX.sym("x", spec.n), ca.SX.sym("theta", spec.n)
    ex = law_expressions(d, t, x, th)
    f = ca.Function("law_ut", [t, x, th], [ex["u"], ex["theta_dot"], ex["inside"]])
    cg = ca.CodeGenerator("casadi_law.c", {"with_header": True})
    cg.add(f)
    cg.generate(str(out) + "/")


def run(name: str, calls: int, rounds: int, cc: str) -> dict[str, float]:
    spec = load_spec(SPECS[name])
    with tempfile.TemporaryDirectory(prefix="bench-speed-") as tmp:
        d = Path(tmp)
        generate(spec, d / "gen")
        casadi_source(spec, d)
        hand = HAND.get(name)
        decl = "int hand_control(const double th[N], double t, const double x[N], double *u, double td[N]);"
        src = (DRIVER.replace("NAME_N", f"{name.upper()}_N").replace("NAME", name)
               .replace("HAND_DECL", decl if hand else "").replace("HAND_FN", "hand_control" if hand else "0"))
        (d / "driver.c").write_text(src)
        objs = []
        for k, c in enumerate([d / "driver.c", d / "gen" / f"{name}_controller.c", d / "casadi_law.c"]
                              + ([hand] if hand else [])):
            objs.append(build(cc, c, d / f"o{k}.o", kind="object", flags=(*FLAGS, "-I", str(d), "-I",
                                                                            str(d / "gen"))).path)
        exe = build(cc, objs, d / "bench", kind="executable", flags=FLAGS).path
        out = subprocess.run([str(exe), str(calls), str(rounds)], capture_output=True, text=True, check=True).stdout
    head, *cols = out.strip().split("|")
    fails, worst = head.split()[:2]
    if int(fails):
        raise SystemExit(f"{name}: {fails} calls failed: the benchmark would time an error path")
    if float(worst) > 1e-9:
        raise SystemExit(f"{name}: a peer differs from the generated law by {worst} (relative)")
    first = head.split()[2:]
    series = [first] + [c.split() for c in cols if c.strip()]
    labels = ["generated", "CasADi"] + (["hand-written"] if hand else [])
    return {lab: [float(v) for v in s] for lab, s in zip(labels, series, strict=False)}


def _load() -> str:
    return "load average " + " ".join(f"{v:.2f}" for v in os.getloadavg())


def python_figures(rounds: int, points: int = 4096) -> dict[str, list[float]]:
    """Per-round CPU times (µs) of evaluate, its law alone, control, its body alone and the batch per
    point, Example 1."""
    import math

    import numpy as np

    with tempfile.TemporaryDirectory(prefix="bench-speed-py-") as tmp:
        generate(load_spec(SPECS["example1"]), tmp)
        ms = importlib.util.spec_from_file_location("bench_example1_py", f"{tmp}/example1_controller.py")
        mod = importlib.util.module_from_spec(ms)
        ms.loader.exec_module(mod)  # type: ignore[union-attr]
    rng = np.random.default_rng(20261217)
    t = rng.uniform(0.0, 10.0, points)
    x = np.column_stack([0.5 * np.sin(t) + rng.uniform(-0.2, 0.2, points), rng.uniform(-0.5, 0.5, points)])
    th = rng.uniform(0.5, 5.0, (points, 2))
    pts = [(list(map(float, th[k])), float(t[k]), list(map(float, x[k]))) for k in range(points)]
    batch = mod.evaluate_batch(th, t, x)
    for k, (a, b, c) in enumerate(pts):  # the batch is the scalar call, point by point
        sig = mod.evaluate(a, b, c)
        if sig.code != batch.code[k] or not math.isclose(sig.u, batch.u[k], rel_tol=1e-12, abs_tol=1e-300):
            raise SystemExit(f"evaluate_batch differs from evaluate at point {k}")
        if sig.code == 0 and mod.control(a, b, c) != sig.u:
            raise SystemExit(f"control differs from evaluate at point {k}")
    if not (batch.code == 0).any():
        raise SystemExit("no point is inside the constraint set: the benchmark would time the error path")
    out: dict[str, list[float]] = {"scalar": [], "law": [], "control": [], "law_u": [], "batch": [],
                                   "batch_warm": []}
    good = [p for k, p in enumerate(pts) if batch.code[k] == 0]  # control raises elsewhere
    good_law = [(b, tuple(c), tuple(a)) for a, b, c in good]
    law_args = [(b, tuple(c), tuple(a)) for a, b, c in pts]
    clock = time.thread_time  # CPU time of this thread: not the slices other processes get
    for _ in range(rounds):
        t0 = clock()
        for a, b, c in pts:
            mod.evaluate(a, b, c)
        t1 = clock()
        for b, c, a in law_args:
            mod._law(mod._unset(mod.Signals), b, c, a)  # the record evaluate passes: no fields yet
        t2 = clock()
        mod.evaluate_batch(th, t, x)
        t3 = clock()
        out["batch"].append((t3 - t2) / points * 1e6)
        warm = []  # the same call repeated: the steady state, as the scalar loop's 4096 calls are
        for _ in range(5):
            w0 = clock()
            mod.evaluate_batch(th, t, x)
            warm.append(clock() - w0)
        out["batch_warm"].append(statistics.median(warm) / points * 1e6)
        t3 = clock()
        for a, b, c in good:
            mod.control(a, b, c)
        t4 = clock()
        for b, c, a in good_law:
            mod._law_u(b, c, a)
        t5 = clock()
        out["scalar"].append((t1 - t0) / points * 1e6)
        out["law"].append((t2 - t1) / points * 1e6)
        out["control"].append((t4 - t3) / len(good) * 1e6)
        out["law_u"].append((t5 - t4) / len(good) * 1e6)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--calls", type=int, default=200_000, help="calls per round and implementation")
    ap.add_argument("--rounds", type=int, default=31)
    ap.add_argument("--specs", default="example1,synth10,synth20")
    ap.add_argument("--python-rounds", type=int, default=15, help="rounds of the Python controller (0: skip)")
    args = ap.parse_args()
    print(f"before: {_load()} ({os.cpu_count()} cores)")
    if args.python_rounds:
        py = python_figures(args.python_rounds)
        per = statistics.median(s / b for s, b in zip(py["scalar"], py["batch_warm"], strict=True))
        cold = statistics.median(s / b for s, b in zip(py["scalar"], py["batch"], strict=True))
        print(f"python example1: evaluate {min(py['scalar']):.2f} us/call (law alone {min(py['law']):.2f} us), "
              f"evaluate_batch {min(py['batch_warm']):.3f} us/point on 4096 points   scalar/batch = {per:.1f}x "
              f"(the batch's first call after the scalar loop, its arrays out of the caches: "
              f"{min(py['batch']):.3f} us/point, {cold:.1f}x)")
        ratio = statistics.median(c / s for c, s in zip(py["control"], py["scalar"], strict=True))
        print(f"python example1: control {min(py['control']):.2f} us/call (_law_u alone {min(py['law_u']):.2f} us)"
              f"   control/evaluate = {ratio:.2f}x")
    cc = find_cc() or "cc"
    for name in filter(None, args.specs.split(",")):
        ns = run(name, args.calls, args.rounds, cc)
        parts = [f"{lab} {min(v):.0f} ns" for lab, v in ns.items()]
        ratios = [f"generated/{lab} = {statistics.median(g / p for g, p in zip(ns['generated'], v, strict=True)):.2f}x"
                  for lab, v in ns.items() if lab != "generated"]
        print(f"{name:9s} gcc {' '.join(FLAGS)}: " + ", ".join(parts) + "   " + ", ".join(ratios))
    print(f"after: {_load()}")


if __name__ == "__main__":
    main()
