"""Compile a generated controller and call it through ctypes, inside the package (verify uses it).

Only the contract API of NAME_controller.h is bound (NAME_init, NAME_control), so the check
does not depend on the layout of the diagnostic struct. No compiler found: ``find_cc`` returns
None and the caller reports its check as not run.
"""

from __future__ import annotations

import ctypes
import os
import shutil
import subprocess
from pathlib import Path


class BuildError(RuntimeError):
    pass


def find_cc() -> str | None:
    env = os.environ.get("CC")
    if env and shutil.which(env):
        return shutil.which(env)
    for name in ("cc", "gcc", "clang"):
        path = shutil.which(name)
        if path:
            return path
    return None


def build_shared(cc: str, source: Path | list[Path], out: Path, defines: tuple[str, ...] = ()) -> Path:
    """cc -std=c99 -O2 -shared of one or more generated sources (verify, simulate)."""
    sources = [source] if isinstance(source, Path) else list(source)
    cmd = [cc, "-std=c99", "-O2", "-fPIC", "-shared", *(f"-D{d}" for d in defines), *map(str, sources),
           "-o", str(out), "-lm"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    if proc.returncode != 0:
        raise BuildError(f"{' '.join(cmd)} failed:\n{proc.stderr.strip()[:2000]}")
    return out


class CLaw:
    """ctypes view of NAME_init / NAME_control of a compiled NAME_controller.c."""

    def __init__(self, so: Path, name: str, n: int, real: str = "double") -> None:
        self.lib = ctypes.CDLL(str(so))
        self.n = n
        self.real = ctypes.c_float if real == "float" else ctypes.c_double

        class State(ctypes.Structure):
            _fields_ = [("theta", self.real * n)]

        self.State = State
        self.Arr = self.real * n
        self._init = getattr(self.lib, f"{name}_init")
        self._init.argtypes, self._init.restype = [ctypes.POINTER(State)], None
        self._control = getattr(self.lib, f"{name}_control")
        self._control.argtypes = [ctypes.POINTER(State), self.real, self.Arr, ctypes.POINTER(self.real), self.Arr]
        self._control.restype = ctypes.c_int

    def initial_theta(self) -> list[float]:
        s = self.State()
        self._init(ctypes.byref(s))
        return list(s.theta)

    def control(self, t: float, x: list[float], theta: list[float]) -> tuple[int, float, list[float]]:
        s = self.State()
        for i, v in enumerate(theta):
            s.theta[i] = v
        u = self.real()
        td = self.Arr()
        rc = self._control(ctypes.byref(s), t, self.Arr(*x), ctypes.byref(u), td)
        return int(rc), float(u.value), [float(v) for v in td]
