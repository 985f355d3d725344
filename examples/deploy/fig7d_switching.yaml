# examples/fig7d_switching.yaml deployed on firmware (see its comments for the setup and any
# correction to the printed paper): a 1 kHz sampled loop, |u| <= 20, measurement noise 1e-3,
# x(0) anywhere in plant.x0 +- 0.02 and a +-10% error in the actuator gain k of the last row.
# The design section holds the paper's gains; `hons-codegen tune` searches one for this
# deployment: examples/tuned/fig7d_switching.yaml.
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
  error_after: 10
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
