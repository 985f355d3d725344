"""The one ctypes binding of a compiled NAME_controller.c (the API of NAME_controller.h).

verify's implementation check and the tests call the generated C through ``CController``.
``SIGNALS`` (and ``SATURATION_SIGNALS`` after it when the spec sets deployment.u_max) is the
layout of NAME_signals, field by field in the header's order; the ctypes struct is built from
it, and a test holds it against the C compiler's offsets and the generated Python ``Signals``.
With codegen.runtime_params NAME_state also carries the pointer to the design parameters.
"""

from __future__ import annotations

import ctypes
from pathlib import Path

# (field, kind): "real" one NAME_real, "vector" NAME_real[NAME_N], "int" an int.
SIGNALS: tuple[tuple[str, str], ...] = (
    ("u", "real"), ("theta_dot", "vector"), ("xi", "vector"), ("e", "vector"), ("alpha", "vector"),
    ("omega2", "vector"), ("lower", "vector"), ("upper", "vector"), ("mu_n", "real"), ("fault_state", "int"),
)
SATURATION_SIGNALS: tuple[tuple[str, str], ...] = (("u_unsat", "real"), ("saturated", "int"))


def signal_fields(saturation: bool = False) -> tuple[tuple[str, str], ...]:
    return SIGNALS + (SATURATION_SIGNALS if saturation else ())


def ctype_of(real: str) -> type:
    """NAME_real of the spec's ``codegen.real``."""
    return ctypes.c_float if real == "float" else ctypes.c_double


class CController:
    """ctypes view of NAME_init, NAME_control, NAME_step and NAME_evaluate of one compiled controller."""

    def __init__(self, lib: ctypes.CDLL | Path, name: str, n: int, real: str = "double", *,
                 saturation: bool = False, runtime_params: bool = False, caller=None) -> None:
        self.lib = lib if isinstance(lib, ctypes.CDLL) else ctypes.CDLL(str(lib))
        self.name, self.n, self.real = name, n, ctype_of(real)
        self.signal_fields = signal_fields(saturation)
        kinds = {"real": self.real, "vector": self.real * n, "int": ctypes.c_int}

        class State(ctypes.Structure):
            _fields_ = ([("theta", self.real * n)] + ([("params", ctypes.c_void_p)] if runtime_params else [])
                        + [("dt_last", self.real), ("decay", self.real * n), ("held", self.real * n)]  # NAME_step's
                        + ([("sigma_last", self.real * n)] if runtime_params else []))

        class Signals(ctypes.Structure):
            _fields_ = [(field, kinds[kind]) for field, kind in self.signal_fields]

        self.State, self.Signals, self.Arr = State, Signals, self.real * n
        state, real_p = ctypes.POINTER(State), ctypes.POINTER(self.real)
        # caller-supplied signals (derive.inputs): NAME_inputs, an extra argument after x
        self.caller = caller if caller is not None and caller.any else None
        names = ((["yd"] if self.caller.reference else []) + (["lower", "upper"] if self.caller.bounds else [])
                 if self.caller else [])
        self.Inputs = type("Inputs", (ctypes.Structure,), {"_fields_": [(f, self.Arr) for f in names]})
        inp = [ctypes.POINTER(self.Inputs)] if self.caller else []
        self._init = self._bind("init", [state], None)
        self._control = self._bind("control", [state, self.real, self.Arr, *inp, real_p, self.Arr], ctypes.c_int)
        self._step = self._bind("step", [state, self.real, self.Arr, *inp, self.real, real_p], ctypes.c_int)
        self._evaluate = self._bind("evaluate", [state, self.real, self.Arr, *inp, ctypes.POINTER(Signals)],
                                    ctypes.c_int)

    @classmethod
    def for_spec(cls, lib: ctypes.CDLL | Path, spec, caller=None) -> CController:
        """The binding of the controller generated from ``spec`` (its real type and struct layout;
        ``caller``: the CallerSignals it was generated with)."""
        saturation = spec.deployment is not None and spec.deployment.u_max is not None
        return cls(lib, spec.name, spec.n, spec.real, saturation=saturation, runtime_params=spec.runtime_params,
                   caller=caller)

    def _bind(self, what: str, argtypes: list, restype):
        f = getattr(self.lib, f"{self.name}_{what}")
        f.argtypes, f.restype = argtypes, restype
        return f

    def state(self, theta: list[float] | None = None):
        """A NAME_state: NAME_init's when theta is None, else the given estimates."""
        s = self.State()
        self._init(ctypes.byref(s))  # also points s->params at the defaults where the state has them
        for i, v in enumerate(theta if theta is not None else ()):
            s.theta[i] = v
        return s

    def initial_theta(self) -> list[float]:
        return list(self.state().theta)

    def _in(self, inputs) -> list:
        """The NAME_inputs argument: () without caller signals, NULL for None, else the record of
        ``inputs`` (anything with the fields yd / lower / upper, or a dict of them)."""
        if self.caller is None:
            return []
        if inputs is None:
            return [None]
        rec = self.Inputs()
        for f, _ in self.Inputs._fields_:
            vals = inputs[f] if isinstance(inputs, dict) else getattr(inputs, f)
            setattr(rec, f, self.Arr(*[float(v) for v in vals]))
        return [ctypes.byref(rec)]

    def control(self, s, t: float, x: list[float], inputs=None) -> tuple[int, float, list[float]]:
        u, td = self.real(), self.Arr()
        rc = self._control(ctypes.byref(s), t, self.Arr(*x), *self._in(inputs), ctypes.byref(u), td)
        return int(rc), float(u.value), list(td)

    def step(self, s, t: float, x: list[float], dt: float, inputs=None) -> tuple[int, float]:
        u = self.real()
        rc = self._step(ctypes.byref(s), t, self.Arr(*x), *self._in(inputs), dt, ctypes.byref(u))
        return int(rc), float(u.value)

    def evaluate(self, s, t: float, x: list[float], inputs=None):
        sig = self.Signals()
        rc = self._evaluate(ctypes.byref(s), t, self.Arr(*x), *self._in(inputs), ctypes.byref(sig))
        return int(rc), sig

    def fields(self, sig) -> dict[str, float | int | list[float]]:
        """A NAME_signals as plain Python values, field by field."""
        return {f: (list(getattr(sig, f)) if kind == "vector" else getattr(sig, f)) for f, kind in self.signal_fields}


def params_struct(n: int, real: str = "double") -> type[ctypes.Structure]:
    """ctypes view of NAME_params (codegen.runtime_params), in the record order of derive.params."""
    from hons_codegen.derive.params import FIELDS, PER_STEP

    r = ctype_of(real)
    return type("Params", (ctypes.Structure,), {"_fields_": [(f, r * n if f in PER_STEP else r) for f in FIELDS]})


def fill_params(struct: type[ctypes.Structure], design: dict) -> ctypes.Structure:
    """A NAME_params record from a design dict (per-step lists and the scalars r2, g_lower)."""
    from hons_codegen.derive.params import FIELDS, PER_STEP

    rec = struct()
    for f in FIELDS:
        if f in PER_STEP:
            arr = getattr(rec, f)
            for i, v in enumerate(design[f]):
                arr[i] = float(v)
        else:
            setattr(rec, f, float(design[f]))
    return rec
