/*
 * Example 1's law written by hand from docs/mathematics.md §3, §6-§8, as a firmware engineer would
 * transcribe it: the shared time terms computed once, pow for the powers, one exp per fuzzy rule
 * with the shifted exponents of §8. The baseline of benchmarks/bench_speed.py (it checks that
 * this agrees with the generated controller before it times anything).
 */
#include <math.h>

#define RULES 5

/* ||Omega||^2 of (6): centers c_j (1,...,1), c_j = -2, -1, 0, 1, 2, spread 2 (docs/mathematics.md §9) */
static double norm2(const double *z, int dim)
{
    double d[RULES], dmin = 0.0, sw = 0.0, sw2 = 0.0;
    int j, k;
    for (j = 0; j < RULES; ++j) {
        const double c = -2.0 + (double)j;
        double acc = 0.0;
        for (k = 0; k < dim; ++k) {
            acc += (z[k] - c) * (z[k] - c);
        }
        d[j] = acc / 4.0;
        if (j == 0 || d[j] < dmin) {
            dmin = d[j];
        }
    }
    for (j = 0; j < RULES; ++j) {
        const double w = exp(dmin - d[j]);
        sw += w;
        sw2 += w * w;
    }
    return sw2 / (sw * sw);
}

/* (14) and (33) with L_bar = 0.1, H_under = -0.1 */
static double xi_of(double x, double L, double H)
{
    return (H * x + 0.1) / (2.0 * (H - x)) - (L * x + 0.1) / (2.0 * (x - L));
}

/* (40), (44), (53)/(60): G_i = lambda1 + lambda2 e^4 / sqrt(e^4 + eps^2) + phi_i, phi_i = 27 Psi^4 / 256 */
static double gain_of(double e, double theta, double omega2)
{
    const double psi = 0.1 + sqrt(1.0 + theta * theta) / (0.4 * omega2);
    const double q = psi / 4.0, e4 = e * e * e * e;
    return 15.0 + 5.0 * e4 / sqrt(e4 + 0.01) + 27.0 * q * q * q * q;
}

int hand_control(const double theta[2], double t, const double x[2], double *u, double theta_dot[2])
{
    const double s = sin(t), decay = pow(2.0, -0.3 * t);
    const double yd = 0.5 * s, yd1 = 0.5 * cos(t);
    const double L1 = -0.2 * decay + 0.5 * s - 0.75, H1 = 0.3 * decay + 0.5 * s + 0.5;
    const double L2 = -1.0 - 0.2 * sin(t + 5.0), H2 = 1.5 - decay;
    double xi1, xi2, mu2, a0, e1, e2, om1, om2, a1, lam2;
    double z1[4], z2[6];
    if (!(x[0] > L1 && x[0] < H1) || !(x[1] > L2 && x[1] < H2)) {
        *u = 0.0;
        theta_dot[0] = theta_dot[1] = 0.0;
        return 3;
    }
    xi1 = xi_of(x[0], L1, H1);
    xi2 = xi_of(x[1], L2, H2);
    mu2 = (L2 * L2 + 0.1) / (2.0 * (x[1] - L2) * (x[1] - L2)) + (H2 * H2 + 0.1) / (2.0 * (H2 - x[1]) * (H2 - x[1]));
    a0 = xi_of(yd, L1, H1);
    e1 = xi1 - a0;
    z1[0] = x[0]; z1[1] = xi1; z1[2] = yd; z1[3] = theta[0];
    om1 = norm2(z1, 4);
    a1 = -pow(gain_of(e1, theta[0], om1), 1.0 / 3.0) * e1;
    e2 = xi2 - a1;
    z2[0] = x[0]; z2[1] = x[1]; z2[2] = xi2; z2[3] = yd; z2[4] = yd1; z2[5] = theta[1];
    om2 = norm2(z2, 6);
    lam2 = pow(gain_of(e2, theta[1], om2) / (mu2 * 2.0), 1.0 / 3.0);
    *u = -lam2 * e2;
    theta_dot[0] = 10.0 * fabs(e1) / (0.4 * om1) - theta[0];
    theta_dot[1] = 30.0 * fabs(e2) / (0.4 * om2) - theta[1];
    return 0;
}
