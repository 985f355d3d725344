"""The generated controller's x^(p/3), x^(p/5) and x^(p/7) (NAME_pow_third, NAME_pow_fifth,
NAME_pow_seventh) against libm's pow(x, p/3.0), pow(x, p/5.0) and pow(x, p/7.0), compiled with every C compiler here and run with and without
AVX2/FMA: within 1e-15 relative of pow over a dense sample of the whole range for every p they take,
within 7e-16 of the exact x^fl(p/q) (powl), and pow's own bits outside that range; the fifth and
seventh roots within 4e-16 (two ulp; measured one) of powl's over [2^-1000, 2^1000]. The correction constants
are recomputed with mpmath."""

from __future__ import annotations

import os
import re
import subprocess
from fractions import Fraction

import pytest

from hons_codegen.codegen.emit import generate
from hons_codegen.derive.load import load_spec
from tests.ctools import ROOT, c_compilers, compile_c

SPEC = ROOT / "benchmarks" / "synthetic_n20.yaml"  # Psi^(8/3), |e|^(5/3), Psi^(8/5), G^(3/5), G^(5/7) in its law
SEVENTHS = (1, 2, 3, 4, 5, 6, 8, 9, 10, 11, 12, 13)  # x^n root7(x^j), n <= 1

DRIVER = r"""
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "synth20_controller.c"

static double rel(double a, double b) { return fabs(a - b) / fabs(b); }

typedef double (*pow_fn)(double, int);

static void run(const char *name, pow_fn f, double q, const int *ps, int nps, double lo_e, double hi_e)
{
    const long n = 1000000;
    /* outside [2^lo_e, 2^hi_e], and not a positive number: pow's own answer, the same bits */
    const double odd[] = {0.0, -0.0, 0x1p-1074, 0x1p-1022, nextafter(exp2(lo_e), 0.0), nextafter(exp2(hi_e), HUGE_VAL),
                          1e300, HUGE_VAL, -HUGE_VAL, -1.0, (double)NAN};
    const double edge[] = {exp2(lo_e), nextafter(exp2(lo_e), 1.0), exp2(hi_e), nextafter(exp2(hi_e), 1.0), 1.0, 8.0,
                           0.125, 0x1.fffffffffffffp-1, 0x1.0000000000001p0, 1e-6, 1e6, 2.0, 3.0, 32.0};
    int k;
    for (k = 0; k < nps; ++k) {
        const int p = ps[k];
        const double a = (double)p / q;
        double worst_libm = 0.0, worst_exact = 0.0;
        long i, special = 0;
        for (i = 0; i < n; ++i) {
            /* the whole range log-uniform, [1e-6, 1e6] (errors, bounds) and [1, 4] (Psi near 2) densely */
            const double u = (double)i / (double)n;
            const double x = i % 3 == 0 ? exp2(lo_e + (hi_e - lo_e) * u)
                                        : (i % 3 == 1 ? 1e-6 * pow(1e12, u) : 1.0 + 3.0 * u);
            const double r = f(x, p);
            worst_libm = fmax(worst_libm, rel(r, pow(x, a)));
            worst_exact = fmax(worst_exact, rel(r, (double)powl((long double)x, (long double)a)));
        }
        for (i = 0; i < (long)(sizeof edge / sizeof edge[0]); ++i) {
            worst_libm = fmax(worst_libm, rel(f(edge[i], p), pow(edge[i], a)));
        }
        for (i = 0; i < (long)(sizeof odd / sizeof odd[0]); ++i) {
            const double r = f(odd[i], p), b = pow(odd[i], a);
            special += memcmp(&r, &b, sizeof r) != 0;
        }
        printf("%s %d %.6g %.6g %ld\n", name, p, worst_libm, worst_exact, special);
    }
}

int main(void)
{
    const int thirds[] = {2, 4, 5, 7, 8}, fifths[] = {1, 2, 3, 4, 6, 7, 8, 9};
    const int sevenths[] = {1, 2, 3, 4, 5, 6, 8, 9, 10, 11, 12, 13};
    double worst_root = 0.0, worst_root7 = 0.0;
    long i;
    run("third", synth20_pow_third, 3.0, thirds, 5, -360.0, 360.0);
    run("fifth", synth20_pow_fifth, 5.0, fifths, 8, -250.0, 250.0);
    run("seventh", synth20_pow_seventh, 7.0, sevenths, 12, -160.0, 160.0);
    for (i = 0; i < 2000000; ++i) { /* the fifth root alone over its whole range */
        const double y = exp2(-1000.0 + 2000.0 * (double)i / 2000000.0);
        worst_root = fmax(worst_root, rel(synth20_root5(y), (double)powl((long double)y, 1.0L / 5.0L)));
        worst_root7 = fmax(worst_root7, rel(synth20_root7(y), (double)powl((long double)y, 1.0L / 7.0L)));
    }
    printf("root7 %.6g\n", worst_root7);
    printf("root5 %.6g\n", worst_root);
    return 0;
}
"""


