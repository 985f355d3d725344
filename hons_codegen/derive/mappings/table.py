"""The derived forms of every mapping, committed, so no command re-derives spec-independent sympy.

``fresh_forms`` (``apart``, ``limit``, ``cancel``) is a pure function of the library's definitions
and costs about half a second per mapping and kind, in every process that loads a spec. The
results are stored in ``forms.json`` as ``srepr`` text under a key, the SHA-256 of the sources
they are derived from (``base.py``, ``library.py``) and sympy's version: an edited library or
another sympy makes the table not apply (so it is derived afresh, never read stale).
``tests/test_hostile2_forms.py`` checks that the table is current and equals a fresh derivation.
Regenerate with ``python -m hons_codegen.derive.mappings.table``.
"""

from __future__ import annotations

import hashlib
import json
from functools import cache
from pathlib import Path

import sympy as sp
from sympy.functions.elementary.piecewise import ExprCondPair

HERE = Path(__file__).resolve().parent
TABLE = HERE / "forms.json"
NMF28_M = range(1, 4)  # (29)'s structural m: the defaults n // 2 + 1 up to n = 5 (larger m is derived on use)


def source_key() -> str:
    """What the forms are a function of: the derivation's and the definitions' sources, sympy."""
    h = hashlib.sha256()
    for name in ("base.py", "library.py"):
        h.update((HERE / name).read_bytes())
    h.update(sp.__version__.encode())
    return h.hexdigest()


def _entry_key(mapping: str, kind: str, structural: tuple[tuple[str, int], ...]) -> str:
    return "|".join([mapping, kind, *(f"{k}={v}" for k, v in structural)])


_NAMES = {**vars(sp), "ExprCondPair": ExprCondPair}


def _read(text: str) -> sp.Expr:
    return eval(text, {"__builtins__": {}}, _NAMES)  # noqa: S307 - srepr text of our own committed table


@cache
def _table() -> dict[str, dict]:
    try:
        data = json.loads(TABLE.read_text())
    except (OSError, ValueError):
        return {}
    return data["forms"] if data.get("key") == source_key() else {}


def lookup(mapping: str, kind: str, structural: tuple[tuple[str, int], ...] = ()):
    """The ``Support`` of the table for this entry, or None when the table does not hold it."""
    from hons_codegen.derive.mappings.base import GenericForm, Support

    e = _table().get(_entry_key(mapping, kind, structural))
    if e is None:
        return None
    if "why" in e:
        return Support(kind, None, e["why"])
    return Support(kind, GenericForm(kind, _read(e["xi"]), _read(e["mu"]), _read(e["nu"]), mapping=mapping))


def entries():
    """(mapping, kind, structural) of every entry the table holds."""
    from hons_codegen.derive.mappings.base import KINDS
    from hons_codegen.derive.mappings.library import MAPPINGS

    for m in MAPPINGS.values():
        structs = [(("m", k),) for k in NMF28_M] if any(p.symbol is None for p in m.params) else [()]
        for st in structs:
            for kind in KINDS:
                yield m, kind, st


def render() -> str:
    """The table's text, derived afresh."""
    from hons_codegen.derive.mappings.base import fresh_forms

    forms: dict[str, dict] = {}
    for m, kind, st in entries():
        s = fresh_forms(m, kind, st)
        forms[_entry_key(m.name, kind, st)] = (
            {"why": s.why} if s.form is None
            else {"xi": sp.srepr(s.form.xi), "mu": sp.srepr(s.form.mu), "nu": sp.srepr(s.form.nu)})
    return json.dumps({"key": source_key(), "forms": forms}, indent=1, sort_keys=True) + "\n"


if __name__ == "__main__":
    TABLE.write_text(render())
    print(f"wrote {TABLE}")
