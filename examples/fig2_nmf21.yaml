# Figs 2-3 of the paper compare the unified mapping (14) with the method of [31] on Example 1
# (case (1): L_i < 0 < H_i). [31] transforms the states with the NMF (21), x/((x - L)(H - x)).
# This spec is examples/example1.yaml (same plant, gains, fuzzy layout, x(0), corrected L_1) with
# (21) in place of (14) for both states, inside this paper's law: the generated controller is the
# law of docs/mathematics.md with xi_i = (21) and mu_2 = (23). It is not [31]'s controller, which
# differs in more than the mapping. Compare the two loops with
#     hons-codegen compare examples/fig2_nmf21.yaml --mappings umf,nmf21 --plots out/
# (README.md, "Mappings"). (21) applies here because L_i < 0 < H_i: then mu = (x^2 - L H)/... > 0
# (Remark 5); `hons-codegen mappings` proves it for these bounds.
name: fig2_nmf21
description: "Figs 2-3: Example 1 with the NMF (21) of [31] inside this paper's law"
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
  x0: [0.1, -0.1]
mapping: nmf21                  # (21) for every state (docs/mappings.md); (14) is "umf"
simulation:
  # measured (CasADi): max |y - y_d| 0.038, rms 0.020 for t >= 2; settles into +-0.05 at t = 1.13 s;
  # smallest margin 0.056 (x2); max |u| 54.1. With (14) (example1.yaml): 0.049, 0.034, 1.11 s, 58.4.
  expect:
    violations: 0
    min_margin: 0.03
    error_after: 2
    error_max: 0.05
    error_rms: 0.03
    settling_time: 1.5
    within_bound_T: true
    max_abs_u: 70
    viable_after: 0.6
