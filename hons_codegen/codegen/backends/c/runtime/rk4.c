/*
 * The fixed-step integrator of the sampled loop: the classical fourth-order Runge-Kutta method,
 * a fixed number of steps per sample, u held. It has no error estimate of its own: the robust
 * evaluator uses it only after it agreed with the adaptive Dormand-Prince method (dopri5.c) on
 * calibration cases to a stated tolerance, and keeps the adaptive one where it did not.
 * Four plant evaluations a step instead of DOPRI5's seven, and the bounds are left to the run
 * loop, which evaluates them once per sample.
 *
 * Prefix scheme and sections as in sim_runtime.h; with the prefix substituted the file compiles
 * on its own (tests/test_runtime.py).
 */
#include "sim_runtime.h" /* the head section, pasted above the spec part in NAME_sim.c */
#include "sim_structs.h" /* the struct fields, written from codegen/backends/c/sim_structs.py */

/* hons-runtime: fixed */
/* Advance the plant state y (length HONS_N) from ta to tb in m equal RK4 steps. Returns a status:
 * HONS_SIM_NONFINITE when the plant is not finite, HONS_SIM_DIVERGENCE beyond the limit; the bounds
 * are not checked here (the run loop checks them at the sample). */
int hons_sim_rk4(hons_sim_int *in, double ta, double tb, double *y, int m)
{
    double k1[HONS_N], k2[HONS_N], k3[HONS_N], k4[HONS_N], yt[HONS_N];
    hons_sim_result *r = in->r;
    const double h = (tb - ta) / (double)m;
    int s, i;
    for (s = 0; s < m; ++s) {
        const double t = s + 1 == m ? tb - h : ta + (double)s * h;
        int rc = in->f(in->ctx, t, y, k1);
        for (i = 0; i < HONS_N && rc == 0; ++i) {
            yt[i] = y[i] + 0.5 * h * k1[i];
        }
        rc = rc != 0 ? rc : in->f(in->ctx, t + 0.5 * h, yt, k2);
        for (i = 0; i < HONS_N && rc == 0; ++i) {
            yt[i] = y[i] + 0.5 * h * k2[i];
        }
        rc = rc != 0 ? rc : in->f(in->ctx, t + 0.5 * h, yt, k3);
        for (i = 0; i < HONS_N && rc == 0; ++i) {
            yt[i] = y[i] + h * k3[i];
        }
        rc = rc != 0 ? rc : in->f(in->ctx, s + 1 == m ? tb : t + h, yt, k4);
        r->rhs_evals += 4;
        if (rc != 0) {
            r->t = t;
            r->h = h;
            return HONS_SIM_NONFINITE;
        }
        for (i = 0; i < HONS_N; ++i) {
            y[i] += h * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]) / 6.0;
            if (!(fabs(y[i]) <= in->divergence)) {
                r->state = i + 1;
                r->t = s + 1 == m ? tb : t + h;
                return isfinite(y[i]) ? HONS_SIM_DIVERGENCE : HONS_SIM_NONFINITE;
            }
        }
        r->steps += 1;
    }
    r->hmin = r->hmax = h;
    r->t = tb;
    return HONS_SIM_COMPLETED;
}
