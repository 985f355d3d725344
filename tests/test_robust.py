"""The deployment features: the sampled loop's deployment inputs, `robust`, its replay, Dask, `tune`.

Every figure is held against a computation written here, not against the tool's output alone:

- the sampled loop of the C simulation (``CSim.run`` with plant parameters, noise, a one-sample
  delay, the disturbance, and the clamp of ``deployment.u_max``) against a loop written in this
  file: scipy ``solve_ivp`` (DOP853, rtol 1e-10) on the plant rows typed in by hand, with u held
  over each sample, and the generated Python controller's ``Controller.step`` for the law (the
  clamp applied here with ``np.clip`` to the law's ``u_unsat``);
- robust's saturated fraction, worst error and worst margin against the same loop run on the
  drawn cases, with bounds and reference typed in by hand;
- replay, determinism and Dask as equalities between independent runs (another process, another
  seed, a real ``dask scheduler`` with two ``dask worker`` processes);
- the tuned spec's text against the source's, block by block.

The test spec is Example 1 with a 1 s horizon, a 2 ms loop and a tight actuator limit, so a
Python loop over all of it takes ~0.1 s.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hons_codegen.cli import main
from hons_codegen.codegen.emit import generate
from hons_codegen.derive.load import load_spec
from hons_codegen.simulate.cases import draw_case, noise_for
from hons_codegen.simulate.engines.c_engine import CSim
from hons_codegen.tune.command import with_deployment
from tests.ctools import EXAMPLES, import_module

DEPLOY = EXAMPLES / "deploy" / "example1.yaml"
TUNED = EXAMPLES / "tuned" / "example1.yaml"

DT, HORIZON, U_MAX, ERROR_AFTER = 0.002, 1.0, 1.0, 0.5
N_SAMPLES = 500  # HORIZON / DT
NOMINAL = {"k": 1.0, "c": 1.0}
X0 = (0.1, -0.1)
TOL_X = 1e-6  # C (DOPRI5, rtol 1e-10) against scipy (DOP853, rtol 1e-10) at the samples
TOL_U = 1e-6
EFFECT = 1e-3  # each deployment input must move the trajectory by more than this (>> TOL_X)

# Example 1 with a second plant parameter (declared k, then c; the uncertainty lists c first, so
# an order mix-up between declaration and alphabetical order shows), the tuned design of
# examples/tuned/example1.yaml, and a tight actuator limit.
SPEC_TEXT = """\
# robust test spec: Example 1, 1 s at 2 ms, |u| <= 1
name: dep
horizon: 1
reference: "0.5*sin(t)"   # y_d
states:
  - name: x1
    p: 3
    lower: "-0.2*2**(-0.3*t) + 0.5*sin(t) - 0.75"
    upper: "0.3*2**(-0.3*t) + 0.5*sin(t) + 0.5"
    L_bar: 0.1
    H_under: -0.1
  - name: x2
    p: 3
    lower: "-1 - 0.2*sin(t + 5)"
    upper: "1.5 - 2**(-0.3*t)"
    L_bar: 0.1
    H_under: -0.1
# the design of examples/tuned/example1.yaml
design:
  lambda1: 17.4415
  lambda2: 0.151363
  sigma: 0.148922
  gamma: 7.20334
  a: 0.0213614
  epsilon: 0.1
  delta: 60.4845
  r2: 3
  g_lower: 1.8   # g_2 = k (3 - cos x1 cos x2) >= 2k
  theta0: [3, 4]
plant:
  params: {k: 1.0, c: 1.0}   # actuator gain, coupling
  f: ["sin(x1)*exp(-0.5*x2)", "c*x1*x2**2"]
  g: ["1 + x1**2", "k*(3 - cos(x1)*cos(x2))"]
  x0: [0.1, -0.1]
simulation:
  rtol: 1e-10   # the C integrator as tight as the scipy reference
  atol: 1e-12
deployment:
  dt: 0.002          # 500 Hz
  u_max: 1           # active in the transient
  noise_std: [1e-3, 2e-3]
  x0_box: 0.02
  delay: 0
  disturbance: "0.5*sin(3*t)"
  uncertainty: {c: [0.5, 1.5], k: [0.9, 1.1]}
  cases: 4
  seed: 1
  error_after: 0.5
