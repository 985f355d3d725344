"""The controller and the nominal plant as FMI 2.0 Co-Simulation FMUs (hons-codegen fmu).

FMPy is the independent side: it validates the archives and drives them with its own master
algorithm; the expected values come from the generated C called directly (tests.ctools), from
the C simulation's recorded trajectory and from scipy, never from the FMU's own code.
"""

from __future__ import annotations

import dataclasses
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu
from scipy.integrate import solve_ivp

from hons_codegen.cli import main
from hons_codegen.codegen.options import Options, parse_caller_signals
from hons_codegen.derive.load import load_spec
from hons_codegen.fmu.build import archive, controller_sources, plant_sources, write_fmu
from hons_codegen.simulate.engines.c_engine import CSim
from tests.ctools import EXAMPLES, STRICT, build_controller, compile_c

EX1 = EXAMPLES / "example1.yaml"
TUNED = EXAMPLES / "tuned" / "example1.yaml"


@pytest.fixture(scope="module")
def built(tmp_path_factory) -> dict[str, Path]:
    out = tmp_path_factory.mktemp("fmus")
    assert main(["fmu", str(EX1), "-o", str(out)]) == 0
    assert main(["fmu", str(TUNED), "-o", str(out / "tuned")]) == 0
    assert main(["fmu", str(TUNED), "-o", str(out / "tuned"), "--plant"]) == 0
    assert main(["fmu", str(TUNED), "-o", str(out / "fmi3"), "--fmi", "3"]) == 0
    return {"ex1": out / "example1.fmu", "tuned": out / "tuned" / "example1.fmu",
            "plant": out / "tuned" / "example1_plant.fmu", "fmi3": out / "fmi3" / "example1.fmu"}


def test_fmpy_validation_reports_no_problem(built):
    for path in built.values():
        assert validate_fmu(str(path)) == [], path
    with zipfile.ZipFile(built["ex1"]) as z:
        names = set(z.namelist())
        xml = z.read("modelDescription.xml").decode()
    assert {"modelDescription.xml", "binaries/linux64/example1.so", "sources/example1_fmu.c",
            "sources/example1_controller.c", "sources/example1_controller.h", "sources/fmi2Functions.h"} <= names
    spec = load_spec(EX1)
    assert spec.source_sha256 in xml and 'fmiVersion="2.0"' in xml and "<CoSimulation" in xml


def test_fmu_outputs_equal_the_generated_step_on_a_recorded_1khz_trajectory(built, tmp_path):
    """fmpy.simulate_fmu fed the states of a 1 kHz C-simulation run (Example 1 deployed: the
    tuned design, |u| <= 20): u and theta-hat after each fmi2DoStep(t_k, dt) are
    example1_step(t_k, x_k, dt) of the generated C, to 1e-12."""
    spec = load_spec(TUNED)
    dt, horizon = 1e-3, 2.0
    sim = CSim(spec)
    try:
        tr = sim.run(dt=dt, horizon=horizon, every=dt)
    finally:
        sim.close()
    assert tr.status == "completed"
    t, x = tr.t, np.column_stack([tr.col("x1"), tr.col("x2")])
    signal = np.array(list(zip(t, x[:, 0], x[:, 1], strict=True)),
                      dtype=[("time", float), ("x1", float), ("x2", float)])
    res = simulate_fmu(str(built["tuned"]), stop_time=horizon, output_interval=dt, input=signal,
                       output=["u", "theta_1", "theta_2", "code"])
    assert res.size == t.size
    _, ctl, _ = build_controller(TUNED, tmp_path)
    s = ctl.state()
    u_ref, th_ref = [], []
    for k in range(t.size - 1):
        rc, u = ctl.step(s, k * dt, list(x[k]), dt)
        assert rc == 0
        u_ref.append(u)
        th_ref.append(list(s.theta))
    assert np.all(res["code"][1:] == 0)
    np.testing.assert_allclose(res["time"], t, rtol=0, atol=1e-12)
    np.testing.assert_allclose(res["u"][1:], u_ref, rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.column_stack([res["theta_1"][1:], res["theta_2"][1:]]), th_ref, rtol=0, atol=1e-12)
    # and the C simulation's own rows: the u it held over [t_k, t_k+1]
    np.testing.assert_allclose(res["u"][1:], tr.col("u")[:-1], rtol=0, atol=1e-12)
    # the FMI 3.0 form, driven by FMPy's FMI 3.0 master, gives the same outputs
    res3 = simulate_fmu(str(built["fmi3"]), stop_time=horizon, output_interval=dt, input=signal,
                        output=["u", "theta_1", "theta_2", "code"])
    np.testing.assert_allclose(res3["u"][1:], u_ref, rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.column_stack([res3["theta_1"][1:], res3["theta_2"][1:]]), th_ref, rtol=0,
                               atol=1e-12)
    assert np.ptp(res["u"]) > 1.0  # the loop did something


