"""The emitted C simulation (NAME_sim.c + NAME_controller.c), compiled on the fly and run via ctypes.

This is what runs the sampled-data loop for ``simulate`` (and the continuous one with
``--engine c``): exactly the code ``generate`` writes, so its answer is about the firmware's
controller, not about a model of it.
"""

from __future__ import annotations

import ctypes
import math
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from hons_codegen.codegen.backends.c.sim_structs import ctypes_structs
from hons_codegen.codegen.emit import render
from hons_codegen.derive.plant import columns
from hons_codegen.numeric.cbinding import fill_params, params_struct
from hons_codegen.numeric.cbuild import BuildError, build_shared, find_cc
from hons_codegen.simulate.engines.casadi_engine import STATUSES, Trajectory, json_number
from hons_codegen.spec.model import Spec

_PROGRESS = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_double, ctypes.c_long)


class CompileError(RuntimeError):
    """No C compiler, or the generated simulation did not compile (the message has the compiler output)."""


compiler = find_cc


class CSim:
    """Build once, run many times (find-max-dt bisects over dt with one build)."""

    def __init__(self, spec: Spec) -> None:
        self.spec = spec
        cc = compiler()
        if cc is None:
            raise CompileError("no C compiler (cc, gcc or clang) on PATH")
        self._dir = tempfile.TemporaryDirectory(prefix="hons-sim-")
        work = Path(self._dir.name)
        for fname, text in render(spec).files.items():
            (work / fname).write_text(text, encoding="utf-8")
        name = spec.name
        try:
            so = build_shared(cc, [work / f"{name}_sim.c", work / f"{name}_controller.c"], work / f"lib{name}_sim.so",
                              defines=(f"{name.upper()}_SIM_NO_MAIN",), cached=True)
        except BuildError as exc:
            raise CompileError(str(exc)) from None
        self.lib = ctypes.CDLL(str(so))
        # the same field list NAME_sim.c declares its structs from
        structs = ctypes_structs(spec.n, len(spec.plant_params))
        Options, Result, Buffer = structs["sim_options"], structs["sim_result"], structs["sim_buffer"]
        self.Options, self.Result, self.Buffer = Options, Result, Buffer
        self._run = getattr(self.lib, f"{name}_sim_run")
        self._run.argtypes = [ctypes.POINTER(Options), ctypes.c_void_p, ctypes.c_void_p, ctypes.POINTER(Result)]
        self._run.restype = ctypes.c_int
        self._sink = ctypes.cast(getattr(self.lib, f"{name}_sim_buffer_sink"), ctypes.c_void_p)
        defaults = getattr(self.lib, f"{name}_sim_defaults")
        defaults.argtypes = [ctypes.POINTER(Options)]
        self._defaults = defaults
        self.ncol = getattr(self.lib, f"{name}_sim_ncol")()
        if self.ncol != len(columns(spec)):
            raise CompileError(f"the simulation writes {self.ncol} columns, expected {len(columns(spec))}")

    def close(self) -> None:
        self._dir.cleanup()

    def run(self, dt: float | None = None, horizon: float | None = None, every: float | None = None,
            x0: list[float] | None = None, progress: Callable[[float, float], None] | None = None, *,
            plant_params: list[float] | None = None, noise: np.ndarray | None = None, delay: int = 0,
            disturbance: bool | float = False, design: dict | None = None, rows: bool = True,
            method: str = "dopri5", substeps: int = 1, noise_gain: list[float] | None = None, error_after: float = 0.0,
            u_limit: float | None = None) -> Trajectory:
        """dt None or 0: continuous time; else sampled data with period dt. ``progress(t, wall)``
        is called about once a second of a long run.

        The deployment inputs (``robust``): plant parameters, a (samples, n) noise array added to
        the measured x (each column times ``noise_gain``), a delay in samples, the spec's
        disturbance on dx_n/dt (True, or its scale), and, for a spec built with
        codegen.runtime_params, a design dict (derive.params field names).

        ``rows=False`` writes no table: the run loop's own measurements (``Trajectory.measures``:
        margin, points outside, error from ``error_after`` on, max |u|, time at ``u_limit``) are
        then all there is, which is what a Monte Carlo case needs. ``method="rk4"`` integrates the
        plant by ``substeps`` fixed RK4 steps per sample instead of the adaptive DOPRI5."""
        spec, sim = self.spec, self.spec.simulation
        o = self.Options()
        self._defaults(ctypes.byref(o))
        o.horizon = sim.horizon if horizon is None else horizon
        o.every = sim.output_dt if every is None else every
        o.dt = dt or 0.0
        if x0 is not None:
            for i, v in enumerate(x0):
                o.x0[i] = v
        keep: list = []  # buffers the C reads during the run
        if plant_params is not None:
            for i, v in enumerate(plant_params):
                o.plant_params[i] = float(v)
        if noise is not None:
            arr = np.ascontiguousarray(noise, dtype=float)
            if arr.ndim != 2 or arr.shape[1] != spec.n:
                raise ValueError(f"noise must have shape (samples, {spec.n})")
            keep.append(arr)
            o.noise = arr.ctypes.data_as(ctypes.POINTER(ctypes.c_double))
            o.noise_rows = arr.shape[0]
        o.delay = int(delay)
        if noise_gain is not None:
            for i, v in enumerate(noise_gain):
                o.noise_gain[i] = float(v)
        o.disturbance = float(disturbance)
        o.method = {"dopri5": 0, "rk4": 1}[method]
        o.substeps = int(substeps)
        o.error_after = float(error_after)
        o.u_limit = 0.0 if u_limit is None else float(u_limit)
        if design is not None:
            if not spec.runtime_params:
                raise ValueError("a design at run time needs a spec built with codegen.runtime_params")
            rec = fill_params(params_struct(spec.n, spec.real), design)
            keep.append(rec)
            o.design = ctypes.cast(ctypes.byref(rec), ctypes.c_void_p)
        step = min(o.every, o.dt) if o.dt > 0 else o.every
        cap = int(o.horizon / step) + 16 + 2 * len(spec.states) * 64 if rows or o.dt <= 0 else 0
        data = np.zeros((cap, self.ncol))
        buf = self.Buffer(data.ctypes.data_as(ctypes.POINTER(ctypes.c_double)), cap, 0)
        sink = self._sink if rows or o.dt <= 0 else None
        res = self.Result()
        started = time.perf_counter()
        callback = None
        if progress is not None:
            callback = _PROGRESS(lambda _ctx, t, _steps: progress(t, time.perf_counter() - started))
            o.progress = ctypes.cast(callback, ctypes.c_void_p)
        rc = self._run(ctypes.byref(o), sink, ctypes.byref(buf), ctypes.byref(res))
        wall = time.perf_counter() - started
        del keep
        if rc < 0:
            raise ValueError("the C simulation rejected its options")
        status = STATUSES[res.status] if 0 <= res.status < len(STATUSES) else "nonfinite"
        stop = None
        if status != "completed":
            i = max(res.state, 1) - 1
            stop = {"t": res.t, "state": spec.states[i].name if res.state > 0 else None,
                    "value": res.value if res.state > 0 else None,
                    "lower": json_number(res.lower) if res.state > 0 else None,
                    "upper": json_number(res.upper) if res.state > 0 else None,
                    "detail": _detail(status, res.code, res.h, res.value, res.lower, res.upper),
                    "x": {st.name: float(res.x[k]) for k, st in enumerate(spec.states)}}
        stats = {"steps": res.steps, "rejected": res.rejected, "rhs_evals": res.rhs_evals,
                 "hmin": res.hmin, "hmax": res.hmax, "rows": res.rows, "stiff_steps": res.stiff}
        mode = "sampled" if o.dt > 0 else "continuous"
        measures = None
        if o.dt > 0:
            measures = {"points": res.m_points, "outside": res.m_outside, "margin": res.m_margin,
                        "error_max": res.m_err_max, "error_rms": math.sqrt(res.m_err_sq / res.m_err_n)
                        if res.m_err_n else math.nan, "error_points": res.m_err_n, "max_abs_u": res.m_u_max,
                        "saturated_samples": res.m_sat, "samples": res.m_samples, "t_end": res.t}
        engine = "c-rk4" if o.dt > 0 and method == "rk4" else "c-dopri5"
        return Trajectory(engine, mode, o.dt if o.dt > 0 else None, columns(spec), data[: buf.rows].copy(),
                          status, stop, stats, wall, measures)


def _detail(status: str, code: int, h: float, value: float, lower: float, upper: float) -> str:
    inside = lower < value < upper
    return {"boundary_exit": ("the state is outside its bound" if not inside else
                              f"every step the integrator tries (down to {h:.3g} s) takes the state out of its "
                              "set, where the law is undefined; the last accepted state is shown"),
            "divergence": "a state exceeded the divergence limit",
            "stall": f"the step size fell to {h:.3g} (controller code {code})",
            "step_cap": "integrator step cap reached", "wall_cap": "wall-clock cap reached",
            "nonfinite": f"a non-finite value (controller code {code})"}.get(status, status)