# end of the spec
"""


# ------------------------------------------------------------------ the independent loop


def disturbance(t: float) -> float:
    return 0.5 * math.sin(3 * t)  # deployment.disturbance, typed in


def rhs(t, x, u, k, c, dist):
    """x_i' = f_i + g_i x_{i+1}^3 with x_3 = u: the spec's plant rows, typed in by hand."""
    x1, x2 = x
    d1 = math.sin(x1) * math.exp(-0.5 * x2) + (1 + x1 ** 2) * x2 ** 3
    d2 = c * x1 * x2 ** 2 + k * (3 - math.cos(x1) * math.cos(x2)) * u ** 3 + (disturbance(t) if dist else 0.0)
    return [d1, d2]


def bounds(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) of x1, x2 at times t, typed in (the same in examples/*/example1.yaml)."""
    lo = np.vstack([-0.2 * 2 ** (-0.3 * t) + 0.5 * np.sin(t) - 0.75, -1 - 0.2 * np.sin(t + 5)])
    hi = np.vstack([0.3 * 2 ** (-0.3 * t) + 0.5 * np.sin(t) + 0.5, 1.5 - 2 ** (-0.3 * t)])
    return lo, hi


def scipy_loop(mod, x0, *, k=1.0, c=1.0, noise=None, delay=0, dist=False, u_max=U_MAX, dt=DT,
               samples=N_SAMPLES, refusals: list | None = None):
    """The sampled loop: at t_j measure x + noise[j], u from Controller.step, clamp, delay, hold
    u over [t_j, t_j+1] and integrate. Returns x at t_0..t_N, the applied u and theta at t_0..t_N-1.
    With ``refusals`` a list, a controller error ends the loop early and its (t, x) is appended."""
    ctrl = mod.Controller()
    x = np.array(x0, dtype=float)
    held = float(mod.SAFE_U)  # a delayed loop applies the safe output first
    xs, us, thetas = [x.copy()], [], []
    for j in range(samples):
        t = j * dt
        xm = x + (noise[j] if noise is not None else 0.0)
        thetas.append(np.array(ctrl.theta, dtype=float))
        law = ctrl.signals(t, list(xm)).u_unsat if u_max is not None else None
        try:
            u = float(ctrl.step(t, list(xm), dt))
        except mod.ControllerError:
            if refusals is None:
                raise
            refusals.append((t, x.copy()))
            break
        if u_max is not None:
            clamped = float(np.clip(law, -u_max, u_max))
            assert u == clamped, f"t = {t}: the controller gives {u}, clip(u_unsat) = {clamped}"
        if delay:
            u, held = held, u
        us.append(u)
        sol = solve_ivp(rhs, (t, t + dt), x, args=(u, k, c, dist), method="DOP853", rtol=1e-10, atol=1e-12)
        assert sol.success, sol.message
        x = sol.y[:, -1]
        xs.append(x.copy())
    return np.array(xs), np.array(us), np.array(thetas)


def c_arrays(tr):
    x = np.column_stack([tr.col("x1"), tr.col("x2")])
    return tr.t, x, tr.col("u"), np.column_stack([tr.col("theta_1"), tr.col("theta_2")])


# ------------------------------------------------------------------ fixtures and helpers


