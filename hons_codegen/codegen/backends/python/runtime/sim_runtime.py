"""The verification-simulation runtime in Python: the mirror of sim_runtime.c, copied into NAME_sim.py.

The Dormand-Prince 5(4) integrator with error control, the continuous-time and sampled-data run
loops and the command line, in the same operation order as the C, so the two simulations agree to
the last bits in sampled mode. NAME_sim.py places its spec part (N, COLUMNS, BREAKS, X0, DEFAULTS,
plant, bounds, reference and the controller module ``ctl``) between the sections of this file.

Prefix scheme (as CasADi's runtime writes casadi_): the spec's name is written with the
placeholder prefix "hons_" (the messages say hons_sim); the generator replaces it, at the start of
a word, by the spec's name when it copies a section. Sections: a comment line holding only
"hons-runtime:" and a section name opens a section that runs to the next such line; "oddpow" is
pasted only when the printed plant calls it. This docstring and the "standalone" section are never
pasted: the latter holds stand-ins for the spec part so that this module imports and lints alone.
"""

# hons-runtime: head
from __future__ import annotations

import importlib
import math
import os
import sys
import time
import types

import numpy as np


def _controller_module(module: str) -> types.ModuleType:
    """The generated controller module beside this file (NAME_controller.py), imported by name."""
    here = os.path.dirname(os.path.abspath(__file__))
    if here not in sys.path:
        sys.path.insert(0, here)
    return importlib.import_module(module)


# hons-runtime: standalone
# Stand-ins for the spec part (never pasted): NAME_sim.py defines these from the spec.
ctl = None  # the spec's NAME_controller module
N = 0
COLUMNS: tuple[str, ...] = ()
BREAKS: tuple[float, ...] = ()
X0: tuple[float, ...] = ()
DEFAULTS: dict[str, float] = {}


def plant(t: float, x, u: float) -> list[float]:
    """The nominal plant (12): the spec part prints its rows."""
    raise NotImplementedError


def bounds(t: float) -> tuple[list[float], list[float]]:
    """L_i(t), H_i(t): the spec part prints them from the spec's pieces."""
    raise NotImplementedError


def reference(t: float) -> float:
    """y_d(t): the spec part prints it."""
    raise NotImplementedError


# hons-runtime: oddpow
def _oddpow(x: float, r: float) -> float:
    """sign(x)|x|^r, as in the controller."""
    return math.copysign(abs(x)**r, x)


# hons-runtime: body

STATUS = ("completed", "boundary exit", "divergence", "stall", "step cap", "wall-clock cap", "non-finite value")
COMPLETED, BOUNDARY, DIVERGENCE, STALL, STEP_CAP, WALL_CAP, NONFINITE = range(7)
PLANT_NONFINITE = 10
USAGE = ("usage: hons_sim.py [--sampled DT] [--horizon T] [--every S] [--rtol R] [--atol A] "
         "[--max-steps N] [--max-wall S]")


class _Stop(Exception):
    def __init__(self, status: int, t: float, state: int = 0) -> None:
        super().__init__(STATUS[status])
        self.status, self.t, self.state = status, t, state


class _RhsError(Exception):
    def __init__(self, code: int, fault: int = 0) -> None:
        super().__init__(code)
        self.code, self.fault = code, fault


_C = (0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0)
_A = ((), (1 / 5,), (3 / 40, 9 / 40), (44 / 45, -56 / 15, 32 / 9),
      (19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729),
      (9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656),
      (35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84))
_E = np.array((71 / 57600, 0.0, -71 / 16695, 71 / 1920, -17253 / 339200, 22 / 525, -1 / 40))


