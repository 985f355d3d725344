# REJECTED ON PURPOSE (exit 2): Fig. 7(d) with L_1 exactly as printed,
#   L_1 = 0.2 - 0.2*2^(-0.3t) - 0.3 sin t - 1/(t-5)  for t > 5,
# and the reference of fig7d_switching.yaml (y_d = 0.5 + 0.3 sin t; the paper prints none).
# The spec loader proves y_d - L_1 > 0 over the horizon and finds it false:
#   error: ...: reference: the reference y_d reaches the lower bound of x1 at t = 10.4313 (first crossing; ...)
# See fig7d_switching.yaml for the corrected sign. Not generated (the loader refuses it); the
# tests assert the rejection.
name: fig7d_switching_printed
description: "Fig. 7(d) with L_1 as printed: rejected, y_d crosses L_1"
horizon: 20
reference: "0.5 + 0.3*sin(t)"
states:
  - name: x1
    p: 3
    bounds:
      - until: 5
      - lower: "0.2 - 0.2*2**(-0.3*t) - 0.3*sin(t) - 1/(t - 5)"
        upper: "0.3*2**(-0.3*t) + 1/(t - 5) + 0.3*sin(t) + 0.8"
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
  expect:
    violations: 0
