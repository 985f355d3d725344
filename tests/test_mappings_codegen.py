"""The generated C and Python with every mapping (docs/mappings.md) agree with an independent
evaluation of the derivation (tests/independent_loop.law); (28)-(30) also on one-sided pieces."""

from __future__ import annotations

import numpy as np
import pytest

from hons_codegen.derive.load import load_spec
from hons_codegen.derive.mappings import with_mapping
from tests import independent_loop
from tests.ctools import EXAMPLES, ROOT, check_codegen
from tests.reference_law import ex1_bounds
from tests.test_codegen import general_fns, sample


def _reference(spec):
    ev = independent_loop.law(spec)

    def ref(t, x, theta):
        u, thd = ev(t, list(x), list(theta))
        return {"u": u, "theta_dot": thd}

    return ref


@pytest.mark.parametrize("name", ["nmf21", "nmf25", "nmf28", "nmf31"])
def test_example1_with_each_mapping(name):
    spec = with_mapping(load_spec(EXAMPLES / "example1.yaml"), name)
    checked = check_codegen(spec, sample(np.random.default_rng(7), 200, 20.0, ex1_bounds), _reference(spec),
                            rtol=1e-8, min_compared=150)
    eq = {"nmf21": "(21)", "nmf25": "(25)", "nmf28": "(28)-(30)", "nmf31": "(31)"}[name]
    assert eq in checked.files[f"{spec.name}_controller.c"]


@pytest.mark.parametrize("name", ["nmf25", "nmf28"])
def test_general_spec_one_sided_and_switching_pieces(name):
    """tests/specs/general.yaml has every kind of piece; (25) and (28) have a form for each."""
    spec = with_mapping(load_spec(ROOT / "tests" / "specs" / "general.yaml"), name)
    bounds, _yd = general_fns(spec)
    check_codegen(spec, sample(np.random.default_rng(8), 200, float(spec.horizon), bounds), _reference(spec),
                  rtol=1e-8, min_compared=100)
