# examples/example2.yaml deployed on firmware (see its comments for the setup and any
# correction to the printed paper): a 1 kHz sampled loop, |u| <= 20, measurement noise 1e-3,
# x(0) anywhere in plant.x0 +- 0.02 and a +-10% error in the actuator gain k of the last row.
# The design section holds the paper's gains; `hons-codegen tune` searches one for this
# deployment: examples/tuned/example2.yaml.
name: example2
description: "Paper Example 2 (80) with x1' = x2^3 (printed x1^3 read as a typo)"
horizon: 20
reference: "0.5 + 0.2*sin(t)"
states:
  - name: x1
    p: 3
    bounds:
      - until: 5
      - lower: "0.4 - 0.2*2**(-0.3*t) + 0.2*sin(t) - 1/(t - 5)"
        upper: "0.6 + 0.1*2**(-0.3*t) + 0.2*sin(t) + 1/(t - 5)"
    L_bar: 0.1
    H_under: -0.1
  - name: x2
    p: 1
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
  r2: 3
  g_lower: 0.8   # g_2 = k >= 0.85 over the uncertainty range widened 1.5x (tune --margin)
  theta0: [3, 4]
plant:
  params: {k: 1.0}   # actuator gain of the last row (1 in the paper)
  f: ["0", "x1**2/(1 + x2**2)"]
  g: ["1", "k"]
  x0: [0.75, -0.1]
deployment:
  dt: 0.001          # a 1 kHz firmware loop
  u_max: 20          # actuator limit
  noise_std: 1e-3    # measurement noise on every state
  x0_box: 0.02       # x(0) anywhere in plant.x0 +- 0.02
  uncertainty: {k: [0.9, 1.1]}
  cases: 500
  seed: 1
  error_after: 5
simulation:
  # measured: max |y - y_d| 0.048, rms 0.013 for t >= 5; settles into +-0.05 at 2.82 s; smallest
  # margin 0.062 (x2); max |u| 3.3e7 at t = 0 (see above)
  expect:
    violations: 0
    min_margin: 0.03
    error_after: 5
    error_max: 0.06
    error_rms: 0.02
    settling_time: 3.5
    within_bound_T: true
    viable_after: 0.4
