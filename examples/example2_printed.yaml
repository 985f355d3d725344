# The paper's Example 2 (80), the reduced boiler-turbine model, exactly as printed:
#   x1' = x1^3,  x2' = x1^2/(1 + x2^2) + u,  y = x1,
# y_d = 0.5 + 0.2 sin t; x_1 unconstrained for t <= 5, then L_1 = 0.4 - 0.2*2^(-0.3t) + 0.2 sin t
# - 1/(t-5), H_1 = 0.6 + 0.1*2^(-0.3t) + 0.2 sin t + 1/(t-5); L_2 = -1 - 0.2 sin(t+5),
# H_2 = 1.5 - 2^(-0.3t); L_bar = 0.1, H_under = -0.1; lambda_1j = 15, lambda_2j = 5, sigma = 1,
# a = 0.1, gamma = (10, 30), r_2 = 3, x(0) = (0.75, -0.1), theta(0) = (3, 4).
# The paper gives no p_i: p_1 = 3 (the power x_2 would carry in row 1, see example2.yaml) and
# p_2 = 1 (u enters linearly); g_lower = 1 since g_2 = 1. epsilon, delta, fuzzy: the defaults (docs/mathematics.md §9).
#
# FINDING (what the tool reports): as printed, row 1 has no x_2 (g_1 = 0), so nothing can steer
# x_1: the viability check reports "row 1 of the plant does not contain x2" at t = 0, and
# x1' = x1^3 from x1(0) = 0.75 escapes in finite time, x1(t) = (1/0.5625 - 2t)^(-1/2), at
# t* = 1/(2*0.75^2) = 0.8889 s, whatever u does. Both simulations stop just before (CasADi at
# t = 0.88889 with x_1 ~ 900; the C one at its step cap of 3e5 steps at t = 0.8865, while the
# law drives x_2 onto L_2 trying to hold x_1). The expectations record this; example2.yaml is
# the nearest setup that works (x1' = x2^3, reading the printed x_1^3 as a typo for x_2^3).
name: example2_printed
description: "Paper Example 2 (80) as printed: x1' = x1^3 has no input, x1 escapes at t = 0.889 s"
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
  f: ["x1**3", "x1**2/(1 + x2**2)"]
  g: ["0", "1"]
  x0: [0.75, -0.1]
simulation:
  max_steps: 300000
  expect:
    outcome: stopped
    stop_window: [0.85, 0.8889]
    viable: false
