"""Benchmark of the proof that sympy's reading of each expression of t is the text as written
(``spec.text_proof``): per example, the intervals and CPU time of each expression's proof, and
their share of the example's load.

Run: .venv/bin/python benchmarks/bench_text_proof.py   (prints figures; asserts nothing)
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hons_codegen.derive.load import load_spec  # noqa: E402
from hons_codegen.spec import text_proof  # noqa: E402


def main() -> None:
    real = text_proof.prove_text
    seen: list[tuple[int, float, str]] = []

    def timed(tree, form, window, kind):
        t0 = time.process_time()
        res = real(tree, form, window, kind)
        seen.append((res.cells, time.process_time() - t0, res.status))
        return res

    text_proof.prove_text = timed
    print(f"{'example':28s} {'expressions':>11s} {'intervals':>18s} {'proof CPU':>10s} {'load CPU':>9s}")
    for path in sorted((ROOT / "examples").glob("*.yaml")):
        seen.clear()
        t0 = time.process_time()
        load_spec(path)
        load = time.process_time() - t0
        cells = ", ".join(str(c) for c, _, _ in seen)
        proof = sum(s for _, s, _ in seen)
        print(f"{path.name:28s} {len(seen):11d} {cells:>18s} {proof * 1e3:8.1f} ms {load:7.2f} s")


if __name__ == "__main__":
    main()