@pytest.fixture(scope="module")
def work(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("robust")


@pytest.fixture(scope="module")
def spec_path(work) -> Path:
    p = work / "dep.yaml"
    p.write_text(SPEC_TEXT)
    return p


@pytest.fixture(scope="module")
def spec(spec_path):
    return load_spec(spec_path)


@pytest.fixture(scope="module")
def mod(spec, work):
    out = work / "gen"
    generate(spec, out)
    return import_module(out / "dep_controller.py")


@pytest.fixture(scope="module")
def csim(spec):
    sim = CSim(spec)
    try:
        yield sim
    finally:
        sim.close()


def cli(*argv: str) -> tuple[int, str, str]:
    """The command line in this process: (exit code, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main([str(a) for a in argv])
    return rc, out.getvalue(), err.getvalue()


def robust_json(path: Path, out: Path, *extra: str) -> tuple[int, dict]:
    rc, _, err = cli("robust", path, "--json", out, "--quiet", *extra)
    assert rc in (0, 1), err
    return rc, json.loads(out.read_text())


def figures(report: dict) -> dict:
    """A robust report without what may differ between equal runs (wall time, worker count)."""
    return {k: v for k, v in report.items() if k not in ("wall_s", "workers")}


# ------------------------------------------------------------------ 1. each deployment input


def test_sampled_loop_nominal_with_clamp_matches_scipy(csim, mod):
    tr = csim.run(dt=DT, horizon=HORIZON, every=DT, x0=list(X0))
    assert tr.status == "completed"
    t, xc, uc, thc = c_arrays(tr)
    np.testing.assert_allclose(t, np.arange(N_SAMPLES + 1) * DT, rtol=0, atol=1e-12)
    xs, us, ths = scipy_loop(mod, X0)
    assert np.max(np.abs(xc - xs)) < TOL_X
    assert np.max(np.abs(uc[:N_SAMPLES] - us)) < TOL_U
    assert np.max(np.abs(thc[:N_SAMPLES] - ths)) < TOL_X
    # (a) the clamp is active, and never exceeded
    assert np.max(np.abs(uc)) <= U_MAX
    sat = np.mean(np.abs(us) == U_MAX)
    assert 0.02 < sat < 0.5, sat


@pytest.mark.parametrize("option", ["delay", "noise", "disturbance", "plant_params"])
def test_sampled_loop_option_matches_scipy(csim, mod, spec, option):
    """(b) one-sample delay, (c) measurement noise, (d) disturbance on dx_n, (e) plant parameters."""
    dep = spec.deployment
    noise = noise_for(dep, 3, 0, N_SAMPLES + 2)
    c_kw, py_kw = {
        "delay": ({"delay": 1}, {"delay": 1}),
        "noise": ({"noise": noise}, {"noise": noise}),
        "disturbance": ({"disturbance": True}, {"dist": True}),
        "plant_params": ({"plant_params": [1.1, 0.6]}, {"k": 1.1, "c": 0.6}),  # declaration order: k, c
    }[option]
    tr = csim.run(dt=DT, horizon=HORIZON, every=DT, x0=list(X0), **c_kw)
    assert tr.status == "completed"
    _, xc, uc, thc = c_arrays(tr)
    xs, us, ths = scipy_loop(mod, X0, **py_kw)
    assert np.max(np.abs(xc - xs)) < TOL_X, option
    assert np.max(np.abs(uc[:N_SAMPLES] - us)) < TOL_U, option
    assert np.max(np.abs(thc[:N_SAMPLES] - ths)) < TOL_X, option
    assert np.max(np.abs(uc)) <= U_MAX
    # the input matters: without it the loop is measurably elsewhere
    nominal = csim.run(dt=DT, horizon=HORIZON, every=DT, x0=list(X0))
    assert np.max(np.abs(c_arrays(nominal)[1] - xc)) > EFFECT, option
    if option == "delay":
        assert uc[0] == mod.SAFE_U and us[0] == mod.SAFE_U
        assert np.max(np.abs(uc[1:N_SAMPLES] - c_arrays(nominal)[2][: N_SAMPLES - 1])) > 0  # not a plain shift


def test_robust_cases_match_scipy(spec_path, spec, mod, work, csim):
    """(a) robust's saturated fraction (worst and mean), worst error and worst margin equal the
    figures of the independent loop on the same drawn cases (x0, k, c, noise, disturbance)."""
    dep = spec.deployment
    count, seed = 3, 11
    _, rep = robust_json(spec_path, work / "cases.json", "--cases", str(count), "--seed", str(seed), "--workers", "0")
    t = np.arange(N_SAMPLES + 1) * DT
    lo, hi = bounds(t)
    yd = 0.5 * np.sin(t)
    sat, err, marg = [], [], []
    for i in range(count):
        case = draw_case(dep, NOMINAL, seed, i)
        # the draws lie in the box plant.x0 +- 0.02 and in the ranges
        assert all(abs(v - x) <= 0.02 + 1e-15 for v, x in zip(case.x0, X0, strict=True))
        assert 0.9 <= case.params["k"] <= 1.1 and 0.5 <= case.params["c"] <= 1.5
        noise = noise_for(dep, seed, i, N_SAMPLES + 2)
        xs, us, _ = scipy_loop(mod, case.x0, k=case.params["k"], c=case.params["c"], noise=noise, dist=True)
        assert np.max(np.abs(us)) <= U_MAX
        sat.append(np.count_nonzero(np.abs(us) == U_MAX) / N_SAMPLES)
        sel = t >= ERROR_AFTER - 1e-12
        err.append(np.max(np.abs(xs[sel, 0] - yd[sel])))
        marg.append(np.min(np.minimum(xs.T - lo, hi - xs.T)))
        if i == 0:  # and the C trajectory of this case, as robust runs it
            tr = csim.run(dt=DT, horizon=HORIZON, every=DT, x0=list(case.x0),
                          plant_params=[case.params["k"], case.params["c"]], noise=noise, disturbance=True)
            assert np.max(np.abs(c_arrays(tr)[1] - xs)) < TOL_X
    assert rep["cases"] == count and rep["violating_cases"] == 0
    assert max(sat) > 0
    assert rep["saturated_fraction"] == pytest.approx(max(sat), rel=1e-12)
    assert rep["mean"]["saturated_fraction"] == pytest.approx(float(np.mean(sat)), rel=1e-12)
    assert rep["max_abs_u"] == pytest.approx(U_MAX, rel=1e-15)
    assert rep["error_max"] == pytest.approx(max(err), abs=TOL_X)
    assert rep["worst_margin"] == pytest.approx(min(marg), abs=TOL_X)
    worst = int(np.argmax(err))
    assert rep["worst_case"]["index"] == worst
    assert rep["worst_case"]["error_max"] == pytest.approx(err[worst], abs=TOL_X)
    assert rep["worst_case"]["saturated_fraction"] == pytest.approx(sat[worst], rel=1e-12)


# ------------------------------------------------------------------ shared robust runs


@pytest.fixture(scope="module")
def deploy3(work):
    """The paper's gains on the deployed Example 1: a few cases."""
    return robust_json(DEPLOY, work / "deploy3.json", "--cases", "3", "--workers", "0")


@pytest.fixture(scope="module")
def tuned20(work):
    return robust_json(TUNED, work / "tuned20.json", "--cases", "20", "--seed", "7", "--workers", "0")


@pytest.fixture(scope="module")
def serial(spec_path, work):
    return robust_json(spec_path, work / "serial.json", "--cases", "12", "--seed", "5", "--workers", "0")[1]


# ------------------------------------------------------------------ 2. replay


def _replay(work: Path, path: Path, case: int, seed: int) -> tuple[int, dict]:
    out = work / f"replay_{path.stem}_{case}_{seed}.json"
    rc, _, err = cli("simulate", path, "--case", str(case), "--seed", str(seed), "--json", out, "--quiet")
    assert rc in (0, 1), err
    return rc, json.loads(out.read_text())


def test_replay_of_a_violating_case(deploy3, work):
    rc, rep = deploy3
    w = rep["worst_case"]
    assert w["violated"] is True
    src, doc = _replay(work, DEPLOY, w["index"], rep["seed"])
    assert src == 1
    case = doc["case"]
    assert (case["index"], case["x0"], case["params"], case["seed"]) == (w["index"], w["x0"], w["params"], rep["seed"])
    m = case["robust_measures"]
    assert m["margin"] == w["margin"] == rep["worst_margin"]
    assert m["error_max"] == w["error_max"]
    assert (m["status"], m["t_end"], m["stop"]) == (w["status"], w["t_end"], w["stop"])
    # simulate's own measurements of the replayed trajectory (not robust's) find the same margin
    assert min(v["min_margin"] for v in doc["violations"].values()) == pytest.approx(w["margin"], abs=1e-12)
    # and the stop state is outside the bounds typed in here, by that margin
    stop = w["stop"]
    lo, hi = bounds(np.array([stop["t"]]))
    x = np.array([stop["x"]["x1"], stop["x"]["x2"]])
    assert np.min(np.minimum(x - lo[:, 0], hi[:, 0] - x)) == pytest.approx(w["margin"], abs=1e-9)
    assert w["margin"] < 0


def test_replay_of_a_passing_case(tuned20, work):
    rc, rep = tuned20
    w = rep["worst_case"]
    assert w["violated"] is False and rc == 0
    src, doc = _replay(work, TUNED, w["index"], 7)
    assert src == 0
    m = doc["case"]["robust_measures"]
    assert doc["case"]["x0"] == w["x0"] and doc["case"]["params"] == w["params"]
    # robust measures in its C run loop, the replay from the rows it writes: the same samples, so the
    # same figures (the rms sums in another order: to rounding)
    for key in ("margin", "error_max", "max_abs_u", "saturated_fraction", "t_end", "status"):
        assert m[key] == w[key], key
    assert m["error_rms"] == pytest.approx(w["error_rms"], rel=1e-12)
    assert m["error_max"] == rep["error_max"]


# ------------------------------------------------------------------ 3. determinism, 4. Dask


def test_robust_same_seed_identical(serial, spec_path, work):
    _, again = robust_json(spec_path, work / "again.json", "--cases", "12", "--seed", "5", "--workers", "0")
    assert figures(again) == figures(serial)
    _, other = robust_json(spec_path, work / "other.json", "--cases", "12", "--seed", "6", "--workers", "0")
    assert other["worst_case"]["x0"] != serial["worst_case"]["x0"]
    assert other["error_max"] != serial["error_max"]
    assert other["worst_margin"] != serial["worst_margin"]


def test_robust_local_cluster_equals_serial(serial, spec_path, work):
    _, dist = robust_json(spec_path, work / "local.json", "--cases", "12", "--seed", "5", "--workers", "2")
    assert dist["workers"] == 2
    assert figures(dist) == figures(serial)


DASK = Path(sys.executable).with_name("dask")


def _stop(proc: subprocess.Popen) -> None:
    """SIGTERM to the process group of a process this test started (its nanny's children with it)."""
    if proc.poll() is None:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGTERM)
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=10)


