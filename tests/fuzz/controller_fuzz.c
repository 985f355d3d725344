/*
 * libFuzzer target of NAME_control and NAME_step (tests/test_fuzz.py builds it for Example 1 with
 * clang -fsanitize=fuzzer,address,undefined). The first byte picks how the rest becomes inputs:
 * raw doubles (NaN, inf, subnormals, 1e308: the error paths), or values scaled into the ranges the
 * law works in (t in [0, 25], x_i in [-2, 2], theta_i in (0, 1e3], dt in (0, 0.1]: its body).
 * Any broken contract of the generated header aborts, which libFuzzer reports as a crash:
 * a code outside NAME_OK..NAME_ERR_NONFINITE, a non-finite u or theta_dot, an error without the
 * safe outputs, NAME_step disagreeing with NAME_control, or theta not > 0 (or moved on an error).
 */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "NAME_controller.h"

#define NV (2 + 2 * NAME_N) /* t, x, theta, dt */

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static double scaled(const uint8_t *p, double lo, double hi)
{
    uint16_t v;
    memcpy(&v, p, sizeof v);
    return lo + (hi - lo) * (double)v / 65535.0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    double v[NV];
    NAME_state s, before;
    NAME_real x[NAME_N], u, u_step, td[NAME_N];
    int i, rc, rc_step;
    if (size < 1) {
        return 0;
    }
    if (data[0] & 1) { /* raw doubles */
        if (size < 1 + sizeof v) {
            return 0;
        }
        memcpy(v, data + 1, sizeof v);
    } else { /* scaled into the working ranges */
        if (size < 1 + 2 * NV) {
            return 0;
        }
        v[0] = scaled(data + 1, 0.0, 25.0);
        for (i = 0; i < NAME_N; ++i) {
            v[1 + i] = scaled(data + 3 + 2 * i, -2.0, 2.0);
            v[1 + NAME_N + i] = scaled(data + 3 + 2 * (NAME_N + i), 1e-6, 1e3);
        }
        v[NV - 1] = scaled(data + 1 + 2 * (NV - 1), 1e-6, 0.1);
    }
    NAME_init(&s);
    for (i = 0; i < NAME_N; ++i) {
        x[i] = (NAME_real)v[1 + i];
        s.theta[i] = (NAME_real)v[1 + NAME_N + i];
    }
    rc = NAME_control(&s, (NAME_real)v[0], x, &u, td);
    if (rc < NAME_OK || rc > NAME_ERR_NONFINITE || !isfinite(u)) {
        abort();
    }
    for (i = 0; i < NAME_N; ++i) {
        if (!isfinite(td[i]) || (rc != NAME_OK && td[i] != 0.0)) {
            abort();
        }
    }
    if (rc != NAME_OK && u != NAME_SAFE_U) {
        abort();
    }
    before = s;
    rc_step = NAME_step(&s, (NAME_real)v[0], x, (NAME_real)v[NV - 1], &u_step);
    if (!isfinite(u_step) || (rc_step != NAME_OK && u_step != NAME_SAFE_U)) {
        abort();
    }
    if (rc_step == NAME_OK) { /* the same evaluation as NAME_control, and theta stays > 0 */
        if (rc != NAME_OK || u_step != u) {
            abort();
        }
        for (i = 0; i < NAME_N; ++i) {
            if (!(s.theta[i] > 0.0) || !isfinite(s.theta[i])) {
                abort();
            }
        }
    } else if (memcmp(&before, &s, sizeof s) != 0) {
        abort();
    }
    return 0;
}
