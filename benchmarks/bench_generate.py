"""Benchmarks of `hons-codegen generate`: its wall time, and the cost of one controller call (C, Python).

Run: .venv/bin/python benchmarks/bench_generate.py   (prints figures; asserts nothing)
"""

from __future__ import annotations

import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hons_codegen.numeric.cbuild import DEFAULT, build, find_cc  # noqa: E402

DRIVER = r"""
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <time.h>
#include <math.h>
#include "NAME_controller.h"

int main(void)
{
    NAME_state s;
    NAME_real x[NAME_N], u, td[NAME_N];
    struct timespec a, b;
    const long calls = 2000000;
    volatile NAME_real sink = 0;
    long k, fails = 0;
    int i;
    NAME_init(&s);
    clock_gettime(CLOCK_MONOTONIC, &a);
    for (k = 0; k < calls; ++k) {
        const NAME_real t = (NAME_real)(1e-5 * (double)k);
        for (i = 0; i < NAME_N; ++i) x[i] = (NAME_real)(0.05 * sin(0.001 * (double)k + i));
        x[0] = (NAME_real)(0.5 * sin((double)t) + 0.02 * sin(0.001 * (double)k)); /* both specs: y_d = 0.5 sin t */
        fails += NAME_control(&s, t, x, &u, td) != 0;
        sink += u;
    }
    clock_gettime(CLOCK_MONOTONIC, &b);
    printf("%.1f %ld\n", ((double)(b.tv_sec - a.tv_sec) * 1e9 + (double)(b.tv_nsec - a.tv_nsec)) / (double)calls,
           fails);
    return sink == 12345.0;
}
"""


_GENERATE = ["-m", "hons_codegen"]  # what a user runs (the entry point's quick exit included: cli.run)
_PYCACHE: list[str] = []


def _pycache() -> str:
    """A bytecode folder for the children (PYTHONPYCACHEPREFIX), filled by a first run: an installed
    package has its modules compiled (pip compiles them), so a user's process does not compile
    them, even where PYTHONDONTWRITEBYTECODE is set, as it is on some machines (this one)."""
    if not _PYCACHE:
        import atexit
        import shutil

        _PYCACHE.append(tempfile.mkdtemp(prefix="bench-pycache-"))
        atexit.register(shutil.rmtree, _PYCACHE[0], True)
        with tempfile.TemporaryDirectory() as tmp:
            _child([str(ROOT / ".venv" / "bin" / "python"), *_GENERATE, "generate",
                    str(ROOT / "examples" / "example2.yaml"), "-o", f"{tmp}/out"], f"{tmp}/cache")
    return _PYCACHE[0]


