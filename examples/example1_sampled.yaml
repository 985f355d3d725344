# Example 1 (example1.yaml) started at rest, x(0) = (0, 0), for the sampled-data question.
# From the paper's x(0) = (0.1, -0.1) the law starts with u = -58.4, and with u^3 in the plant
# that drives x_2 across its whole band (-0.81, 0.5) in about 2 microseconds: no sampled loop with
# a period above ~1 us survives the first sample (simulate --mode sampled reports the boundary
# exit at t = 1.9e-6 s). From rest the initial error is small (u(0) = -0.77), and the sampled
# loop works at firmware rates; simulate --mode sampled --find-max-dt finds the largest period.
name: example1_sampled
description: "Example 1 from rest, x(0) = 0: the sampled-data example"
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
  x0: [0.0, 0.0]
simulation:
  sampled:
    dt: 0.001
    dt_min: 0.0001
    dt_max: 0.01
  # measured: continuous max |y - y_d| 0.048, rms 0.034 for t >= 2, settles at 1.35 s, max |u|
  # 2.29; sampled at 1 ms the same to 3 digits; --find-max-dt: largest period with a margin 1.568 ms
  # (20 runs with x(0) moved by <= 1e-6 pass at it; 6 of them fail at 1.60 ms)
  # (at 1.69 ms x_2 leaves its set at t ~ 1.5 s)
  expect:
    violations: 0
    min_margin: 0.01
    error_after: 2
    error_max: 0.06
    error_rms: 0.04
    settling_time: 1.6
    within_bound_T: true
    max_abs_u: 5
    viable_after: 0.6
