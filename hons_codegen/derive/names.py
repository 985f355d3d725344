"""The names the generator itself uses, taken from the derivation, so a spec's names cannot collide.

A state or plant parameter is a sympy symbol ``Symbol(name, real=True)``; so are the derivation's
quantities (``L_1``, ``xi_1``, ``e_1``, ``theta_1``, ...), the mapping's generic symbols (``x``,
``L``, ``H``, ...), the temporaries the program shares (``b1_0``, ``c2_3``, ``r_0``) and the
plant input ``u_plant``. Two symbols with one name and the same assumptions are *the same symbol*
to sympy, so a state named ``L_1`` would be substituted as the bound L_1 and the law would be a
different one. The reserved names are not a hand-written list: the law is derived for the spec
with its states and parameters renamed to placeholders, with folded and with runtime parameters,
and every symbol of the derivation is collected, plus every input symbol ``in_yd_<k>``,
``in_lower_<k>``, ``in_upper_<k>`` (what a later ``--caller-signals`` or ``runtime_params`` could
add; saturation is a template-level clamp of ``u`` and adds no symbol). Each name becomes a family
with its digits generalised (``L_1`` -> ``L_<k>``), since the same spec with more states or pieces
would use ``L_2``. The ordered program adds only temporaries, each of a family
``derive.ordering.TEMPORARIES`` declares (its ``_temp`` refuses any other): those families are
reserved whether this spec's program uses them or not, so no program is ordered for the check.
"""

from __future__ import annotations

import dataclasses as dc
import re
from collections.abc import Iterable

import sympy as sp

from hons_codegen.spec.expressions import T
from hons_codegen.spec.model import Spec

_PLACEHOLDER = "zzprobe"


def _symbols_of(items: Iterable[object]) -> set[sp.Symbol]:
    out: set[sp.Symbol] = set()
    for it in items:
        if isinstance(it, sp.Basic):
            out |= {s for s in it.free_symbols if isinstance(s, sp.Symbol)}
            if isinstance(it, sp.Symbol):
                out.add(it)
        elif isinstance(it, (tuple, list)):
            out |= _symbols_of(it)
        elif dc.is_dataclass(it) and not isinstance(it, type):
            out |= _symbols_of(getattr(it, f.name) for f in dc.fields(it) if f.name not in ("spec", "layout", "piece"))
    return out


def generator_symbols(spec: Spec) -> set[str]:
    """Names of every symbol the derivation of ``spec`` creates (placeholders for the spec's own
    states and parameters left out); the program's temporaries are ``ordering.TEMPORARIES``."""
    from hons_codegen.derive.derivation import derive
    from hons_codegen.derive.inputs import input_names
    from hons_codegen.derive.mapping import generic
    from hons_codegen.derive.plant import U

    states = tuple(dc.replace(st, name=f"{_PLACEHOLDER}{i}", symbol=sp.Symbol(f"{_PLACEHOLDER}{i}", real=True))
                   for i, st in enumerate(spec.states))
    probe = dc.replace(spec, states=states, plant_f=(), plant_g=(), plant_f_params=(), plant_g_params=(),
                       plant_params={})
    syms: set[sp.Symbol] = {U} | set(input_names(spec.n, ""))
    for runtime in (False, True):
        d = derive(probe, runtime_params=runtime)
        syms |= _symbols_of([d.reference, d.states, d.steps, d.u, d.theta_dot, d.xi, d.e, d.alpha, d.omega2,
                             d.mu_n, d.theta, d.params])
    for kind in ("two-sided", "lower", "upper", "none"):
        f = generic(kind)
        syms |= _symbols_of([f.xi, f.mu, f.nu])
    return {s.name for s in syms if s != T and not s.name.startswith(_PLACEHOLDER)}


def family(name: str) -> str:
    """``L_1`` -> ``L_<k>``: the name with each run of digits generalised."""
    return re.sub(r"[0-9]+", "<k>", name)


def reserved_families(spec: Spec) -> dict[str, re.Pattern[str]]:
    """family text -> pattern, for every name the generator uses for this spec."""
    from hons_codegen.derive.ordering import TEMPORARIES

    out: dict[str, re.Pattern[str]] = {}
    for fam in sorted({family(name) for name in generator_symbols(spec)} | TEMPORARIES):
        out[fam] = re.compile(re.sub(r"<k>", "[0-9]+", re.escape(fam).replace(r"\<k\>", "<k>")))
    return out


def collisions(spec: Spec, names: Iterable[str]) -> dict[str, str]:
    """name -> the generator family it collides with, for each of ``names`` that does."""
    fams = reserved_families(spec)
    out = {}
    for nm in names:
        for fam, pat in fams.items():
            if pat.fullmatch(nm):
                out[nm] = fam
                break
    return out
