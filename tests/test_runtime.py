"""The simulation runtime as static source: it builds and lints on its own, the templates hold
only the spec, and the C structs and their ctypes view come from one description."""

from __future__ import annotations

import ctypes
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from hons_codegen.codegen import runtime
from hons_codegen.codegen.backends import c as c_backend
from hons_codegen.codegen.backends import python as py_backend
from hons_codegen.codegen.backends.c.sim_structs import STRUCTS, ctypes_structs
from hons_codegen.codegen.emit import generate, render
from hons_codegen.codegen.sim_context import PY_RUNTIME, c_standalone_files
from hons_codegen.derive.load import load_spec
from hons_codegen.simulate.engines.c_engine import CSim
from tests.ctools import EXAMPLES, ROOT, compile_c, import_module, required_tool

EX1 = EXAMPLES / "example1.yaml"
GENERAL = ROOT / "tests" / "specs" / "general.yaml"  # its plant calls oddpow
SPECS = [EX1, GENERAL]
IDS = ["example1", "general"]
RUNTIME_SOURCES = ("dopri5.c", "rk4.c", "sim_runtime.c")
# what the clang test of the controller (tests/test_codegen.py) disables, and nothing more
CLANG_FLAGS = ["-Weverything", "-Wno-declaration-after-statement", "-Wno-padded", "-Wno-unsafe-buffer-usage",
               "-Wno-unknown-warning-option"]


def _run_clean(cmd: list[str]) -> subprocess.CompletedProcess:
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0 and not proc.stderr.strip(), f"{' '.join(cmd)}\n{proc.stderr}{proc.stdout}"
    return proc


def _standalone(spec_path: Path, tmp: Path) -> tuple[str, Path]:
    """The C runtime files with the prefix substituted, beside the spec's generated controller."""
    spec = load_spec(spec_path)
    generate(spec, tmp)
    for fname, text in c_standalone_files(spec.name).items():
        (tmp / fname).write_text(text, encoding="utf-8")
    return spec.name, tmp


# ---------------------------------------------------------------- the prefix and the sections


def test_prefix_is_replaced_only_where_it_starts_a_word():
    text = "hons_sim_run(HONS_N); xhons_y XHONS_Z hons-runtime"
    assert runtime.substitute_prefix(text, "ex1") == "ex1_sim_run(EX1_N); xhons_y XHONS_Z hons-runtime"


@pytest.mark.parametrize("path, keys", [(c_backend.RUNTIME_DIR / "sim_runtime.h", {"head"}),
                                        (c_backend.RUNTIME_DIR / "dopri5.c", {"integrator"}),
                                        (c_backend.RUNTIME_DIR / "rk4.c", {"fixed"}),
                                        (c_backend.RUNTIME_DIR / "sim_runtime.c", {"oddpow", "body"}),
                                        (PY_RUNTIME, {"head", "standalone", "oddpow", "body"})])
def test_runtime_files_have_their_sections(path, keys):
    found = runtime.sections(path)
    assert set(found) == keys
    assert all(text.strip() for text in found.values())


def test_templates_hold_no_integrator_and_no_run_loop():
    templates = [*c_backend.TEMPLATE_DIR.glob("*.j2"), *py_backend.TEMPLATE_DIR.glob("*.j2")]
    assert len(templates) >= 6
    integrator = re.compile(r"19372|6561|35\.0 / 384|35 / 384|71 / 57600|71\.0 / 57600|sim_advance|def advance"
                            r"|sim_run\(|def simulate|def main|int main")
    for tpl in templates:
        assert not integrator.search(tpl.read_text()), tpl.name


@pytest.mark.parametrize("spec_path", SPECS, ids=IDS)
def test_oddpow_is_pasted_only_when_the_plant_calls_it(spec_path):
    spec = load_spec(spec_path)
    files = render(spec).files
    c, py = files[f"{spec.name}_sim.c"], files[f"{spec.name}_sim.py"]
    calls = f"{spec.name}_sim_oddpow(x" in c
    assert (f"double {spec.name}_sim_oddpow(double x, double r)\n{{" in c) == calls
    assert ("def _oddpow(" in py) == calls == (spec_path == GENERAL)
    for text in (c, py):  # every placeholder was replaced; no marker or stand-in was pasted
        assert not re.search(r"\bhons_|\bHONS_|hons-runtime:", text)
    assert "NotImplementedError" not in py


# ---------------------------------------------------------------- the C runtime on its own


@pytest.mark.parametrize("spec_path", SPECS, ids=IDS)
@pytest.mark.parametrize("main", [True, False], ids=["main", "no-main"])
def test_c_runtime_compiles_alone_strictly(spec_path, main, tmp_path):
    name, d = _standalone(spec_path, tmp_path)
    define = [] if main else [f"-D{name.upper()}_SIM_NO_MAIN"]
    for source in RUNTIME_SOURCES:
        compile_c([d / source], d / "rt.o", ["-O2", *define, f"-I{d}"], kind="object")


