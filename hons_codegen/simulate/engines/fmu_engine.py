"""The sampled loop with the user's plant FMU in place of the nominal plant (``--plant-fmu``).

At every sample t_k the generated C controller (``NAME_controller.c`` compiled and called via
ctypes, as ``numeric.cbinding`` does) computes u from the measured state (x plus that sample's
noise) and advances theta-hat over the sample; the FMU (FMI 2.0 Co-Simulation, instantiated and
initialised through FMPy) is stepped over [t_k, t_k+1] with u held. x(0), the plant parameters
and the disturbance scale are set on the FMU by name before initialisation; noise (times a
per-state gain), a delay of up to ``MAX_DELAY`` samples and u_max act exactly as in ``CSim``.
The bounds are checked at every sample (the FMU's internal steps are its own), and the table is
the one ``CSim`` returns.

The loop itself runs in C (``templates/fmu/fmu_loop.c.j2``, built with the controller) through
the FMU's own fmi2SetReal / fmi2DoStep / fmi2GetReal, which FMPy loaded; ``loop="python"``
steps the same FMU through FMPy's Python calls instead (slower, the reference the tests hold the
C loop against).
"""

from __future__ import annotations

import ctypes
import math
import os
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from hons_codegen.codegen.emit import render
from hons_codegen.derive.plant import columns
from hons_codegen.fmu.plant import PlantFmu, open_plant_fmu
from hons_codegen.numeric.cbinding import CController, fill_params, params_struct
from hons_codegen.numeric.cbuild import BuildError, build_shared, find_cc
from hons_codegen.numeric.plant import bounds_on_grid, reference_on_grid
from hons_codegen.simulate.trajectory import Trajectory, json_number
from hons_codegen.spec.deployment_section import PlantFmuNames
from hons_codegen.spec.model import Spec

MAX_DELAY = 8  # the C loop's FL_MAX_DELAY, as the sim runtime's HONS_SIM_MAX_DELAY
# sample times, lower and upper bounds on them (n x samples), y_d on them
Grid = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]
# raw rows (t, x, theta-hat before the step, u held, e, alpha), status, 1-based state, code, t_stop, steps
LoopResult = tuple[np.ndarray, str, int, int, float, int]


class FmuSimError(RuntimeError):
    """The controller did not build, or the FMU could not be instantiated or initialised."""


