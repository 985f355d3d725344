# Figs 5-6 (case (6): L_1 and H_1 both change sign) — the nearest setup that works.
# The printed setup (fig5_case6_printed.yaml) needs x_2 down to -1.069 along y_d while the
# printed L_2 = -1 - 0.2 sin(t+5) rises to -0.8, so x_2 is pinned to L_2 at t = 6.25 s. Here
# L_2 = -1.4 - 0.2 sin(t+5) (lowered by 0.4, at most -1.2); everything else is as printed.
# Plant, x_2 bounds and design parameters are those of Example 1 (79) (example1.yaml); the paper
# does not say otherwise for this figure.
name: fig5_case6
description: "Figs 5-6 (case 6), L_2 lowered by 0.4 so the reference is viable"
horizon: 20
reference: "1.5*sin(0.5*t)"
states:
  - name: x1
    p: 3
    lower: "1.5*sin(0.5*t) - 0.5*2**(-0.5*t) - 0.8"
    upper: "0.1*2**(-0.3*t) + 1.5*sin(0.5*t) + 1.2"
    L_bar: 0.1
    H_under: -0.1
  - name: x2
    p: 3
    lower: "-1.4 - 0.2*sin(t + 5)"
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
  settle_band: 0.12
  # measured: max |y - y_d| 0.110, rms 0.042 for t >= 2 (the error peaks where the needed x_2
  # jumps: row 1 has a fold there, exact tracking would need an unbounded x_2'); margin 0.0175
  expect:
    violations: 0
    min_margin: 0.01
    error_after: 2
    error_max: 0.13
    error_rms: 0.05
    settling_time: 2.5
    within_bound_T: true
    viable_after: 0.8
