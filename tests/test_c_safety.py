"""Single precision and undefined behaviour: the float build is clean under -Wdouble-promotion
and tracks the double build; a sanitizer build survives hostile inputs with defined outputs."""

from __future__ import annotations

import ctypes
import math
import subprocess

import numpy as np
import pytest

from hons_codegen.codegen.emit import generate
from hons_codegen.spec.loader import load_spec
from tests.ctools import EXAMPLES, ROOT, CController, build_controller, compile_c

DRIVER = r"""
#include <math.h>
#include <stdio.h>
#include "NAME_controller.h"

int main(void)
{
    static const double probes[] = {0.0, 0.1, -0.1, 0.49, -0.99, 1.4, 5.0, -5.0, 1e-300, -1e-300, 1e300,
                                    -1e300, HUGE_VAL, -HUGE_VAL, NAN};
    const int np = (int)(sizeof probes / sizeof probes[0]);
    static const double times[] = {0.0, 1e-9, 2.5, 4.999999, 5.0, 5.000000001, 7.3, 19.99, 1e6, -1.0, NAN};
    const int nt = (int)(sizeof times / sizeof times[0]);
    static const double thetas[] = {3.0, 1e-12, 1e300, 0.0, -1.0, NAN};
    const int nth = (int)(sizeof thetas / sizeof thetas[0]);
    long calls = 0, bad = 0;
    int a, b, k, m, i;
    for (k = 0; k < nt; ++k)
        for (a = 0; a < np; ++a)
            for (b = 0; b < np; ++b)
                for (m = 0; m < nth; ++m) {
                    NAME_state s;
                    NAME_real x[NAME_N], u, td[NAME_N];
                    int rc;
                    NAME_init(&s);
                    s.theta[0] = (NAME_real)thetas[m];
                    for (i = 0; i < NAME_N; ++i) x[i] = (NAME_real)((i % 2) ? probes[b] : probes[a]);
                    rc = NAME_control(&s, (NAME_real)times[k], x, &u, td);
                    ++calls;
                    if (!isfinite(u)) ++bad;
                    for (i = 0; i < NAME_N; ++i) if (!isfinite(td[i])) ++bad;
                    if (rc != 0 && u != NAME_SAFE_U) ++bad;
                    rc = NAME_step(&s, (NAME_real)times[k], x, (NAME_real)0.01, &u);
                    if (!isfinite(u) || (rc != 0 && u != NAME_SAFE_U)) ++bad;
                    for (i = 0; i < NAME_N; ++i) if (rc == 0 && !(s.theta[i] > 0)) ++bad;
                }
    printf("%ld %ld\n", calls, bad);
    return bad != 0;
}
"""


@pytest.mark.parametrize("spec_path", [EXAMPLES / "example1.yaml", ROOT / "tests" / "specs" / "general.yaml"],
                         ids=["example1", "general"])
def test_sanitizers_and_safe_outputs(spec_path, tmp_path):
    spec = load_spec(spec_path)
    gen = tmp_path / "gen"
    generate(spec, gen)
    upper = spec.name.upper()
    driver = DRIVER.replace("NAME_N", f"{upper}_N").replace("NAME_SAFE_U", f"{upper}_SAFE_U").replace("NAME", spec.name)
    (gen / "driver.c").write_text(driver)
    exe = compile_c([gen / "driver.c", gen / f"{spec.name}_controller.c"], gen / "driver",
                    ["-O1", "-g", "-fsanitize=undefined,address", "-fno-sanitize-recover=all",
                     "-Wno-conversion", "-Wno-double-promotion", "-Wno-missing-prototypes", f"-I{gen}"])
    proc = subprocess.run([str(exe)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "runtime error" not in proc.stderr
    calls, bad = map(int, proc.stdout.split())
    assert calls > 10000 and bad == 0


def test_float_build_is_single_precision_and_tracks_double(tmp_path):
    text = (EXAMPLES / "example1.yaml").read_text().replace("name: example1", "name: ex1f")
    text += "codegen:\n  real: float\n"
    fspec = tmp_path / "ex1f.yaml"
    fspec.write_text(text)
    spec_f = load_spec(fspec)
    gen = tmp_path / "ex1f"
    generate(spec_f, gen)
    src = (gen / "ex1f_controller.c").read_text()
    assert "typedef float ex1f_real;" in (gen / "ex1f_controller.h").read_text()
    assert "powf(" in src and "sqrtf(" in src and " pow(" not in src and " sqrt(" not in src
    # -Wdouble-promotion (in the strict set) turns any double literal or call into an error
    so = compile_c([gen / "ex1f_controller.c"], gen / "libex1f.so", ["-O2"], shared=True)
    cf = CController(ctypes.CDLL(str(so)), "ex1f", 2, ctypes.c_float)
    _, cd, _ = build_controller(EXAMPLES / "example1.yaml", tmp_path / "d")
    rng = np.random.default_rng(7)
    worst = 0.0
    for _ in range(300):
        t = float(rng.uniform(0, 20))
        l1, h1 = -0.2 * 2 ** (-0.3 * t) + 0.5 * math.sin(t) - 0.75, 0.3 * 2 ** (-0.3 * t) + 0.5 * math.sin(t) + 0.5
        l2, h2 = -1 - 0.2 * math.sin(t + 5), 1.5 - 2 ** (-0.3 * t)
        x = [l1 + (h1 - l1) * float(rng.uniform(0.3, 0.7)), l2 + (h2 - l2) * float(rng.uniform(0.3, 0.7))]
        th = [float(v) for v in rng.uniform(0.5, 5, 2)]
        rcf, uf, _ = cf.control(cf.state(th), t, x)
        rcd, ud, _ = cd.control(cd.state(th), t, x)
        assert rcf == rcd == 0
        worst = max(worst, abs(uf - ud) / max(abs(ud), 1.0))
    assert worst < 1e-3, worst
