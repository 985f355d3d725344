# Fig. 7(c): boundaries of x_1 that are neither strictly positive nor strictly negative. Not
# printed for the figure; chosen as the example of Remark 2: y_d = sin t, L_1 = sin t - 0.5,
# H_1 = sin t + 0.5 (a band of half-width 0.5 around the reference).
# Plant, x_2 bounds and design parameters are those of Example 1 (79) (example1.yaml); the paper
# does not say otherwise for this figure. x(0) is Example 1's.
name: fig7c_sign_changing
description: "Fig. 7(c): sign-changing bounds of x_1 (Remark 2's example)"
horizon: 20
reference: "sin(t)"
states:
  - name: x1
    p: 3
    lower: "sin(t) - 0.5"
    upper: "sin(t) + 0.5"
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
  settle_band: 0.1
  # measured: max |y - y_d| 0.095, rms 0.037 for t >= 2 (peaks at the folds of row 1, where
  # the needed x_2 jumps); settles into +-0.1 at 1.47 s; smallest margin 0.0022 (x2)
  expect:
    violations: 0
    min_margin: 0.001
    error_after: 2
    error_max: 0.12
    error_rms: 0.045
    settling_time: 2.0
    within_bound_T: true
    viable_after: 0.7
