"""One helper for every codegen test: generate, compile strictly, load, compare.

In the spirit of CasADi's ``check_codegen``: ``check_codegen(spec, points, reference)``
generates the controller into a temporary directory, compiles the C with the strict flag set
through the package's one builder (``hons_codegen.numeric.cbuild``; any diagnostic fails),
loads it through the package's one ctypes binding and imports the generated Python, evaluates
both at the points and holds them against each other and against an independent reference.
"""

from __future__ import annotations

import dataclasses
import importlib.util
import math
import os
import shutil
import sys
import tempfile
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path

import pytest

from hons_codegen.codegen.emit import generate
from hons_codegen.derive.load import load_spec
from hons_codegen.numeric.cbinding import CController
from hons_codegen.numeric.cbuild import STRICT, BuildError, build, find_cc
from hons_codegen.spec.model import Spec

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
__all__ = ["EXAMPLES", "ROOT", "STRICT", "CController", "build_controller", "check_codegen", "compile_c",
           "import_module", "required_tool"]


def compile_c(sources: Sequence[Path], out: Path, flags: Sequence[str] = ("-O2",), kind: str = "executable",
              cc: str | None = None) -> Path:
    """cc STRICT FLAGS through the one builder; a failed build or any diagnostic fails the test."""
    cc = cc or find_cc()
    if cc is None:
        raise AssertionError("no C compiler found (set CC or install cc, gcc or clang)")
    try:
        built = build(cc, list(sources), out, kind=kind, flags=[*STRICT, *flags])
    except BuildError as exc:
        raise AssertionError(f"compile failed: {exc}") from None
    if not built.clean:
        raise AssertionError(f"compiler printed diagnostics: {' '.join(built.command)}\n{built.diagnostics}")
    return built.path


def c_compilers() -> list[str]:
    """gcc and clang where installed, for tests that hold C to a bound under both; CI must have both."""
    found = [c for c in ("gcc", "clang") if shutil.which(c)]
    if os.environ.get("CI") and len(found) < 2:
        pytest.fail("CI must provide gcc and clang")
    return found or pytest.skip("no C compiler")


def required_tool(name: str) -> str:
    """The tool's path; in CI (which installs it) its absence fails, elsewhere it skips."""
    path = shutil.which(name)
    if path is None:
        if os.environ.get("CI"):
            pytest.fail(f"CI must provide {name} (.ci/run installs it)")
        pytest.skip(f"{name} not installed")
    return path


def import_module(path: Path):
    name = f"_gen_{path.stem}_{abs(hash(str(path)))}"
    mod_spec = importlib.util.spec_from_file_location(name, path)
    assert mod_spec and mod_spec.loader
    mod = importlib.util.module_from_spec(mod_spec)
    sys.modules[name] = mod
    mod_spec.loader.exec_module(mod)
    return mod


def _generate(spec_or_path: Spec | Path, workdir: Path, real: str | None = None) -> tuple[Spec, Path]:
    spec = spec_or_path if isinstance(spec_or_path, Spec) else load_spec(spec_or_path)
    if real is not None and real != spec.real:
        spec = dataclasses.replace(spec, real=real)
    gen = workdir / f"{spec.name}_{spec.real}"
    generate(spec, gen)
    return spec, gen


def _load_c(spec: Spec, gen: Path, flags: Sequence[str], cc: str | None = None, tag: str = "") -> CController:
    so = compile_c([gen / f"{spec.name}_controller.c"], gen / f"lib{spec.name}{tag}.so", flags, "shared", cc)
    return CController.for_spec(so, spec)


def build_controller(spec_path: Spec | Path, workdir: Path, flags: Sequence[str] = ("-O2",)
                     ) -> tuple[Spec, CController, object]:
    """Generate SPEC into workdir, compile the C strictly as a shared object, import the Python."""
    spec, gen = _generate(spec_path, workdir)
    return spec, _load_c(spec, gen, flags), import_module(gen / f"{spec.name}_controller.py")


# ------------------------------------------------------------------ check_codegen

Point = tuple[float, Sequence[float], Sequence[float]]  # (t, x, theta)
Values = dict[str, "float | Sequence[float]"]
# A reference answers a point with the expected values ({"u": .., "theta_dot": [..]}), or with
# (values, scales) where scales gives each value the size of the terms that cancel in it (the
# rounding error is relative to those), or with an int: the return code every backend must give.
# It may raise OverflowError where the law is not finite in double.
Reference = Callable[[float, Sequence[float], Sequence[float]], "Values | tuple[Values, Values] | int"]


@dataclasses.dataclass
class Checked:
    """What ``check_codegen`` built and how much it compared."""

    spec: Spec
    files: dict[str, str]  # the generated files, by name
    cs: dict[str, CController]  # the C controller, by compiler
    py: object  # the generated Python module
    compared: int  # points at which every backend agreed with the reference
    refused: int  # points where every backend refused with ERR_NONFINITE and the reference overflows

    @property
    def c(self) -> CController:
        return next(iter(self.cs.values()))


def _vector(v) -> list[float]:
    return [float(v)] if isinstance(v, (int, float)) else [float(a) for a in v]


