"""A plant FMU in the sampled loop (simulate --plant-fmu, FmuSim): the spec's own plant exported
by ``fmu --plant`` reproduces the nominal-plant runs, a plant FMU written with pythonfmu follows
an independent loop (the generated Python controller and scipy), bad FMUs are exit 2."""

from __future__ import annotations

import dataclasses
import json
import math
import zipfile
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hons_codegen.cli import main
from hons_codegen.derive.load import load_spec
from hons_codegen.fmu.build import plant_sources, write_fmu
from hons_codegen.simulate.engines.fmu_engine import FmuSim
from hons_codegen.simulate.evaluate import Evaluator
from tests.ctools import EXAMPLES, build_controller

TUNED = EXAMPLES / "tuned" / "example1.yaml"

PLANT_SLAVE = '''
import math

from pythonfmu import Fmi2Causality, Fmi2Initial, Fmi2Slave, Real


class ThirdPartyPlant(Fmi2Slave):
    description = "Example 1's plant (79), written by hand with pythonfmu"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.pos = 0.1
        self.vel = -0.1
        self.force = 0.0
        self.register_variable(Real("pos", causality=Fmi2Causality.output, initial=Fmi2Initial.exact))
        self.register_variable(Real("vel", causality=Fmi2Causality.output, initial=Fmi2Initial.exact))
        self.register_variable(Real("force", causality=Fmi2Causality.input))

    def _f(self, x1, x2, u):
        return (math.sin(x1) * math.exp(-0.5 * x2) + (1 + x1 * x1) * x2 ** 3,
                x1 * x2 * x2 + (3 - math.cos(x1) * math.cos(x2)) * u ** 3)

    def do_step(self, current_time, step_size):
        n = max(1, math.ceil(step_size / 2.5e-4 - 1e-9))
        h = step_size / n
        x1, x2, u = self.pos, self.vel, self.force
        for _ in range(n):
            a = self._f(x1, x2, u)
            b = self._f(x1 + h / 2 * a[0], x2 + h / 2 * a[1], u)
            c = self._f(x1 + h / 2 * b[0], x2 + h / 2 * b[1], u)
            d = self._f(x1 + h * c[0], x2 + h * c[1], u)
            x1 += h / 6 * (a[0] + 2 * b[0] + 2 * c[0] + d[0])
            x2 += h / 6 * (a[1] + 2 * b[1] + 2 * c[1] + d[1])
        self.pos, self.vel = x1, x2
        return True
'''


@pytest.fixture(scope="module")
def own_plant(tmp_path_factory) -> Path:
    return write_fmu(plant_sources(load_spec(TUNED)), tmp_path_factory.mktemp("plant"))


@pytest.fixture(scope="module")
def third_party(tmp_path_factory) -> Path:
    from pythonfmu import FmuBuilder  # a test dependency (pyproject's test extra)

    d = tmp_path_factory.mktemp("pythonfmu")
    script = d / "third_party_plant.py"
    script.write_text(PLANT_SLAVE)
    return Path(FmuBuilder.build_FMU(str(script), dest=str(d)))


def _spec_with(tmp_path: Path, deployment_extra: str, drop_uncertainty: bool = True) -> Path:
    text = TUNED.read_text()
    if drop_uncertainty:
        text = text.replace("  uncertainty: {k: [0.9, 1.1]}\n", "")
    text = text.replace("  error_max: 0.15\n", "  error_max: 0.15\n" + deployment_extra)
    p = tmp_path / "example1.yaml"
    p.write_text(text)
    return p


