# REJECTED ON PURPOSE (exit 2): the paper's Example 1 (79) with L_1 exactly as printed,
#   L_1 = -0.2*2^(-0.3t) - 0.5 sin t - 0.75.
# With y_d = 0.5 sin t that bound crosses the reference; the spec loader finds it:
#   error: ...: reference: the reference y_d reaches the lower bound of x1 at t = 4.12926 (first crossing; ...)
# example1.yaml uses the corrected sign (+0.5 sin t), as Fig. 2 plots it. Not generated; the
# tests assert the rejection.
name: example1_printed
description: "Example 1 with L_1 as printed: rejected, y_d crosses L_1"
horizon: 20
reference: "0.5*sin(t)"
states:
  - name: x1
    p: 3
    lower: "-0.2*2**(-0.3*t) - 0.5*sin(t) - 0.75"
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
