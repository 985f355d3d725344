# Fig. 7(a): both boundaries of x_1 strictly positive. The paper prints neither these bounds nor
# the reference; chosen here (Remark 2's positive reference y_d = 0.5 + 0.3 sin t):
#   L_1 = 0.3 + 0.2 sin t - 0.05*2^(-0.3t)   (>= 0.05 > 0)
#   H_1 = 0.8 + 0.3 sin t + 0.1*2^(-0.3t)    (>= 0.5 > 0)
# so y_d - L_1 >= 0.1 and H_1 - y_d >= 0.3. x_1(0) = 0.4 (inside (0.25, 0.9)); x_2(0) = -0.1.
# Plant, x_2 bounds and design parameters are those of Example 1 (79) (example1.yaml); the paper
# does not say otherwise for this figure.
name: fig7a_positive
description: "Fig. 7(a): both bounds of x_1 strictly positive (bounds chosen, not printed)"
horizon: 20
reference: "0.5 + 0.3*sin(t)"
states:
  - name: x1
    p: 3
    lower: "0.3 + 0.2*sin(t) - 0.05*2**(-0.3*t)"
    upper: "0.8 + 0.3*sin(t) + 0.1*2**(-0.3*t)"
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
  x0: [0.4, -0.1]
simulation:
  # measured: max |y - y_d| 0.018, rms 0.012 for t >= 1; settles into +-0.05 at 0.25 s;
  # smallest margin 0.012 (x2 rides close to L_2); max |u| 218 (t = 0)
  expect:
    violations: 0
    min_margin: 0.005
    error_after: 1
    error_max: 0.025
    error_rms: 0.015
    settling_time: 0.5
    within_bound_T: true
    viable: true
