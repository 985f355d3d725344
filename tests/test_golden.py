"""generated/<stem>/ is the committed output for every example: regenerate and diff.

Run ``pytest tests/test_golden.py --update-golden`` to accept a change on purpose (then review
``git diff generated/`` before committing).
"""

from __future__ import annotations

import difflib
import shutil

import pytest

from hons_codegen.codegen.emit import generate
from hons_codegen.derive.load import load_spec
from tests.ctools import EXAMPLES, ROOT

GENERATED = ROOT / "generated"
SPECS = sorted(EXAMPLES.glob("*.yaml"))


def test_every_example_has_committed_output():
    assert SPECS, "no examples"
    missing = [s.stem for s in SPECS if not (GENERATED / s.stem).is_dir()]
    assert not missing, f"no generated/ folder for {missing}; run pytest --update-golden"
    stale = sorted(p.name for p in GENERATED.iterdir()
                   if p.is_dir() and p.name != "fmu" and not (EXAMPLES / f"{p.name}.yaml").exists())  # fmu: test_fmu.py
    assert not stale, f"generated/ folders without an example: {stale}"


@pytest.mark.parametrize("spec_path", SPECS, ids=[s.stem for s in SPECS])
def test_generated_matches_committed(spec_path, tmp_path, request):
    fresh = tmp_path / spec_path.stem
    generate(load_spec(spec_path.relative_to(ROOT) if spec_path.is_relative_to(ROOT) else spec_path), fresh)
    golden = GENERATED / spec_path.stem
    if request.config.getoption("--update-golden"):
        if golden.exists():
            shutil.rmtree(golden)
        shutil.copytree(fresh, golden)
        return
    fresh_files = sorted(p.name for p in fresh.iterdir())
    golden_files = sorted(p.name for p in golden.iterdir()) if golden.exists() else []
    assert fresh_files == golden_files, f"file sets differ: {fresh_files} vs {golden_files}"
    diffs = []
    for name in fresh_files:
        a = (golden / name).read_text().splitlines(keepends=True)
        b = (fresh / name).read_text().splitlines(keepends=True)
        if a != b:
            diffs.append("".join(difflib.unified_diff(a, b, f"generated/{spec_path.stem}/{name}", "regenerated")))
    assert not diffs, "generated code changed; review and run pytest --update-golden\n" + "\n".join(diffs)[:20000]
