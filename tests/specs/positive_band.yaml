# 0 < L_1 < H_1: x_1 lives in a band that excludes 0 (y_d = 1 + 0.3 sin t inside (0.5, 1.6)); x_2 is
# free. The NMF (21) has mu = (x^2 - L H)/((x - L)^2 (H - x)^2), which vanishes at x = sqrt(L H) =
# 0.894 inside the band (Remark 5), so `mappings` must say (21) fails on x1 and `compare` must not
# run it; (14) works.
name: positive_band
horizon: 10
reference: "1 + 0.3*sin(t)"
states:
  - name: x1
    p: 3
    lower: 0.5
    upper: 1.6
  - name: x2
    p: 3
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
  x0: [1.0, 0.0]
