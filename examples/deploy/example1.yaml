# The paper's Example 1 as it would be deployed on firmware: the plant, bounds and reference of
# examples/example1.yaml (see its comments for the correction to the printed L_1), run as a
# sampled loop at 1 kHz with an actuator limit, measurement noise, an initial condition anywhere
# in a box and a +-10% error in the actuator gain of x2' (the plant parameter k).
# The design section holds the paper's gains; with them the sampled loop leaves the constraint
# set within microseconds (hons-codegen robust exits 1). `hons-codegen tune` searches a design
# for this deployment: examples/tuned/example1.yaml.
name: example1
description: "Paper Example 1 (79) deployed: 1 kHz loop, |u| <= 20, noise, +-10% actuator gain"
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
  g_lower: 1.6   # g_2 = k (3 - cos x1 cos x2) >= 2k >= 1.7 for every k in the uncertainty range widened 1.5x (tune --margin)
  theta0: [3, 4]
plant:
  params: {k: 1.0}   # actuator gain of x2' (1 in the paper)
  f: ["sin(x1)*exp(-0.5*x2)", "x1*x2**2"]
  g: ["1 + x1**2", "k*(3 - cos(x1)*cos(x2))"]
  x0: [0.1, -0.1]
deployment:
  dt: 0.001          # a 1 kHz firmware loop
  u_max: 20          # actuator limit
  noise_std: 1e-3    # measurement noise on x1 and x2
  x0_box: 0.02       # x(0) anywhere in plant.x0 +- 0.02
  delay: 0
  uncertainty: {k: [0.9, 1.1]}
  cases: 500
  seed: 1
  error_after: 5
  error_max: 0.15