@pytest.fixture(scope="module")
def source(tmp_path_factory):
    out = tmp_path_factory.mktemp("pow-roots")
    generate(load_spec(SPEC), out)
    return out


@pytest.mark.parametrize("cc", c_compilers())
@pytest.mark.parametrize("opt", ["-O0", "-O2"])
def test_pow_roots_are_libm_pow_to_1e_15(cc, opt, source, tmp_path):
    (tmp_path / "driver.c").write_text(DRIVER)
    exe = compile_c([tmp_path / "driver.c"], tmp_path / "driver", flags=[opt, "-I", str(source), "-lm",
                                                                        "-Wno-missing-prototypes"], cc=cc)
    for env in ({}, {"GLIBC_TUNABLES": "glibc.cpu.hwcaps=-AVX2,-FMA"}):
        out = subprocess.run([str(exe)], capture_output=True, text=True, check=True, env={**os.environ, **env})
        lines = out.stdout.splitlines()
        assert lines[-1].startswith("root5 ") and float(lines[-1].split()[1]) < 4e-16, (cc, opt, env, out.stdout)
        assert lines[-2].startswith("root7 ") and float(lines[-2].split()[1]) < 4e-16, (cc, opt, env, out.stdout)
        rows = [line.split() for line in lines[:-2]]
        assert [(r[0], int(r[1])) for r in rows] == ([("third", p) for p in (2, 4, 5, 7, 8)]
                                                     + [("fifth", p) for p in (1, 2, 3, 4, 6, 7, 8, 9)]
                                                     + [("seventh", p) for p in SEVENTHS]), out.stdout
        for helper, p, worst_libm, worst_exact, special in rows:
            # the bound of the comments: the form 5e-16 of x^(p/q), the correction's rounding 1.1e-16, L's
            # error 1e-17; pow itself is within about 1.2e-16 of x^fl(p/q)
            assert float(worst_exact) < 7e-16, (cc, opt, env, p, out.stdout)
            assert float(worst_libm) < 1e-15, (cc, opt, env, p, out.stdout)
            if helper == "seventh":  # the template's bound for the sevenths: 6.2e-16 (measured 4.44e-16)
                assert float(worst_libm) < 6.2e-16, (cc, opt, env, p, out.stdout)
            assert int(special) == 0, (cc, opt, env, p, out.stdout)


@pytest.mark.parametrize(("helper", "q", "ps"), [("third", 3, (2, 4, 5, 7, 8)), ("fifth", 5, (1, 2, 3, 4, 6, 7, 8, 9)),
                                                 ("seventh", 7, SEVENTHS)])
def test_pow_root_constants_are_delta_ln2(source, helper, q, ps):
    """slope[p] = delta_p ln 2 2^-52 and offset[p] = delta_p ln 2 1023, delta_p = fl(p/q) - p/q exactly,
    recomputed with fractions and mpmath from the text of the generated C."""
    import mpmath

    src = (source / "synth20_controller.c").read_text()
    src = src[src.index(f"double synth20_pow_{helper}(double x, int p)"):]
    tables = {}
    for name in ("slope", "offset"):
        body = re.search(rf"static const double {name}\[(\d+)\] = \{{ ([^}}]*) \}};", src)
        tables[name] = [float(v) for v in body.group(2).split(",")]
        assert int(body.group(1)) == len(tables[name]) == max(ps) + 1
    mpmath.mp.prec = 200
    ln2 = mpmath.log(2)
    for p in range(max(ps) + 1):
        delta = Fraction(p / q) - Fraction(p, q)  # p / q is the double nearest p/q
        if p not in ps:
            assert tables["slope"][p] == 0.0 and tables["offset"][p] == 0.0
            continue
        assert delta != 0 and abs(delta) < Fraction(3, 2 * 10**16)
        d = mpmath.mpf(delta.numerator) / delta.denominator
        assert tables["slope"][p] == float(d * ln2 / mpmath.mpf(2) ** 52)
        assert tables["offset"][p] == float(d * ln2 * 1023)


