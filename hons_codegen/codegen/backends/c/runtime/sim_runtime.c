/*
 * The verification-simulation runtime: the continuous-time and sampled-data run loops, the
 * right-hand sides that put the controller into the loop, the sinks and the command line.
 * Ordinary C99, copied into every NAME_sim.c after its spec part (plant, bounds, reference,
 * defaults) and the integrator (dopri5.c); it reaches both only through sim_runtime.h.
 *
 * Prefix scheme (as CasADi's runtime writes casadi_): identifiers are spelled with the
 * placeholder prefix "hons_", macros with "HONS_"; the generator replaces both, at the start of a
 * word, by the spec's name and its upper-case form when it copies a section. With the prefix
 * substituted the file compiles on its own against the headers included below (and the
 * controller's header), which the generator can write beside it (tests/test_runtime.py does).
 *
 * Sections: a comment line holding only "hons-runtime:" and a section name opens a section that
 * runs to the next such line. "oddpow" is pasted only when the printed plant calls it (the
 * printer records that); "body" always. This preamble is not pasted.
 */
#include "sim_runtime.h" /* the head section, pasted above the spec part in NAME_sim.c */
#include "sim_structs.h" /* the struct fields, written from codegen/backends/c/sim_structs.py */

/* hons-runtime: oddpow */
/* sign(x)|x|^r, as in the controller. */
double hons_sim_oddpow(double x, double r);
double hons_sim_oddpow(double x, double r)
{
    return copysign(pow(fabs(x), r), x);
}

/* hons-runtime: body */
int hons_sim_ncol(void)
{
    return HONS_SIM_NCOL;
}

void hons_sim_buffer_sink(void *ctx, const double *row, int ncol)
{
    hons_sim_buffer *b = (hons_sim_buffer *)ctx;
    int k;
    if (b->rows >= b->capacity) {
        return;
    }
    for (k = 0; k < ncol; ++k) {
        b->data[b->rows * (long)ncol + k] = row[k];
    }
    b->rows += 1;
}

/* ---------------------------------------------------------------- right-hand sides */

typedef struct {
    const hons_sim_options *o; /* the plant's parameters and disturbance */
    hons_state st; /* theta, filled from y (continuous) or advanced by hons_step (sampled) */
    double u;      /* continuous: u of the last evaluation; sampled: the held u */
    int code;      /* last failing controller code */
    int fault;     /* 1-based state the controller found outside its set */
} hons_sim_loop;

static int hons_sim_finite(const double *v, int n)
{
    int i;
    for (i = 0; i < n; ++i) {
        if (!isfinite(v[i])) {
            return 0;
        }
    }
    return 1;
}

/* d[x, theta]/dt with the controller inside the ODE. */
static int hons_sim_closed(void *ctx, double t, const double *y, double *dy)
{
    hons_sim_loop *lp = (hons_sim_loop *)ctx;
    hons_real xr[HONS_N];
    hons_signals sig;
    int i, rc;
    for (i = 0; i < HONS_N; ++i) {
        xr[i] = (hons_real)y[i];
        lp->st.theta[i] = (hons_real)y[HONS_N + i];
    }
    rc = hons_sim_evaluate(&lp->st, t, xr, &sig);
    if (rc != HONS_OK) {
        lp->code = rc;
        lp->fault = sig.fault_state;
        return rc;
    }
    hons_sim_plant(lp->o, t, y, (double)sig.u, dy);
    for (i = 0; i < HONS_N; ++i) {
        dy[HONS_N + i] = (double)sig.theta_dot[i];
    }
    if (!hons_sim_finite(dy, HONS_SIM_NY)) {
        return HONS_SIM_PLANT_NONFINITE;
    }
    lp->u = (double)sig.u;
    return 0;
}

/* dx/dt of the plant alone, u held (sampled data). */
static int hons_sim_open(void *ctx, double t, const double *y, double *dy)
{
    const hons_sim_loop *lp = (const hons_sim_loop *)ctx;
    hons_sim_plant(lp->o, t, y, lp->u, dy);
    return hons_sim_finite(dy, HONS_N) ? 0 : HONS_SIM_PLANT_NONFINITE;
}

/* ---------------------------------------------------------------- the run */