def _address(sched_file: Path, proc: subprocess.Popen, log: Path, timeout: float = 60) -> str:
    """The scheduler's address, once it wrote its scheduler file (bounded wait)."""
    deadline = time.monotonic() + timeout
    while True:
        assert proc.poll() is None, f"the dask scheduler exited:\n{log.read_text()}"
        with contextlib.suppress(OSError, ValueError, KeyError):
            return json.loads(sched_file.read_text())["address"]
        assert time.monotonic() < deadline, f"no scheduler file after {timeout} s:\n{log.read_text()}"
        time.sleep(0.2)


@pytest.fixture(scope="module")
def dask_scheduler(work):
    """A real `dask scheduler` and `dask worker --nworkers 2` on 127.0.0.1, torn down in any case."""
    if not DASK.exists():
        pytest.skip(f"no dask command next to {sys.executable}")
    d = work / "dask"
    d.mkdir()
    sched_file = d / "scheduler.json"
    procs: list[subprocess.Popen] = []
    logs = []

    def start(name: str, argv: list) -> subprocess.Popen:
        log = open(d / f"{name}.log", "w")  # noqa: SIM115 - closed in finally
        logs.append(log)
        procs.append(subprocess.Popen([str(a) for a in argv], stdout=log, stderr=subprocess.STDOUT, cwd=d,
                                      start_new_session=True))
        return procs[-1]

    try:
        sched = start("scheduler", [DASK, "scheduler", "--host", "127.0.0.1", "--port", "0",
                                    "--scheduler-file", sched_file, "--no-dashboard"])
        address = _address(sched_file, sched, d / "scheduler.log")
        assert address.startswith("tcp://127.0.0.1:"), address
        start("workers", [DASK, "worker", "--scheduler-file", sched_file, "--nworkers", "2", "--nthreads", "1",
                          "--no-dashboard", "--host", "127.0.0.1", "--local-directory", d / "space"])
        from dask.distributed import Client

        with Client(address, timeout="30s") as client:
            client.wait_for_workers(2, timeout=90)
        yield address
    finally:
        for p in reversed(procs):
            _stop(p)
        for log in logs:
            log.close()