def test_an_error_code_is_the_safe_u_a_warning_and_the_run_goes_on(built, capfd):
    spec = load_spec(EX1)
    signal = np.array([(0.0, 5.0, -0.1), (1.0, 5.0, -0.1)], dtype=[("time", float), ("x1", float), ("x2", float)])
    res = simulate_fmu(str(built["ex1"]), stop_time=0.003, output_interval=1e-3, input=signal)
    assert res.size == 4  # every step taken
    assert np.all(res["code"][1:] == 3) and np.all(res["u"] == float(spec.safe_u))
    assert np.all(res["theta_1"] == float(spec.theta0[0]))  # not advanced
    err = capfd.readouterr()
    assert "example1_step returned 3" in err.out + err.err and "ERR_CONSTRAINT" in err.out + err.err
    res3 = simulate_fmu(str(built["fmi3"]), stop_time=0.003, output_interval=1e-3, input=signal)
    assert res3.size == 4 and np.all(res3["code"][1:] == 3) and np.all(res3["u"] == float(spec.safe_u))
    assert "example1_step returned 3" in "".join(capfd.readouterr())


def test_saturation_flag_and_runtime_parameters(built, tmp_path):
    """The tuned spec clamps u at 20: a state far from y_d saturates (flag 1, |u| = 20); with
    codegen.runtime_params the design is tunable and a changed lambda1 changes u as the C does."""
    sig = np.array([(0.0, 0.75, 0.4), (1.0, 0.75, 0.4)], dtype=[("time", float), ("x1", float), ("x2", float)])
    res = simulate_fmu(str(built["tuned"]), stop_time=0.002, output_interval=1e-3, input=sig)
    assert np.all(res["saturated"][1:] == 1) and np.all(np.abs(res["u"][1:]) == 20.0)
    spec = dataclasses.replace(load_spec(EX1), runtime_params=True)
    fmu = write_fmu(controller_sources(spec), tmp_path)
    assert validate_fmu(str(fmu)) == []
    sig = np.array([(0.0, 0.1, -0.1), (1.0, 0.1, -0.1)], dtype=[("time", float), ("x1", float), ("x2", float)])
    base = simulate_fmu(str(fmu), stop_time=0.001, output_interval=1e-3, input=sig)
    changed = simulate_fmu(str(fmu), stop_time=0.001, output_interval=1e-3, input=sig,
                           start_values={"lambda1_1": 30.0})
    from hons_codegen.derive.params import default_values
    from hons_codegen.numeric.cbinding import fill_params, params_struct

    _, ctl, _ = build_controller(spec, tmp_path / "c")
    design = {k: ([float(x) for x in v] if isinstance(v, tuple) else float(v)) for k, v in default_values(spec).items()}
    design["lambda1"][0] = 30.0
    rec = fill_params(params_struct(spec.n, spec.real), design)
    s = ctl.state()
    s.params = ctypes_addr(rec)
    rc, u = ctl.step(s, 0.0, [0.1, -0.1], 1e-3)
    assert rc == 0 and abs(changed["u"][1] - u) <= 1e-12
    assert abs(changed["u"][1] - base["u"][1]) > 1e-3