/* One output row. known: the controller's signals of this sample when the caller has them (the
 * sampled loop: evaluated at the measured state), else NULL and they are evaluated at x. */
static void hons_sim_row(hons_sim_sink sink, void *ctx, double t, const double *x, const hons_state *st,
                         double u, const hons_signals *known, hons_sim_result *r)
{
    double row[HONS_SIM_NCOL], lo[HONS_N], hi[HONS_N];
    hons_signals sig;
    int i;
    if (known != NULL) {
        sig = *known;
    } else {
        hons_real xr[HONS_N];
        for (i = 0; i < HONS_N; ++i) {
            xr[i] = (hons_real)x[i];
        }
        (void)hons_sim_evaluate(st, t, xr, &sig);
    }
    hons_sim_bounds(t, lo, hi);
    row[0] = t;
    for (i = 0; i < HONS_N; ++i) {
        row[1 + i] = x[i];
        row[1 + HONS_N + i] = (double)st->theta[i];
        row[3 + 2 * HONS_N + i] = (double)sig.e[i];
        row[3 + 3 * HONS_N + i] = (double)sig.alpha[i];
        row[3 + 4 * HONS_N + i] = lo[i];
        row[3 + 5 * HONS_N + i] = hi[i];
    }
    row[1 + 2 * HONS_N] = u;
    row[2 + 2 * HONS_N] = hons_sim_reference(t);
    r->rows += 1;
    r->t_row = t;
    if (sink) {
        sink(ctx, row, HONS_SIM_NCOL);
    }
}

/* The state nearest its bounds, for a report of where a run stopped. */
static void hons_sim_locate(hons_sim_result *r, double t, const double *x)
{
    double lo[HONS_N], hi[HONS_N];
    hons_sim_bounds(t, lo, hi);
    if (r->state == 0) {
        double best = HUGE_VAL;
        int i;
        for (i = 0; i < HONS_N; ++i) {
            const double m = fmin(x[i] - lo[i], hi[i] - x[i]);
            if (m < best) {
                best = m;
                r->state = i + 1;
            }
        }
    }
    if (r->state > 0) {
        r->value = x[r->state - 1];
        r->lower = lo[r->state - 1];
        r->upper = hi[r->state - 1];
    }
}

static int hons_sim_is_break(double t)
{
    int b;
    for (b = 0; b < hons_sim_nbreaks; ++b) {
        if (hons_sim_breaks[b] <= t && hons_sim_breaks[b] >= t) { /* equal, spelled without == */
            return 1;
        }
    }
    return 0;
}

static double hons_sim_next_break(double t)
{
    int b;
    for (b = 0; b < hons_sim_nbreaks; ++b) {
        if (hons_sim_breaks[b] > t) {
            return hons_sim_breaks[b];
        }
    }
    return HUGE_VAL;
}

/* The sampled loop's own measurements at one point (a sample, or the end or stop point), as
 * robust judges a run: the smallest distance to a finite bound, the points not strictly inside,
 * |x_1 - y_d| from error_after on, the largest |u| and, at samples, the time at the actuator limit. */
static void hons_sim_measure(const hons_sim_options *o, hons_sim_result *r, double t, const double *x,
                             const double *lo, const double *hi, double yd, double u, int sample)
{
    int i, outside = 0;
    for (i = 0; i < HONS_N; ++i) {
        const double below = x[i] - lo[i], above = hi[i] - x[i];
        const double m = below < above ? below : above; /* NaN when x is: then not inside */
        if (!(m > 0.0)) {
            outside = 1;
        }
        if (isfinite(m) && m < r->m_margin) {
            r->m_margin = m;
        }
    }
    r->m_outside += outside;
    if (t >= o->error_after - 1e-12) {
        const double e = fabs(x[0] - yd);
        r->m_err_max = e > r->m_err_max ? e : r->m_err_max;
        r->m_err_sq += e * e;
        r->m_err_n += 1;
    }
    if (fabs(u) > r->m_u_max) {
        r->m_u_max = fabs(u);
    }
    if (sample) {
        r->m_samples += 1;
        if (o->u_limit > 0.0 && fabs(u) >= o->u_limit * (1.0 - 1e-12)) {
            r->m_sat += 1;
        }
    }
    r->m_points += 1;
    r->t_measured = t;
}

