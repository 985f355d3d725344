# Tuned by hons-codegen 0.1.0: hons-codegen tune /tmp/retune/fig7a_positive.yaml -o /tmp/retune/out_fig7a_positive.yaml --seed 1 --workers 0 --cases 30 --budget 60 --validate 300 --margin 1.5 --json /tmp/retune/out_fig7a_positive.json --quiet
# seed 1; searched on 30 cases x 60 trials; checked on 300 fresh cases (seed 2): 0 violating, worst max|y - y_d| 0.1406 (t >= 1), max|u| 5.543, saturated 0% of the time at dt = 0.001 s
# margin: no violating case of the 300 with noise, uncertainty, x(0) box and disturbance all 1.5x; joint margin on the 30 search cases 1.61x (passes at 1.61x, fails at 1.68x)
# fixed-time bound T (76): 6.958e+04 s (source design 133.7 s); least bound 121.5 s (source 14.89 s)
# (run on a copy of examples/deploy/fig7a_positive.yaml; written to the -o path above, then copied to examples/tuned/fig7a_positive.yaml)
# Only the design section, the source design's performance expectations (dropped from
# simulation.expect) and, for --dt/--u-max, the deployment differ from the source spec.
# examples/fig7a_positive.yaml deployed on firmware (see its comments for the setup and any
# correction to the printed paper): a 1 kHz sampled loop, |u| <= 20, measurement noise 1e-3,
# x(0) anywhere in plant.x0 +- 0.02 and a +-10% error in the actuator gain k of the last row.
# The design section holds the paper's gains; `hons-codegen tune` searches one for this
# deployment: examples/tuned/fig7a_positive.yaml.
name: fig7a_positive
description: "Fig. 7(a): both bounds of x_1 strictly positive (bounds chosen, not printed)"
horizon: 20
reference: "0.5 + 0.3*sin(t)"
states:
  - name: x1
    p: 3
    lower: "0.3 + 0.2*sin(t) - 0.05*2**(-0.3*t)"
    upper: "0.8 + 0.3*sin(t) + 0.1*2**(-0.3*t)"
    L_bar: 0.1
    H_under: -0.1
  - name: x2
    p: 3
    lower: "-1 - 0.2*sin(t + 5)"
    upper: "1.5 - 2**(-0.3*t)"
    L_bar: 0.1
    H_under: -0.1
design:
  lambda1: 15.8484
  lambda2: 1.25899
  sigma: 0.122541
  gamma: 0.234527
  a: 0.0322135
  epsilon: 0.1
  delta: 41.1241
  r2: 3
  g_lower: 1.6
  theta0: [3, 4]
plant:
  params: {k: 1.0}   # actuator gain of the last row (1 in the paper)
  f: ["sin(x1)*exp(-0.5*x2)", "x1*x2**2"]
  g: ["1 + x1**2", "k*(3 - cos(x1)*cos(x2))"]
  x0: [0.4, -0.1]
deployment:
  dt: 0.001          # a 1 kHz firmware loop
  u_max: 20          # actuator limit
  noise_std: 1e-3    # measurement noise on every state
  x0_box: 0.02       # x(0) anywhere in plant.x0 +- 0.02
  uncertainty: {k: [0.9, 1.1]}
  cases: 500
  seed: 1
  error_after: 1
simulation:
  expect:
    violations: 0
    error_after: 1
    viable: true
