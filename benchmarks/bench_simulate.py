"""Benchmarks of `hons-codegen simulate`: closed-loop simulation wall times.

Run: .venv/bin/python benchmarks/bench_simulate.py   (prints figures; asserts nothing)

  1. Example 1, continuous time, 20 s, the emitted C simulation (target < 0.2 s): the standalone
     binary generated/example1/example1_sim (process wall, CSV to /dev/null) and the same code
     in process via ctypes (no process start, rows into memory).
  2. Example 1, continuous time, 20 s, CasADi CVODES (target < 10 s): run_casadi, including
     the construction of the CasADi law and integrators.
  3. The sampled-data C loop at dt = 1 ms over 20 s (target < 50 ms). From the paper's x(0) the
     loop stops after 2 microseconds (see examples/example1_sampled.yaml), so the loop is timed
     on example1_sampled (Example 1 from rest), where it runs the whole horizon.
Each figure is the median of several runs.
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hons_codegen.derive.load import load_spec  # noqa: E402
from hons_codegen.numeric.cbuild import build  # noqa: E402
from hons_codegen.simulate.engines.c_engine import CSim, compiler  # noqa: E402
from hons_codegen.simulate.engines.casadi_engine import run_casadi  # noqa: E402


def median_time(fn, repeats: int) -> tuple[float, object]:
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def main() -> None:
    spec1 = load_spec(ROOT / "examples" / "example1.yaml")
    spec_s = load_spec(ROOT / "examples" / "example1_sampled.yaml")
    cc = compiler()
    print(f"compiler: {cc}; python {sys.version.split()[0]}")

    with tempfile.TemporaryDirectory() as tmp:
        exe = Path(tmp) / "example1_sim"
        gen = ROOT / "generated" / "example1"
        build(cc, [gen / "example1_sim.c", gen / "example1_controller.c"], exe, kind="executable")

        def binary():
            with open("/dev/null", "w") as null:
                return subprocess.run([str(exe)], stdout=null, stderr=subprocess.PIPE, text=True, check=True)

        wall, proc = median_time(binary, 7)
        print(f"1. Example 1, 20 s continuous, C binary (CSV to /dev/null): {wall * 1e3:.1f} ms   (target < 200 ms)"
              f"   [{proc.stderr.strip()}]")

    sim1 = CSim(spec1)
    wall, tr = median_time(lambda: sim1.run(), 9)
    print(f"   Example 1, 20 s continuous, C via ctypes:               {wall * 1e3:.1f} ms   "
          f"({tr.stats['steps']} steps, {tr.stats['rhs_evals']} law+plant evaluations, {tr.status})")

    wall, tr = median_time(lambda: run_casadi(spec1), 5)
    print(f"2. Example 1, 20 s continuous, CasADi CVODES (all inclusive): {wall * 1e3:.0f} ms   (target < 10 s)"
          f"   ({tr.stats['nsteps']} steps, integration alone {tr.stats['wall_integrate_s'] * 1e3:.0f} ms, "
          f"{tr.status})")

    sims = CSim(spec_s)
    wall, tr = median_time(lambda: sims.run(dt=1e-3), 9)
    print(f"3. sampled-data C loop, dt = 1 ms, 20 s (example1_sampled): {wall * 1e3:.1f} ms   (target < 50 ms)"
          f"   (20000 samples, {tr.stats['steps']} plant steps, {tr.status})")
    _, tr = median_time(lambda: sim1.run(dt=1e-3), 1)
    print(f"   the same loop on Example 1 from the paper's x(0): {tr.status} at t = {tr.stop['t']:.3g} s "
          f"({tr.stop['state']})")
    sim1.close()
    sims.close()


if __name__ == "__main__":
    main()
