"""The mapping library behind one interface: pick a mapping by name, bind its constants for a state.

``library`` holds the definitions (xi only); ``base`` derives mu, nu and the one-sided forms;
``applicability`` says whether a mapping applies to a spec's boundaries (a located spec error
otherwise). See docs/mappings.md.
"""

from __future__ import annotations

import dataclasses as dc
from dataclasses import dataclass

import sympy as sp

from hons_codegen.derive.mappings.base import (
    HD,
    HUND,
    KINDS,
    LBAR,
    LD,
    GenericForm,
    H,
    L,
    Mapping,
    Support,
    X,
    derive_forms,
)
from hons_codegen.derive.mappings.library import MAPPINGS, UMF
from hons_codegen.spec.model import Spec

__all__ = ["HD", "HUND", "KINDS", "LBAR", "LD", "MAPPINGS", "UMF", "Bound", "GenericForm", "H", "L", "Mapping",
           "Support", "X", "for_state", "get", "library_forms", "with_mapping"]


def get(name: str) -> Mapping:
    return MAPPINGS[name]


@dataclass(frozen=True)
class Bound:
    """A mapping with its constants' values for one state."""

    mapping: Mapping
    values: tuple[tuple[str, sp.Rational], ...]

    @property
    def name(self) -> str:
        return self.mapping.name

    def value(self, key: str) -> sp.Rational:
        return dict(self.values)[key]

    @property
    def subs(self) -> dict[sp.Symbol, sp.Rational]:
        """The symbolic constants (L_bar, H_under, ...) and their values."""
        vals = dict(self.values)
        return {p.symbol: vals[p.key] for p in self.mapping.params if p.symbol is not None}

    def support(self, kind: str) -> Support:
        return derive_forms(self.mapping, kind, self.mapping.structural(dict(self.values)))

    def form(self, kind: str) -> GenericForm:
        s = self.support(kind)
        if s.form is None:
            raise ValueError(f"mapping {self.name} {self.mapping.eq} has no {kind} form: {s.why}")
        return s.form


def state_mapping(spec: Spec, i: int) -> str:
    return getattr(spec.states[i], "mapping", "umf") or "umf"


def for_state(spec: Spec, i: int, name: str | None = None) -> Bound:
    """The mapping state i uses (or ``name``), with its constants: (14)'s from the state's L_bar,
    H_under; the others' from ``mapping_params.<name>`` or their defaults."""
    m = MAPPINGS[name or state_mapping(spec, i)]
    st = spec.states[i]
    given = getattr(spec, "mapping_params", {}).get(m.name, {})
    vals = []
    for p in m.params:
        if m is UMF:
            v = st.L_bar if p.key == "L_bar" else st.H_under
        elif p.key in given:
            v = given[p.key][i]
        else:
            v = p.default(spec.n)
        vals.append((p.key, sp.Rational(v)))
    return Bound(m, tuple(vals))


def with_mapping(spec: Spec, name: str) -> Spec:
    """The same spec with every state on mapping ``name`` (what `compare` runs)."""
    return dc.replace(spec, states=tuple(dc.replace(st, mapping=name) for st in spec.states))


def library_forms(kind: str, bound: Bound | None = None) -> GenericForm:
    """kind -> xi, mu, nu of ``bound``'s mapping ((14) when None): the default of ``Subject.forms``."""
    if bound is None:
        return derive_forms(UMF, kind).form  # type: ignore[return-value]
    return bound.form(kind)
