/*
 * A fixed-rate control loop as firmware runs it: every 1 ms read x, call example1_step, hold u.
 * The "hardware" is a toy plant in plain C, the paper's Example 1 (79) started at rest,
 * integrated by RK4 with 10 substeps per sample. Exit status 0 when every sample returned
 * EXAMPLE1_OK (x never left its constraint set) and |x1 - y_d| <= 0.06 after 2 s.
 */
#include <math.h>
#include <stdio.h>

#include "example1_controller.h"

#define DT 0.001       /* sample period, s */
#define SUBSTEPS 10    /* RK4 substeps of the plant per sample */
#define HORIZON 20.0   /* s */

/* dx1 = sin(x1) e^{-x2/2} + (1 + x1^2) x2^3,  dx2 = x1 x2^2 + (3 - cos x1 cos x2) u^3 */
static void plant(const double x[2], double u, double dx[2])
{
    dx[0] = sin(x[0]) * exp(-0.5 * x[1]) + (1.0 + x[0] * x[0]) * x[1] * x[1] * x[1];
    dx[1] = x[0] * x[1] * x[1] + (3.0 - cos(x[0]) * cos(x[1])) * u * u * u;
}

static void rk4(double x[2], double u, double h)
{
    double k1[2], k2[2], k3[2], k4[2], y[2];
    int i;
    plant(x, u, k1);
    for (i = 0; i < 2; ++i) y[i] = x[i] + 0.5 * h * k1[i];
    plant(y, u, k2);
    for (i = 0; i < 2; ++i) y[i] = x[i] + 0.5 * h * k2[i];
    plant(y, u, k3);
    for (i = 0; i < 2; ++i) y[i] = x[i] + h * k3[i];
    plant(y, u, k4);
    for (i = 0; i < 2; ++i) x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
}

int main(void)
{
    example1_state s;
    double x[2] = {0.0, 0.0};
    double worst = 0.0, max_u = 0.0;
    const long samples = (long)(HORIZON / DT + 0.5);
    long k;
    example1_init(&s);
    for (k = 0; k < samples; ++k) {
        const double t = (double)k * DT;
        const example1_real xr[EXAMPLE1_N] = {x[0], x[1]};
        example1_real u;
        int j;
        const int rc = example1_step(&s, t, xr, DT, &u);
        if (rc != EXAMPLE1_OK) {
            printf("FAIL: example1_step returned %d at t = %.3f (x = %.6f, %.6f)\n", rc, t, x[0], x[1]);
            return 1;
        }
        if (fabs(u) > max_u) max_u = fabs(u);
        if (t >= 2.0 && fabs(x[0] - 0.5 * sin(t)) > worst) worst = fabs(x[0] - 0.5 * sin(t));
        for (j = 0; j < SUBSTEPS; ++j) rk4(x, u, DT / SUBSTEPS);
    }
    printf("samples %ld, max |x1 - y_d| after 2 s %.4f, max |u| %.3f, theta %.4f %.4f\n", samples, worst, max_u,
           s.theta[0], s.theta[1]);
    if (!(worst <= 0.06)) {
        printf("FAIL: tracking error %.4f > 0.06\n", worst);
        return 1;
    }
    printf("OK\n");
    return 0;
}
