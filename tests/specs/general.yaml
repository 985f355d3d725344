# A test spec that exercises what Example 1 does not: n = 3, odd rational powers, a piecewise
# boundary (unconstrained until t = 5, then two-sided bounds that start at infinity through
# 1/(t - 5), as in the paper's Fig. 7(d) / Example 2), a lower-only and an upper-only bound,
# a float-free custom fuzzy layout for step 1, and per-step design parameters.
name: general3
horizon: 12
reference: "0.5 + 0.2*sin(t)"
states:
  - name: x1
    p: "5/3"
    bounds:
      - until: 5
        lower: -inf
        upper: inf
      - lower: "0.4 - 0.2*2**(-0.3*t) + 0.2*sin(t) - 1/(t - 5)"
        upper: "0.6 + 0.1*2**(-0.3*t) + 0.2*sin(t) + 1/(t - 5)"
  - name: x2
    p: 1
    lower: "-1 - 0.2*sin(t + 5)"
    L_bar: 0.3
  - name: x3
    p: 3
    upper: "1.5 - exp(-0.3*t)"
    H_under: -0.2
design:
  lambda1: [15, 12, 10]
  lambda2: [5, 4, 3]
  sigma: [1, 0.5, 2]
  gamma: [10, 30, 20]
  a: [0.1, 0.2, 0.3]
  epsilon: [0.1, 0.2, 0.05]
  delta: [1, 0.5, 2]
  r2: 3
  g_lower: 0.5
  theta0: [3, 4, 2]
  fuzzy:
    steps:
      - centers: [[-1, -1, -1, -1], [0, 0.5, 0, 1], [1, 1, 1, 1]]
        spreads: [1.5, 2, 3]
      - centers: [[-2, -2, -2, -2, -2, -2], [2, 2, 2, 2, 2, 2]]
        spreads: [2, 2]
      - centers: [[0, 0, 0, 0, 0, 0, 0, 0]]
        spreads: [2.5]
plant:
  f: ["0.1*sin(x1)", "x1*x2", "-x3"]
  g: ["1 + x1**2", "2", "1 + 0.5*cos(x1)"]
  x0: [0.2, 0.1, -0.3]