def test_robust_on_a_dask_scheduler_equals_serial(serial, spec_path, work, dask_scheduler):
    _, rep = robust_json(spec_path, work / "sched.json", "--cases", "12", "--seed", "5", "--scheduler", dask_scheduler)
    assert rep["workers"] == 2
    assert figures(rep) == figures(serial)


# ------------------------------------------------------------------ 6. exit codes on the examples


def test_robust_exits_1_for_the_papers_gains(deploy3):
    rc, rep = deploy3
    assert rc == 1 and rep["passed"] is False
    assert rep["violating_cases"] == rep["cases"] == 3  # every case leaves the set
    assert rep["worst_margin"] < 0


def test_robust_exits_0_for_the_tuned_design(tuned20):
    rc, rep = tuned20
    assert rc == 0 and rep["passed"] is True
    assert rep["cases"] == 20 and rep["violating_cases"] == 0
    assert 0 < rep["error_max"] <= 0.15 and rep["worst_margin"] > 0


def test_acceptance_tuned_example1_500_cases(work, tmp_path):
    """The acceptance criterion, as `hons-codegen robust examples/tuned/example1.yaml` runs it (the
    spec's own 500 cases and seed): 0 violating, worst error after 5 s <= 0.15. The worst case is
    re-run by the scipy loop with the tuned spec's Python controller: it gives the same error, or
    (when a case violates) shows the same exit independently of the C."""
    rc, rep = robust_json(TUNED, work / "accept.json", "--workers", "0")
    spec = load_spec(TUNED)
    dep = spec.deployment
    assert rep["cases"] == dep.cases >= 500 and rep["seed"] == dep.seed
    assert rep["deployment"]["error_after"] == 5
    generate(spec, tmp_path / "gen")
    tmod = import_module(tmp_path / "gen" / "example1_controller.py")
    w = rep["worst_case"]
    n = round(spec.horizon / dep.dt)
    refused: list = []
    xs, _, _ = scipy_loop(tmod, w["x0"], k=w["params"]["k"], c=1.0, noise=noise_for(dep, rep["seed"], w["index"], n + 2),
                          u_max=dep.u_max, dt=dep.dt, samples=n, refusals=refused)
    t = np.arange(xs.shape[0]) * dep.dt
    lo, hi = bounds(t)
    scipy_margin = float(np.min(np.minimum(xs.T - lo, hi - xs.T)))
    independent = (f"the scipy loop on case {w['index']}: " + (f"the controller refuses at t = {refused[0][0]:.6g} "
                   f"(x = {refused[0][1].round(4).tolist()})" if refused else f"completes, margin {scipy_margin:.3g}"))
    assert rep["violating_cases"] == 0, (
        f"{rep['violating_cases']} of {rep['cases']} cases violate (indices {rep['violating_indices']}), worst margin "
        f"{rep['worst_margin']}, worst case stops at t = {w['t_end']} ({w['status']}); {independent}")
    assert rc == 0
    assert rep["error_max"] <= 0.15
    assert not refused and scipy_margin > 0, independent
    sel = t >= 5 - 1e-12
    assert np.max(np.abs(xs[sel, 0] - 0.5 * np.sin(t[sel]))) == pytest.approx(rep["error_max"], abs=TOL_X)


