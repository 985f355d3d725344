"""Benchmarks of `hons-codegen robust` and `tune`: closed-loop runs per second, Dask scaling.

Run: .venv/bin/python benchmarks/bench_robust.py [--tune]   (prints figures; asserts nothing)

  1. Closed-loop runs per second on one core (wall, and CPU time of the thread: what one core
     gives when other work shares the machine): Example 1 tuned for 1 kHz
     (examples/tuned/example1.yaml), 20 s at dt = 1 ms through the generated C, each run a drawn
     case (x(0), actuator gain, noise), measured as robust measures it: the integrator robust
     chooses (fixed RK4 after its calibration) against the adaptive DOPRI5 with the table written
     and measured in Python (how every run was made before), interleaved, as a ratio; and how far
     the two are apart on the same cases (aim: >= 100 runs/s, within the 1e-6 tolerance).
  2. Dask: 1000 cases on a LocalCluster of 1 worker and of 2 workers (aim >= 1.8x), and the
     serial in-process run both must equal.
  3. With --tune (or --tune-only): `tune --budget 1` and `--budget 101`, 20 cases, on Example 1
     (examples/deploy/example1.yaml), serial, no fresh-case validation, --margin 1: the search's
     trials/s from their difference (aim >= 5), the fixed cost as the first less one trial (aim <= 5 s).
The machine is shared: figures are medians, and peers are measured in the same run.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hons_codegen.derive.load import load_spec  # noqa: E402
from hons_codegen.robust.runner import Runner  # noqa: E402
from hons_codegen.simulate.evaluate import Evaluator  # noqa: E402

TUNED = ROOT / "examples" / "tuned" / "example1.yaml"
DEPLOY = ROOT / "examples" / "deploy" / "example1.yaml"


def runs_per_second(count: int = 60) -> dict:
    from hons_codegen.simulate.cases import draw_case
    from hons_codegen.simulate.evaluate import from_measures, measure

    spec = load_spec(TUNED)
    ev = Evaluator(spec)
    how = ev.choice(1)
    nominal = {k: float(v) for k, v in spec.plant_params.items()}
    ev.run_index(0, 1)  # warm up
    fast, fast_cpu, old, diff = [], [], [], 0.0
    for k in range(count):
        t0, c0 = time.perf_counter(), time.thread_time()
        a = ev.run_index(k, 1)
        fast.append(time.perf_counter() - t0)
        fast_cpu.append(time.thread_time() - c0)
        t0 = time.perf_counter()
        case = draw_case(ev.dep, nominal, 1, k)
        tr = ev.trajectory(case, 1, rows=True, method="dopri5")
        b = measure(spec, tr, ev.dep.error_after, ev.dep.u_max, ev.grid)
        old.append(time.perf_counter() - t0)
        assert from_measures(tr, ev.dep.u_max)["violated"] == b["violated"]
        diff = max(diff, abs(a.error_max - b["error_max"]), abs(a.margin - b["margin"]),
                   abs(a.max_abs_u - b["max_abs_u"]) / max(1.0, b["max_abs_u"]))
        if a.violated != b["violated"]:
            diff = float("inf")
    ev.close()
    return {"fast": 1.0 / statistics.median(fast), "fast_cpu": 1.0 / statistics.median(fast_cpu),
            "old": 1.0 / statistics.median(old),
            "ratio": statistics.median(o / f for o, f in zip(old, fast, strict=True)), "diff": diff, "how": how}


def dask_scaling(cases: int = 1000) -> dict:
    raw = TUNED.read_bytes()
    out = {}
    reference = None
    for workers in (0, 1, 2):
        with Runner(str(TUNED), raw, workers=workers, progress=False) as runner:
            if workers:
                runner.run(7, list(range(4)))  # start-up: workers build the C once
            t0 = time.perf_counter()
            res = runner.run(1, list(range(cases)))
            out[workers] = time.perf_counter() - t0
        figures = [(r.index, r.error_max, r.margin) for r in res]
        reference = reference or figures
        out[f"equal_{workers}"] = figures == reference
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--tune", action="store_true", help="also time tune --budget 1 and 101 --cases 20 (a minute)")
    ap.add_argument("--tune-only", action="store_true", help="only the tune figures (3.)")
    ap.add_argument("--cases", type=int, default=1000, help="cases of the Dask comparison")
    args = ap.parse_args()
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    if args.tune_only:
        tune_figures()
        return
    r = runs_per_second()
    print("1. closed-loop runs on one core (Example 1 tuned, 20 s at 1 ms, generated C): "
          f"{r['fast']:.1f} runs/s "
          f"(CPU time {r['fast_cpu']:.1f} runs/s; {r['how']['method']} x{r['how']['substeps']}, measured in C); "
          "adaptive DOPRI5 with the table measured "
          f"in Python {r['old']:.1f} runs/s; same-run ratio {r['ratio']:.2f}x; largest difference of error, "
          f"margin, max|u| between the two on the same 60 cases {r['diff']:.2g}")
    d = dask_scaling(args.cases)
    print(f"2. {args.cases} cases: serial in process {d[0]:.2f} s; LocalCluster 1 worker {d[1]:.2f} s, "
          f"2 workers {d[2]:.2f} s: 2 vs 1 workers {d[1] / d[2]:.2f}x; results equal to serial: "
          f"{d['equal_1'] and d['equal_2']}")
    if args.tune:
        tune_figures()


def _tune(budget: int) -> tuple[float, float, float | None, int, str]:
    """One `tune --budget N --cases 20` process: wall, CPU (with what it forks), tune's own wall_s, exit."""
    import json
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        out, rep = Path(tmp) / "tuned.yaml", Path(tmp) / "tune.json"
        t0, c0 = time.perf_counter(), resource.getrusage(resource.RUSAGE_CHILDREN)
        proc = subprocess.run([sys.executable, "-m", "hons_codegen", "tune", str(DEPLOY), "-o", str(out),
                               "--budget", str(budget), "--cases", "20", "--validate", "0", "--workers", "0",
                               "--quiet", "--margin", "1", "--json", str(rep)], capture_output=True, text=True)
        wall = time.perf_counter() - t0
        c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        doc = json.loads(rep.read_text()) if rep.exists() else {}
    reused = len((doc.get("verify_reused") or {}).get("checks") or [])
    return wall, (c1.ru_utime - c0.ru_utime) + (c1.ru_stime - c0.ru_stime), doc.get("wall_s"), proc.returncode, \
        f"{reused} checks of the closing verify taken from the source spec's early run"


def tune_figures() -> None:
    """3. tune at --budget 1 and --budget 101 (20 cases, serial, no validation, --margin 1): the search's
    trials/s from the difference of the two (100 trials), the fixed cost as the budget-1 run less one trial."""
    one, many = _tune(1), _tune(101)
    per_wall, per_cpu = (many[0] - one[0]) / 100, (many[1] - one[1]) / 100
    print(f"3. tune --cases 20 (Example 1, serial, verify included): --budget 1 {one[0]:.2f} s wall "
          f"({one[1]:.2f} s CPU), --budget 101 {many[0]:.2f} s wall ({many[1]:.2f} s CPU), exit {one[3]}/{many[3]}; "
          f"{one[4]}")
    print(f"   the search: {1 / per_wall:.2f} trials/s wall ({1 / per_cpu:.2f} trials/s of CPU time; target >= 5); "
          f"the fixed cost: {one[0] - per_wall:.2f} s wall ({one[1] - per_cpu:.2f} s CPU; target <= 5 s)")
    print(f"   load average {os.getloadavg()[0]:.2f} after")

if __name__ == "__main__":
    main()
