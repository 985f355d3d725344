/*
 * Interface of the verification-simulation runtime (the run loop sim_runtime.c and the integrator
 * dopri5.c): what NAME_sim.c declares before its spec part. Ordinary C, copied into every
 * NAME_sim.c by the generator.
 *
 * Prefix scheme (as CasADi's runtime writes casadi_): every identifier is spelled with the
 * placeholder prefix "hons_" and every macro with "HONS_". When the generator copies a section
 * it replaces both, at the start of a word, by the spec's name and its upper-case form, so
 * hons_sim_run becomes example1_sim_run and HONS_N becomes EXAMPLE1_N. With the prefix
 * substituted this file is plain C99 and is compiled and checked on its own (tests/test_runtime.py).
 *
 * Sections: a comment line holding only "hons-runtime:" and a section name opens a section that
 * runs to the next such line; the generator pastes sections by name and drops this preamble.
 *
 * The three structs (options, result, buffer) are only declared here: their fields are written
 * by the generator from one description (codegen/backends/c/sim_structs.py), which also gives the
 * ctypes view the simulate command uses, so the two cannot drift apart.
 */
/* hons-runtime: head */
#include "hons_controller.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define HONS_SIM_NY (2 * HONS_N)
#define HONS_SIM_NCOL (3 + 6 * HONS_N)

/* status of a run */
#define HONS_SIM_COMPLETED 0
#define HONS_SIM_BOUNDARY 1   /* a state reached or left its constraint set */
#define HONS_SIM_DIVERGENCE 2 /* some |x_i| beyond the divergence limit */
#define HONS_SIM_STALL 3      /* the step size fell below the floor (stiffness, singularity) */
#define HONS_SIM_STEP_CAP 4
#define HONS_SIM_WALL_CAP 5
#define HONS_SIM_NONFINITE 6  /* the controller or the plant returned a non-finite value */
#define HONS_SIM_PLANT_NONFINITE 10 /* right-hand side code: plant value not finite */

/* sampled data: how the plant is integrated between samples (options.method) */
#define HONS_SIM_DOPRI5 0 /* adaptive Dormand-Prince 5(4), every accepted step checked against the bounds */
#define HONS_SIM_RK4 1    /* options.substeps classical RK4 steps, the bounds checked at the samples */
#define HONS_SIM_MAX_DELAY 8 /* largest computation delay, in samples */

/* Called about once a second of wall time during a run (may be NULL). */
typedef void (*hons_sim_progress)(void *ctx, double t, long steps);

/* Receives every output row (ncol = HONS_SIM_NCOL doubles). */
typedef void (*hons_sim_sink)(void *ctx, const double *row, int ncol);

typedef struct hons_sim_options hons_sim_options; /* what to run */
typedef struct hons_sim_result hons_sim_result;   /* how it ended */
typedef struct hons_sim_buffer hons_sim_buffer;   /* a sink into caller memory (for ctypes) */

void hons_sim_defaults(hons_sim_options *o);
int hons_sim_run(const hons_sim_options *o, hons_sim_sink sink, void *ctx, hons_sim_result *r);
void hons_sim_buffer_sink(void *ctx, const double *row, int ncol);
int hons_sim_ncol(void);

/* The spec part of NAME_sim.c: the nominal plant (12), the bounds L_i(t), H_i(t), the
 * reference y_d(t), the times where a bound switches piece, and the CSV header row. The plant
 * reads o->plant_params and adds o->disturbance times the deployment's disturbance to dx_n/dt. */
void hons_sim_plant(const hons_sim_options *o, double t, const double x[HONS_N], double u, double dx[HONS_N]);
void hons_sim_bounds(double t, double lo[HONS_N], double hi[HONS_N]);
double hons_sim_reference(double t);
/* Both at one time (what the sampled loop measures against at every sample), common terms once. */
void hons_sim_timed(double t, double lo[HONS_N], double hi[HONS_N], double *yd);
/* How the run loop calls the controller: hons_evaluate and hons_step_signals at (double) t and dt,
 * and with caller-supplied signals (generate --caller-signals) the spec's y_d and bounds passed as
 * the hons_inputs a caller would pass. */
int hons_sim_evaluate(const hons_state *st, double t, const hons_real x[HONS_N], hons_signals *sig);
int hons_sim_step(hons_state *st, double t, const hons_real x[HONS_N], double dt, hons_signals *sig);
extern const double hons_sim_breaks[];
extern const int hons_sim_nbreaks;
extern const char hons_sim_header[];

/* The integrator (dopri5.c). A right-hand side returns 0, or a nonzero code when it is undefined
 * at (t, y): a controller code (HONS_ERR_*) or HONS_SIM_PLANT_NONFINITE. */
typedef int (*hons_sim_rhs)(void *ctx, double t, const double *y, double *dy);

typedef struct {
    hons_sim_rhs f;
    void *ctx;
    int n;                  /* length of y: [x, theta] (continuous) or x (sampled) */
    double rtol, atol, max_wall_s, divergence;
    long max_steps;
    time_t started, reported;
    hons_sim_result *r;     /* counters, and where a run stopped */
    int sampled;            /* check the bounds after every accepted step */
    hons_sim_progress progress;
    void *progress_ctx;
} hons_sim_int;

/* Advance y from ta to tb exactly (tb > ta), adapting *h; returns a HONS_SIM_* status. */
int hons_sim_advance(hons_sim_int *in, double ta, double tb, double *y, double *h, int right_start);
/* Advance the plant state from ta to tb in m fixed RK4 steps (rk4.c); returns a HONS_SIM_* status. */
int hons_sim_rk4(hons_sim_int *in, double ta, double tb, double *y, int m);
/* The weighted RMS norm of err with the scale atol + rtol max(|ya|, |yb|). */
double hons_sim_wrms(const double *err, const double *ya, const double *yb, int n, double rtol, double atol);