def test_verify_passes_on_the_tuned_example():
    rc, out, err = cli("verify", TUNED)
    assert rc == 0, out[-2000:] + err[-2000:]


# ------------------------------------------------------------------ 7. tune


def top_level_blocks(text: str) -> tuple[list[str], dict[str, list[str]]]:
    """(lines before the first key, {top-level key: its lines up to the next key})."""
    pre: list[str] = []
    blocks: dict[str, list[str]] = {}
    cur = None
    for line in text.splitlines():
        m = re.match(r"^([A-Za-z_]\w*):", line)
        if m:
            cur = m.group(1)
            blocks[cur] = []
        (blocks[cur] if cur else pre).append(line)
    return pre, blocks


# the tune source: the test spec with room at the actuator (tune rejects designs that spend more
# than 5% of a case's samples at the limit, and the clamp of SPEC_TEXT is active ~13% of the time)
TUNE_TEXT = SPEC_TEXT.replace("u_max: 1           # active in the transient", "u_max: 2           # room to spare")
assert TUNE_TEXT != SPEC_TEXT

# the stated set only (--margin 1): tests/test_tune_margin.py judges the margin
TUNE_ARGS = ("--budget", "6", "--cases", "3", "--validate", "6", "--workers", "0", "--seed", "3", "--quiet",
             "--margin", "1")


def _tune_process(spec: Path, cwd: Path) -> subprocess.Popen:
    cwd.mkdir(parents=True, exist_ok=True)
    return subprocess.Popen([sys.executable, "-m", "hons_codegen", "tune", str(spec), "-o", "tuned.yaml",
                             "--json", "tune.json", *TUNE_ARGS], cwd=cwd, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)


