# examples/fig7c_sign_changing.yaml deployed on firmware (see its comments for the setup and any
# correction to the printed paper): a 1 kHz sampled loop, |u| <= 20, measurement noise 1e-3,
# x(0) anywhere in plant.x0 +- 0.02 and a +-10% error in the actuator gain k of the last row.
# The design section holds the paper's gains; `hons-codegen tune` searches one for this
# deployment: examples/tuned/fig7c_sign_changing.yaml.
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
  g_lower: 1.6   # g_2 = k (3 - cos x1 cos x2) >= 2k >= 1.7 over the uncertainty range widened 1.5x (tune --margin)
  theta0: [3, 4]
plant:
  params: {k: 1.0}   # actuator gain of the last row (1 in the paper)
  f: ["sin(x1)*exp(-0.5*x2)", "x1*x2**2"]
  g: ["1 + x1**2", "k*(3 - cos(x1)*cos(x2))"]
  x0: [0.1, -0.1]
deployment:
  dt: 0.001          # a 1 kHz firmware loop
  u_max: 20          # actuator limit
  noise_std: 1e-3    # measurement noise on every state
  x0_box: 0.02       # x(0) anywhere in plant.x0 +- 0.02
  uncertainty: {k: [0.9, 1.1]}
  cases: 500
  seed: 1
  error_after: 2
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
