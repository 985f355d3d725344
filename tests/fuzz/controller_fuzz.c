/*
 * libFuzzer target of NAME_control and NAME_step (tests/test_fuzz.py builds it for Example 1 with
 * clang -fsanitize=fuzzer,address,undefined), in each generated form: the default; FUZZ_PARAMS
 * (codegen.runtime_params: the NAME_params record is fuzzed too, positive values scaled over
 * 1e-300..1e6 or raw); FUZZ_CALLER (--caller-signals for y_d and every bound: NAME_inputs fuzzed);
 * and the float build (NAME_real is float; the values are rounded to it). The first byte picks how the rest becomes inputs:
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

#ifdef FUZZ_PARAMS
#define NP (sizeof(NAME_params) / sizeof(NAME_real)) /* the record is reals only: per-step arrays, scalars */
#define MAX_CODE NAME_ERR_PARAMS
#else
#define NP 0
#endif
#ifdef FUZZ_CALLER
#define NI (sizeof(NAME_inputs) / sizeof(NAME_real))
#define MAX_CODE NAME_ERR_SIGNALS
#define IN_ARG , &in
#else
#define NI 0
#define IN_ARG
#endif
#ifndef MAX_CODE
#define MAX_CODE NAME_ERR_NONFINITE
#endif
#define NB (2 + 2 * NAME_N)     /* t, x, theta, dt */
#define NV (NB + NP + NI)       /* then the parameters, then the caller's signals */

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
#ifdef FUZZ_PARAMS
    NAME_params prm;
    NAME_real *pv = (NAME_real *)(void *)&prm;
#endif
#ifdef FUZZ_CALLER
    NAME_inputs in;
    NAME_real *iv = (NAME_real *)(void *)&in;
#endif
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
        v[NB - 1] = scaled(data + 1 + 2 * (NB - 1), 1e-6, 0.1);
        for (i = NB; i < (int)(NB + NP); ++i) { /* parameters: positive, 1e-300 .. 1e6 */
            v[i] = pow(10.0, scaled(data + 1 + 2 * i, -300.0, 6.0));
        }
        for (i = (int)(NB + NP); i < (int)NV; ++i) { /* signals: y_d^(k), L_i, H_i around the law's ranges */
            v[i] = scaled(data + 1 + 2 * i, -3.0, 3.0);
        }
    }
    NAME_init(&s);
#ifdef FUZZ_PARAMS
    for (i = 0; i < (int)NP; ++i) {
        pv[i] = (NAME_real)v[NB + i];
    }
    NAME_init_params(&s, &prm);
#endif
#ifdef FUZZ_CALLER
    for (i = 0; i < (int)NI; ++i) {
        iv[i] = (NAME_real)v[NB + NP + i];
    }
#endif
    for (i = 0; i < NAME_N; ++i) {
        x[i] = (NAME_real)v[1 + i];
        s.theta[i] = (NAME_real)v[1 + NAME_N + i];
    }
    rc = NAME_control(&s, (NAME_real)v[0], x IN_ARG, &u, td);
    if (rc < NAME_OK || rc > MAX_CODE || !isfinite(u)) {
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
    rc_step = NAME_step(&s, (NAME_real)v[0], x IN_ARG, (NAME_real)v[NB - 1], &u_step);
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