def ctypes_addr(rec):
    import ctypes

    return ctypes.cast(ctypes.byref(rec), ctypes.c_void_p)


@pytest.mark.parametrize("variant", ["plain", "runtime+caller+float"])
def test_wrapper_sources_compile_warning_free_under_strict_flags(variant, tmp_path):
    spec = load_spec(TUNED)
    options = Options()
    if variant != "plain":
        spec = dataclasses.replace(spec, runtime_params=True)
        options = Options(real="float", caller_signals=parse_caller_signals("reference,x1", spec))
    from hons_codegen.fmu.fmi3 import controller_sources3

    for src in (controller_sources(spec, options), plant_sources(spec), controller_sources3(spec, options)):
        work = tmp_path / src.platform / src.model
        (work / "h").mkdir(parents=True)
        for name, text in src.sources.items():
            (work / ("h" if name.startswith("fmi") else ".") / name).write_text(text)
        # the FMI headers are the standard's, not ours: -isystem (fmi3's has `()` prototypes)
        compile_c([work / f for f in src.compile], work / f"{src.model}.so",
                  (*STRICT, f"-I{work}", "-isystem", str(work / "h"), "-O2"), "shared")
    fmu3 = write_fmu(controller_sources3(spec, options), tmp_path / "out3")
    assert validate_fmu(str(fmu3)) == []
    fmu = write_fmu(controller_sources(spec, options), tmp_path / "out")
    assert validate_fmu(str(fmu)) == []


def test_fmu_is_deterministic(tmp_path):
    spec = load_spec(TUNED)
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    assert archive(plant_sources(spec), tmp_path / "a") == archive(plant_sources(spec), tmp_path / "b")


def test_plant_fmu_integrates_the_nominal_plant(built):
    """fmu --plant with u = 0.2 held and k = 1.05: FMPy's run against scipy's DOP853 of the rows (79)."""
    k, u = 1.05, 0.2
    res = simulate_fmu(str(built["plant"]), stop_time=1.0, output_interval=1e-3,
                       start_values={"k": k, "x1": 0.2, "x2": -0.3},
                       input=np.array([(0.0, u), (1.0, u)], dtype=[("time", float), ("u", float)]))

    def rhs(_t, x):
        return [np.sin(x[0]) * np.exp(-0.5 * x[1]) + (1 + x[0] ** 2) * x[1] ** 3,
                x[0] * x[1] ** 2 + k * (3 - np.cos(x[0]) * np.cos(x[1])) * u ** 3]

    ref = solve_ivp(rhs, (0, 1), [0.2, -0.3], method="DOP853", rtol=1e-12, atol=1e-14, t_eval=res["time"])
    np.testing.assert_allclose(res["x1"], ref.y[0], rtol=0, atol=1e-9)
    np.testing.assert_allclose(res["x2"], ref.y[1], rtol=0, atol=1e-9)
    assert abs(res["x1"][-1] - 0.2) > 0.05


