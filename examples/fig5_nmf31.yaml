# Figs 5-6 of the paper compare the unified mapping (14) with the method of [19] in case (6) (L_1
# and H_1 change sign). [19] uses the NMF (31), (x - H_under)/(H - x) + (x - L_bar)/(x - L), which
# needs L(t) < L_bar and H(t) > H_under for every t (Remark 6). This spec is fig5_case6.yaml (same
# plant, gains, fuzzy layout, x(0), the lowered L_2 that makes the reference viable) with (31) for
# both states inside this paper's law; it is not [19]'s controller, which differs in more than the
# mapping. Constants of (31): L_1 rises to 0.7 and H_1 falls to -0.3, so L_bar_1 = 1 and
# H_under_1 = -0.5; for x_2 (L_2 <= -1.2, H_2 >= 0.5) L_bar_2 = H_under_2 = 0. Compare with
#     hons-codegen compare examples/fig5_nmf31.yaml --mappings umf,nmf31 --plots out/
name: fig5_nmf31
description: "Figs 5-6: case 6 with the NMF (31) of [19] inside this paper's law"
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
mapping: nmf31                  # (31) for every state (docs/mappings.md)
mapping_params:
  nmf31: {L_bar: [1, 0], H_under: [-0.5, 0]}
simulation:
  settle_band: 0.12
  # measured (CasADi): max |y - y_d| 0.060, rms 0.028 for t >= 2; settles into +-0.12 at t = 1.64 s;
  # smallest margin 0.012 (x2); max |u| 97.0. With (14) (fig5_case6.yaml): 0.110, 0.042, 1.65 s, 54.3.
  expect:
    violations: 0
    min_margin: 0.005
    error_after: 2
    error_max: 0.08
    error_rms: 0.04
    settling_time: 2.5
    within_bound_T: true
    viable_after: 0.8
