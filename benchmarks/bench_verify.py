"""Benchmark of `hons-codegen verify`: its wall time (printed, not a timed test).

Targets: Example 1 <= 5 s (a spec's first run, the derived-results cache empty; with it filled and in
one process as well), the synthetic n = 10 spec with rational powers < 60 s; with ``--n50`` the
synthetic n = 50 spec of make_synthetic.py (one run) < 300 s, with its CPU time and the load average,
since the machine may be shared.
Run: .venv/bin/python benchmarks/bench_verify.py [--n50]   (prints figures; asserts nothing)
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SPECS = [(ROOT / "examples" / "example1.yaml", 5.0), (ROOT / "benchmarks" / "synthetic_n10.yaml", 60.0)]


def wall_verify(spec: Path, repeats: int, cache: str | None, jobs: str | None = None) -> tuple[float, float, int]:
    """Median wall and CPU time (the child and what it forks) of the whole command (interpreter
    start, imports, every check, the C build). ``cache``: a derived-results cache folder
    (hons_codegen.cache) filled by one untimed run first; None: every timed run with an empty one
    (a spec's first run, the honest figure). ``jobs``: HONS_VERIFY_JOBS (None: verify's default)."""
    walls, cpus, rc = [], [], 0
    for k in range(repeats + (1 if cache else 0)):
        with tempfile.TemporaryDirectory() as empty:
            env = {**os.environ, "HONS_CODEGEN_CACHE": cache or empty}
            if jobs is not None:
                env["HONS_VERIFY_JOBS"] = jobs
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            t0 = time.perf_counter()
            proc = subprocess.run([str(ROOT / ".venv" / "bin" / "hons-codegen"), "verify", str(spec)],
                                  capture_output=True, text=True, env=env)
            wall = time.perf_counter() - t0
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
        if cache and k == 0:
            continue
        walls.append(wall)
        cpus.append((after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime))
        rc = proc.returncode
    return statistics.median(walls), statistics.median(cpus), rc


def slowest_checks(spec: Path, k: int = 5) -> list[tuple[str, float]]:
    sys.path.insert(0, str(ROOT))
    from hons_codegen.derive.load import load_spec
    from hons_codegen.verify.runner import build_report

    rep = build_report(load_spec(spec))
    per: dict[str, float] = {}
    for r in rep.results:
        per[r.id] = per.get(r.id, 0.0) + r.seconds
    return sorted(per.items(), key=lambda kv: -kv[1])[:k]


def n50() -> None:
    """One cold `verify` of the n = 50 synthetic spec: wall, the child's CPU, load before and after,
    and the slowest checks from the run's own report (--json), not from a second run."""
    import json

    sys.path.insert(0, str(ROOT / "benchmarks"))
    from make_synthetic import synthetic_spec

    with tempfile.TemporaryDirectory() as tmp:
        spec, report = Path(tmp) / "synth50.yaml", Path(tmp) / "report.json"
        spec.write_text(synthetic_spec(50))
        load0 = os.getloadavg()[0]
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        cmd = [str(ROOT / ".venv" / "bin" / "hons-codegen"), "verify", str(spec), "--json", str(report)]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        wall = time.perf_counter() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        print(f"verify synthetic n = 50: {wall:.1f} s wall, {cpu:.1f} s CPU (target < 300 s wall), exit "
              f"{proc.returncode}; load average {load0:.2f} before, {os.getloadavg()[0]:.2f} after")
        per: dict[str, float] = {}
        for r in json.loads(report.read_text()).get("checks", []):
            per[r["id"]] = per.get(r["id"], 0.0) + r["seconds"]
        top = sorted(per.items(), key=lambda kv: -kv[1])[:8]
        print("  slowest checks (wall): " + ", ".join(f"{cid} {sec:.2f} s" for cid, sec in top))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n50", action="store_true", help="also the n = 50 synthetic spec (minutes)")
    ap.add_argument("--example1", action="store_true", help="Example 1 only (not the synthetic n = 10 spec)")
    args = ap.parse_args()
    load = os.getloadavg()
    print(f"machine: {os.cpu_count()} cores, load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} (1, 5, 15 min); "
          "the derived-results cache filled by one run before the timed ones")
    for spec, target in SPECS[:1] if args.example1 else SPECS:
        for label, jobs in (("default", None), ("one process (HONS_VERIFY_JOBS=1)", "1")):
            cold = wall_verify(spec, 3, None, jobs)
            with tempfile.TemporaryDirectory() as cache:
                warm = wall_verify(spec, 3, cache, jobs)
            print(f"verify {spec.relative_to(ROOT)}, {label}: cache empty {cold[0]:.2f} s wall ({cold[1]:.2f} s CPU), "
                  f"cache filled {warm[0]:.2f} s wall ({warm[1]:.2f} s CPU) (medians of 3, target < {target:g} s), "
                  f"exit {cold[2]}/{warm[2]}")
        print("  slowest checks: " + ", ".join(f"{cid} {sec:.2f} s" for cid, sec in slowest_checks(spec)))
        print(f"  load average now {os.getloadavg()[0]:.2f}")
    if args.n50:
        n50()


if __name__ == "__main__":
    main()