def test_fmu_bad_input_is_located_exit_2_and_writes_nothing(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text(EX1.read_text().replace("r2: 3", "r2: 0.5"))
    out = tmp_path / "out"
    assert main(["fmu", str(bad), "-o", str(out)]) == 2
    assert "bad.yaml" in capsys.readouterr().err and not out.exists()
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert main(["fmu", str(EX1), "-o", str(blocker)]) == 2
    assert "-o" in capsys.readouterr().err and blocker.read_text() == "x"
    assert main(["fmu", str(EX1), "-o", str(out), "--plant", "--real", "float"]) == 2
    assert not out.exists()


def test_spec_text_is_escaped_in_the_description_and_the_c(tmp_path):
    """A hostile description reaches modelDescription.xml as text (FMPy reads it back) and the
    wrapper's header comment without ending it."""
    from fmpy import read_model_description

    hostile = 'a */ b /* c <x> & "q" \x01 \x7f ]]> d'
    spec = dataclasses.replace(load_spec(EX1), description=hostile)
    fmu = write_fmu(controller_sources(spec), tmp_path)
    md = read_model_description(str(fmu), validate=True)
    assert 'a */ b /* c <x> & "q" <U+0001> <U+007F> ]]> d' in md.description
    wrapper = controller_sources(spec).sources["example1_fmu.c"]
    header = wrapper.split("*/", 1)[0]
    assert "description: a * / b / * c" in header


def test_memory_only_through_the_callbacks_no_globals_and_independent_instances(built, tmp_path):
    """The binary imports no allocator and defines no writable data (nm); FMPy's instances
    allocate through the callbacks, two instances keep their own theta-hat, a wrong GUID is refused."""
    import ctypes
    import shutil
    import subprocess

    from fmpy import extract, read_model_description
    from fmpy.fmi2 import (
        FMU2Slave,
        defaultCallbacks,
        fmi2CallbackAllocateMemoryTYPE,
        fmi2CallbackFreeMemoryTYPE,
        fmi2CallbackFunctions,
    )

    nm = shutil.which("nm")
    if nm is None:
        pytest.skip("no nm")
    for key in ("tuned", "plant"):
        d = Path(extract(str(built[key]), unzipdir=str(tmp_path / key)))
        so = next((d / "binaries" / "linux64").glob("*.so"))
        undefined = subprocess.run([nm, "-D", "--undefined-only", str(so)], capture_output=True, text=True).stdout
        assert not {"malloc", "calloc", "realloc", "free"} & {ln.split()[-1].split("@")[0] for ln in undefined.splitlines()}
        defined = subprocess.run([nm, "--defined-only", str(so)], capture_output=True, text=True).stdout
        writable = [ln for ln in defined.splitlines() if ln.split()[1] in "BDbdGgSs" and not ln.split()[2].startswith("_")
                    and ln.split()[2] not in ("completed.0",)]
        assert not writable, writable
    md = read_model_description(str(built["tuned"]))
    d = tmp_path / "tuned"
    live: dict[int, int] = {}
    libc = ctypes.CDLL(None)
    libc.calloc.restype, libc.calloc.argtypes = ctypes.c_void_p, [ctypes.c_size_t, ctypes.c_size_t]
    libc.free.argtypes = [ctypes.c_void_p]

    def alloc(nobj, size):
        p = libc.calloc(nobj, size)
        live[p] = nobj * size
        return p

    def release(p):
        if p:
            live.pop(p)
            libc.free(p)

    cb = fmi2CallbackFunctions()
    cb.logger = defaultCallbacks.logger
    cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(alloc)
    cb.freeMemory = fmi2CallbackFreeMemoryTYPE(release)
    a = FMU2Slave(guid=md.guid, unzipDirectory=str(d), modelIdentifier="example1", instanceName="a")
    b = FMU2Slave(guid=md.guid, unzipDirectory=str(d), modelIdentifier="example1", instanceName="b")
    for f, x in ((a, [0.1, -0.1]), (b, [0.3, 0.2])):
        f.instantiate(callbacks=cb)
        f.setupExperiment(startTime=0.0)
        f.enterInitializationMode()
        f.setReal([1, 2], x)
        f.exitInitializationMode()
    assert len(live) == 4  # one instance record and one name per instance
    for k in range(5):
        a.doStep(k * 1e-3, 1e-3)
        b.doStep(k * 1e-3, 1e-3)
    ta, tb = a.getReal([4, 5]), b.getReal([4, 5])
    _, ctl, _ = build_controller(TUNED, tmp_path / "c")
    for theta, x in ((ta, [0.1, -0.1]), (tb, [0.3, 0.2])):
        s = ctl.state()
        for k in range(5):
            ctl.step(s, k * 1e-3, x, 1e-3)
        assert theta == list(s.theta)
    assert ta != tb
    a.terminate()
    a.fmi2FreeInstance(a.component)
    b.terminate()
    b.fmi2FreeInstance(b.component)
    assert not live  # everything given back through freeMemory
    bad = FMU2Slave(guid="{00000000-0000-0000-0000-000000000000}", unzipDirectory=str(d), modelIdentifier="example1")
    with pytest.raises(Exception, match="instantiate"):
        bad.instantiate(callbacks=cb)


def test_caller_signals_as_inputs_equal_the_expression_form(tmp_path):
    """--caller-signals reference,x1: fed the spec's own y_d, y_d' and x1's bounds as inputs, the
    FMU's u and theta-hat equal those of the FMU that evaluates the expressions itself."""
    from hons_codegen.numeric.plant import bounds_on_grid, reference_on_grid

    spec = load_spec(TUNED)
    plain = write_fmu(controller_sources(spec), tmp_path / "plain")
    caller = write_fmu(controller_sources(spec, Options(caller_signals=parse_caller_signals("reference,x1", spec))),
                       tmp_path / "caller")
    t = np.arange(0, 201) * 1e-3
    lo, hi = bounds_on_grid(spec, t)
    x1, x2 = 0.1 + 0.3 * np.sin(3 * t), -0.1 + 0.2 * t
    base = np.array(list(zip(t, x1, x2, strict=True)), dtype=[("time", float), ("x1", float), ("x2", float)])
    full = np.array(list(zip(t, x1, x2, reference_on_grid(spec, t), reference_on_grid(spec, t, 1), lo[0], hi[0],
                             strict=True)),
                    dtype=[("time", float), ("x1", float), ("x2", float), ("yd_0", float), ("yd_1", float),
                           ("lower_x1", float), ("upper_x1", float)])
    a = simulate_fmu(str(plain), stop_time=0.2, output_interval=1e-3, input=base)
    b = simulate_fmu(str(caller), stop_time=0.2, output_interval=1e-3, input=full)
    assert np.all(b["code"] == 0)
    np.testing.assert_allclose(b["u"], a["u"], rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(b["theta_2"], a["theta_2"], rtol=1e-12, atol=0)
    bad = full.copy()
    bad["upper_x1"] = bad["lower_x1"] - 1.0  # L >= H: refused with ERR_SIGNALS, the safe u
    c = simulate_fmu(str(caller), stop_time=0.003, output_interval=1e-3, input=bad)
    assert np.all(c["code"][1:] == 6) and np.all(c["u"][1:] == float(spec.safe_u))


GOLDEN = Path(__file__).resolve().parents[1] / "generated" / "fmu"
SPECS = sorted(EXAMPLES.glob("*.yaml"))


@pytest.mark.parametrize("spec_path", SPECS, ids=[s.stem for s in SPECS])
def test_fmu_sources_match_committed(spec_path, request):
    """generated/fmu/<stem>/: the FMU wrappers and descriptions of every example, regenerated and
    diffed (``pytest tests/test_fmu.py --update-golden`` accepts a change on purpose)."""
    import difflib
    import shutil

    from hons_codegen.fmu.build import committed_files
    from tests.ctools import ROOT

    files = committed_files(load_spec(spec_path.relative_to(ROOT)))
    golden = GOLDEN / spec_path.stem
    if request.config.getoption("--update-golden"):
        shutil.rmtree(golden, ignore_errors=True)
        golden.mkdir(parents=True)
        for name, text in files.items():
            (golden / name).write_text(text, encoding="utf-8")
        return
    assert sorted(files) == sorted(p.name for p in golden.iterdir()) if golden.exists() else False, golden
    diffs = ["".join(difflib.unified_diff((golden / n).read_text().splitlines(True), t.splitlines(True),
                                          f"generated/fmu/{spec_path.stem}/{n}", "regenerated"))
             for n, t in files.items() if (golden / n).read_text() != t]
    assert not diffs, "\n".join(diffs)[:20000]


def test_every_example_has_committed_fmu_sources():
    assert sorted(p.name for p in GOLDEN.iterdir() if p.is_dir()) == [s.stem for s in SPECS]


def test_a_failed_build_is_exit_2_and_leaves_the_folder_as_it_was(tmp_path, monkeypatch, capsys):
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    monkeypatch.setenv("CC", "false")
    assert main(["fmu", str(EX1), "-o", str(out)]) == 2
    assert "cannot build the FMU" in capsys.readouterr().err
    assert sorted(p.name for p in out.iterdir()) == ["keep.txt"]
