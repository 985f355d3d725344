"""Benchmark of `hons-codegen mappings`: its wall time (printed, not a timed test).

Target: Example 1 (every mapping of the library, both states, no case table) < 30 s; the case
table (`--cases`, independent of the spec) is measured separately.
Run: .venv/bin/python benchmarks/bench_mappings.py [--cases]   (prints figures; asserts nothing)
"""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def wall(args: list[str]) -> tuple[float, int]:
    t0 = time.perf_counter()
    proc = subprocess.run([str(ROOT / ".venv" / "bin" / "hons-codegen"), "mappings", *args], capture_output=True,
                          text=True)
    return time.perf_counter() - t0, proc.returncode


def main() -> None:
    spec = str(ROOT / "examples" / "example1.yaml")
    s, rc = wall([spec])
    print(f"mappings examples/example1.yaml: {s:.1f} s (target < 30 s), exit {rc}")
    if "--cases" in sys.argv:
        s, rc = wall([spec, "--cases"])
        print(f"mappings examples/example1.yaml --cases: {s:.1f} s, exit {rc}")


if __name__ == "__main__":
    main()