@pytest.fixture(scope="module")
def tune_src(work) -> Path:
    p = work / "tune_src.yaml"
    p.write_text(TUNE_TEXT)
    return p


@pytest.fixture(scope="module")
def tuned_twice(tune_src, work):
    """Two identical tune runs at once, each in its own folder (same relative -o, same header)."""
    procs = [_tune_process(tune_src, work / f"tune{k}") for k in (1, 2)]
    outs = []
    try:
        for p in procs:
            out, err = p.communicate(timeout=300)
            outs.append((p.returncode, out, err))
    finally:
        for p in procs:
            _stop(p)
    return [(rc, out, err, work / f"tune{k}") for k, (rc, out, err) in zip((1, 2), outs, strict=True)]


def test_tune_writes_the_reported_best_design(tuned_twice, work):
    rc, out, err, d = tuned_twice[0]
    assert rc == 0, out + err
    doc = json.loads((d / "tune.json").read_text())
    tuned_text = (d / "tuned.yaml").read_text()
    tuned = load_spec(d / "tuned.yaml")
    # the header, then the source's text with only the design block replaced
    lines = tuned_text.splitlines()
    assert lines[0].startswith("# Tuned by hons-codegen ") and "tune" in lines[0] and "--seed 3" in lines[0]
    assert "checked on 6 fresh cases (seed 4): 0 violating" in lines[1]
    header = lines.index(TUNE_TEXT.splitlines()[0])  # the source's own first line
    assert 2 <= header <= 6 and all(line.startswith("# ") for line in lines[:header])
    pre_a, src = top_level_blocks(TUNE_TEXT)
    pre_b, new = top_level_blocks("\n".join(lines[header:]))
    assert pre_a == pre_b and list(src) == list(new)
    for key in src:
        if key != "design":
            assert new[key] == src[key], key  # comments kept, deployment untouched
    assert new["design"] != src["design"]
    # the written design is the chosen one (rounded to 6 digits), the rest of the design as in the source
    chosen = doc["chosen"]
    assert chosen is not None and chosen["violating_cases"] == 0 and doc["verify_exit"] == 0
    assert set(chosen["values"]) == {"lambda1", "lambda2", "sigma", "gamma", "a", "delta"}
    for key, v in chosen["values"].items():
        assert [float(x) for x in getattr(tuned, key)] == [float(f"{v:.6g}")] * 2, key
    assert [float(x) for x in tuned.epsilon] == [0.1, 0.1] and float(tuned.r2) == 3
    assert float(tuned.g_lower) == 1.8 and [float(x) for x in tuned.theta0] == [3, 4]
    # it is the best feasible validated design
    feasible = [t for t in doc["validated"] if t["violating_cases"] == 0]
    assert chosen["score"] == min(t["score"] for t in feasible)
    # and robust on the written spec, on the validation cases, measures what tune reported
    _, rep = robust_json(d / "tuned.yaml", work / "tuned_check.json", "--cases", "6", "--seed", "4", "--workers", "0")
    assert rep["violating_cases"] == 0
    assert rep["error_max"] == pytest.approx(chosen["error_max"], rel=1e-3)
    assert rep["saturated_fraction"] <= 0.05  # tune's default --max-saturation


def test_tune_same_seed_same_result(tuned_twice):
    (rc1, _, _, d1), (rc2, _, _, d2) = tuned_twice
    assert rc1 == rc2 == 0
    assert (d1 / "tuned.yaml").read_bytes() == (d2 / "tuned.yaml").read_bytes()
    j1, j2 = (json.loads((d / "tune.json").read_text()) for d in (d1, d2))
    for j in (j1, j2):
        j.pop("wall_s")
    assert j1 == j2
    assert len(j1["trials"]) == 6


def test_tune_overrides_change_only_the_deployment_values(spec_path):
    """--dt/--u-max: the deployment block is rewritten with the new values, nothing else changes."""
    text = with_deployment(SPEC_TEXT, dt=0.001, u_max=1.5)
    pre_a, src = top_level_blocks(SPEC_TEXT)
    pre_b, new = top_level_blocks(text)
    assert pre_a == pre_b and list(src) == list(new)
    for key in src:
        if key != "deployment":
            assert new[key] == src[key], key
    p = spec_path.with_name("override.yaml")
    p.write_text(text)
    dep, base = load_spec(p).deployment, load_spec(spec_path).deployment
    assert (dep.dt, dep.u_max) == (0.001, 1.5)
    assert (dep.noise_std, dep.x0_box, dep.uncertainty, dep.error_after, str(dep.disturbance)) == (
        base.noise_std, base.x0_box, base.uncertainty, base.error_after, str(base.disturbance))
    assert with_deployment(SPEC_TEXT) == SPEC_TEXT