@pytest.mark.parametrize("noise", [None, 0.006], ids=["nominal-deployment", "noisy-every-case-violates"])
def test_robust_cases_with_the_exported_plant_equal_the_nominal_plant(own_plant, noise):
    """Evaluator(plant_fmu=...) (what robust --plant-fmu builds): same violating cases, same
    errors and margins to 1e-6, on the drawn x(0), k, noise of the deployment set."""
    spec = load_spec(TUNED)
    if noise is not None:
        spec = dataclasses.replace(spec, deployment=dataclasses.replace(spec.deployment, noise_std=(noise, noise)))
    ev = Evaluator(spec)
    try:
        nominal = [ev.run_index(k, 1) for k in range(6)]
    finally:
        ev.close()
    ev = Evaluator(spec, plant_fmu=str(own_plant))
    try:
        assert ev.choice(1)["method"] == "fmu"
        fmu = [ev.run_index(k, 1) for k in range(6)]
    finally:
        ev.close()
    assert [r.violated for r in fmu] == [r.violated for r in nominal]
    assert any(r.violated for r in nominal) == (noise is not None)
    for a, b in zip(nominal, fmu, strict=True):
        if not a.violated:
            assert abs(a.error_max - b.error_max) <= 1e-6 and abs(a.error_rms - b.error_rms) <= 1e-6
            assert abs(a.margin - b.margin) <= 1e-6 and abs(a.max_abs_u - b.max_abs_u) <= 1e-6
        else:  # the C simulation finds the exit inside a sample, FmuSim at the sample after it
            assert abs(a.t_end - b.t_end) <= spec.deployment.dt + 1e-12


def test_c_loop_equals_the_fmpy_python_loop_with_noise_and_delay(own_plant):
    spec = load_spec(TUNED)
    rng = np.random.default_rng(7)
    noise = rng.standard_normal((2001, 2)) * 1e-3
    runs = []
    for loop in ("c", "python"):
        sim = FmuSim(spec, own_plant, loop=loop)
        try:
            runs.append(sim.run(dt=1e-3, horizon=2.0, every=1e-3, x0=[0.11, -0.09], plant_params=[1.07],
                                noise=noise, delay=1))
        finally:
            sim.close()
    c, py = runs
    assert c.status == py.status == "completed" and c.data.shape == py.data.shape == (2001, 15)
    np.testing.assert_array_equal(c.data, py.data)


@pytest.mark.parametrize("delay", [2, 3])
def test_delays_beyond_one_sample_follow_the_nominal_loop(own_plant, delay):
    """deployment.delay and robust --margins' delay kind (up to 2, the loop takes 8): the FMU loop
    applies u `delay` samples late with the safe u before, as the C simulation's ring does; both
    loops (C and FMPy's Python calls) agree, and the run differs from a delay one sample shorter."""
    from hons_codegen.simulate.engines.c_engine import CSim

    spec = load_spec(TUNED)
    kw = dict(dt=1e-3, horizon=1.5, every=1e-3, x0=[0.11, -0.09], plant_params=[1.07])
    csim = CSim(spec)
    try:
        ref = csim.run(**kw, delay=delay, method="dopri5")
        shorter = csim.run(**kw, delay=delay - 1, method="dopri5")
    finally:
        csim.close()
    runs = []
    for loop in ("c", "python"):
        sim = FmuSim(spec, own_plant, loop=loop)
        try:
            runs.append(sim.run(**kw, delay=delay))
        finally:
            sim.close()
    c, py = runs
    np.testing.assert_array_equal(c.data, py.data)
    n = spec.n
    assert ref.status == c.status
    rows = min(ref.data.shape[0], c.data.shape[0])
    assert rows > 1000
    x_ref, x_fmu = ref.data[:rows, 1:1 + n], c.data[:rows, 1:1 + n]
    assert np.max(np.abs(x_ref - x_fmu)) <= 1e-6
    assert np.max(np.abs(shorter.data[:rows, 1:1 + n] - x_fmu)) > 1e-4  # the delay is really applied


def test_a_delay_outside_the_loop_s_range_is_refused(own_plant):
    sim = FmuSim(load_spec(TUNED), own_plant)
    try:
        with pytest.raises(ValueError, match="delay: expected 0 to 8"):
            sim.run(dt=1e-3, horizon=0.1, delay=9)
    finally:
        sim.close()


