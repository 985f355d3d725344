"""simulate reports the time the actuator spent at its limit, from the trajectory it wrote."""

from __future__ import annotations

import json

import numpy as np

from hons_codegen.cli import main
from tests.ctools import EXAMPLES


def test_simulate_reports_time_saturated(tmp_path):
    spec = EXAMPLES / "deploy" / "example2.yaml"  # the paper's gains with |u| <= 20: saturated at the start
    rep, csv = tmp_path / "r.json", tmp_path / "t.csv"
    rc = main(["simulate", str(spec), "--mode", "sampled", "--dt", "0.001", "--horizon", "3", "--json", str(rep),
               "--csv", str(csv), "--quiet"])
    assert rc in (0, 1)
    doc = json.loads(rep.read_text())
    data = np.genfromtxt(csv, delimiter=",", names=True)
    t, u = data["t"], data["u"]
    at = np.abs(u[:-1]) >= 20.0 * (1 - 1e-12)  # u held over [t_k, t_k+1)
    expected = float(np.sum(np.diff(t)[at]))
    assert expected > 0.01  # the clamp is really active in this run
    assert abs(doc["saturation"]["time_s"] - expected) < 1e-12
    assert abs(np.max(np.abs(u)) - 20.0) < 1e-12  # and u never exceeds the limit


def test_no_saturation_entry_without_an_actuator_limit(tmp_path):
    rep = tmp_path / "r.json"
    main(["simulate", str(EXAMPLES / "example1.yaml"), "--horizon", "1", "--json", str(rep), "--quiet"])
    assert json.loads(rep.read_text())["saturation"] is None
