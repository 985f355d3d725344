# Tuned by hons-codegen 0.1.0: hons-codegen tune examples/deploy/fig7d_switching.yaml -o /tmp/tunes/fig7d_100us.yaml --seed 1 --workers 2 --json /tmp/tunes/fig7d_switching--dt.json --quiet --dt 0.0001 --cases 12 --budget 40 --validate 100 --margin 1
# seed 1; searched on 12 cases x 40 trials; checked on 100 fresh cases (seed 2): 0 violating, worst max|y - y_d| 0.3669 (t >= 10), max|u| 4.681, saturated 0% of the time at dt = 0.0001 s
# margin: none asked (--margin 1)
# fixed-time bound T (76): 217.2 s (source design 133.7 s); least bound 17.59 s (source 14.89 s)
# At 1 ms no design met every case (80 trials x 30 cases, u_max 20 and 100): this one is for a 10 kHz loop.
# Only the design section, the source design's performance expectations (dropped from
# simulation.expect) and, for --dt/--u-max, the deployment differ from the source spec.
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
  lambda1: 47.6217
  lambda2: 0.058973
  sigma: 0.846461
  gamma: 0.400823
  a: 1.71564
  epsilon: 0.1
  delta: 7.9565
  r2: 3
  g_lower: 1.6
  theta0: [3, 4]
plant:
  params: {k: 1.0}   # actuator gain of the last row (1 in the paper)
  f: ["sin(x1)*exp(-0.5*x2)", "x1*x2**2"]
  g: ["1 + x1**2", "k*(3 - cos(x1)*cos(x2))"]
  x0: [0.1, -0.1]
deployment:
  dt: 0.0001
  u_max: 20
  noise_std: 0.001
  x0_box: 0.02
  uncertainty:
    k: [0.9, 1.1]
  cases: 500
  seed: 1
  error_after: 10
simulation:
  settle_band: 0.1
  expect:
    violations: 0
    error_after: 10
    viable: true
