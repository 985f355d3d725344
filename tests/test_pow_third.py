"""The generated controller's x^(p/3) (NAME_pow_third) against libm's pow(x, p/3.0), compiled with
every C compiler here and run with and without AVX2/FMA: within 1e-15 relative of pow over a dense
sample of its whole range for every p it takes, within 7e-16 of the exact x^fl(p/3) (powl), and
pow's own bits outside that range. Its correction constants are recomputed here with mpmath."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from fractions import Fraction

import pytest

from hons_codegen.codegen.emit import generate
from hons_codegen.derive.load import load_spec
from tests.ctools import ROOT, compile_c

SPEC = ROOT / "benchmarks" / "synthetic_n20.yaml"  # Psi^(8/3) and |e|^(5/3) in its law

DRIVER = r"""
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "synth20_controller.c"

static double rel(double a, double b) { return fabs(a - b) / fabs(b); }

int main(void)
{
    const int ps[] = {2, 4, 5, 7, 8};
    const long n = 1000000;
    /* outside [2^-360, 2^360], and not a positive number: pow's own answer, the same bits */
    const double odd[] = {0.0, -0.0, 0x1p-1074, 0x1p-1022, 0x1.fffffffffffffp-361, 0x1.0000000000001p360, 1e300,
                          HUGE_VAL, -HUGE_VAL, -1.0, (double)NAN};
    const double edge[] = {0x1p-360, 0x1.0000000000001p-360, 0x1p360, 0x1.fffffffffffffp359, 1.0, 8.0, 0.125,
                           0x1.fffffffffffffp-1, 0x1.0000000000001p0, 1e-6, 1e6, 2.0, 3.0};
    int k;
    for (k = 0; k < 5; ++k) {
        const int p = ps[k];
        const double a = (double)p / 3.0;
        double worst_libm = 0.0, worst_exact = 0.0;
        long i, special = 0;
        for (i = 0; i < n; ++i) {
            /* the whole range log-uniform, [1e-6, 1e6] (errors, bounds) and [1, 4] (Psi near 2) densely */
            const double u = (double)i / (double)n;
            const double x = i % 3 == 0 ? exp2(-360.0 + 720.0 * u) : (i % 3 == 1 ? 1e-6 * pow(1e12, u) : 1.0 + 3.0 * u);
            const double r = synth20_pow_third(x, p);
            worst_libm = fmax(worst_libm, rel(r, pow(x, a)));
            worst_exact = fmax(worst_exact, rel(r, (double)powl((long double)x, (long double)a)));
        }
        for (i = 0; i < (long)(sizeof edge / sizeof edge[0]); ++i) {
            worst_libm = fmax(worst_libm, rel(synth20_pow_third(edge[i], p), pow(edge[i], a)));
        }
        for (i = 0; i < (long)(sizeof odd / sizeof odd[0]); ++i) {
            const double r = synth20_pow_third(odd[i], p), b = pow(odd[i], a);
            special += memcmp(&r, &b, sizeof r) != 0;
        }
        printf("%d %.6g %.6g %ld\n", p, worst_libm, worst_exact, special);
    }
    return 0;
}
"""


def _compilers() -> list[str]:
    found = [c for c in ("gcc", "clang") if shutil.which(c)]
    if os.environ.get("CI") and len(found) < 2:
        pytest.fail("CI must provide gcc and clang")
    return found or pytest.skip("no C compiler")


@pytest.fixture(scope="module")
def source(tmp_path_factory):
    out = tmp_path_factory.mktemp("pow-third")
    generate(load_spec(SPEC), out)
    return out


@pytest.mark.parametrize("cc", _compilers())
@pytest.mark.parametrize("opt", ["-O0", "-O2"])
def test_pow_third_is_libm_pow_to_1e_15(cc, opt, source, tmp_path):
    (tmp_path / "driver.c").write_text(DRIVER)
    exe = compile_c([tmp_path / "driver.c"], tmp_path / "driver", flags=[opt, "-I", str(source), "-lm",
                                                                        "-Wno-missing-prototypes"], cc=cc)
    for env in ({}, {"GLIBC_TUNABLES": "glibc.cpu.hwcaps=-AVX2,-FMA"}):
        out = subprocess.run([str(exe)], capture_output=True, text=True, check=True, env={**os.environ, **env})
        rows = [line.split() for line in out.stdout.splitlines()]
        assert [int(r[0]) for r in rows] == [2, 4, 5, 7, 8], out.stdout
        for p, worst_libm, worst_exact, special in rows:
            # the bound of the comment: the form 5e-16 of x^(p/3), the correction's rounding 1.1e-16, L's
            # error 1e-17; pow itself is within about 1.2e-16 of x^fl(p/3)
            assert float(worst_exact) < 7e-16, (cc, opt, env, p, out.stdout)
            assert float(worst_libm) < 1e-15, (cc, opt, env, p, out.stdout)
            assert int(special) == 0, (cc, opt, env, p, out.stdout)


def test_pow_third_constants_are_delta_ln2(source):
    """slope[p] = delta_p ln 2 2^-52 and offset[p] = delta_p ln 2 1023, delta_p = fl(p/3) - p/3 exactly,
    recomputed with fractions and mpmath from the text of the generated C."""
    import mpmath

    src = (source / "synth20_controller.c").read_text()
    tables = {}
    for name in ("slope", "offset"):
        body = re.search(rf"static const double {name}\[9\] = \{{ ([^}}]*) \}};", src).group(1)
        tables[name] = [float(v) for v in body.split(",")]
    mpmath.mp.prec = 200
    ln2 = mpmath.log(2)
    for p in range(9):
        delta = Fraction(p / 3) - Fraction(p, 3)  # p / 3 is the double nearest p/3
        if p not in (2, 4, 5, 7, 8):
            assert tables["slope"][p] == 0.0 and tables["offset"][p] == 0.0
            continue
        assert delta != 0 and abs(delta) < Fraction(3, 2 * 10**16)
        d = mpmath.mpf(delta.numerator) / delta.denominator
        assert tables["slope"][p] == float(d * ln2 / mpmath.mpf(2) ** 52)
        assert tables["offset"][p] == float(d * ln2 * 1023)


def test_pow_third_printed_for_thirds_only(source, tmp_path):
    """The law calls it for x^(8/3) and |e|^(5/3), keeps pow for the other exponents, and a float
    controller keeps powf (the seeded cube root is double only)."""
    src = (source / "synth20_controller.c").read_text()
    assert "synth20_pow_third(Psi_1, 8)" in src and "synth20_pow_third(fabs(e_2), 5)" in src
    assert re.search(r"pow\([^;]*, \d+\.0/3\.0\)", src) is None
    assert "pow(Psi_2, 1.6)" in src and "pow(fabs(e_1), 22.0/15.0)" in src
    text = SPEC.read_text().replace("name: synth20", "name: synth20\ncodegen: {real: float}")
    (tmp_path / "f.yaml").write_text(text)
    generate(load_spec(tmp_path / "f.yaml"), tmp_path / "f")
    fsrc = (tmp_path / "f" / "synth20_controller.c").read_text()
    assert "pow_third" not in fsrc and "powf(Psi_1, 8.0F/3.0F)" in fsrc
