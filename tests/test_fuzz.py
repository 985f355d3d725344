"""libFuzzer on Example 1's NAME_control / NAME_step (tests/fuzz/controller_fuzz.c) for a bounded
time, under AddressSanitizer and UndefinedBehaviorSanitizer; any broken contract aborts (among
them an OK return with a non-finite u or theta-hat). Every generated form: the default, runtime
design parameters (the parameter record fuzzed too, down to 1e-300), caller-supplied signals
(y_d and every bound fuzzed) and the float build."""

from __future__ import annotations

import dataclasses
import os
import subprocess

import pytest

from hons_codegen.codegen.emit import generate
from hons_codegen.codegen.options import Options
from hons_codegen.derive.inputs import CallerSignals
from hons_codegen.derive.load import load_spec
from tests.ctools import EXAMPLES, ROOT, required_tool

SECONDS = int(os.environ.get("HONS_FUZZ_SECONDS", "20"))
SANITIZE = "-fsanitize=fuzzer,address,undefined"


FORMS = {"default": [], "runtime_params": ["-DFUZZ_PARAMS"], "caller_signals": ["-DFUZZ_CALLER"], "float": []}


@pytest.mark.parametrize("form", list(FORMS))
def test_libfuzzer_finds_no_contract_violation(tmp_path, form):
    clang = required_tool("clang")
    probe = tmp_path / "probe.c"
    probe.write_text("#include <stddef.h>\n#include <stdint.h>\nint LLVMFuzzerTestOneInput(const uint8_t *d, size_t n);\n"
                     "int LLVMFuzzerTestOneInput(const uint8_t *d, size_t n) { (void)d; (void)n; return 0; }\n")
    p = subprocess.run([clang, SANITIZE, str(probe), "-o", str(tmp_path / "probe")], capture_output=True, text=True)
    if p.returncode != 0:
        pytest.skip(f"clang cannot link {SANITIZE} (no libFuzzer runtime; Debian: libclang-rt-dev): {p.stderr[:200]}")
    spec = load_spec(EXAMPLES / "example1.yaml", "float" if form == "float" else None)
    options = Options()
    if form == "runtime_params":
        spec = dataclasses.replace(spec, runtime_params=True)
    if form == "caller_signals":
        options = Options(caller_signals=CallerSignals(True, tuple(range(spec.n))))
    generate(spec, tmp_path / "gen", options)
    assert (form == "float") == ("typedef float" in (tmp_path / "gen" / f"{spec.name}_controller.h").read_text())
    src = (ROOT / "tests" / "fuzz" / "controller_fuzz.c").read_text()
    up = spec.name.upper()
    (tmp_path / "fuzz.c").write_text(src.replace("NAME_N", f"{up}_N").replace("NAME_OK", f"{up}_OK")
                                     .replace("NAME_ERR", f"{up}_ERR").replace("NAME_SAFE_U", f"{up}_SAFE_U")
                                     .replace("NAME", spec.name))
    exe = tmp_path / "fuzz"
    build = subprocess.run([clang, SANITIZE, "-fno-sanitize-recover=all", "-g", "-O1", "-std=c99", "-Wall", "-Wextra",
                            "-Werror", *FORMS[form], f"-I{tmp_path / 'gen'}", str(tmp_path / "fuzz.c"),
                            str(tmp_path / "gen" / f"{spec.name}_controller.c"), "-lm", "-o", str(exe)],
                           capture_output=True, text=True)
    assert build.returncode == 0, build.stderr
    corpus = tmp_path / "corpus"
    corpus.mkdir()
    (corpus / "inside").write_bytes(bytes([0]) + bytes(range(64)))  # a scaled point to start from
    run = subprocess.run([str(exe), f"-max_total_time={SECONDS}", "-seed=1", "-max_len=256", "-print_final_stats=1",
                          str(corpus)], capture_output=True, text=True, timeout=SECONDS + 120, cwd=tmp_path)
    log = run.stderr[-4000:]
    assert run.returncode == 0, log
    assert "Done" in run.stderr and "runtime error" not in run.stderr and "ERROR:" not in run.stderr, log
    runs = int(next(ln.rsplit(":", 1)[1] for ln in run.stderr.splitlines() if ln.startswith("stat::number_of_executed_units")))
    assert runs > 10000, log
    cov = next((ln.split("cov:")[1].split()[0] for ln in reversed(run.stderr.splitlines()) if "cov:" in ln), "?")
    print(f"libFuzzer ({form}): {runs} executions in {SECONDS} s, coverage {cov} edges, no contract violation")
