/*
 * The integrator of the verification simulation: Dormand-Prince 5(4) with error control on the
 * weighted RMS norm, first-same-as-last stages, Hairer's stiffness test, and the check of every
 * accepted step (divergence; the bounds in sampled mode). Library code in the manner of acados'
 * integrators: NAME_sim.c pastes it after its spec part; the run loop (sim_runtime.c) calls
 * hons_sim_advance through the interface declared in sim_runtime.h.
 *
 * Prefix scheme and sections as in sim_runtime.h: "hons_" and "HONS_" are replaced by the spec's
 * name when the generator copies the "integrator" section; this preamble is not copied. With the
 * prefix substituted the file compiles on its own (tests/test_runtime.py).
 */
#include "sim_runtime.h" /* the head section, pasted above the spec part in NAME_sim.c */
#include "sim_structs.h" /* the struct fields, written from codegen/backends/c/sim_structs.py */

/* hons-runtime: integrator */
/* Dormand-Prince 5(4): nodes c, stages a, and the 5th-order weights b (the last row of a) */
static const double hons_dp_c[7] = {0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0};
static const double hons_dp_a[7][6] = {
    {0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
    {1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0},
    {3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0},
    {44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0},
    {19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0},
    {9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0.0},
    {35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0}};
/* b - b*: the embedded 4th-order error estimate */
static const double hons_dp_e[7] = {
    71.0 / 57600.0, 0.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0, 22.0 / 525.0, -1.0 / 40.0};

/* The check after every accepted step: divergence always, the bounds in sampled mode
 * (in continuous time the controller refuses a state outside its set, so no step ends there). */
static int hons_sim_check(const hons_sim_int *in, double t, const double *y)
{
    int i;
    hons_sim_result *r = in->r;
    for (i = 0; i < HONS_N; ++i) {
        if (!(fabs(y[i]) <= in->divergence)) {
            r->state = i + 1;
            return HONS_SIM_DIVERGENCE;
        }
    }
    for (i = HONS_N; i < in->n; ++i) {
        if (!isfinite(y[i])) {
            return HONS_SIM_NONFINITE;
        }
    }
    if (in->sampled) {
        double lo[HONS_N], hi[HONS_N];
        hons_sim_bounds(t, lo, hi);
        for (i = 0; i < HONS_N; ++i) {
            if (!(y[i] > lo[i] && y[i] < hi[i])) {
                r->state = i + 1;
                return HONS_SIM_BOUNDARY;
            }
        }
    }
    return HONS_SIM_COMPLETED;
}

double hons_sim_wrms(const double *err, const double *ya, const double *yb, int n, double rtol, double atol)
{
    double acc = 0.0;
    int i;
    for (i = 0; i < n; ++i) {
        const double scale = atol + rtol * fmax(fabs(ya[i]), fabs(yb[i]));
        const double q = err[i] / scale;
        acc += q * q;
    }
    return sqrt(acc / (double)n);
}

/* Advance y from ta to tb exactly (tb > ta), adapting *h. right_start: evaluate the first stage
 * just after ta (ta is a piece switch, the law to the right applies). Returns a status. */
int hons_sim_advance(hons_sim_int *in, double ta, double tb, double *y, double *h, int right_start)
{
    double k[7][HONS_SIM_NY];
    double ytmp[HONS_SIM_NY], ynew[HONS_SIM_NY], err[HONS_SIM_NY], ysti[HONS_SIM_NY];
    hons_sim_result *r = in->r;
    double t = ta;
    const int n = in->n;
    int i, s, j, rc, have_k1 = 0, last_fail = 0;
    while (t < tb) {
        double hh = *h, e, fac;
        int land = 0, failed = 0;
        const double floor_h = 1e-14 * fmax(1.0, fabs(t));
        if (r->steps + r->rejected >= in->max_steps) {
            r->t = t;
            return HONS_SIM_STEP_CAP;
        }
        if (((r->steps + r->rejected) & 255) == 0) {
            const time_t now = time(NULL);
            if (difftime(now, in->started) > in->max_wall_s) {
                r->t = t;
                return HONS_SIM_WALL_CAP;
            }
            if (in->progress && difftime(now, in->reported) >= 1.0) {
                in->reported = now;
                in->progress(in->progress_ctx, t, r->steps);
            }
        }
        if (hh >= tb - t) {
            hh = tb - t;
            land = 1;
        }
        if (!have_k1) {
            const double ts = (right_start && t <= ta) ? nextafter(t, tb) : t; /* t <= ta: still at ta */
            r->rhs_evals += 1;
            rc = in->f(in->ctx, ts, y, k[0]);
            if (rc != 0) {
                r->t = t;
                r->h = hh;
                return rc == HONS_ERR_CONSTRAINT ? HONS_SIM_BOUNDARY : HONS_SIM_NONFINITE;
            }
            have_k1 = 1;
        }
        for (s = 1; s < 7 && !failed; ++s) {
            for (i = 0; i < n; ++i) {
                double acc = 0.0;
                for (j = 0; j < s; ++j) {
                    acc += hons_dp_a[s][j] * k[j][i];
                }
                ytmp[i] = y[i] + hh * acc;
            }
            for (i = 0; i < n; ++i) {
                if (s == 5) {
                    ysti[i] = ytmp[i];
                } else if (s == 6) {
                    ynew[i] = ytmp[i];
                }
            }
            r->rhs_evals += 1;
            rc = in->f(in->ctx, land && s >= 5 ? tb : t + hons_dp_c[s] * hh, ytmp, k[s]);
            if (rc != 0) {
                failed = 1;
                last_fail = rc;
            }
        }
        if (failed) {
            /* a trial stage left the set where the law (or the plant) is defined: shrink */
            r->rejected += 1;
            *h = 0.25 * hh;
            if (*h < floor_h) {
                r->t = t;
                r->h = *h;
                return last_fail == HONS_ERR_CONSTRAINT ? HONS_SIM_BOUNDARY : HONS_SIM_STALL;
            }
            continue;
        }
        for (i = 0; i < n; ++i) {
            double acc = 0.0;
            for (s = 0; s < 7; ++s) {
                acc += hons_dp_e[s] * k[s][i];
            }
            err[i] = hh * acc;
        }
        e = hons_sim_wrms(err, y, ynew, n, in->rtol, in->atol);
        if (!isfinite(e)) {
            e = 1e10;
        }
        fac = e > 0.0 ? 0.9 * pow(e, -0.2) : 5.0;
        if (e <= 1.0) {
            double stnum = 0.0, stden = 0.0;
            for (i = 0; i < n; ++i) { /* Hairer's stiffness test: h |lambda| from the last two stages */
                stnum += (k[6][i] - k[5][i]) * (k[6][i] - k[5][i]);
                stden += (ynew[i] - ysti[i]) * (ynew[i] - ysti[i]);
            }
            if (stden > 0.0 && hh * hh * stnum > 3.25 * 3.25 * stden) {
                r->stiff += 1;
            }
            r->steps += 1;
            if (r->steps == 1 || hh < r->hmin) {
                r->hmin = hh;
            }
            if (hh > r->hmax) {
                r->hmax = hh;
            }
            t = land ? tb : t + hh;
            for (i = 0; i < n; ++i) {
                y[i] = ynew[i];
                k[0][i] = k[6][i]; /* first same as last */
            }
            rc = hons_sim_check(in, t, y);
            if (rc != HONS_SIM_COMPLETED) {
                r->t = t;
                r->h = hh;
                return rc;
            }
            if (!land || hh < *h) {
                *h = hh * fmin(5.0, fmax(0.2, fac));
            }
        } else {
            r->rejected += 1;
            *h = hh * fmax(0.2, fac);
            if (*h < floor_h) {
                r->t = t;
                r->h = *h;
                return HONS_SIM_STALL;
            }
        }
    }
    r->t = t;
    return HONS_SIM_COMPLETED;
}