def test_tune_reports_no_design_and_writes_nothing(work):
    """A disturbance of 50 on dx_2 against |u| <= 0.1 (|g_2 u^3| <= 0.0044): x2 leaves its upper
    bound 0.5 within ~0.02 s whatever the design."""
    text = SPEC_TEXT.replace('disturbance: "0.5*sin(3*t)"', 'disturbance: "50"').replace("u_max: 1 ", "u_max: 0.1 ")
    assert 'disturbance: "50"' in text and "u_max: 0.1 " in text
    p = work / "impossible.yaml"
    p.write_text(text)
    # the escape, computed here: with the most helpful input (u = -0.1, k = 1.1, c = 1.5) from the
    # lowest x2(0) of the box, x2 still crosses its upper bound 1.5 - 2^(-0.3 t) within 0.05 s
    def above(t, x, *_):
        return x[1] - (1.5 - 2 ** (-0.3 * t))
    above.terminal = True
    esc = solve_ivp(rhs, (0, 1), [0.12, -0.12], args=(-0.1, 1.1, 1.5, False), events=above, rtol=1e-10,
                    atol=1e-12, method="DOP853")
    dist50 = solve_ivp(lambda t, x: [a + (50 if k else 0) for k, a in enumerate(rhs(t, x, -0.1, 1.1, 1.5, False))],
                       (0, 1), [0.12, -0.12], events=above, rtol=1e-10, atol=1e-12, method="DOP853")
    assert esc.t_events[0].size == 0  # without the disturbance it would stay
    assert dist50.t_events[0].size == 1 and dist50.t_events[0][0] < 0.05
    out = work / "impossible_tuned.yaml"
    rc, stdout, err = cli("tune", p, "-o", out, "--budget", "3", "--cases", "2", "--validate", "2", "--workers", "0",
                          "--seed", "1", "--quiet", "--margin", "1")
    assert rc == 1, stdout + err
    assert "no design" in stdout
    assert not out.exists()
    assert not list(work.glob(".impossible_tuned*"))


# ------------------------------------------------------------------ 8. the JSON report


REQUIRED = {"cases", "violating_cases", "worst_margin", "error_max", "error_rms", "max_abs_u", "saturated_fraction",
            "worst_case", "wall_s"}


def test_robust_json_keys(tuned20, deploy3):
    for _rc, rep in (tuned20, deploy3):
        assert REQUIRED <= set(rep)
        w = rep["worst_case"]
        assert {"index", "x0", "params", "margin", "error_max"} <= set(w)
        assert isinstance(w["index"], int) and 0 <= w["index"] < rep["cases"]
        assert len(w["x0"]) == 2 and set(w["params"]) == {"k"}
        assert 0.9 <= w["params"]["k"] <= 1.1
        assert isinstance(rep["wall_s"], float) and rep["wall_s"] > 0
        assert 0 <= rep["saturated_fraction"] <= 1
    assert deploy3[1]["error_max"] == "inf"  # a run that stopped has no error after 5 s


def test_robust_json_stdout_only(spec_path, serial, tmp_path):
    """`--json -`: stdout is the JSON and nothing else, stderr stays empty (no progress bar)."""
    r = subprocess.run([sys.executable, "-m", "hons_codegen", "robust", str(spec_path), "--cases", "12", "--seed", "5",
                        "--workers", "0", "--json", "-"], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert figures(json.loads(r.stdout)) == figures(serial)  # the whole of stdout is the JSON
    assert r.stderr == ""
    # the control: the same run writing a file (no --quiet) shows the progress bar on stderr
    rc, out, err = cli("robust", spec_path, "--cases", "12", "--seed", "5", "--workers", "0", "--json", tmp_path / "r.json")
    assert rc == 0
    assert "robust:" in err and "case" in err
    assert "violating cases: 0 of 12" in out
