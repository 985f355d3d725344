"""Print the table of paper gains against tuned designs at 1 kHz in docs/deployment.md (measured, not copied).

Run: .venv/bin/python docs/make_deploy_table.py [--cases N]   (a few minutes on 2 cores)

For each example with a deployment spec (examples/deploy/) and a tuned design (examples/tuned/):
robust over N cases (seed 1) with the paper's gains and with the tuned design, the tuned design's
margins (robust --margins over --margin-cases cases: the joint factor on noise, uncertainty,
x(0) box and disturbance, and the delay and period margins), and the largest sampled period at
which the nominal loop meets the spec's expectations (simulate --find-max-dt).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def cli(*args: str) -> dict:
    proc = subprocess.run([sys.executable, "-m", "hons_codegen", *args, "--json", "-"], capture_output=True,
                          text=True, cwd=ROOT)
    if proc.returncode not in (0, 1):
        raise SystemExit(f"{' '.join(args)} failed: {proc.stderr}")
    return json.loads(proc.stdout)


def fmt(v, spec: str = ".3g") -> str:
    return format(v, spec) if isinstance(v, float) else str(v)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--cases", type=int, default=500)
    ap.add_argument("--paper-cases", type=int, default=100)
    ap.add_argument("--margin-cases", type=int, default=100)
    ap.add_argument("--periods", action="store_true", help="also simulate --find-max-dt (minutes per spec: the "
                    "nominal run at every grid period from dt_min, the ensemble near the answer)")
    args = ap.parse_args()
    print("| example | design | violating cases | worst error (after) | max \\|u\\| | saturated | "
          "margins: joint / delay / dt | largest passing period |")
    print("|---|---|---|---|---|---|---|---|")
    for dep in sorted((ROOT / "examples" / "deploy").glob("*.yaml")):
        tuned = ROOT / "examples" / "tuned" / dep.name
        for label, spec, n in (("paper", dep, args.paper_cases), ("tuned", tuned, args.cases)):
            if not spec.exists():
                print(f"| {dep.stem} | {label} | no design found at 1 ms (see docs/deployment.md) | | | | | |")
                continue
            r = cli("robust", str(spec.relative_to(ROOT)), "--cases", str(n), "--quiet")
            margins = "-"
            if label == "tuned":
                m = cli("robust", str(spec.relative_to(ROOT)), "--cases", str(args.margin_cases), "--margins",
                        "--quiet")["margins"]
                j, d, p = m["joint"], m["delay"], m["dt"]
                margins = (f"{fmt(j['factor'])}x / {d['factor']} smp / {fmt(p['factor'])}x"
                           if j["factor"] is not None else f"fails ({j['verdict']})")
            period = "not measured (--periods)"
            if args.periods:
                s = cli("simulate", str(spec.relative_to(ROOT)), "--mode", "sampled", "--find-max-dt", "--quiet")
                fm = s.get("find_max_dt", {})
                period = f"{fm['max_dt'] * 1e3:.3g} ms" if fm.get("max_dt") else "< 10 µs"
            print(f"| {dep.stem} | {label} | {r['violating_cases']} of {r['cases']} | {fmt(r['error_max'])} "
                  f"(t ≥ {r['deployment']['error_after']:g}) | {fmt(r['max_abs_u'])} | "
                  f"{100 * r['saturated_fraction']:.1f}% | {margins} | {period} |")


if __name__ == "__main__":
    main()
