"""The generated controller's own cube root (NAME_cbrt) against libm's cbrt and against the
long-double cbrtl, compiled with every C compiler here and run with and without AVX2/FMA: within
1e-15 relative of libm over a dense sample of every positive normal double (and densely where the
law's gains live), libm's own answer at zero, subnormals, negatives, inf and NaN."""

from __future__ import annotations

import os
import subprocess

import pytest

from hons_codegen.codegen.emit import generate
from hons_codegen.derive.load import load_spec
from tests.ctools import EXAMPLES, c_compilers, compile_c

DRIVER = r"""
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "example1_controller.c"

static double rel(double a, double b) { return fabs(a - b) / fabs(b); }

int main(void)
{
    const long n = 4000000;
    double worst_libm = 0.0, worst_exact = 0.0;
    long i, special = 0;
    /* the values libm answers (the same bits), then the ends of the seeded range and exact cubes */
    const double odd[] = {0.0, -0.0, 0x1p-1074, 0x1p-1023, 0x1.fffffffffffffp-1023, -8.0, -1e-300, 1e308,
                          0x1.0000000000001p1020, HUGE_VAL, -HUGE_VAL, (double)NAN};
    const double edge[] = {0x1p-1022, 0x1.0000000000001p-1022, 0x1p1020, 0x1.fffffffffffffp1019, 1.0, 8.0, 27.0,
                           0.125, 15.0, 1e-6, 1e6};
    for (i = 0; i < n; ++i) {
        /* every binade of the normal doubles, log-uniform, then [1e-6, 1e6] (the law's gains) again */
        const double u = (double)i / (double)n;
        const double x = (i & 1) ? exp2(-1022.0 + 2042.0 * u) : 1e-6 * pow(1e12, u);
        const double a = example1_cbrt(x);
        worst_libm = fmax(worst_libm, rel(a, cbrt(x)));
        worst_exact = fmax(worst_exact, rel(a, (double)cbrtl((long double)x)));
    }
    for (i = 0; i < (long)(sizeof odd / sizeof odd[0]); ++i) {
        const double a = example1_cbrt(odd[i]), b = cbrt(odd[i]);
        special += memcmp(&a, &b, sizeof a) != 0;
    }
    for (i = 0; i < (long)(sizeof edge / sizeof edge[0]); ++i) {
        worst_libm = fmax(worst_libm, rel(example1_cbrt(edge[i]), cbrt(edge[i])));
    }
    printf("%.6g %.6g %ld\n", worst_libm, worst_exact, special);
    return 0;
}
"""


@pytest.mark.parametrize("cc", c_compilers())
@pytest.mark.parametrize("opt", ["-O0", "-O2"])
def test_seeded_cbrt_is_libm_cbrt_to_1e_15(cc, opt, tmp_path):
    generate(load_spec(EXAMPLES / "example1.yaml"), tmp_path)
    assert "example1_cbrt(G_1)" in (tmp_path / "example1_controller.c").read_text()
    (tmp_path / "driver.c").write_text(DRIVER)
    exe = compile_c([tmp_path / "driver.c"], tmp_path / "driver", flags=[opt, "-I", str(tmp_path), "-lm",
                                                                        "-Wno-missing-prototypes"], cc=cc)
    for env in ({}, {"GLIBC_TUNABLES": "glibc.cpu.hwcaps=-AVX2,-FMA"}):
        out = subprocess.run([str(exe)], capture_output=True, text=True, check=True, env={**os.environ, **env})
        worst_libm, worst_exact, special = out.stdout.split()
        # libm's cbrt is itself up to ~2 ulp (4.4e-16) from the exact root in places; the seeded one is
        # within 1.5 ulp of it (3.3e-16): both bounds with room, far inside the 1e-15 the law needs
        assert float(worst_libm) < 1e-15, (cc, opt, env, out.stdout)
        assert float(worst_exact) < 4e-16, (cc, opt, env, out.stdout)
        assert int(special) == 0, (cc, opt, env, out.stdout)


def test_seeded_cbrt_first_stage_as_its_comment_says(tmp_path):
    """The seed and the polynomial stage, recomputed in numpy from the constants in the generated C:
    r = t^3/x in [0.9, 1.1] over whole binades (the seed within 3.2%), t P(r) within 1e-7 of the
    root (the comment claims 6e-8), so the third-order last step leaves < 0.2 (3e-7)^3 = 6e-21."""
    import re

    import numpy as np

    generate(load_spec(EXAMPLES / "example1.yaml"), tmp_path)
    src = (tmp_path / "example1_controller.c").read_text()
    body = src[src.index("double example1_cbrt(double x)"):]
    magic = int(re.search(r"/ 3u \+ (0x[0-9A-F]+)ull", body).group(1), 16)
    c0, c1, c2 = map(float, re.search(r"\(([-0-9.e]+) \+ r \* \(([-0-9.e]+) \+ r \* ([-0-9.e]+)\)\)", body).groups())
    c3, c4 = map(float, re.search(r"\(r \* r \* r\) \* \(([-0-9.e]+) \+ r \* ([-0-9.e]+)\)", body).groups())
    x = np.exp2(np.linspace(-30.0, 30.0, 3_000_001))  # 60 binades: every exponent residue mod 3, densely
    t = (x.view(np.uint64) // np.uint64(3) + np.uint64(magic)).view(np.float64)
    root = np.cbrt(x)
    assert np.max(np.abs(t / root - 1.0)) < 0.033
    r = t**3 / x
    assert 0.9 < r.min() and r.max() < 1.1
    t1 = t * ((c0 + r * (c1 + r * c2)) + r**3 * (c3 + r * c4))
    first = np.max(np.abs(t1 / root - 1.0))
    assert first < 1e-7, first
    d = 3.0 * first + 1e-15  # |d| = |1 - (t1/root)^3| <= 3 |t1/root - 1| and then some
    assert 0.2 * d**3 < 1e-20
