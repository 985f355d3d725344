"""Single precision and undefined behaviour: the float build is clean under -Wdouble-promotion
and tracks the double build; a sanitizer build survives hostile inputs with defined outputs."""

from __future__ import annotations

import re
import subprocess

import numpy as np
import pytest

from hons_codegen.codegen.emit import generate
from hons_codegen.derive.load import load_spec
from tests.ctools import EXAMPLES, ROOT, check_codegen, compile_c
from tests.reference_law import ex1_bounds, ex1_params, ex1_yd, reference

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


def test_float_build_is_single_precision_and_tracks_double():
    rng = np.random.default_rng(7)
    points = []
    for _ in range(300):
        t = float(rng.uniform(0, 20))
        (l1, h1), (l2, h2) = ex1_bounds(t)
        x = [l1 + (h1 - l1) * float(rng.uniform(0.3, 0.7)), l2 + (h2 - l2) * float(rng.uniform(0.3, 0.7))]
        points.append((t, x, [float(v) for v in rng.uniform(0.5, 5, 2)]))
    # -Wdouble-promotion (in the strict set) turns any double literal or call into an error; every
    # point must succeed and agree with the double reference (and the Python) to 1e-3 max(|u|, 1)
    checked = check_codegen(EXAMPLES / "example1.yaml", points, reference(ex1_params(), ex1_bounds, ex1_yd, scaled=False),
                            real="float", rtol=1e-3, atol=1e-3, min_compared=len(points))
    src = checked.files["example1_controller.c"]
    assert "typedef float example1_real;" in checked.files["example1_controller.h"]
    assert "cbrtf(" in src and "exp2f(" in src and "sqrtf(" in src
    code = re.sub(r"/\*.*?\*/", "", src, flags=re.S)
    assert not re.search(r"\b(pow|sqrt|cbrt|exp2|exp|sin|cos|fabs)\(", code), "a double math call in the float build"
