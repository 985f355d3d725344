# Tuned by hons-codegen 0.1.0: hons-codegen tune /tmp/retune/fig5_case6.yaml -o /tmp/retune/out_fig5_case6.yaml --seed 1 --workers 0 --cases 30 --budget 60 --validate 300 --margin 1.5 --json /tmp/retune/out_fig5_case6.json --quiet
# seed 1; searched on 30 cases x 60 trials; checked on 300 fresh cases (seed 2): 0 violating, worst max|y - y_d| 0.3042 (t >= 2), max|u| 2.363, saturated 0% of the time at dt = 0.001 s
# margin: no violating case of the 300 with noise, uncertainty, x(0) box and disturbance all 1.5x; joint margin on the 30 search cases 2.48x (passes at 2.48x, fails at 2.59x)
# fixed-time bound T (76): 7.052e+04 s (source design 133.7 s); least bound 122.1 s (source 14.89 s)
# (run on a copy of examples/deploy/fig5_case6.yaml; written to the -o path above, then copied to examples/tuned/fig5_case6.yaml)
# Only the design section, the source design's performance expectations (dropped from
# simulation.expect) and, for --dt/--u-max, the deployment differ from the source spec.
# examples/fig5_case6.yaml deployed on firmware (see its comments for the setup and any
# correction to the printed paper): a 1 kHz sampled loop, |u| <= 20, measurement noise 1e-3,
# x(0) anywhere in plant.x0 +- 0.02 and a +-10% error in the actuator gain k of the last row.
# The design section holds the paper's gains; `hons-codegen tune` searches one for this
# deployment: examples/tuned/fig5_case6.yaml.
name: fig5_case6
description: "Figs 5-6 (case 6), L_2 lowered by 0.4 so the reference is viable"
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
  lambda1: 0.0895092
  lambda2: 38.1597
  sigma: 0.121993
  gamma: 3.82968
  a: 0.0372491
  epsilon: 0.1
  delta: 34.3319
  r2: 3
  g_lower: 1.6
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
  settle_band: 0.12
  expect:
    violations: 0
    error_after: 2
    viable_after: 0.8
