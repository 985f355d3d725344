"""The checks of a spec that a design change leaves alone, run early and taken by a later verify.

``tune`` changes the design section only (with --dt/--u-max the deployment, before it starts).
The mapping checks (``verify.checks.mapping``: umf.*, map.printed) read the states (their bounds,
constants and mapping), the horizon, the reference, the mapping constants, the derivation's
per-piece blocks (bounds, xi_i, mu_i, alpha_0), the mapping forms, the sample count and the seed —
no design constant. ``Early`` runs them on the source spec in a forked copy of the process while
the search runs on this core; the closing verify of the tuned spec takes their results only when
every one of those inputs of the tuned spec's Subject equals the source's (compared as objects,
not assumed), and runs them itself otherwise. A check is a function of its inputs (its sampling is
seeded), so equal inputs give the result the check would give again.
"""

from __future__ import annotations

import dataclasses

import sympy as sp

from hons_codegen.spec.model import Spec
from hons_codegen.verify import parallel
from hons_codegen.verify.registry import CheckDef, Result, Subject, all_checks, run_all

MODULES = ("hons_codegen.verify.checks.mapping",)


def view(subj: Subject) -> str:
    """Everything the mapping checks read of a Subject, as exact text (sympy's ``srepr``: the
    structure and every symbol's assumptions), so the copy that ran them can send it back."""
    s, d = subj.spec, subj.derivation
    blocks = [(sb.index, sb.name, sb.outputs,
               [(pb.piece, pb.bounds, pb.values, pb.lower, pb.upper) for pb in sb.pieces]) for sb in d.states]
    return _text((s.states, s.horizon, s.n, s.reference, s.mapping_params, blocks, d.x, d.xi, d.alpha[:1],
                  d.reference, subj.forms, subj.samples, subj.seed, subj.caller))


def _text(v: object) -> str:
    if isinstance(v, sp.Basic):
        return sp.srepr(v)
    if dataclasses.is_dataclass(v) and not isinstance(v, type):
        return f"{type(v).__qualname__}({', '.join(_text(getattr(v, f.name)) for f in dataclasses.fields(v))})"
    if isinstance(v, (list, tuple)):
        return f"[{', '.join(_text(x) for x in v)}]"
    if isinstance(v, dict):
        items = sorted(v.items(), key=lambda kv: repr(kv[0]))
        return "{" + ", ".join(f"{_text(k)}: {_text(x)}" for k, x in items) + "}"
    if callable(v):
        return f"<{getattr(v, '__module__', '?')}.{getattr(v, '__qualname__', repr(v))} {id(v)}>"
    return repr(v)


def checks() -> list[CheckDef]:
    return [cd for cd in all_checks() if getattr(cd.fn, "__module__", "") in MODULES]


class Early:
    """The mapping checks of ``spec`` started in a forked copy now (when verify may fork: the
    Subject is derived there, off this core), collected by ``results_for`` at most once."""

    def __init__(self, spec: Spec, budget: float | None = None) -> None:
        self._wait = None
        self._got: tuple[str, list[Result]] | None = None
        self.taken: list[str] = []  # the check ids whose results a later run took
        if parallel.jobs(all_checks()) == 2:
            self._wait = parallel.run_forked(checks(), spec, lambda cds, sp_: _run(cds, sp_, budget))

    def results_for(self, subj: Subject) -> list[Result] | None:
        """The early results when ``subj`` gives the mapping checks the same inputs, else None."""
        if self._wait is not None:
            got, self._wait = self._wait(), None
            self._got = got if isinstance(got, tuple) else None
        if self._got is None or view(subj) != self._got[0]:
            return None
        self.taken = sorted({r.id for r in self._got[1]})
        return self._got[1]


def _run(cds: list[CheckDef], spec: Spec, budget: float | None) -> tuple[str, list[Result]]:
    subj = Subject.of(spec)
    return view(subj), run_all(subj, only=[c.id for c in cds], budget=budget)
