# The paper's Example 1 (Sec. IV, eq. (79)): a second-order HONS with p_1 = p_2 = 3 under
# time-varying constraints of case (1), L_i(t) < 0 < H_i(t).
#
# Correction to the printed paper: the paper prints
#     L_1 = -0.2*2^(-0.3t) - 0.5 sin t - 0.75.
# With y_d = 0.5 sin t that lower bound crosses the reference (at t = 5, y_d = -0.479 while
# L_1 = -0.341), so the printed setup is infeasible: the spec validation of this tool rejects it
# ("the reference y_d reaches the lower bound of x1 at t = ..."). The bound plotted in Fig. 2
# follows the reference, as H_1 does, so the sign of the sine term is a typo; we use
#     L_1 = -0.2*2^(-0.3t) + 0.5 sin t - 0.75
# which keeps y_d - L_1 = 0.75 + 0.2*2^(-0.3t) > 0 and H_1 - y_d = 0.5 + 0.3*2^(-0.3t) > 0.
#
# The paper gives no epsilon_i, delta_i or fuzzy layout: the defaults of docs/mathematics.md §9 are
# used (epsilon_i = 0.1, delta_i = 1, 5 rules on the diagonal in [-2, 2], spread 2). g_lower = 2
# because g_2 = 3 - cos(x1) cos(x2) lies in [2, 4].
name: example1
description: "Paper Example 1 (79), case (1) constraints, L_1 sign corrected"
horizon: 20
reference: "0.5*sin(t)"
states:
  - name: x1
    p: 3
    lower: "-0.2*2**(-0.3*t) + 0.5*sin(t) - 0.75"
    upper: "0.3*2**(-0.3*t) + 0.5*sin(t) + 0.5"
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
  x0: [0.1, -0.1]
simulation:
  # measured (CasADi and C agree): max |y - y_d| 0.049, rms 0.034 for t >= 2; settles into
  # +-0.05 at t = 1.11 s; smallest margin 0.044 (x2); max |u| 58.4 (at t = 0)
  expect:
    violations: 0
    min_margin: 0.02
    error_after: 2
    error_max: 0.06
    error_rms: 0.04
    settling_time: 1.5
    within_bound_T: true
    max_abs_u: 70
    viable_after: 0.6