def _child(argv: list[str], cache: str | None = None, extra: dict[str, str] | None = None,
           cwd: Path = ROOT) -> tuple[float, float, subprocess.CompletedProcess]:
    """One cold process: its wall seconds, its CPU seconds (user + system, from the kernel) and its
    result; ``cache`` is its HONS_CODEGEN_CACHE folder (hons_codegen.cache), None: a new empty one;
    ``extra``: more of its environment; ``cwd``: where it runs (``-m`` puts that first on the path)."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    env["PYTHONPYCACHEPREFIX"] = _pycache()
    env["HONS_CODEGEN_CACHE"] = cache or tempfile.mkdtemp(prefix="bench-cache-")
    env.update(extra or {})
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run(argv, check=True, capture_output=True, text=True, cwd=cwd, env=env)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime), proc


def generate_figures(spec: Path, repeats: int = 7, warm: str = "spec") -> dict[str, float]:
    """``generate`` in cold processes (imports included): the median wall and CPU seconds, with the
    cache (hons_codegen.cache) filled by an earlier run of the same spec (``warm="spec"``: every later
    run of it), by a run of another spec (``"tool"``: the compiled templates and the other
    spec-independent entries there, none of this spec's: a new spec's first run), or empty
    (``"none"``: a checkout's first run on a machine); then the imports' share, twice: of the wall by
    ``-X importtime`` (the top-level imports' cumulative time in one run of generate), and of the CPU
    by a process that only imports the modules that run loaded."""
    import shutil

    py = str(ROOT / ".venv" / "bin" / "python")
    walls, cpus = [], []
    with tempfile.TemporaryDirectory() as tmp:
        filled = f"{tmp}/filled"
        if warm != "none":
            other = spec if warm == "spec" else ROOT / "examples" / "example2.yaml"
            _child([py, *_GENERATE, "generate", str(other), "-o", f"{tmp}/fill"], filled)

        def cache_for(k: int) -> str | None:
            if warm == "none":
                return None
            if warm == "spec":
                return filled
            shutil.copytree(filled, f"{tmp}/cache{k}")  # a copy each: this spec's entries never reused
            return f"{tmp}/cache{k}"

        for k in range(repeats):
            wall, cpu, _ = _child([py, *_GENERATE, "generate", str(spec), "-o", f"{tmp}/out{k}"], cache_for(k))
            walls.append(wall)
            cpus.append(cpu)
        cache = cache_for(repeats)
        wall_t, cpu_t, proc = _child([py, "-X", "importtime", *_GENERATE, "generate", str(spec), "-o",
                                      f"{tmp}/timed"], cache)
    top = [line.split("|") for line in proc.stderr.splitlines() if line.startswith("import time:")]
    top = [(int(cum), name.strip()) for _, cum, name in (t for t in top if len(t) == 3)
           if cum.strip().isdigit() and not name.startswith("  ")]  # the first-level imports only
    imported = sum(cum for cum, _ in top) / 1e6
    modules = [name for _, name in top]
    # as the command imports them: the collector paused (cli.run), no teardown
    only = "import gc, importlib, os, sys\ngc.disable()\nfor m in sys.argv[1:]: importlib.import_module(m)\nos._exit(0)"
    _, cpu_imports, _ = _child([py, "-c", only, *modules])
    cpu_python, = [_child([py, "-c", "import os; os._exit(0)"])[1]]
    return {"wall": statistics.median(walls), "cpu": statistics.median(cpus), "wall_min": min(walls),
            "import_share_wall": imported / wall_t, "cpu_imports": cpu_imports - cpu_python,
            "cpu_interpreter": cpu_python}


def installed_first_runs(spec: Path, pairs: int = 7) -> dict[str, float]:
    """The tool's first run on a machine from an installed wheel (pip wheel, pip install --target),
    its cache empty: the wheel as built, whose templates come compiled (hatch_build.py), against the
    same install without them, alternated in pairs; medians of the wall seconds."""
    import shutil

    py = str(ROOT / ".venv" / "bin" / "python")
    walls: dict[str, list[float]] = {"shipped": [], "compiled on first use": []}
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run([py, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", "-w", f"{tmp}/dist",
                        str(ROOT)], check=True, capture_output=True)
        wheel, = Path(tmp, "dist").glob("hons_codegen-*.whl")
        sites = {"shipped": f"{tmp}/site", "compiled on first use": f"{tmp}/bare"}
        for site in sites.values():
            subprocess.run([py, "-m", "pip", "install", "--no-deps", "-q", "--target", site, str(wheel)],
                           check=True, capture_output=True)
        shutil.rmtree(Path(sites["compiled on first use"], "hons_codegen", "_compiled_templates"))
        for site in sites.values():  # the installed copy runs, not the checkout
            where = _child([py, "-c", "import hons_codegen; print(hons_codegen.__file__)"], None,
                           {"PYTHONPATH": site}, Path(tmp))[2].stdout
            if not where.startswith(site):
                raise SystemExit(f"the installed copy is not the one imported: {where}")
        for k in range(pairs + 1):
            for what, site in sites.items():
                wall, _, _ = _child([py, *_GENERATE, "generate", str(spec), "-o", f"{tmp}/out-{k}"], None,
                                    {"PYTHONPATH": site}, Path(tmp))
                if k:  # the first pair: the installed copies' bytecode written (PYTHONPYCACHEPREFIX)
                    walls[what].append(wall)
    return {what: statistics.median(w) for what, w in walls.items()} | {
        "ratio": statistics.median(a / b for a, b in zip(walls["shipped"], walls["compiled on first use"],
                                                         strict=True))}


def wall_generate(spec: Path, repeats: int = 5) -> float:
    times = []
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(repeats):
            t0 = time.perf_counter()
            subprocess.run([str(ROOT / ".venv" / "bin" / "hons-codegen"), "generate", str(spec), "-o",
                            f"{tmp}/out{k}"], check=True, capture_output=True)
            times.append(time.perf_counter() - t0)
    return statistics.median(times)


def c_ns_per_call(spec: Path, name: str, n: int) -> float:
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run([str(ROOT / ".venv" / "bin" / "hons-codegen"), "generate", str(spec), "-o", tmp],
                       check=True, capture_output=True)
        up = name.upper()
        src = DRIVER.replace("NAME_N", f"{up}_N").replace("NAME", name)
        Path(tmp, "bench.c").write_text(src)
        exe = Path(tmp, "bench")
        build(find_cc() or "cc", [Path(tmp, "bench.c"), Path(tmp, f"{name}_controller.c")], exe, kind="executable",
              flags=(*DEFAULT, "-I", tmp))
        runs = []
        for _ in range(3):
            ns, fails = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.split()
            if int(fails):
                raise SystemExit(f"{fails} calls failed: the benchmark would time the error path")
            runs.append(float(ns))
        return statistics.median(runs)


def py_us_per_call(spec: Path, name: str, n: int) -> float:
    import importlib.util
    import math

    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run([str(ROOT / ".venv" / "bin" / "hons-codegen"), "generate", str(spec), "-o", tmp],
                       check=True, capture_output=True)
        ms = importlib.util.spec_from_file_location("benchmod", f"{tmp}/{name}_controller.py")
        mod = importlib.util.module_from_spec(ms)
        ms.loader.exec_module(mod)  # type: ignore[union-attr]
        ctl = mod.Controller()
        calls = 20000
        t0 = time.perf_counter()
        for k in range(calls):
            x = [0.05 * math.sin(0.001 * k + i) for i in range(n)]
            x[0] = 0.5 * math.sin(1e-5 * k) + 0.02 * math.sin(0.001 * k)
            ctl.control(1e-5 * k, x)
        return (time.perf_counter() - t0) / calls * 1e6


def main() -> None:
    ex1 = ROOT / "examples" / "example1.yaml"
    syn = ROOT / "benchmarks" / "synthetic_n10.yaml"
    load = os.getloadavg()
    print(f"machine: {os.cpu_count()} cores, load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} (1, 5, 15 min)")
    print("generate runs as `python -m hons_codegen`, its modules' bytecode compiled once first, as an installed "
          "package has it")
    py = str(ROOT / ".venv" / "bin" / "python")
    ref = statistics.median(_child([py, "-c", "import sympy, os; os._exit(0)"])[1] for _ in range(5))
    print(f"this host now: `import sympy` alone takes {ref:.2f} s CPU (median of 5; the floor of any run that "
          "reads a spec; this host's speed drifts by 20-40% between hours)")
    for warm, what in (("spec", "cache filled (every run after the first)"),
                       ("tool", "the tool's cache filled by another spec (a new spec's first run)"),
                       ("none", "cache empty (a checkout's first run on a machine: its templates compiled too)")):
        g = generate_figures(ex1, warm=warm)
        print(f"generate example1, cold process, imports included, {what} (median of 7): wall {g['wall']:.2f} s "
              f"(min {g['wall_min']:.2f} s), CPU {g['cpu']:.2f} s   (target: wall <= 1.0 s on an idle machine)")
        print(f"  imports: {100 * g['import_share_wall']:.0f}% of the wall (-X importtime, top-level imports); "
              f"{g['cpu_imports']:.2f} s CPU = {100 * g['cpu_imports'] / g['cpu']:.0f}% of the CPU "
              f"(importing the same modules alone; the bare interpreter's {g['cpu_interpreter']:.2f} s subtracted)")
    w = installed_first_runs(ex1)
    print(f"generate example1 from an installed wheel, cache empty (the installed tool's first run), 7 pairs "
          f"alternated: templates shipped compiled {w['shipped']:.2f} s, compiled on first use "
          f"{w['compiled on first use']:.2f} s (medians; ratio of the pairs {w['ratio']:.2f}x)   "
          "(target: wall <= 1.0 s on an idle machine)")
    print(f"generate synthetic n=10 rational powers (median of 5): {wall_generate(syn):.2f} s   (target < 20 s)")
    print(f"C  example1_control, gcc -O2:   {c_ns_per_call(ex1, 'example1', 2):.0f} ns/call   (target < 500 ns)")
    print(f"C  synth10_control,  gcc -O2:   {c_ns_per_call(syn, 'synth10', 10):.0f} ns/call")
    print(f"Py example1 Controller.control: {py_us_per_call(ex1, 'example1', 2):.1f} us/call")


if __name__ == "__main__":
    main()