def test_third_party_pythonfmu_plant_equals_an_independent_loop(third_party, tmp_path):
    """simulate --plant-fmu with a pythonfmu plant under other names (deployment.plant_fmu):
    its CSV equals a loop of the generated Python controller and scipy's DOP853, u held."""
    spec_path = _spec_with(tmp_path, "  plant_fmu: {states: [pos, vel], u: force}\n")
    csv = tmp_path / "run.csv"
    rc = main(["simulate", str(spec_path), "--plant-fmu", str(third_party), "--horizon", "1.5",
               "--csv", str(csv), "--quiet", "--json", str(tmp_path / "r.json")])
    doc = json.loads((tmp_path / "r.json").read_text())
    assert doc["integrator"]["engine"] == "fmu" and doc["status"] == "completed", doc.get("stop")
    assert rc in (0, 1)
    cols = csv.read_text().splitlines()[0].split(",")
    data = np.loadtxt(csv, delimiter=",", skiprows=1)
    spec = load_spec(spec_path)
    dt = spec.deployment.dt
    every = spec.simulation.output_dt
    _, _, py = build_controller(spec_path, tmp_path / "gen")
    ctl = py.Controller()

    def rhs(u):
        return lambda _t, x: [math.sin(x[0]) * math.exp(-0.5 * x[1]) + (1 + x[0] ** 2) * x[1] ** 3,
                              x[0] * x[1] ** 2 + (3 - math.cos(x[0]) * math.cos(x[1])) * u ** 3]

    x = np.array([0.1, -0.1])
    steps = round(1.5 / dt)
    stride = round(every / dt)
    ref = []
    for k in range(steps):
        u = ctl.step(k * dt, list(x), dt)
        if k % stride == 0:
            ref.append([k * dt, *x, u])
        x = solve_ivp(rhs(u), (k * dt, (k + 1) * dt), x, method="DOP853", rtol=1e-12, atol=1e-14).y[:, -1]
    ref = np.array(ref)
    got = data[: len(ref)][:, [cols.index("t"), cols.index("x1"), cols.index("x2"), cols.index("u")]]
    np.testing.assert_allclose(got[:, 0], ref[:, 0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(got[:, 1:3], ref[:, 1:3], rtol=0, atol=1e-8)
    np.testing.assert_allclose(got[:, 3], ref[:, 3], rtol=0, atol=1e-6)
    np.testing.assert_allclose(data[-1, 1:3], x, rtol=0, atol=1e-8)  # the final row at the horizon


def _fmi1(path: Path) -> Path:
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("modelDescription.xml", '<?xml version="1.0"?><fmiModelDescription fmiVersion="1.0" '
                   'modelName="old" modelIdentifier="old" guid="{0}" numberOfContinuousStates="0" '
                   'numberOfEventIndicators="0"><ModelVariables/></fmiModelDescription>')
    return path


def _model_exchange(own: Path, path: Path) -> Path:
    with zipfile.ZipFile(own) as src, zipfile.ZipFile(path, "w") as z:
        for item in src.namelist():
            data = src.read(item)
            if item == "modelDescription.xml":
                text = data.decode()
                start = text.index("<CoSimulation")
                end = text.index("/>", start) + 2
                data = (text[:start] + '<ModelExchange modelIdentifier="example1_plant"/>' + text[end:]).encode()
            z.writestr(item, data)
    return path


def _broken_binary(own: Path, path: Path, what: str) -> Path:
    with zipfile.ZipFile(own) as src, zipfile.ZipFile(path, "w") as z:
        for item in src.namelist():
            data = src.read(item)
            if what == "so" and item.endswith(".so"):
                data = b"\x7fELF but not really" * 50
            if what == "guid" and item == "modelDescription.xml":
                text = data.decode()
                start = text.index('guid="') + 6
                data = (text[:start] + "{00000000-0000-0000-0000-000000000000}" + text[text.index('"', start):]).encode()
            z.writestr(item, data)
    return path


@pytest.mark.parametrize("kind", ["missing", "corrupt", "zip-without-description", "fmi1", "model-exchange",
                                  "unknown-name", "unknown-default-name", "broken-binary", "wrong-guid"])
def test_bad_plant_fmu_is_a_located_error_exit_2_nothing_written(kind, own_plant, third_party, tmp_path, capsys):
    spec = TUNED
    fmu = tmp_path / "p.fmu"
    expect = "p.fmu: --plant-fmu:"
    if kind == "corrupt":
        fmu.write_bytes(b"PK\x03\x04 not really a zip" * 10)
        expect += " not an FMU"
    elif kind == "zip-without-description":
        with zipfile.ZipFile(fmu, "w") as z:
            z.writestr("readme.txt", "hello")
        expect += " not an FMU: the archive has no modelDescription.xml"
    elif kind == "fmi1":
        _fmi1(fmu)
        expect += " an FMI 1.0 FMU; expected FMI 2.0 Co-Simulation"
    elif kind == "model-exchange":
        _model_exchange(own_plant, fmu)
        expect += " a Model Exchange FMU only"
    elif kind == "broken-binary":
        _broken_binary(own_plant, fmu, "so")
        expect += " " + str(fmu) + ": the FMU's binary cannot be loaded"
    elif kind == "wrong-guid":
        _broken_binary(own_plant, fmu, "guid")
        expect += " " + str(fmu) + ": the FMU could not be instantiated"
    elif kind == "unknown-name":
        spec = _spec_with(tmp_path, "  plant_fmu: {states: [pos, speed], u: force}\n")
        fmu = third_party
        line = next(i for i, ln in enumerate(spec.read_text().splitlines(), 1) if "plant_fmu:" in ln)
        expect = f"example1.yaml:{line}: deployment.plant_fmu.states[1]: x_2 'speed' is not a variable of"
    elif kind == "unknown-default-name":
        spec = _spec_with(tmp_path, "")
        fmu = third_party
        expect = "--plant-fmu: x_1 'x1' is not a variable of ThirdPartyPlant.fmu (the spec's name; map it"
    else:
        expect += " no such file"
    out = tmp_path / "report.json"
    assert main(["simulate", str(spec), "--plant-fmu", str(fmu), "--json", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert expect in err, err
    assert "Traceback" not in err and not out.exists()


def test_deployment_plant_fmu_key_is_validated_with_lines(tmp_path, capsys):
    spec = _spec_with(tmp_path, "  plant_fmu: {states: [a], u: '', params: {q: z}}\n")
    out = tmp_path / "r.json"
    assert main(["simulate", str(spec), "--json", str(out)]) == 2
    err = capsys.readouterr().err
    assert "deployment.plant_fmu.states: expected one FMU variable name per state (2), got 1" in err
    assert "deployment.plant_fmu.u: expected a variable name" in err
    assert "deployment.plant_fmu.params.q: unknown plant parameter 'q'" in err
    assert ".yaml:" in err and not out.exists()


@pytest.mark.parametrize("loop", ["c", "python"])
def test_wall_clock_cap_stops_a_slow_plant(third_party, tmp_path, loop):
    """simulation.max_wall_s bounds a run with a slow FMU: status wall_cap, before the horizon."""
    spec = load_spec(_spec_with(tmp_path, "  plant_fmu: {states: [pos, vel], u: force}\n"))
    spec = dataclasses.replace(spec, simulation=dataclasses.replace(spec.simulation, max_wall_s=0.5))
    sim = FmuSim(spec, third_party, loop=loop)
    try:
        # a horizon no machine steps the Python-written plant through in 0.5 s (the cap is checked on
        # a clock of whole seconds in the C loop, so a run of a second or two could still complete)
        tr = sim.run(dt=1e-3, horizon=2000.0, every=1.0)
    finally:
        sim.close()
    assert tr.status == "wall_cap" and tr.stop["t"] < 2000.0 and tr.wall_s < 10.0


def test_a_runtime_design_runs_as_in_the_c_simulation(own_plant):
    """tune's path: codegen.runtime_params and a candidate design; FmuSim equals CSim to 1e-6."""
    from hons_codegen.derive.params import default_values
    from hons_codegen.simulate.engines.c_engine import CSim

    spec = dataclasses.replace(load_spec(TUNED), runtime_params=True)
    design = {k: ([float(x) for x in v] if isinstance(v, tuple) else float(v)) for k, v in default_values(spec).items()}
    design["lambda1"] = [25.0, 25.0]
    design["theta0"] = [2.0, 5.0]
    out = []
    for make in (CSim, lambda s: FmuSim(s, own_plant)):
        sim = make(spec)
        try:
            out.append(sim.run(dt=1e-3, horizon=3.0, every=1e-3, plant_params=[0.95], design=design))
        finally:
            sim.close()
    a, b = out
    assert a.status == b.status == "completed" and a.data.shape == b.data.shape
    assert b.col("theta_2")[0] == 5.0
    np.testing.assert_allclose(b.data, a.data, rtol=0, atol=1e-6)
    default = FmuSim(spec, own_plant)
    try:
        c = default.run(dt=1e-3, horizon=3.0, every=1e-3, plant_params=[0.95])
    finally:
        default.close()
    assert np.max(np.abs(c.col("u") - b.col("u"))) > 1e-3  # the design made a difference


def test_compare_with_the_exported_plant_equals_the_nominal_sampled_loop(own_plant, tmp_path, capsys):
    """compare --plant-fmu: each mapping's controller in the sampled loop with the FMU; with the
    spec's own plant its rows equal that mapping's C simulation (nominal plant) at deployment.dt."""
    from hons_codegen.derive.mappings import with_mapping
    from hons_codegen.simulate.engines.c_engine import CSim
    from hons_codegen.simulate.metrics import metrics

    spec = load_spec(TUNED)
    js = tmp_path / "c.json"
    assert main(["compare", str(TUNED), "--mappings", "umf,nmf21", "--plant-fmu", str(own_plant),
                 "--json", str(js), "--quiet"]) == 0
    assert "engine fmu" in capsys.readouterr().out
    doc = json.loads(js.read_text())
    assert doc["engine"] == "fmu" and doc["dt"] == spec.deployment.dt
    assert Path(doc["plant_fmu"]) == own_plant.resolve()
    for name in ("umf", "nmf21"):
        variant = with_mapping(spec, name)
        csim = CSim(variant)
        try:
            ref = metrics(variant, csim.run(dt=spec.deployment.dt, method="dopri5"))
        finally:
            csim.close()
        row = doc["mappings"][name]
        assert row["status"] == ref["status"] == "completed"
        assert row["violations"] == 0
        for key, want in (("error_max", ref["tracking_error"]["max"]), ("error_rms", ref["tracking_error"]["rms"]),
                          ("max_abs_u", ref["max_abs_u"])):
            assert abs(row[key] - want) <= 1e-6 * max(1.0, abs(want)), (name, key, row[key], want)
    # the two mappings really are different loops
    assert abs(doc["mappings"]["umf"]["error_rms"] - doc["mappings"]["nmf21"]["error_rms"]) > 1e-5


def test_compare_plant_fmu_bad_input_is_exit_2(own_plant, tmp_path, capsys):
    assert main(["compare", str(TUNED), "--mappings", "umf", "--plant-fmu", str(own_plant),
                 "--engine", "casadi", "--quiet"]) == 2
    assert "--plant-fmu" in capsys.readouterr().err
    bad = tmp_path / "not.fmu"
    bad.write_text("not a zip")
    assert main(["compare", str(TUNED), "--mappings", "umf", "--plant-fmu", str(bad), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "not.fmu" in err and "--plant-fmu" in err and "Traceback" not in err