int hons_sim_run(const hons_sim_options *o, hons_sim_sink sink, void *ctx, hons_sim_result *r)
{
    hons_sim_loop lp;
    hons_sim_int in;
    double y[HONS_SIM_NY];
    double h, t = 0.0;
    int i, status = HONS_SIM_COMPLETED;
    memset(r, 0, sizeof(*r));
    memset(&lp, 0, sizeof(lp));
    r->m_margin = HUGE_VAL;
    lp.o = o;
    hons_init(&lp.st);
#ifdef HONS_ERR_PARAMS
    if (o->design != NULL) { /* runtime design parameters: this run's candidate design */
        hons_init_params(&lp.st, (const hons_params *)o->design);
    }
#endif
    for (i = 0; i < HONS_N; ++i) {
        y[i] = o->x0[i];
        y[HONS_N + i] = (double)lp.st.theta[i];
    }
    in.f = o->dt > 0.0 ? hons_sim_open : hons_sim_closed;
    in.ctx = &lp;
    in.n = o->dt > 0.0 ? HONS_N : HONS_SIM_NY;
    in.rtol = o->rtol;
    in.atol = o->atol;
    in.max_wall_s = o->max_wall_s;
    in.divergence = o->divergence;
    in.max_steps = o->max_steps;
    in.started = time(NULL);
    in.reported = in.started;
    in.progress = o->progress;
    in.progress_ctx = o->progress_ctx;
    in.r = r;
    in.sampled = o->dt > 0.0;
    if (!(o->horizon > 0.0) || !(o->every > 0.0) || !(o->rtol > 0.0) || !(o->atol > 0.0) || o->dt < 0.0
        || o->delay < 0 || o->delay > HONS_SIM_MAX_DELAY || (o->method == HONS_SIM_RK4 && o->substeps < 1)
        || (o->method != HONS_SIM_RK4 && o->method != HONS_SIM_DOPRI5)) {
        return -1;
    }
    if (!in.sampled) {
        /* continuous time: from output time to output time, stopping at every piece switch */
        double d0[HONS_SIM_NY];
        if (hons_sim_closed(&lp, 0.0, y, d0) != 0) {
            r->state = lp.fault; /* r->code is set below */
            status = HONS_SIM_BOUNDARY;
        } else {
            long out_k = 1;
            const double dn = hons_sim_wrms(d0, y, y, HONS_SIM_NY, o->rtol, o->atol);
            h = dn > 0.0 ? fmin(o->every, 1e-2 / dn) : o->every;
            h = fmax(h, 1e-12);
            hons_sim_row(sink, ctx, 0.0, y, &lp.st, lp.u, NULL, r);
            while (status == HONS_SIM_COMPLETED && t < o->horizon) {
                double t_out = fmin((double)out_k * o->every, o->horizon);
                const double t_next = fmin(t_out, hons_sim_next_break(t));
                if (o->horizon - t_out < 1e-9 * o->every) {
                    t_out = o->horizon;
                }
                status = hons_sim_advance(&in, t, fmin(t_next, t_out), y, &h, hons_sim_is_break(t));
                t = r->t;
                if (status == HONS_SIM_COMPLETED && t >= t_out) {
                    (void)hons_sim_closed(&lp, t, y, d0);
                    hons_sim_row(sink, ctx, t, y, &lp.st, lp.u, NULL, r);
                    out_k += 1;
                }
            }
        }
        r->code = lp.code;
        if (status == HONS_SIM_BOUNDARY && lp.fault > 0) {
            r->state = lp.fault;
        }
    } else {
        /* sampled data: u and theta updated every dt by hons_step, plant integrated between */
        long k = 0;
        long row_k = 0; /* the next row is at row_k * every (a product: no drift from summing) */
        double pending[HONS_SIM_MAX_DELAY]; /* the u of the last `delay` samples, oldest first */
        double lo[HONS_N], hi[HONS_N], yd = 0.0;
        int have_bounds = 0; /* lo, hi, yd already hold the bounds and y_d at this sample (from the last step's end) */
        const int fixed = o->method == HONS_SIM_RK4;
        for (i = 0; i < HONS_SIM_MAX_DELAY; ++i) {
            pending[i] = (double)HONS_SAFE_U; /* before the first u arrives the actuator holds the safe u */
        }
        h = o->dt; /* not tied to the row spacing, so rows never change the trajectory */
        while (status == HONS_SIM_COMPLETED) {
            hons_real xr[HONS_N], ur = (hons_real)0;
            hons_signals sig;
            const double tk = (double)k * o->dt;
            double tk1 = (double)(k + 1) * o->dt;
            int rc;
            if (tk >= o->horizon - 1e-9 * o->dt) {
                t = o->horizon;
                break;
            }
            if (tk1 > o->horizon - 1e-9 * o->dt) {
                tk1 = o->horizon;
            }
            for (i = 0; i < HONS_N; ++i) { /* the measured state: x plus this sample's noise */
                const double nz = (o->noise != NULL && k < o->noise_rows) ? o->noise[k * HONS_N + i] : 0.0;
                xr[i] = (hons_real)(y[i] + o->noise_gain[i] * nz);
            }
            /* the period as the firmware passes it (the controller's step factors then stay
             * cached); the difference of the sample times only where the horizon cuts it */
            rc = hons_sim_step(&lp.st, tk, xr, tk1 < o->horizon ? o->dt : tk1 - tk, &sig);
            ur = sig.u;
            if (rc != HONS_OK) {
                r->code = rc;
                r->t = tk;
                r->state = sig.fault_state;
                status = rc == HONS_ERR_CONSTRAINT ? HONS_SIM_BOUNDARY : HONS_SIM_NONFINITE;
                break;
            }
            if (o->delay > 0) { /* a computation delay: apply the u computed `delay` samples ago */
                const double later = (double)ur;
                ur = (hons_real)pending[0];
                for (i = 0; i + 1 < o->delay; ++i) {
                    pending[i] = pending[i + 1];
                }
                pending[o->delay - 1] = later;
            }
            if (!have_bounds) {
                hons_sim_timed(tk, lo, hi, &yd);
            }
            hons_sim_measure(o, r, tk, y, lo, hi, yd, (double)ur, 1);
            if (sink != NULL && tk >= (double)row_k * o->every - 1e-9 * o->dt) {
                /* the row shows theta before this sample's update and the u held over it */
                hons_state before = lp.st;
                for (i = 0; i < HONS_N; ++i) {
                    before.theta[i] = (hons_real)y[HONS_N + i];
                }
                hons_sim_row(sink, ctx, tk, y, &before, (double)ur, &sig, r);
                while ((double)row_k * o->every <= tk + 1e-9 * o->dt) {
                    row_k += 1;
                }
            }
            lp.u = (double)ur;
            if (fixed) {
                /* fixed steps, then the bounds once at the sample's end (they serve the next sample too) */
                status = hons_sim_rk4(&in, tk, tk1, y, o->substeps);
                have_bounds = 0;
                if (status == HONS_SIM_COMPLETED) {
                    hons_sim_timed(tk1, lo, hi, &yd);
                    have_bounds = 1;
                    for (i = 0; i < HONS_N && status == HONS_SIM_COMPLETED; ++i) {
                        if (!(y[i] > lo[i] && y[i] < hi[i])) {
                            r->state = i + 1;
                            status = HONS_SIM_BOUNDARY;
                        }
                    }
                }
            } else {
                status = hons_sim_advance(&in, tk, tk1, y, &h, 0);
            }
            t = r->t;
            for (i = 0; i < HONS_N; ++i) {
                y[HONS_N + i] = (double)lp.st.theta[i];
            }
            k += 1;
        }
        if (status == HONS_SIM_COMPLETED) {
            /* the final row at the horizon */
            if (!have_bounds) {
                hons_sim_timed(t, lo, hi, &yd);
            }
            hons_sim_measure(o, r, t, y, lo, hi, yd, lp.u, 0);
            if (sink != NULL) {
                hons_sim_row(sink, ctx, t, y, &lp.st, lp.u, NULL, r);
            }
        } else if (r->m_points == 0 || r->t > r->t_measured) {
            /* the point where the run stopped (its state may be outside) */
            hons_sim_timed(r->t, lo, hi, &yd);
            hons_sim_measure(o, r, r->t, y, lo, hi, yd, lp.u, 0);
        }
    }
    r->t = status == HONS_SIM_COMPLETED ? o->horizon : r->t;
    if (status != HONS_SIM_COMPLETED) {
        /* one more row where the run stopped (the state may be outside its set; e, alpha are 0 then) */
        hons_state at = lp.st;
        for (i = 0; i < HONS_N; ++i) {
            at.theta[i] = in.sampled ? lp.st.theta[i] : (hons_real)y[HONS_N + i];
        }
        if (r->rows == 0 || r->t > r->t_row) {
            hons_sim_row(sink, ctx, r->t, y, &at, lp.u, NULL, r);
        }
        hons_sim_locate(r, r->t, y);
    }
    for (i = 0; i < HONS_N; ++i) {
        r->x[i] = y[i];
        r->theta[i] = in.sampled ? (double)lp.st.theta[i] : y[HONS_N + i];
    }
    r->u = lp.u;
    r->status = status;
    return status;
}