def test_pow_roots_printed_for_thirds_fifths_and_sevenths_only(source, tmp_path):
    """The law calls them for x^(8/3), |e|^(5/3), Psi^(8/5), G^(3/5) and G^(5/7), keeps pow for the other
    exponents, and a float controller keeps powf (the seeded roots are double only)."""
    src = (source / "synth20_controller.c").read_text()
    assert "synth20_pow_third(Psi_1, 8)" in src and "synth20_pow_third(fabs(e_2), 5)" in src
    assert "synth20_pow_fifth(Psi_2, 8)" in src and "synth20_pow_fifth(G_1, 3)" in src
    assert "synth20_pow_seventh(G_4, 5)" in src and re.search(r"pow\([^;]*, \d+\.0/7\.0\)", src) is None
    assert re.search(r"pow\([^;]*, \d+\.0/3\.0\)", src) is None
    assert re.search(r"pow\([A-Za-z_0-9()]*, [01]\.\d\)", src) is None  # 1.6, 0.6: p/5 printed as decimals
    assert "pow(fabs(e_1), 22.0/15.0)" in src and "pow(G_6, 7.0/9.0)" in src
    text = SPEC.read_text().replace("name: synth20", "name: synth20\ncodegen: {real: float}")
    (tmp_path / "f.yaml").write_text(text)
    generate(load_spec(tmp_path / "f.yaml"), tmp_path / "f")
    fsrc = (tmp_path / "f" / "synth20_controller.c").read_text()
    assert "pow_third" not in fsrc and "pow_fifth" not in fsrc and "pow_seventh" not in fsrc and "pow_sq" not in fsrc
    assert "powf(Psi_1, 8.0F/3.0F)" in fsrc and "powf(Psi_2, 1.6F)" in fsrc


SQ_DRIVER = r"""
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "synth20_controller.c"

static double rel(double a, double b) { return fabs(a - b) / fabs(b); }

int main(void)
{
    /* a = p/q of the law's kind (odd q: 2a is no integer) and 29/21, the pair of synth20 */
    const double as[][2] = {{29.0, 21.0}, {1.0, 7.0}, {5.0, 7.0}, {11.0, 15.0}, {28.0, 15.0}, {89.0, 75.0},
                            {20.0, 19.0}, {7.0, 9.0}, {33.0, 29.0}, {3.0, 2.0}};
    const double odd[] = {0.0, -0.0, 0x1p-1074, 0x1p-1022, 1e-300, 1e300, 0x1p1023, HUGE_VAL, (double)NAN};
    int k;
    for (k = 0; k < (int)(sizeof as / sizeof as[0]); ++k) {
        const double a = as[k][0] / as[k][1], a2 = 2.0 * as[k][0] / as[k][1];
        const long n = 1000000;
        double worst_libm = 0.0, worst_exact = 0.0;
        long i, special = 0;
        for (i = 0; i < n; ++i) {
            const double u = (double)i / (double)n;
            const double x = i % 3 == 0 ? exp2(-360.0 + 720.0 * u) : (i % 3 == 1 ? 1e-6 * pow(1e12, u) : 3.0 * u);
            const double y = pow(x, a);
            if (!(y >= 0x1p-511 && y <= 0x1p511)) {
                continue; /* the fallback, below */
            }
            worst_libm = fmax(worst_libm, rel(synth20_pow_sq(y, x, a2), pow(x, a2)));
            worst_exact = fmax(worst_exact, rel(synth20_pow_sq(y, x, a2), (double)powl((long double)x, (long double)a2)));
        }
        for (i = 0; i < (long)(sizeof odd / sizeof odd[0]); ++i) {
            const double y = pow(odd[i], a), r = synth20_pow_sq(y, odd[i], a2), b = pow(odd[i], a2);
            if (y >= 0x1p-511 && y <= 0x1p511) {
                worst_libm = fmax(worst_libm, rel(r, b));
            } else {
                special += memcmp(&r, &b, sizeof r) != 0; /* the fallback: pow's bits */
            }
        }
        printf("%g %d %.6g %.6g %ld\n", as[k][0], (int)(a2 == 2.0 * a), worst_libm, worst_exact, special);
    }
    return 0;
}
"""


