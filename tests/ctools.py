"""One helper for every codegen test: generate, compile with strict flags, load, call.

Mirrors CasADi's codegen tests: each C test is then a single call to ``build_controller``.
"""

from __future__ import annotations

import ctypes
import importlib.util
import shutil
import subprocess
import sys
from pathlib import Path

from hons_codegen.codegen.emit import generate
from hons_codegen.spec.loader import load_spec
from hons_codegen.spec.model import Spec

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
STRICT = ["-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-Wshadow", "-Wconversion",
          "-Wdouble-promotion", "-Wstrict-prototypes", "-Wmissing-prototypes", "-Wcast-qual"]


def cc() -> str:
    return shutil.which("gcc") or shutil.which("cc") or "cc"


def compile_c(sources: list[Path], out: Path, flags: list[str], shared: bool = False) -> Path:
    cmd = [cc(), *STRICT, *flags]
    if shared:
        cmd += ["-fPIC", "-shared"]
    cmd += [str(s) for s in sources] + ["-o", str(out), "-lm"]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise AssertionError(f"compile failed: {' '.join(cmd)}\n{proc.stderr}")
    if proc.stderr.strip():
        raise AssertionError(f"compiler printed diagnostics:\n{proc.stderr}")
    return out


class CController:
    """ctypes view of a compiled NAME_controller.c."""

    def __init__(self, lib: ctypes.CDLL, name: str, n: int, real: type = ctypes.c_double) -> None:
        self.lib, self.name, self.n, self.real = lib, name, n, real

        class State(ctypes.Structure):
            _fields_ = [("theta", real * n)]

        class Signals(ctypes.Structure):
            _fields_ = [("u", real), ("theta_dot", real * n), ("xi", real * n), ("e", real * n),
                        ("alpha", real * n), ("omega2", real * n), ("lower", real * n), ("upper", real * n),
                        ("mu_n", real), ("fault_state", ctypes.c_int)]

        self.State, self.Signals = State, Signals
        arr = real * n
        self.Arr = arr
        f = getattr(lib, f"{name}_init")
        f.argtypes, f.restype = [ctypes.POINTER(State)], None
        f = getattr(lib, f"{name}_control")
        f.argtypes = [ctypes.POINTER(State), real, arr, ctypes.POINTER(real), arr]
        f.restype = ctypes.c_int
        f = getattr(lib, f"{name}_step")
        f.argtypes = [ctypes.POINTER(State), real, arr, real, ctypes.POINTER(real)]
        f.restype = ctypes.c_int
        f = getattr(lib, f"{name}_evaluate")
        f.argtypes = [ctypes.POINTER(State), real, arr, ctypes.POINTER(Signals)]
        f.restype = ctypes.c_int

    def state(self, theta: list[float] | None = None):
        s = self.State()
        if theta is None:
            getattr(self.lib, f"{self.name}_init")(ctypes.byref(s))
        else:
            for i, v in enumerate(theta):
                s.theta[i] = v
        return s

    def control(self, s, t: float, x: list[float]) -> tuple[int, float, list[float]]:
        u = self.real()
        td = self.Arr()
        rc = getattr(self.lib, f"{self.name}_control")(ctypes.byref(s), t, self.Arr(*x), ctypes.byref(u), td)
        return rc, u.value, list(td)

    def step(self, s, t: float, x: list[float], dt: float) -> tuple[int, float]:
        u = self.real()
        rc = getattr(self.lib, f"{self.name}_step")(ctypes.byref(s), t, self.Arr(*x), dt, ctypes.byref(u))
        return rc, u.value

    def evaluate(self, s, t: float, x: list[float]):
        sig = self.Signals()
        rc = getattr(self.lib, f"{self.name}_evaluate")(ctypes.byref(s), t, self.Arr(*x), ctypes.byref(sig))
        return rc, sig


def build_controller(spec_path: Path, workdir: Path, flags: list[str] | None = None) -> tuple[Spec, CController, object]:
    """Generate SPEC into workdir, compile the C strictly as a shared object, import the Python."""
    spec = load_spec(spec_path)
    gen = workdir / spec.name
    generate(spec, gen)
    so = compile_c([gen / f"{spec.name}_controller.c"], gen / f"lib{spec.name}.so", flags or ["-O2"], shared=True)
    lib = ctypes.CDLL(str(so))
    real = ctypes.c_float if spec.real == "float" else ctypes.c_double
    return spec, CController(lib, spec.name, spec.n, real), import_module(gen / f"{spec.name}_controller.py")


def import_module(path: Path):
    name = f"_gen_{path.stem}_{abs(hash(str(path)))}"
    mod_spec = importlib.util.spec_from_file_location(name, path)
    assert mod_spec and mod_spec.loader
    mod = importlib.util.module_from_spec(mod_spec)
    sys.modules[name] = mod
    mod_spec.loader.exec_module(mod)
    return mod
