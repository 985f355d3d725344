# Synthetic benchmark spec: n = 20, synthetic_n10.yaml's ten states twice (odd rational powers,
# every kind of boundary). Low gains for the same reason as there: a 20-step cascade with the
# paper's gains overflows double at ordinary states, and a benchmark must time the law, not its
# error path. Used by benchmarks/bench_speed.py; not a paper example.
name: synth20
horizon: 10
reference: "0.5*sin(t)"
states:
  - {name: x1, p: "5/3", lower: "-1 + 0.5*sin(t)", upper: "1 + 0.5*sin(t)"}
  - {name: x2, p: 1, lower: "-2 - 0.2*sin(t)", upper: "2 + 0.1*cos(t)"}
  - {name: x3, p: "5/3", lower: "-3"}
  - {name: x4, p: "7/5", upper: "3 - exp(-t)"}
  - {name: x5, p: 1}
  - name: x6
    p: "9/7"
    bounds:
      - {until: 2, lower: -inf, upper: inf}
      - {lower: "-2 - 1/(t - 2)", upper: "2 + 1/(t - 2)"}
  - {name: x7, p: "7/5", lower: "-4", upper: "4"}
  - {name: x8, p: 1, lower: "-2 + 0.5*sin(2*t)", upper: "3"}
  - {name: x9, p: "5/3", upper: "5"}
  - {name: x10, p: 1, lower: "-5", upper: "5 + 0.1*sin(t)"}
  - {name: x11, p: "5/3", lower: "-1 + 0.5*sin(t)", upper: "1 + 0.5*sin(t)"}
  - {name: x12, p: 1, lower: "-2 - 0.2*sin(t)", upper: "2 + 0.1*cos(t)"}
  - {name: x13, p: "5/3", lower: "-3"}
  - {name: x14, p: "7/5", upper: "3 - exp(-t)"}
  - {name: x15, p: 1}
  - name: x16
    p: "9/7"
    bounds:
      - {until: 2, lower: -inf, upper: inf}
      - {lower: "-2 - 1/(t - 2)", upper: "2 + 1/(t - 2)"}
  - {name: x17, p: "7/5", lower: "-4", upper: "4"}
  - {name: x18, p: 1, lower: "-2 + 0.5*sin(2*t)", upper: "3"}
  - {name: x19, p: "5/3", upper: "5"}
  - {name: x20, p: 1, lower: "-5", upper: "5 + 0.1*sin(t)"}
design:
  lambda1: 1
  lambda2: 0.5
  sigma: 1
  gamma: 5
  a: 2
  delta: 5
  r2: 1.7
  g_lower: 0.5
  theta0: 1
plant:
  f: ["0.1*sin(x1)", "0.1*sin(x2)", "0.1*sin(x3)", "0.1*sin(x4)", "0.1*sin(x5)", "0.1*sin(x6)", "0.1*sin(x7)",
      "0.1*sin(x8)", "0.1*sin(x9)", "0.1*sin(x10)", "0.1*sin(x11)", "0.1*sin(x12)", "0.1*sin(x13)",
      "0.1*sin(x14)", "0.1*sin(x15)", "0.1*sin(x16)", "0.1*sin(x17)", "0.1*sin(x18)", "0.1*sin(x19)", "-x20"]
  g: ["1", "1", "1", "1", "1", "1", "1", "1", "1", "1", "1", "1", "1", "1", "1", "1", "1", "1", "1",
      "1 + 0.5*cos(x1)"]
  x0: [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]
