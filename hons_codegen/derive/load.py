"""Loading a spec, complete: ``spec.loader``'s resolution finished by the checks that need the law.

``spec`` reads and validates a file and imports nothing of ``derive``; what needs the derivation
(each state's mapping resolved and checked against its boundaries, the state and parameter names
against the names the generator uses, the law's constants against codegen.real) is this stage's,
run as the loader's last step inside its budget and collector, so a problem is still a located
exit 2 with the others. Every command loads through ``load_spec`` / ``load_spec_bytes`` here.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from hons_codegen import cache
from hons_codegen.budget import BudgetExceeded
from hons_codegen.derive.mappings.applicability import resolve_mappings
from hons_codegen.spec import loader
from hons_codegen.spec.model import Spec

Add = Callable[[tuple, str], None]

# (sha256 of the spec's bytes, file, real) -> what the derivation-based checks found: the same bytes derive the same
# law; kept on disk too (hons_codegen.cache, keyed also by the sources), so a new process does not derive it again
_DERIVED_CACHE: dict[tuple, object] = {}


def load_spec(path: str | Path, real: str | None = None) -> Spec:
    """Read, validate and resolve a spec file; raise SpecErrors (exit code 2) on any problem.
    ``real`` (``generate --real``) replaces codegen.real before the checks, so every condition is
    proven in the type the code will use."""
    return loader.load_spec(path, real, finish=finish)


def load_spec_bytes(file: str, raw_bytes: bytes, real: str | None = None) -> Spec:
    """The same as ``load_spec`` for a spec's bytes already in memory (a Dask worker gets them so)."""
    return loader.load_spec_bytes(file, raw_bytes, real, finish=finish)


def finish(spec: Spec, raw: Any, loading: Any) -> Spec:
    """``spec.loader.Finish``: the mappings (docs/mappings.md), then the name and constant checks."""
    col = loading.col
    loading.phase = "checking that each state's mapping applies"
    spec = resolve_mappings(spec, raw, col.add, check=not col.blocking)
    col.raise_if_any()
    loading.phase = "deriving the control law (the name and constant checks)"
    check_names(spec, col.add)
    return spec


def _fresh_collisions(spec: Spec, names: list[str]) -> dict[str, str]:
    from hons_codegen.derive.names import collisions  # the derivation's modules: imported only when not cached

    return collisions(spec, names)


def _fresh_constants(spec: Spec) -> list[tuple[str, str]]:
    from hons_codegen.derive.literals import constant_problems

    return constant_problems(spec)


def check_names(spec: Spec, add: Add) -> None:
    """State and parameter names must not be names the generator itself uses (``derive.names``)."""
    key = (spec.source_sha256, spec.file, spec.real)
    if len(_DERIVED_CACHE) > 512:
        _DERIVED_CACHE.clear()
    try:
        if key not in _DERIVED_CACHE:
            names = [st.name for st in spec.states] + list(spec.plant_params)
            _DERIVED_CACHE[key] = cache.cached("names", (cache.fingerprint(spec), names),
                                               lambda: _fresh_collisions(spec, names))
        hits = _DERIVED_CACHE[key]
    except BudgetExceeded:
        raise
    except Exception as exc:  # noqa: BLE001 - the law cannot be derived: say so at the spec, not as a traceback
        add((), f"cannot derive the control law for this spec: {type(exc).__name__}: {exc}")
        return
    for i, st in enumerate(spec.states):
        if st.name in hits:
            add(("states", i, "name"), f"'{st.name}' is a name the generator uses itself (family "
                                       f"{hits[st.name]}, from the derivation's symbols); choose another state name")
    for nm in spec.plant_params:
        if nm in hits:
            add(("plant", "params", nm), f"'{nm}' is a name the generator uses itself (family "
                                         f"{hits[nm]}, from the derivation's symbols); choose another parameter name")
    if hits:
        return
    try:
        if ("constants",) + key not in _DERIVED_CACHE:
            _DERIVED_CACHE[("constants",) + key] = cache.cached("constants", (cache.fingerprint(spec),),
                                                                          lambda: _fresh_constants(spec))
        problems = _DERIVED_CACHE[("constants",) + key]
    except BudgetExceeded:
        raise
    except Exception as exc:  # noqa: BLE001 - as above
        add((), f"cannot derive the control law for this spec: {type(exc).__name__}: {exc}")
        return
    hint = "" if spec.real == "double" else ", or codegen.real: double"
    for name, why in problems[:3]:
        add(("design",), f"the law's constants do not fit codegen.real = {spec.real}: in {name}, {why} "
                          f"(from the design constants; choose values nearer 1{hint})")
