"""Benchmark of the proof that sympy's reading of the plant's f and g is the text as written over the
state box (``spec.plant_proof``): per spec, the nodes sympy rewrote, the cells their proofs took,
the proof's CPU time and the whole load's; then Example 1 with rewritten rows.

Run: .venv/bin/python benchmarks/bench_plant_proof.py   (prints figures; asserts nothing)
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from make_synthetic import synthetic_spec  # noqa: E402

from hons_codegen.derive.load import load_spec_bytes  # noqa: E402
from hons_codegen.errors import SpecErrors  # noqa: E402
from hons_codegen.spec import loader, plant_cells  # noqa: E402

F = 'f: ["sin(x1)*exp(-0.5*x2)", "x1*x2**2"]'
VARIANTS = ["sqrt(exp(x1))*exp(-0.5*x2)", "log(exp(x1*x2))", "sin(atan(x1*x2))", "sqrt(exp(x1 + x2 + 0*t))",
            "sin(x1)*exp(-0.5*x2) + x1*atan(acos(tanh(16 + 0*x2)))"]


def main() -> None:
    seen: list[tuple[int, str]] = []
    spent = [0.0]
    real_node, real_check = plant_cells.prove_node, loader.check_plant

    def node(prover, box):
        res = real_node(prover, box)
        seen.append((res.cells, res.status))
        return res

    def check(*args):
        t0 = time.process_time()
        real_check(*args)
        spent[0] = time.process_time() - t0

    plant_cells.prove_node, loader.check_plant = node, check
    example1 = (ROOT / "examples" / "example1.yaml").read_text()
    specs = [(p.name, p.read_bytes()) for p in sorted((ROOT / "examples").glob("*.yaml"))]
    specs += [("synthetic_n20.yaml", (ROOT / "benchmarks" / "synthetic_n20.yaml").read_bytes()),
              ("synthetic n = 50", synthetic_spec(50).encode())]
    specs += [(f"example1, f[0] = {v}", example1.replace(F, f'f: ["{v}", "x1*x2**2"]').encode()) for v in VARIANTS]
    print(f"{'spec':62s} {'proofs':>6s} {'cells':>14s} {'proof CPU':>10s} {'load CPU':>9s}  outcome")
    for name, data in specs:
        seen.clear()
        spent[0] = 0.0
        t0 = time.process_time()
        try:
            load_spec_bytes(name, data)
            outcome = "loaded"
        except SpecErrors as exc:
            outcome = "refused: " + str(exc).split(": ", 2)[1][:40]
        load = time.process_time() - t0
        cells = ", ".join(f"{c}{'' if s == 'proven' else '!'}" for c, s in seen) or "-"
        print(f"{name[:62]:62s} {len(seen):6d} {cells:>14s} {spent[0] * 1e3:7.1f} ms {load:7.2f} s  {outcome}")


if __name__ == "__main__":
    main()
