"""FmuSim's loop in C (``templates/fmu_loop.c.j2``): its source, and the ctypes call of one run.

The C receives the FMU's fmi2SetReal / fmi2GetReal / fmi2DoStep as function pointers taken from
the library FMPy loaded, and the instance FMPy initialised, so FMPy still reads, validates,
instantiates and sets up the FMU; only the per-sample calls skip Python. One run of Example 1
(20 000 samples) then costs milliseconds instead of seconds (benchmarks/bench_fmu.py).
"""

from __future__ import annotations

import ctypes
import time
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from hons_codegen.fmu.build import _env
from hons_codegen.fmu.plant import PlantFmu
from hons_codegen.spec.model import Spec

if TYPE_CHECKING:
    from fmpy.fmi2 import FMU2Slave

# the C loop's status codes, by the names FmuSim's stop records use
STATUS = {0: "completed", 1: "boundary_exit", 2: "divergence", 3: "nonfinite", 4: "refused", 5: "fmu_error",
          6: "wall_cap"}


def loop_source(spec: Spec) -> str:
    return _env().get_template("fmu_loop.c.j2").render(name=spec.name, NAME=spec.name.upper())


class CLoop:
    """The ctypes view of ``NAME_fmu_loop`` bound to one FMPy ``FMU2Slave``."""

    def __init__(self, lib: ctypes.CDLL, spec: Spec, fmu: FMU2Slave) -> None:
        n = spec.n
        self.spec, self.fmu, self.n = spec, fmu, n
        dp, vp = ctypes.POINTER(ctypes.c_double), ctypes.c_void_p

        class Run(ctypes.Structure):
            _fields_ = [("component", vp), ("set_real", vp), ("get_real", vp), ("do_step", vp),
                        ("vr_x", ctypes.c_uint * n), ("vr_u", ctypes.c_uint),
                        ("dt", ctypes.c_double), ("horizon", ctypes.c_double), ("every", ctypes.c_double),
                        ("divergence", ctypes.c_double), ("max_wall_s", ctypes.c_double), ("noise", dp),
                        ("noise_rows", ctypes.c_long),
                        ("delay", ctypes.c_int), ("lo", dp), ("hi", dp), ("ngrid", ctypes.c_long),
                        ("rows", dp), ("capacity", ctypes.c_long), ("nrows", ctypes.c_long),
                        ("steps", ctypes.c_long), ("status", ctypes.c_int), ("state", ctypes.c_int),
                        ("code", ctypes.c_int), ("t_stop", ctypes.c_double)]

        self.Run = Run
        self._loop = getattr(lib, f"{spec.name}_fmu_loop")
        self._loop.argtypes = [vp, ctypes.POINTER(Run)]
        self._loop.restype = ctypes.c_int

    def _fn(self, name: str) -> int:
        return ctypes.cast(getattr(self.fmu.dll, name), ctypes.c_void_p).value

    def run(self, s: ctypes.Structure, grid: tuple[np.ndarray, ...], dt: float, horizon: float, every: float,
            noise: np.ndarray | None, delay: int, divergence: float, plant: PlantFmu,
            progress: Callable[[float, float], None] | None, started: float) -> tuple:
        """One run from the initialised FMU: (raw rows, C status, state, code, t_stop, steps)."""
        n = self.n
        t, lo, hi, _ = grid
        lo_c, hi_c = np.ascontiguousarray(lo, dtype=float), np.ascontiguousarray(hi, dtype=float)
        cap = int(horizon / min(every, dt)) + 16
        rows = np.zeros((cap, 2 + 4 * n))
        r = self.Run()
        r.component = self.fmu.component
        r.set_real, r.get_real, r.do_step = (self._fn("fmi2SetReal"), self._fn("fmi2GetReal"),
                                             self._fn("fmi2DoStep"))
        for i, vr in enumerate(plant.vr_states):
            r.vr_x[i] = vr
        r.vr_u = plant.vr_u
        r.dt, r.horizon, r.every, r.divergence = dt, horizon, every, divergence
        r.max_wall_s = self.spec.simulation.max_wall_s
        dp = ctypes.POINTER(ctypes.c_double)
        if noise is not None:
            r.noise, r.noise_rows = noise.ctypes.data_as(dp), noise.shape[0]
        r.delay = delay
        r.lo, r.hi, r.ngrid = lo_c.ctypes.data_as(dp), hi_c.ctypes.data_as(dp), t.size
        r.rows, r.capacity = rows.ctypes.data_as(dp), cap
        self._loop(ctypes.byref(s), ctypes.byref(r))
        if progress is not None:
            progress(float(r.t_stop), time.perf_counter() - started)
        return rows[: r.nrows].copy(), STATUS[r.status], int(r.state), int(r.code), float(r.t_stop), int(r.steps)
