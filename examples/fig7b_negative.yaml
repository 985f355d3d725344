# Fig. 7(b): both boundaries of x_1 strictly negative. Not printed in the paper; chosen here
# (Remark 2's negative reference y_d = -0.5 + 0.3 sin t):
#   L_1 = -0.8 + 0.3 sin t - 0.1*2^(-0.3t)   (<= -0.5 + 0 < 0)
#   H_1 = -0.3 + 0.2 sin t + 0.05*2^(-0.3t)  (<= -0.05 < 0)
# so y_d - L_1 >= 0.3 and H_1 - y_d >= 0.1. x_1(0) = -0.4; x_2(0) = -0.1.
# Note: to hold x_1 < 0 this plant needs x_2 ~ 0.8 (its drift sin(x_1) e^(-x_2/2) pulls x_1 down),
# close to H_2 = 1.5 - 2^(-0.3t) during the first 2 s: the loop is stiff there (Jacobian
# eigenvalues up to ~1e7), which costs the explicit C integrator millions of steps (CVODES: 4e3).
# Plant, x_2 bounds and design parameters are those of Example 1 (79) (example1.yaml); the paper
# does not say otherwise for this figure.
name: fig7b_negative
description: "Fig. 7(b): both bounds of x_1 strictly negative (bounds chosen, not printed)"
horizon: 20
reference: "-0.5 + 0.3*sin(t)"
states:
  - name: x1
    p: 3
    lower: "-0.8 + 0.3*sin(t) - 0.1*2**(-0.3*t)"
    upper: "-0.3 + 0.2*sin(t) + 0.05*2**(-0.3*t)"
    L_bar: 0.1
    H_under: -0.1
  - name: x2
    p: 3
    lower: "-1 - 0.2*sin(t + 5)"
    upper: "1.5 - 2**(-0.3*t)"
    L_bar: 0.1
    H_under: -0.1
design:
  lambda1: 15
  lambda2: 5
  sigma: 1
  gamma: [10, 30]
  a: 0.1
  epsilon: 0.1
  delta: 1
  r2: 3
  g_lower: 2
  theta0: [3, 4]
plant:
  f: ["sin(x1)*exp(-0.5*x2)", "x1*x2**2"]
  g: ["1 + x1**2", "3 - cos(x1)*cos(x2)"]
  x0: [-0.4, -0.1]
simulation:
  # tighter tolerances than the default: in the stiff phase (t in [1, 2]) the explicit C
  # integrator at rtol 1e-8 misjudges its error and theta_2 drifts by 0.39 from the CVODES
  # solution; at rtol 1e-10 both agree to 1e-6 (and the C run is faster: fewer rejections).
  rtol: 1e-10
  atol: 1e-12
  # measured: max |y - y_d| 0.0092, rms 0.0057 for t >= 3; settles into +-0.05 at 2.10 s;
  # smallest margin 2e-4 (x2 against H_2 around t = 1.2)
  expect:
    violations: 0
    min_margin: 0.0001
    error_after: 3
    error_max: 0.012
    error_rms: 0.008
    settling_time: 2.5
    within_bound_T: true
    viable_after: 1.1