#ifndef HONS_SIM_NO_MAIN

static void hons_sim_print(void *ctx, const double *row, int ncol)
{
    int k;
    (void)ctx;
    for (k = 0; k < ncol; ++k) {
        printf(k ? ",%.17g" : "%.17g", row[k]);
    }
    putchar('\n');
}

static int hons_sim_number(const char *text, double *out)
{
    char *end = NULL;
    const double v = strtod(text, &end);
    if (end == text || *end != '\0' || !isfinite(v)) {
        return 0;
    }
    *out = v;
    return 1;
}

static int hons_sim_usage(const char *msg)
{
    fprintf(stderr, "hons_sim: %s\nusage: hons_sim [--sampled DT] [--horizon T] [--every S] "
                    "[--rtol R] [--atol A] [--max-steps N] [--max-wall S]\n", msg);
    return 2;
}

int main(int argc, char **argv)
{
    static const char *const reasons[] = {"completed", "boundary exit", "divergence", "stall",
                                          "step cap", "wall-clock cap", "non-finite value"};
    hons_sim_options o;
    hons_sim_result r;
    int a, status;
    hons_sim_defaults(&o);
    for (a = 1; a < argc; ++a) {
        double v = 0.0;
        if (a + 1 >= argc || !hons_sim_number(argv[a + 1], &v)) {
            return hons_sim_usage(a + 1 >= argc ? "missing value" : "expected a finite number");
        }
        if (strcmp(argv[a], "--sampled") == 0 && v > 0.0) {
            o.dt = v;
        } else if (strcmp(argv[a], "--horizon") == 0 && v > 0.0) {
            o.horizon = v;
        } else if (strcmp(argv[a], "--every") == 0 && v > 0.0) {
            o.every = v;
        } else if (strcmp(argv[a], "--rtol") == 0 && v > 0.0) {
            o.rtol = v;
        } else if (strcmp(argv[a], "--atol") == 0 && v > 0.0) {
            o.atol = v;
        } else if (strcmp(argv[a], "--max-steps") == 0 && v >= 1.0 && v < 1e15) {
            o.max_steps = (long)v;
        } else if (strcmp(argv[a], "--max-wall") == 0 && v > 0.0) {
            o.max_wall_s = v;
        } else {
            return hons_sim_usage("unknown option or value out of range");
        }
        a += 1;
    }
    puts(hons_sim_header);
    status = hons_sim_run(&o, hons_sim_print, NULL, &r);
    fflush(stdout);
    fprintf(stderr, "hons_sim: %s at t = %.9g after %ld steps (%ld rejected, %ld evaluations)\n",
            status >= 0 && status <= 6 ? reasons[status] : "error", r.t, r.steps, r.rejected, r.rhs_evals);
    if (status != HONS_SIM_COMPLETED && r.state > 0) {
        fprintf(stderr, "hons_sim: state %d = %.9g, bounds (%.9g, %.9g), step %.3g\n", r.state, r.value,
                r.lower, r.upper, r.h);
    }
    return status == HONS_SIM_COMPLETED ? 0 : 1;
}

#endif /* HONS_SIM_NO_MAIN */