def _backends(cs: dict[str, CController], py, names: list[str], t: float, x: list[float], theta: list[float],
              errors: list[str], where: str) -> dict[str, tuple[int, dict]]:
    """(return code, signals) of every backend at one point; NAME_control must repeat NAME_evaluate."""
    out = {}
    for label, c in cs.items():
        rc, sig = c.evaluate(c.state(theta), t, x)
        got = c.fields(sig)
        via_control = c.control(c.state(theta), t, x)
        if via_control != (rc, got["u"], got["theta_dot"]):
            errors.append(f"{where}: {label} NAME_control gives {via_control}, NAME_evaluate "
                          f"{(rc, got['u'], got['theta_dot'])}")
        out[label] = (rc, got)
    sig = py.evaluate(theta, t, x)
    out["Python"] = (sig.code, {f: getattr(sig, f) for f in names})
    return out


def check_codegen(spec_or_path: Spec | Path, points: Iterable[Point], reference: Reference, *,
                  rtol: float = 1e-12, atol: float = 0.0, real: str | None = None,
                  compilers: Sequence[str | None] | None = None, flags: Sequence[str] = ("-O2",),
                  min_compared: int = 1, overflow: float = 1e300) -> Checked:
    """Generate, compile strictly (with each compiler), load the C and the Python, evaluate at
    the points, and compare.

    Per point every backend (the C through NAME_evaluate, whose u and theta_dot NAME_control
    must return bit for bit, and the Python ``evaluate``) must give the same return code and:
    on success each field the reference names within tolerance of the reference and of the first
    backend (both scaled as the reference says: rounding is relative to the terms that cancel); on
    an error u = SAFE_U and theta_dot = 0, and the error is ERR_NONFINITE only where the reference overflows (raises OverflowError, or a
    value is not finite or beyond ``overflow``). Within tolerance: both finite and |a - b| <=
    max(atol, rtol * max(|a|, |b|, scale)), or equal. Every disagreement is collected; the
    AssertionError names the point, the backend, the field and its index. Fewer than
    ``min_compared`` compared points also fail.
    """
    with tempfile.TemporaryDirectory(prefix="check-codegen-") as tmp:
        spec, gen = _generate(spec_or_path, Path(tmp), real)
        files = {p.name: p.read_text() for p in sorted(gen.iterdir()) if p.is_file()}
        cs = {f"C[{cc or find_cc()}]": _load_c(spec, gen, flags, cc, tag=f"_{k}")
              for k, cc in enumerate(compilers or [None])}
        py = import_module(gen / f"{spec.name}_controller.py")
    names = [f for f, _ in next(iter(cs.values())).signal_fields]
    errors: list[str] = []
    compared = refused = 0

    def close(a: float, b: float, scale: float = 0.0) -> bool:
        return a == b or (math.isfinite(a) and math.isfinite(b)
                          and abs(a - b) <= max(atol, rtol * max(abs(a), abs(b), scale)))

    for k, (t, x, theta) in enumerate(points):
        where = f"point {k} (t={t!r}, x={list(x)!r}, theta={list(theta)!r})"
        before = len(errors)
        try:
            ref = reference(t, x, theta)
        except OverflowError:
            ref = None
        got = _backends(cs, py, names, t, list(x), list(theta), errors, where)
        codes = {label: rc for label, (rc, _) in got.items()}
        values, scales = ref if isinstance(ref, tuple) else (ref, {})
        if isinstance(ref, int) or any(codes.values()):  # an error point: the code and the safe outputs
            huge = ref is None or (isinstance(values, dict) and any(
                not math.isfinite(v) or abs(v) > overflow for val in values.values() for v in _vector(val)))
            expected = ref if isinstance(ref, int) else (py.ERR_NONFINITE if huge else py.OK)
            for label, (rc, sig) in got.items():
                if rc != expected:
                    errors.append(f"{where}: {label} returns code {rc}, expected {expected} (codes {codes})")
                elif sig["u"] != py.SAFE_U or any(v != 0.0 for v in sig["theta_dot"]):
                    errors.append(f"{where}: {label} error {rc} without the safe outputs: u = {sig['u']!r}, "
                                  f"theta_dot = {sig['theta_dot']!r}")
            if len(errors) == before:
                compared, refused = (compared + 1, refused) if isinstance(ref, int) else (compared, refused + 1)
            continue
        if ref is None:
            errors.append(f"{where}: the reference overflows, every backend returned {py.OK} (codes {codes})")
            continue
        first = next(iter(got))
        for field, val in values.items():
            if field not in names:
                raise ValueError(f"the reference names {field!r}, not a field of NAME_signals {names}")
            want = _vector(val)
            sc = _vector(scales.get(field, [0.0] * len(want)))
            base = _vector(got[first][1][field])
            for label, (_, sig) in got.items():
                for i, (a, r, s, b) in enumerate(zip(_vector(sig[field]), want, sc, base, strict=True)):
                    if not close(a, r, s):
                        errors.append(f"{where}: {label} {field}[{i}] = {a!r}, reference {r!r} "
                                      f"(|diff| {abs(a - r):.3g}, scale {s:.3g})")
                    if not close(a, b, s):  # the terms that cancel bound the rounding of both alike
                        errors.append(f"{where}: {label} {field}[{i}] = {a!r}, {first} {b!r} "
                                      f"(|diff| {abs(a - b):.3g}, scale {s:.3g})")
        compared += len(errors) == before
    if errors:
        more = f"\n  ... {len(errors) - 8} more" if len(errors) > 8 else ""
        raise AssertionError(f"{spec.name} ({spec.real}, rtol {rtol:g}, atol {atol:g}): {len(errors)} "
                             f"disagreements, {compared} points agreed:\n  " + "\n  ".join(errors[:8]) + more)
    if compared < min_compared:
        raise AssertionError(f"{spec.name}: only {compared} points compared ({refused} refused), "
                             f"at least {min_compared} required")
    return Checked(spec, files, cs, py, compared, refused)