@pytest.mark.parametrize("cc", c_compilers())
@pytest.mark.parametrize("opt", ["-O0", "-O2"])
def test_pow_sq_is_libm_pow_to_1e_15(cc, opt, source, tmp_path):
    """NAME_pow_sq(pow(x, a), x, 2a), the square of a power the law takes anyway, against pow(x, 2a):
    within the comment's 7.7e-16 (two pows of 1 ulp; 4.6e-16 for glibc's 0.52: measured 4.3e-16) relative
    over x in [2^-360, 2^360] and [1e-6, 1e6], [0, 3] densely, within 6.6e-16 of powl's x^fl(2a) (5.5e-16
    for a pow of 1 ulp, and the reference's rounding), pow's own bits where y^2 would leave the normal
    doubles (0, subnormals, huge values, inf, NaN); fl(2a) = 2 fl(a)."""
    (tmp_path / "sq.c").write_text(SQ_DRIVER)
    exe = compile_c([tmp_path / "sq.c"], tmp_path / "sq", flags=[opt, "-I", str(source), "-lm",
                                                                "-Wno-missing-prototypes"], cc=cc)
    for env in ({}, {"GLIBC_TUNABLES": "glibc.cpu.hwcaps=-AVX2,-FMA"}):
        out = subprocess.run([str(exe)], capture_output=True, text=True, check=True, env={**os.environ, **env})
        rows = [line.split() for line in out.stdout.splitlines()]
        assert len(rows) == 10, out.stdout
        for p, doubled, worst_libm, worst_exact, special in rows:
            assert doubled == "1" and int(special) == 0, (cc, opt, env, p, out.stdout)
            assert 0.0 < float(worst_libm) < 7.7e-16 and float(worst_exact) < 6.6e-16, (cc, opt, env, p, out.stdout)


def test_pow_sq_printed_for_the_ratio_two_pair_only(source):
    """synth20's |e_6|^(58/21) in (44) and |e_6|^(29/21) in (54) (and e_16's): one pow, into a name
    declared before the first, the other its square; no other power shares, and the Python
    controller keeps both powers."""
    src = (source / "synth20_controller.c").read_text()
    for i in (6, 16):
        decl = f"pow(fabs(e_{i}), 29.0/21.0);"
        assert src.count(decl) == 1 and f"pow(fabs(e_{i}), 58.0/21.0)" not in src
        name = src[:src.index(decl)].rsplit("const synth20_real ", 1)[1].split(" = ")[0]
        assert f"e2k_{i} = synth20_pow_sq({name}, fabs(e_{i}), 58.0/21.0);" in src
        assert f"inv_omega2_{i}*{name} - s->theta[{i - 1}];" in src
        assert src.index(decl) < src.index(f"e2k_{i} = ")
    assert src.count("synth20_pow_sq(") == 3  # the helper and its two calls
    py = (source / "synth20_controller.py").read_text()
    assert py.count("58/21") + py.count("58.0/21.0") >= 2 and "pow_sq" not in py


def test_pow_sq_name_no_statement_prints_is_not_declared(tmp_path, monkeypatch):
    """A shared name whose power no statement prints through it (here a pair the writer is told of,
    |e|^(1/11) and |e|^(2/11), that no statement takes) is left out: no unused local under -Werror,
    and the real pairs stay."""
    import sympy as sp

    from hons_codegen.codegen.backends.c import statements

    real = statements.CLang.square_pairs
    told = []

    def with_a_ghost(self, stmts):
        pairs = real(self, stmts)
        if pairs:
            told.append(pairs[0])
            pairs = [*pairs, (pairs[0][0], pairs[0][1], sp.Rational(1, 11))]
        return pairs

    monkeypatch.setattr(statements.CLang, "square_pairs", with_a_ghost)
    generate(load_spec(SPEC), tmp_path)
    src = (tmp_path / "synth20_controller.c").read_text()
    assert len(told) == 2 and "11.0" not in src and "1/11" not in src
    assert src.count("const synth20_real pw_") == 2 and src.count("synth20_pow_sq(pw_") == 2
    compile_c([tmp_path / "synth20_controller.c"], tmp_path / "c.o", flags=["-O2", "-I", str(tmp_path)], kind="object")
