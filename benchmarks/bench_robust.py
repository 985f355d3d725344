"""Benchmarks of `hons-codegen robust` and `tune`: closed-loop runs per second, Dask scaling.

Run: .venv/bin/python benchmarks/bench_robust.py [--tune]   (prints figures; asserts nothing)

  1. Closed-loop runs per second on one core: Example 1 tuned for 1 kHz
     (examples/tuned/example1.yaml), 20 s at dt = 1 ms through the generated C, each run a drawn
     case (x(0), actuator gain, noise), measured as robust measures it (aim >= 60 runs/s).
  2. Dask efficiency on this machine: the same 400 cases on a LocalCluster of 1 worker and of 2
     workers (aim >= 1.7x); the serial in-process run is the reference both must equal.
  3. With --tune: the wall time of `tune --budget 100 --cases 50` on Example 1
     (examples/deploy/example1.yaml) with 2 workers, no fresh-case validation.
The machine is shared: figures are medians, and the two Dask runs are measured in the same run.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hons_codegen.robust.evaluate import Evaluator  # noqa: E402
from hons_codegen.robust.runner import Runner  # noqa: E402
from hons_codegen.spec import load_spec  # noqa: E402

TUNED = ROOT / "examples" / "tuned" / "example1.yaml"
DEPLOY = ROOT / "examples" / "deploy" / "example1.yaml"


def runs_per_second(count: int = 60) -> tuple[float, float]:
    ev = Evaluator(load_spec(TUNED))
    ev.run_index(0, 1)  # warm up
    times = []
    for k in range(count):
        t0 = time.perf_counter()
        ev.run_index(k, 1)
        times.append(time.perf_counter() - t0)
    ev.close()
    med = statistics.median(times)
    return 1.0 / med, med


def dask_scaling(cases: int = 400) -> dict:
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
    ap.add_argument("--tune", action="store_true", help="also time tune --budget 100 --cases 50 (minutes)")
    args = ap.parse_args()
    rate, med = runs_per_second()
    print(f"1. closed-loop runs on one core (Example 1 tuned, 20 s at 1 ms, generated C): "
          f"{rate:.1f} runs/s (median {1e3 * med:.1f} ms per run)")
    d = dask_scaling()
    print(f"2. 400 cases: serial in process {d[0]:.2f} s; LocalCluster 1 worker {d[1]:.2f} s, "
          f"2 workers {d[2]:.2f} s: 2 vs 1 workers {d[1] / d[2]:.2f}x; results equal to serial: "
          f"{d['equal_1'] and d['equal_2']}")
    if args.tune:
        t0 = time.perf_counter()
        proc = subprocess.run([sys.executable, "-m", "hons_codegen", "tune", str(DEPLOY), "-o", "/tmp/bench_tuned.yaml",
                               "--budget", "100", "--cases", "50", "--validate", "0", "--workers", "2", "--quiet"],
                              capture_output=True, text=True)
        wall = time.perf_counter() - t0
        print(f"3. tune --budget 100 --cases 50 (Example 1, 2 workers, verify included): {wall:.1f} s, exit "
              f"{proc.returncode}")
        print("   " + "\n   ".join(proc.stdout.strip().splitlines()[:3]))


if __name__ == "__main__":
    main()
