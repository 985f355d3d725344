# The paper's Example 2 (80), the reduced boiler-turbine model — the nearest setup that works.
# As printed (example2_printed.yaml) row 1 reads x1' = x1^3: no x_2 in it, so x_1 cannot be
# steered and escapes at t = 0.889 s. In the paper's plant class (12) row 1 is
# f_1 + g_1 x_2^(p_1); we read x_1^3 as a typo for x_2^3 (f_1 = 0, g_1 = 1, p_1 = 3) and keep
# everything else as printed:
#   x1' = x2^3,  x2' = x1^2/(1 + x2^2) + u,  y = x1,  p = (3, 1), g_lower = 1.
# (x1' = x1^3 + x2^3 would be the other nearest reading; it is not used here.)
# Bounds, reference, design parameters and x(0), theta(0) are the paper's, see
# example2_printed.yaml. Findings: the law starts with u(0) = -3.3e7 (the gain of step 2 grows
# like |e_2|^(2k_2) with k_2 = P_2 r_2 - p - 1 = 8, and e_2(0) is large), and the viability check
# reports x_2 needed above H_2 = 1.5 - 2^(-0.3t) on [0, 0.35] s (x_1 starts off y_d anyway).
name: example2
description: "Paper Example 2 (80) with x1' = x2^3 (printed x1^3 read as a typo)"
horizon: 20
reference: "0.5 + 0.2*sin(t)"
states:
  - name: x1
    p: 3
    bounds:
      - until: 5
      - lower: "0.4 - 0.2*2**(-0.3*t) + 0.2*sin(t) - 1/(t - 5)"
        upper: "0.6 + 0.1*2**(-0.3*t) + 0.2*sin(t) + 1/(t - 5)"
    L_bar: 0.1
    H_under: -0.1
  - name: x2
    p: 1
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
  r2: 3
  g_lower: 1
  theta0: [3, 4]
plant:
  f: ["0", "x1**2/(1 + x2**2)"]
  g: ["1", "1"]
  x0: [0.75, -0.1]
simulation:
  # measured: max |y - y_d| 0.048, rms 0.013 for t >= 5; settles into +-0.05 at 2.82 s; smallest
  # margin 0.062 (x2); max |u| 3.3e7 at t = 0 (see above)
  expect:
    violations: 0
    min_margin: 0.03
    error_after: 5
    error_max: 0.06
    error_rms: 0.02
    settling_time: 3.5
    within_bound_T: true
    viable_after: 0.4
