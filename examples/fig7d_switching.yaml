# Fig. 7(d): x_1 unconstrained for t <= 5, constrained afterwards, with bounds that come in from
# infinity (the 1/(t-5) terms) so the switch is continuous for the law. The paper prints
#   L_1 = 0.2 - 0.2*2^(-0.3t) - 0.3 sin t - 1/(t-5),  H_1 = 0.3*2^(-0.3t) + 1/(t-5) + 0.3 sin t + 0.8
# but not the reference. Correction: with the printed "-0.3 sin t" in L_1 the corridor pinches
# to a width of 0.5*2^(-0.3t) + 2/(t-5) wherever sin t = -1, and Remark 2's positive reference
# y_d = 0.5 + 0.3 sin t crosses L_1 (the spec loader rejects it: "the reference y_d reaches the
# lower bound of x1 at t = 10.625", see rejected/fig7d_switching_printed.yaml). Example 2 uses
# the same construction with "+ sin t" in both bounds, so we read the sign as a typo and use
#   L_1 = 0.2 - 0.2*2^(-0.3t) + 0.3 sin t - 1/(t-5)
# giving y_d - L_1 = 0.3 + 0.2*2^(-0.3t) + 1/(t-5) > 0 and H_1 - y_d = 0.3 + 0.3*2^(-0.3t) + 1/(t-5).
# Plant, x_2 bounds and design parameters are those of Example 1 (79) (example1.yaml); the paper
# does not say otherwise for this figure. x(0) is Example 1's.
name: fig7d_switching
description: "Fig. 7(d): unconstrained until t = 5, then constrained (L_1 sign corrected)"
horizon: 20
reference: "0.5 + 0.3*sin(t)"
states:
  - name: x1
    p: 3
    bounds:
      - until: 5
      - lower: "0.2 - 0.2*2**(-0.3*t) + 0.3*sin(t) - 1/(t - 5)"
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
  settle_band: 0.1
  # measured: max |y - y_d| 0.039, rms 0.026 for t >= 10; settles into +-0.1 at 1.22 s;
  # smallest margins 0.35 (x1, constrained from t = 5) and 0.010 (x2)
  expect:
    violations: 0
    min_margin: 0.005
    error_after: 10
    error_max: 0.05
    error_rms: 0.035
    settling_time: 1.6
    within_bound_T: true
    viable: true