class FmuSim:
    """Build the controller once and open the plant FMU once; run many sampled loops.

    The interface is ``CSim``'s: ``FmuSim(spec, fmu_path)`` then ``run(dt, horizon, every, x0,
    progress, *, plant_params, noise, delay, disturbance, design)`` returns the same
    ``Trajectory`` (engine "fmu"), and ``close()`` frees it. A robust ``Evaluator`` swaps it in
    for its ``CSim`` as ``evaluator.sim = FmuSim(spec, path)``: every case then sets x(0), the
    drawn plant parameters (by name, ``deployment.plant_fmu.params``), the noise and the delay on
    the FMU loop instead. ``plant_params`` is in ``spec.plant_params`` order, as for ``CSim``; a
    parameter the FMU does not have must keep its nominal value. ``dt`` None is the spec's
    deployment.dt (else simulation.sampled.dt): the FMU loop is sampled only.
    """

    def __init__(self, spec: Spec, fmu_path: str | Path, names: PlantFmuNames | None = None, *,
                 loop: str = "c") -> None:
        from fmpy.fmi2 import FMU2Slave

        if loop not in ("c", "python"):
            raise ValueError("loop is 'c' or 'python'")
        self.spec, self.loop = spec, loop
        self.plant: PlantFmu = open_plant_fmu(fmu_path, spec, names)
        cc = find_cc()
        if cc is None:
            self.plant.close()
            raise FmuSimError("no C compiler (cc, gcc or clang) on PATH")
        self._dir = tempfile.TemporaryDirectory(prefix="hons-fmusim-")
        work = Path(self._dir.name)
        for fname, text in render(spec).files.items():
            (work / fname).write_text(text, encoding="utf-8")
        srcs = [work / f"{spec.name}_controller.c"]
        if loop == "c":
            from hons_codegen.fmu.loop import loop_source

            (work / f"{spec.name}_fmu_loop.c").write_text(loop_source(spec), encoding="utf-8")
            srcs.append(work / f"{spec.name}_fmu_loop.c")
        try:
            so = build_shared(cc, srcs, work / f"lib{spec.name}_fmuloop.so")
        except BuildError as exc:
            self.close()
            raise FmuSimError(str(exc)) from None
        self.lib = ctypes.CDLL(str(so))
        self.ctl = CController.for_spec(self.lib, spec)
        st = ctypes.POINTER(self.ctl.State)
        self._step = getattr(self.lib, f"{spec.name}_step_signals")
        self._step.argtypes = [st, self.ctl.real, self.ctl.Arr, self.ctl.real, ctypes.POINTER(self.ctl.Signals)]
        self._step.restype = ctypes.c_int
        md = self.plant.md
        cwd = os.getcwd()
        try:
            self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=str(self.plant.folder),
                                 modelIdentifier=md.coSimulation.modelIdentifier, instanceName="plant")
        except Exception as exc:  # the binary does not load (another architecture, a missing library)
            os.chdir(cwd)  # FMPy changes into binaries/ to load and stays there when loading fails
            self.close()
            raise FmuSimError(f"{self.plant.path}: the FMU's binary cannot be loaded: {exc}") from None
        self._grids: dict[tuple[float, float], Grid] = {}
        try:
            self.fmu.instantiate(loggingOn=False)
        except Exception as exc:
            self.close()
            raise FmuSimError(f"{self.plant.path}: the FMU could not be instantiated: {exc}") from None
        self._fresh = True
        if loop == "c":
            from hons_codegen.fmu.loop import CLoop

            self._cloop = CLoop(self.lib, spec, self.fmu)

    def close(self) -> None:
        fmu = getattr(self, "fmu", None)
        if fmu is not None:
            try:
                fmu.freeInstance()  # and the library
            except Exception:  # never instantiated
                pass
            self.fmu = None
        self.plant.close()
        self._dir.cleanup()

    # ------------------------------------------------------------------ set-up of one run

    def _grid(self, dt: float, horizon: float) -> Grid:
        """Sample times t_k = k dt up to the horizon (the last one the horizon), bounds, y_d."""
        key = (dt, horizon)
        if key not in self._grids:
            k = int(math.floor(horizon / dt + 1e-9))
            t = np.arange(k + 1) * dt
            if t[-1] < horizon - 1e-9 * dt:
                t = np.append(t, horizon)
            else:
                t[-1] = horizon if abs(t[-1] - horizon) <= 1e-9 * dt else t[-1]
            lo, hi = bounds_on_grid(self.spec, t)
            self._grids = {key: (t, lo, hi, reference_on_grid(self.spec, t))}
        return self._grids[key]

    def _start(self, horizon: float, x0: list[float], plant_params: list[float] | None, disturbance: bool) -> None:
        """Instantiate the FMU and initialise it with x(0), the parameters and the disturbance scale."""
        spec, p = self.spec, self.plant
        f = self.fmu
        if self._fresh:
            self._fresh = False
        else:
            f.reset()  # one instance for every run (FMPy's freeInstance also unloads the library)
        f.setupExperiment(startTime=0.0, stopTime=horizon)
        vrs, vals = list(p.vr_states), [float(v) for v in x0]
        if plant_params is not None:
            for (key, nominal), v in zip(spec.plant_params.items(), plant_params, strict=True):
                if key in p.vr_params:
                    vrs.append(p.vr_params[key])
                    vals.append(float(v))
                elif float(v) != float(nominal):
                    raise ValueError(f"the plant FMU has no parameter for '{key}', so it cannot be set to {v:g}")
        if p.vr_disturbance is not None:
            vrs.append(p.vr_disturbance)
            vals.append(1.0 if disturbance else 0.0)
        f.setReal(vrs, vals)
        f.enterInitializationMode()
        f.exitInitializationMode()

    def _state(self, design: dict | None, keep: list) -> ctypes.Structure:
        s = self.ctl.state()
        if design is not None:
            if not self.spec.runtime_params:
                raise ValueError("a design at run time needs a spec built with codegen.runtime_params")
            rec = fill_params(params_struct(self.spec.n, self.spec.real), design)
            keep.append(rec)
            init = getattr(self.lib, f"{self.spec.name}_init_params")
            init.argtypes, init.restype = [ctypes.c_void_p, ctypes.c_void_p], None
            init(ctypes.byref(s), ctypes.byref(rec))
        return s

    # ------------------------------------------------------------------ the run

    def run(self, dt: float | None = None, horizon: float | None = None, every: float | None = None,
            x0: list[float] | None = None, progress: Callable[[float, float], None] | None = None, *,
            plant_params: list[float] | None = None, noise: np.ndarray | None = None, delay: int = 0,
            disturbance: bool = False, design: dict | None = None,
            noise_gain: list[float] | None = None) -> Trajectory:
        """The sampled loop over [0, horizon] with period dt; rows every ``every`` (default
        simulation.output_dt), as ``CSim.run``."""
        spec, sim = self.spec, self.spec.simulation
        dt = dt or (spec.deployment.dt if spec.deployment is not None else sim.sampled.dt)
        horizon = sim.horizon if horizon is None else horizon
        every = sim.output_dt if every is None else every
        if not (dt > 0 and horizon > 0 and every > 0):
            raise ValueError("dt, horizon and every must be > 0")
        x0 = [float(v) for v in (spec.x0 if x0 is None else x0)]
        if noise is not None:
            noise = np.ascontiguousarray(noise, dtype=float)
            if noise.ndim != 2 or noise.shape[1] != spec.n:
                raise ValueError(f"noise must have shape (samples, {spec.n})")
            if noise_gain is not None:  # CSim's per-state gain: the seeded draws scaled, not redrawn
                noise = np.ascontiguousarray(noise * np.asarray(noise_gain, dtype=float))
        if not 0 <= int(delay) <= MAX_DELAY:
            raise ValueError(f"delay: expected 0 to {MAX_DELAY} samples, got {delay}")
        grid = self._grid(dt, horizon)
        keep: list = []
        s = self._state(design, keep)
        started = time.perf_counter()
        try:
            self._start(horizon, x0, plant_params, disturbance)
        except Exception as exc:  # FMPy raises on an fmi2Error / fmi2Fatal of the FMU
            if isinstance(exc, ValueError):
                raise
            raise FmuSimError(f"{self.plant.path}: the FMU could not be initialised with x(0) = {x0}, "
                              f"the plant parameters and the disturbance scale: {exc}") from None
        try:
            if self.loop == "c":
                out = self._cloop.run(s, grid, dt, horizon, every, noise, int(delay), sim.divergence,
                                      self.plant, progress, started)
            else:
                out = self._run_python(s, grid, dt, horizon, every, noise, int(delay), progress, started)
        finally:
            try:
                self.fmu.terminate()
            except Exception:  # a failed step may leave the FMU unable to terminate; reset follows
                pass
        raw, status, state, code, t_stop, steps = out
        stop = None
        if status != "completed":
            status, stop = self._stop(status, state, code, t_stop, raw[-1, 1:1 + spec.n])
        data = self._table(raw, grid)
        stats: dict = {"steps": steps, "fmu": self.plant.path.name}
        dist = spec.deployment.disturbance if spec.deployment is not None else 0
        if disturbance and dist != 0 and self.plant.vr_disturbance is None:
            stats["disturbance"] = "not applied: the FMU has no disturbance scale (deployment.plant_fmu.disturbance)"
        return Trajectory("fmu", "sampled", dt, columns(spec), data, status, stop, stats,
                          time.perf_counter() - started)

    def _run_python(self, s: ctypes.Structure, grid: Grid, dt: float, horizon: float, every: float,
                    noise: np.ndarray | None, delay: int, progress: Callable[[float, float], None] | None,
                    started: float) -> LoopResult:
        """The loop in Python through FMPy's calls: the reference the C loop is held against.
        Returns what ``CLoop.run`` does: raw rows, status, 1-based state, code, t_stop, steps."""
        n, ctl = self.spec.n, self.ctl
        t_grid, lo, hi, _ = grid
        f, p = self.fmu, self.plant
        x = np.array(f.getReal(list(p.vr_states)), dtype=float)
        rows: list[list[float]] = []  # t, x, theta-hat before the step, u held, e, alpha
        u_held = 0.0
        pending = [float(ctl.real(float(self.spec.safe_u)).value)] * delay  # oldest first
        k = row_k = 0
        status, state, code, t_stop = "completed", 0, 0, horizon
        sig = ctl.Signals()
        last_report = started
        while True:
            tk = k * dt
            if tk >= horizon - 1e-9 * dt:
                break
            tk1 = (k + 1) * dt if (k + 1) * dt <= horizon - 1e-9 * dt else horizon
            xr = x + (noise[k] if noise is not None and k < noise.shape[0] else 0.0)
            theta_before = list(s.theta)
            rc = self._step(ctypes.byref(s), tk, ctl.Arr(*xr), tk1 - tk, ctypes.byref(sig))
            if rc != 0:
                status, state, code, t_stop = "refused", sig.fault_state, rc, tk
                break
            ur = float(sig.u)
            if delay > 0:  # apply the u computed `delay` samples ago
                pending.append(ur)
                ur = pending.pop(0)
            if tk >= row_k * every - 1e-9 * dt:
                rows.append([tk, *x, *theta_before, ur, *sig.e, *sig.alpha])
                while row_k * every <= tk + 1e-9 * dt:
                    row_k += 1
            u_held = ur
            try:
                f.setReal([p.vr_u], [ur])
                f.doStep(currentCommunicationPoint=tk, communicationStepSize=tk1 - tk)
                x = np.array(f.getReal(list(p.vr_states)), dtype=float)
            except Exception:  # FMPy raises on fmi2Error / fmi2Fatal
                k += 1
                status, code, t_stop = "fmu_error", 3, tk
                break
            k += 1
            j = min(k, t_grid.size - 1)
            bad = self._check(x, lo[:, j], hi[:, j])
            if bad is not None:
                status, state, t_stop = bad[0], bad[1], tk1
                break
            if time.perf_counter() - started > self.spec.simulation.max_wall_s:
                status, t_stop = "wall_cap", tk1
                break
            if progress is not None and time.perf_counter() - last_report > 1.0:
                last_report = time.perf_counter()
                progress(tk1, last_report - started)
        if status == "completed" or not rows or t_stop > rows[-1][0]:
            _, sig2 = ctl.evaluate(s, t_stop, list(x))
            rows.append([t_stop, *x, *s.theta, u_held, *sig2.e, *sig2.alpha])
        return np.array(rows, dtype=float).reshape(-1, 2 + 4 * n), status, state, code, t_stop, k

    def _check(self, x: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> tuple[str, int] | None:
        """After a step: a non-finite state, divergence, or a state outside its bounds at the sample."""
        if not np.all(np.isfinite(x)):
            return "nonfinite", 0
        big = np.flatnonzero(~(np.abs(x) <= self.spec.simulation.divergence))
        if big.size:
            return "divergence", int(big[0]) + 1
        out = np.flatnonzero(~((x > lo) & (x < hi)))
        if out.size:
            return "boundary_exit", int(out[0]) + 1
        return None

    def _stop(self, status: str, state: int, code: int, t: float, x: np.ndarray) -> tuple[str, dict]:
        """The Trajectory status and CSim's stop record of a run that did not complete."""
        spec = self.spec
        final = {"refused": "boundary_exit" if code == 3 else "nonfinite", "fmu_error": "nonfinite"}.get(status, status)
        i = state - 1 if state > 0 else None
        lohi = None
        if i is not None:
            lo, hi = bounds_on_grid(spec, np.array([t]))
            lohi = (float(lo[i, 0]), float(hi[i, 0]))
        detail = {"boundary_exit": "the state is outside its bound at a sample",
                  "refused": f"the controller refused the measured state (code {code})",
                  "divergence": "a state exceeded the divergence limit",
                  "nonfinite": "the plant FMU's state is not finite",
                  "fmu_error": f"the plant FMU's fmi2SetReal/fmi2DoStep/fmi2GetReal failed (status {code})",
                  "wall_cap": "wall-clock cap reached (simulation.max_wall_s)"}[status]
        return final, {"t": float(t), "state": spec.states[i].name if i is not None else None,
                       "value": float(x[i]) if i is not None else None,
                       "lower": json_number(lohi[0]) if lohi else None,
                       "upper": json_number(lohi[1]) if lohi else None,
                       "detail": detail, "x": {st.name: float(x[k]) for k, st in enumerate(spec.states)}}

    def _table(self, raw: np.ndarray, grid: Grid) -> np.ndarray:
        """Raw rows (t, x, theta-hat, u, e, alpha) as CSim's table; bounds and y_d from the spec
        (numeric.plant, the sample grid where the rows are on it), never the controller's."""
        n = self.spec.n
        t = raw[:, 0]
        tg, lo_g, hi_g, yd_g = grid
        if t.size <= tg.size and np.allclose(t, tg[: t.size], rtol=0.0, atol=1e-12):
            lo, hi, yd = lo_g[:, : t.size], hi_g[:, : t.size], yd_g[: t.size]
        else:
            lo, hi = bounds_on_grid(self.spec, t)
            yd = reference_on_grid(self.spec, t)
        data = np.zeros((t.size, 3 + 6 * n))
        data[:, : 2 + 2 * n] = raw[:, : 2 + 2 * n]
        data[:, 2 + 2 * n] = yd
        data[:, 3 + 2 * n: 3 + 4 * n] = raw[:, 2 + 2 * n: 2 + 4 * n]
        data[:, 3 + 4 * n: 3 + 5 * n] = lo.T
        data[:, 3 + 5 * n: 3 + 6 * n] = hi.T
        return data
