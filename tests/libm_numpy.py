"""numpy with its elementary functions libm's, on any x86 CPU, for the tests that compare bits.

The generated Python's scalar call uses ``math`` (libm); its batch uses numpy's ufuncs. Where a CPU
has AVX-512, numpy's float64 sin, cos, exp and power are its own (SVML, a few ulp from libm), so a
test of the batch against the scalar call bit for bit holds on one CPU and not on another. Such a
test runs its bit-for-bit form in a fresh interpreter with numpy's AVX-512 paths turned off
(``NPY_DISABLE_CPU_FEATURES``, read when numpy is imported), and a tolerance form in the process.
"""

from __future__ import annotations

import os
import subprocess
import sys

from tests.ctools import ROOT

# numpy's AVX-512 targets, spelt as numpy 1.x and 2.x name them (a name a CPU or numpy lacks is ignored)
NO_AVX512 = "AVX512F AVX512CD AVX512_KNL AVX512_KNM AVX512_SKX AVX512_CLX AVX512_CNL AVX512_ICL AVX512_SPR X86_V4"


def libm_numpy() -> bool:
    """This interpreter's numpy was imported with its AVX-512 paths off."""
    return os.environ.get("NPY_DISABLE_CPU_FEATURES") == NO_AVX512


def env() -> dict[str, str]:
    return {**os.environ, "NPY_DISABLE_CPU_FEATURES": NO_AVX512}


def check_libm() -> None:
    """numpy's sin and exp are libm's here (else a bit-for-bit comparison would show nothing)."""
    import math

    import numpy as np

    t = np.linspace(-40.0, 40.0, 4001)
    assert all(float(a) == math.sin(v) and float(b) == math.exp(-v * v / 64) for a, b, v
               in zip(np.sin(t), np.exp(-t * t / 64), t.tolist(), strict=True)), "numpy's sin or exp is not libm's"


def run_tests(nodeid: str, expect: int) -> None:
    """Run the test(s) ``nodeid`` in a fresh interpreter with libm's numpy: ``expect`` of them pass."""
    proc = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", nodeid], cwd=ROOT,
                          env=env(), capture_output=True, text=True, timeout=900)
    tail = proc.stdout.strip().splitlines()[-1:] or [""]
    assert proc.returncode == 0 and tail[0].startswith(f"{expect} passed"), proc.stdout[-4000:] + proc.stderr[-2000:]
