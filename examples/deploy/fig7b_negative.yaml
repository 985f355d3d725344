# examples/fig7b_negative.yaml deployed on firmware (see its comments for the setup and any
# correction to the printed paper): a 1 kHz sampled loop, |u| <= 20, measurement noise 1e-3,
# x(0) anywhere in plant.x0 +- 0.02 and a +-10% error in the actuator gain k of the last row.
# The design section holds the paper's gains; `hons-codegen tune` searches one for this
# deployment: examples/tuned/fig7b_negative.yaml.
name: fig7b_negative
description: "Fig. 7(b): both bounds of x_1 strictly negative (bounds chosen, not printed)"
horizon: 20
reference: "-0.5 + 0.3*sin(t)"
states:
  - name: x1
    p: 3
    lower: "-0.8 + 0.3*sin(t) - 0.1*2**(-0.3*t)"
    upper: "-0.3 + 0.2*sin(t) + 0.05*2**(-0.3*t)"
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
  x0: [-0.4, -0.1]
deployment:
  dt: 0.001          # a 1 kHz firmware loop
  u_max: 20          # actuator limit
  noise_std: 1e-3    # measurement noise on every state
  x0_box: 0.02       # x(0) anywhere in plant.x0 +- 0.02
  uncertainty: {k: [0.9, 1.1]}
  cases: 500
  seed: 1
  error_after: 3
simulation:
  # tighter tolerances than the default: in the stiff phase (t in [1, 2]) the explicit C
  # integrator at rtol 1e-8 misjudges its error and theta_2 drifts by 0.39 from the CVODES
  # solution; at rtol 1e-10 both agree to 1e-6 (and the C run is faster: fewer rejections).
  rtol: 1e-10
  atol: 1e-12
  # measured: max |y - y_d| 0.0092, rms 0.0057 for t >= 3; settles into +-0.05 at 2.10 s;
  # smallest margin 2e-4 (x2 against H_2 around t = 1.2)
  expect:
    violations: 0
    min_margin: 0.0001
    error_after: 3
    error_max: 0.012
    error_rms: 0.008
    settling_time: 2.5
    within_bound_T: true
    viable_after: 1.1
