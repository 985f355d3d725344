# Tuned by hons-codegen 0.1.0: hons-codegen tune /tmp/retune/example2.yaml -o /tmp/retune/out_example2.yaml --seed 1 --workers 0 --cases 30 --budget 60 --validate 300 --margin 1.5 --json /tmp/retune/out_example2.json --quiet
# seed 1; searched on 30 cases x 60 trials; checked on 300 fresh cases (seed 2): 0 violating, worst max|y - y_d| 0.04518 (t >= 5), max|u| 20, saturated 0.74% of the time at dt = 0.001 s
# margin: no violating case of the 300 with noise, uncertainty, x(0) box and disturbance all 1.5x; joint margin on the 30 search cases 8x (passes up to the largest factor tried (8): the margin is at least that)
# fixed-time bound T (76): 1.43e+05 s (source design 133.7 s); least bound 154.5 s (source 14.89 s)
# (run on a copy of examples/deploy/example2.yaml; written to the -o path above, then copied to examples/tuned/example2.yaml)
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
  lambda1: 1.53626
  lambda2: 39.9661
  sigma: 0.0963771
  gamma: 1.70885
  a: 0.0224855
  epsilon: 0.1
  delta: 21.1101
  r2: 3
  g_lower: 0.8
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
  expect:
    violations: 0
    error_after: 5
    viable_after: 0.4
