"""Write a synthetic spec of n states: synthetic_n10.yaml's ten states repeated (and cut) to n.

The committed benchmarks/synthetic_n10.yaml and synthetic_n20.yaml are this script's output for
n = 10 and 20 up to their comments; n = 30, 40, 50 time ``verify`` as n grows (bench_verify.py).
Run: .venv/bin/python benchmarks/make_synthetic.py 50 [-o FILE]   (default: stdout)
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

# One period of ten states: odd rational powers and every kind of boundary (two-sided in t,
# constant, one-sided either way, none, piecewise in time with a pole at the switch).
_PERIOD = [
    '{p: "5/3", lower: "-1 + 0.5*sin(t)", upper: "1 + 0.5*sin(t)"}',
    '{p: 1, lower: "-2 - 0.2*sin(t)", upper: "2 + 0.1*cos(t)"}',
    '{p: "5/3", lower: "-3"}',
    '{p: "7/5", upper: "3 - exp(-t)"}',
    '{p: 1}',
    None,  # the piecewise state, written as a block below
    '{p: "7/5", lower: "-4", upper: "4"}',
    '{p: 1, lower: "-2 + 0.5*sin(2*t)", upper: "3"}',
    '{p: "5/3", upper: "5"}',
    '{p: 1, lower: "-5", upper: "5 + 0.1*sin(t)"}',
]
_PIECEWISE = ('  - name: x{i}\n    p: "9/7"\n    bounds:\n      - {{until: 2, lower: -inf, upper: inf}}\n'
              '      - {{lower: "-2 - 1/(t - 2)", upper: "2 + 1/(t - 2)"}}\n')


def synthetic_spec(n: int) -> str:
    """The YAML text of the synthetic spec with ``n`` states (low gains: see synthetic_n10.yaml)."""
    if n < 1:
        raise ValueError(f"n must be >= 1, got {n}")
    lines = [f"# Synthetic benchmark spec, n = {n}: written by benchmarks/make_synthetic.py (synthetic_n10.yaml's",
             "# ten states repeated; low gains so that the cascade stays finite). Not a paper example.",
             f"name: synth{n}", "horizon: 10", 'reference: "0.5*sin(t)"', "states:"]
    body = []
    for i in range(1, n + 1):
        kind = _PERIOD[(i - 1) % 10]
        body.append(_PIECEWISE.format(i=i) if kind is None else f"  - {{name: x{i}, {kind[1:]}\n")
    f = [f'"0.1*sin(x{i})"' for i in range(1, n)] + [f'"-x{n}"']
    g = ['"1"'] * (n - 1) + ['"1 + 0.5*cos(x1)"']
    tail = ["design:", "  lambda1: 1", "  lambda2: 0.5", "  sigma: 1", "  gamma: 5", "  a: 2", "  delta: 5",
            "  r2: 1.7", "  g_lower: 0.5", "  theta0: 1", "plant:", f"  f: [{', '.join(f)}]",
            f"  g: [{', '.join(g)}]", f"  x0: [{', '.join(['0'] * n)}]"]
    return "\n".join(lines) + "\n" + "".join(body) + "\n".join(tail) + "\n"


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("n", type=int)
    ap.add_argument("-o", "--output", type=Path)
    args = ap.parse_args(argv)
    text = synthetic_spec(args.n)
    if args.output is None:
        sys.stdout.write(text)
    else:
        args.output.write_text(text)


if __name__ == "__main__":
    main()
