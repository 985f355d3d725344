"""Benchmark of the plant-FMU loop (FmuSim, `simulate --plant-fmu`): closed-loop runs per second.

Run: .venv/bin/python benchmarks/bench_fmu.py [--cases N]   (prints figures; asserts nothing)

Example 1 tuned for 1 kHz (examples/tuned/example1.yaml), 20 s at dt = 1 ms: each run a drawn
robust case (x(0), actuator gain k, noise) measured as robust measures it, with the spec's own
plant exported by `fmu --plant` in place of the nominal plant; the C loop (default) and FMPy's
Python loop, and the nominal-plant C simulation for comparison. The machine is shared, so the
figures are medians per run, as wall time and as CPU time of this process (runs per second per
core); aim: >= 10 runs per second per core with the C loop.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hons_codegen.derive.load import load_spec  # noqa: E402
from hons_codegen.fmu.build import plant_sources, write_fmu  # noqa: E402
from hons_codegen.simulate.engines.fmu_engine import FmuSim  # noqa: E402
from hons_codegen.simulate.evaluate import Evaluator  # noqa: E402

TUNED = ROOT / "examples" / "tuned" / "example1.yaml"


def measure(ev: Evaluator, count: int) -> tuple[float, float]:
    """Median wall and CPU seconds of one case."""
    ev.run_index(0, 1)  # warm up
    wall, cpu = [], []
    for k in range(count):
        w, c = time.perf_counter(), time.process_time()
        ev.run_index(k, 1)
        wall.append(time.perf_counter() - w)
        cpu.append(time.process_time() - c)
    return statistics.median(wall), statistics.median(cpu)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=40, help="runs per engine (default 40; the Python loop a fifth)")
    args = ap.parse_args()
    spec = load_spec(TUNED)
    with tempfile.TemporaryDirectory() as tmp:
        plant = write_fmu(plant_sources(spec), tmp)
        ev = Evaluator(spec)
        rows = [("nominal plant, C simulation (CSim)", *measure(ev, args.cases))]
        ev.sim.close()
        for loop, count in (("c", args.cases), ("python", max(2, args.cases // 5))):
            ev.sim = FmuSim(spec, plant, loop=loop)
            rows.append((f"plant FMU, {loop} loop (FmuSim)", *measure(ev, count)))
            ev.sim.close()
    print(f"Example 1 tuned, 20 s at dt = 1 ms (20 000 samples), one robust case per run; median of {args.cases}")
    print(f"{'engine':<40} {'wall s/run':>11} {'runs/s (wall)':>14} {'runs/s per core (CPU)':>22}")
    for name, wall, cpu in rows:
        print(f"{name:<40} {wall:>11.4f} {1 / wall:>14.1f} {1 / cpu:>22.1f}")


if __name__ == "__main__":
    main()
