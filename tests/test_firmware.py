"""A real microcontroller target: the float controller of every example cross-compiled for a
Cortex-M4F (benchmarks/bench_firmware.py measures flash and stack the same way), and the ARM float
build run under qemu-arm against the x86 float build.
"""

from __future__ import annotations

import math
import shutil
import struct
import subprocess

import numpy as np
import pytest

from benchmarks.bench_firmware import SOFT_DOUBLE, build
from hons_codegen.codegen.emit import generate
from hons_codegen.codegen.options import Options
from hons_codegen.derive.load import load_spec
from hons_codegen.numeric.cbuild import STRICT
from hons_codegen.numeric.inputs import expression_inputs
from tests.ctools import EXAMPLES, compile_c, required_tool

SPECS = sorted(EXAMPLES.glob("*.yaml"))


@pytest.fixture(scope="module")
def arm_gcc():
    return required_tool("arm-none-eabi-gcc")


@pytest.mark.parametrize("spec_path", SPECS, ids=[s.stem for s in SPECS])
def test_float_controller_builds_for_cortex_m4f(spec_path, tmp_path, arm_gcc):
    """-mcpu=cortex-m4 -mfpu=fpv4-sp-d16 -mfloat-abi=hard -Os, strict warnings, -Werror,
    -Wdouble-promotion: no diagnostic, no double arithmetic (no soft-float double helper, no double
    libm call), and a bounded stack."""
    fw = build(spec_path, tmp_path)
    assert fw.diagnostics == ""
    doubles = [s for s in fw.undefined if SOFT_DOUBLE.fullmatch(s)]
    assert not doubles, f"double-precision code on a single-precision FPU: {doubles}"
    assert all(s.endswith("f") for s in fw.libm), fw.libm
    assert 500 < fw.text < 8192 and fw.rodata < 4096, (fw.text, fw.rodata)
    assert 0 < fw.stack <= 512 and fw.chain[0] in (f"{fw.name}_step", f"{fw.name}_control"), (fw.stack, fw.chain)


DRIVER = r"""
#include <stdio.h>
#include <string.h>
#include "NAME_controller.h"
#include "points.h"

int main(void)
{
    int k, i;
    for (k = 0; k < NPOINTS; ++k) {
        NAME_state s;
        NAME_real x[NAME_N], u, td[NAME_N];
        int rc;
        NAME_init(&s);
        for (i = 0; i < NAME_N; ++i) {
            x[i] = P[k][1 + i];
            s.theta[i] = P[k][1 + NAME_N + i];
        }
        rc = NAME_control(&s, P[k][0], x, &u, td);
        printf("%d %a", rc, (double)u);
        for (i = 0; i < NAME_N; ++i) printf(" %a", (double)td[i]);
        printf("\n");
    }
    return 0;
}
"""


def _points(spec, count: int, seed: int) -> list[list[float]]:
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(count):
        t = float(rng.uniform(0, float(spec.horizon)))
        e = expression_inputs(spec, t)
        x = []
        for lo, hi in zip(e["lower"], e["upper"], strict=True):
            lo, hi = (lo if math.isfinite(lo) else -1.0), (hi if math.isfinite(hi) else 1.0)
            x.append(lo + (hi - lo) * float(rng.uniform(0.3, 0.7)))
        out.append([t, *x, *(float(v) for v in rng.uniform(0.5, 5, spec.n))])
    return out


def _f32(v: float) -> str:
    return f"{struct.unpack('f', struct.pack('f', v))[0].hex()}F"


def test_arm_float_build_under_qemu_matches_x86_float_build(tmp_path):
    """Example 1's float controller for ARM Linux (arm-linux-gnueabihf-gcc -static) run by qemu-arm,
    against the same source built for x86: the same return code at every point, u and theta_dot
    within 1e-5 relative (two float libms; the law itself runs the same operations in the same order)."""
    arm = shutil.which("arm-linux-gnueabihf-gcc")
    qemu = shutil.which("qemu-arm")
    if arm is None or qemu is None:
        required_tool("arm-linux-gnueabihf-gcc")
        required_tool("qemu-arm")
    spec = load_spec(EXAMPLES / "example1.yaml")
    generate(spec, tmp_path, Options(real="float"))
    pts = _points(spec, 500, 11)
    rows = ",\n".join("{" + ", ".join(_f32(v) for v in p) + "}" for p in pts)
    (tmp_path / "points.h").write_text(f"#define NPOINTS {len(pts)}\nstatic const float P[{len(pts)}][{1 + 2 * spec.n}]"
                                       f" = {{\n{rows}\n}};\n")
    up = spec.name.upper()
    (tmp_path / "driver.c").write_text(DRIVER.replace("NAME_N", f"{up}_N").replace("NAME", spec.name))
    srcs = [tmp_path / "driver.c", tmp_path / f"{spec.name}_controller.c"]
    x86 = compile_c(srcs, tmp_path / "x86", ["-O2", f"-I{tmp_path}", "-Wno-double-promotion"])
    cmd = [arm, *STRICT, "-Wno-double-promotion", "-O2", "-static", f"-I{tmp_path}", *map(str, srcs), "-lm", "-o",
           str(tmp_path / "armhf")]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    assert proc.returncode == 0 and not proc.stderr.strip(), proc.stderr
    runs = {}
    for tag, argv in (("x86", [str(x86)]), ("arm", [qemu, str(tmp_path / "armhf")])):
        out = subprocess.run(argv, capture_output=True, text=True, timeout=300, check=True).stdout.splitlines()
        runs[tag] = [[int(r.split()[0])] + [float.fromhex(v) for v in r.split()[1:]] for r in out]
    assert len(runs["x86"]) == len(runs["arm"]) == len(pts)
    ok = exact = 0
    for a, b in zip(runs["x86"], runs["arm"], strict=True):
        assert a[0] == b[0], (a, b)
        ok += a[0] == 0
        exact += a == b
        for va, vb in zip(a[1:], b[1:], strict=True):
            assert abs(va - vb) <= 1e-5 * max(1.0, abs(va)), (a, b)
    assert ok > 400, ok
    print(f"{exact} of {len(pts)} points bit-identical between x86 and ARM (qemu)")