@pytest.mark.parametrize("spec_path", SPECS, ids=IDS)
def test_c_runtime_clang_everything(spec_path, tmp_path):
    clang = required_tool("clang")
    _name, d = _standalone(spec_path, tmp_path)
    for source in RUNTIME_SOURCES:
        compile_c([d / source], d / "rt.o", [*CLANG_FLAGS, "-O2", f"-I{d}"], kind="object", cc=clang)


@pytest.mark.parametrize("spec_path", SPECS, ids=IDS)
def test_c_runtime_and_emitted_sim_pass_cppcheck(spec_path, tmp_path):
    cppcheck = required_tool("cppcheck")
    name, d = _standalone(spec_path, tmp_path)
    for source in (*RUNTIME_SOURCES, f"{name}_sim.c"):
        _run_clean([cppcheck, "--enable=warning,style,performance,portability", "--std=c99", "--error-exitcode=1",
                    "--quiet", f"-I{d}", str(d / source)])


@pytest.mark.parametrize("spec_path", SPECS, ids=IDS)
def test_emitted_sim_c_clang_everything(spec_path, tmp_path):
    clang = required_tool("clang")
    name, d = _standalone(spec_path, tmp_path)
    compile_c([d / f"{name}_sim.c"], d / "sim.o", [*CLANG_FLAGS, "-O2"], kind="object", cc=clang)


# ---------------------------------------------------------------- the Python runtime on its own


def test_python_runtime_passes_ruff():
    _run_clean([sys.executable, "-m", "ruff", "check", "--no-cache", str(PY_RUNTIME)])


def test_python_runtime_imports_alone():
    mod = import_module(PY_RUNTIME)
    assert mod.STATUS[mod.COMPLETED] == "completed" and len(mod._C) == len(mod._A) == len(mod._E) == 7
    for s in range(1, 7):  # the tableau's row sums are its nodes, and b - b* sums to 0
        assert sum(mod._A[s]) == pytest.approx(mod._C[s], abs=1e-15)
    assert float(np.sum(mod._E)) == pytest.approx(0.0, abs=1e-15)


@pytest.mark.parametrize("spec_path", SPECS, ids=IDS)
def test_emitted_sim_py_passes_ruff(spec_path, tmp_path):
    spec = load_spec(spec_path)
    generate(spec, tmp_path)
    _run_clean([sys.executable, "-m", "ruff", "check", "--no-cache", "--isolated", "--select", "E,F,W,B",
                "--ignore", "E501", str(tmp_path / f"{spec.name}_sim.py")])  # printed rows may be long


# ---------------------------------------------------------------- one description of the structs


LAYOUT_MAIN = """
#include <stddef.h>
int main(void)
{{
{lines}
    return 0;
}}
"""


@pytest.mark.parametrize("spec_path", SPECS, ids=IDS)
def test_c_structs_and_ctypes_agree(spec_path, tmp_path):
    """sizeof and every offsetof of the compiled structs against the ctypes view simulate uses."""
    spec = load_spec(spec_path)
    name = spec.name
    generate(spec, tmp_path)
    lines = []
    for st in STRUCTS:
        tag = f"struct {name}_{st.tag}"
        lines.append(f'    printf("{st.tag} %lu\\n", (unsigned long)sizeof({tag}));')
        lines += [f'    printf("{st.tag}.{f.name} %lu\\n", (unsigned long)offsetof({tag}, {f.name}));'
                  for f in st.fields]
    src = tmp_path / "layout.c"
    src.write_text(f'#define {name.upper()}_SIM_NO_MAIN\n#include "{name}_sim.c"\n'
                   + LAYOUT_MAIN.format(lines="\n".join(lines)))
    exe = compile_c([src, tmp_path / f"{name}_controller.c"], tmp_path / "layout", ["-O2", f"-I{tmp_path}"])
    measured = dict(ln.split() for ln in subprocess.run([str(exe)], capture_output=True, text=True,
                                                        check=True).stdout.splitlines())
    expected = {}
    for tag, cls in ctypes_structs(spec.n).items():
        expected[tag] = str(ctypes.sizeof(cls))
        for fname, _ in cls._fields_:
            expected[f"{tag}.{fname}"] = str(getattr(cls, fname).offset)
    assert measured == expected


def test_c_engine_uses_the_described_structs():
    source = (ROOT / "hons_codegen" / "simulate" / "engines" / "c_engine.py").read_text()
    assert "ctypes_structs(" in source and "_fields_" not in source


# ---------------------------------------------------------------- the two simulations still agree


def test_c_and_python_simulations_of_example1_agree(tmp_path):
    spec = load_spec(EX1)
    generate(spec, tmp_path)
    mod = import_module(tmp_path / f"{spec.name}_sim.py")
    rows, res = mod.simulate(horizon=0.5)
    sim = CSim(spec)
    try:
        tc = sim.run(horizon=0.5)
    finally:
        sim.close()
    assert res["status"] == tc.status == "completed"
    assert rows.shape == tc.data.shape
    np.testing.assert_allclose(rows, tc.data, rtol=1e-6, atol=1e-8)
