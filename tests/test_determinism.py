"""Same spec, same bytes, whatever PYTHONHASHSEED: generate in two fresh processes and compare."""

from __future__ import annotations

import os
import subprocess
import sys

from tests.ctools import EXAMPLES, ROOT

SPECS = [EXAMPLES / "example1.yaml", ROOT / "tests" / "specs" / "general.yaml"]


def _generate(seed: str, out) -> dict[str, bytes]:
    env = dict(os.environ, PYTHONHASHSEED=seed)
    for spec in SPECS:
        subprocess.run([sys.executable, "-m", "hons_codegen.cli", "generate", str(spec), "-o", str(out / spec.stem)],
                       check=True, env=env, capture_output=True, cwd=ROOT)
    return {str(p.relative_to(out)): p.read_bytes() for p in sorted(out.rglob("*")) if p.is_file()}


def test_same_bytes_under_different_hash_seeds(tmp_path):
    a = _generate("1", tmp_path / "a")
    b = _generate("4242", tmp_path / "b")
    assert len(a) >= 8
    assert a.keys() == b.keys()
    different = [k for k in a if a[k] != b[k]]
    assert not different, f"output depends on PYTHONHASHSEED: {different}"