class _Run:
    def __init__(self, opts: dict) -> None:
        self.o = opts
        self.sampled = opts["dt"] > 0.0
        self.theta = np.array(ctl.THETA0, dtype=float)
        self.u = 0.0
        self.code = 0
        self.fault = 0
        self.stats = {"steps": 0, "rejected": 0, "rhs_evals": 0, "hmin": math.inf, "hmax": 0.0}
        self.started = time.monotonic()
        self.last: np.ndarray | None = None

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        try:
            return self._rhs(t, y)
        except (ArithmeticError, ValueError):  # Python raises where C gives inf or NaN
            raise _RhsError(PLANT_NONFINITE) from None

    def _rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        self.stats["rhs_evals"] += 1
        if self.sampled:
            dx = np.array(plant(t, [float(v) for v in y], self.u))
        else:
            sig = ctl.evaluate(y[N:], t, y[:N])
            if sig.code != ctl.OK:
                self.code, self.fault = sig.code, sig.fault_state
                raise _RhsError(sig.code, sig.fault_state)
            dx = np.array(plant(t, [float(v) for v in y[:N]], sig.u) + list(sig.theta_dot))
            self.u = sig.u
        if not np.all(np.isfinite(dx)):
            raise _RhsError(PLANT_NONFINITE)
        return dx

    def check(self, t: float, y: np.ndarray) -> None:
        div = self.o["divergence"]
        for i, v in enumerate(y[:N]):
            if not abs(v) <= div:
                raise _Stop(DIVERGENCE, t, i + 1)
        if not np.all(np.isfinite(y)):
            raise _Stop(NONFINITE, t)
        if self.sampled:
            lo, hi = bounds(t)
            for i in range(N):
                if not lo[i] < y[i] < hi[i]:
                    raise _Stop(BOUNDARY, t, i + 1)

    def advance(self, ta: float, tb: float, y: np.ndarray, h: float, right_start: bool) -> tuple[np.ndarray, float]:
        """y from ta to tb exactly with error control; returns (y, next step size)."""
        o, st = self.o, self.stats
        t = ta
        k1 = None
        last_fail = 0
        while t < tb:
            if st["steps"] + st["rejected"] >= o["max_steps"]:
                raise _Stop(STEP_CAP, t)
            if (st["steps"] + st["rejected"]) % 256 == 0 and time.monotonic() - self.started > o["max_wall_s"]:
                raise _Stop(WALL_CAP, t)
            hh, land = h, False
            if hh >= tb - t:
                hh, land = tb - t, True
            floor_h = 1e-14 * max(1.0, abs(t))
            if k1 is None:
                ts = math.nextafter(t, tb) if right_start and t == ta else t
                try:
                    k1 = self.rhs(ts, y)
                except _RhsError as exc:
                    raise _Stop(BOUNDARY if exc.code == ctl.ERR_CONSTRAINT else NONFINITE, t, exc.fault) from None
            k = [k1]
            failed = False
            for s in range(1, 7):
                yt = y + hh * sum(a * kj for a, kj in zip(_A[s], k, strict=True))
                try:
                    k.append(self.rhs(tb if land and s >= 5 else t + _C[s] * hh, yt))
                except _RhsError as exc:
                    failed, last_fail = True, exc.code
                    break
                if s == 6:
                    ynew = yt
            if failed:
                st["rejected"] += 1
                h = 0.25 * hh
                if h < floor_h:
                    raise _Stop(BOUNDARY if last_fail == ctl.ERR_CONSTRAINT else STALL, t, self.fault)
                continue
            err = hh * sum(e * kj for e, kj in zip(_E, k, strict=True))
            scale = o["atol"] + o["rtol"] * np.maximum(np.abs(y), np.abs(ynew))
            e = math.sqrt(float(np.mean((err / scale) ** 2)))
            if not math.isfinite(e):
                e = 1e10
            fac = 0.9 * e ** -0.2 if e > 0.0 else 5.0
            if e <= 1.0:
                st["steps"] += 1
                st["hmin"] = min(st["hmin"], hh)
                st["hmax"] = max(st["hmax"], hh)
                t = tb if land else t + hh
                y = ynew
                k1 = k[6]
                self.last = y  # the state a stop is reported with
                self.check(t, y)
                if not land or hh < h:
                    h = hh * min(5.0, max(0.2, fac))
            else:
                st["rejected"] += 1
                h = hh * max(0.2, fac)
                if h < floor_h:
                    raise _Stop(STALL, t)
        return y, h

    def row(self, t: float, x, theta, u: float) -> list[float]:
        try:
            sig = ctl.evaluate(theta, t, x)
            e, alpha = list(sig.e), list(sig.alpha)
        except (ArithmeticError, ValueError):  # a stop row far outside: as the C (zeros)
            e, alpha = [0.0] * N, [0.0] * N
        lo, hi = bounds(t)
        return ([t] + [float(v) for v in x] + [float(v) for v in theta] + [u, reference(t)]
                + e + alpha + lo + hi)


def _next_break(t: float) -> float:
    return min((b for b in BREAKS if b > t), default=math.inf)


