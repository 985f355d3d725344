# Tuned by hons-codegen 0.1.0: hons-codegen tune examples/deploy/example2.yaml -o examples/tuned/example2.yaml --seed 1 --workers 2 --json /tmp/tunes/example2--cases.json --quiet --cases 30 --budget 80 --validate 500
# seed 1; searched on 30 cases x 80 trials; checked on 500 fresh cases (seed 2): 0 violating, worst max|y - y_d| 0.04605 (t >= 5), max|u| 20, saturated 5.0% of samples at dt = 0.001 s
# Only the design section, the source design's performance expectations (dropped from
# simulation.expect) and, for --dt/--u-max, the deployment differ from the source spec.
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
  lambda1: 0.401876
  lambda2: 6.78131
  sigma: 6.16607
  gamma: 5.59002
  a: 0.0715381
  epsilon: 0.1
  delta: 0.563136
  r2: 3.0
  g_lower: 0.9
  theta0: [3.0, 4.0]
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
  expect:
    violations: 0
    error_after: 5
    viable_after: 0.4
