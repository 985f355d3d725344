# The paper's comparison setup of Figs 5-6 (case (6): L_1 and H_1 both change sign), exactly as
# printed: y_d = 1.5 sin(0.5t), L_1 = 1.5 sin(0.5t) - 0.5*2^(-0.5t) - 0.8,
# H_1 = 0.1*2^(-0.3t) + 1.5 sin(0.5t) + 1.2, L_2 = -1 - 0.2 sin(t+5), H_2 = 1.5 - 2^(-0.3t).
# Plant, x_2 bounds and design parameters are those of Example 1 (79) (example1.yaml); the paper
# does not say otherwise for this figure. x(0) is Example 1's.
#
# FINDING (what the tool reports): this setup cannot be met. Along y_d, row 1 of the plant,
#   sin(y_d) e^(-x_2/2) + (1 + y_d^2) x_2^3 = 0.75 cos(0.5t),
# fixes the x_2 the plant needs, and it dips to -1.069 while L_2 = -1 - 0.2 sin(t+5) is as
# high as -0.8: the viability check finds x_2 needed below L_2 on [4.64, 6.44] and
# [17.21, 19.01] s (and above H_2 on [0, 0.72] s, the start-up, which x(0) != y_d(0) makes
# harmless). The closed loop then stops: x_2 is driven onto L_2 at t = 6.25 s (CVODES; the
# explicit C integrator reaches its step cap at 6.04 s in the stiff approach to the bound),
# where the law cannot hold it inside any more. The expectations below record this finding;
# fig5_case6.yaml is the nearest setup that works (L_2 lowered by 0.4).
name: fig5_case6_printed
description: "Figs 5-6 setup as printed (case 6): not viable, x_2 reaches L_2"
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
  max_steps: 300000
  # CVODES stops at t = 6.251 (x_2 on L_2, margin 1.5e-9); the explicit C integrator, slowed by
  # the stiffness next to the bound, reaches its step cap a little earlier
  expect:
    outcome: stopped
    stop_window: [5.9, 6.26]
    viable: false