def simulate(**overrides) -> tuple[np.ndarray, dict]:
    """Run with DEFAULTS updated by ``overrides`` (horizon, every, dt, rtol, atol, max_steps,
    max_wall_s, divergence, x0); returns (rows as an array with COLUMNS, result dict)."""
    o = dict(DEFAULTS)
    x0 = overrides.pop("x0", X0)
    unknown = set(overrides) - set(o)
    if unknown:
        raise TypeError(f"unknown options: {sorted(unknown)}")
    o.update(overrides)
    run = _Run(o)
    rows: list[list[float]] = []
    y = np.array(list(x0) + list(run.theta), dtype=float)
    status, t, state = COMPLETED, 0.0, 0
    ctrl = ctl.Controller()
    try:
        if not run.sampled:
            try:
                d0 = run.rhs(0.0, y)
            except _RhsError as exc:
                raise _Stop(BOUNDARY, 0.0, exc.fault) from None
            scale = o["atol"] + o["rtol"] * np.abs(y)
            dn = math.sqrt(float(np.mean((d0 / scale) ** 2)))
            h = max(min(o["every"], 1e-2 / dn) if dn > 0 else o["every"], 1e-12)
            rows.append(run.row(0.0, y[:N], y[N:], run.u))
            out_k = 1
            while t < o["horizon"]:
                t_out = min(out_k * o["every"], o["horizon"])
                if o["horizon"] - t_out < 1e-9 * o["every"]:
                    t_out = o["horizon"]
                t_next = min(t_out, _next_break(t))
                y, h = run.advance(t, t_next, y, h, t in BREAKS)
                t = t_next
                if t >= t_out:
                    run.rhs(t, y)
                    rows.append(run.row(t, y[:N], y[N:], run.u))
                    out_k += 1
        else:
            dt = o["dt"]
            h = dt  # not tied to the row spacing, so rows never change the trajectory
            k, row_k = 0, 0  # the next row is at row_k * every (a product: no drift from summing)
            while True:
                tk = k * dt
                if tk >= o["horizon"] - 1e-9 * dt:
                    t = o["horizon"]
                    break
                tk1 = min((k + 1) * dt, o["horizon"])
                if tk1 > o["horizon"] - 1e-9 * dt:
                    tk1 = o["horizon"]
                before = ctrl.theta.copy()
                try:
                    u = ctrl.step(tk, y[:N], tk1 - tk)
                except (ArithmeticError, ValueError) as exc:
                    if not isinstance(exc, ctl.ControllerError):
                        raise _Stop(NONFINITE, tk) from None
                    run.code = exc.code
                    raise _Stop(BOUNDARY if exc.code == ctl.ERR_CONSTRAINT else NONFINITE, tk, exc.state) from None
                if tk >= row_k * o["every"] - 1e-9 * dt:
                    rows.append(run.row(tk, y[:N], before, u))
                    while row_k * o["every"] <= tk + 1e-9 * dt:
                        row_k += 1
                run.u = u
                xs, h = run.advance(tk, tk1, y[:N].copy(), h, False)
                t = tk1
                y = np.concatenate([xs, ctrl.theta])
                k += 1
            rows.append(run.row(t, y[:N], y[N:], run.u))
    except _Stop as stop:
        status, t, state = stop.status, stop.t, stop.state
        if run.last is not None and stop.status in (BOUNDARY, DIVERGENCE) and run.last.size in (N, 2 * N):
            y = np.concatenate([run.last, y[run.last.size:]])
    except _RhsError as exc:
        status, state = (BOUNDARY if exc.code == ctl.ERR_CONSTRAINT else NONFINITE), exc.fault
    if status != COMPLETED:
        # one more row where the run stopped (the state may be outside its set; e, alpha are 0 then)
        theta = ctrl.theta if run.sampled else y[N:]
        if not rows or t > rows[-1][0]:
            rows.append(run.row(t, y[:N], theta, run.u))
    if status != COMPLETED and state == 0:
        lo, hi = bounds(t)
        margins = [min(y[i] - lo[i], hi[i] - y[i]) for i in range(N)]
        state = 1 + int(np.argmin(margins))
    result = {"status": STATUS[status], "t": t if status != COMPLETED else o["horizon"], "state": state,
              "code": run.code, "x": [float(v) for v in y[:N]], "u": run.u, **run.stats}
    if state > 0:
        lo, hi = bounds(result["t"])
        result.update(value=float(y[state - 1]), lower=lo[state - 1], upper=hi[state - 1])
    return np.array(rows, dtype=float).reshape(-1, len(COLUMNS)), result


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    names = {"--sampled": "dt", "--horizon": "horizon", "--every": "every", "--rtol": "rtol",
             "--atol": "atol", "--max-steps": "max_steps", "--max-wall": "max_wall_s"}
    opts: dict = {}
    if len(argv) % 2:
        print(f"hons_sim: missing value\n{USAGE}", file=sys.stderr)
        return 2
    for flag, text in zip(argv[::2], argv[1::2], strict=True):
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if flag not in names or not (math.isfinite(value) and value > 0):
            print(f"hons_sim: bad option {flag} {text}\n{USAGE}", file=sys.stderr)
            return 2
        opts[names[flag]] = int(value) if flag == "--max-steps" else value
    rows, res = simulate(**opts)
    out = sys.stdout
    out.write(",".join(COLUMNS) + "\n")
    for row in rows:
        out.write(",".join(repr(float(v)) for v in row) + "\n")
    out.flush()
    print(f"hons_sim: {res['status']} at t = {res['t']:.9g} after {res['steps']} steps "
          f"({res['rejected']} rejected, {res['rhs_evals']} evaluations)", file=sys.stderr)
    if res["status"] != "completed" and res["state"]:
        print(f"hons_sim: state {res['state']} = {res['value']:.9g}, bounds ({res['lower']:.9g}, "
              f"{res['upper']:.9g})", file=sys.stderr)
    return 0 if res["status"] == "completed" else 1


if __name__ == "__main__":
    raise SystemExit(main())
