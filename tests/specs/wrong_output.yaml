# A loop that converges to the wrong output: x_1 on (21) in case 5 (0 < L < H, constant), where
# xi = x/((x - L)(H - x)) falls and then rises (mu = 0 at x = sqrt(L H) = 0.6). y_d stays below 0.6,
# where mu < 0: there the error dynamics are unstable, and e_1 = 0 is reached at the other x with
# xi(x) = xi(y_d), near 0.95. `hons-codegen mappings` flags it (tests/test_compare.py).
name: wrong_output
horizon: 20
reference: "0.35 + 0.05*sin(t)"
states:
  - name: x1
    p: 3
    lower: 0.2
    upper: 1.8
    mapping: nmf21
  - name: x2
    p: 3
    lower: -2
    upper: 2
design:
  lambda1: 15
  lambda2: 5
  sigma: 1
  gamma: [10, 30]
  a: 0.1
  r2: 3
  g_lower: 2
  theta0: [3, 4]
plant:
  f: ["sin(x1)*exp(-0.5*x2)", "x1*x2**2"]
  g: ["1 + x1**2", "3 - cos(x1)*cos(x2)"]
  x0: [1.0, -0.5]
